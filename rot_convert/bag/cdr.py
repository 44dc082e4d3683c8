"""
Read orientations out of, and write the converter's outputs as, serialized CDR bytes.

A recorded bag holds every message as little-endian plain CDR (XCDR1): a 4-byte
encapsulation header (``00 01 00 00``), then the fields in order, each aligned to its own
size relative to the byte after the encapsulation header. Every stamped message starts
with a ``std_msgs/Header``: int32 sec, uint32 nanosec, uint32 length of ``frame_id``
(including its NUL), the bytes of ``frame_id`` and the NUL.

Deserializing a whole message into Python objects to read four doubles would cost more than
the conversion itself, so the readers here take the orientation and the header straight out
of the bytes, and the writers build the output messages as bytes: the input's header copied
byte for byte, the numbers packed with :mod:`struct`. What comes out is byte for byte what
rosbags' serializer and rclpy's ``serialize_message`` write (the tests hold it to both).

Bytes in any other encoding (big endian) are first deserialized and serialized again as
little endian by the caller (:func:`rot_convert.bag.topics.little_endian`). Anything that
does not fit its type raises :class:`Malformed`.

Nothing here imports ROS, rosbags or numpy, except :func:`read_pose_array` and
:func:`pose_array_bytes` (numpy).
"""

import struct
from typing import Any, Iterator, List, NamedTuple, Sequence, Tuple

#: Encapsulation header of little-endian plain CDR (XCDR1), as rmw_fastrtps writes it.
CDR_LE = b'\x00\x01\x00\x00'

_HEADER = struct.Struct('<iII')
_U32 = struct.Struct('<I')
_D3 = struct.Struct('<3d')
_D4 = struct.Struct('<4d')
_D5 = struct.Struct('<5d')
_D7 = struct.Struct('<7d')
_PAD = (b'', b'\0', b'\0\0', b'\0\0\0', b'\0\0\0\0', b'\0' * 5, b'\0' * 6, b'\0' * 7)


class Malformed(ValueError):
    """Raise for bytes that are not a serialized message of the expected type."""


class Stamped(NamedTuple):
    """The header of a stamped message, read from its bytes."""

    header: bytes       # the serialized header: sec, nanosec, frame_id (length, bytes, NUL)
    sec: int
    nanosec: int
    frame_id: bytes     # without the NUL


def _string_end(data: bytes, at: int) -> int:
    """Return the offset after the CDR string that starts (aligned) at ``at``."""
    (length,) = _U32.unpack_from(data, at)
    end = at + 4 + length
    if length < 1 or end > len(data) or data[end - 1] != 0:
        raise Malformed(f'bad string length {length} at byte {at}')
    return end


def _align(offset: int, size: int) -> int:
    """Return the absolute ``offset`` aligned to ``size`` relative to the CDR body."""
    return offset + (-(offset - 4)) % size


def check_encapsulation(data: bytes) -> bool:
    """Return whether ``data`` is little-endian plain CDR (what the readers here read)."""
    return data[:2] == b'\x00\x01' and len(data) >= 4


def read_header(data: bytes, at: int = 4) -> Tuple[Stamped, int]:
    """Return the header that starts at byte ``at`` of ``data`` and the offset after it."""
    try:
        sec, nanosec, length = _HEADER.unpack_from(data, at)
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for a header') from None
    end = at + 12 + length
    if length < 1 or end > len(data) or data[end - 1] != 0:
        raise Malformed(f'bad frame_id length {length}')
    return Stamped(data[at:end], sec, nanosec, data[at + 12:end - 1]), end


def _doubles(unpacker: struct.Struct, data: bytes, at: int) -> tuple:
    try:
        return unpacker.unpack_from(data, at)
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for its fields') from None


# --- readers: bytes -> (header, orientation) ------------------------------------------------
# Each returns (Stamped, value); quaternions as the core's (w, x, y, z).

def read_quaternion_stamped(data: bytes) -> Tuple[Stamped, tuple]:
    """Read geometry_msgs/msg/QuaternionStamped."""
    stamped, end = read_header(data)
    x, y, z, w = _doubles(_D4, data, _align(end, 8))
    return stamped, (w, x, y, z)


