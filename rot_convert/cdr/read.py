"""
Read orientations and headers straight out of serialized messages, with no message object.

A raw subscription (or a bag) gives each message as its serialized bytes: a 4-byte
encapsulation header (``00 01`` then two option bytes: little-endian plain CDR, XCDR1) and
the body, whose alignment counts from the body's first byte. Building a Python message to
read four doubles would cost more than the conversion, so the readers here take the values
and the ``std_msgs/Header`` bytes straight out of the buffer.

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
magnetic_field        sensor_msgs/MagneticField: header, 3 d, 9 d   x, y, z at a
matrix                std_msgs/Float64MultiArray: dims (label,      9 values after
                      size, stride), data_offset, data              data_offset
pose_array            geometry_msgs/PoseArray: header, count,       (N, 7) poses
                      N x (3 d, 4 d)
tf                    tf2_msgs/TFMessage: count, N TransformStamped each transform
===================== ============================================= ==================

The header is ``int32 sec, uint32 nanosec, uint32 length, length bytes`` (the frame_id and
its terminating NUL); a string's length counts the NUL.

Every reader returns None for bytes in another encapsulation than little-endian plain CDR
(the caller re-encodes them and reads again), and raises :class:`MalformedMessage` (a
:class:`RotationError` of reason ``malformed``, so a :class:`ValueError`) for bytes that are
no serialized message of its type; it never reads outside the buffer. One set of length
rules, where rclpy (Fast CDR) is lenient:

* too short for the whole message (every field, not only those read): malformed;
* a string length of 0, a string that runs past the end or whose last byte is not NUL:
  malformed (CDR strings carry their NUL; Fast CDR accepts both, we do not);
* a NUL inside a string ends it, as it does for rclpy (the header bytes are copied as they
  are, so a downstream reader sees the same frame_id); bytes that are not UTF-8 decode with
  replacement characters, as rclpy decodes them;
* trailing bytes after the message are ignored, as rclpy ignores them (DDS pads payloads);
* the two option bytes of the encapsulation header are ignored.

Matrix input with anything but exactly 9 values after ``data_offset`` is a well-formed
message the core rejects: :class:`RotationError` of reason ``shape``. Only
:func:`read_pose_array` imports numpy.
"""

import struct
from typing import Any, Callable, List, NamedTuple, Optional, Tuple

from rot_convert.core.errors import MALFORMED
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import row_major_count_error

#: First two bytes of the encapsulation header of little-endian plain CDR (XCDR1).
CDR_LE = b'\x00\x01'

#: Doubles per serialized Pose: position x, y, z, orientation x, y, z, w.
POSE_DOUBLES = 7

_U32 = struct.Struct('<I').unpack_from
_TWO_U32 = struct.Struct('<II').unpack_from
_STAMP = struct.Struct('<iI')
_D3 = struct.Struct('<3d')
_D4 = struct.Struct('<4d')
_D9 = struct.Struct('<9d')
_D1 = struct.Struct('<d').unpack_from
_new = tuple.__new__


class MalformedMessage(RotationError):
    """Raise for bytes that are not a serialized message of the expected type."""

    def __init__(self, message: str) -> None:
        super().__init__(message, MALFORMED)


def frame_id_of(header: Optional[bytes]) -> str:
    """Return the decoded frame id of a serialized Header ('' for None)."""
    return '' if header is None else _decode(header[12:-1])


def stamp_of(header: Optional[bytes]) -> Tuple[int, int]:
    """Return (sec, nanosec) of a serialized Header ((0, 0) for None)."""
    return (0, 0) if header is None else _STAMP.unpack_from(header, 0)


#: The ``frame_id`` and ``stamp`` properties of a reading that keeps its header bytes
#: (NamedTuples cannot share them through a base class): '' and (0, 0) for no header.
HEADER_FRAME_ID = property(lambda self: frame_id_of(self.header),
                           doc='The decoded frame id of ``header``.')
HEADER_STAMP = property(lambda self: stamp_of(self.header),
                        doc='(sec, nanosec) of ``header``.')


class Reading(NamedTuple):
    """
    What a reader takes out of one serialized single-orientation message.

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

    frame_id = HEADER_FRAME_ID
    stamp = HEADER_STAMP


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
        'little-endian plain CDR.\n\n'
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
read_magnetic_field = _stamped_reader(
    'sensor_msgs/MagneticField', False, 0, 3, _VECTOR3_SIZE + 72)

_MULTIARRAY = 'std_msgs/Float64MultiArray'


def read_float64_multiarray(data: bytes) -> Optional[Reading]:
    """
    Return the 9 matrix values of a serialized Float64MultiArray, or None.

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


# --- PoseArray -------------------------------------------------------------------------------

