"""
One converter with several inputs: each input is a single-input converter of its own.

The node of ``config/multi_input.yaml`` (an Imu in NED / FRD with ``~/N/imu``, an Odometry,
a PoseArray) is driven without DDS (``handle_bytes``), and over DDS beside three
single-input converters with the same settings, one per input, all fed the same messages
(one near gimbal lock, one with a zero quaternion): in-process, and as installed
executables with the shipped file (only the QoS made reliable and deep, so that nothing is
lost). Each input publishes the same topics under ``~/N/`` as its single converter, the
same messages in the same order, byte for byte; only the ``~/N/singularity`` statuses name
another node and input, so their level, message and values are compared. Overrides and
runtime changes apply per input; a bad ``inputs`` fails start-up with one line and exit
status 2.
"""

import math
from pathlib import Path
from typing import Any, Dict, Iterator, List

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from nav_msgs.msg import Odometry
import pytest
from rclpy.node import NodeNameNonExistentError
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.node.converter import ConverterNode
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from support.ros import Harness
from support.ros import params_file
from support.ros import reliable_qos
from support.ros import spin_for
import yaml

EXAMPLE = Path(__file__).resolve().parents[2] / 'config' / 'multi_input.yaml'
#: Node-wide parameters that a single-input converter equal to one input takes too.
NODE_WIDE = ('outputs', 'euler_sequence', 'angle_unit', 'diagnostics_period', 'input_qos',
             'input_qos_depth', 'output_qos', 'output_qos_depth')
#: History depth of every endpoint of the comparisons over DDS: all their messages fit.
DEPTH = 200
#: QoS of the comparisons over DDS: reliable and deep, so that no message is lost by chance.
#: No output byte depends on it.
LOSSLESS = {'input_qos': 'reliable', 'input_qos_depth': DEPTH, 'output_qos_depth': DEPTH}


def example() -> Dict[str, Any]:
    """Return the example's parameters: node-wide ones, and {input: its own} for each."""
    return yaml.safe_load(EXAMPLE.read_text())['/**']['ros__parameters']


def flat(values: Dict[str, Any]) -> Dict[str, Any]:
    """Return parameters as the node declares them: ``{input: {name: v}}`` as ``input.name``."""
    out: Dict[str, Any] = {}
    for name, value in values.items():
        if isinstance(value, dict):
            out.update((f'{name}.{k}', v) for k, v in value.items())
        else:
            out[name] = value
    return out


def lossless(values: Dict[str, Any]) -> Dict[str, Any]:
    """Return the changes that give flat ``values`` the QoS of :data:`LOSSLESS`."""
    changes = dict(LOSSLESS)
    for name in values:
        base = name.rpartition('.')[2]
        if '.' in name and base in LOSSLESS:
            changes[name] = LOSSLESS[base]
    return {name: value for name, value in changes.items() if values.get(name) != value}


def dds_values() -> Dict[str, Any]:
    """Return the example's parameters, flat, with the QoS of :data:`LOSSLESS`."""
    values = flat(example())
    values.update(lossless(values))
    return values


def parameters(values: Dict[str, Any]) -> List[Parameter]:
    return [Parameter(name, value=value) for name, value in values.items()]


def multi_overrides(**extra: Any) -> List[Parameter]:
    return parameters(flat(dict(example(), **extra)))


def single_values(input_name: str, values: Dict[str, Any]) -> Dict[str, Any]:
    """Return the parameters of a single-input converter equal to input ``input_name``."""
    own = {k: v for k, v in values.items() if k in NODE_WIDE}
    prefix = input_name + '.'
    own.update((k[len(prefix):], v) for k, v in values.items() if k.startswith(prefix))
    return own


def single_overrides(input_name: str) -> List[Parameter]:
    """Return the parameters of a single-input converter equal to input ``input_name``."""
    return parameters(single_values(input_name, flat(example())))


def messages(input_name: str, n: int = 40) -> Iterator[Any]:
    """
    Yield ``n`` messages of input ``input_name``: a tumbling body, one near gimbal lock.

    Message 9 has a zero quaternion (a PoseArray: its pose 1), which the node rejects.
    """
    for i in range(n):
        rotation = Rotation.from_euler('ZYX', [0.3 * i, 0.05 * i - 1.0, 0.2])
        if i == 7:
            rotation = Rotation.from_euler('xyz', [0.1, math.pi / 2 - 1e-4, 0.3])
        yield message(input_name, rotation, 100 + i, zero=i == 9)


