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
from typing import Any, Callable, Dict, List, NamedTuple, Optional, Tuple

from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.outputs import selected
from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.read import ImuMessage
from rot_convert.cdr.read import read_imu_message
from rot_convert.cdr.write import diagnostic_array
from rot_convert.cdr.write import imu_bytes
from rot_convert.cdr.write import matrix_3x3
from rot_convert.cdr.write import quaternion_stamped_wxyz
from rot_convert.cdr.write import stamped_prefix
from rot_convert.cdr.write import Status
from rot_convert.cdr.write import vector3_stamped
from rot_convert.cdr.write import with_frame_id
from rot_convert.core.convention import in_ros_order
from rot_convert.core.convert import Conversion
from rot_convert.core.errors import RotationError
from rot_convert.core.euler_uncertainty import covariance_state
from rot_convert.core.euler_uncertainty import euler_covariance_from_rotation_covariance
from rot_convert.core.euler_uncertainty import euler_rates_from_angular_velocity
from rot_convert.core.euler_uncertainty import euler_stddev_from_euler_covariance
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.frames import output_covariance_from_input
from rot_convert.core.frames import output_vector_from_input
from rot_convert.core.quaternion import matrix_from_quaternion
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

_OK = Level.OK
_DEG = 180.0 / math.pi


def status(fields: StatusFields, name: str, hardware_id: str) -> Status:
    """Return the serializable status of :mod:`rot_convert.pipeline.status` fields."""
    return Status(int(fields.level), name, fields.message, hardware_id, fields.values)


def _euler_degrees(prefix: bytes, euler: Any) -> bytes:
    return vector3_stamped(prefix, euler_in_unit(euler, 'deg'))


def _matrix(prefix: bytes, q: Any) -> bytes:
    return matrix_3x3(matrix_from_quaternion(q))


_FIELD = Conversion._fields.index

#: How each output of one conversion is written: its topic (a row of
#: :data:`rot_convert.cdr.outputs.OUTPUTS`) -> (the index of the field of the core's
#: ``Conversion`` it is written from, ``writer(prefix, field)``), ``prefix`` the output
#: header's :func:`rot_convert.cdr.write.stamped_prefix`; Euler angles in radians (in
#: degrees: :data:`EULER_DEGREES`). The ``imu`` output, the whole Imu message, is written by
#: :meth:`SinglePipeline.process_imu`.
WRITERS: Dict[str, Tuple[int, Callable[[bytes, Any], bytes]]] = {
    'quaternion': (_FIELD('quaternion'), quaternion_stamped_wxyz),
    'euler': (_FIELD('euler'), vector3_stamped),
    'axis_angle': (_FIELD('rotation_vector'), vector3_stamped),
    'matrix': (_FIELD('quaternion'), _matrix),
}

#: The ``euler`` writer with ``angle_unit`` ``deg``.
EULER_DEGREES = (_FIELD('euler'), _euler_degrees)

