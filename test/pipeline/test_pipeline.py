"""
The one pipeline (bytes in, bytes out) of the node and the bag, with no DDS and no node.

For every input type, a message's bytes and the settings give the outputs as bytes, in
order, which deserialize through rclpy to the typed reference's values
(:class:`support.typed.TypedReference`); every bad class is rejected with its reason on
``~/singularity``; truncated and bit-flipped bytes are ``malformed`` or read as rclpy reads
them, never an exception; a PoseArray converts element by element as the scalar path does;
and ``rot-convert bag`` rejects a truncated Imu as ``malformed``, as the node does.
"""

import json
import math
from pathlib import Path
import random
from types import SimpleNamespace
from typing import Any, List

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import cdr
from rot_convert.cdr import SINGLE_INPUT_TYPES
from rot_convert.core.stream import StreamOptions
from rot_convert.node.reencode import reencode
from rot_convert.pipeline.pose_array import ArrayPipeline
from rot_convert.pipeline.single import SinglePipeline
from support.raw_path import exact
from support.raw_path import make_message
from support.raw_path import mutations
from support.raw_path import valid_payload
from support.raw_path import VALUES
from support.typed import TypedReference

OUTPUTS = ('quaternion', 'euler', 'axis_angle', 'matrix')
MSG_TYPES = {'quaternion': 'geometry_msgs/msg/QuaternionStamped',
             'euler': 'geometry_msgs/msg/Vector3Stamped',
             'axis_angle': 'geometry_msgs/msg/Vector3Stamped',
             'matrix': 'std_msgs/msg/Float64MultiArray',
             'singularity': 'diagnostic_msgs/msg/DiagnosticArray',
             'quaternions': 'geometry_msgs/msg/PoseArray',
             'euler_array': 'std_msgs/msg/Float64MultiArray',
             'axis_angle_array': 'std_msgs/msg/Float64MultiArray'}


def node_settings(**stream: Any) -> Any:
    """Return what the pipeline reads of the node's settings: every output."""
    return SimpleNamespace(stream=StreamOptions(**stream), outputs=frozenset(OUTPUTS),
                           frame_id='matrix_frame')


def pipeline(input_type: str) -> SinglePipeline:
    """Return a pipeline whose targets are the output names."""
    msg_type = cdr.INPUTS[input_type].msg_type
    return SinglePipeline(input_type, {name: name for name in OUTPUTS + ('singularity',)},
                          '<node>: singularity', lambda data: reencode(data, msg_type))


def no_header() -> bytes:
    """Return the header the node gives matrix input at time 0."""
    return cdr.header_bytes(0, 0, 'matrix_frame')


def values_of(published: List[Any]) -> List[Any]:
    """Return publications as (topic, exact message), deserialized through rclpy."""
    from support.typed import _msg_type_of
    return [(f'<node>/{name}', exact(deserialize_message(data, _msg_type_of(MSG_TYPES[name]))))
            for name, data in published]


def no_header_for(input_type: str) -> Any:
    return no_header if not cdr.INPUTS[input_type].has_header else lambda: cdr.EMPTY_HEADER


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_every_input_type_gives_the_typed_reference(input_type: str) -> None:
    under_test = pipeline(input_type)
    reference = TypedReference(input_type)
    seen = []

    @settings(max_examples=150, deadline=None, derandomize=True,
              suppress_health_check=[HealthCheck.too_slow])
    @given(values=VALUES[input_type], sequence=st.sampled_from(('xyz', 'ZYX', 'zxz')),
           unit=st.sampled_from(('rad', 'deg')), frame_id=st.sampled_from(('', 'map', 'ä')))
    def check(values: Any, sequence: str, unit: str, frame_id: str) -> None:
        chosen = node_settings(sequence=sequence, angle_unit=unit)
        msg = make_message(input_type, values, 3, 4, frame_id, 'child')
        published = under_test.process(serialize_message(msg), chosen,
                                       no_header_for(input_type))
        seen.extend(name for name, _ in published)
        assert values_of(published) == [
            (topic, exact(out)) for topic, out in reference.publications(msg, chosen)]

    check()
    assert {'quaternion', 'euler', 'axis_angle', 'matrix', 'singularity'} <= set(seen)
    for name in ('received', 'converted', 'rejected', 'near_gimbal_lock', 'normalised'):
        assert getattr(under_test.counts, name) == getattr(reference.counts, name), name
    assert sum(under_test.counts.rejected.values()) > 0


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_truncated_and_flipped_bytes_are_malformed_or_read_as_rclpy(input_type: str) -> None:
    under_test = pipeline(input_type)
    data = valid_payload(input_type)
    for end in range(len(data)):
        before = under_test.counts.rejected['malformed']
        ((name, payload),) = under_test.process(data[:end], node_settings(),
                                                no_header_for(input_type))
        status = deserialize_message(payload, _diagnostic_array()).status[0]
        assert name == 'singularity' and status.level == b'\x02'
        assert status.message.startswith('input rejected (malformed): ')
        assert under_test.counts.rejected['malformed'] == before + 1
    rng = random.Random(input_type)
    found = {'malformed': 0, 'read': 0}
    for _ in range(100):
        for damaged in mutations(valid_payload(input_type, 'base_link'), rng):
            before = under_test.counts.rejected['malformed']
            published = under_test.process(damaged, node_settings(),
                                           no_header_for(input_type))   # never raises
            if under_test.counts.rejected['malformed'] == before + 1:
                found['malformed'] += 1
                continue
            # The default options keep no state between messages: a fresh reference agrees.
            msg = deserialize_message(damaged, cdr.INPUTS[input_type].msg_type)
            want = TypedReference(input_type).publications(msg, node_settings())
            assert values_of(published) == [(topic, exact(out)) for topic, out in want]
            found['read'] += 1
    assert all(found.values()), found


