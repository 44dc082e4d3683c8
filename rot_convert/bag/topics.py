"""
Convert the messages of one recorded topic as the ``converter`` node would, message by message.

One :class:`TopicConverter` per converted input topic; it owns one
:class:`~rot_convert.core.stream.OrientationStream` per stream of orientations (the topic, or
each child frame of a ``tf2_msgs/msg/TFMessage`` topic), so that a topic converted from a
bag gives bit for bit what the node publishes for the same messages in the same order:

* single orientations go through :meth:`OrientationStream.convert` (the node's scalar
  path), PoseArray through :meth:`OrientationStream.convert_array` (its batch path);
* outputs carry the input's header bytes and are written as CDR bytes
  (:mod:`rot_convert.bag.cdr`); ``matrix`` input, which has no header, is stamped with the
  message's log time and an empty ``frame_id``;
* ``T/singularity`` gets a DiagnosticArray for every orientation whose report is not OK, and
  an ERROR status for every rejected one, with the words and figures of
  :mod:`rot_convert.status` and the node's status name ``rot_convert: singularity``.

A message whose bytes do not fit its type is counted as rejected for the reason
``malformed`` and reported on ``T/singularity`` (stamped with its log time); the others are
converted as usual. Nothing here imports ROS or matplotlib.
"""

import struct
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from rot_convert.bag import cdr
from rot_convert.core.errors import REASONS
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import matrix_from_row_major
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from rot_convert.status import element_statuses
from rot_convert.status import in_ros_order
from rot_convert.status import rejection_fields
from rot_convert.status import singularity_fields

#: The node's default fully qualified name: its statuses are ``<name>: singularity``.
NODE_NAME = '/rot_convert'

#: The reason of a message whose bytes do not fit its type.
MALFORMED = 'malformed'

#: Message types converted without being named, and the ``input_type`` each is read as.
BY_TYPE = {
    'geometry_msgs/msg/QuaternionStamped': 'quaternion',
    'sensor_msgs/msg/Imu': 'imu',
    'geometry_msgs/msg/PoseStamped': 'pose',
    'geometry_msgs/msg/PoseWithCovarianceStamped': 'pose_with_covariance',
    'nav_msgs/msg/Odometry': 'odometry',
    'geometry_msgs/msg/TransformStamped': 'transform',
    'geometry_msgs/msg/PoseArray': 'pose_array',
    'tf2_msgs/msg/TFMessage': 'tf',
}

#: The message type of every ``input_type`` a topic can be named with.
MESSAGE_TYPES = {
    **{input_type: msgtype for msgtype, input_type in BY_TYPE.items()},
    'euler': 'geometry_msgs/msg/Vector3Stamped',
    'axis_angle': 'geometry_msgs/msg/Vector3Stamped',
    'matrix': 'std_msgs/msg/Float64MultiArray',
}

#: The core input kind of each single-orientation ``input_type``.
KINDS = {
    'quaternion': 'quaternion', 'imu': 'quaternion', 'pose': 'quaternion',
    'pose_with_covariance': 'quaternion', 'odometry': 'quaternion', 'transform': 'quaternion',
    'tf': 'quaternion', 'euler': 'euler', 'axis_angle': 'axis_angle', 'matrix': 'matrix',
}

_READERS = {
    'quaternion': cdr.read_quaternion_stamped,
    'pose': cdr.read_pose_stamped,
    'pose_with_covariance': cdr.read_pose_stamped,
    'odometry': cdr.read_child_pose,
    'transform': cdr.read_child_pose,
    'euler': cdr.read_vector3_stamped,
    'axis_angle': cdr.read_vector3_stamped,
}

#: Output topics (suffix, message type) of a single-orientation stream and of a PoseArray.
SCALAR_OUTPUTS = (
    ('quaternion', 'geometry_msgs/msg/QuaternionStamped'),
    ('euler', 'geometry_msgs/msg/Vector3Stamped'),
    ('axis_angle', 'geometry_msgs/msg/Vector3Stamped'),
    ('singularity', 'diagnostic_msgs/msg/DiagnosticArray'),
)
ARRAY_OUTPUTS = (
    ('quaternions', 'geometry_msgs/msg/PoseArray'),
    ('euler_array', 'std_msgs/msg/Float64MultiArray'),
    ('axis_angle_array', 'std_msgs/msg/Float64MultiArray'),
    ('singularity', 'diagnostic_msgs/msg/DiagnosticArray'),
)

