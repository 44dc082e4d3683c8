"""
One PoseArray message, as bytes, to what it publishes, as bytes, in order.

:class:`ArrayPipeline` is the PoseArray path of the ``converter`` node and of
``rot-convert bag``: the N poses go straight from the bytes into an (N, 7) array
(:func:`rot_convert.cdr.read.read_pose_array`), their orientations are converted in one call
of the batch backend (:meth:`OrientationStream.convert_array`), and ``~/quaternions`` is the
input's bytes with the converted orientations in place. A rejected element keeps its
index: its orientation is the null quaternion (0, 0, 0, 0) and its rows of
``~/euler_array`` and ``~/axis_angle_array`` are 0, 0, 0, so no output carries NaN; each
element whose report is not OK gets a status on ``~/singularity`` (``hardware_id``
``<frame_id>[<index>]``, first key/value ``index``). A pose whose position is not finite is
rejected the same way (reason ``non_finite``, its position written 0, 0, 0); with frames,
positions are in ENU (``W p``). A message of more poses than ``max_batch_size`` is refused
unconverted (reason ``too_large``, every pose counted).
Nothing here imports ROS; numpy on the first message.
"""

from typing import Any, Callable, Dict, List, Optional, Tuple

from rot_convert.cdr.outputs import selected
from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.read import MalformedMessage
from rot_convert.cdr.read import pose_array_length
from rot_convert.cdr.read import PoseArrayView
from rot_convert.cdr.read import read_pose_array
from rot_convert.cdr.write import diagnostic_array
from rot_convert.cdr.write import EMPTY_HEADER
from rot_convert.cdr.write import multiarray_n_by_3
from rot_convert.cdr.write import pose_array_bytes
from rot_convert.cdr.write import pose_array_prefix
from rot_convert.cdr.write import Status
from rot_convert.cdr.write import with_frame_id
from rot_convert.core.convention import in_ros_order
from rot_convert.core.errors import RotationError
from rot_convert.core.stream import OrientationStream
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.single import HeaderFn
from rot_convert.pipeline.single import Published
from rot_convert.pipeline.single import status
from rot_convert.pipeline.status import element_statuses
from rot_convert.pipeline.status import ElementStatus
from rot_convert.pipeline.status import rejection_fields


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


def euler_rows(conversion: Any, angle_unit: str) -> Any:
    """Return the (N, 3) Euler angles in ``angle_unit`` (rejected rows NaN)."""
    import numpy as np
    return np.degrees(conversion.euler) if angle_unit == 'deg' else conversion.euler


def _non_finite_rows(poses: Any) -> Any:
    """Return the indices of the poses whose position is not finite, or None if there are none."""
    import numpy as np
    if np.isfinite(poses[:, 0:3].sum()):
        return None
    bad = np.flatnonzero(~np.isfinite(poses[:, 0:3]).all(axis=1))
    return bad if bad.size else None


def _without_positions(view: PoseArrayView, rows: Any) -> PoseArrayView:
    """Return ``view`` with the positions of ``rows`` made 0 (no NaN is ever published)."""
    import numpy as np
    poses = np.array(view.poses, dtype=float)
    poses[rows, 0:3] = 0.0
    return view._replace(poses=poses)


def _reject_rows(conversion: Any, rows: Any, positions: Any) -> None:
    """Mark the elements ``rows`` of a batch conversion rejected for their ``positions``."""
    from rot_convert.core.report import Level
    for row, position in zip(rows.tolist(), positions.tolist()):
        if not conversion.valid[row]:
            continue                # its orientation was rejected first: one reason each
        conversion.valid[row] = False
        conversion.level[row] = int(Level.ERROR)
        conversion.reasons[row] = 'non_finite'
        conversion.errors[row] = (f'expected a finite position (x, y, z), got '
                                  f'({", ".join(map(repr, position))})')


def _in_world(view: PoseArrayView, frames: Any) -> PoseArrayView:
    """Return ``view`` with its positions in ENU (``W p``), the orientations as read."""
    import numpy as np
    from rot_convert.core.batch import output_positions_from_input
    poses = np.array(view.poses, dtype=float)
    poses[:, 0:3] = output_positions_from_input(frames, poses[:, 0:3])
    return view._replace(poses=poses)


