"""
``rot-convert bag``: convert the orientations of a recorded rosbag2 bag as the node would.

Usage::

    rot-convert bag INPUT OUTPUT [--topic TOPIC[:INPUT_TYPE]]... [--sequence SEQ] [--degrees]
                    [--quaternion-sign keep|positive_w|continuous] [--unwrap]
                    [--storage mcap|sqlite3] [--plot DIR] [--csv DIR] [--json] [--force]
                    [--input-world-frame F] [--input-body-frame F] [--mounting-rpy-deg R P Y]
                    [--output-frame-id ID]

Reads INPUT (a bag directory, or one ``.mcap`` or ``.db3`` file) with rosbags and writes
OUTPUT, a new bag with every input message unchanged plus the node's outputs of every
converted topic (see :mod:`rot_convert.cli.bag.topics`). The bag is written under a temporary
name beside OUTPUT and renamed at the end. Exit status: 0, 1 when any orientation or message
was rejected (everything else is still converted and written), 2 when the input cannot be
used (one line on stderr).

The command line is parsed in :mod:`rot_convert.cli.bag.options`; the CSV files and the
progress bar are :mod:`rot_convert.cli.bag.sinks`; this module is the run itself: reading,
converting, writing and the summary. This command imports rosbags (and, for ``--plot``,
matplotlib); neither ROS nor rclpy.
"""

import json
import os
from pathlib import Path
import shutil
import sqlite3
import struct
import tempfile
from typing import Any, Callable, Dict, List, Optional, Sequence, TextIO, Tuple

from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.read import MalformedMessage
from rot_convert.cli.bag import topics
from rot_convert.cli.bag.options import BagError
from rot_convert.cli.bag.options import BagOptions
from rot_convert.cli.bag.options import parse_arguments
from rot_convert.cli.bag.sinks import CsvSink
from rot_convert.cli.bag.sinks import file_name
from rot_convert.cli.bag.sinks import Progress
from rot_convert.cli.display import no_negative_zero
from rot_convert.cli.options import UsageError
from rot_convert.core.frames import describe_correction
from rot_convert.core.frames import frame_correction
from rot_convert.pipeline.status import describe_frames

#: Version of the rosbag2 metadata written: 8, what Jazzy's rosbag2 writes.
BAG_VERSION = 8


# --- reading errors -------------------------------------------------------------------------

def read_errors() -> tuple:
    """Return the exceptions that a damaged bag makes rosbags and its storages raise."""
    from rosbags.rosbag2 import ReaderError
    from rosbags.rosbag2 import WriterError
    from rosbags.serde import SerdeError
    errors = [ReaderError, WriterError, SerdeError, OSError, EOFError, struct.error,
              sqlite3.Error, ValueError, KeyError, IndexError, TypeError, AssertionError,
              MemoryError, OverflowError]
    try:
        import apsw
        errors.append(apsw.Error)
    except ImportError:
        pass
    try:
        from lz4.frame import LZ4FrameError
        errors.append(LZ4FrameError)
    except ImportError:
        pass
    try:
        from backports.zstd import ZstdError
        errors.append(ZstdError)
    except ImportError:
        pass
    return tuple(errors)


def describe(error: BaseException) -> str:
    """Return an exception as one line of text."""
    text = ' '.join(str(error).split()) or type(error).__name__
    return text if len(text) < 300 else text[:297] + '...'


def open_reader(path: Path) -> Any:
    """Open the bag at ``path`` with rosbags; raise BagError naming the problem."""
    from rosbags.rosbag2 import Reader

    if not path.exists():
        raise BagError(f'{path}: no such file or directory')
    if path.is_dir():
        if not (path / 'metadata.yaml').exists():
            raise BagError(f'{path}: not a rosbag2 bag (a directory without metadata.yaml)')
    elif path.suffix not in ('.mcap', '.db3'):
        raise BagError(f'{path}: not a rosbag2 bag (expected a directory with metadata.yaml, '
                       'a .mcap or a .db3 file)')
    try:
        reader = Reader(path)
        reader.open()
    except read_errors() as error:
        raise BagError(f'{path}: cannot read the bag: {describe(error)}') from None
    return reader


# --- topic selection --------------------------------------------------------------------------

