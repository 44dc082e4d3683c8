"""
Read orientations out of serialized messages and write the outputs as bytes, with no node.

The raw-CDR path of the single-message inputs: a ``raw=True`` subscription delivers each
message as the bytes rmw_fastrtps received, a 4-byte encapsulation header (``00 01`` then two
option bytes: little-endian plain CDR, XCDR1) and the body, whose alignment counts from the
body's first byte. The readers here take the orientation and the ``std_msgs/Header`` straight
out of those bytes, and the writers fill pre-built templates, so that no Python message object
is built in either direction.

Layouts (offsets in the body; ``a`` is the first 8-aligned offset after the last string):

===================== ============================================= ==================
reader                message                                       values read
===================== ============================================= ==================
quaternion            geometry_msgs/QuaternionStamped: header, 4 d  x, y, z, w at a
imu                   sensor_msgs/Imu: header, 4 d, 9 d, 3 d, 9 d,  x, y, z, w at a;
                      3 d, 9 d                                      covariance[0] a+32
pose                  geometry_msgs/PoseStamped: header, 3 d, 4 d   x, y, z, w at a+24
pose_with_covariance  geometry_msgs/PoseWithCovarianceStamped:      x, y, z, w at a+24
                      header, 3 d, 4 d, 36 d
odometry              nav_msgs/Odometry: header, child_frame_id,    x, y, z, w at a+24
                      3 d, 4 d, 36 d, 3 d, 3 d, 36 d
transform             geometry_msgs/TransformStamped: header,       x, y, z, w at a+24
                      child_frame_id, 3 d, 4 d
euler, axis_angle     geometry_msgs/Vector3Stamped: header, 3 d     x, y, z at a
matrix                std_msgs/Float64MultiArray: dims (label,      9 values after
                      size, stride), data_offset, data              data_offset
===================== ============================================= ==================

The header is ``int32 sec, uint32 nanosec, uint32 length, length bytes`` (the frame_id and
its terminating NUL); a string's length counts the NUL.

How a node callback uses this module (``data`` is the bytes of a raw subscription)::

    reading = read(data)                  # read = READERS[input_type], once at start-up
    if reading is None:                   # not little-endian plain CDR: the typed path
        reading = read(reencode(data, msg_type))   # or deserialize(data, msg_type)
    if reading.covariance0 == -1.0:       # Imu without orientation (REP 145): skip
        ...
    x, y, z, w = reading.values           # quaternion inputs, ROS order
    reading.frame_id, reading.stamp       # decoded on demand, for ~/singularity
    prefix = stamped_prefix(reading.header)   # once per message, shared by the outputs
    publisher.publish(quaternion_stamped(prefix, qx, qy, qz, qw))
    publisher.publish(vector3_stamped(prefix, roll, pitch, yaw))
    publisher.publish(matrix_3x3(rows))

Every reader raises :class:`MalformedMessage` (a :class:`RotationError` of reason
``malformed``, so a :class:`ValueError`) for bytes that are no serialized message of its
type, and never reads outside the buffer. Decisions, where rclpy (Fast CDR) is lenient:

* too short for the whole message (every field, not only those read): malformed;
* a string length of 0, a string that runs past the end or whose last byte is not NUL:
  malformed (CDR strings carry their NUL; Fast CDR accepts both, we do not);
* a NUL inside a string ends it, as it does for rclpy (the header bytes are copied as they
  are, so a downstream reader sees the same frame_id); bytes that are not UTF-8 decode with
  replacement characters, as rclpy decodes them;
* trailing bytes after the message are ignored, as rclpy ignores them (DDS pads payloads);
* the two option bytes of the encapsulation header are ignored.

Matrix input with anything but exactly 9 values after ``data_offset`` is a well-formed
message the core rejects: :class:`RotationError` of reason ``shape``, with the typed path's
message. Nothing here imports rclpy until :func:`deserialize` or :func:`reencode` runs.
"""

import struct
from typing import Any, Callable, Dict, NamedTuple, Optional, Sequence, Tuple

from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import row_major_count_error

#: First two bytes of the encapsulation header of little-endian plain CDR (XCDR1).
CDR_LE = b'\x00\x01'

