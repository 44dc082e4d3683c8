"""
The message boundary: ROS messages in, core values out, and back; no node involved.

This is the one place that knows ROS message objects (their serialized layouts are in
:mod:`rot_convert.cdr`, the node's raw path): where each input type carries its
orientation, how each output message is filled, and the ROS quaternion order (x, y, z, w)
against the core's (w, x, y, z). Everything here is a plain function of its arguments (or a
small object holding reused messages), so it is tested without DDS; it is on the
per-message path of the node, so it stays lean.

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
pose_array            geometry_msgs/msg/PoseArray                     every pose, as CDR bytes
===================== =============================================== ======================

PoseArray messages are read and written as serialized CDR bytes: the N poses go straight
from the bytes into an (N, 7) array, and ``~/quaternions`` is the input's bytes with the
converted orientations in place (building N Pose objects would cost more than the
conversion). Bytes not in little-endian XCDR1 (what rmw_fastrtps writes on every common
CPU) are first deserialized and serialized again with rclpy; the results are the same. A
rejected element keeps its index: its orientation is the null quaternion (0, 0, 0, 0), its
rows of ``~/euler_array`` and ``~/axis_angle_array`` are 0, 0, 0, so no output carries NaN.
"""

from array import array
import importlib
import struct
from typing import Any, Callable, List, NamedTuple, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import Quaternion as QuaternionMsg
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3
from geometry_msgs.msg import Vector3Stamped
from rot_convert.core.convert import Conversion
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import matrix_from_row_major
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport
from rot_convert.core.stream import DEFAULT_OPTIONS
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from rot_convert.status import element_statuses
from rot_convert.status import rejection_fields
from rot_convert.status import singularity_fields
from rot_convert.status import StatusFields
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout

#: The DiagnosticStatus level byte of each report level (STALE = 3 for /diagnostics).
LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
    3: DiagnosticStatus.STALE,
}

_LEVEL_NAMES = {byte: ('STALE' if level == 3 else Level(level).name)
                for level, byte in LEVEL_BYTES.items()}


def level_byte(level: int) -> bytes:
    """Return the DiagnosticStatus level byte of a report level (0 OK ... 3 STALE)."""
    return LEVEL_BYTES[level]


def level_name(level: bytes) -> str:
    """Return OK, WARN, ERROR or STALE for a DiagnosticStatus level byte."""
    return _LEVEL_NAMES.get(level, repr(level))


# --- input: message -> core value -------------------------------------------------------

def quaternion_from_msg(q: Any) -> tuple:
    """Return a geometry_msgs Quaternion (x, y, z, w) as a core tuple (w, x, y, z)."""
    return quaternion_from_xyzw((q.x, q.y, q.z, q.w))


def quaternion_to_msg(q: Sequence[float]) -> QuaternionMsg:
    """Return a core quaternion (w, x, y, z) as a geometry_msgs Quaternion (x, y, z, w)."""
    x, y, z, w = xyzw_from_quaternion(q)
    return QuaternionMsg(x=x, y=y, z=z, w=w)


def imu_has_orientation(msg: Any) -> bool:
    """Return False when an Imu message says it has no orientation (REP 145)."""
    return msg.orientation_covariance[0] != -1.0


def matrix_from_multiarray(msg: Float64MultiArray) -> tuple:
    """
    Return the 9 row-major values of a Float64MultiArray as three rows.

    ``layout.data_offset`` is honoured; anything but exactly 9 values after it is rejected
    with a :class:`RotationError` of reason ``shape``.
    """
    return matrix_from_row_major(msg.data, msg.layout.data_offset)


class InputSpec(NamedTuple):
    """
    How one ``input_type`` is read: message type, core kind and value extractor.

    The message class is imported when :attr:`msg_type` is first asked for, so that the
    node imports the message package of its own input type only.
    """

    type_name: str          # the ROS type, e.g. sensor_msgs/msg/Imu
    kind: str               # a key of rot_convert.core.convert.CONVERTERS
    extract: Callable[[Any], Any]
    has_header: bool

    @property
    def msg_type(self) -> type:
        """Return the message class (imported on first use)."""
        package, _, name = self.type_name.split('/')
        return getattr(importlib.import_module(package + '.msg'), name)


