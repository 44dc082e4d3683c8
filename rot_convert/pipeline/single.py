"""
One single-orientation message, as bytes, to what it publishes, as bytes, in order.

:class:`SinglePipeline` is the per-message path of the ``converter`` node and of
``rot-convert bag`` alike: read (:mod:`rot_convert.cdr.read`), convert with the state between
messages (:class:`rot_convert.core.stream.OrientationStream`), write (:mod:`rot_convert.cdr.write`)
and count (:class:`rot_convert.pipeline.counts.Counts`). The outputs copy the input's header
bytes; ``~/singularity`` gets a DiagnosticArray for every conversion whose report is not OK
and an ERROR status for every rejected input, with the words of
:mod:`rot_convert.pipeline.status`. Bytes that are no serialized message of the input type
are rejected with reason ``malformed``; bytes in another encoding are re-encoded by the
caller's ``reencode`` and take the same path. Nothing here imports ROS.

Frames: the stream options' ``frames`` (:mod:`rot_convert.core.frames`) put every output in
ENU and the output body frame (the core applies them; None, the default, does nothing), and
a non-empty ``output_frame_id`` replaces the frame_id of every output's header. For Imu
input, the ``imu`` output republishes the whole message in those frames
(:meth:`SinglePipeline.process_imu`).
"""

import math
import struct
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Tuple

from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.read import ImuMessage
from rot_convert.cdr.read import read_imu_message
from rot_convert.cdr.write import diagnostic_array
from rot_convert.cdr.write import imu_bytes
from rot_convert.cdr.write import matrix_3x3
from rot_convert.cdr.write import stamped_prefix
from rot_convert.cdr.write import Status
from rot_convert.cdr.write import with_frame_id
from rot_convert.core.convention import in_ros_order
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.frames import output_covariance_from_input
from rot_convert.core.frames import output_vector_from_input
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.report import Level
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.status import rejection_fields
from rot_convert.pipeline.status import singularity_fields
from rot_convert.pipeline.status import StatusFields

#: What a message publishes: (target, serialized bytes) in publishing order.
Published = List[Tuple[Any, bytes]]

#: Returns the header of the outputs of a message that has no readable header of its own.
HeaderFn = Callable[[], bytes]

_D3 = struct.Struct('<3d').pack
_D4 = struct.Struct('<4d').pack
_OK = Level.OK


def status(fields: StatusFields, name: str, hardware_id: str) -> Status:
    """Return the serializable status of :mod:`rot_convert.pipeline.status` fields."""
    return Status(int(fields.level), name, fields.message, hardware_id, fields.values)


class Last(NamedTuple):
    """What the last message gave, kept for a caller that also tabulates (the bag's CSV)."""

    header: bytes
    conversion: Any         # the core's Conversion, None when rejected
    euler: Any              # the Euler angles in the angle unit, None when rejected
    message: str            # the rejection text, '' when converted


