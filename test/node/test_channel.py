"""
Test :mod:`rot_convert.node.channel`: one input of the converter, in a private Context.

The converter is built in the test's own rclpy Context and driven without spinning: its
channels are read, given serialized messages and their parameters set, as the executor
would. Each input has its topics (``input`` or ``N``, outputs under ``~/`` or ``~/N/``), a
start-up line, a ``/diagnostics`` status named ``<node>: conversion`` (``<node>: N
conversion``), a reject log throttled to once a second per reason, and its settings
swapped in when a parameter changes.
"""

import math
import time
from typing import Any, Iterator, List

from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.core.convert import convert_quaternion
from rot_convert.node.channel import REJECT_LOG_PERIOD
from rot_convert.node.converter import ConverterNode
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.pipeline.names import SETTING_KEYS

#: rcutils writes a log line from C: the time it is given to reach the captured stderr.
LOG_FLUSH = 0.1


@pytest.fixture
def single(ros_context: Any) -> Iterator[ConverterNode]:
    """Yield a single-input converter in the namespace /robot, not spun."""
    node = ConverterNode('conv', context=ros_context, namespace='/robot', parameter_overrides=[
        Parameter('outputs', value=['quaternion', 'euler'])])
    try:
        yield node
    finally:
        node.destroy_node()


def quaternion_bytes(w: float, x: float, y: float, z: float, sec: int = 0) -> bytes:
    msg = QuaternionStamped()
    msg.header.stamp.sec = sec
    msg.quaternion.w, msg.quaternion.x, msg.quaternion.y, msg.quaternion.z = w, x, y, z
    return serialize_message(msg)


def err_lines(capfd: Any, text: str) -> List[str]:
    time.sleep(LOG_FLUSH)
    return [line for line in capfd.readouterr().err.splitlines() if text in line]


def test_the_single_input_has_its_topics_status_name_and_start_up_line(
        single: ConverterNode) -> None:
    channel = single.channel()
    assert single.channels == [channel] and channel.name is None
    assert channel.subscription.topic_name == '/robot/input'
    assert channel.subscription.msg_type is QuaternionStamped
    assert {name: p.topic_name for name, p in channel.topics.publishers.items()} == {
        'quaternion': '/robot/conv/quaternion', 'euler': '/robot/conv/euler',
        'singularity': '/robot/conv/singularity'}
    assert channel.status_name == '/robot/conv: conversion'
    line = channel.start_up_line()
    assert line.startswith('converting quaternion (QuaternionStamped) on /robot/input with '
                           'sensor_data QoS; ')
    assert channel.settings.convention() in line and channel.settings.frames() in line
    assert channel.parameter_name('euler_sequence') == 'euler_sequence'


def test_each_input_of_several_has_its_own_topics_status_and_line(
        several: ConverterNode, capfd: Any) -> None:
    a, b = several.channel('a'), several.channel('b')
    assert [c.name for c in several.channels] == ['a', 'b']
    assert (a.subscription.topic_name, b.subscription.topic_name) == ('/a', '/b')
    assert a.topics.publishers['quaternion'].topic_name == '/several/a/quaternion'
    assert b.topics.publishers['singularity'].topic_name == '/several/b/singularity'
    assert (a.status_name, b.status_name) == ('/several: a conversion',
                                              '/several: b conversion')
    assert a.start_up_line().startswith('converting quaternion (QuaternionStamped) on /a ')
    assert b.start_up_line().startswith('converting imu (Imu) on /b ')
    assert a.parameter_name('euler_sequence') == 'a.euler_sequence'
    assert a.parameter_name('diagnostics_period') == 'diagnostics_period'   # node-wide


def test_the_start_up_lines_are_logged_once_each(ros_context: Any, capfd: Any) -> None:
    capfd.readouterr()
    node = ConverterNode('logged', context=ros_context, parameter_overrides=[
        Parameter('inputs', value=['a', 'b']), Parameter('a.input_type', value='matrix'),
        Parameter('b.input_type', value='euler')])
    try:
        found = err_lines(capfd, 'converting ')
        assert len(found) == len(node.channels) == 2, found
        for line, channel in zip(found, node.channels):
            assert line.startswith('[INFO]'), line
            assert line.endswith(f'[logged]: {channel.start_up_line()}'), line
    finally:
        node.destroy_node()


