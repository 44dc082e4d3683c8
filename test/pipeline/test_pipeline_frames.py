"""
Frame corrections through the one pipeline of the node and the bag, with no DDS.

For every input type, with random world and body frames and mountings, the outputs are the
orientation ``R_out = W R_in B`` that scipy composes from the frames' axes as written in
docs/frames.md; singularity reports are those of the output orientation;
``output_world_frame_id`` and ``output_frame_id`` replace the frame_id the header names (a
world; the body for Imu); the ``imu`` output republishes a whole Imu with its
vectors and covariances rotated, keeps the REP 145 flags, and is published for an Imu
without orientation; a non-finite Imu vector is rejected (``non_finite``) and counted.
"""

import math
from types import SimpleNamespace
from typing import Any, List

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import cdr
from rot_convert.cdr import SINGLE_INPUT_TYPES
from rot_convert.core.frames import frame_correction
from rot_convert.core.stream import StreamOptions
from rot_convert.node.params import PARAMETERS
from rot_convert.node.params import SETTINGS_PARAMETERS
from rot_convert.node.settings import settings_from_values
from rot_convert.pipeline.pose_array import ArrayPipeline
from rot_convert.pipeline.single import SinglePipeline
from rot_convert.pipeline.status import describe_frames
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from support.raw_path import make_message

SETTINGS = settings(max_examples=60, deadline=None, derandomize=True,
                    suppress_health_check=[HealthCheck.too_slow])
OUTPUTS = ('quaternion', 'euler', 'axis_angle', 'matrix', 'imu')

#: The world frames' x, y, z axes in ENU coordinates, as docs/frames.md draws them.
EAST, NORTH, UP = (1, 0, 0), (0, 1, 0), (0, 0, 1)
WEST, DOWN = (-1, 0, 0), (0, 0, -1)
WORLD = {'enu': (EAST, NORTH, UP), 'ned': (NORTH, EAST, DOWN), 'nwu': (NORTH, WEST, UP)}
#: The body frames' x, y, z axes in FLU coordinates (columns).
BODY = {'flu': np.eye(3), 'frd': np.diag([1.0, -1.0, -1.0])}   # forward, right, down

unit_xyzw = st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4).filter(
    lambda q: 0.2 < math.sqrt(sum(c * c for c in q)))
mountings = st.lists(st.one_of(st.sampled_from((0.0, 90.0, -90.0, 180.0)),
                               st.floats(-360.0, 360.0)), min_size=3, max_size=3)


def world_matrix(name: str) -> np.ndarray:
    """Return W: the world frame's axes as columns, so W takes its coordinates to ENU."""
    return np.array(WORLD[name], dtype=float).T


def vector_matrix(body: str, mounting: List[float]) -> np.ndarray:
    """Return A = M F: input-body vectors in the output body frame."""
    return Rotation.from_euler('xyz', mounting, degrees=True).as_matrix() @ BODY[body]


def expected_rotation(world: str, body: str, mounting: List[float], r_in: np.ndarray) -> Any:
    """Return R_out = W R_in B with B = A^T, from scipy's matrices."""
    return world_matrix(world) @ r_in @ vector_matrix(body, mounting).T


def frame_settings(world: str = 'enu', body: str = 'flu', mounting: Any = (0.0, 0.0, 0.0),
                   **stream: Any) -> Any:
    """Return what the pipeline reads of the settings, with a frame correction."""
    correction = frame_correction(world, body, mounting)
    return SimpleNamespace(
        stream=StreamOptions(frames=None if correction.is_identity else correction, **stream),
        outputs=frozenset(OUTPUTS))


def pipeline(input_type: str, output_frame_id: str = '',
             output_world_frame_id: str = '') -> SinglePipeline:
    """Return a pipeline whose targets are the output names."""
    return SinglePipeline(input_type, {name: name for name in OUTPUTS + ('singularity',)},
                          '<node>: singularity', lambda data: data,
                          output_frame_id=output_frame_id,
                          output_world_frame_id=output_world_frame_id)


def published(out: List[Any]) -> dict:
    """Return the publications by name, deserialized through rclpy."""
    from support.typed import _msg_type_of
    types = {'quaternion': 'geometry_msgs/msg/QuaternionStamped',
             'euler': 'geometry_msgs/msg/Vector3Stamped',
             'axis_angle': 'geometry_msgs/msg/Vector3Stamped',
             'matrix': 'std_msgs/msg/Float64MultiArray', 'imu': 'sensor_msgs/msg/Imu',
             'singularity': 'diagnostic_msgs/msg/DiagnosticArray',
             'quaternions': 'geometry_msgs/msg/PoseArray'}
    return {name: deserialize_message(data, _msg_type_of(types[name])) for name, data in out}