#: The outputs of the Euler angles' uncertainty and rates, from an Imu's orientation
#: covariance and angular velocity (:meth:`SinglePipeline._uncertainty`).
UNCERTAINTY = ('euler_covariance', 'euler_stddev', 'euler_rate')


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
    :param targets: what each output is published to, by topic (rows of
        :data:`rot_convert.cdr.outputs.OUTPUTS`: ``quaternion``, ``euler``, ...,
        ``singularity``; the handles are given back as they are). Every output the settings
        select needs one; ``singularity`` always.
    :param status_name: the ``name`` of the ``~/singularity`` statuses.
    :param reencode: turns a payload in another CDR encoding into little-endian plain CDR,
        raising :class:`rot_convert.cdr.read.MalformedMessage`.
    :param counts: where the messages are counted (a new :class:`Counts` if None).
    :param on_reject: called with every rejection (the node logs it).
    :param keep: keep :attr:`last` after each message.
    :param output_frame_id: when not empty, the frame_id of every output (the input's
        stamp is kept; the ``hardware_id`` of a status stays the input's frame_id).
    :param on_note: called once with each reason the Euler uncertainty outputs of a message
        are left out for (the node logs it as a WARN).
    """

    def __init__(self, input_type: str, targets: Dict[str, Any], status_name: str,
                 reencode: Callable[[bytes], bytes], counts: Optional[Counts] = None,
                 on_reject: Optional[Callable[[RotationError], None]] = None,
                 keep: bool = False, output_frame_id: str = '',
                 on_note: Optional[Callable[[str], None]] = None) -> None:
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
        self._frame_id = output_frame_id.encode('utf-8') if output_frame_id else None
        self._on_note = on_note
        self._noted: set = set()
        self.retarget(targets)

    def retarget(self, targets: Dict[str, Any]) -> None:
        """Publish to ``targets`` (by topic) from the next message on."""
        self._targets = targets
        self._singularity = targets['singularity']
        self._imu_output = targets.get('imu') if self._imu else None
        self._planned: Any = None       # the settings' ``outputs`` the plan was made for
        self._planned_stream: Any = None    # and their ``stream``

    def _plan(self, settings: Any) -> None:
        """Lay out what a message publishes with ``settings``: (target, field, writer)."""
        chosen = [o.topic for o in selected(self.input_type, settings.outputs)]
        degrees = settings.stream.angle_unit == 'deg'
        self._writes = tuple(
            (self._targets[topic],) + (EULER_DEGREES if topic == 'euler' and degrees
                                       else WRITERS[topic])
            for topic in chosen if topic in WRITERS)
        self._with_imu = 'imu' in chosen and self._imu_output is not None
        self._uncertain = tuple((topic, self._targets[topic]) for topic in chosen
                                if topic in UNCERTAINTY)
        self._uncertain_topics = frozenset(topic for topic, _ in self._uncertain)
        self._whole_imu = self._with_imu or bool(self._uncertain)
        self._planned, self._planned_stream = settings.outputs, settings.stream

    def process(self, data: bytes, settings: Any, no_header: HeaderFn) -> Published:
        """
        Convert one serialized message; return what it publishes, in order.

        ``settings``: anything with ``stream`` (:class:`StreamOptions`) and ``outputs`` (the
        names to publish), as :class:`rot_convert.node.params.Settings`. ``no_header``: the header
        of the outputs of input that has none (matrix) and of the rejection of bytes whose
        header cannot be read.
        """
        if settings.outputs is not self._planned or settings.stream is not self._planned_stream:
            self._plan(settings)
        if self._whole_imu:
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
        return self._convert(no_header() if header is None else header, reading.values,
                             settings)

    def convert(self, header: bytes, values: Tuple[float, ...], settings: Any,
                imu: Optional[ImuMessage] = None) -> Published:
        """
        Convert the values of one message (ROS order) with its serialized ``header``.

        The part of :meth:`process` after the read, for a reader of its own (each transform
        of a TFMessage). With ``imu``, the whole Imu message, its ``imu`` output follows the
        others.
        """
        if settings.outputs is not self._planned or settings.stream is not self._planned_stream:
            self._plan(settings)
        return self._convert(header, values, settings, imu)

    def _convert(self, header: bytes, values: Tuple[float, ...], settings: Any,
                 imu: Optional[ImuMessage] = None) -> Published:
        """Do :meth:`convert` with the plan of ``settings`` already made."""
        source = header
        if self._frame_id is not None:
            header = with_frame_id(header, self._frame_id)
        kind = self.kind
        if kind == 'quaternion':
            value: Any = quaternion_from_xyzw(values)
        elif kind == 'matrix':
            value = (values[0:3], values[3:6], values[6:9])
        else:
            value = values
        stream = settings.stream
        try:
            conversion = self.stream.convert(value, stream)
        except RotationError as error:
            if kind == 'quaternion':
                error = in_ros_order(error, value)
            return [self._reject(header, error, source)]
        report = conversion.report
        if report.messages:
            self.counts.record(report)
        else:                               # what record counts of a report that says nothing
            self.counts.converted += 1
        prefix = stamped_prefix(header)
        published = []
        for target, field, write in self._writes:
            published.append((target, write(prefix, conversion[field])))
        if imu is not None:
            if self._uncertain:
                published.extend(self._uncertainty(prefix, conversion, imu, stream))
            if self._with_imu:
                w, x, y, z = conversion.quaternion
                published.append((self._imu_output, self._imu_bytes(
                    header, imu, (x, y, z, w), settings)))
        if report.level != _OK:
            fields = singularity_fields(report, self.input_type)
            published.append((self._singularity, diagnostic_array(
                header, [status(fields, self._status_name, frame_id_of(source))])))
        if self._keep:
            self.last = Last(header, conversion,
                             euler_in_unit(conversion.euler, stream.angle_unit), '')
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
                    f'expected a finite Imu {field}, got {tuple(vector)}', 'non_finite'),
                    imu.header)]
        if not absent:
            return self.convert(imu.header, imu.orientation, settings, imu)
        self.counts.skipped_no_orientation += 1
        if self._keep:
            self.last = None
        if not self._with_imu:
            return []
        return [(self._imu_output, self._imu_bytes(header, imu, imu.orientation, settings))]

    def _uncertainty(self, prefix: bytes, conversion: Any, imu: ImuMessage,
                     stream: Any) -> Published:
        """
        Return the Euler uncertainty outputs of one converted Imu, in publishing order.

        At the output orientation and in the output body frame (the frame step rotates the
        covariance and the angular velocity as it rotates the Imu's), for ``stream``'s
        sequence and angle unit: ``J Sigma J^T`` with ``Sigma`` the orientation covariance
        on the body side, its square-rooted diagonal, and ``J omega``
        (:mod:`rot_convert.core.euler_uncertainty`). What a message cannot give is left
        out and counted: a covariance that REP 145 flags or that is no covariance, an
        angular velocity flagged absent, and every figure near gimbal lock, where the first
        and third rows of ``J`` are unbounded (``~/singularity`` already says "near gimbal
        lock" with the sequence and the margin). Never NaN.
        """
        frames = stream.frames or IDENTITY_CORRECTION
        q = conversion.quaternion
        scale = _DEG if stream.angle_unit == 'deg' else 1.0
        asked = self._uncertain_topics
        figures: Dict[str, Tuple[float, ...]] = {}
        withheld = False
        if 'euler_covariance' in asked or 'euler_stddev' in asked:
            result = self._euler_covariance(q, imu, frames, stream)
            if result is not None and result.values is None:
                withheld = True
            elif result is not None:
                figures['euler_covariance'] = tuple(v * scale * scale for v in result.values)
                figures['euler_stddev'] = euler_stddev_from_euler_covariance(result).values
        if 'euler_rate' in asked:
            result = self._euler_rates(q, imu, frames, stream)
            if result is not None and result.values is None:
                withheld = True
            elif result is not None:
                figures['euler_rate'] = result.values
        if withheld:
            self.counts.euler_withheld_near_lock += 1
        published: Published = []
        for topic, target in self._uncertain:
            v = figures.get(topic)
            if v is None:
                continue
            if topic == 'euler_covariance':
                published.append((target, matrix_3x3((v[0:3], v[3:6], v[6:9]))))
            else:
                published.append((target, vector3_stamped(
                    prefix, (v[0] * scale, v[1] * scale, v[2] * scale))))
        return published

    def _euler_covariance(self, q: Any, imu: ImuMessage, frames: Any, stream: Any) -> Any:
        """Return the Euler covariance of an Imu (rad^2), or None (counted, said once)."""
        covariance = output_covariance_from_input(frames, imu.orientation_covariance)
        if covariance_state(covariance) != 'usable':
            # "not present" (-1 in [0]) cannot come here: such an Imu has no orientation.
            self.counts.no_euler_covariance += 1
            self._note('no Euler covariance for an Imu whose orientation_covariance is all '
                       'zeros ("unknown", REP 145)')
            return None
        try:
            return euler_covariance_from_rotation_covariance(
                q, covariance, stream.sequence, 'body', stream.thresholds)
        except RotationError as error:
            self.counts.no_euler_covariance += 1
            self._note(f'no Euler covariance for an Imu whose orientation_covariance is '
                       f'not a covariance ({error.reason}): {error}')
            return None

    def _euler_rates(self, q: Any, imu: ImuMessage, frames: Any, stream: Any) -> Any:
        """Return the Euler rates of an Imu (rad/s), or None (counted, said once)."""
        if imu.angular_velocity_covariance[0] == -1.0:
            self.counts.no_euler_rate += 1
            self._note('no Euler rates for an Imu whose angular_velocity_covariance says '
                       '"not present" (-1 in [0], REP 145)')
            return None
        try:
            return euler_rates_from_angular_velocity(
                q, output_vector_from_input(frames, imu.angular_velocity),
                stream.sequence, 'body', stream.thresholds)
        except RotationError as error:      # a rate too large for a float
            self.counts.no_euler_rate += 1
            self._note(f'no Euler rates for an Imu whose angular_velocity is too large '
                       f'({error.reason}): {error}')
            return None

    def _note(self, text: str) -> None:
        """Say ``text`` once (by its first words) through ``on_note``."""
        key = text.split(':', 1)[0]
        if key not in self._noted:
            self._noted.add(key)
            if self._on_note is not None:
                self._on_note(text)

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

    def _reject(self, header: bytes, error: RotationError,
                source: Optional[bytes] = None) -> Tuple[Any, bytes]:
        """
        Count a rejected input; return its ``~/singularity`` publication.

        ``header``: the status's (the output header); ``source``: the input's header, whose
        frame_id is the ``hardware_id`` (None: ``header`` is the input's).
        """
        self.counts.reject(error.reason)
        if self._on_reject is not None:
            self._on_reject(error)
        fields = rejection_fields(error, self.input_type)
        if self._keep:
            self.last = Last(header, None, None, fields.message)
        return (self._singularity, diagnostic_array(header, [status(
            fields, self._status_name, frame_id_of(header if source is None else source))]))
