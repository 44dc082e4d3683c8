"""
Convert the messages of one recorded topic as the ``converter`` node would, message by message.

One :class:`TopicConverter` per converted input topic; it owns one :class:`Stream` per
stream of orientations (the topic, or each child frame of a ``tf2_msgs/msg/TFMessage``
topic), and each stream runs the node's own pipeline (:mod:`rot_convert.pipeline`), so that a
topic converted from a bag gives bit for bit what the node publishes for the same messages in
the same order, and rejects what the node rejects: bytes that are no serialized message of
their type (a truncated Imu among them) are ``malformed`` in both.

* outputs carry the input's header bytes; ``matrix`` input, which has no header, and the
  ``~/singularity`` status of a malformed message are stamped with the message's log time
  and an empty ``frame_id``;
* ``T/singularity`` gets a DiagnosticArray for every orientation whose report is not OK, and
  an ERROR status for every rejected one, with the node's status name
  ``rot_convert: singularity``.

Nothing here imports ROS or matplotlib.
"""

from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from rot_convert.cdr.inputs import BY_TYPE  # noqa: F401 (rot-convert bag's import)
from rot_convert.cdr.inputs import MESSAGE_TYPES  # noqa: F401 (rot-convert bag's import)
from rot_convert.cdr.outputs import BY_TOPIC
from rot_convert.cdr.outputs import default_outputs
from rot_convert.cdr.outputs import selected
from rot_convert.cdr.outputs import WHOLE_OUTPUTS
from rot_convert.cdr.read import MalformedMessage
from rot_convert.cdr.read import read_tf_message
from rot_convert.cdr.read import Transform
from rot_convert.cdr.write import header_bytes
from rot_convert.core.errors import MALFORMED
from rot_convert.core.report import Level
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline import create_pipeline
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.names import DEFAULT_NODE
from rot_convert.pipeline.names import SINGULARITY
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.single import Published

#: The statuses' name: the node's, with its default name.
STATUS_NAME = status_name(DEFAULT_NODE, SINGULARITY)


def stream_outputs(input_type: str, frames_given: bool,
                   outputs: Optional[Sequence[str]] = None) -> Tuple[str, ...]:
    """
    Return the ``outputs`` of a stream: ``--outputs``, else the defaults (with frames, more).

    The defaults are the node's, and with a frame option the whole message.
    The whole message (``imu``, ``odometry``, ...: every field in ENU and the output body
    frame) is an output of topics of its own type only (the outputs table says which
    inputs give it); a MagneticField, which has no orientation, has no other output. A
    name of ``outputs`` that the input type does not give selects nothing for it.
    """
    if outputs is not None:
        return tuple(outputs)
    defaults = default_outputs(input_type)
    if frames_given and input_type in WHOLE_OUTPUTS and input_type not in defaults:
        return defaults + (input_type,)
    return defaults


def output_topics(input_type: str, frames_given: bool,
                  outputs: Optional[Sequence[str]] = None) -> List[Tuple[str, str]]:
    """Return the output topics (suffix, message type) of a stream of ``input_type``."""
    return [(o.topic, o.type_name) for o in selected(
        input_type, stream_outputs(input_type, frames_given, outputs))]


_OK = Level.OK
_NS = 10 ** 9

#: Write one message: (connection, log time in ns, bytes).
WriteFn = Callable[[Any, int, bytes], None]
#: Open the output topics of a stream: (topic prefix, outputs) -> {suffix: connection}.
OpenFn = Callable[[str, Sequence[Tuple[str, str]]], Dict[str, Any]]


def stamp_text(sec: int, nanosec: int) -> str:
    """Return a header stamp as exact decimal seconds."""
    if sec < 0 and nanosec:
        return f'-{-sec - 1}.{_NS - nanosec:09d}'
    return f'{sec}.{nanosec:09d}'


class _Settings:
    """What the pipeline reads of the settings: the stream options and the outputs."""

    __slots__ = ('stream', 'outputs')

    def __init__(self, stream: StreamOptions, outputs: Sequence[str]) -> None:
        self.stream = stream
        self.outputs = frozenset(outputs)