def input_values(input_type: str, r_in: Rotation) -> Any:
    """Return the values of ``input_type`` that carry the orientation ``r_in``."""
    kind = cdr.INPUTS[input_type].kind
    if kind == 'euler':
        return tuple(r_in.as_euler('xyz'))
    if kind == 'axis_angle':
        return tuple(r_in.as_rotvec())
    if kind == 'matrix':
        return (r_in.as_matrix().ravel().tolist(), 0)
    return tuple(r_in.as_quat())


def quaternion_of(msg: Any) -> Rotation:
    q = msg.quaternion
    return Rotation.from_quat([q.x, q.y, q.z, q.w])


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_every_input_type_is_corrected_as_scipy_composes_the_frames(input_type: str) -> None:
    under_test = pipeline(input_type)

    @SETTINGS
    @given(xyzw=unit_xyzw, world=st.sampled_from(sorted(WORLD)),
           body=st.sampled_from(sorted(BODY)), mounting=mountings)
    def check(xyzw: List[float], world: str, body: str, mounting: List[float]) -> None:
        r_in = Rotation.from_quat(xyzw)
        msg = make_message(input_type, input_values(input_type, r_in), 3, 4, 'imu_link')
        out = published(under_test.process(serialize_message(msg),
                                           frame_settings(world, body, mounting),
                                           lambda: cdr.header_bytes(3, 4, 'm')))
        want = expected_rotation(world, body, mounting, r_in.as_matrix())
        got = quaternion_of(out['quaternion']).as_matrix()
        assert np.abs(got - want).max() < 1e-12
        assert np.abs(np.array(out['matrix'].data).reshape(3, 3) - want).max() < 1e-12
        a = out['axis_angle'].vector
        assert np.abs(Rotation.from_rotvec([a.x, a.y, a.z]).as_matrix() - want).max() < 1e-9

    check()


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_the_singularity_report_is_of_the_output_orientation(input_type: str) -> None:
    # The output is pitched 90 degrees (gimbal lock of xyz); the input, of a sensor mounted
    # pitched 90 degrees, is not.
    want = Rotation.from_euler('xyz', [0.0, 90.0, 0.0], degrees=True).as_matrix()
    w, a = world_matrix('ned'), vector_matrix('frd', [0.0, 90.0, 0.0])
    r_in = Rotation.from_matrix(w.T @ want @ a)
    assert abs(r_in.as_euler('xyz', degrees=True)[1]) < 80.0
    msg = make_message(input_type, input_values(input_type, r_in), 0, 0, 'imu_link')
    out = published(pipeline(input_type).process(
        serialize_message(msg), frame_settings('ned', 'frd', (0.0, 90.0, 0.0)),
        lambda: cdr.header_bytes(0, 0, 'm')))
    assert 'gimbal lock' in out['singularity'].status[0].message
    assert abs(out['euler'].vector.y - math.pi / 2) < 1e-6


@pytest.mark.parametrize('input_type', SINGLE_INPUT_TYPES)
def test_the_output_frame_ids_replace_the_frame_id_the_header_names(input_type: str) -> None:
    # An Imu's header names its body (output_frame_id); every other type's the world.
    msg = make_message(input_type, input_values(input_type, Rotation.from_euler(
        'xyz', [0.0, 89.9, 0.0], degrees=True)), 17, 18, 'imu_link')
    out = published(pipeline(input_type, 'base_link', 'odom').process(
        serialize_message(msg), frame_settings('ned', 'frd', (0.0, 0.0, 0.0)),
        lambda: cdr.header_bytes(17, 18, 'matrix_frame')))
    assert {'quaternion', 'euler', 'axis_angle', 'singularity'} <= set(out)
    want_id = 'base_link' if input_type == 'imu' else 'odom'
    for name, message in out.items():
        if hasattr(message, 'header'):
            assert message.header.frame_id == want_id, name
            assert (message.header.stamp.sec, message.header.stamp.nanosec) == (17, 18)
    # The status names the sensor: its hardware_id is the input's frame_id (README).
    want = 'matrix_frame' if input_type == 'matrix' else 'imu_link'
    assert out['singularity'].status[0].hardware_id == want


def test_a_rejected_input_keeps_its_frame_id_as_hardware_id() -> None:
    msg = make_message('quaternion', (0.0, 0.0, 0.0, 0.0), 3, 4, 'imu_link')
    out = published(pipeline('quaternion', 'base_link', 'odom').process(
        serialize_message(msg), frame_settings('ned', 'frd'), lambda: b''))
    array = out['singularity']
    assert array.header.frame_id == 'odom'
    assert array.status[0].level == b'\x02'
    assert array.status[0].hardware_id == 'imu_link'