#: The encapsulation header the writers put in front of every body.
ENCAPSULATION = b'\x00\x01\x00\x00'

#: The reason code of :class:`MalformedMessage`.
MALFORMED = 'malformed'

_PADS = tuple(b'\x00' * n for n in range(8))
_U32 = struct.Struct('<I').unpack_from
_TWO_U32 = struct.Struct('<II').unpack_from
_STAMP = struct.Struct('<iI')
_HEAD = struct.Struct('<iII')
_D3 = struct.Struct('<3d')
_D4 = struct.Struct('<4d')
_D9 = struct.Struct('<9d')
_D1 = struct.Struct('<d').unpack_from
_new = tuple.__new__


class MalformedMessage(RotationError):
    """Raise for bytes that are not a serialized message of the expected type."""

    def __init__(self, message: str) -> None:
        super().__init__(message, MALFORMED)


class Reading(NamedTuple):
    """
    What a reader takes out of one serialized message.

    ``header``: the serialized ``std_msgs/Header`` (sec, nanosec, frame_id length, the
    frame_id bytes and their NUL, no padding), copied from the input; None for matrix input.
    ``values``: the quaternion x, y, z, w (ROS order, as read), the three vector values, or
    the 9 matrix values row-major. ``covariance0``: ``orientation_covariance[0]`` of an Imu
    (-1.0 means "no orientation", REP 145), None for every other type. The frame_id and the
    stamp are decoded from ``header`` only when asked for (they are needed for diagnostics,
    not for the outputs, which copy ``header``).
    """

    header: Optional[bytes]
    values: Tuple[float, ...]
    covariance0: Optional[float]

    @property
    def frame_id(self) -> str:
        """Return the decoded frame id: '' for matrix input."""
        header = self.header
        return '' if header is None else _decode(header[12:-1])

    @property
    def stamp(self) -> Tuple[int, int]:
        """Return (sec, nanosec) of the header ((0, 0) for matrix input)."""
        header = self.header
        return (0, 0) if header is None else _STAMP.unpack_from(header, 0)


def _too_short(type_name: str, n: int, need: int) -> MalformedMessage:
    return MalformedMessage(
        f'serialized {type_name} of {n} bytes, shorter than the {need} bytes it needs')


def _string_at(type_name: str, field: str, data: bytes, at: int, n: int) -> int:
    """Check the CDR string whose length is at ``at``; return the offset after it."""
    if at + 4 > n:
        raise _too_short(type_name, n, at + 4)
    (length,) = _U32(data, at)
    end = at + 4 + length
    if length == 0:
        raise MalformedMessage(
            f'serialized {type_name} with a {field} of length 0 (a CDR string counts its NUL)')
    if end > n:
        raise MalformedMessage(
            f'serialized {type_name} with a {field} of {length} bytes at offset {at - 4} '
            f'of a {n - 4}-byte body')
    if data[end - 1]:
        raise MalformedMessage(f'serialized {type_name} with a {field} not ended by NUL')
    return end


def _decode(raw: bytes) -> str:
    """Decode a CDR string's bytes (without its NUL) the way rclpy does."""
    if 0 in raw:
        raw = raw[:raw.index(0)]
    return raw.decode('utf-8', 'replace')


def _check_encapsulation(type_name: str, data: bytes) -> bool:
    """Return True for little-endian plain CDR, False for another encapsulation."""
    if len(data) < 4:
        raise _too_short(type_name, len(data), 4)
    return data[:2] == CDR_LE