def _quaternions(view: PoseArrayView, conversion: Any, euler: Any) -> bytes:
    return pose_array_bytes(view, xyzw_rows(conversion))


def _euler_array(view: PoseArrayView, conversion: Any, euler: Any) -> bytes:
    return multiarray_n_by_3(voided(euler, conversion.valid))


def _axis_angle_array(view: PoseArrayView, conversion: Any, euler: Any) -> bytes:
    return multiarray_n_by_3(voided(conversion.rotation_vector, conversion.valid))


#: How each output of an array conversion is written: its topic (a row of
#: :data:`rot_convert.cdr.outputs.OUTPUTS`) -> ``writer(view, conversion, euler)``, ``euler``
#: the (N, 3) angles in the angle unit.
WRITERS: Dict[str, Callable[[PoseArrayView, Any, Any], bytes]] = {
    'quaternions': _quaternions, 'euler_array': _euler_array,
    'axis_angle_array': _axis_angle_array}


def first_invalid(conversion: Any) -> Optional[int]:
    """Return the index of the first rejected element, or None."""
    import numpy as np
    invalid = np.flatnonzero(~conversion.valid)
    return int(invalid[0]) if invalid.size else None


def array_statuses(name: str, frame_id: str, conversion: Any, input_type: str,
                   counts: Optional[Counts] = None,
                   inputs_wxyz: Any = None) -> Tuple[List[Status], List[ElementStatus]]:
    """
    Return the status of each element whose report is not OK, in index order, and all notes.

    The counting and the texts are :func:`rot_convert.pipeline.status.element_statuses`'.
    """
    elements = element_statuses(conversion, input_type, counts, inputs_wxyz)
    found = [status(e.fields, name, f'{frame_id}[{e.index}]')._replace(
        values=[('index', str(e.index))] + e.fields.values)
        for e in elements if e.fields is not None]
    return found, elements


