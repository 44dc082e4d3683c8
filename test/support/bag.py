"""
Make rosbag2 bags inside the tests with rosbags, and read the outputs of ``rot-convert bag``.

:func:`sample_messages` builds, for every input type the command converts, a list of
messages that covers the cases worth testing (gimbal lock, angle pi, NaN, zero
quaternions, Imu without orientation, a bad matrix); :func:`write_bag` writes them;
:func:`read_bag` reads every topic of a bag back as (log time, bytes).
"""

import io
import math
from pathlib import Path
from typing import Any, Dict, List, Sequence, Tuple

import numpy as np
from rosbags.rosbag2 import Reader
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.typesys import get_typestore
from rosbags.typesys import Stores
from rot_convert.cli.bag import command

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
T = TYPESTORE.types
START_NS = 1_700_000_000_123_456_789
STEP_NS = 10_000_000

#: Quaternions (x, y, z, w) of the hard cases: identity, gimbal lock of xyz, theta = pi,
#: near pi, NaN, zero, slightly off unit (normalised), far off unit (rejected).
HALF = math.sqrt(0.5)
HARD_XYZW = [
    (0.0, 0.0, 0.0, 1.0),
    (0.0, HALF, 0.0, HALF),
    (0.1, HALF, -0.1, HALF),
    (1.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 1.0, 1e-9),
    (math.nan, 0.0, 0.0, 1.0),
    (0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 1.00001),
    (0.0, 0.0, 0.0, 1.5),
    (0.0, math.inf, 0.0, 1.0),
]


def random_xyzw(count: int, seed: int = 7) -> List[Tuple[float, ...]]:
    """Return ``count`` random unit quaternions (x, y, z, w), then the hard cases."""
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(count, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    return [tuple(float(v) for v in row) for row in q] + HARD_XYZW


def header(k: int, frame_id: str = 'body') -> Any:
    """Return a std_msgs/msg/Header with stamp k seconds after a fixed start."""
    return T['std_msgs/msg/Header'](
        stamp=T['builtin_interfaces/msg/Time'](sec=1000 + k, nanosec=(k * 7919) % 10 ** 9),
        frame_id=frame_id)


def quaternion(xyzw: Sequence[float]) -> Any:
    """Return a geometry_msgs/msg/Quaternion."""
    return T['geometry_msgs/msg/Quaternion'](x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3])


def vector3(x: float, y: float, z: float) -> Any:
    """Return a geometry_msgs/msg/Vector3."""
    return T['geometry_msgs/msg/Vector3'](x=x, y=y, z=z)


def pose(xyzw: Sequence[float], k: float = 0.0) -> Any:
    """Return a geometry_msgs/msg/Pose."""
    return T['geometry_msgs/msg/Pose'](
        position=T['geometry_msgs/msg/Point'](x=k, y=2.0 * k, z=-1.0),
        orientation=quaternion(xyzw))


def imu(k: int, xyzw: Sequence[float], no_orientation: bool = False) -> Any:
    """Return a sensor_msgs/msg/Imu."""
    covariance = np.zeros(9)
    covariance[0] = -1.0 if no_orientation else 0.01
    return T['sensor_msgs/msg/Imu'](
        header=header(k, 'imu_link'), orientation=quaternion(xyzw),
        orientation_covariance=covariance, angular_velocity=vector3(0.1, 0.2, 0.3),
        angular_velocity_covariance=np.zeros(9), linear_acceleration=vector3(0.0, 0.0, 9.8),
        linear_acceleration_covariance=np.zeros(9))


def transform(k: int, parent: str, child: str, xyzw: Sequence[float]) -> Any:
    """Return a geometry_msgs/msg/TransformStamped."""
    return T['geometry_msgs/msg/TransformStamped'](
        header=header(k, parent), child_frame_id=child,
        transform=T['geometry_msgs/msg/Transform'](
            translation=vector3(1.0, 2.0, 3.0), rotation=quaternion(xyzw)))


def multiarray(values: Sequence[float], offset: int = 0) -> Any:
    """Return a std_msgs/msg/Float64MultiArray."""
    return T['std_msgs/msg/Float64MultiArray'](
        layout=T['std_msgs/msg/MultiArrayLayout'](dim=[
            T['std_msgs/msg/MultiArrayDimension'](label='rows', size=3, stride=9),
            T['std_msgs/msg/MultiArrayDimension'](label='cols', size=3, stride=3)],
            data_offset=offset),
        data=np.array(values, dtype=np.float64))


def rotation_matrix(xyzw: Sequence[float]) -> List[float]:
    """Return the row-major matrix of a unit quaternion (x, y, z, w)."""
    from scipy.spatial.transform import Rotation
    return [float(v) for v in Rotation.from_quat(xyzw).as_matrix().ravel()]