def select_topics(reader: Any, opts: BagOptions) -> Dict[str, Tuple[str, str]]:
    """Return {topic: (message type, input_type)} of the topics to convert."""
    types: Dict[str, str] = {}
    for connection in reader.connections:
        types.setdefault(connection.topic, connection.msgtype)
    chosen: Dict[str, Tuple[str, str]] = {}
    if not opts.topics:
        for topic, msgtype in types.items():
            input_type = topics.BY_TYPE.get(msgtype)
            # A MagneticField has nothing to convert but its frames.
            if input_type is not None and (opts.frames_given
                                           or INPUTS[input_type].carries != 'vector'):
                chosen[topic] = (msgtype, input_type)
        if not chosen:
            raise BagError(f'{opts.input}: no topic of a type that can be converted '
                           f'(topics: {", ".join(f"{t} [{m}]" for t, m in types.items())})'
                           if types else f'{opts.input}: the bag has no topic')
        return chosen
    for topic, input_type in opts.topics:
        if topic not in types:
            raise BagError(f'--topic {topic}: no such topic in {opts.input}')
        msgtype = types[topic]
        if input_type is None:
            input_type = topics.BY_TYPE.get(msgtype)
            if input_type is None:
                named = [k for k, m in topics.MESSAGE_TYPES.items() if m == msgtype]
                if named:
                    raise BagError(f'--topic {topic}: {msgtype} needs its input type: '
                                   + ' or '.join(f'{topic}:{k}' for k in named))
                raise BagError(f'--topic {topic}: {msgtype} cannot be converted')
        elif topics.MESSAGE_TYPES[input_type] != msgtype:
            raise BagError(f'--topic {topic}:{input_type}: the topic is {msgtype}, '
                           f'{input_type} needs {topics.MESSAGE_TYPES[input_type]}')
        chosen[topic] = (msgtype, input_type)
    return chosen


# --- the conversion ---------------------------------------------------------------------------

