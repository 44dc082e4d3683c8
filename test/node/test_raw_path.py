"""
The converter's one path (serialized bytes in and out) against a typed reference, without DDS.

``ConverterNode.handle_bytes`` returns what a message publishes, so a node in a private
rclpy Context is driven directly and held to :class:`support.typed.TypedReference` (rclpy
deserializes the input, the core converts it, the outputs are built as message objects): for
every input type, the node's output bytes deserialize through rclpy to exactly the
reference's values (random rotations, every singular and bad class, frame_ids of 0 to 300
characters including non-ASCII, stamps at their extremes, every option), and the counters
agree. Malformed, truncated and bit-flipped payloads are rejected with reason ``malformed``
or give what rclpy reads from the same bytes; other encodings are re-encoded and take the
same path.
"""

import random
from typing import Any, Iterator, Tuple

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import cdr
from rot_convert.cdr import SINGLE_INPUT_TYPES
from rot_convert.node.converter import ConverterNode
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.pipeline.counts import Counts
from support.fuzz_strategies import SEQUENCES
from support.raw_path import big_endian_quaternion
from support.raw_path import exact
from support.raw_path import frame_ids
from support.raw_path import make_message
from support.raw_path import mutations
from support.raw_path import nanosecs
from support.raw_path import published_values
from support.raw_path import secs
from support.raw_path import valid_payload
from support.raw_path import VALUES
from support.typed import TypedReference