def read_pose_stamped(data: bytes) -> Tuple[Stamped, tuple]:
    """Read geometry_msgs/msg/PoseStamped or PoseWithCovarianceStamped (pose first)."""
    stamped, end = read_header(data)
    x, y, z, w = _doubles(_D4, data, _align(end, 8) + 24)
    return stamped, (w, x, y, z)


def read_child_pose(data: bytes) -> Tuple[Stamped, tuple]:
    """Read nav_msgs/msg/Odometry or geometry_msgs/msg/TransformStamped (child frame first)."""
    stamped, end = read_header(data)
    try:
        end = _string_end(data, _align(end, 4))
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for child_frame_id') from None
    x, y, z, w = _doubles(_D4, data, _align(end, 8) + 24)
    return stamped, (w, x, y, z)


def read_imu(data: bytes) -> Tuple[Stamped, tuple, float]:
    """Read sensor_msgs/msg/Imu: header, orientation and ``orientation_covariance[0]``."""
    stamped, end = read_header(data)
    x, y, z, w, c0 = _doubles(_D5, data, _align(end, 8))
    return stamped, (w, x, y, z), c0


def read_vector3_stamped(data: bytes) -> Tuple[Stamped, tuple]:
    """Read geometry_msgs/msg/Vector3Stamped as (x, y, z)."""
    stamped, end = read_header(data)
    return stamped, _doubles(_D3, data, _align(end, 8))


def read_float64_multiarray(data: bytes) -> Tuple[int, tuple]:
    """Read std_msgs/msg/Float64MultiArray: ``layout.data_offset`` and ``data``."""
    try:
        (count,) = _U32.unpack_from(data, 4)
        at = 8
        for _ in range(count):
            at = _string_end(data, at)          # label
            at = _align(at, 4) + 8              # size, stride
            if at > len(data):
                raise Malformed('layout dimensions past the end')
        offset, length = struct.unpack_from('<II', data, at)
        at = _align(at + 8, 8) if length else at + 8
        if at + 8 * length > len(data):
            raise Malformed(f'{len(data)} bytes, too short for {length} values')
        values = struct.unpack_from(f'<{length}d', data, at)
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for a Float64MultiArray') from None
    return offset, values


def read_tf_message(data: bytes) -> Iterator[Tuple[Stamped, bytes, tuple]]:
    """Yield (header, child_frame_id, (w, x, y, z)) of each transform of a TFMessage."""
    try:
        (count,) = _U32.unpack_from(data, 4)
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for a TFMessage') from None
    if 8 + count * 72 > len(data):
        raise Malformed(f'{len(data)} bytes, too short for {count} transforms')
    at = 8
    for _ in range(count):
        stamped, end = read_header(data, _align(at, 4))
        child_at = _align(end, 4)
        try:
            end = _string_end(data, child_at)
        except struct.error:
            raise Malformed(f'{len(data)} bytes, too short for child_frame_id') from None
        at = _align(end, 8)
        x, y, z, w = _doubles(_D4, data, at + 24)
        at += 56
        yield stamped, data[child_at + 4:end - 1], (w, x, y, z)


class PoseArrayView(NamedTuple):
    """A serialized PoseArray, read without building its Pose objects."""

    stamped: Stamped
    prefix: bytes       # everything before the first pose: header, count, padding
    poses: Any          # (N, 7) float64: position x, y, z, orientation x, y, z, w


def read_pose_array(data: bytes) -> PoseArrayView:
    """Return the header, the sequence prefix and the (N, 7) poses of a PoseArray."""
    import numpy as np

    stamped, end = read_header(data)
    count_at = _align(end, 4)
    try:
        (count,) = _U32.unpack_from(data, count_at)
    except struct.error:
        raise Malformed(f'{len(data)} bytes, too short for the pose count') from None
    start = _align(count_at + 4, 8) if count else count_at + 4
    if start + count * 56 > len(data):
        raise Malformed(f'{len(data)} bytes, too short for {count} poses')
    poses = np.frombuffer(data, dtype='<f8', count=count * 7, offset=start)
    return PoseArrayView(stamped, CDR_LE + data[4:start], poses.reshape(count, 7))