def message(input_name: str, rotation: Rotation, sec: int, zero: bool = False) -> Any:
    """Return a message of input ``input_name`` with ``rotation``, stamped ``sec``."""
    x, y, z, w = (0.0,) * 4 if zero else (float(c) for c in rotation.as_quat())
    if input_name == 'front_imu':
        msg = Imu()
        msg.orientation.x, msg.orientation.y, msg.orientation.z, msg.orientation.w = (
            x, y, z, w)
        msg.angular_velocity.x = 0.01 * sec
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
            qx, qy, qz, qw = (0.0,) * 4 if zero and k == 1 else (float(c) for c in (
                rotation * Rotation.from_euler('z', 0.1 * k)).as_quat())
            pose.orientation.x, pose.orientation.y = qx, qy
            pose.orientation.z, pose.orientation.w = qz, qw
            pose.position.x = float(k)
            msg.poses.append(pose)
    msg.header.stamp.sec = sec
    msg.header.frame_id = 'sensor'
    return msg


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


# --- over DDS: a multi-input converter against single-input ones -------------------------

#: Messages sent to each input over DDS (one near gimbal lock, one rejected).
DDS_MESSAGES = 12
#: The node name of the single-input converters is their input; their namespace this.
SINGLES = '/single'
WARN, ERROR = DiagnosticStatus.WARN, DiagnosticStatus.ERROR


def warm_up_message(input_name: str) -> Any:
    """Return the message sent until every link is up: a rotation by pi, so a singularity too."""
    return message(input_name, Rotation.from_rotvec([math.pi, 0.0, 0.0]), 999)


def singularity_fields(payload: bytes) -> List[Any]:
    """Return a ~/singularity message without the names of its node and input."""
    array = deserialize_message(payload, DiagnosticArray)
    return [(array.header.stamp.sec, array.header.stamp.nanosec, array.header.frame_id)] + [
        (s.level, s.message, [(v.key, v.value) for v in s.values]) for s in array.status]


def comparable(topic: str, payloads: List[bytes]) -> List[Any]:
    """Return the payloads as they must be equal: ~/singularity without names, others bytes."""
    return [singularity_fields(p) for p in payloads] if topic == 'singularity' else payloads


class Feed:
    """
    What one input is sent over DDS, and what a single-input converter makes of it offline.

    The messages are serialized once: the outputs copy the input's bytes, padding included,
    and two serializations of a message need not have the same padding. ``warm_up`` is sent
    until every link is up; ``warm_topics`` are the outputs it gives, ``expected`` the
    outputs of ``sent`` after it, by topic relative to the input.
    """

    def __init__(self, name: str, values: Dict[str, Any], context: Any) -> None:
        self.name = name
        self.warm_up = serialize_message(warm_up_message(name))
        self.sent = [serialize_message(m) for m in messages(name, DDS_MESSAGES)]
        offline = ConverterNode(f'{name}_offline', namespace='/offline', context=context,
                                parameter_overrides=parameters(single_values(name, values)))
        try:
            node = offline.get_fully_qualified_name()
            self.output_types = {topic: p.msg_type
                                 for topic, p in offline.channel().topics.publishers.items()}
            self.input_type = offline.channel().subscription.msg_type
            self.warm_topics = {relative(p.topic_name, node)
                                for p, _ in offline.handle_bytes(self.warm_up)}
            self.expected: Dict[str, List[bytes]] = {topic: [] for topic in self.output_types}
            for data in self.sent:
                for p, payload in offline.handle_bytes(data):
                    self.expected[relative(p.topic_name, node)].append(payload)
        finally:
            offline.destroy_node()


def published_topics(harness: Harness, node: str, prefix: str) -> set:
    """Return the topics under ``prefix`` that ``node`` (a full name) publishes, relative."""
    namespace, _, name = node.rpartition('/')
    try:
        found = harness.node.get_publisher_names_and_types_by_node(name, namespace or '/')
    except NodeNameNonExistentError:
        return set()    # not discovered yet
    return {relative(topic, prefix) for topic, _ in found if topic.startswith(prefix + '/')}


