"""
One converter with several inputs: each input is a single-input converter of its own.

The node of ``config/multi_input.yaml`` (an Imu in NED / FRD with ``~/N/imu``, an Odometry,
a PoseArray) is driven without DDS (``handle_bytes``), in-process over DDS and as the
installed executable; each input's outputs are those of a single-input converter given the
same messages and settings, under ``~/N/``. Overrides and runtime changes apply per input;
a bad ``inputs`` fails start-up with one line and exit status 2.
"""

import math
from pathlib import Path
from typing import Any, Dict, Iterator, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from nav_msgs.msg import Odometry
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rot_convert.node.converter import ConverterNode
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from support.ros import Harness
from support.ros import params_file
from support.ros import reliable_qos
import yaml

EXAMPLE = Path(__file__).resolve().parents[1] / 'config' / 'multi_input.yaml'
NODE_WIDE = ('outputs', 'euler_sequence', 'angle_unit', 'diagnostics_period')


def example() -> Dict[str, Any]:
    """Return the example's parameters: node-wide ones, and {input: its own} for each."""
    return yaml.safe_load(EXAMPLE.read_text())['rot_convert']['ros__parameters']


def multi_overrides(**extra: Any) -> List[Parameter]:
    values = dict(example(), **extra)
    out = []
    for name, value in values.items():
        if isinstance(value, dict):
            out += [Parameter(f'{name}.{k}', value=v) for k, v in value.items()]
        else:
            out.append(Parameter(name, value=value))
    return out


def single_overrides(input_name: str) -> List[Parameter]:
    """Return the parameters of a single-input converter equal to input ``input_name``."""
    values = example()
    own = {k: v for k, v in values.items() if k in NODE_WIDE}
    own.update(values[input_name])
    return [Parameter(k, value=v) for k, v in own.items()]


def messages(input_name: str, n: int = 40) -> Iterator[Any]:
    """Yield ``n`` messages of input ``input_name``: a tumbling body, one near gimbal lock."""
    for i in range(n):
        rotation = Rotation.from_euler('ZYX', [0.3 * i, 0.05 * i - 1.0, 0.2])
        if i == 7:
            rotation = Rotation.from_euler('xyz', [0.1, math.pi / 2 - 1e-4, 0.3])
        x, y, z, w = (float(c) for c in rotation.as_quat())
        if input_name == 'front_imu':
            msg = Imu()
            msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (
                x, y, z, w)
            msg.angular_velocity.x = 0.01 * i
            msg.linear_acceleration.z = 9.81
        elif input_name == 'odom':
            msg = Odometry()
            o = msg.pose.pose.orientation
            o.x, o.y, o.z, o.w = x, y, z, w
            msg.child_frame_id = 'base_link'
        else:
            msg = PoseArray()
            for k in range(3):
                pose = Pose()
                qx, qy, qz, qw = (float(c) for c in (
                    rotation * Rotation.from_euler('z', 0.1 * k)).as_quat())
                pose.orientation.x, pose.orientation.y = qx, qy
                pose.orientation.z, pose.orientation.w = qz, qw
                pose.position.x = float(k)
                msg.poses.append(pose)
        msg.header.stamp.sec = 100 + i
        msg.header.frame_id = 'sensor'
        yield msg


def relative(topic: str, node: str) -> str:
    """Return an output topic of ``node`` without the node's name (``~/N/x`` → ``x``)."""
    return topic[len(node) + 1:]


@pytest.fixture
def multi(ros_context: Any) -> Iterator[ConverterNode]:
    node = ConverterNode('m', context=ros_context, parameter_overrides=multi_overrides())
    try:
        yield node
    finally:
        node.destroy_node()


def test_each_input_publishes_what_a_single_converter_does(ros_context: Any,
                                                           multi: ConverterNode) -> None:
    assert [c.name for c in multi.channels] == ['front_imu', 'odom', 'objects']
    for input_name in multi.inputs:
        single = ConverterNode(input_name, context=ros_context,
                               parameter_overrides=single_overrides(input_name))
        try:
            for msg in messages(input_name):
                data = serialize_message(msg)
                got = [(relative(p.topic_name, f'/m/{input_name}'), payload)
                       for p, payload in multi.handle_bytes(data, input_name)]
                want = [(relative(p.topic_name, f'/{input_name}'), payload)
                        for p, payload in single.handle_bytes(data)]
                # The singularity status names its node and input; everything else is equal.
                assert [t for t, _ in got] == [t for t, _ in want]
                for (topic, a), (_, b) in zip(got, want):
                    if topic != 'singularity':
                        assert a == b, (input_name, topic)
            ours = multi.channel(input_name).counters
            assert ours.received == single.channel().counters.received >= 40
            assert ours.near_gimbal_lock == single.channel().counters.near_gimbal_lock
        finally:
            single.destroy_node()
    outputs = {p.topic_name for c in multi.channels for p in c.topics.publishers.values()}
    assert {'/m/front_imu/imu', '/m/front_imu/quaternion', '/m/odom/euler',
            '/m/objects/quaternions', '/m/objects/singularity'} <= outputs
    assert multi.channel('front_imu').subscription.topic_name == '/front_imu'


