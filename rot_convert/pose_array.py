"""
Convert geometry_msgs/msg/PoseArray messages in one numpy batch call, with no node involved.

The ``pose_array`` input of the converter: the node subscribes raw (serialized CDR bytes),
this module reads the N poses straight out of the bytes into an (N, 7) array, converts the
N orientations with :func:`rot_convert.core.batch.convert_quaternions` (``on_error='mask'``),
and writes ``~/quaternions`` back as bytes: the input's header and positions byte for byte,
the converted orientations in place of the input's. Building N Pose objects in Python would
cost more than the conversion itself, so neither direction does.

Bytes not in little-endian XCDR1 (what rmw_fastrtps writes on every common CPU) are first
deserialized and serialized again with rclpy; the results are the same.

A rejected element (NaN, zero or far from unit) does not stop its message and keeps its
index: its orientation in ``~/quaternions`` is the null quaternion (0, 0, 0, 0), which no
consumer can take for a rotation, its rows of ``~/euler_array`` and ``~/axis_angle_array``
are 0, 0, 0, and ``~/singularity`` gets an ERROR status that names it. No output ever
carries NaN. Every element
whose report is not OK gets one status; ``hardware_id`` is ``<frame_id>[<index>]`` and the
first key/value is ``index``.
"""

from array import array
import struct
from typing import List, NamedTuple, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import PoseArray
import numpy as np
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import adapters
from rot_convert.core import batch
from rot_convert.core.errors import RotationError
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Level
from rot_convert.core.report import Thresholds
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout

#: Encapsulation header of little-endian plain CDR (XCDR1).
CDR_LE = b'\x00\x01'

#: Doubles per serialized Pose: position x, y, z, orientation x, y, z, w.
POSE_DOUBLES = 7


class PoseArrayView(NamedTuple):
    """A serialized PoseArray, read without building its Pose objects."""

    prefix: bytes       # everything before the first pose: header, count, padding
    frame_id: str
    stamp: Tuple[int, int]
    poses: np.ndarray   # (N, 7): position x, y, z, orientation x, y, z, w


def _align(offset: int, alignment: int) -> int:
    """Return ``offset`` rounded up to a multiple of ``alignment``."""
    return offset + (-offset) % alignment


def read_pose_array(data: bytes) -> PoseArrayView:
    """
    Return the header, the sequence prefix and the (N, 7) poses of a serialized PoseArray.

    :raises ValueError: for bytes that are not a serialized PoseArray.
    """
    if data[:2] != CDR_LE:
        # Another encoding (big endian): let rclpy read it and write it the way we read.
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


def pose_array_bytes(view: PoseArrayView, orientations_xyzw: np.ndarray) -> bytes:
    """
    Return the serialized ``~/quaternions`` PoseArray: header and positions of ``view``.

    ``orientations_xyzw`` is (N, 4) in ROS order x, y, z, w.
    """
    poses = np.array(view.poses, dtype='<f8', copy=True)
    poses[:, 3:7] = orientations_xyzw
    return view.prefix + poses.tobytes()


def continuous_flip(q_wxyz: np.ndarray, previous: Optional[np.ndarray]) -> np.ndarray:
    """
    Return ``q_wxyz`` with each row in the hemisphere of the same row of the last message.

    The ``continuous`` sign policy for arrays: element i follows element i of the previous
    message (the same body, tracked over time), with the scalar path's tie rule (a dot of
    exactly 0 keeps the row). Without a previous message of the same length, rows are kept.
    """
    if previous is None or previous.shape != q_wxyz.shape:
        return q_wxyz
    dot = np.einsum('ij,ij->i', q_wxyz, previous)
    flip = dot < 0.0
    if not flip.any():
        return q_wxyz
    out = q_wxyz.copy()
    out[flip] *= -1.0
    return out


def convert_poses(
    view: PoseArrayView,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[np.ndarray] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> batch.BatchConversion:
    """
    Convert the orientations of a PoseArray view in one batch call (``on_error='mask'``).

    ``previous`` is the (N, 4) w, x, y, z output of the last message, for ``continuous``.
    """
    o = view.poses[:, 3:7]
    q = np.column_stack((o[:, 3], o[:, 0], o[:, 1], o[:, 2]))
    if sign == 'continuous':
        q = continuous_flip(q, previous)
        sign = 'keep'
    return batch.convert_quaternions(
        q, sequence=sequence, sign=sign, thresholds=thresholds, on_error='mask')


def xyzw_of(conversion: batch.BatchConversion) -> np.ndarray:
    """Return the (N, 4) converted quaternions in ROS order x, y, z, w; rejected rows 0."""
    q = conversion.quaternion
    return voided(np.column_stack((q[:, 1], q[:, 2], q[:, 3], q[:, 0])), conversion.valid)


def voided(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """Return ``values`` with the rows of rejected elements (NaN in the batch result) zeroed."""
    if valid.all():
        return values
    out = values.copy()
    out[~valid] = 0.0
    return out


def first_invalid(conversion: batch.BatchConversion) -> Optional[int]:
    """Return the index of the first rejected element, or None."""
    invalid = np.flatnonzero(~conversion.valid)
    return int(invalid[0]) if invalid.size else None


def multiarray_n_by_3(values: np.ndarray) -> Float64MultiArray:
    """Build an N x 3 Float64MultiArray (``~/euler_array``, ``~/axis_angle_array``)."""
    rows = values.shape[0]
    msg = Float64MultiArray(layout=MultiArrayLayout(
        dim=[MultiArrayDimension(label='rows', size=rows, stride=3 * rows),
             MultiArrayDimension(label='cols', size=3, stride=3)],
        data_offset=0))
    msg.data = array('d', np.ascontiguousarray(values, dtype=np.float64).tobytes())
    return msg


def euler_in_unit(angles: np.ndarray, angle_unit: str) -> np.ndarray:
    """Return (N, 3) Euler angles in radians converted to ``angle_unit``."""
    return np.degrees(angles) if angle_unit == 'deg' else angles


def statuses(
    name: str, frame_id: str, conversion: batch.BatchConversion, input_type: str,
    counters: Optional[object] = None,
) -> List[DiagnosticStatus]:
    """
    Return one ``~/singularity`` status per element whose report is not OK, in index order.

    With ``counters`` (a :class:`rot_convert.diagnostics.ConversionCounters`), also count
    every element: rejected by reason, or converted with its report's figures. Only the
    elements that have report messages cost Python work; the others are counted at once.
    """
    thresholds = conversion.thresholds
    valid = conversion.valid
    noted = (conversion.level != int(Level.OK)) | (
        valid & (conversion.angle < thresholds.axis_angle_warn_margin))
    found = []
    for index in np.flatnonzero(noted).tolist():
        hardware_id = f'{frame_id}[{index}]'
        if not valid[index]:
            error = RotationError(str(conversion.errors[index]), str(conversion.reasons[index]))
            if counters is not None:
                counters.reject(error.reason)
            status = adapters.rejected_status(name, hardware_id, error, input_type)
        else:
            report = conversion.report(index)
            if counters is not None:
                counters.record(report)
            if report.level == Level.OK:
                continue
            status = adapters.singularity_status(name, hardware_id, report, input_type)
        status.values.insert(0, KeyValue(key='index', value=str(index)))
        found.append(status)
    if counters is not None:
        counters.converted += int(np.count_nonzero(valid & ~noted))
    return found