def sample_messages(count: int = 20) -> Dict[str, Tuple[str, List[Any]]]:
    """Return {topic: (message type, messages)}: every convertible type and its hard cases."""
    qs = random_xyzw(count)
    good = qs[:count] + HARD_XYZW[:5]
    n = len(qs)
    topics = {
        '/quat': ('geometry_msgs/msg/QuaternionStamped', [
            T['geometry_msgs/msg/QuaternionStamped'](header=header(k), quaternion=quaternion(q))
            for k, q in enumerate(qs)]),
        '/imu': ('sensor_msgs/msg/Imu', [imu(k, q, no_orientation=k % 7 == 3)
                                         for k, q in enumerate(qs)]),
        '/pose': ('geometry_msgs/msg/PoseStamped', [
            T['geometry_msgs/msg/PoseStamped'](header=header(k, 'map'), pose=pose(q, k))
            for k, q in enumerate(qs)]),
        '/pose_cov': ('geometry_msgs/msg/PoseWithCovarianceStamped', [
            T['geometry_msgs/msg/PoseWithCovarianceStamped'](
                header=header(k, 'map'), pose=T['geometry_msgs/msg/PoseWithCovariance'](
                    pose=pose(q, k), covariance=np.arange(36, dtype=np.float64)))
            for k, q in enumerate(qs)]),
        '/odom': ('nav_msgs/msg/Odometry', [
            T['nav_msgs/msg/Odometry'](
                header=header(k, 'odom'), child_frame_id='base_link' + 'x' * (k % 5),
                pose=T['geometry_msgs/msg/PoseWithCovariance'](
                    pose=pose(q, k), covariance=np.zeros(36)),
                twist=T['geometry_msgs/msg/TwistWithCovariance'](
                    twist=T['geometry_msgs/msg/Twist'](linear=vector3(1.0, 0.0, 0.0),
                                                       angular=vector3(0.0, 0.0, 0.5)),
                    covariance=np.zeros(36)))
            for k, q in enumerate(qs)]),
        '/transform': ('geometry_msgs/msg/TransformStamped', [
            transform(k, 'world', 'tool' + 'y' * (k % 3), q) for k, q in enumerate(qs)]),
        '/tf': ('tf2_msgs/msg/TFMessage', [
            T['tf2_msgs/msg/TFMessage'](transforms=[
                transform(k, 'odom', 'base_link', qs[k]),
                transform(k, 'base_link', 'camera', qs[(k + 3) % n]),
                transform(k, 'base_link', 'arm/link_1', qs[(k + 5) % n])][:1 + k % 3])
            for k in range(n)]),
        '/markers': ('geometry_msgs/msg/PoseArray', [
            T['geometry_msgs/msg/PoseArray'](header=header(k, 'map' * (1 + k % 2)), poses=[
                pose(qs[(k + i) % n], i) for i in range(k % 6)])
            for k in range(n)]),
        '/rpy': ('geometry_msgs/msg/Vector3Stamped', [
            T['geometry_msgs/msg/Vector3Stamped'](header=header(k), vector=vector3(*v))
            for k, v in enumerate([(0.1 * k - 1.0, 0.07 * k - 0.7, 3.0 - 0.3 * k)
                                   for k in range(count)]
                                  + [(0.3, math.pi / 2, 0.2), (math.nan, 0.0, 0.0)])]),
        '/rv': ('geometry_msgs/msg/Vector3Stamped', [
            T['geometry_msgs/msg/Vector3Stamped'](header=header(k), vector=vector3(*v))
            for k, v in enumerate([(0.2 * k, -0.1 * k, 0.05) for k in range(count)]
                                  + [(math.pi, 0.0, 0.0), (0.0, 0.0, 0.0),
                                     (0.0, math.inf, 0.0)])]),
        '/R': ('std_msgs/msg/Float64MultiArray', [
            multiarray(rotation_matrix(q)) for q in good]
            + [multiarray([9.0, 9.0] + rotation_matrix(good[0]), offset=2),
               multiarray([1.0, 2.0, 3.0]),
               multiarray([1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0]),
               multiarray([1.00001, 0, 0, 0, 1.0, 0, 0, 0, 1.0])]),
        '/empty': ('sensor_msgs/msg/Imu', []),
        '/chatter': ('std_msgs/msg/String', [T['std_msgs/msg/String'](data=f'hello {k}')
                                             for k in range(3)]),
    }
    return topics


def write_bag(path: Path, topics: Dict[str, Tuple[str, List[Any]]], storage: str = 'mcap',
              raw: Dict[str, List[bytes]] = None) -> Path:
    """
    Write ``topics`` to a new bag, messages interleaved in log-time order.

    ``raw`` adds messages given as bytes (e.g. damaged ones) to existing topics, after the
    serialized ones.
    """
    writer = Writer(path, version=8, storage_plugin={
        'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage])
    writer.open()
    connections = {topic: writer.add_connection(topic, msgtype, typestore=TYPESTORE)
                   for topic, (msgtype, _) in topics.items()}
    entries = []
    for index, (topic, (msgtype, messages)) in enumerate(topics.items()):
        for k, message in enumerate(messages):
            data = bytes(TYPESTORE.serialize_cdr(message, msgtype))
            entries.append((START_NS + k * STEP_NS + index, topic, data))
        for k, data in enumerate((raw or {}).get(topic, ())):
            entries.append((START_NS + (len(messages) + k) * STEP_NS + index, topic, data))
    for t, topic, data in sorted(entries, key=lambda e: e[0]):
        writer.write(connections[topic], t, data)
    writer.close()
    return path


def read_bag(path: Path) -> Dict[str, Tuple[str, List[Tuple[int, bytes]]]]:
    """Return {topic: (message type, [(log time, bytes)])} of every topic of a bag."""
    out: Dict[str, Tuple[str, List[Tuple[int, bytes]]]] = {}
    with Reader(path) as reader:
        for connection in reader.connections:
            out.setdefault(connection.topic, (connection.msgtype, []))
        for connection, t, data in reader.messages():
            out[connection.topic][1].append((t, bytes(data)))
    return out


def run_bag(*args: str) -> Tuple[int, str, str]:
    """Run ``rot-convert bag ARGS`` in this process; return (status, stdout, stderr)."""
    stdout, stderr = io.StringIO(), io.StringIO()
    status = command.run([str(a) for a in args], stdout, stderr)
    return status, stdout.getvalue(), stderr.getvalue()


def deserialize(data: bytes, msgtype: str) -> Any:
    """Deserialize CDR bytes with rosbags."""
    return TYPESTORE.deserialize_cdr(data, msgtype)