class ArrayPipeline:
    """
    Convert the PoseArray messages of one input, the N orientations of each in one call.

    :param targets: what each output is published to, by topic (rows of
        :data:`rot_convert.cdr.outputs.OUTPUTS`: ``quaternions``, ``euler_array``,
        ``axis_angle_array``, ``singularity``). Every output the settings select needs
        one; ``singularity`` always.
    :param status_name, reencode, counts, on_reject: as for
        :class:`rot_convert.pipeline.single.SinglePipeline`.
    :param max_batch_size: the most poses a message may have to be converted.
    :param keep: keep :attr:`last` (the view, the conversion, the Euler rows in the angle
        unit and the element notes) after each converted message.
    :param output_world_frame_id: when not empty, the frame_id of the outputs' and the
        statuses' header, which names the world frame of the poses (the input's stamp is
        kept; each status's ``hardware_id`` stays ``<input frame_id>[<index>]``).
    :param output_frame_id: accepted for the signature the node gives every pipeline; a
        PoseArray names no body frame.

    With frames set, the positions of ``quaternions`` are in ENU too: ``W p`` (the
    positions are in the header's world frame).
    """

    input_type = 'pose_array'

    def __init__(self, targets: Dict[str, Any], status_name: str,
                 reencode: Callable[[bytes], bytes], max_batch_size: Optional[int] = None,
                 counts: Optional[Counts] = None,
                 on_reject: Optional[Callable[[RotationError], None]] = None,
                 keep: bool = False, output_frame_id: str = '',
                 output_world_frame_id: str = '') -> None:
        self.counts = Counts() if counts is None else counts
        self.stream = OrientationStream('quaternion')
        self.max_batch_size = max_batch_size
        self.last: Optional[Tuple[PoseArrayView, Any, Any, List[ElementStatus]]] = None
        self._reencode = reencode
        self._status_name = status_name
        self._on_reject = on_reject
        self._keep = keep
        self._frame_id = (output_world_frame_id.encode('utf-8') if output_world_frame_id
                          else None)
        self.retarget(targets)

    def retarget(self, targets: Dict[str, Any]) -> None:
        """Publish to ``targets`` (by topic) from the next message on."""
        self._targets = targets
        self._singularity = targets['singularity']
        self._planned: Any = None

    def _plan(self, outputs: Any) -> None:
        """Lay out what a message publishes with ``outputs``: (target, writer) in order."""
        self._writes = tuple((self._targets[o.topic], WRITERS[o.topic])
                             for o in selected(self.input_type, outputs) if o.topic in WRITERS)
        self._planned = outputs

    def _too_large(self, length: int) -> bool:
        return self.max_batch_size is not None and length > self.max_batch_size

    def process(self, data: bytes, settings: Any,
                no_header: HeaderFn = lambda: EMPTY_HEADER) -> Published:
        """
        Convert one serialized PoseArray; return what it publishes, in order.

        ``settings`` as for :meth:`SinglePipeline.process`; ``no_header``: the header of the
        rejection of bytes whose header cannot be read.
        """
        counts = self.counts
        self.last = None
        length = pose_array_length(data)
        if length is not None and self._too_large(length):
            return [self._refuse(data, length, None, no_header)]
        try:
            view = read_pose_array(data)
            if view is None:
                view = read_pose_array(self._reencode(data))
        except MalformedMessage as error:
            counts.received += 1
            return [self._reject(no_header(), '', error)]
        n = len(view.poses)
        if self._too_large(n):                          # another CDR encoding
            return [self._refuse(data, n, view, no_header)]
        counts.received += n
        frame_id = view.frame_id
        if self._frame_id is not None:
            header = with_frame_id(view.header, self._frame_id)
            view = view._replace(header=header, prefix=pose_array_prefix(header, n))
        quaternions = view.quaternions()
        stream_options = settings.stream
        frames = stream_options.frames
        bad_positions = _non_finite_rows(view.poses)
        if bad_positions is not None:
            given = view.poses[bad_positions, 0:3].copy()
            view = _without_positions(view, bad_positions)
        if frames is not None and not frames.world_is_identity:
            view = _in_world(view, frames)
        try:
            conversion = self.stream.convert_array(quaternions, stream_options)
        except RotationError as error:   # a bad option; rows are masked, never raised
            return [self._reject(EMPTY_HEADER, '', error)]
        if bad_positions is not None:
            _reject_rows(conversion, bad_positions, given)
        if settings.outputs is not self._planned:
            self._plan(settings.outputs)
        euler = euler_rows(conversion, stream_options.angle_unit)
        published = [(target, write(view, conversion, euler)) for target, write in self._writes]
        found, elements = array_statuses(self._status_name, frame_id, conversion,
                                         self.input_type, counts, quaternions)
        if found:
            published.append((self._singularity, diagnostic_array(view.header, found)))
            index = first_invalid(conversion)
            if index is not None and self._on_reject is not None:
                error = in_ros_order(RotationError(
                    str(conversion.errors[index]), str(conversion.reasons[index])),
                    quaternions[index])
                self._on_reject(RotationError(f'pose {index}: {error}', error.reason))
        if self._keep:
            self.last = (view, conversion, euler, elements)
        return published

    def _refuse(self, data: bytes, length: int, view: Optional[PoseArrayView],
                no_header: HeaderFn) -> Tuple[Any, bytes]:
        """Refuse a PoseArray above ``max_batch_size`` unconverted; count its poses."""
        self.counts.received += length
        if view is None:
            try:
                view = read_pose_array(data)    # a view: no copy of the poses
            except MalformedMessage:
                pass
        header = EMPTY_HEADER if view is None else view.header
        return self._reject(header, frame_id_of(header), RotationError(
            f'PoseArray of {length} poses ({len(data)} bytes) exceeds max_batch_size '
            f'({self.max_batch_size}); not converted', 'too_large'), length)

    def _reject(self, header: bytes, hardware_id: str, error: RotationError,
                count: int = 1) -> Tuple[Any, bytes]:
        """Count a rejected message; return its ``~/singularity`` publication."""
        self.counts.reject(error.reason, count)
        if self._on_reject is not None:
            self._on_reject(error)
        return (self._singularity, diagnostic_array(header, [status(
            rejection_fields(error, self.input_type), self._status_name, hardware_id)]))
