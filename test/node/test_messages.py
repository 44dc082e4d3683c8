"""
The message boundary (message -> core -> message) and the diagnostics helpers, with no DDS.

Every ``input_type`` is read, converted and compared with :mod:`rot_convert.core` and scipy;
the x, y, z, w <-> w, x, y, z reorder, header passthrough, builders and bad input are
checked, as are the rate meter and the counters of :mod:`rot_convert.node.diagnostics`.
"""

import math
from types import SimpleNamespace

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import PoseWithCovarianceStamped
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import TransformStamped
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
import pytest
from rot_convert.core.convert import convert_matrix
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.errors import RotationError
from rot_convert.core.report import Level
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import StreamOptions
from rot_convert.node.diagnostics import ConversionCounters
from rot_convert.node.diagnostics import RateMeter
from rot_convert.node.diagnostics import TaskStatus
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from support import typed as messages

QUATERNION_TYPES = ('quaternion', 'imu', 'pose', 'pose_with_covariance', 'odometry',
                    'transform')

#: A rotation with four distinct quaternion components, far from every singularity.
ROTATION = Rotation.from_euler('xyz', [0.3, -0.4, 1.1])
HEADER = Header(stamp=Time(sec=12, nanosec=345), frame_id='imu_link')


def ros_quaternion_msg(input_type: str, xyzw, header: Header = HEADER):
    """Return a message of a quaternion-carrying ``input_type`` with ``xyzw``."""
    q = messages.QuaternionMsg(x=xyzw[0], y=xyzw[1], z=xyzw[2], w=xyzw[3])
    if input_type == 'quaternion':
        return QuaternionStamped(header=header, quaternion=q)
    if input_type == 'imu':
        return Imu(header=header, orientation=q)
    if input_type == 'pose':
        msg = PoseStamped(header=header)
        msg.pose.orientation = q
        return msg
    if input_type == 'pose_with_covariance':
        msg = PoseWithCovarianceStamped(header=header)
        msg.pose.pose.orientation = q
        return msg
    if input_type == 'odometry':
        msg = Odometry(header=header)
        msg.pose.pose.orientation = q
        return msg
    msg = TransformStamped(header=header)
    msg.transform.rotation = q
    return msg


def assert_same_rotation(q_wxyz, rotation: Rotation, tol: float = 1e-12) -> None:
    """Assert that a core quaternion (w, x, y, z) is ``rotation`` up to sign."""
    x, y, z, w = rotation.as_quat()
    dot = abs(q_wxyz[0] * w + q_wxyz[1] * x + q_wxyz[2] * y + q_wxyz[3] * z)
    assert dot == pytest.approx(1.0, abs=tol)


@pytest.mark.parametrize('input_type', QUATERNION_TYPES)
def test_quaternion_inputs_reorder_and_convert(input_type: str) -> None:
    xyzw = ROTATION.as_quat()
    msg = ros_quaternion_msg(input_type, xyzw)
    assert isinstance(msg, messages.INPUTS[input_type].msg_type)
    assert messages.INPUTS[input_type].extract(msg) == (xyzw[3], xyzw[0], xyzw[1], xyzw[2])
    conversion = messages.convert_message(msg, input_type)
    assert conversion == convert_quaternion((xyzw[3], xyzw[0], xyzw[1], xyzw[2]))
    assert conversion.euler == pytest.approx(tuple(ROTATION.as_euler('xyz')), abs=1e-12)
    assert conversion.rotation_vector == pytest.approx(tuple(ROTATION.as_rotvec()), abs=1e-12)
    out = messages.quaternion_stamped(msg.header, conversion.quaternion)
    assert out.header is msg.header
    back = (out.quaternion.x, out.quaternion.y, out.quaternion.z, out.quaternion.w)
    assert back == pytest.approx(tuple(xyzw), abs=1e-15)


def test_reorder_is_not_a_no_op() -> None:
    # 90 degrees about x: ROS (x, y, z, w) = (s, 0, 0, s). Read as w, x, y, z by mistake it
    # would be a rotation about nothing like x.
    s = math.sqrt(0.5)
    conversion = messages.convert_message(ros_quaternion_msg('quaternion', (s, 0, 0, s)),
                                          'quaternion')
    assert conversion.euler == pytest.approx((math.pi / 2, 0.0, 0.0), abs=1e-15)
    assert messages.quaternion_from_msg(messages.quaternion_to_msg((1.0, 2.0, 3.0, 4.0))) == (
        1.0, 2.0, 3.0, 4.0)
    msg = messages.quaternion_to_msg((1.0, 2.0, 3.0, 4.0))
    assert (msg.x, msg.y, msg.z, msg.w) == (2.0, 3.0, 4.0, 1.0)


