"""
The converter's raw-CDR path against its typed path, without DDS.

The node's handlers return what they would publish (``handle_bytes`` for serialized input,
``handle_message`` for a message object), so a raw node and a typed node
(``ConverterNode(typed=True)``) in a private rclpy Context are driven directly: for every
input type, the raw path's output bytes deserialize through rclpy to exactly the typed
path's values (random rotations, every singular and bad class, frame_ids of 0 to 300
characters including non-ASCII, stamps at their extremes, every option), and the counters
agree. Malformed, truncated and bit-flipped payloads are rejected with reason ``malformed``
or give what rclpy reads from the same bytes; other encodings take the typed path; the
diagnostics say which path ran; the node imports only the message modules it uses.
"""

import random
import subprocess
import sys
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
from rot_convert import messages
from rot_convert.converter import ConverterNode
from rot_convert.diagnostics import TaskStatus
from rot_convert.params import SINGLE_INPUT_TYPES
from support.fuzz_strategies import SEQUENCES
from support.raw_path import big_endian_quaternion
from support.raw_path import frame_ids
from support.raw_path import make_message
from support.raw_path import mutations
from support.raw_path import nanosecs
from support.raw_path import published_values
from support.raw_path import secs
from support.raw_path import valid_payload
from support.raw_path import VALUES