#: Counters of :class:`Counts`, in the order of the summary.
COUNT_NAMES = ('messages', 'orientations', 'converted', 'rejected', 'skipped', 'normalised',
               'projected', 'near_gimbal_lock', 'at_gimbal_lock', 'near_zero', 'near_pi')

_D3 = struct.Struct('<3d')
_D4 = struct.Struct('<4d')
_OK = Level.OK
_NS = 10 ** 9

#: Write one message: (connection, log time in ns, bytes).
WriteFn = Callable[[Any, int, bytes], None]
#: Open the output topics of a stream: (topic prefix, outputs) -> {suffix: connection}.
OpenFn = Callable[[str, Sequence[Tuple[str, str]]], Dict[str, Any]]


class Counts:
    """
    What happened to the orientations of one stream: the figures of the summary.

    ``near_gimbal_lock`` includes those ``at_gimbal_lock``, as on the node's
    ``/diagnostics``; ``rejected`` is by reason.
    """

    __slots__ = ('messages', 'converted', 'rejected', 'skipped', 'normalised', 'projected',
                 'near_gimbal_lock', 'at_gimbal_lock', 'near_zero', 'near_pi')

    def __init__(self) -> None:
        self.messages = 0
        self.converted = 0
        self.rejected: Dict[str, int] = {}
        self.skipped = 0
        self.normalised = 0
        self.projected = 0
        self.near_gimbal_lock = 0
        self.at_gimbal_lock = 0
        self.near_zero = 0
        self.near_pi = 0

    def record(self, report: SingularityReport) -> None:
        """Count one converted orientation and what its report says."""
        self.converted += 1
        if not report.messages:
            return
        if report.near_gimbal_lock:
            self.near_gimbal_lock += 1
            self.at_gimbal_lock += report.at_gimbal_lock
        self.near_zero += report.near_zero
        self.near_pi += report.near_pi
        self.normalised += report.normalised
        self.projected += report.projected

    def reject(self, reason: str) -> None:
        """Count one rejected orientation (or malformed message)."""
        self.rejected[reason] = self.rejected.get(reason, 0) + 1

    def add(self, other: 'Counts') -> None:
        """Add the counts of ``other`` (a child frame) to these, all but ``messages``."""
        for name in self.__slots__[1:]:
            if name == 'rejected':
                for reason, count in other.rejected.items():
                    self.rejected[reason] = self.rejected.get(reason, 0) + count
            else:
                setattr(self, name, getattr(self, name) + getattr(other, name))

    @property
    def rejected_total(self) -> int:
        """Return the number of rejected orientations and malformed messages."""
        return sum(self.rejected.values())

    def as_dict(self) -> Dict[str, Any]:
        """Return the counts in summary order; ``rejected`` by reason, known reasons first."""
        order = [r for r in REASONS + (MALFORMED,) if r in self.rejected]
        order += sorted(r for r in self.rejected if r not in order)
        orientations = self.converted + sum(
            n for r, n in self.rejected.items() if r != MALFORMED)
        return {
            'messages': self.messages, 'orientations': orientations,
            'converted': self.converted,
            'rejected': {reason: self.rejected[reason] for reason in order},
            'skipped': self.skipped, 'normalised': self.normalised,
            'projected': self.projected, 'near_gimbal_lock': self.near_gimbal_lock,
            'at_gimbal_lock': self.at_gimbal_lock, 'near_zero': self.near_zero,
            'near_pi': self.near_pi,
        }


def status_of(fields: Any, hardware_id: Any, index: Optional[int] = None) -> cdr.Status:
    """Return the :class:`cdr.Status` of :mod:`rot_convert.status` fields."""
    values = fields.values if index is None else [('index', str(index))] + fields.values
    return cdr.Status(int(fields.level), f'{NODE_NAME}: singularity', fields.message,
                      hardware_id, values)


