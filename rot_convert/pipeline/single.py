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
ENU and the output body frame (the core applies them; None, the default, does nothing); a
non-empty ``output_world_frame_id`` or ``output_frame_id`` replaces the frame ids of the
outputs' headers, each where REP 105 puts that frame (:func:`rot_convert.cdr.inputs.frame_ids`).
An input type's whole-message output (``imu``, ``odometry``, ``pose``,
``pose_with_covariance``, ``transform``, ``magnetic_field``) republishes every field in
those frames (:meth:`SinglePipeline.process_whole`, :mod:`rot_convert.pipeline.whole`).
"""

from typing import Any, Callable, Dict, List, NamedTuple, Optional, Tuple

from rot_convert.cdr.inputs import frame_ids
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.outputs import selected
from rot_convert.cdr.outputs import WHOLE_OUTPUTS
from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.cdr.whole import read_whole
from rot_convert.cdr.whole import whole_bytes
from rot_convert.cdr.whole import WholeMessage
from rot_convert.cdr.write import diagnostic_array
from rot_convert.cdr.write import matrix_3x3
from rot_convert.cdr.write import quaternion_stamped_wxyz
from rot_convert.cdr.write import stamped_prefix
from rot_convert.cdr.write import Status
from rot_convert.cdr.write import vector3_stamped
from rot_convert.cdr.write import with_frame_id
from rot_convert.core.convention import in_ros_order
from rot_convert.core.convert import Conversion
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.quaternion import matrix_from_quaternion
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.report import Level
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.status import rejection_fields
from rot_convert.pipeline.status import singularity_fields
from rot_convert.pipeline.status import StatusFields
from rot_convert.pipeline.whole import non_finite_error
from rot_convert.pipeline.whole import non_finite_field
from rot_convert.pipeline.whole import output_values
from rot_convert.pipeline.whole import SOURCES
from rot_convert.pipeline.whole import UNCERTAINTY
from rot_convert.pipeline.whole import Uncertainty

#: What a message publishes: (target, serialized bytes) in publishing order.
Published = List[Tuple[Any, bytes]]

#: Returns the header of the outputs of a message that has no readable header of its own.
HeaderFn = Callable[[], bytes]

_OK = Level.OK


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
#: degrees: :data:`EULER_DEGREES`). The whole-message outputs (``imu``, ``odometry``, ...)
#: are written by :meth:`SinglePipeline.process_whole`.
WRITERS: Dict[str, Tuple[int, Callable[[bytes, Any], bytes]]] = {
    'quaternion': (_FIELD('quaternion'), quaternion_stamped_wxyz),
    'euler': (_FIELD('euler'), vector3_stamped),
    'axis_angle': (_FIELD('rotation_vector'), vector3_stamped),
    'matrix': (_FIELD('quaternion'), _matrix),
}

#: The ``euler`` writer with ``angle_unit`` ``deg``.
EULER_DEGREES = (_FIELD('euler'), _euler_degrees)


class Last(NamedTuple):
    """What the last message gave, kept for a caller that also tabulates (the bag's CSV)."""

    header: bytes
    conversion: Any         # the core's Conversion, None when rejected
    euler: Any              # the Euler angles in the angle unit, None when rejected
    message: str            # the rejection text, '' when converted
    uncertainty: Any = None     # the Euler uncertainty figures published, by output


class SinglePipeline:
    """
    Convert the messages of one ``input_type`` carrying one orientation each (or a vector).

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
    :param output_frame_id: when not empty, the output body frame's id: the header frame_id
        of the outputs of an input whose header names its body (Imu, MagneticField) and the
        ``child_frame_id`` of the whole Odometry and Transform
        (:func:`rot_convert.cdr.inputs.frame_ids`). The input's stamp is kept; the
        ``hardware_id`` of a status stays the input's frame_id.
    :param output_world_frame_id: when not empty, the output world frame's id: the header
        frame_id of the outputs of every other input.
    :param on_note: called once with each reason the Euler uncertainty outputs of a message
        are left out for (the node logs it as a WARN).
    """

    def __init__(self, input_type: str, targets: Dict[str, Any], status_name: str,
                 reencode: Callable[[bytes], bytes], counts: Optional[Counts] = None,
                 on_reject: Optional[Callable[[RotationError], None]] = None,
                 keep: bool = False, output_frame_id: str = '',
                 on_note: Optional[Callable[[str], None]] = None,
                 output_world_frame_id: str = '') -> None:
        row = INPUTS[input_type]
        self.input_type = input_type
        self.kind = row.kind
        self.counts = Counts() if counts is None else counts
        self.stream = OrientationStream(row.kind) if row.carries != 'vector' else None
        self.last: Optional[Last] = None
        self._read = row.reader
        self._imu = input_type == 'imu'
        self._layout = LAYOUTS.get(input_type)
        orientation = self._layout and self._layout.role_of('orientation')
        self._orientation = (slice(orientation.start, orientation.end) if orientation
                             else None)
        #: Where an Imu's ``orientation_covariance[0]`` is, whose -1 says "no orientation".
        self._flag_at = LAYOUTS['imu'].field('orientation_covariance').start
        self._oriented = row.carries != 'vector'
        self._reencode = reencode
        self._status_name = status_name
        self._on_reject = on_reject
        self._keep = keep
        header_id, child_id = frame_ids(input_type, output_frame_id, output_world_frame_id)
        self._frame_id = header_id.encode('utf-8') if header_id else None
        self._child_id = child_id.encode('utf-8') if child_id else None
        self._uncertainty_of = (Uncertainty(input_type, self.counts, on_note)
                                if input_type in SOURCES else None)
        self.retarget(targets)

    def retarget(self, targets: Dict[str, Any]) -> None:
        """Publish to ``targets`` (by topic) from the next message on."""
        self._targets = targets
        self._singularity = targets['singularity']
        self._whole_output = (targets.get(self.input_type)
                              if self.input_type in WHOLE_OUTPUTS else None)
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
        self._with_whole = self.input_type in chosen and self._whole_output is not None
        self._uncertain = tuple((topic, self._targets[topic]) for topic in chosen
                                if topic in UNCERTAINTY and self._uncertainty_of is not None)
        self._whole_path = self._with_whole or bool(self._uncertain) or not self._oriented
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
        if self._whole_path:
            return self.process_whole(data, settings, no_header)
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
                whole: Optional[WholeMessage] = None) -> Published:
        """
        Convert the values of one message (ROS order) with its serialized ``header``.

        The part of :meth:`process` after the read, for a reader of its own (each transform
        of a TFMessage). With ``whole``, every field of the message
        (:func:`rot_convert.cdr.whole.read_whole`), its whole output and its Euler
        uncertainty outputs follow the others.
        """
        if settings.outputs is not self._planned or settings.stream is not self._planned_stream:
            self._plan(settings)
        return self._convert(header, values, settings, whole)

    def _convert(self, header: bytes, values: Tuple[float, ...], settings: Any,
                 whole: Optional[WholeMessage] = None) -> Published:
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
        if whole is not None:
            out = None
            if self._with_whole:    # every field in the output frames, once
                w, x, y, z = conversion.quaternion
                out = output_values(self._layout, whole.values,
                                    stream.frames or IDENTITY_CORRECTION, (x, y, z, w))
            if self._uncertain:
                published.extend(self._uncertainty_of.published(
                    self._uncertain, prefix, conversion.quaternion, whole.values, out, stream))
            if out is not None:
                published.append((self._whole_output, self._whole_bytes(header, whole, out)))
        if report.level != _OK:
            fields = singularity_fields(report, self.input_type)
            published.append((self._singularity, diagnostic_array(
                header, [status(fields, self._status_name, frame_id_of(source))])))
        if self._keep:
            self.last = Last(header, conversion,
                             euler_in_unit(conversion.euler, stream.angle_unit), '',
                             self._uncertainty_of.figures if self._uncertain else None)
        return published

    def process_whole(self, data: bytes, settings: Any, no_header: HeaderFn) -> Published:
        """
        Convert one serialized message and republish it whole on its own output, too.

        The orientation is converted as by :meth:`process`; every other field is taken to
        the output conventions by its role (:func:`rot_convert.pipeline.whole.output_values`:
        a 3x3 covariance of -1 in ``[0]``, REP 145 "not present", is kept). An Imu without
        orientation is counted as skipped, publishes no other output and is still
        republished, its orientation and flag as given. A MagneticField, which has no
        orientation, is only republished. A NaN or an infinity in any other field (or in an
        orientation flagged absent) rejects the whole message with reason ``non_finite``.
        """
        self.counts.received += 1
        layout = self._layout
        try:
            whole = read_whole(self.input_type, data)
            if whole is None:
                whole = read_whole(self.input_type, self._reencode(data))
        except RotationError as error:      # malformed
            return [self._reject(no_header(), error)]
        message = whole.values
        absent = self._imu and message[self._flag_at] == -1.0     # REP 145
        header = whole.header
        if self._frame_id is not None:
            header = with_frame_id(header, self._frame_id)
        bad = non_finite_field(layout, message, absent)
        if bad is not None:
            return [self._reject(header, non_finite_error(layout, message, bad), whole.header)]
        if not absent and self._oriented:
            return self.convert(whole.header, message[self._orientation], settings, whole)
        if self._keep:
            self.last = None
        if absent:
            self.counts.skipped_no_orientation += 1
        else:
            self.counts.converted += 1
        if not self._with_whole:
            return []
        out = output_values(layout, message, settings.stream.frames or IDENTITY_CORRECTION)
        return [(self._whole_output, self._whole_bytes(header, whole, out))]

    def _whole_bytes(self, header: bytes, whole: WholeMessage,
                     values: Tuple[float, ...]) -> bytes:
        """Return the whole output: ``header``, the child frame id and ``values``."""
        child = whole.child_frame_id
        if child is not None and self._child_id is not None:
            child = self._child_id
        return whole_bytes(header, child, values)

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
