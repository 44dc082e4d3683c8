"""
Test the ``pose_array`` batch input: the CDR boundary without DDS, then the node in-process.

Boundary: a serialized PoseArray read by :mod:`rot_convert.node.messages` gives the poses rclpy
gives; the ``~/quaternions`` bytes deserialize to the input's header and positions with the
converted orientations; every element equals the scalar core's conversion. Node: in a private
rclpy Context over real DDS on the test's domain, ``~/quaternions``, ``~/euler_array`` and
``~/axis_angle_array`` carry the batch results, and ``~/singularity`` has one status per
non-OK element, indexed.
"""

import math
from typing import Any, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import cdr as pose_array
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.report import Level
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from rot_convert.node.converter import ConverterNode
from rot_convert.node.diagnostics import ConversionCounters
from rot_convert.node.params import EXECUTORS
from rot_convert.pipeline import pose_array as pipeline_array
from std_msgs.msg import Float64MultiArray


def make_pose_array(orientations_xyzw: List[tuple], frame_id: str = 'map',
                    sec: int = 1234, nanosec: int = 5678) -> PoseArray:
    msg = PoseArray()
    msg.header.frame_id = frame_id
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    poses = []
    for i, (x, y, z, w) in enumerate(orientations_xyzw):
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = float(i), -2.0 * i, 0.5
        pose.orientation.x, pose.orientation.y = float(x), float(y)
        pose.orientation.z, pose.orientation.w = float(z), float(w)
        poses.append(pose)
    msg.poses = poses
    return msg


def random_orientations(n: int, seed: int = 3) -> List[tuple]:
    q = np.random.default_rng(seed).normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    return [tuple(float(v) for v in row) for row in q]


#: Element 1 at gimbal lock of xyz (pitch = pi/2), 2 not unit (normalised), 3 zero (rejected),
#: 4 near angle pi, 5 at rest (angle 0: margin reported, level OK, no status).
SPECIAL = [
    (0.1, 0.2, 0.3, 0.9273618495495704),
    (0.0, math.sin(math.pi / 4), 0.0, math.cos(math.pi / 4)),
    (0.0, 0.0, 0.6, 0.80001),
    (0.0, 0.0, 0.0, 0.0),
    (1.0, 0.0, 0.0, 1e-4),
    (0.0, 0.0, 0.0, 1.0),
]


# --- boundary, no DDS ----------------------------------------------------------------------

@pytest.mark.parametrize('frame_id', ['', 'a', 'map', 'frame_of_7', 'longer_frame_name_x'])
@pytest.mark.parametrize('n', [0, 1, 5])
def test_read_matches_rclpy(frame_id: str, n: int) -> None:
    msg = make_pose_array(random_orientations(n), frame_id=frame_id)
    view = pose_array.read_pose_array(serialize_message(msg))
    assert view.frame_id == frame_id
    assert view.stamp == (1234, 5678)
    assert view.poses.shape == (n, 7)
    for row, pose in zip(view.poses, msg.poses):
        assert tuple(row) == (
            pose.position.x, pose.position.y, pose.position.z, pose.orientation.x,
            pose.orientation.y, pose.orientation.z, pose.orientation.w)


@pytest.mark.parametrize('n', [0, 1, 4])
def test_output_bytes_keep_header_and_positions(n: int) -> None:
    msg = make_pose_array(random_orientations(n), frame_id='odom')
    view = pose_array.read_pose_array(serialize_message(msg))
    new = np.arange(4.0 * n).reshape(n, 4)
    out = deserialize_message(pose_array.pose_array_bytes(view, new), PoseArray)
    assert out.header == msg.header
    assert len(out.poses) == n
    for i, (pose, original) in enumerate(zip(out.poses, msg.poses)):
        assert pose.position == original.position
        o = pose.orientation
        assert (o.x, o.y, o.z, o.w) == tuple(new[i])


def test_bad_bytes_raise_value_error() -> None:
    data = serialize_message(make_pose_array(random_orientations(3)))
    with pytest.raises(ValueError):
        pose_array.read_pose_array(data[:-8])
    with pytest.raises(ValueError):
        pose_array.read_pose_array(data[:10])


def test_batch_equals_scalar_core() -> None:
    orientations = random_orientations(50) + SPECIAL[:3] + SPECIAL[4:]
    view = pose_array.read_pose_array(serialize_message(make_pose_array(orientations)))
    conversion = OrientationStream('quaternion').convert_array(
        view.quaternions(), StreamOptions(sequence='ZYX'))
    xyzw = pipeline_array.xyzw_rows(conversion)
    for i, (x, y, z, w) in enumerate(orientations):
        scalar = convert_quaternion((w, x, y, z), sequence='ZYX')
        assert np.allclose(conversion.quaternion[i], scalar.quaternion, atol=1e-15, rtol=0)
        assert np.allclose(xyzw[i], scalar.quaternion[1:] + scalar.quaternion[:1],
                           atol=1e-15, rtol=0)
        assert np.allclose(conversion.euler[i], scalar.euler, atol=1e-14, rtol=0)
        assert np.allclose(conversion.rotation_vector[i], scalar.rotation_vector,
                           atol=1e-14, rtol=0)
        assert conversion.report(i).level == scalar.report.level