class BagRun:
    """One run of the command: the reader, the writer, the topic converters and the sinks."""

    def __init__(self, opts: BagOptions, reader: Any, chosen: Dict[str, Tuple[str, str]],
                 bag_path: Path) -> None:
        from rosbags.rosbag2 import StoragePlugin
        from rosbags.typesys import get_typestore
        from rosbags.typesys import Stores

        from rot_convert.cli.bag.writer import BagWriter

        self.opts = opts
        self.reader = reader
        self.options = opts.stream_options()
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.writer = BagWriter(bag_path, version=BAG_VERSION, storage_plugin={
            'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[opts.storage])
        self.writer.open()
        self.tables: List[CsvSink] = []
        self.plots: List[Any] = []
        self.used: Dict[str, str] = {}
        self.copies: Dict[int, Any] = {}
        self.input_topics = {c.topic for c in reader.connections}
        self._copy_connections()
        self.converters: Dict[str, topics.TopicConverter] = {}
        for topic, (msgtype, input_type) in chosen.items():
            self.converters[topic] = topics.TopicConverter(
                topic, msgtype, input_type, self._make_stream, self._little_endian)
        self.handlers = {c.id: self.converters[c.topic] for c in reader.connections
                         if c.topic in self.converters}

    def _copy_connections(self) -> None:
        """Add one output connection per distinct input connection."""
        seen: Dict[tuple, Any] = {}
        for connection in self.reader.connections:
            ext = connection.ext
            qos = list(getattr(ext, 'offered_qos_profiles', []))
            fmt = getattr(ext, 'serialization_format', 'cdr')
            key = (connection.topic, connection.msgtype, fmt, repr(qos))
            if key not in seen:
                msgdef = connection.msgdef.data if connection.msgdef.data else None
                digest = connection.digest or None
                if msgdef is None or digest is None:
                    try:
                        msgdef, _ = self.typestore.generate_msgdef(
                            connection.msgtype, ros_version=2)
                        digest = self.typestore.hash_rihs01(connection.msgtype)
                    except (KeyError, ValueError, TypeError, LookupError):
                        msgdef = msgdef or ''
                        digest = digest or 'RIHS01_' + '0' * 64
                seen[key] = self.writer.add_connection(
                    connection.topic, connection.msgtype, msgdef=msgdef, rihs01=digest,
                    serialization_format=fmt, offered_qos_profiles=qos)
                self.used[connection.topic] = connection.msgtype
            self.copies[connection.id] = seen[key]

    def _open_outputs(self, prefix: str, outputs: Sequence[Tuple[str, str]]) -> Dict[str, Any]:
        connections = {}
        for suffix, msgtype in outputs:
            topic = f'{prefix}/{suffix}'
            if topic in self.used:
                raise BagError(f'{self.opts.input}: output topic {topic} is already a topic '
                               'of the input bag')
            self.used[topic] = msgtype
            connections[suffix] = self.writer.add_connection(
                topic, msgtype, typestore=self.typestore)
        return connections

    def _make_stream(self, prefix: str, input_type: str,
                     reencode: Callable[[bytes], bytes]) -> topics.Stream:
        opts = self.opts
        array = input_type == 'pose_array'
        outputs = topics.output_topics(input_type, opts.frames_given, opts.outputs)
        connections = self._open_outputs(prefix, outputs)
        table = plot = None
        tabulated = INPUTS[input_type].carries != 'vector'   # no orientation to show
        if opts.csv is not None and tabulated:
            table = CsvSink(opts.csv / file_name(prefix, '.csv'), opts.sequence,
                            opts.degrees, array, [t for t, _ in outputs])
            self.tables.append(table)
        if opts.plot is not None and tabulated:
            from rot_convert.cli.bag.plot import PlotData
            plot = PlotData(prefix, input_type, self.reader.start_time,
                            max(self.reader.end_time - 1, self.reader.start_time),
                            'deg' if opts.degrees else 'rad', opts.sequence,
                            opts.convention())
            self.plots.append(plot)
        return topics.Stream(prefix, input_type, connections, self.writer.write,
                             self.options, reencode, table, plot, opts.output_frame_id,
                             opts.output_world_frame_id)

    def _little_endian(self, data: bytes, msgtype: str) -> bytes:
        """Return ``data`` (CDR of another encoding) as little-endian CDR, via rosbags."""
        from rosbags.serde import SerdeError
        try:
            message = self.typestore.deserialize_cdr(data, msgtype)
            return bytes(self.typestore.serialize_cdr(message, msgtype, little_endian=True))
        except (SerdeError, struct.error, ValueError, IndexError, KeyError, TypeError,
                UnicodeDecodeError, AssertionError) as error:
            raise MalformedMessage(f'cannot be deserialized: {describe(error)}') from None

    def run(self, progress: Optional[Progress]) -> int:
        """Copy and convert every message; return the number of messages read."""
        write = self.writer.write
        copies = self.copies
        handlers = self.handlers
        done = 0
        for connection, t, data in self.reader.messages():
            if type(data) is not bytes:
                data = bytes(data)
            cid = connection.id
            write(copies[cid], t, data)
            handler = handlers.get(cid)
            if handler is not None:
                handler(t, data)
            done += 1
            if progress is not None and not done & 255:
                progress.update(done)
        return done

    def close(self) -> None:
        """Close the writer and the CSV files."""
        self.writer.close()
        for table in self.tables:
            table.close()

    def draw(self) -> None:
        """Write the PNGs."""
        from rot_convert.cli.bag import plot
        for data in self.plots:
            plot.save(data, self.opts.plot / file_name(data.name, '.png'))

    def summary(self) -> Dict[str, Any]:
        """Return the summary of every converted topic."""
        counts = self.writer.counts
        outputs_by_prefix: Dict[str, Dict[str, int]] = {}
        for connection in self.writer.connections:
            if connection.topic not in self.input_topics:
                prefix = connection.topic.rpartition('/')[0]
                outputs_by_prefix.setdefault(prefix, {})[connection.topic] = (
                    counts[connection.id])
        result: Dict[str, Any] = {}
        for topic, converter in self.converters.items():
            entry = {'type': converter.msgtype, 'input_type': converter.input_type}
            entry.update(converter.total().as_dict())
            if converter.input_type == 'tf':
                entry['frames'] = {}
                for child, stream in converter.frames.items():
                    frame = stream.counts.as_dict()
                    frame['outputs'] = outputs_by_prefix.get(stream.name, {})
                    entry['frames'][child.decode('utf-8', errors='replace')] = frame
            else:
                entry['outputs'] = outputs_by_prefix.get(topic, {})
            result[topic] = entry
        return result


def format_counts(counts: Dict[str, Any]) -> str:
    """Return the counts of one topic or frame as one line."""
    rejected = counts['rejected']
    parts = [f'{counts["messages"]} messages', f'{counts["converted"]} converted']
    total = sum(rejected.values())
    parts.append(f'{total} rejected' + (
        ' (' + ', '.join(f'{r} {n}' for r, n in rejected.items()) + ')' if total else ''))
    parts.append(f'{counts["skipped"]} skipped')
    return (', '.join(parts) + f'; normalised {counts["normalised"]}, '
            f'projected {counts["projected"]}, near gimbal lock {counts["near_gimbal_lock"]} '
            f'(at {counts["at_gimbal_lock"]}), axis-angle near 0 {counts["near_zero"]}, '
            f'near pi {counts["near_pi"]}')


def format_summary(result: Dict[str, Any]) -> str:
    """Return the summary for a person."""
    lines = [f'{result["output"]}: {result["messages"]} messages copied, '
             f'{result["written"]} outputs written; {result["convention"]}']
    if result['frames'] != describe_correction(frame_correction()):
        lines.append(f'frames: {result["frames"]}')
    for topic, entry in result['topics'].items():
        lines.append(f'{topic} [{entry["type"]} as {entry["input_type"]}]: '
                     + format_counts(entry))
        for child, frame in entry.get('frames', {}).items():
            lines.append(f'  frame {child}: ' + format_counts(frame))
    return '\n'.join(lines) + '\n'


def remove(path: Path) -> None:
    """Remove a file or a directory tree."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink()


def convert_bag(opts: BagOptions, stdout: TextIO, stderr: TextIO) -> int:
    """Run the command with parsed options; return the exit status."""
    output = opts.output
    if os.path.lexists(output) and not opts.force:
        raise BagError(f'{output}: exists already (use --force to replace it)')
    if output.resolve() == opts.input.resolve():
        raise BagError(f'{output}: OUTPUT is the INPUT bag')
    reader = open_reader(opts.input)
    errors = read_errors()
    partial = None
    try:
        chosen = select_topics(reader, opts)
        for directory in (opts.csv, opts.plot):
            if directory is not None:
                try:
                    directory.mkdir(parents=True, exist_ok=True)
                except OSError as error:
                    raise BagError(f'{directory}: {describe(error)}') from None
        try:
            parent = output.absolute().parent
            parent.mkdir(parents=True, exist_ok=True)
            partial = Path(tempfile.mkdtemp(prefix=f'.{output.name}.', suffix='.partial',
                                            dir=parent))
        except OSError as error:
            raise BagError(f'{output}: {describe(error)}') from None
        progress = Progress(reader.message_count, stderr) if stderr.isatty() else None
        try:
            bag_run = BagRun(opts, reader, chosen, partial / output.name)
            done = bag_run.run(progress)
            bag_run.close()
        except errors as error:
            raise BagError(f'{opts.input}: {describe(error)}') from None
        if progress is not None:
            progress.finish(done)
        if opts.plot is not None:
            try:
                bag_run.draw()
            except (OSError, ValueError, RuntimeError) as error:
                raise BagError(f'{opts.plot}: cannot draw the plots: {describe(error)}') from None
        if os.path.lexists(output):
            os.rename(output, partial / '.replaced')
        os.rename(partial / output.name, output)
    finally:
        reader.close()
        if partial is not None:
            shutil.rmtree(partial, ignore_errors=True)
    per_topic = bag_run.summary()
    rejected = sum(sum(entry['rejected'].values()) for entry in per_topic.values())
    status = 1 if rejected else 0
    copied = sum(bag_run.writer.counts[cid]
                 for cid in {c.id for c in bag_run.copies.values()})
    result = {
        'input': str(opts.input), 'output': str(output), 'storage': opts.storage,
        'convention': opts.convention(), 'sequence': opts.sequence,
        'angle_unit': 'deg' if opts.degrees else 'rad', 'quaternion_sign': opts.sign,
        'unwrap': opts.unwrap,
        'frames': describe_frames(opts.correction(), None, opts.output_frame_id,
                                  opts.output_world_frame_id),
        'messages': copied,
        'written': sum(bag_run.writer.counts.values()) - copied,
        'exit_status': status, 'topics': per_topic,
    }
    result = no_negative_zero(result)
    stdout.write(json.dumps(result) + '\n' if opts.json else format_summary(result))
    return status


def run(argv: Sequence[str], stdout: TextIO, stderr: TextIO) -> int:
    """Run ``rot-convert bag`` with explicit streams; return the exit status."""
    try:
        opts = parse_arguments(argv)
        if opts is None:
            return 0
        return convert_bag(opts, stdout, stderr)
    except (BagError, UsageError) as error:
        stderr.write('rot-convert: error: ' + ' '.join(str(error).split()) + '\n')
        return 2
    except KeyboardInterrupt:
        stderr.write('rot-convert: error: interrupted; no output bag written\n')
        return 130
    except BrokenPipeError:
        return 0