def test_overrides_and_runtime_changes_apply_per_input(multi: ConverterNode) -> None:
    odom, objects = multi.channel('odom'), multi.channel('objects')
    assert objects.settings.stream.sequence == 'ZYX'
    assert odom.settings.stream.sequence == 'xyz' and odom.settings.stream.unwrap
    assert multi.get_parameter('odom.euler_sequence').value == 'rpy'
    described = multi.describe_parameters(['odom.euler_sequence'])[0].description
    assert 'input odom' in described and 'node-wide euler_sequence' in described
    imu_before = multi.channel('front_imu').settings
    (result,) = multi.set_parameters([Parameter('odom.euler_sequence', value='zyz')])
    assert result.successful, result.reason
    assert odom.settings.stream.sequence == 'zyz'
    assert objects.settings.stream.sequence == 'ZYX'
    assert multi.channel('front_imu').settings is imu_before
    (result,) = multi.set_parameters([Parameter('odom.angle_unit', value='grad')])
    assert not result.successful and result.reason.startswith('input odom: angle_unit')
    (result,) = multi.set_parameters([Parameter('euler_sequence', value='ZYX')])
    assert not result.successful and '<input>.euler_sequence' in result.reason


def test_statuses_per_input_and_a_summary(multi: ConverterNode) -> None:
    for msg in messages('odom', 3):
        multi.handle_bytes(serialize_message(msg), 'odom')
    captured: List[DiagnosticArray] = []
    multi._updater._publisher.publish = captured.append
    multi._updater.update()
    (array,) = captured
    statuses = {s.name: s for s in array.status}
    assert set(statuses) == {'/m: front_imu conversion', '/m: odom conversion',
                             '/m: objects conversion', '/m: summary'}
    assert statuses['/m: odom conversion'].hardware_id == '/odom'
    values = {v.key: v.value for v in statuses['/m: odom conversion'].values}
    assert values['received'] == '3' and values['input type'] == 'odometry'
    summary = {v.key: v.value for v in statuses['/m: summary'].values}
    assert summary['received'] == '3' and summary['inputs'] == 'front_imu,odom,objects'
    assert summary['front_imu'] == 'waiting for input'


def test_over_dds_each_input_reaches_its_outputs(ros_context: Any, ros_executor: Any,
                                                 multi: ConverterNode) -> None:
    ros_executor.add_node(multi)
    harness = Harness(ros_executor, ros_context)
    got = {name: harness.collect(QuaternionStamped, f'/m/{name}/quaternion', reliable_qos(50))
           for name in ('front_imu', 'odom')}
    arrays = harness.collect(PoseArray, '/m/objects/quaternions', reliable_qos(50))
    imus = harness.collect(Imu, '/m/front_imu/imu', reliable_qos(50))
    publishers = {name: harness.publisher(type(next(messages(name, 1))), f'/{name}',
                                          reliable_qos(50))
                  for name in ('front_imu', 'odom', 'objects')}
    harness.wait_matched()
    sent = {name: list(messages(name, 5)) for name in publishers}
    for i in range(5):
        for name, publisher in publishers.items():
            publisher.publish(sent[name][i])
    assert harness.spin_until(lambda: all(len(v) == 5 for v in got.values())
                              and len(arrays) == 5 and len(imus) == 5)
    assert [m.header.stamp.sec for m in got['odom']] == [100, 101, 102, 103, 104]
    assert all(m.header.frame_id == 'base_link' for m in got['front_imu'])
    assert len(arrays[0].poses) == 3


def _start(ros_processes: Any, *args: str) -> Any:
    return ros_processes.start('converter', '--ros-args', *args)


def test_installed_converter_with_the_shipped_example(ros_processes: Any, ros_context: Any,
                                                      ros_executor: Any) -> None:
    example_file = params_file().parent / 'multi_input.yaml'
    node = _start(ros_processes, '--params-file', str(example_file), '-r', '__node:=rot_convert',
                  '-r', 'odom:=/robot/odom')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    eulers = harness.collect(QuaternionStamped, '/rot_convert/odom/quaternion',
                             reliable_qos(50))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(50))
    publisher = harness.publisher(Odometry, '/robot/odom', reliable_qos(50))
    assert node.wait_for_output('converting pose_array', 30.0), node.output()
    assert node.output().count('converting ') == 3
    harness.wait_matched()
    for msg in messages('odom', 5):
        publisher.publish(msg)
    assert harness.spin_until(lambda: len(eulers) == 5), node.output()
    assert harness.spin_until(lambda: any(
        s.name == '/rot_convert: odom conversion' and s.hardware_id == '/robot/odom'
        and s.message == 'converting' for a in diagnostics for s in a.status)), node.output()


@pytest.mark.parametrize('args,words', [
    (['-p', 'inputs:=[a, a]', '-p', 'a.input_type:=imu'], 'inputs: got'),
    (['-p', 'inputs:=[a, b]', '-p', 'a.input_type:=imu'], 'b.input_type: missing'),
    (['-p', 'inputs:=[a]', '-p', 'a.input_type:=vector'], 'a.input_type: got'),
])
def test_a_bad_entry_fails_start_up_with_one_line(ros_processes: Any, args: List[str],
                                                  words: str) -> None:
    node = _start(ros_processes, *args)
    assert node.popen.wait(30) == 2
    lines = node.output().strip().splitlines()
    assert len(lines) == 1 and words in lines[0], lines
