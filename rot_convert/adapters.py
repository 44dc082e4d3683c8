"""
Translate between ROS messages and :mod:`rot_convert.core`, with no node involved.

This is the only place where the ROS quaternion order (x, y, z, w) meets the core's
(w, x, y, z). Everything here is a plain function of its arguments, so it can be tested
without DDS, and it is on the per-message path of the node, so it stays lean.

Input types (the ``input_type`` parameter of the node):

===================== =============================================== ======================
``input_type``        message                                         orientation taken from
===================== =============================================== ======================
quaternion            geometry_msgs/msg/QuaternionStamped             ``quaternion``
imu                   sensor_msgs/msg/Imu                             ``orientation``
pose                  geometry_msgs/msg/PoseStamped                   ``pose.orientation``
pose_with_covariance  geometry_msgs/msg/PoseWithCovarianceStamped     ``pose.pose.orientation``
odometry              nav_msgs/msg/Odometry                           ``pose.pose.orientation``
transform             geometry_msgs/msg/TransformStamped              ``transform.rotation``
euler                 geometry_msgs/msg/Vector3Stamped                x, y, z angles
axis_angle            geometry_msgs/msg/Vector3Stamped                rotation vector
matrix                std_msgs/msg/Float64MultiArray                  9 values, row-major
===================== =============================================== ======================
"""

import math
from typing import Any, Callable, NamedTuple, Optional, Sequence

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import PoseWithCovarianceStamped
from geometry_msgs.msg import Quaternion as QuaternionMsg
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import TransformStamped
from geometry_msgs.msg import Vector3
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rot_convert.core.convert import Conversion
from rot_convert.core.convert import convert_euler
from rot_convert.core.convert import convert_matrix
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.convert import convert_rotation_vector
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout

#: Output topic keys accepted by the ``outputs`` parameter, in publishing order.
OUTPUT_NAMES = ('quaternion', 'euler', 'axis_angle', 'matrix')

#: Angle units accepted by the ``angle_unit`` parameter.
ANGLE_UNITS = ('rad', 'deg')

_LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
}


def level_byte(level: Level) -> bytes:
    """Return the DiagnosticStatus level byte of a report level."""
    return _LEVEL_BYTES[level]


# --- input: message -> core value -------------------------------------------------------

def quaternion_from_msg(q: Any) -> tuple:
    """Return a geometry_msgs Quaternion (x, y, z, w) as a core tuple (w, x, y, z)."""
    return (q.w, q.x, q.y, q.z)


def quaternion_to_msg(q: Sequence[float]) -> QuaternionMsg:
    """Return a core quaternion (w, x, y, z) as a geometry_msgs Quaternion (x, y, z, w)."""
    return QuaternionMsg(x=q[1], y=q[2], z=q[3], w=q[0])


def imu_has_orientation(msg: Imu) -> bool:
    """Return False when an Imu message says it has no orientation (REP 145)."""
    return msg.orientation_covariance[0] != -1.0


def matrix_from_multiarray(msg: Float64MultiArray) -> tuple:
    """
    Return the 9 row-major values of a Float64MultiArray as three rows.

    ``layout.data_offset`` is honoured; anything but exactly 9 values after it is rejected
    with a :class:`RotationError` of reason ``shape``.
    """
    data = msg.data
    offset = msg.layout.data_offset
    count = len(data) - offset
    if count != 9:
        raise RotationError(
            f'expected a 3x3 matrix as 9 row-major values, got {max(count, 0)} values',
            'shape')
    d = data[offset:offset + 9]
    return ((d[0], d[1], d[2]), (d[3], d[4], d[5]), (d[6], d[7], d[8]))


class InputSpec(NamedTuple):
    """How one ``input_type`` is read: message class, core kind and value extractor."""

    msg_type: type
    kind: str               # 'quaternion', 'euler', 'rotation_vector' or 'matrix'
    extract: Callable[[Any], Any]
    has_header: bool


INPUTS = {
    'quaternion': InputSpec(
        QuaternionStamped, 'quaternion', lambda m: quaternion_from_msg(m.quaternion), True),
    'imu': InputSpec(Imu, 'quaternion', lambda m: quaternion_from_msg(m.orientation), True),
    'pose': InputSpec(
        PoseStamped, 'quaternion', lambda m: quaternion_from_msg(m.pose.orientation), True),
    'pose_with_covariance': InputSpec(
        PoseWithCovarianceStamped, 'quaternion',
        lambda m: quaternion_from_msg(m.pose.pose.orientation), True),
    'odometry': InputSpec(
        Odometry, 'quaternion', lambda m: quaternion_from_msg(m.pose.pose.orientation), True),
    'transform': InputSpec(
        TransformStamped, 'quaternion', lambda m: quaternion_from_msg(m.transform.rotation),
        True),
    'euler': InputSpec(Vector3Stamped, 'euler', lambda m: (m.vector.x, m.vector.y, m.vector.z),
                       True),
    'axis_angle': InputSpec(
        Vector3Stamped, 'rotation_vector', lambda m: (m.vector.x, m.vector.y, m.vector.z),
        True),
    'matrix': InputSpec(Float64MultiArray, 'matrix', matrix_from_multiarray, False),
}