def stamp_text(sec: int, nanosec: int) -> str:
    """Return a header stamp as exact decimal seconds."""
    if sec < 0 and nanosec:
        return f'-{-sec - 1}.{_NS - nanosec:09d}'
    return f'{sec}.{nanosec:09d}'


class Stream:
    """
    One stream of orientations: its OrientationStream, output topics, counts and sinks.

    :param name: the topic prefix of the outputs (the input topic, or ``T/<child frame>``).
    :param input_type: the node's ``input_type`` the orientations are read as.
    :param connections: the output connections by suffix.
    :param write: writes one output message.
    :param options: the conversion settings.
    :param table: a CSV sink (:class:`rot_convert.bag.command.CsvSink`) or None.
    :param plot: a :class:`rot_convert.bag.plot.PlotData` or None.
    """

    def __init__(self, name: str, input_type: str, connections: Dict[str, Any],
                 write: WriteFn, options: StreamOptions, table: Any = None,
                 plot: Any = None) -> None:
        self.name = name
        self.input_type = input_type
        self.status_type = 'transform' if input_type == 'tf' else input_type
        self.stream = OrientationStream('quaternion' if input_type == 'pose_array'
                                        else KINDS[input_type])
        self.connections = connections
        self.write = write
        self.options = options
        self.degrees = options.angle_unit == 'deg'
        self.counts = Counts()
        self.table = table
        self.plot = plot
        c = connections
        self._singularity = c['singularity']
        if input_type == 'pose_array':
            self._quaternions, self._euler, self._axis_angle = (
                c['quaternions'], c['euler_array'], c['axis_angle_array'])
        else:
            self._quaternion, self._euler, self._axis_angle = (
                c['quaternion'], c['euler'], c['axis_angle'])

    # --- one orientation --------------------------------------------------------------

    def convert(self, t: int, stamped: cdr.Stamped, value: Any) -> None:
        """Convert one orientation and write its outputs with the header of ``stamped``."""
        try:
            conversion = self.stream.convert(value, self.options)
        except RotationError as error:
            if self.stream.kind == 'quaternion':
                error = in_ros_order(error, value)
            self.reject(t, stamped, error)
            return
        report = conversion.report
        self.counts.record(report)
        write = self.write
        prefix = cdr.stamped_prefix(stamped.header)
        q = conversion.quaternion
        write(self._quaternion, t, prefix + _D4.pack(q[1], q[2], q[3], q[0]))
        euler = conversion.euler
        if self.degrees:
            euler = euler_in_unit(euler, 'deg')
        write(self._euler, t, prefix + _D3.pack(euler[0], euler[1], euler[2]))
        rv = conversion.rotation_vector
        write(self._axis_angle, t, prefix + _D3.pack(rv[0], rv[1], rv[2]))
        message = ''
        if report.level != _OK:
            fields = singularity_fields(report, self.status_type)
            message = fields.message
            write(self._singularity, t, cdr.diagnostic_array(
                stamped.header, [status_of(fields, stamped.frame_id)]))
        elif report.messages:
            message = '; '.join(report.messages)
        if self.table is not None:
            self.table.row(t, stamped, None, q, euler, rv, report.level.name, message)
        if self.plot is not None:
            self.plot.add(t, euler, conversion.angle, report)

    def reject(self, t: int, stamped: cdr.Stamped, error: RotationError) -> None:
        """Count a rejected orientation and write its ERROR status."""
        self.counts.reject(error.reason)
        fields = rejection_fields(error, self.status_type)
        self.write(self._singularity, t, cdr.diagnostic_array(
            stamped.header, [status_of(fields, stamped.frame_id)]))
        if self.table is not None:
            self.table.row(t, stamped, None, None, None, None, 'ERROR', fields.message)
        if self.plot is not None:
            self.plot.reject(t)

    def skip(self) -> None:
        """Count an Imu message without orientation (REP 145), which the node skips."""
        self.counts.skipped += 1

    # --- one PoseArray ----------------------------------------------------------------

    def convert_array(self, t: int, view: cdr.PoseArrayView) -> None:
        """Convert the orientations of one PoseArray in one batch call, as the node does."""
        import numpy as np

        o = view.poses[:, 3:7]
        q = np.column_stack((o[:, 3], o[:, 0], o[:, 1], o[:, 2]))
        conversion = self.stream.convert_array(q, self.options)
        valid = conversion.valid
        all_valid = bool(valid.all())

        def voided(values: Any) -> Any:
            if all_valid:
                return values
            out = values.copy()
            out[~valid] = 0.0
            return out

        qc = conversion.quaternion
        xyzw = voided(np.column_stack((qc[:, 1], qc[:, 2], qc[:, 3], qc[:, 0])))
        euler = np.degrees(conversion.euler) if self.degrees else conversion.euler
        write = self.write
        write(self._quaternions, t, cdr.pose_array_bytes(view, xyzw))
        write(self._euler, t, cdr.multiarray_n_by_3(voided(euler)))
        write(self._axis_angle, t, cdr.multiarray_n_by_3(voided(conversion.rotation_vector)))
        statuses, levels, messages = self._array_statuses(view.stamped, conversion, q)
        if statuses:
            write(self._singularity, t, cdr.diagnostic_array(view.stamped.header, statuses))
        if self.table is not None:
            for i in range(len(q)):
                if valid[i]:
                    self.table.row(t, view.stamped, i, tuple(qc[i]), tuple(euler[i]),
                                   tuple(conversion.rotation_vector[i]),
                                   levels.get(i, 'OK'), messages.get(i, ''))
                else:
                    self.table.row(t, view.stamped, i, None, None, None, 'ERROR', messages[i])
        if self.plot is not None:
            self.plot.add_array(t, euler, conversion, self.counts)

    def _array_statuses(self, stamped: cdr.Stamped, conversion: Any, inputs: Any) -> tuple:
        """
        Return the statuses of the elements whose report is not OK, and count every element.

        As the node's (:func:`rot_convert.status.element_statuses`), with ``hardware_id``
        ``<frame_id>[<index>]`` and the first key/value ``index``. Also returns the level
        names and messages of the elements that note anything, by index (for the CSV).
        """
        found = []
        levels: Dict[int, str] = {}
        messages: Dict[int, str] = {}
        for element in element_statuses(conversion, self.status_type, self.counts, inputs):
            messages[element.index] = element.message
            if element.fields is not None:
                levels[element.index] = element.fields.level.name
                found.append(status_of(
                    element.fields, stamped.frame_id + f'[{element.index}]'.encode(),
                    element.index))
        return found, levels, messages

    # --- bad bytes --------------------------------------------------------------------

    def malformed(self, t: int, error: cdr.Malformed) -> None:
        """Count and report a message that could not be read, stamped with its log time."""
        self.counts.reject(MALFORMED)
        header = cdr.header_bytes(t // _NS, t % _NS)
        stamped = cdr.Stamped(header, t // _NS, t % _NS, b'')
        fields = rejection_fields(RotationError(str(error), MALFORMED), self.status_type)
        self.write(self._singularity, t, cdr.diagnostic_array(
            header, [status_of(fields, b'')]))
        if self.table is not None:
            self.table.row(t, stamped, None, None, None, None, 'ERROR', fields.message)
        if self.plot is not None:
            self.plot.reject(t)


def matrix_rows(offset: int, values: Sequence[float]) -> tuple:
    """
    Return the 9 row-major values after ``offset`` as three rows, as the node reads them.

    :raises RotationError: reason ``shape`` for anything but exactly 9 values.
    """
    return matrix_from_row_major(values, offset)


def safe_frame_name(child: bytes) -> str:
    """Return a child frame id as a topic name part (``/`` stripped, odd characters ``_``)."""
    text = child.decode('utf-8', errors='replace').strip('/')
    name = ''.join(ch if ch.isascii() and (ch.isalnum() or ch in '_/') else '_'
                   for ch in text)
    name = '/'.join(part if not part[:1].isdigit() else '_' + part
                    for part in name.split('/') if part)
    return name or '_'


class TopicConverter:
    """
    Convert every message of one input topic.

    :param topic: the input topic.
    :param msgtype: its message type.
    :param input_type: the ``input_type`` it is read as (``tf`` for TFMessage).
    :param make_stream: builds a :class:`Stream` from (output prefix, input_type).
    :param to_little_endian: turns bytes of another CDR encoding into little-endian CDR
        (rosbags' deserializer and serializer), raising :class:`cdr.Malformed`.
    """

    def __init__(self, topic: str, msgtype: str, input_type: str,
                 make_stream: Callable[[str, str], Stream],
                 to_little_endian: Callable[[bytes, str], bytes]) -> None:
        self.topic = topic
        self.msgtype = msgtype
        self.input_type = input_type
        self.make_stream = make_stream
        self.to_little_endian = to_little_endian
        self.frames: Dict[bytes, Stream] = {}
        self._frame_names: Dict[str, bytes] = {}
        self.counts = Counts()          # for tf: messages and malformed ones
        self.stream: Optional[Stream] = None
        if input_type != 'tf':
            self.stream = make_stream(topic, input_type)
            self.counts = self.stream.counts
        self.handle = getattr(self, '_handle_' + {
            'imu': 'imu', 'matrix': 'matrix', 'pose_array': 'pose_array', 'tf': 'tf',
        }.get(input_type, 'stamped'))
        self._read = _READERS.get(input_type)

    def __call__(self, t: int, data: bytes) -> None:
        """Convert one message logged at ``t`` (ns)."""
        self.counts.messages += 1
        try:
            if data[:2] != b'\x00\x01':
                data = self.to_little_endian(data, self.msgtype)
            self.handle(t, data)
        except cdr.Malformed as error:
            if self.stream is not None:
                self.stream.malformed(t, error)
            else:
                self.counts.reject(MALFORMED)

    def _handle_stamped(self, t: int, data: bytes) -> None:
        stamped, value = self._read(data)
        self.stream.convert(t, stamped, value)

    def _handle_imu(self, t: int, data: bytes) -> None:
        stamped, value, covariance0 = cdr.read_imu(data)
        if covariance0 == -1.0:
            self.stream.skip()
            return
        self.stream.convert(t, stamped, value)

    def _handle_matrix(self, t: int, data: bytes) -> None:
        offset, values = cdr.read_float64_multiarray(data)
        sec, nanosec = divmod(t, _NS)
        stamped = cdr.Stamped(cdr.header_bytes(sec, nanosec), sec, nanosec, b'')
        try:
            rows = matrix_rows(offset, values)
        except RotationError as error:
            self.stream.reject(t, stamped, error)
            return
        self.stream.convert(t, stamped, rows)

    def _handle_pose_array(self, t: int, data: bytes) -> None:
        view = cdr.read_pose_array(data)
        self.stream.convert_array(t, view)

    def _handle_tf(self, t: int, data: bytes) -> None:
        transforms = list(cdr.read_tf_message(data))   # the whole message is read first
        for stamped, child, value in transforms:
            stream = self.frames.get(child)
            if stream is None:
                stream = self._new_frame(child)
            stream.counts.messages += 1
            stream.convert(t, stamped, value)

    def _new_frame(self, child: bytes) -> Stream:
        name = safe_frame_name(child)
        base = name
        k = 1
        while name in self._frame_names:     # two ids that map to one topic name
            k += 1
            name = f'{base}_{k}'
        self._frame_names[name] = child
        stream = self.make_stream(f'{self.topic.rstrip("/")}/{name}', 'tf')
        self.frames[child] = stream
        return stream

    def streams(self) -> List[Stream]:
        """Return the streams of this topic (one, or one per child frame seen)."""
        return [self.stream] if self.stream is not None else list(self.frames.values())

    def total(self) -> Counts:
        """Return the counts of the whole topic (for tf: the sum over child frames)."""
        if self.stream is not None:
            return self.counts
        total = Counts()
        total.messages = self.counts.messages
        total.rejected = dict(self.counts.rejected)
        for stream in self.frames.values():
            total.add(stream.counts)
        return total