def _stamped_reader(type_name: str, child_frame: bool, value_at: int, count: int,
                    size: int, imu: bool = False) -> Callable[[bytes], Optional[Reading]]:
    """
    Return the reader of a message that starts with a Header.

    ``child_frame``: a second string follows the header; ``value_at``: where the values are
    after ``a``; ``count``: 3 or 4 doubles; ``size``: the bytes of the message from ``a`` on.
    """
    unpack = (_D4 if count == 4 else _D3).unpack_from

    def read(data: bytes) -> Optional[Reading]:
        if type(data) is not bytes:
            data = bytes(data)
        n = len(data)
        if n < 17 or data[:2] != CDR_LE:
            if not _check_encapsulation(type_name, data):
                return None
            raise _too_short(type_name, n, 17)
        (length,) = _U32(data, 12)
        end = 16 + length
        if length == 0 or end > n or data[end - 1]:
            _string_at(type_name, 'frame_id', data, 12, n)   # raises with the reason
        if child_frame:
            end2 = _string_at(type_name, 'child_frame_id', data, end + (-end & 3), n)
            at = end2 + ((4 - end2) & 7)
        else:
            at = end + ((4 - end) & 7)
        if at + size > n:
            raise _too_short(type_name, n, at + size)
        values = unpack(data, at + value_at)
        covariance0 = _D1(data, at + 32)[0] if imu else None
        return _new(Reading, (data[4:end], values, covariance0))

    read.__name__ = 'read_' + type_name.rsplit('/', 1)[-1].lower()
    read.__doc__ = (
        f'Return the :class:`Reading` of a serialized {type_name}, or None if it is not '
        'little-endian plain CDR (then use the typed path).\n\n'
        ':raises MalformedMessage: for bytes that are no serialized ' + type_name + '.')
    return read


#: Bytes of each message from ``a`` (the 8-aligned offset after the last string) on.
_QUATERNION_SIZE = 32
_VECTOR3_SIZE = 24
_POSE_SIZE = 56
_COVARIANCE_SIZE = 36 * 8
_IMU_SIZE = 32 + 72 + 24 + 72 + 24 + 72
_ODOMETRY_SIZE = _POSE_SIZE + _COVARIANCE_SIZE + 48 + _COVARIANCE_SIZE

read_quaternion_stamped = _stamped_reader(
    'geometry_msgs/QuaternionStamped', False, 0, 4, _QUATERNION_SIZE)
read_imu = _stamped_reader('sensor_msgs/Imu', False, 0, 4, _IMU_SIZE, imu=True)
read_pose_stamped = _stamped_reader('geometry_msgs/PoseStamped', False, 24, 4, _POSE_SIZE)
read_pose_with_covariance_stamped = _stamped_reader(
    'geometry_msgs/PoseWithCovarianceStamped', False, 24, 4, _POSE_SIZE + _COVARIANCE_SIZE)
read_odometry = _stamped_reader('nav_msgs/Odometry', True, 24, 4, _ODOMETRY_SIZE)
read_transform_stamped = _stamped_reader(
    'geometry_msgs/TransformStamped', True, 24, 4, _POSE_SIZE)
read_vector3_stamped = _stamped_reader(
    'geometry_msgs/Vector3Stamped', False, 0, 3, _VECTOR3_SIZE)

_MULTIARRAY = 'std_msgs/Float64MultiArray'


def read_float64_multiarray(data: bytes) -> Optional[Reading]:
    """
    Return the 9 matrix values of a serialized Float64MultiArray, or None for the typed path.

    The values are the 9 after ``layout.data_offset``; the dims are checked, not used.
    Returns None for bytes not in little-endian plain CDR.

    :raises MalformedMessage: for bytes that are no serialized Float64MultiArray.
    :raises RotationError: of reason ``shape`` when there are not exactly 9 values after
        ``data_offset``.
    """
    if type(data) is not bytes:
        data = bytes(data)
    n = len(data)
    if not _check_encapsulation(_MULTIARRAY, data):
        return None
    if n < 8:
        raise _too_short(_MULTIARRAY, n, 8)
    (dims,) = _U32(data, 4)
    at = 8
    if dims * 12 > n - at:      # a dim is at least 12 bytes: label length, size, stride
        raise MalformedMessage(
            f'serialized {_MULTIARRAY} with {dims} dims in a {n - 4}-byte body')
    for _ in range(dims):
        end = _string_at(_MULTIARRAY, 'dim label', data, at, n)
        at = end + (-end & 3) + 8
        if at > n:
            raise _too_short(_MULTIARRAY, n, at)
    if at + 8 > n:
        raise _too_short(_MULTIARRAY, n, at + 8)
    offset, count = _TWO_U32(data, at)
    at += 8
    if count:
        at += (4 - at) & 7
        if at + 8 * count > n:
            raise MalformedMessage(
                f'serialized {_MULTIARRAY} with {count} values in a {n - 4}-byte body')
    if count - offset != 9:
        raise row_major_count_error(count - offset)
    return _new(Reading, (None, _D9.unpack_from(data, at + 8 * offset), None))


