"""
Write the converter's outputs as serialized CDR bytes, with no message object.

Every output is little-endian plain CDR (XCDR1) with the encapsulation header
``00 01 00 00``: the stamped outputs start with the input's header bytes copied as they are
(:func:`stamped_prefix`, computed once per message and passed to each writer), then the
numbers packed with a precompiled :class:`struct.Struct` or numpy. No writer writes a
negative zero: ``-0.0`` is written as ``0.0`` (``x + 0.0`` is ``x`` for every other float),
so a subscriber never prints ``-0``. The bytes deserialize to the same values as rclpy's
``serialize_message`` of the same message (zeros positive) and equal its bytes except in
padding (rclpy leaves padding bytes uninitialised; these are 0). Only
:func:`multiarray_n_by_3` and :func:`pose_array_bytes` import numpy.

These are the byte layouts of every output: the pipeline (:mod:`rot_convert.pipeline`)
calls them and packs nothing itself.
"""

import functools
import struct
from typing import Any, List, NamedTuple, Sequence, Tuple, Union

#: The encapsulation header the writers put in front of every body.
ENCAPSULATION = b'\x00\x01\x00\x00'

_PADS = tuple(b'\x00' * n for n in range(8))
_U32 = struct.Struct('<I')
_HEAD = struct.Struct('<iII')
_D3 = struct.Struct('<3d').pack
_D4 = struct.Struct('<4d').pack
_D9 = struct.Struct('<9d').pack


def header_bytes(sec: int, nanosec: int, frame_id: str = '') -> bytes:
    """
    Return a serialized Header, for the outputs of input that has none (matrix input).

    :raises struct.error: for ``sec`` outside int32 or ``nanosec`` outside uint32.
    """
    text = frame_id.encode('utf-8')
    return _HEAD.pack(sec, nanosec, len(text) + 1) + text + b'\x00'


#: The serialized Header of stamp 0 and frame_id ''.
EMPTY_HEADER = header_bytes(0, 0)


def stamped_prefix(header: bytes) -> bytes:
    """
    Return the encapsulation, ``header`` and the padding to the first double.

    The common start of every output that is a Header followed by doubles
    (QuaternionStamped, Vector3Stamped): compute it once per message and give it to
    :func:`quaternion_stamped` and :func:`vector3_stamped`.
    """
    return ENCAPSULATION + header + _PADS[-len(header) & 7]


def quaternion_stamped(prefix: bytes, xyzw: Sequence[float]) -> bytes:
    """Return a serialized QuaternionStamped: ``prefix`` (:func:`stamped_prefix`), x, y, z, w."""
    x, y, z, w = xyzw
    return prefix + _D4(x + 0.0, y + 0.0, z + 0.0, w + 0.0)


def quaternion_stamped_wxyz(prefix: bytes, wxyz: Sequence[float]) -> bytes:
    """
    Return a serialized QuaternionStamped of a quaternion given scalar first (w, x, y, z).

    The same bytes as :func:`quaternion_stamped` of ``(x, y, z, w)``, for a caller holding
    the core's order: the reordering costs no tuple and no second call per message.
    """
    w, x, y, z = wxyz
    return prefix + _D4(x + 0.0, y + 0.0, z + 0.0, w + 0.0)


def vector3_stamped(prefix: bytes, xyz: Sequence[float]) -> bytes:
    """Return a serialized Vector3Stamped: ``prefix`` (:func:`stamped_prefix`), x, y, z."""
    x, y, z = xyz
    return prefix + _D3(x + 0.0, y + 0.0, z + 0.0)


def with_frame_id(header: bytes, frame_id: bytes) -> bytes:
    """Return a serialized Header with the stamp of ``header`` and ``frame_id`` (UTF-8)."""
    return header[:8] + _U32.pack(len(frame_id) + 1) + frame_id + b'\x00'