@pytest.mark.parametrize('sequence', ['xyz', 'ZYX', 'zyz', 'XZX', 'rpy'])
@pytest.mark.parametrize('unit', ['rad', 'deg'])
def test_euler_input(sequence: str, unit: str) -> None:
    scipy_seq = 'xyz' if sequence == 'rpy' else sequence
    angles = ROTATION.as_euler(scipy_seq)
    given = [math.degrees(a) for a in angles] if unit == 'deg' else list(angles)
    msg = messages.vector3_stamped(HEADER, given)
    conversion = messages.convert_message(
        msg, 'euler', StreamOptions(sequence=sequence, angle_unit=unit))
    assert_same_rotation(conversion.quaternion, ROTATION)
    assert conversion.euler == pytest.approx(tuple(angles), abs=1e-12)
    out = euler_in_unit(conversion.euler, unit)
    assert out == pytest.approx(tuple(given), abs=1e-10)


def test_axis_angle_input() -> None:
    msg = messages.vector3_stamped(HEADER, ROTATION.as_rotvec())
    conversion = messages.convert_message(msg, 'axis_angle')
    assert_same_rotation(conversion.quaternion, ROTATION)
    assert conversion.angle == pytest.approx(ROTATION.magnitude(), abs=1e-14)
    out = messages.vector3_stamped(msg.header, conversion.rotation_vector)
    assert out.header is msg.header
    assert (out.vector.x, out.vector.y, out.vector.z) == pytest.approx(
        tuple(ROTATION.as_rotvec()), abs=1e-14)


def test_matrix_input_is_row_major() -> None:
    R = ROTATION.as_matrix()
    msg = Float64MultiArray(data=[float(v) for v in R.reshape(-1)])   # numpy: row-major
    conversion = messages.convert_message(msg, 'matrix')
    assert conversion == convert_matrix(tuple(tuple(row) for row in R))
    assert conversion.euler == pytest.approx(tuple(ROTATION.as_euler('xyz')), abs=1e-12)
    # The transpose is the inverse rotation: reading column-major would be caught here.
    assert not conversion.euler == pytest.approx(
        tuple(ROTATION.inv().as_euler('xyz')), abs=1e-3)
    out = messages.matrix_multiarray(conversion.matrix)
    assert [d.size for d in out.layout.dim] == [3, 3]
    assert [d.stride for d in out.layout.dim] == [9, 3]
    assert [d.label for d in out.layout.dim] == ['rows', 'cols']
    assert list(out.data) == pytest.approx(list(R.reshape(-1)), abs=1e-14)


def test_matrix_data_offset_and_wrong_length() -> None:
    R = ROTATION.as_matrix()
    msg = Float64MultiArray(data=[7.0, 7.0] + [float(v) for v in R.reshape(-1)])
    msg.layout.data_offset = 2
    assert messages.convert_message(msg, 'matrix').euler == pytest.approx(
        tuple(ROTATION.as_euler('xyz')), abs=1e-12)
    for data in ([], [1.0] * 8, [1.0] * 10, [1.0] * 16):
        with pytest.raises(RotationError, match='9 row-major values, got') as info:
            messages.convert_message(Float64MultiArray(data=data), 'matrix')
        assert info.value.reason == 'shape'


@pytest.mark.parametrize('input_type,msg,reason', [
    ('quaternion', ros_quaternion_msg('quaternion', (0.0, 0.0, 0.0, 0.0)), 'zero_norm'),
    ('pose', ros_quaternion_msg('pose', (math.nan, 0.0, 0.0, 1.0)), 'non_finite'),
    ('transform', ros_quaternion_msg('transform', (0.0, 0.0, 0.0, 1.5)), 'norm_error'),
    ('imu', ros_quaternion_msg('imu', (math.inf, 0.0, 0.0, 1.0)), 'non_finite'),
    ('euler', messages.vector3_stamped(HEADER, (0.0, math.nan, 0.0)), 'non_finite'),
    ('axis_angle', messages.vector3_stamped(HEADER, (0.0, 0.0, -math.inf)), 'non_finite'),
    ('matrix', Float64MultiArray(data=[1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0]), 'determinant'),
    ('matrix', Float64MultiArray(data=[1.0, 0.5, 0, 0, 1.0, 0, 0, 0, 1.0]), 'orthonormality'),
    ('matrix', Float64MultiArray(data=[1.0, 0, 0, 0, math.nan, 0, 0, 0, 1.0]), 'non_finite'),
])
def test_bad_inputs_raise_with_reason(input_type: str, msg: object, reason: str) -> None:
    with pytest.raises(RotationError) as info:
        messages.convert_message(msg, input_type)
    assert info.value.reason == reason
    status = messages.rejected_status('rot_convert: singularity', 'imu_link', info.value,
                                      input_type)
    assert status.level == DiagnosticStatus.ERROR
    assert status.message.startswith(f'input rejected ({reason}): ')
    values = {kv.key: kv.value for kv in status.values}
    assert values['reason'] == reason and values['input_type'] == input_type