def check_inputs_like_singles(harness: Harness, multi: str) -> None:
    """
    Feed each input of ``multi`` and its single-input converter the same messages; compare.

    ``multi`` is the full name of the multi-input converter; the single one of input N is
    ``SINGLES/N``, subscribed to ``/N`` too. Every link is warmed up first with a message
    that is repeated until it came back on each output that it has: a repeated message
    keeps the stream state (``continuous``, ``unwrap``) and gives the same outputs, so it
    does not matter how many of them a node got, and the comparison drops them.
    """
    values = dds_values()
    inputs = values['inputs']
    feeds = [Feed(name, values, harness.node.context) for name in inputs]
    received: Dict[str, Dict[str, List[bytes]]] = {}
    publishers = [harness.publisher(feed.input_type, f'/{feed.name}', reliable_qos(DEPTH))
                  for feed in feeds]
    for feed in feeds:
        for name, node in ((multi, f'{multi}/{feed.name}'),
                           (f'{SINGLES}/{feed.name}', f'{SINGLES}/{feed.name}')):
            # The same output topics, relative to the input, as a single-input converter.
            assert harness.spin_until(
                lambda: published_topics(harness, name, node) == set(feed.expected)), (
                node, published_topics(harness, name, node))
            received[node] = {topic: harness.collect(msg_type, f'{node}/{topic}',
                                                     reliable_qos(DEPTH), raw=True)
                              for topic, msg_type in feed.output_types.items()}
    assert harness.spin_until(lambda: all(p.get_subscription_count() == 2 for p in publishers)
                              and all(s.get_publisher_count() == 1
                                      for s in harness.subscriptions)), 'discovery timed out'

    def after_warm_up(node: str, topic: str) -> List[bytes]:
        payloads = received[node][topic]
        k = 0
        if topic in feeds[inputs.index(node.rpartition('/')[2])].warm_topics:
            while k < len(payloads) and payloads[k] == payloads[0]:
                k += 1
        return payloads[k:]

    assert harness.repeat_until(
        lambda: [p.publish(feed.warm_up) for p, feed in zip(publishers, feeds)],
        lambda: all(received[node][topic] for feed in feeds for topic in feed.warm_topics
                    for node in (f'{multi}/{feed.name}', f'{SINGLES}/{feed.name}'))), 'no link'
    for i in range(DDS_MESSAGES):
        for publisher, feed in zip(publishers, feeds):
            publisher.publish(feed.sent[i])

    def counts() -> Dict[str, Dict[str, int]]:
        return {node: {topic: len(after_warm_up(node, topic)) for topic in topics}
                for node, topics in received.items()}

    wanted = {node: {topic: len(payloads) for topic, payloads in feed.expected.items()}
              for feed in feeds
              for node in (f'{multi}/{feed.name}', f'{SINGLES}/{feed.name}')}
    assert harness.spin_until(lambda: counts() == wanted), (counts(), wanted)
    spin_for(harness.executor, 0.2)     # anything more would come now
    for feed in feeds:
        for topic, want in feed.expected.items():
            got = comparable(topic, after_warm_up(f'{multi}/{feed.name}', topic))
            assert got == comparable(topic, after_warm_up(f'{SINGLES}/{feed.name}', topic)), (
                feed.name, topic)
            assert got == comparable(topic, want), (feed.name, topic)
        # The message near gimbal lock warns, the zero quaternion is an error.
        reports = [(level, text) for payload in feed.expected['singularity']
                   for level, text, _ in singularity_fields(payload)[1:]]
        assert (WARN, 'near gimbal lock') in [(level, text[:16]) for level, text in reports]
        assert any(level == ERROR and 'zero_norm' in text for level, text in reports)


def test_over_dds_each_input_gives_a_single_converters_bytes(ros_context: Any,
                                                             ros_executor: Any) -> None:
    values = dds_values()
    nodes = [ConverterNode('m', context=ros_context, parameter_overrides=parameters(values))]
    nodes += [ConverterNode(name, namespace=SINGLES, context=ros_context,
                            parameter_overrides=parameters(single_values(name, values)),
                            cli_args=['--ros-args', '-r', f'input:=/{name}'])
              for name in values['inputs']]
    for node in nodes:
        ros_executor.add_node(node)
    check_inputs_like_singles(Harness(ros_executor, ros_context), '/m')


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


def test_installed_converters_each_input_gives_a_single_converters_bytes(
        ros_processes: Any, ros_context: Any, ros_executor: Any, tmp_path: Path) -> None:
    values = dds_values()
    singles = tmp_path / 'singles.yaml'
    # Dumped node by node: rcl reads no YAML aliases, which lists shared by two nodes get.
    singles.write_text(''.join(yaml.safe_dump({
        f'{SINGLES}/{name}': {'ros__parameters': single_values(name, values)}})
        for name in values['inputs']))
    qos = [arg for name, value in lossless(flat(example())).items()
           for arg in ('-p', f'{name}:={value}')]
    nodes = [_start(ros_processes, '--params-file', str(params_file().parent / EXAMPLE.name),
                    *qos)]
    nodes += [_start(ros_processes, '--params-file', str(singles), '-r', f'__node:={name}',
                     '-r', f'__ns:={SINGLES}', '-r', f'input:=/{name}')
              for name in values['inputs']]
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    for node in nodes:
        assert node.wait_for_output('DDS security', 30.0), node.output()
    assert 'with reliable QoS' in nodes[0].output() and 'sensor_data' not in nodes[0].output()
    check_inputs_like_singles(harness, '/rot_convert')
    for node in nodes:
        assert node.popen.poll() is None and 'Traceback' not in node.output(), node.output()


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