INPUTS = {
    'quaternion': InputSpec(
        'geometry_msgs/msg/QuaternionStamped', 'quaternion',
        lambda m: quaternion_from_msg(m.quaternion), True),
    'imu': InputSpec(
        'sensor_msgs/msg/Imu', 'quaternion', lambda m: quaternion_from_msg(m.orientation), True),
    'pose': InputSpec(
        'geometry_msgs/msg/PoseStamped', 'quaternion',
        lambda m: quaternion_from_msg(m.pose.orientation), True),
    'pose_with_covariance': InputSpec(
        'geometry_msgs/msg/PoseWithCovarianceStamped', 'quaternion',
        lambda m: quaternion_from_msg(m.pose.pose.orientation), True),
    'odometry': InputSpec(
        'nav_msgs/msg/Odometry', 'quaternion',
        lambda m: quaternion_from_msg(m.pose.pose.orientation), True),
    'transform': InputSpec(
        'geometry_msgs/msg/TransformStamped', 'quaternion',
        lambda m: quaternion_from_msg(m.transform.rotation), True),
    'euler': InputSpec('geometry_msgs/msg/Vector3Stamped', 'euler',
                       lambda m: (m.vector.x, m.vector.y, m.vector.z), True),
    'axis_angle': InputSpec(
        'geometry_msgs/msg/Vector3Stamped', 'axis_angle',
        lambda m: (m.vector.x, m.vector.y, m.vector.z), True),
    'matrix': InputSpec('std_msgs/msg/Float64MultiArray', 'matrix', matrix_from_multiarray,
                        False),
}

#: The ROS type of ``input_type: pose_array``.
POSE_ARRAY_TYPE = 'geometry_msgs/msg/PoseArray'

#: The input types read one orientation per message.
INPUT_TYPES = tuple(INPUTS)


def convert_message(
    msg: Any, input_type: str, options: StreamOptions = DEFAULT_OPTIONS,
) -> Conversion:
    """
    Convert the orientation carried by one message of ``input_type``, as a stream of one.

    Raises :class:`RotationError` for input the core rejects. The Imu "no orientation"
    case is the caller's to check with :func:`imu_has_orientation` first.
    """
    spec = INPUTS[input_type]
    return OrientationStream(spec.kind).convert(spec.extract(msg), options)


# --- output: core value -> message ------------------------------------------------------

def quaternion_stamped(header: Header, q: Sequence[float]) -> QuaternionStamped:
    """Build a ``~/quaternion`` message from a core quaternion (w, x, y, z)."""
    return QuaternionStamped(header=header, quaternion=quaternion_to_msg(q))


def vector3_stamped(header: Header, v: Sequence[float]) -> Vector3Stamped:
    """Build a Vector3Stamped (``~/euler``, ``~/axis_angle``) from three floats."""
    return Vector3Stamped(header=header, vector=Vector3(x=v[0], y=v[1], z=v[2]))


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


class OutputMessages:
    """
    The single-orientation output messages, allocated once and refilled for each input.

    rclpy serializes a message on ``publish``, so the same object can be refilled at once.
    Each method sets the header and the values and returns the message to publish.
    """

    __slots__ = ('_quaternion', '_euler', '_axis_angle')

    def __init__(self) -> None:
        self._quaternion = QuaternionStamped()
        self._euler = Vector3Stamped()
        self._axis_angle = Vector3Stamped()

    def quaternion(self, header: Header, q: Sequence[float]) -> QuaternionStamped:
        """Fill the ``~/quaternion`` message; ``q`` is in the core order w, x, y, z."""
        out = self._quaternion
        out.header = header
        o = out.quaternion
        o.x, o.y, o.z, o.w = xyzw_from_quaternion(q)
        return out

    def euler(self, header: Header, angles: Sequence[float]) -> Vector3Stamped:
        """Fill ``~/euler``: x, y, z = first, second, third angle."""
        out = self._euler
        out.header = header
        v = out.vector
        v.x, v.y, v.z = angles
        return out

    def axis_angle(self, header: Header, rotation_vector: Sequence[float]) -> Vector3Stamped:
        """Fill ``~/axis_angle`` with a rotation vector."""
        out = self._axis_angle
        out.header = header
        v = out.vector
        v.x, v.y, v.z = rotation_vector
        return out