ALL_OUTPUTS = ['quaternion', 'euler', 'axis_angle', 'matrix']
SETTINGS = settings(max_examples=500, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
options = st.fixed_dictionaries({
    'euler_sequence': st.sampled_from(SEQUENCES),
    'quaternion_sign': st.sampled_from(('keep', 'positive_w', 'continuous')),
    'unwrap_euler': st.booleans(),
    'angle_unit': st.sampled_from(('rad', 'deg')),
})


def converter(context: Any, input_type: str, name: str, typed: bool = False,
              **params: Any) -> ConverterNode:
    """Return a converter of ``input_type`` with every output; its clock stands at 0."""
    overrides = [Parameter('input_type', value=input_type),
                 Parameter('outputs', value=ALL_OUTPUTS),
                 Parameter('frame_id', value='matrix_frame'),
                 Parameter('use_sim_time', value=True)]
    overrides += [Parameter(key, value=value) for key, value in params.items()]
    return ConverterNode(name, context=context, parameter_overrides=overrides, typed=typed)


@pytest.fixture
def pair(ros_context: Any, request: pytest.FixtureRequest) -> Iterator[Tuple[Any, Any]]:
    """Yield a raw and a typed converter of the test's ``input_type``."""
    input_type = request.node.callspec.params['input_type']
    raw = converter(ros_context, input_type, 'raw')
    typed = converter(ros_context, input_type, 'typed', typed=True)
    try:
        yield raw, typed
    finally:
        raw.destroy_node()
        typed.destroy_node()


def counts(node: ConverterNode) -> dict:
    """Return every counter of a node (not which path ran)."""
    counters = node._counters
    return {name: getattr(counters, name) for name in type(counters).__slots__}


def typed_result(node: ConverterNode, data: bytes) -> list:
    """Return the typed path's publications for the message rclpy reads from ``data``."""
    return published_values(node.handle_message(
        deserialize_message(data, messages.INPUTS[node._input_type].msg_type)),
        node.get_fully_qualified_name())


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_raw_path_equals_typed_path(input_type: str, pair: Tuple[Any, Any]) -> None:
    raw, typed = pair
    header_copied = messages.INPUTS[input_type].has_header
    examples = []

    @SETTINGS
    @given(values=VALUES[input_type], sec=secs, nanosec=nanosecs, frame_id=frame_ids,
           child=frame_ids, covariance0=st.sampled_from((0.0, -1.0, float('nan'), 2.0)),
           chosen=options)
    def check(values: Any, sec: int, nanosec: int, frame_id: str, child: str,
              covariance0: float, chosen: dict) -> None:
        examples.append(values)
        changes = [Parameter(key, value=value) for key, value in chosen.items()]
        for node in (raw, typed):
            assert all(r.successful for r in node.set_parameters(changes))
        data = serialize_message(make_message(
            input_type, values, sec, nanosec, frame_id, child, covariance0))
        published = raw.handle_bytes(data)
        assert published_values(published, '/raw') == typed_result(typed, data)
        assert counts(raw) == counts(typed)
        if header_copied:           # the input's header bytes, copied as they are
            header = data[4:16 + len(frame_id.encode('utf-8')) + 1]
            for publisher, payload in published:
                if isinstance(payload, bytes) and not publisher.topic_name.endswith('matrix'):
                    assert payload[4:4 + len(header)] == header

    check()
    assert len(examples) >= 500
    assert typed._raw_messages == 0 and raw._typed_messages == 0
    assert raw._raw_messages == typed._typed_messages == raw._counters.received > 0


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_every_truncation_is_rejected_as_malformed(input_type: str,
                                                   pair: Tuple[Any, Any]) -> None:
    raw, _ = pair
    data = valid_payload(input_type)
    assert len(raw.handle_bytes(data)) == 4
    for end in range(len(data)):
        before = raw._counters.rejected['malformed']
        ((publisher, array),) = raw.handle_bytes(data[:end])
        assert publisher.topic_name == '/raw/singularity'
        (status,) = array.status
        assert status.level == b'\x02'
        assert status.message.startswith('input rejected (malformed): serialized ')
        assert {kv.key: kv.value for kv in status.values}['reason'] == 'malformed'
        assert raw._counters.rejected['malformed'] == before + 1
        if input_type == 'matrix':
            assert array.header.frame_id == 'matrix_frame'
    assert raw._counters.received == len(data) + 1 == raw._raw_messages
    assert raw._counters.converted == 1


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_damaged_payloads_are_malformed_or_read_as_rclpy_reads_them(
        input_type: str, pair: Tuple[Any, Any]) -> None:
    raw, typed = pair
    rng = random.Random(input_type)
    found = {'malformed': 0, 'same as rclpy': 0}
    for round_ in range(150):
        payload = valid_payload(input_type, rng.choice(('', 'a', 'map', 'base_link_12')))
        for data in mutations(payload, rng):
            before = raw._counters.rejected['malformed']
            published = raw.handle_bytes(data)      # never raises
            if raw._counters.rejected['malformed'] == before + 1:
                found['malformed'] += 1
                assert [p.topic_name for p, _ in published] == ['/raw/singularity']
                continue
            try:
                want = typed_result(typed, data)
            except (RuntimeError, UnicodeDecodeError):
                pytest.fail(f'the raw path read {data!r}, rclpy cannot')
            assert published_values(published, '/raw') == want, data
            found['same as rclpy'] += 1
    assert all(found.values()), found
    assert raw._counters.received == 150 * 5


def test_other_encodings_take_the_typed_path(ros_context: Any) -> None:
    raw = converter(ros_context, 'quaternion', 'raw')
    typed = converter(ros_context, 'quaternion', 'typed', typed=True)
    try:
        q = (0.1, 0.2, 0.3, 0.9273618495495703)
        data = big_endian_quaternion(-7, 9, 'm\u00e4p'.encode(), q)
        assert cdr.read_quaternion_stamped(data) is None
        published = raw.handle_bytes(data)
        assert len(published) == 4
        msg = deserialize_message(data, messages.INPUTS['quaternion'].msg_type)
        assert msg.header.frame_id == 'm\u00e4p'
        assert published_values(published, '/raw') == published_values(
            typed.handle_message(msg), '/typed')
        assert raw._typed_messages == 1 and raw._raw_messages == 0
        # Bytes neither reads: malformed, on the typed path.
        ((_, array),) = raw.handle_bytes(b'\x00\x00\x00\x00\x00\x00')
        assert 'input rejected (malformed)' in array.status[0].message
        assert raw._typed_messages == 2 and raw._counters.rejected['malformed'] == 1
    finally:
        raw.destroy_node()
        typed.destroy_node()


def test_diagnostics_say_which_path_ran(ros_context: Any) -> None:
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
        assert values['raw CDR messages'] == '3' and values['typed messages'] == '1'
    finally:
        node.destroy_node()


def test_the_node_imports_only_the_message_modules_it_uses() -> None:
    code = (
        'import sys\n'
        'import rot_convert.converter\n'
        'from rot_convert import messages\n'
        'loaded = lambda p: sorted(m for m in sys.modules if m.startswith(p))\n'
        'assert "numpy" not in sys.modules\n'
        'assert not loaded("sensor_msgs") and not loaded("nav_msgs"), sys.modules\n'
        'assert loaded("geometry_msgs.msg.") == ["geometry_msgs.msg._" + m for m in (\n'
        '    "pose_array", "quaternion", "quaternion_stamped", "vector3", "vector3_stamped")]\n'
        'assert loaded("std_msgs.msg.") == ["std_msgs.msg._" + m for m in (\n'
        '    "float64_multi_array", "header", "multi_array_dimension", "multi_array_layout")]\n'
        'assert messages.INPUTS["imu"].msg_type.__name__ == "Imu"\n'
        'assert loaded("sensor_msgs.msg.") == ["sensor_msgs.msg._imu"]\n'
        'import geometry_msgs.msg as g\n'
        'from geometry_msgs.msg import *\n'
        'assert Accel is g.Accel and "TwistStamped" in dir(g) and len(g.__all__) >= 29\n'
        'try:\n'
        '    g.NoSuchMessage\n'
        'except AttributeError:\n'
        '    pass\n'
        'else:\n'
        '    raise AssertionError("no AttributeError")\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=60)