ALL_OUTPUTS = ['quaternion', 'euler', 'axis_angle', 'matrix']
SETTINGS = settings(max_examples=500, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
options = st.fixed_dictionaries({
    'euler_sequence': st.sampled_from(SEQUENCES),
    'quaternion_sign': st.sampled_from(('keep', 'positive_w', 'continuous')),
    'unwrap_euler': st.booleans(),
    'angle_unit': st.sampled_from(('rad', 'deg')),
})


def converter(context: Any, input_type: str, name: str, **params: Any) -> ConverterNode:
    """Return a converter of ``input_type`` with every output; its clock stands at 0."""
    overrides = [Parameter('input_type', value=input_type),
                 Parameter('outputs', value=ALL_OUTPUTS),
                 Parameter('frame_id', value='matrix_frame'),
                 Parameter('use_sim_time', value=True)]
    overrides += [Parameter(key, value=value) for key, value in params.items()]
    return ConverterNode(name, context=context, parameter_overrides=overrides)


@pytest.fixture
def pair(ros_context: Any, request: pytest.FixtureRequest) -> Iterator[Tuple[Any, Any]]:
    """Yield a converter of the test's ``input_type`` and its typed reference."""
    input_type = request.node.callspec.params['input_type']
    raw = converter(ros_context, input_type, 'raw')
    try:
        yield raw, TypedReference(input_type)
    finally:
        raw.destroy_node()


def counts(counters: Any) -> dict:
    """Return every count of the pipeline's counter."""
    return {name: getattr(counters, name) for name in Counts.__slots__}


def typed_result(node: ConverterNode, typed: TypedReference, data: bytes) -> list:
    """Return the reference's publications for the message rclpy reads from ``data``."""
    msg = deserialize_message(data, cdr.INPUTS[typed.input_type].msg_type)
    return [(topic, exact(out)) for topic, out in typed.publications(msg, node.channel().settings)]


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_raw_path_equals_typed_path(input_type: str, pair: Tuple[Any, Any]) -> None:
    raw, typed = pair
    header_copied = cdr.INPUTS[input_type].has_header
    examples = []

    @SETTINGS
    @given(values=VALUES[input_type], sec=secs, nanosec=nanosecs, frame_id=frame_ids,
           child=frame_ids, covariance0=st.sampled_from((0.0, -1.0, float('nan'), 2.0)),
           chosen=options)
    def check(values: Any, sec: int, nanosec: int, frame_id: str, child: str,
              covariance0: float, chosen: dict) -> None:
        examples.append(values)
        changes = [Parameter(key, value=value) for key, value in chosen.items()]
        assert all(r.successful for r in raw.set_parameters(changes))
        data = serialize_message(make_message(
            input_type, values, sec, nanosec, frame_id, child, covariance0))
        published = raw.handle_bytes(data)
        assert published_values(published, '/raw') == typed_result(raw, typed, data)
        assert counts(raw.channel().counters) == counts(typed.counts)
        if header_copied:           # the input's header bytes, copied as they are
            header = data[4:16 + len(frame_id.encode('utf-8')) + 1]
            for publisher, payload in published:
                if isinstance(payload, bytes) and not publisher.topic_name.endswith('matrix'):
                    assert payload[4:4 + len(header)] == header

    check()
    assert len(examples) >= 500
    assert raw.channel().counters.received == typed.counts.received > 0


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_every_truncation_is_rejected_as_malformed(input_type: str,
                                                   pair: Tuple[Any, Any]) -> None:
    raw, _ = pair
    data = valid_payload(input_type)
    assert len(raw.handle_bytes(data)) == 4
    for end in range(len(data)):
        before = raw.channel().counters.rejected['malformed']
        ((publisher, payload),) = raw.handle_bytes(data[:end])
        assert publisher.topic_name == '/raw/singularity'
        array = deserialize_message(payload, publisher.msg_type)
        (status,) = array.status
        assert status.level == b'\x02'
        assert status.message.startswith('input rejected (malformed): serialized ')
        assert {kv.key: kv.value for kv in status.values}['reason'] == 'malformed'
        assert raw.channel().counters.rejected['malformed'] == before + 1
        if input_type == 'matrix':
            assert array.header.frame_id == 'matrix_frame'
    assert raw.channel().counters.received == len(data) + 1
    assert raw.channel().counters.converted == 1


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_damaged_payloads_are_malformed_or_read_as_rclpy_reads_them(
        input_type: str, pair: Tuple[Any, Any]) -> None:
    raw, typed = pair
    rng = random.Random(input_type)
    found = {'malformed': 0, 'same as rclpy': 0}
    for round_ in range(150):
        payload = valid_payload(input_type, rng.choice(('', 'a', 'map', 'base_link_12')))
        for data in mutations(payload, rng):
            before = raw.channel().counters.rejected['malformed']
            published = raw.handle_bytes(data)      # never raises
            if raw.channel().counters.rejected['malformed'] == before + 1:
                found['malformed'] += 1
                assert [p.topic_name for p, _ in published] == ['/raw/singularity']
                continue
            try:
                want = typed_result(raw, TypedReference(input_type), data)
            except (RuntimeError, UnicodeDecodeError):
                pytest.fail(f'the raw path read {data!r}, rclpy cannot')
            assert published_values(published, '/raw') == want, data
            found['same as rclpy'] += 1
    assert all(found.values()), found
    assert raw.channel().counters.received == 150 * 5


def test_other_encodings_are_reencoded_and_take_the_one_path(ros_context: Any) -> None:
    raw = converter(ros_context, 'quaternion', 'raw')
    try:
        q = (0.1, 0.2, 0.3, 0.9273618495495703)
        data = big_endian_quaternion(-7, 9, 'm\u00e4p'.encode(), q)
        assert cdr.read_quaternion_stamped(data) is None
        published = raw.handle_bytes(data)
        assert len(published) == 4
        msg = deserialize_message(data, cdr.INPUTS['quaternion'].msg_type)
        assert msg.header.frame_id == 'm\u00e4p'
        assert published_values(published, '/raw') == [
            (topic, exact(out)) for topic, out in
            TypedReference('quaternion').publications(msg, raw.channel().settings)]
        # Bytes neither reads: malformed.
        ((publisher, payload),) = raw.handle_bytes(b'\x00\x00\x00\x00\x00\x00')
        array = deserialize_message(payload, publisher.msg_type)
        assert 'input rejected (malformed)' in array.status[0].message
        assert raw.channel().counters.rejected['malformed'] == 1
    finally:
        raw.destroy_node()


def test_diagnostics_count_every_message(ros_context: Any) -> None:
    node = converter(ros_context, 'imu', 'raw')
    try:
        node.handle_bytes(valid_payload('imu'))
        node.handle_bytes(serialize_message(make_message(
            'imu', (0.0, 0.0, 0.0, 1.0), covariance0=-1.0)))
        node.handle_bytes(b'\x00\x01\x00\x00\x01')
        node.handle_bytes(b'\x00\x00\x00\x00')
        status = TaskStatus('conversion')
        node.fill_diagnostics(status)
        values = {kv.key: kv.value for kv in status.values}
        assert values['received'] == '4' and values['converted'] == '1'
        assert values['skipped (imu without orientation)'] == '1'
        assert values['rejected malformed'] == '2' and values['rejected'] == '2'
        assert 'raw CDR messages' not in values and 'typed messages' not in values
    finally:
        node.destroy_node()