def test_a_pose_array_status_names_the_input_frame_and_index() -> None:
    from geometry_msgs.msg import Pose
    from geometry_msgs.msg import PoseArray
    array = PoseArray()
    array.header.frame_id = 'camera'
    array.poses = [Pose(), Pose()]
    array.poses[1].orientation.w = 0.0      # the zero quaternion: rejected
    batch = ArrayPipeline({'quaternions': 'quaternions', 'euler_array': 'euler_array',
                           'axis_angle_array': 'axis_angle_array',
                           'singularity': 'singularity'}, '<node>: singularity',
                          lambda data: data, output_world_frame_id='odom')
    out = batch.process(serialize_message(array), frame_settings())
    out = published([p for p in out if p[0] == 'singularity'])
    assert out['singularity'].header.frame_id == 'odom'
    assert [s.hardware_id for s in out['singularity'].status] == ['camera[1]']


def test_a_pose_array_is_corrected_element_by_element_as_the_scalar_path() -> None:
    rng = np.random.default_rng(7)
    poses = Rotation.random(6, random_state=11)
    chosen = frame_settings('nwu', 'frd', (10.0, -20.0, 30.0))
    msg = make_message('pose', (0.0, 0.0, 0.0, 1.0), 5, 6, 'map')
    from geometry_msgs.msg import Pose
    from geometry_msgs.msg import PoseArray
    array = PoseArray(header=msg.header)
    for q in poses.as_quat():
        pose = Pose()
        pose.position.x, pose.position.y, pose.position.z = rng.normal(size=3)
        pose.orientation.x, pose.orientation.y, pose.orientation.z, pose.orientation.w = q
        array.poses.append(pose)
    batch = ArrayPipeline({'quaternions': 'quaternions', 'euler_array': 'euler_array',
                           'axis_angle_array': 'axis_angle_array',
                           'singularity': 'singularity'}, '<node>: singularity',
                          lambda data: data, output_world_frame_id='odom')
    out = published([p for p in batch.process(serialize_message(array), chosen)
                     if p[0] in ('quaternions', 'singularity')])
    assert out['quaternions'].header.frame_id == 'odom'
    assert out['quaternions'].header.stamp.sec == 5
    for i, pose in enumerate(out['quaternions'].poses):
        scalar = published(pipeline('pose').process(serialize_message(make_message(
            'pose', tuple(poses.as_quat()[i]), 5, 6, 'map')), chosen, lambda: b''))
        want = scalar['quaternion'].quaternion
        o = pose.orientation
        assert max(abs(o.x - want.x), abs(o.y - want.y), abs(o.z - want.z),
                   abs(o.w - want.w)) < 1e-12
        p = array.poses[i].position     # in the header's world frame: W p
        assert np.allclose([pose.position.x, pose.position.y, pose.position.z],
                           world_matrix('nwu') @ [p.x, p.y, p.z], rtol=0, atol=1e-15)


# --- the imu output ---------------------------------------------------------------------

def imu_message(xyzw: Any = (0.0, 0.0, 0.0, 1.0), gyro: Any = (0.0, 0.0, 0.0),
                accel: Any = (0.0, 0.0, -9.81), frame_id: str = 'imu_link') -> Imu:
    msg = Imu()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 34
    msg.header.frame_id = frame_id
    o = msg.orientation
    o.x, o.y, o.z, o.w = xyzw
    v = msg.angular_velocity
    v.x, v.y, v.z = gyro
    a = msg.linear_acceleration
    a.x, a.y, a.z = accel
    return msg


def imu_out(msg: Imu, world: str = 'ned', body: str = 'frd', mounting: Any = (0.0, 0.0, 0.0),
            output_frame_id: str = '', under_test: Any = None) -> dict:
    under_test = under_test or pipeline('imu', output_frame_id)
    return published(under_test.process(serialize_message(msg),
                                        frame_settings(world, body, mounting), lambda: b''))


def xyz(v: Any) -> tuple:
    return (v.x, v.y, v.z)