#: The reader of each ``input_type`` of the converter (single-message inputs).
READERS: Dict[str, Callable[[bytes], Optional[Reading]]] = {
    'quaternion': read_quaternion_stamped,
    'imu': read_imu,
    'pose': read_pose_stamped,
    'pose_with_covariance': read_pose_with_covariance_stamped,
    'odometry': read_odometry,
    'transform': read_transform_stamped,
    'euler': read_vector3_stamped,
    'axis_angle': read_vector3_stamped,
    'matrix': read_float64_multiarray,
}


# --- the typed path, for other encodings --------------------------------------------------

def deserialize(data: bytes, msg_type: type) -> Any:
    """
    Deserialize ``data`` with rclpy: the typed path, for the encodings the readers leave.

    :raises MalformedMessage: when rclpy cannot deserialize the bytes either.
    """
    from rclpy.serialization import deserialize_message
    try:
        return deserialize_message(bytes(data), msg_type)
    except RuntimeError as error:       # rclpy's RMWError: Fast CDR could not read it
        raise MalformedMessage(f'not a serialized {msg_type.__name__}: {error}') from None


def reencode(data: bytes, msg_type: type) -> bytes:
    """
    Return ``data`` (any CDR encoding rclpy reads) as little-endian plain CDR, via rclpy.

    The result can be given to the reader of ``msg_type``.

    :raises MalformedMessage: when rclpy cannot deserialize the bytes.
    """
    from rclpy.serialization import serialize_message
    return serialize_message(deserialize(data, msg_type))


# --- writers --------------------------------------------------------------------------------

def header_bytes(sec: int, nanosec: int, frame_id: str) -> bytes:
    """
    Return a serialized Header, for outputs of input that has none (matrix input).

    :raises struct.error: for ``sec`` outside int32 or ``nanosec`` outside uint32.
    """
    text = frame_id.encode('utf-8')
    return _HEAD.pack(sec, nanosec, len(text) + 1) + text + b'\x00'


def stamped_prefix(header: bytes) -> bytes:
    """
    Return the encapsulation, ``header`` and the padding to the first double.

    The common start of every output that is a Header followed by doubles
    (QuaternionStamped, Vector3Stamped): compute it once per message and give it to
    :func:`quaternion_stamped` and :func:`vector3_stamped`.
    """
    return ENCAPSULATION + header + _PADS[-len(header) & 7]


def quaternion_stamped(prefix: bytes, x: float, y: float, z: float, w: float) -> bytes:
    """Return a serialized QuaternionStamped: ``prefix`` (:func:`stamped_prefix`), x, y, z, w."""
    return prefix + _D4.pack(x, y, z, w)


def vector3_stamped(prefix: bytes, x: float, y: float, z: float) -> bytes:
    """Return a serialized Vector3Stamped: ``prefix`` (:func:`stamped_prefix`), x, y, z."""
    return prefix + _D3.pack(x, y, z)


def _matrix_prefix() -> bytes:
    """Return the Float64MultiArray bytes before the 9 values: dims rows, cols; offset 0."""
    body = struct.pack('<I', 2)
    for label, size, stride in ((b'rows', 3, 9), (b'cols', 3, 3)):
        body += struct.pack('<I', len(label) + 1) + label + b'\x00'
        body += _PADS[-len(body) & 3] + struct.pack('<II', size, stride)
    body += struct.pack('<II', 0, 9)
    return ENCAPSULATION + body + _PADS[-len(body) & 7]


_MATRIX_PREFIX = _matrix_prefix()


def matrix_3x3(rows: Sequence[Sequence[float]]) -> bytes:
    """
    Return the serialized ``~/matrix`` Float64MultiArray of three rows (row-major).

    Layout as the node's: dims ``rows`` (size 3, stride 9) and ``cols`` (size 3, stride 3),
    ``data_offset`` 0, 9 values.
    """
    r0, r1, r2 = rows
    return _MATRIX_PREFIX + _D9.pack(r0[0], r0[1], r0[2], r1[0], r1[1], r1[2],
                                     r2[0], r2[1], r2[2])