class Stream:
    """
    One stream of orientations: its pipeline, output topics, counts and sinks.

    :param name: the topic prefix of the outputs (the input topic, or ``T/<child frame>``).
    :param input_type: the node's ``input_type`` the orientations are read as (``tf``: the
        transforms of one child frame, reported as ``transform``).
    :param connections: the output connections by suffix.
    :param write: writes one output message.
    :param options: the conversion settings.
    :param reencode: turns bytes of another CDR encoding into little-endian plain CDR.
    :param table: a CSV sink (:class:`rot_convert.cli.bag.sinks.CsvSink`) or None.
    :param plot: a :class:`rot_convert.cli.bag.plot.PlotData` or None.
    :param output_frame_id: when not empty, the frame_id of the output body frame.
    :param output_world_frame_id: when not empty, the frame_id of the output world frame.
    """

    def __init__(self, name: str, input_type: str, connections: Dict[str, Any],
                 write: WriteFn, options: StreamOptions,
                 reencode: Callable[[bytes], bytes], table: Any = None,
                 plot: Any = None, output_frame_id: str = '',
                 output_world_frame_id: str = '') -> None:
        self.name = name
        self.input_type = input_type
        self.write = write
        # The outputs whose connections were opened (the names that select them).
        self.settings = _Settings(options, [BY_TOPIC[topic].selected_by
                                            for topic in connections if topic != SINGULARITY])
        self.counts = Counts()
        self.table = table
        self.plot = plot
        self.pipeline: Any = create_pipeline(
            'transform' if input_type == 'tf' else input_type, connections, STATUS_NAME,
            reencode, counts=self.counts, keep=table is not None or plot is not None,
            output_frame_id=output_frame_id, output_world_frame_id=output_world_frame_id)

    def convert(self, t: int, data: bytes) -> None:
        """Convert one serialized message logged at ``t`` (ns) and write what it publishes."""
        sec, nanosec = divmod(t, _NS)
        self._written(t, self.pipeline.process(
            data, self.settings, lambda: header_bytes(sec, nanosec)))

    def convert_transform(self, t: int, transform: Transform) -> None:
        """Convert one transform of a TFMessage and write what it publishes."""
        self.counts.received += 1
        self._written(t, self.pipeline.convert(transform.header, transform.values,
                                               self.settings))

    def _written(self, t: int, published: Published) -> None:
        """Write the outputs of one message, then its CSV rows and plot samples."""
        write = self.write
        for connection, payload in published:
            write(connection, t, payload)
        last = self.pipeline.last
        if last is None:
            return
        if self.input_type == 'pose_array':
            self._tabulate_array(t, *last)
            return
        header, conversion, euler, message = last[:4]
        if conversion is None:
            if self.table is not None:
                self.table.row(t, header, None, None, None, None, 'ERROR', message)
            if self.plot is not None:
                self.plot.reject(t)
            return
        report = conversion.report
        if report.messages or report.level != _OK:
            message = '; '.join(report.messages) or report.level.name.lower()
        if self.table is not None:
            self.table.row(t, header, None, conversion.quaternion, euler,
                           conversion.rotation_vector, report.level.name, message,
                           last.uncertainty)
        if self.plot is not None:
            self.plot.add(t, euler, conversion.angle, report)

    def _tabulate_array(self, t: int, view: Any, conversion: Any, euler: Any,
                        elements: List[Any]) -> None:
        """Write the CSV rows and plot samples of one converted PoseArray."""
        if self.table is not None:
            notes = {e.index: e for e in elements}
            valid = conversion.valid
            for i in range(len(valid)):
                note = notes.get(i)
                message = '' if note is None else note.message
                if valid[i]:
                    level = 'OK' if note is None or note.fields is None else (
                        note.fields.level.name)
                    self.table.row(t, view.header, i, tuple(conversion.quaternion[i]),
                                   tuple(euler[i]), tuple(conversion.rotation_vector[i]),
                                   level, message)
                else:
                    self.table.row(t, view.header, i, None, None, None, 'ERROR', message)
        if self.plot is not None:
            self.plot.add_array(t, euler, conversion, self.counts)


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
    :param make_stream: builds a :class:`Stream` from (output prefix, input_type, reencode).
    :param to_little_endian: turns bytes of another CDR encoding into little-endian CDR
        (rosbags' deserializer and serializer), raising :class:`MalformedMessage`.
    """

    def __init__(self, topic: str, msgtype: str, input_type: str,
                 make_stream: Callable[[str, str, Callable[[bytes], bytes]], Stream],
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
            self.stream = make_stream(topic, input_type, self._reencode)
            self.counts = self.stream.counts

    def _reencode(self, data: bytes) -> bytes:
        return self.to_little_endian(data, self.msgtype)

    def __call__(self, t: int, data: bytes) -> None:
        """Convert one message logged at ``t`` (ns)."""
        self.counts.messages += 1
        if self.stream is not None:
            self.stream.convert(t, data)
            return
        try:
            transforms = read_tf_message(data)      # the whole message is read first
            if transforms is None:
                transforms = read_tf_message(self._reencode(data))
        except MalformedMessage:
            self.counts.reject(MALFORMED)
            return
        for transform in transforms:
            stream = self.frames.get(transform.child_frame_id)
            if stream is None:
                stream = self._new_frame(transform.child_frame_id)
            stream.counts.messages += 1
            stream.convert_transform(t, transform)

    def _new_frame(self, child: bytes) -> Stream:
        name = safe_frame_name(child)
        base = name
        k = 1
        while name in self._frame_names:     # two ids that map to one topic name
            k += 1
            name = f'{base}_{k}'
        self._frame_names[name] = child
        stream = self.make_stream(f'{self.topic.rstrip("/")}/{name}', 'tf', self._reencode)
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