def test_a_level_ned_frd_imu_heading_north_is_yaw_90_at_rest_plus_g_in_flu() -> None:
    out = imu_out(imu_message(gyro=(0.0, 0.0, 0.1)))
    imu = out['imu']
    o = imu.orientation
    h = math.sqrt(0.5)
    assert (o.x, o.y, o.z, o.w) == (0.0, 0.0, h, h) or (
        max(abs(o.x), abs(o.y), abs(o.z - h), abs(o.w - h)) < 1e-15)
    assert xyz(imu.linear_acceleration) == (0.0, 0.0, 9.81)     # specific force up in FLU
    assert xyz(imu.angular_velocity) == (0.0, 0.0, -0.1)        # turning right
    assert imu.header.frame_id == 'imu_link'
    assert (imu.header.stamp.sec, imu.header.stamp.nanosec) == (12, 34)
    roll, pitch, yaw = xyz(out['euler'].vector)
    assert abs(roll) < 1e-15 and abs(pitch) < 1e-15 and abs(yaw - math.pi / 2) < 1e-15


@SETTINGS
@given(xyzw=unit_xyzw, world=st.sampled_from(sorted(WORLD)),
       body=st.sampled_from(sorted(BODY)), mounting=mountings,
       gyro=st.lists(st.floats(-10.0, 10.0), min_size=3, max_size=3),
       accel=st.lists(st.floats(-50.0, 50.0), min_size=3, max_size=3),
       seed=st.integers(0, 2 ** 16))
def test_imu_vectors_and_covariances_are_rotated_as_scipy_rotates_them(
        xyzw: List[float], world: str, body: str, mounting: List[float], gyro: List[float],
        accel: List[float], seed: int) -> None:
    xyzw = list(Rotation.from_quat(xyzw).as_quat())      # a unit quaternion
    msg = imu_message(xyzw, gyro, accel)
    rng = np.random.default_rng(seed)
    covariances = []
    for name in ('orientation_covariance', 'angular_velocity_covariance',
                 'linear_acceleration_covariance'):
        root = rng.normal(size=(3, 3))
        covariance = root @ root.T
        setattr(msg, name, covariance.ravel())
        covariances.append(covariance)
    imu = imu_out(msg, world, body, mounting, 'base_link')['imu']
    a = vector_matrix(body, mounting)
    assert np.abs(np.array(xyz(imu.angular_velocity)) - a @ gyro).max() < 1e-12
    assert np.abs(np.array(xyz(imu.linear_acceleration)) - a @ accel).max() < 1e-12
    for name, covariance in zip(('orientation_covariance', 'angular_velocity_covariance',
                                 'linear_acceleration_covariance'), covariances):
        got = np.array(getattr(imu, name)).reshape(3, 3)
        assert np.abs(got - a @ covariance @ a.T).max() < 1e-12 * (1 + np.abs(covariance).max())
    q = imu.orientation
    want = expected_rotation(world, body, mounting, Rotation.from_quat(xyzw).as_matrix())
    assert np.abs(Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix() - want).max() < 1e-12
    assert imu.header.frame_id == 'base_link'


def test_a_covariance_flagged_unknown_keeps_its_flag() -> None:
    msg = imu_message(gyro=(0.1, 0.2, 0.3))
    msg.angular_velocity_covariance[0] = -1.0
    msg.angular_velocity_covariance[4] = 5.0        # not read when flagged (REP 145)
    msg.linear_acceleration_covariance = [1.0, 0, 0, 0, 2.0, 0, 0, 0, 3.0]
    imu = imu_out(msg, 'ned', 'frd', (0.0, 0.0, 90.0))['imu']
    assert list(imu.angular_velocity_covariance) == list(msg.angular_velocity_covariance)
    # FRD then a quarter turn about z: x <- -y and y <- x of the FLU axes, so the
    # variances of x and y swap.
    assert list(np.diag(np.array(imu.linear_acceleration_covariance).reshape(3, 3))) == [
        2.0, 1.0, 3.0]


def test_an_imu_without_orientation_is_republished_with_its_vectors_rotated() -> None:
    msg = imu_message((0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.1))
    msg.orientation_covariance[0] = -1.0
    under_test = pipeline('imu', 'base_link')
    out = imu_out(msg, under_test=under_test)
    assert set(out) == {'imu'}                      # the other outputs are skipped
    imu = out['imu']
    assert imu.orientation_covariance[0] == -1.0
    assert xyz(imu.orientation) + (imu.orientation.w,) == (0.0, 0.0, 0.0, 0.0)
    assert xyz(imu.angular_velocity) == (0.0, 0.0, -0.1)
    assert xyz(imu.linear_acceleration) == (0.0, 0.0, 9.81)
    assert imu.header.frame_id == 'base_link'
    assert under_test.counts.skipped_no_orientation == 1
    assert under_test.counts.converted == 0