# --- diagnostics ------------------------------------------------------------------------

def status_msg(name: str, hardware_id: str, fields: StatusFields) -> DiagnosticStatus:
    """Wrap the fields of a status (:mod:`rot_convert.status`) in a DiagnosticStatus."""
    return DiagnosticStatus(
        level=LEVEL_BYTES[fields.level], name=name, message=fields.message,
        hardware_id=hardware_id,
        values=[KeyValue(key=key, value=value) for key, value in fields.values])


def singularity_status(
    name: str, hardware_id: str, report: SingularityReport, input_type: str,
) -> DiagnosticStatus:
    """Build the ``~/singularity`` status of a conversion whose report is not OK."""
    return status_msg(name, hardware_id, singularity_fields(report, input_type))


def rejected_status(
    name: str, hardware_id: str, error: RotationError, input_type: str,
) -> DiagnosticStatus:
    """Build the ERROR ``~/singularity`` status of an input the core rejected."""
    return status_msg(name, hardware_id, rejection_fields(error, input_type))


def diagnostic_array(header: Header, status: DiagnosticStatus) -> DiagnosticArray:
    """Wrap one status in a DiagnosticArray with the given header."""
    return DiagnosticArray(header=header, status=[status])


# --- PoseArray as CDR bytes -------------------------------------------------------------

#: Encapsulation header of little-endian plain CDR (XCDR1).
CDR_LE = b'\x00\x01'

#: Doubles per serialized Pose: position x, y, z, orientation x, y, z, w.
POSE_DOUBLES = 7


class PoseArrayView(NamedTuple):
    """A serialized PoseArray, read without building its Pose objects."""

    prefix: bytes       # everything before the first pose: header, count, padding
    frame_id: str
    stamp: Tuple[int, int]
    poses: Any          # numpy (N, 7): position x, y, z, orientation x, y, z, w

    def header(self) -> Header:
        """Return the input's header as a message."""
        header = Header(frame_id=self.frame_id)
        header.stamp.sec, header.stamp.nanosec = self.stamp
        return header

    def quaternions(self) -> Any:
        """Return the orientations in the core order: (N, 4) rows of w, x, y, z."""
        import numpy as np
        o = self.poses[:, 3:7]
        return np.column_stack((o[:, 3], o[:, 0], o[:, 1], o[:, 2]))


def _align(offset: int, alignment: int) -> int:
    """Return ``offset`` rounded up to a multiple of ``alignment``."""
    return offset + (-offset) % alignment


def read_pose_array(data: bytes) -> PoseArrayView:
    """
    Return the header, the sequence prefix and the (N, 7) poses of a serialized PoseArray.

    :raises ValueError: for bytes that are not a serialized PoseArray.
    """
    import numpy as np
    if data[:2] != CDR_LE:
        # Another encoding (big endian): let rclpy read it and write it the way we read.
        from geometry_msgs.msg import PoseArray
        from rclpy.serialization import deserialize_message
        from rclpy.serialization import serialize_message
        data = serialize_message(deserialize_message(data, PoseArray))
        if data[:2] != CDR_LE:
            raise ValueError('PoseArray in an unsupported CDR encoding')
    body = memoryview(data)[4:]
    if len(body) < 12:
        raise ValueError('serialized PoseArray shorter than its header')
    sec, nanosec, length = struct.unpack_from('<iII', body, 0)
    end = 12 + length
    if length < 1 or _align(end, 4) + 4 > len(body):
        raise ValueError('serialized PoseArray with a bad frame_id length')
    frame_id = bytes(body[12:end - 1]).decode('utf-8', errors='replace')
    count_at = _align(end, 4)
    (count,) = struct.unpack_from('<I', body, count_at)
    start = _align(count_at + 4, 8) if count else count_at + 4
    if start + count * POSE_DOUBLES * 8 > len(body):
        raise ValueError(f'serialized PoseArray too short for its {count} poses')
    poses = np.frombuffer(data, dtype='<f8', count=count * POSE_DOUBLES, offset=4 + start)
    return PoseArrayView(bytes(data[:4 + start]), frame_id, (sec, nanosec),
                         poses.reshape(count, POSE_DOUBLES))