def test_statuses_one_per_non_ok_element_indexed() -> None:
    view = pose_array.read_pose_array(serialize_message(make_pose_array(SPECIAL, 'base')))
    conversion = OrientationStream('quaternion').convert_array(view.quaternions())
    counters = ConversionCounters()
    found, _ = pipeline_array.array_statuses(
        'rot_convert: singularity', 'base', conversion, 'pose_array', counters)
    found = [deserialize_message(pose_array.diagnostic_array(pose_array.EMPTY_HEADER, [s]),
                                 DiagnosticArray).status[0] for s in found]
    indices = [int(s.values[0].value) for s in found]
    assert [s.values[0].key for s in found] == ['index'] * len(found)
    assert indices == [1, 2, 3, 4]
    assert [s.hardware_id for s in found] == ['base[1]', 'base[2]', 'base[3]', 'base[4]']
    levels = [s.level for s in found]
    assert levels[2] == b'\x02'                      # zero quaternion: ERROR
    assert 'rejected (zero_norm)' in found[2].message
    assert all(level == b'\x01' for i, level in enumerate(levels) if i != 2)
    assert 'gimbal lock' in found[0].message
    assert 'normalised' in found[1].message
    assert 'near angle pi' in found[3].message
    assert counters.converted == 5
    assert counters.rejected['zero_norm'] == 1
    assert counters.near_zero == 1 and counters.near_pi == 1 and counters.normalised == 1
    assert not bool(conversion.valid[3])
    assert (pipeline_array.xyzw_rows(conversion)[3] == 0.0).all()


def test_continuous_sign_follows_the_same_element() -> None:
    q = np.array([[0.5, 0.5, 0.5, 0.5], [0.0, 1.0, 0.0, 0.0]])
    previous = np.array([[-0.5, -0.5, -0.5, -0.5], [0.0, 1.0, 0.0, 0.0]])
    continuous = StreamOptions(sign='continuous')

    def flipped(previous_rows: Any) -> list:
        stream = OrientationStream('quaternion')
        if previous_rows is not None:
            stream.convert_array(previous_rows, continuous)
        return stream.convert_array(q, continuous).quaternion.tolist()

    assert flipped(previous) == [[-0.5, -0.5, -0.5, -0.5], [0.0, 1.0, 0.0, 0.0]]
    assert flipped(None) == q.tolist()
    assert flipped(previous[:1]) == q.tolist()


def test_multiarray_layout() -> None:
    values = np.arange(12.0).reshape(4, 3)
    msg = deserialize_message(pose_array.multiarray_n_by_3(values), Float64MultiArray)
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [
        ('rows', 4, 12), ('cols', 3, 3)]
    assert list(msg.data) == list(range(12))
    assert deserialize_message(serialize_message(msg), Float64MultiArray) == msg


# --- the node in-process, real DDS ---------------------------------------------------------