@pytest.mark.parametrize('field', ['angular_velocity', 'linear_acceleration'])
def test_a_non_finite_imu_vector_is_rejected_and_counted(field: str) -> None:
    msg = imu_message()
    setattr(getattr(msg, field), 'y', math.nan)
    under_test = pipeline('imu')
    out = imu_out(msg, under_test=under_test)
    assert set(out) == {'singularity'}
    status = out['singularity'].status[0]
    assert status.message.startswith('input rejected (non_finite):') and field in status.message
    assert under_test.counts.rejected['non_finite'] == 1
    assert under_test.counts.received == 1


def test_without_imu_in_outputs_an_imu_input_publishes_no_imu() -> None:
    chosen = frame_settings('ned', 'frd')
    chosen.outputs = frozenset(('quaternion',))
    out = pipeline('imu').process(serialize_message(imu_message()), chosen, lambda: b'')
    assert [name for name, _ in out] == ['quaternion']


def test_the_default_settings_carry_no_correction() -> None:
    # The default path: StreamOptions.frames is None, so the core adds no arithmetic.
    values = {name: PARAMETERS[name][0] for name in SETTINGS_PARAMETERS}
    assert settings_from_values(values).stream.frames is None
    ned = settings_from_values(dict(values, input_world_frame='ned'))
    assert ned.stream.frames is not None and ned.stream.frames.world_frame == 'ned'
    assert ned.frames() == 'input NED/FLU, mounting rpy (0, 0, 0) deg -> output ENU/FLU'


# --- the worked example of docs/frames.md -----------------------------------------------

def readme_number(value: float, digits: int) -> str:
    """Write a number as docs/frames.md's table does: fixed digits, a true minus sign."""
    text = f'{value:.{digits}f}'
    return '\u2212' + text[1:] if text.startswith('-') else text


def test_the_docs_px4_example_is_what_the_pipeline_publishes() -> None:
    from support.ros import ROOT
    page = (ROOT / 'docs' / 'frames.md').read_text()
    example = page[page.index('**Worked example: PX4 in, robot_localization out.**'):]
    example = example[:example.index('\n## ')]
    # At rest, heading east, nose up 5 degrees, right wing 2 degrees down, in NED/FRD.
    q_in = Rotation.from_euler('xyz', [2.0, 5.0, 90.0], degrees=True).as_quat()
    assert '(' + ', '.join(readme_number(c, 6) for c in q_in) + ')' in example
    msg = imu_message(tuple(q_in), (0.01, 0.02, 0.1), (0.855, -0.3411, -9.7667), 'imu_link')
    msg.angular_velocity_covariance = [4e-4, 1e-4, 0, 1e-4, 4e-4, 0, 0, 0, 9e-4]
    msg.orientation_covariance = [1e-4, 0, 2e-5, 0, 1e-4, 0, 2e-5, 0, 4e-4]
    msg.linear_acceleration_covariance = [-1.0, 0, 0, 0, 0, 0, 0, 0, 0]
    under_test = pipeline('imu', 'base_link')
    chosen = frame_settings('ned', 'frd', angle_unit='deg')
    out = published(under_test.process(serialize_message(msg), chosen, lambda: b''))
    imu, euler = out['imu'], out['euler'].vector
    o = imu.orientation
    assert '(' + ', '.join(readme_number(c, 6) for c in (o.x, o.y, o.z, o.w)) + ')' in example
    assert [round(a, 9) for a in (euler.x, euler.y, euler.z)] == [2.0, -5.0, 0.0]
    assert '(2\u00b0, \u22125\u00b0, 0\u00b0)' in example
    assert xyz(imu.angular_velocity) == (0.01, -0.02, -0.1)
    assert '(0.01, \u22120.02, \u22120.1)' in example
    assert xyz(imu.linear_acceleration) == (0.855, 0.3411, 9.7667)
    assert '(0.855, 0.3411, 9.7667)' in example
    assert list(imu.angular_velocity_covariance) == [4e-4, -1e-4, 0, -1e-4, 4e-4, 0, 0, 0, 9e-4]
    assert '[4e-4, \u22121e-4, 0, \u22121e-4, 4e-4, 0, 0, 0, 9e-4]' in example
    assert list(imu.orientation_covariance) == [1e-4, 0, -2e-5, 0, 1e-4, 0, -2e-5, 0, 4e-4]
    assert '[1e-4, 0, \u22122e-5, 0, 1e-4, 0, \u22122e-5, 0, 4e-4]' in example
    assert list(imu.linear_acceleration_covariance) == [-1.0] + [0.0] * 8
    assert imu.header.frame_id == 'base_link'
    words = describe_frames(frame_correction('ned', 'frd'), 'imu', 'base_link')
    assert ' '.join(words.split()) in ' '.join(example.replace('`', '').split())