def pose_array_prefix(header: bytes, count: int) -> bytes:
    """Return the bytes of a serialized PoseArray before its first pose."""
    out = _Buffer(header)
    out.u32(count)
    if count:
        out.align(8)
    return out.value()


class _Buffer:
    """Append CDR fields to a byte list, aligned relative to the CDR body."""

    __slots__ = ('parts', 'size')

    def __init__(self, head: bytes = b'') -> None:
        self.parts: List[bytes] = [ENCAPSULATION, head]
        self.size = len(head)

    def align(self, alignment: int) -> None:
        pad = -self.size % alignment
        if pad:
            self.parts.append(_PADS[pad])
            self.size += pad

    def raw(self, data: bytes) -> None:
        self.parts.append(data)
        self.size += len(data)

    def u32(self, value: int) -> None:
        self.align(4)
        self.raw(_U32.pack(value))

    def string(self, text: Union[str, bytes]) -> None:
        data = text.encode('utf-8') if isinstance(text, str) else bytes(text)
        self.u32(len(data) + 1)
        self.raw(data + b'\0')

    def value(self) -> bytes:
        return b''.join(self.parts)


@functools.lru_cache(maxsize=64)
def _multiarray_prefix(rows: int) -> bytes:
    """
    Return a Float64MultiArray's bytes up to its data: layout (dims rows, cols) and count.

    It depends on ``rows`` only, and a stream's arrays mostly keep their length: each of the
    last lengths is laid out once.
    """
    out = _Buffer()
    out.u32(2)
    for label, size, stride in (('rows', rows, 3 * rows), ('cols', 3, 3)):
        out.string(label)
        out.u32(size)
        out.u32(stride)
    out.u32(0)                  # data_offset
    out.u32(3 * rows)
    if rows:
        out.align(8)
    return out.value()


_MATRIX_PREFIX = _multiarray_prefix(3)


def matrix_3x3(rows: Sequence[Sequence[float]]) -> bytes:
    """
    Return the serialized ``~/matrix`` Float64MultiArray of three rows (row-major).

    Layout: dims ``rows`` (size 3, stride 9) and ``cols`` (size 3, stride 3),
    ``data_offset`` 0, 9 values.
    """
    r0, r1, r2 = rows
    return _MATRIX_PREFIX + _D9(r0[0] + 0.0, r0[1] + 0.0, r0[2] + 0.0, r1[0] + 0.0,
                                r1[1] + 0.0, r1[2] + 0.0, r2[0] + 0.0, r2[1] + 0.0,
                                r2[2] + 0.0)


def multiarray_n_by_3(values: Any) -> bytes:
    """Return the Float64MultiArray of an (N, 3) array: layout rows (N), cols (3)."""
    import numpy as np
    return (_multiarray_prefix(int(values.shape[0]))
            + (np.asarray(values, dtype='<f8') + 0.0).tobytes())


def pose_array_bytes(view: Any, orientations_xyzw: Any) -> bytes:
    """
    Return a serialized PoseArray: the prefix and positions of ``view``, new orientations.

    ``view`` is a :class:`rot_convert.cdr.read.PoseArrayView`; ``orientations_xyzw`` is
    (N, 4) in ROS order x, y, z, w. The positions are the input's bytes, as they are.
    """
    import numpy as np
    poses = np.array(view.poses, dtype='<f8', copy=True)
    poses[:, 3:7] = np.asarray(orientations_xyzw) + 0.0
    return view.prefix + poses.tobytes()


class Status(NamedTuple):
    """One diagnostic_msgs/msg/DiagnosticStatus to serialize; ``level`` 0 OK ... 3 STALE."""

    level: int
    name: str
    message: str
    hardware_id: str
    values: Sequence[Tuple[str, str]]


def diagnostic_array(header: bytes, statuses: Sequence[Status]) -> bytes:
    """Return a serialized DiagnosticArray with ``header`` copied and the given statuses."""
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