def _diagnostic_array() -> type:
    from diagnostic_msgs.msg import DiagnosticArray
    return DiagnosticArray


def test_pose_array_converts_each_element_as_the_scalar_path() -> None:
    from geometry_msgs.msg import Pose
    from geometry_msgs.msg import PoseArray

    msg = PoseArray()
    msg.header.frame_id = 'cam'
    for xyzw in ((0.0, 0.0, 0.0, 1.0), (0.0, math.sqrt(0.5), 0.0, math.sqrt(0.5)),
                 (0.0, 0.0, 0.0, 0.0), (0.1, 0.2, 0.3, 0.9273618495495703)):
        pose = Pose()
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = xyzw
        msg.poses.append(pose)
    targets = {name: name for name in ('quaternions', 'euler_array', 'axis_angle_array',
                                       'singularity')}
    array = ArrayPipeline(targets, '<node>: singularity', lambda data: data, max_batch_size=3)
    data = serialize_message(msg)
    ((name, payload),) = array.process(data, node_settings())
    status = deserialize_message(payload, _diagnostic_array()).status[0]
    assert name == 'singularity' and 'too_large' in status.message
    assert array.counts.rejected['too_large'] == 4 and array.counts.received == 4
    array.max_batch_size = 10
    published = array.process(data, node_settings())
    assert [name for name, _ in published] == [
        'quaternions', 'euler_array', 'axis_angle_array', 'singularity']
    statuses = deserialize_message(published[-1][1], _diagnostic_array()).status
    assert [s.hardware_id for s in statuses] == ['cam[1]', 'cam[2]']
    assert array.counts.converted == 3 and array.counts.rejected['zero_norm'] == 1
    out = deserialize_message(published[0][1], PoseArray)
    assert (out.poses[2].orientation.w, out.poses[2].orientation.x) == (0.0, 0.0)
    for cut in (0, 5, 20, len(data) - 1):
        ((name, payload),) = array.process(data[:cut], node_settings())
        assert 'input rejected (malformed)' in deserialize_message(
            payload, _diagnostic_array()).status[0].message
    assert array.counts.rejected['malformed'] == 4


def test_bag_rejects_a_truncated_imu_as_malformed(tmp_path: Path) -> None:
    from support.bag import imu
    from support.bag import run_bag
    from support.bag import TYPESTORE
    from support.bag import write_bag

    messages = [imu(k, (0.0, 0.0, 0.0, 1.0)) for k in range(3)]
    truncated = bytes(TYPESTORE.serialize_cdr(messages[1], 'sensor_msgs/msg/Imu'))[:-100]
    bag = write_bag(tmp_path / 'in', {'/imu': ('sensor_msgs/msg/Imu', messages)},
                    raw={'/imu': [truncated]})
    status, out, err = run_bag(bag, tmp_path / 'out', '--json')
    assert status == 1, err
    counts = json.loads(out)['topics']['/imu']
    assert counts['converted'] == 3 and counts['rejected'] == {'malformed': 1}, counts
