"""
Messages republished whole: every field of an Imu, Odometry, pose, Transform or MagneticField.

The converter's whole-message outputs (``imu``, ``odometry``, ``pose``,
``pose_with_covariance``, ``transform``, ``magnetic_field``) carry every field of their
input in the output conventions. Each of those message types is a Header, for some a
``child_frame_id``, then doubles only, so one :class:`Layout` per type says everything the
codec and the frame step need: where each field's doubles are and what the field is, its
**role**:

=================== =================================================================
role                fields
=================== =================================================================
``orientation``     the orientation, x, y, z, w (Imu, pose, Odometry, Transform)
``world_vector``    a position or translation, in the header's world frame
``body_vector``     a vector measured in the body: Imu rates and acceleration,
                    Odometry's twist (in its ``child_frame_id``), the magnetic field
``body_covariance`` a 3x3 covariance of the body (the Imu's three, the magnetic field's)
``world_covariance`` a 6x6 pose covariance, in the header's world frame
``twist_covariance`` a 6x6 twist covariance, in the body frame
=================== =================================================================

(:mod:`rot_convert.core.frames` has the formula of each role.) :func:`read_whole` takes a
message out of its bytes as a :class:`WholeMessage`: its header, its child frame id and all
its doubles in message order; :func:`whole_bytes` writes one back, with a header and child
frame id of the caller's. The readers check the bytes as those of
:mod:`rot_convert.cdr.read` do (the same length rules: they call them first), and the
writer writes no negative zero.
"""

import struct
from typing import Callable, NamedTuple, Optional, Tuple

from rot_convert.cdr import read
from rot_convert.cdr.write import ENCAPSULATION

_U32 = struct.Struct('<I')
_PADS = tuple(b'\x00' * n for n in range(8))
_new = tuple.__new__

ORIENTATION = 'orientation'
WORLD_VECTOR = 'world_vector'
BODY_VECTOR = 'body_vector'
BODY_COVARIANCE = 'body_covariance'
WORLD_COVARIANCE = 'world_covariance'
TWIST_COVARIANCE = 'twist_covariance'


class Field(NamedTuple):
    """One field of a whole message: its name, its doubles ``[start:end]`` and its role."""

    name: str
    start: int
    end: int
    role: str


class Layout(NamedTuple):
    """
    The doubles of one message type after its header (and child frame id).

    ``check`` is the reader of :mod:`rot_convert.cdr.read` that checks the bytes (and returns
    None for another encoding); ``child_frame``: a ``child_frame_id`` follows the header.
    """

    name: str                   # the input type
    type_name: str
    check: Callable[[bytes], Optional[read.Reading]]
    child_frame: bool
    fields: Tuple[Field, ...]

    @property
    def count(self) -> int:
        """Return the number of doubles of the message."""
        return self.fields[-1].end

    def field(self, name: str) -> Field:
        """Return the field called ``name``."""
        return next(f for f in self.fields if f.name == name)

    def role_of(self, role: str) -> Optional[Field]:
        """Return the first field of ``role``, or None."""
        return next((f for f in self.fields if f.role == role), None)


def _layout(name: str, type_name: str, check: Callable, child_frame: bool,
            *fields: Tuple[str, int, str]) -> Layout:
    """Return the layout of fields given as (name, count of doubles, role), in order."""
    laid, at = [], 0
    for field, count, role in fields:
        laid.append(Field(field, at, at + count, role))
        at += count
    return Layout(name, type_name, check, child_frame, tuple(laid))


_POSE = (('position', 3, WORLD_VECTOR), ('orientation', 4, ORIENTATION))