def voided(values: Any, valid: Any) -> Any:
    """Return ``values`` with the rows of rejected elements (NaN in the batch result) zeroed."""
    if valid.all():
        return values
    out = values.copy()
    out[~valid] = 0.0
    return out


def xyzw_rows(conversion: Any) -> Any:
    """Return the (N, 4) converted quaternions in ROS order x, y, z, w; rejected rows 0."""
    import numpy as np
    q = conversion.quaternion
    return voided(np.column_stack((q[:, 1], q[:, 2], q[:, 3], q[:, 0])), conversion.valid)


def pose_array_bytes(view: PoseArrayView, orientations_xyzw: Any) -> bytes:
    """
    Return the serialized ``~/quaternions`` PoseArray: header and positions of ``view``.

    ``orientations_xyzw`` is (N, 4) in ROS order x, y, z, w (see :func:`xyzw_rows`).
    """
    import numpy as np
    poses = np.array(view.poses, dtype='<f8', copy=True)
    poses[:, 3:7] = orientations_xyzw
    return view.prefix + poses.tobytes()


def multiarray_n_by_3(values: Any) -> Float64MultiArray:
    """Build an N x 3 Float64MultiArray (``~/euler_array``, ``~/axis_angle_array``)."""
    import numpy as np
    rows = values.shape[0]
    msg = Float64MultiArray(layout=MultiArrayLayout(
        dim=[MultiArrayDimension(label='rows', size=rows, stride=3 * rows),
             MultiArrayDimension(label='cols', size=3, stride=3)],
        data_offset=0))
    msg.data = array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return msg


def euler_array(conversion: Any, angle_unit: str) -> Float64MultiArray:
    """Build ``~/euler_array``: N x 3 angles in ``angle_unit``, rejected rows 0."""
    import numpy as np
    angles = np.degrees(conversion.euler) if angle_unit == 'deg' else conversion.euler
    return multiarray_n_by_3(voided(angles, conversion.valid))


def axis_angle_array(conversion: Any) -> Float64MultiArray:
    """Build ``~/axis_angle_array``: N x 3 rotation vectors, rejected rows 0."""
    return multiarray_n_by_3(voided(conversion.rotation_vector, conversion.valid))


def array_statuses(
    name: str, frame_id: str, conversion: Any, input_type: str,
    counters: Optional[object] = None, inputs_wxyz: Any = None,
) -> List[DiagnosticStatus]:
    """
    Return one ``~/singularity`` status per element whose report is not OK, in index order.

    ``hardware_id`` is ``<frame_id>[<index>]`` and the first key/value is ``index``; the
    counting and the texts are :func:`rot_convert.status.element_statuses`'.
    """
    found = []
    for element in element_statuses(conversion, input_type, counters, inputs_wxyz):
        if element.fields is not None:
            status = status_msg(name, f'{frame_id}[{element.index}]', element.fields)
            status.values.insert(0, KeyValue(key='index', value=str(element.index)))
            found.append(status)
    return found


def first_invalid(conversion: Any) -> Optional[int]:
    """Return the index of the first rejected element, or None."""
    import numpy as np
    invalid = np.flatnonzero(~conversion.valid)
    return int(invalid[0]) if invalid.size else None


# --- message type names -----------------------------------------------------------------

def ros_type_name(msg_type: type) -> str:
    """Return the ROS name of a message class, e.g. ``sensor_msgs/msg/Imu``."""
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'


def input_types_for(type_name: str) -> List[str]:
    """Return the ``input_type`` values that subscribe to messages of ROS type ``type_name``."""
    fitting = [name for name, spec in INPUTS.items() if spec.type_name == type_name]
    if type_name == POSE_ARRAY_TYPE:
        fitting.append('pose_array')
    return fitting


# --- PoseArray size, before reading it -------------------------------------------------

def pose_array_length(data: bytes) -> Optional[int]:
    """
    Return the number of poses of a serialized little-endian PoseArray, or None.

    Reads only the header and the sequence length, so the node can refuse an oversized
    message before any numpy work; None for another encoding or unreadable bytes.
    """
    if bytes(data[:2]) != CDR_LE or len(data) < 16:
        return None
    (length,) = struct.unpack_from('<I', data, 12)
    count_at = 4 + _align(12 + length, 4)
    if count_at + 4 > len(data):
        return None
    return struct.unpack_from('<I', data, count_at)[0]