def test_node_pose_array_outputs(ros_context: Any, ros_executor: Any) -> None:
    from support.ros import Harness

    node = ConverterNode(context=ros_context, namespace='/pa', parameter_overrides=[
        Parameter('input_type', value='pose_array'),
        Parameter('outputs', value=['quaternion', 'euler', 'axis_angle']),
        Parameter('angle_unit', value='deg')])
    ros_executor.add_node(node)
    harness = Harness(ros_executor, ros_context)
    publisher = harness.publisher(PoseArray, '/pa/input')
    quaternions = harness.collect(PoseArray, '/pa/rot_convert/quaternions')
    eulers = harness.collect(Float64MultiArray, '/pa/rot_convert/euler_array')
    axis_angles = harness.collect(Float64MultiArray, '/pa/rot_convert/axis_angle_array')
    singularity = harness.collect(DiagnosticArray, '/pa/rot_convert/singularity')
    harness.wait_matched()
    orientations = random_orientations(20) + SPECIAL
    msg = make_pose_array(orientations, frame_id='cam')
    publisher.publish(msg)
    assert harness.spin_until(lambda: quaternions and eulers and axis_angles and singularity)

    out = quaternions[0]
    assert out.header == msg.header
    assert len(out.poses) == len(orientations)
    assert [p.position for p in out.poses] == [p.position for p in msg.poses]
    euler = np.array(eulers[0].data).reshape(-1, 3)
    rotvec = np.array(axis_angles[0].data).reshape(-1, 3)
    assert [(d.label, d.size) for d in eulers[0].layout.dim] == [
        ('rows', len(orientations)), ('cols', 3)]
    for i, (x, y, z, w) in enumerate(orientations):
        o = out.poses[i].orientation
        if i == 23:      # the zero quaternion: rejected, voided (never NaN) everywhere
            assert (o.x, o.y, o.z, o.w) == (0.0, 0.0, 0.0, 0.0)
            assert (euler[i] == 0.0).all() and (rotvec[i] == 0.0).all()
            continue
        scalar = convert_quaternion((w, x, y, z))
        assert np.allclose((o.w, o.x, o.y, o.z), scalar.quaternion, atol=1e-15, rtol=0)
        assert np.allclose(euler[i], np.degrees(scalar.euler), atol=1e-12, rtol=0)
        assert np.allclose(rotvec[i], scalar.rotation_vector, atol=1e-14, rtol=0)

    statuses = singularity[0].status
    assert singularity[0].header == msg.header
    assert [s.hardware_id for s in statuses] == ['cam[21]', 'cam[22]', 'cam[23]', 'cam[24]']
    assert statuses[2].level == b'\x02'
    counters = node.channel().counters
    assert counters.received == len(orientations)
    assert counters.converted == len(orientations) - 1
    assert counters.rejected['zero_norm'] == 1


def test_node_pose_array_rejects_nothing_silently(ros_context: Any, ros_executor: Any) -> None:
    from support.ros import Harness

    node = ConverterNode(context=ros_context, namespace='/pb', parameter_overrides=[
        Parameter('input_type', value='pose_array')])
    ros_executor.add_node(node)
    harness = Harness(ros_executor, ros_context)
    publisher = harness.publisher(PoseArray, '/pb/input')
    quaternions = harness.collect(PoseArray, '/pb/rot_convert/quaternions')
    singularity = harness.collect(DiagnosticArray, '/pb/rot_convert/singularity')
    harness.wait_matched()
    publisher.publish(make_pose_array([(float('nan'), 0.0, 0.0, 1.0)] * 3, frame_id='x'))
    publisher.publish(make_pose_array([]))
    assert harness.spin_until(lambda: len(quaternions) == 2 and singularity)
    assert len(quaternions[0].poses) == 3 and len(quaternions[1].poses) == 0
    assert all((p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w)
               == (0.0, 0.0, 0.0, 0.0) for p in quaternions[0].poses)
    assert all(math.isfinite(p.position.x) for p in quaternions[0].poses)
    assert [s.hardware_id for s in singularity[0].status] == ['x[0]', 'x[1]', 'x[2]']
    assert all(s.level == b'\x02' and 'non_finite' in s.message
               for s in singularity[0].status)
    assert node.channel().counters.rejected['non_finite'] == 3
    assert Level.ERROR == 2


# --- the executor parameter ----------------------------------------------------------------

def test_bad_executor_is_a_configuration_error(ros_context: Any) -> None:
    from rot_convert.node.params import ConfigurationError

    with pytest.raises(ConfigurationError, match='executor'):
        ConverterNode(context=ros_context, parameter_overrides=[
            Parameter('executor', value='threads')])


@pytest.mark.parametrize('kind', EXECUTORS)
def test_spin_delivers_messages_and_ends_on_shutdown(ros_context: Any, kind: str) -> None:
    """Spin in the main thread, publish from another, shut the context down: bounded."""
    import threading
    import time

    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rot_convert.node.runtime import spin

    node = ConverterNode(context=ros_context, namespace='/ex', parameter_overrides=[
        Parameter('input_type', value='pose_array'), Parameter('executor', value=kind),
        Parameter('input_qos', value='reliable')])
    assert node.executor_kind == kind
    feeder = rclpy.create_node('feeder', context=ros_context)
    publisher = feeder.create_publisher(PoseArray, '/ex/input', 10)
    msg = make_pose_array(random_orientations(4))
    received = node.channel().counters

    def feed() -> None:
        deadline = time.monotonic() + 10.0
        while time.monotonic() < deadline and received.converted < 40:
            publisher.publish(msg)
            time.sleep(0.02)
        rclpy.try_shutdown(context=ros_context)

    thread = threading.Thread(target=feed, daemon=True)
    thread.start()
    started = time.monotonic()
    try:
        spin(node, kind)
    except ExternalShutdownException:
        pass    # what every executor raises once the context is shut down (spin_node's case)
    finally:
        thread.join(5.0)
        node.destroy_node()
        feeder.destroy_node()
    assert time.monotonic() - started < 12.0
    assert received.converted >= 40