#: The layout of each message type republished whole, by its ``input_type``.
LAYOUTS = {
    'imu': _layout(
        'imu', 'sensor_msgs/Imu', read.read_imu, False,
        ('orientation', 4, ORIENTATION), ('orientation_covariance', 9, BODY_COVARIANCE),
        ('angular_velocity', 3, BODY_VECTOR), ('angular_velocity_covariance', 9, BODY_COVARIANCE),
        ('linear_acceleration', 3, BODY_VECTOR),
        ('linear_acceleration_covariance', 9, BODY_COVARIANCE)),
    'pose': _layout('pose', 'geometry_msgs/PoseStamped', read.read_pose_stamped, False, *_POSE),
    'pose_with_covariance': _layout(
        'pose_with_covariance', 'geometry_msgs/PoseWithCovarianceStamped',
        read.read_pose_with_covariance_stamped,
        False, *_POSE, ('covariance', 36, WORLD_COVARIANCE)),
    'odometry': _layout(
        'odometry', 'nav_msgs/Odometry', read.read_odometry, True, *_POSE,
        ('pose_covariance', 36, WORLD_COVARIANCE), ('linear', 3, BODY_VECTOR),
        ('angular', 3, BODY_VECTOR), ('twist_covariance', 36, TWIST_COVARIANCE)),
    'transform': _layout(
        'transform', 'geometry_msgs/TransformStamped', read.read_transform_stamped, True,
        ('translation', 3, WORLD_VECTOR), ('rotation', 4, ORIENTATION)),
    'magnetic_field': _layout(
        'magnetic_field', 'sensor_msgs/MagneticField', read.read_magnetic_field, False,
        ('magnetic_field', 3, BODY_VECTOR), ('magnetic_field_covariance', 9, BODY_COVARIANCE)),
}

_UNPACK = {name: struct.Struct(f'<{layout.count}d').unpack_from
           for name, layout in LAYOUTS.items()}
_PACK = {layout.count: struct.Struct(f'<{layout.count}d').pack for layout in LAYOUTS.values()}


class WholeMessage(NamedTuple):
    """
    Every field of one serialized message of a :class:`Layout`.

    ``header``: the serialized Header, as in :class:`rot_convert.cdr.read.Reading`;
    ``child_frame_id``: the child frame id's bytes (no NUL), None for a type without one;
    ``values``: every double of the message, in message order (the layout's fields).
    """

    header: bytes
    child_frame_id: Optional[bytes]
    values: Tuple[float, ...]

    frame_id = read.HEADER_FRAME_ID
    stamp = read.HEADER_STAMP


def read_whole(input_type: str, data: bytes) -> Optional[WholeMessage]:
    """
    Return every field of a serialized message of ``input_type`` (a key of :data:`LAYOUTS`).

    None if the bytes are not little-endian plain CDR (the caller re-encodes them).

    :raises MalformedMessage: for bytes that are no serialized message of the type.
    """
    layout = LAYOUTS[input_type]
    if type(data) is not bytes:
        data = bytes(data)
    reading = layout.check(data)
    if reading is None:
        return None
    end = 4 + len(reading.header)
    child = None
    if layout.child_frame:
        at = end + (-end & 3)
        (length,) = _U32.unpack_from(data, at)
        end = at + 4 + length
        child = data[at + 4:end - 1]
    return _new(WholeMessage, (reading.header, child,
                               _UNPACK[input_type](data, end + ((4 - end) & 7))))


def whole_prefix(header: bytes, child_frame_id: Optional[bytes] = None) -> bytes:
    """
    Return the bytes of a whole message before its first double.

    The encapsulation, ``header``, the ``child_frame_id`` string (UTF-8 bytes, no NUL) when
    not None, and the padding to 8 (relative to the body).
    """
    end = len(header)
    if child_frame_id is None:
        return ENCAPSULATION + header + _PADS[-end & 7]
    pad = _PADS[-end & 3]
    end += len(pad) + 5 + len(child_frame_id)
    return (ENCAPSULATION + header + pad + _U32.pack(len(child_frame_id) + 1)
            + child_frame_id + b'\x00' + _PADS[-end & 7])


def whole_bytes(header: bytes, child_frame_id: Optional[bytes],
                values: Tuple[float, ...]) -> bytes:
    """
    Return a serialized whole message: :func:`whole_prefix`, then ``values``.

    ``values``: every double of the message in message order (as
    :attr:`WholeMessage.values`); a negative zero is written as 0.0.
    """
    return whole_prefix(header, child_frame_id) + _PACK[len(values)](*[v + 0.0 for v in values])