def test_imu_without_orientation() -> None:
    msg = Imu()
    assert messages.imu_has_orientation(msg)
    msg.orientation_covariance[0] = -1.0
    assert not messages.imu_has_orientation(msg)


def test_slightly_non_unit_quaternion_is_normalised() -> None:
    x, y, z, w = ROTATION.as_quat() * (1.0 + 1e-4)
    conversion = messages.convert_message(ros_quaternion_msg('odometry', (x, y, z, w)),
                                          'odometry')
    assert conversion.report.normalised and conversion.report.level == Level.WARN
    assert math.fsum(c * c for c in conversion.quaternion) == pytest.approx(1.0, abs=1e-15)


def test_singularity_status_near_gimbal_lock() -> None:
    rotation = Rotation.from_euler('xyz', [0.2, math.pi / 2 - 1e-3, 0.1])
    x, y, z, w = rotation.as_quat()
    conversion = messages.convert_message(ros_quaternion_msg('quaternion', (x, y, z, w)),
                                          'quaternion')
    report = conversion.report
    assert report.near_gimbal_lock and report.level == Level.WARN
    status = messages.singularity_status('rot_convert: singularity', 'imu_link', report,
                                         'quaternion')
    assert status.level == DiagnosticStatus.WARN
    assert 'gimbal lock' in status.message
    assert status.name == 'rot_convert: singularity' and status.hardware_id == 'imu_link'
    values = {kv.key: kv.value for kv in status.values}
    assert float(values['gimbal_margin_rad']) == report.gimbal_margin
    assert values['near_gimbal_lock'] == 'True' and values['sequence'] == 'xyz'
    array = messages.diagnostic_array(HEADER, status)
    assert array.header is HEADER and array.status == [status]
    assert messages.level_byte(Level.ERROR) == DiagnosticStatus.ERROR


def test_singularity_status_near_pi() -> None:
    conversion = messages.convert_message(
        messages.vector3_stamped(HEADER, (0.0, 0.0, math.pi - 1e-4)), 'axis_angle')
    status = messages.singularity_status('n: singularity', '', conversion.report, 'axis_angle')
    assert status.level == DiagnosticStatus.WARN
    assert 'pi' in status.message


def test_builders_copy_header_unchanged() -> None:
    out = messages.vector3_stamped(HEADER, (1.0, 2.0, 3.0))
    assert out.header.stamp == Time(sec=12, nanosec=345) and out.header.frame_id == 'imu_link'
    assert isinstance(out, Vector3Stamped)


# --- diagnostics helpers -------------------------------------------------------------------

class FakeClock:
    """A clock whose time the test sets."""

    def __init__(self) -> None:
        self.ns = 0

    def now(self) -> SimpleNamespace:
        return SimpleNamespace(nanoseconds=self.ns)


def test_rate_meter_never_divides_by_zero() -> None:
    clock = FakeClock()
    meter = RateMeter(clock, window=3)
    assert meter.sample(0) is None
    assert meter.sample(10) is None         # time stands still (paused sim time)
    clock.ns = 1_000_000_000
    assert meter.sample(30) == pytest.approx(30.0)
    clock.ns = 2_000_000_000
    assert meter.sample(50) == pytest.approx(25.0)
    clock.ns = 500_000_000                  # clock jumped back: the window restarts
    assert meter.sample(60) is None
    clock.ns = 1_500_000_000
    assert meter.sample(80) == pytest.approx(20.0)


def test_counters_fill_status() -> None:
    counters = ConversionCounters()
    counters.received = 4
    counters.record(convert_quaternion((1.0, 0.0, 0.0, 0.0)).report)   # at rest: near 0, OK
    x, y, z, w = Rotation.from_euler('xyz', [0.0, 1.5707, 0.0]).as_quat()
    counters.record(convert_quaternion((w, x, y, z)).report)
    counters.reject('zero_norm')
    counters.skipped_no_orientation += 1
    status = TaskStatus('rot_convert: conversion')
    counters.fill(status, 12.5)
    values = {kv.key: kv.value for kv in status.values}
    msg = status.to_msg()
    assert msg.level == DiagnosticStatus.ERROR
    assert 'rejected (zero_norm): 1' in msg.message and 'near gimbal lock: 1' in msg.message
    assert values['received'] == '4' and values['converted'] == '2'
    assert values['rejected zero_norm'] == '1' and values['rejected'] == '1'
    assert values['near gimbal lock'] == '1' and values['axis-angle near 0'] == '1'
    assert values['input rate (Hz)'] == '12.500'
    # The next period starts clean; the counts stay.
    status = TaskStatus('rot_convert: conversion')
    counters.fill(status, None)
    values = {kv.key: kv.value for kv in status.values}
    assert status.to_msg().level == DiagnosticStatus.OK
    assert values['input rate (Hz)'] == 'unknown' and values['rejected zero_norm'] == '1'