class SinglePipeline:
    """
    Convert the messages of one ``input_type`` carrying one orientation each.

    :param input_type: a row of :data:`rot_convert.cdr.inputs.INPUTS`; it is also the
        ``input_type`` the statuses name.
    :param targets: what each output is published to, by name: ``quaternion``, ``euler``,
        ``axis_angle``, ``matrix``, ``singularity`` (the handles are given back as they are).
    :param status_name: the ``name`` of the ``~/singularity`` statuses.
    :param reencode: turns a payload in another CDR encoding into little-endian plain CDR,
        raising :class:`rot_convert.cdr.read.MalformedMessage`.
    :param counts: where the messages are counted (a new :class:`Counts` if None).
    :param on_reject: called with every rejection (the node logs it).
    :param keep: keep :attr:`last` after each message.
    :param output_frame_id: when not empty, the frame_id of every output (the input's
        stamp is kept).
    """

    def __init__(self, input_type: str, targets: Dict[str, Any], status_name: str,
                 reencode: Callable[[bytes], bytes], counts: Optional[Counts] = None,
                 on_reject: Optional[Callable[[RotationError], None]] = None,
                 keep: bool = False, output_frame_id: str = '') -> None:
        row = INPUTS[input_type]
        self.input_type = input_type
        self.kind = row.kind
        self.counts = Counts() if counts is None else counts
        self.stream = OrientationStream(row.kind)
        self.last: Optional[Last] = None
        self._read = row.reader
        self._imu = input_type == 'imu'
        self._reencode = reencode
        self._status_name = status_name
        self._on_reject = on_reject
        self._keep = keep
        get = targets.get
        self._quaternion = get('quaternion')
        self._euler = get('euler')
        self._axis_angle = get('axis_angle')
        self._matrix = get('matrix')
        self._imu_output = get('imu') if self._imu else None
        self._singularity = targets['singularity']
        self._frame_id = output_frame_id.encode('utf-8') if output_frame_id else None

    def process(self, data: bytes, settings: Any, no_header: HeaderFn) -> Published:
        """
        Convert one serialized message; return what it publishes, in order.

        ``settings``: anything with ``stream`` (:class:`StreamOptions`) and ``outputs`` (the
        names to publish), as :class:`rot_convert.node.params.Settings`. ``no_header``: the header
        of the outputs of input that has none (matrix) and of the rejection of bytes whose
        header cannot be read.
        """
        if self._imu_output is not None and 'imu' in settings.outputs:
            return self.process_imu(data, settings, no_header)
        self.counts.received += 1
        try:
            reading = self._read(data)
            if reading is None:
                reading = self._read(self._reencode(data))
        except RotationError as error:      # malformed, or matrix input without 9 values
            return [self._reject(no_header(), error)]
        if self._imu and reading.covariance0 == -1.0:   # no orientation (REP 145)
            self.counts.skipped_no_orientation += 1
            if self._keep:
                self.last = None
            return []
        header = reading.header
        return self.convert(no_header() if header is None else header, reading.values,
                            settings)

    def convert(self, header: bytes, values: Tuple[float, ...], settings: Any,
                imu: Optional[ImuMessage] = None) -> Published:
        """
        Convert the values of one message (ROS order) with its serialized ``header``.

        The part of :meth:`process` after the read, for a reader of its own (each transform
        of a TFMessage). With ``imu``, the whole Imu message, its ``imu`` output follows the
        others.
        """
        if self._frame_id is not None:
            header = with_frame_id(header, self._frame_id)
        kind = self.kind
        if kind == 'quaternion':
            value: Any = quaternion_from_xyzw(values)
        elif kind == 'matrix':
            value = (values[0:3], values[3:6], values[6:9])
        else:
            value = values
        try:
            conversion = self.stream.convert(value, settings.stream)
        except RotationError as error:
            if kind == 'quaternion':
                error = in_ros_order(error, value)
            return [self._reject(header, error)]
        report = conversion.report
        self.counts.record(report)
        outputs = settings.outputs
        prefix = stamped_prefix(header)
        published = []
        euler = None
        if 'quaternion' in outputs:
            q = conversion.quaternion
            published.append((self._quaternion, prefix + _D4(q[1], q[2], q[3], q[0])))
        if 'euler' in outputs or self._keep:
            e = euler = euler_in_unit(conversion.euler, settings.stream.angle_unit)
            if 'euler' in outputs:
                published.append((self._euler, prefix + _D3(e[0], e[1], e[2])))
        if 'axis_angle' in outputs:
            r = conversion.rotation_vector
            published.append((self._axis_angle, prefix + _D3(r[0], r[1], r[2])))
        if 'matrix' in outputs:
            published.append((self._matrix, matrix_3x3(conversion.matrix)))
        if imu is not None:
            q = conversion.quaternion
            published.append((self._imu_output, self._imu_bytes(
                header, imu, (q[1], q[2], q[3], q[0]), settings)))
        if report.level != _OK:
            fields = singularity_fields(report, self.input_type)
            published.append((self._singularity, diagnostic_array(
                header, [status(fields, self._status_name, frame_id_of(header))])))
        if self._keep:
            self.last = Last(header, conversion, euler, '')
        return published

    def process_imu(self, data: bytes, settings: Any, no_header: HeaderFn) -> Published:
        """
        Convert one serialized Imu and republish it whole on the ``imu`` output, too.

        The orientation is converted as by :meth:`process`; the angular velocity and the
        linear acceleration are rotated into the output body frame and the three
        covariances rotated as ``A S A^T`` (a covariance of -1 in ``[0]``, REP 145 "not
        present", is kept). An Imu without orientation is counted as skipped, publishes no
        other output and is still republished, its orientation and flag as given. A
        non-finite angular velocity or linear acceleration (or a non-finite orientation
        flagged absent) rejects the whole message with reason ``non_finite``.
        """
        self.counts.received += 1
        try:
            imu = read_imu_message(data)
            if imu is None:
                imu = read_imu_message(self._reencode(data))
        except RotationError as error:      # malformed
            return [self._reject(no_header(), error)]
        absent = imu.orientation_covariance[0] == -1.0
        header = imu.header
        if self._frame_id is not None:
            header = with_frame_id(header, self._frame_id)
        for field in ('angular_velocity', 'linear_acceleration') + (
                ('orientation',) if absent else ()):
            vector = getattr(imu, field)
            if not all(map(math.isfinite, vector)):
                return [self._reject(header, RotationError(
                    f'expected a finite Imu {field}, got {tuple(vector)}', 'non_finite'))]
        if not absent:
            return self.convert(imu.header, imu.orientation, settings, imu)
        self.counts.skipped_no_orientation += 1
        if self._keep:
            self.last = None
        return [(self._imu_output, self._imu_bytes(header, imu, imu.orientation, settings))]

    @staticmethod
    def _imu_bytes(header: bytes, imu: ImuMessage, orientation: Tuple[float, ...],
                   settings: Any) -> bytes:
        """Return the ``imu`` output: ``orientation`` (x, y, z, w), the rest rotated."""
        frames = settings.stream.frames or IDENTITY_CORRECTION
        return imu_bytes(
            header, orientation,
            output_covariance_from_input(frames, imu.orientation_covariance),
            output_vector_from_input(frames, imu.angular_velocity),
            output_covariance_from_input(frames, imu.angular_velocity_covariance),
            output_vector_from_input(frames, imu.linear_acceleration),
            output_covariance_from_input(frames, imu.linear_acceleration_covariance))

    def _reject(self, header: bytes, error: RotationError) -> Tuple[Any, bytes]:
        """Count a rejected input; return its ``~/singularity`` publication."""
        self.counts.reject(error.reason)
        if self._on_reject is not None:
            self._on_reject(error)
        fields = rejection_fields(error, self.input_type)
        if self._keep:
            self.last = Last(header, None, None, fields.message)
        return (self._singularity, diagnostic_array(
            header, [status(fields, self._status_name, frame_id_of(header))]))