#: The accepted values of the ``input_type`` parameter.
INPUT_TYPES = tuple(INPUTS)

_CONVERTERS = {
    'quaternion': convert_quaternion,
    'euler': convert_euler,
    'rotation_vector': convert_rotation_vector,
    'matrix': convert_matrix,
}


def convert_message(
    msg: Any,
    input_type: str,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[Quaternion] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    angle_unit: str = 'rad',
) -> Conversion:
    """
    Convert the orientation carried by ``msg`` (of type ``INPUTS[input_type].msg_type``).

    Euler input is read in ``angle_unit`` in ``sequence``. Raises :class:`RotationError`
    for input the core rejects. The Imu "no orientation" case is the caller's to check
    with :func:`imu_has_orientation` first.
    """
    spec = INPUTS[input_type]
    value = spec.extract(msg)
    if spec.kind == 'euler' and angle_unit == 'deg':
        value = (math.radians(value[0]), math.radians(value[1]), math.radians(value[2]))
    return _CONVERTERS[spec.kind](
        value, sequence=sequence, sign=sign, previous=previous, thresholds=thresholds)


# --- output: core value -> message ------------------------------------------------------

def quaternion_stamped(header: Header, q: Sequence[float]) -> QuaternionStamped:
    """Build the ``~/quaternion`` message."""
    return QuaternionStamped(header=header, quaternion=quaternion_to_msg(q))


def vector3_stamped(header: Header, v: Sequence[float]) -> Vector3Stamped:
    """Build a Vector3Stamped (``~/euler``, ``~/axis_angle``) from three floats."""
    return Vector3Stamped(header=header, vector=Vector3(x=v[0], y=v[1], z=v[2]))


def euler_in_unit(angles: Sequence[float], angle_unit: str) -> tuple:
    """Return Euler angles in radians converted to ``angle_unit``."""
    if angle_unit == 'deg':
        return (math.degrees(angles[0]), math.degrees(angles[1]), math.degrees(angles[2]))
    return tuple(angles)


_MATRIX_LAYOUT = MultiArrayLayout(
    dim=[MultiArrayDimension(label='rows', size=3, stride=9),
         MultiArrayDimension(label='cols', size=3, stride=3)],
    data_offset=0)


def matrix_multiarray(rows: Sequence[Sequence[float]]) -> Float64MultiArray:
    """Build the ``~/matrix`` message: 9 values, row-major, layout 3x3."""
    r0, r1, r2 = rows
    return Float64MultiArray(
        layout=_MATRIX_LAYOUT,
        data=[r0[0], r0[1], r0[2], r1[0], r1[1], r1[2], r2[0], r2[1], r2[2]])


def _kv(key: str, value: Any) -> KeyValue:
    return KeyValue(key=key, value=str(value))


def singularity_status(
    name: str, hardware_id: str, report: SingularityReport, input_type: str,
) -> DiagnosticStatus:
    """
    Build the ``~/singularity`` status of a conversion whose report is not OK.

    The message joins the report's messages; the values carry the report's figures
    (angles in radians, as ``repr`` strings that round-trip).
    """
    values = [
        _kv('input_type', input_type),
        _kv('sequence', report.sequence),
        _kv('gimbal_margin', repr(report.gimbal_margin)),
        _kv('near_gimbal_lock', report.near_gimbal_lock),
        _kv('at_gimbal_lock', report.at_gimbal_lock),
        _kv('axis_angle_margin_zero', repr(report.axis_angle_margin_zero)),
        _kv('axis_angle_margin_pi', repr(report.axis_angle_margin_pi)),
        _kv('near_zero', report.near_zero),
        _kv('near_pi', report.near_pi),
        _kv('norm_error', repr(report.norm_error)),
        _kv('normalised', report.normalised),
        _kv('orthonormality_error', repr(report.orthonormality_error)),
        _kv('determinant', repr(report.determinant)),
        _kv('projected', report.projected),
    ]
    return DiagnosticStatus(
        level=_LEVEL_BYTES[report.level], name=name,
        message='; '.join(report.messages) or report.level.name.lower(),
        hardware_id=hardware_id, values=values)


def rejected_status(
    name: str, hardware_id: str, error: RotationError, input_type: str,
) -> DiagnosticStatus:
    """Build the ERROR ``~/singularity`` status of an input the core rejected."""
    return DiagnosticStatus(
        level=DiagnosticStatus.ERROR, name=name,
        message=f'input rejected ({error.reason}): {error}',
        hardware_id=hardware_id,
        values=[_kv('input_type', input_type), _kv('reason', error.reason),
                _kv('error', str(error))])


def diagnostic_array(header: Header, status: DiagnosticStatus) -> DiagnosticArray:
    """Wrap one status in a DiagnosticArray with the given header."""
    return DiagnosticArray(header=header, status=[status])