def test_the_status_of_an_input_carries_its_settings(several: ConverterNode) -> None:
    a = several.channel('a')
    a.handle_bytes(quaternion_bytes(1.0, 0.0, 0.0, 0.0))
    status = TaskStatus(a.status_name)
    a.fill_diagnostics(status, None)
    values = {kv.key: kv.value for kv in status.values}
    assert [kv.key for kv in status.values if kv.key in SETTING_KEYS] == list(SETTING_KEYS)
    assert 'security' not in values                 # several inputs say it in the summary
    assert (values['received'], values['converted']) == ('1', '1')
    assert (values['input type'], values['input topic']) == ('quaternion', '/a')
    assert several.channel('b').counters.received == 0
    assert (a.last_level, a.last_message) == (status.level, status.message)


def test_rejects_are_logged_once_a_second_per_reason(single: ConverterNode,
                                                     capfd: Any) -> None:
    channel = single.channel()
    capfd.readouterr()
    start = time.monotonic()
    for _ in range(5):
        channel.handle_bytes(quaternion_bytes(0.0, 0.0, 0.0, 0.0))
        channel.handle_bytes(quaternion_bytes(math.nan, 0.0, 0.0, 0.0))
    if time.monotonic() - start >= REJECT_LOG_PERIOD:
        pytest.skip('the machine took a second for ten messages')
    assert channel.counters.rejected['zero_norm'] == 5
    assert channel.counters.rejected['non_finite'] == 5
    zero = err_lines(capfd, 'input rejected (')
    assert len(zero) == 2, zero                     # one line per reason, not one a message
    assert '[ERROR]' in zero[0] and 'input rejected (zero_norm): ' in zero[0]
    assert 'input rejected (non_finite): ' in zero[1]
    assert all('more rejected' not in line for line in zero)
    time.sleep(REJECT_LOG_PERIOD - (time.monotonic() - start) + 0.05)
    channel.handle_bytes(quaternion_bytes(0.0, 0.0, 0.0, 0.0))
    (line,) = err_lines(capfd, 'input rejected (')
    assert 'input rejected (zero_norm): ' in line
    assert line.endswith('(4 more rejected for this reason since the last line)'), line


def euler_of(channel: Any, data: bytes) -> Vector3Stamped:
    (payload,) = [p for publisher, p in channel.handle_bytes(data)
                  if publisher is channel.topics.publishers['euler']]
    return deserialize_message(payload, Vector3Stamped)


def test_a_parameter_change_swaps_the_settings_of_the_next_message(
        single: ConverterNode) -> None:
    channel = single.channel()
    q = (math.cos(0.3), math.sin(0.3) * 0.6, 0.0, math.sin(0.3) * 0.8)
    before = channel.settings
    xyz = euler_of(channel, quaternion_bytes(*q)).vector
    expected = convert_quaternion(q, sequence='xyz').euler
    assert (xyz.x, xyz.y, xyz.z) == pytest.approx(expected, abs=1e-12)
    (result,) = single.set_parameters([Parameter('euler_sequence', value='ZYX')])
    assert result.successful
    assert channel.settings is not before and channel.settings.stream.sequence == 'ZYX'
    zyx = euler_of(channel, quaternion_bytes(*q)).vector
    expected = convert_quaternion(q, sequence='ZYX').euler
    assert (zyx.x, zyx.y, zyx.z) == pytest.approx(expected, abs=1e-12)
    assert channel.apply_parameters() == []         # nothing changed since


def test_outputs_changed_retarget_the_publishers(single: ConverterNode) -> None:
    channel = single.channel()
    (result,) = single.set_parameters([Parameter('outputs', value=['axis_angle'])])
    assert result.successful
    assert sorted(channel.topics.publishers) == ['axis_angle', 'singularity']
    identity = quaternion_bytes(1.0, 0.0, 0.0, 0.0)
    published = [p.topic_name for p, _ in channel.handle_bytes(identity)]
    assert published == ['/robot/conv/axis_angle']


def test_a_change_of_one_input_leaves_the_other_as_it_was(several: ConverterNode) -> None:
    a, b = several.channel('a'), several.channel('b')
    b_settings = b.settings
    (result,) = several.set_parameters([Parameter('a.euler_sequence', value='zyx')])
    assert result.successful
    assert a.settings.stream.sequence == 'zyx'
    assert b.settings is b_settings
    (result,) = several.set_parameters([Parameter('euler_sequence', value='ZXZ')])
    assert not result.successful and 'set <input>.euler_sequence' in result.reason
    assert (a.settings.stream.sequence, b.settings.stream.sequence) == ('zyx', 'xyz')