_POSE_ARRAY = 'geometry_msgs/PoseArray'


class PoseArrayView(NamedTuple):
    """
    A serialized PoseArray, read without building its Pose objects.

    ``header``: the serialized Header, as in :class:`Reading`; ``prefix``: every byte before
    the first pose (encapsulation, header, count, padding), for the output that keeps them;
    ``poses``: a read-only (N, 7) float64 view of the input: position x, y, z, orientation
    x, y, z, w.
    """

    header: bytes
    prefix: bytes
    poses: Any

    frame_id = HEADER_FRAME_ID
    stamp = HEADER_STAMP

    def quaternions(self) -> Any:
        """Return the orientations in the core order: (N, 4) rows of w, x, y, z."""
        import numpy as np
        o = self.poses[:, 3:7]
        return np.column_stack((o[:, 3], o[:, 0], o[:, 1], o[:, 2]))


def _header_end(type_name: str, data: bytes, n: int) -> int:
    """Check the Header at the start of the body; return the offset after it."""
    if n < 16:
        raise _too_short(type_name, n, 16)
    return _string_at(type_name, 'frame_id', data, 12, n)


def pose_array_length(data: bytes) -> Optional[int]:
    """
    Return the number of poses of a serialized little-endian PoseArray, or None.

    Reads only the header and the sequence length, so that a caller can refuse an
    oversized message before any numpy work; None for another encoding or unreadable bytes.
    """
    if bytes(data[:2]) != CDR_LE or len(data) < 16:
        return None
    (length,) = _U32(data, 12)
    count_at = 16 + length
    count_at += -count_at & 3
    if count_at + 4 > len(data):
        return None
    return _U32(data, count_at)[0]


def read_pose_array(data: bytes) -> Optional[PoseArrayView]:
    """
    Return the :class:`PoseArrayView` of a serialized PoseArray, or None for another encoding.

    :raises MalformedMessage: for bytes that are no serialized PoseArray.
    """
    import numpy as np
    if type(data) is not bytes:
        data = bytes(data)
    n = len(data)
    if not _check_encapsulation(_POSE_ARRAY, data):
        return None
    end = _header_end(_POSE_ARRAY, data, n)
    count_at = end + (-end & 3)
    if count_at + 4 > n:
        raise _too_short(_POSE_ARRAY, n, count_at + 4)
    (count,) = _U32(data, count_at)
    start = count_at + 4
    if count:
        start += (4 - start) & 7
    if start + count * POSE_DOUBLES * 8 > n:
        raise MalformedMessage(
            f'serialized {_POSE_ARRAY} of {n} bytes, too short for its {count} poses')
    poses = np.frombuffer(data, dtype='<f8', count=count * POSE_DOUBLES, offset=start)
    return PoseArrayView(data[4:end], data[:start], poses.reshape(count, POSE_DOUBLES))


# --- TFMessage -------------------------------------------------------------------------------

_TF_MESSAGE = 'tf2_msgs/TFMessage'


class Transform(NamedTuple):
    """One transform of a TFMessage: its header, child frame id (bytes) and x, y, z, w."""

    header: bytes
    child_frame_id: bytes
    values: Tuple[float, float, float, float]


def read_tf_message(data: bytes) -> Optional[List[Transform]]:
    """
    Return every transform of a serialized TFMessage, or None for another encoding.

    The whole message is checked before anything is returned.

    :raises MalformedMessage: for bytes that are no serialized TFMessage.
    """
    if type(data) is not bytes:
        data = bytes(data)
    n = len(data)
    if not _check_encapsulation(_TF_MESSAGE, data):
        return None
    if n < 8:
        raise _too_short(_TF_MESSAGE, n, 8)
    (count,) = _U32(data, 4)
    if 8 + count * 72 > n:      # a transform is at least 72 bytes
        raise MalformedMessage(
            f'serialized {_TF_MESSAGE} of {n} bytes, too short for {count} transforms')
    found = []
    at = 8
    for _ in range(count):
        start = at + (-at & 3)
        if start + 12 > n:
            raise _too_short(_TF_MESSAGE, n, start + 12)
        end = _string_at(_TF_MESSAGE, 'frame_id', data, start + 8, n)
        child_at = end + (-end & 3)
        child_end = _string_at(_TF_MESSAGE, 'child_frame_id', data, child_at, n)
        at = child_end + ((4 - child_end) & 7)
        if at + _POSE_SIZE > n:
            raise _too_short(_TF_MESSAGE, n, at + _POSE_SIZE)
        found.append(_new(Transform, (data[start:end], data[child_at + 4:child_end - 1],
                                      _D4.unpack_from(data, at + 24))))
        at += _POSE_SIZE
    return found