# --- writers: values -> bytes ----------------------------------------------------------------

def stamped_prefix(header: bytes) -> bytes:
    """Return encapsulation, ``header`` and the padding to the next 8-byte field."""
    return CDR_LE + header + _PAD[-len(header) % 8]


def quaternion_stamped(prefix: bytes, q_wxyz: Sequence[float]) -> bytes:
    """Return geometry_msgs/msg/QuaternionStamped bytes (``prefix`` from stamped_prefix)."""
    return prefix + _D4.pack(q_wxyz[1], q_wxyz[2], q_wxyz[3], q_wxyz[0])


def vector3_stamped(prefix: bytes, v: Sequence[float]) -> bytes:
    """Return geometry_msgs/msg/Vector3Stamped bytes (``prefix`` from stamped_prefix)."""
    return prefix + _D3.pack(v[0], v[1], v[2])


class _Buffer:
    """Append CDR fields to a byte list, aligned relative to the CDR body."""

    __slots__ = ('parts', 'size')

    def __init__(self, head: bytes = b'') -> None:
        self.parts: List[bytes] = [CDR_LE, head]
        self.size = len(head)

    def align(self, alignment: int) -> None:
        pad = -self.size % alignment
        if pad:
            self.parts.append(_PAD[pad])
            self.size += pad

    def raw(self, data: bytes) -> None:
        self.parts.append(data)
        self.size += len(data)

    def u32(self, value: int) -> None:
        self.align(4)
        self.raw(_U32.pack(value))

    def string(self, text: Any) -> None:
        data = text.encode('utf-8') if isinstance(text, str) else bytes(text)
        self.u32(len(data) + 1)
        self.raw(data + b'\0')

    def value(self) -> bytes:
        return b''.join(self.parts)


class Status(NamedTuple):
    """One diagnostic_msgs/msg/DiagnosticStatus to serialize."""

    level: int
    name: str
    message: str
    hardware_id: Any        # str or bytes
    values: Sequence[Tuple[str, str]]


def diagnostic_array(header: bytes, statuses: Sequence[Status]) -> bytes:
    """Return diagnostic_msgs/msg/DiagnosticArray bytes with ``header`` copied."""
    out = _Buffer(header)
    out.u32(len(statuses))
    for status in statuses:
        out.raw(bytes((status.level,)))
        out.string(status.name)
        out.string(status.message)
        out.string(status.hardware_id)
        out.u32(len(status.values))
        for key, value in status.values:
            out.string(key)
            out.string(value)
    return out.value()


def header_bytes(sec: int, nanosec: int, frame_id: bytes = b'') -> bytes:
    """Return a serialized std_msgs/msg/Header."""
    return _HEADER.pack(sec, nanosec, len(frame_id) + 1) + frame_id + b'\0'


def multiarray_n_by_3(values: Any) -> bytes:
    """Return std_msgs/msg/Float64MultiArray bytes of an (N, 3) array, layout rows, cols."""
    import numpy as np

    rows = int(values.shape[0])
    out = _Buffer()
    out.u32(2)
    out.string('rows')
    out.u32(rows)
    out.u32(3 * rows)
    out.string('cols')
    out.u32(3)
    out.u32(3)
    out.u32(0)                  # data_offset
    out.u32(3 * rows)
    if rows:
        out.align(8)
        out.raw(np.ascontiguousarray(values, dtype='<f8').tobytes())
    return out.value()


def pose_array_bytes(view: PoseArrayView, orientations_xyzw: Any) -> bytes:
    """Return PoseArray bytes: header and positions of ``view``, the given orientations."""
    import numpy as np

    poses = np.array(view.poses, dtype='<f8', copy=True)
    poses[:, 3:7] = orientations_xyzw
    return view.prefix + poses.tobytes()
