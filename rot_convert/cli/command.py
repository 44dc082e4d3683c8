"""
The ``rot-convert`` command: convert one orientation by hand, or a stream on stdin.

Usage::

    rot-convert [options] quaternion X Y Z W
    rot-convert [options] euler A B C
    rot-convert [options] axis_angle RX RY RZ
    rot-convert [options] matrix R11 R12 R13 R21 R22 R23 R31 R32 R33
    rot-convert [options] --stdin [KIND]
    rot-convert bag INPUT OUTPUT [options]    (see rot_convert.cli.bag.command)

Quaternions are written x, y, z, w here, as in ROS messages; the core works with w, x, y, z
(:func:`rot_convert.core.quaternion.quaternion_from_xyzw` and its inverse reorder them).
Exit status: 0 on success, 2 for bad arguments or an orientation that cannot be converted
(one line on stderr), and with ``--stdin`` 1 if any line was bad, 130 after Ctrl-C.
"""

import codecs
import importlib
import json
import math
import select
import signal
import sys
import threading
from typing import Callable, Iterable, List, Optional, Sequence, TextIO, Tuple

from rot_convert import __version__
from rot_convert.cli.display import fit
from rot_convert.cli.display import no_negative_zero
from rot_convert.cli.display import number
from rot_convert.cli.options import FRAME_OPTIONS
from rot_convert.cli.options import scan
from rot_convert.cli.options import sequence_option
from rot_convert.cli.options import sign_option
from rot_convert.cli.options import UsageError
from rot_convert.core.convert import Conversion
from rot_convert.core.convert import CONVERTERS
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import frame_correction
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.report import SingularityReport
from rot_convert.pipeline.status import in_ros_order

USAGE = """\
usage: rot-convert [--json] [--sequence SEQ] [--degrees] [--quaternion-sign keep|positive_w]
                   KIND NUMBER... | --stdin [KIND]
       rot-convert bag INPUT OUTPUT [options]   (a rosbag2 bag; see rot-convert bag --help)

Convert an orientation into quaternion, Euler angles, axis-angle and rotation matrix, with a
singularity report.

kinds:
  quaternion X Y Z W         x, y, z, w order, as in ROS messages
  euler A B C                first, second, third angle of --sequence, in --degrees or rad
  axis_angle RX RY RZ        rotation vector: axis times angle in radians
  matrix R11 R12 ... R33     nine values, row-major

options:
  --json                     print one JSON object instead of a table
  --sequence SEQ             Euler sequence of the input and output (default xyz = roll,
                             pitch, yaw about fixed axes; lower case extrinsic, upper case
                             intrinsic, alias rpy)
  --degrees                  Euler angles in degrees (input and output)
  --quaternion-sign POLICY   keep (default) or positive_w
  --input-world-frame FRAME  world axes of the input: enu (default; x east, y north, z up),
                             ned (x north, y east, z down) or nwu (x north, y west, z up)
  --input-body-frame FRAME   body axes of the input: flu (default; x forward, y left, z up)
                             or frd (x forward, y right, z down)
  --mounting-rpy-deg R P Y   roll, pitch, yaw in degrees (extrinsic x, y, z) of the sensor
                             relative to the output body (default 0 0 0); the output is
                             always in ENU and the output body frame (FLU)
  --stdin                    read one orientation a line: numbers separated by spaces or
                             commas, optionally after a KIND word; 4 numbers are a
                             quaternion and 9 a matrix when no KIND is given; blank lines and
                             lines starting with # are skipped; prints one JSON line each
                             as the lines arrive (Ctrl-C: the lines read so far, then
                             exit status 130)
  -h, --help                 show this help and exit
  --version                  show the version and exit
  --                         end of the options: every later argument is KIND or a NUMBER
"""

#: How many numbers each kind takes.
ARITY = {'quaternion': 4, 'euler': 3, 'axis_angle': 3, 'matrix': 9}
SIGNS = ('keep', 'positive_w')


class Options:
    """The parsed command line."""

    def __init__(self) -> None:
        self.json = False
        self.sequence = 'xyz'
        self.degrees = False
        self.sign = 'keep'
        self.stdin = False
        self.kind: Optional[str] = None
        self.numbers: List[str] = []
        self.frames: FrameCorrection = IDENTITY_CORRECTION


def parse_arguments(argv: Sequence[str]) -> Optional[Options]:
    """
    Parse ``argv`` (without the program name); return None after --help or --version.

    The options are scanned as :mod:`rot_convert.cli.options` says: numbers such as -1e-3 or
    -inf are never mistaken for options, and every error is exactly one line.
    """
    opts = Options()
    positional: List[str] = []
    frames = {}
    for name, value in scan(argv, ('--json', '--degrees', '--stdin', '--version'),
                            ('--sequence', '--quaternion-sign'), 'rot-convert --help'):
        if name is None:
            positional.append(value)
        elif name == '--help':
            sys.stdout.write(USAGE)
            return None
        elif name == '--version':
            print(f'rot-convert {__version__}')
            return None
        elif name in FRAME_OPTIONS:
            key, checked = value
            frames[key] = checked
        elif name == '--sequence':
            opts.sequence = sequence_option(value)
        elif name == '--quaternion-sign':
            opts.sign = sign_option(value, SIGNS)
        else:
            setattr(opts, name[2:], True)
    if frames:
        opts.frames = frame_correction(**frames)
    if positional:
        opts.kind = positional[0]
        opts.numbers = positional[1:]
        if opts.kind not in ARITY:
            raise UsageError(
                f'unknown kind {opts.kind!r}: expected one of {", ".join(ARITY)}')
    if opts.stdin:
        if opts.numbers:
            raise UsageError('--stdin takes no numbers on the command line')
    elif opts.kind is None:
        raise UsageError('expected a KIND and its numbers, or --stdin (see rot-convert --help)')
    return opts


def parse_numbers(kind: str, tokens: Sequence[str]) -> List[float]:
    """Turn ``tokens`` into the floats of ``kind``; raise UsageError naming a bad token."""
    if len(tokens) != ARITY[kind]:
        raise UsageError(
            f'{kind} takes {ARITY[kind]} numbers, got {len(tokens)}: {" ".join(tokens)!r}')
    values = []
    for token in tokens:
        try:
            values.append(float(token))
        except ValueError:
            raise UsageError(f'not a number: {token!r}') from None
    return values


def core_input(kind: str, values: Sequence[float], degrees: bool) -> object:
    """Reorder or reshape the command-line numbers into what the core expects."""
    if kind == 'quaternion':
        return quaternion_from_xyzw(values)
    if kind == 'matrix':
        return (tuple(values[0:3]), tuple(values[3:6]), tuple(values[6:9]))
    if kind == 'euler' and degrees:
        return [math.radians(v) for v in values]
    return values


def as_json(
    quaternion: Sequence[float],
    euler: Sequence[float],
    sequence: str,
    axis: Sequence[float],
    angle: float,
    rotation_vector: Sequence[float],
    matrix: Sequence[Sequence[float]],
    report: SingularityReport,
    degrees: bool,
) -> dict:
    """
    Lay out one conversion as the documented JSON object (quaternion x, y, z, w).

    A zero is written ``0.0``, never ``-0.0`` (no value changes, see
    :func:`rot_convert.cli.display.no_negative_zero`).
    """
    angles = [math.degrees(a) if degrees else float(a) for a in euler]
    return no_negative_zero({
        'quaternion': [float(c) for c in xyzw_from_quaternion(quaternion)],
        'euler': {'sequence': sequence, 'unit': 'deg' if degrees else 'rad', 'angles': angles},
        'axis_angle': {
            'axis': [float(a) for a in axis],
            'angle': float(angle),
            'rotation_vector': [float(r) for r in rotation_vector],
        },
        'matrix': [[float(v) for v in row] for row in matrix],
        'report': report.as_dict(),
    })


def conversion_json(conversion: Conversion, degrees: bool) -> dict:
    """Lay out a scalar :class:`Conversion` as JSON."""
    c = conversion
    return as_json(
        c.quaternion, c.euler, c.sequence, c.axis, c.angle, c.rotation_vector, c.matrix,
        c.report, degrees)


#: Width of a number in the ``rot-convert`` table: 10 significant digits, sign, exponent.
NUMBER_WIDTH = 16


def format_table(data: dict) -> str:
    """
    Render the JSON layout of one conversion as an aligned table for a person.

    Labels are padded to one width and every number is right-aligned in a column of
    :data:`NUMBER_WIDTH` characters (10 significant digits; ``--json`` has them all), so
    the columns line up from row to row; a zero is never written ``-0``. The rotation angle
    is in the unit of the Euler angles (the JSON's is in radians). The table fits in 100
    columns.
    """
    euler = data['euler']
    aa = data['axis_angle']
    report = data['report']
    rows = [
        ('quaternion (x, y, z, w)', data['quaternion'], ''),
        (f'euler {euler["sequence"]} [{euler["unit"]}]', euler['angles'],
         '(roll, pitch, yaw)' if euler['sequence'] == 'xyz' else ''),
        ('axis', aa['axis'], ''),
        (f'angle [{euler["unit"]}]',
         [math.degrees(aa['angle']) if euler['unit'] == 'deg' else aa['angle']], ''),
        ('rotation vector [rad]', aa['rotation_vector'], ''),
    ]
    rows.extend((f'matrix row {k + 1}', row, '') for k, row in enumerate(data['matrix']))
    figures = [
        ('  gimbal margin [rad]', [report['gimbal_margin']],
         '(at gimbal lock)' if report['at_gimbal_lock'] else ''),
        ('  angle margin to 0 [rad]', [report['axis_angle_margin_zero']], ''),
        ('  angle margin to pi [rad]', [report['axis_angle_margin_pi']], ''),
        ('  quaternion norm error', [report['norm_error']], ''),
        ('  orthonormality error', [report['orthonormality_error']], ''),
        ('  det R', [report['determinant']], ''),
    ]
    width = max(len(label) for label, _, _ in rows + figures) + 2

    def row_text(label: str, values: Sequence[float], note: str) -> str:
        cells = '  '.join(number(float(v), f'>{NUMBER_WIDTH}.10g') for v in values)
        return f'{label:<{width}}{cells}{"  " + note if note else ""}'.rstrip()

    lines = [row_text(*row) for row in rows]
    lines.append(f'{"report":<{width}}{report["level"]:>{NUMBER_WIDTH}}')
    for message in report['messages']:
        lines.extend(fit(f'  - {message}', indent=4))
    lines.extend(row_text(*row) for row in figures)
    return '\n'.join(lines) + '\n'


def convert_one(opts: Options, out: TextIO) -> int:
    """Convert the orientation given on the command line and print it."""
    values = parse_numbers(opts.kind, opts.numbers)
    value = core_input(opts.kind, values, opts.degrees)
    try:
        conversion = CONVERTERS[opts.kind](
            value, sequence=opts.sequence, sign=opts.sign, frames=opts.frames)
    except RotationError as error:
        raise in_ros_order(error, value) if opts.kind == 'quaternion' else error
    data = conversion_json(conversion, opts.degrees)
    out.write(json.dumps(data) + '\n' if opts.json else format_table(data))
    return 0


def parse_line(line: str, default_kind: Optional[str]) -> tuple:
    """Return (kind, floats) of one --stdin line; raise UsageError for a bad one."""
    tokens = line.replace(',', ' ').split()
    kind = default_kind
    if tokens and tokens[0] in ARITY:
        kind = tokens.pop(0)
    elif tokens and tokens[0][:1].isalpha() and tokens[0].lower() not in ('nan', 'inf'):
        raise UsageError(f'unknown kind {tokens[0]!r}: expected one of {", ".join(ARITY)}')
    if kind is None:
        kind = {4: 'quaternion', 9: 'matrix'}.get(len(tokens))
        if kind is None:
            raise UsageError(
                f'{len(tokens)} numbers and no kind: name one of {", ".join(ARITY)} '
                'first (3 numbers could be euler or axis_angle)')
    return kind, parse_numbers(kind, tokens)


#: Most ``--stdin`` lines converted as one batch: enough for the numpy batch path to run at
#: its bulk speed per line, few enough that memory stays bounded however long the input is.
CHUNK_LINES = 1024

#: Most bytes taken from standard input at once by :class:`ChunkReader`.
BLOCK_BYTES = 65536


def input_waiting(stream: object) -> Optional[Callable[[], bool]]:
    """
    Return a check telling whether ``stream``'s file descriptor has input ready, or None.

    None for a stream without a file descriptor (``io.StringIO``) or a platform without
    ``poll``. At the end of a pipe the check says True, since reading then returns at once.
    """
    if not hasattr(select, 'poll'):
        return None
    try:
        fd = stream.fileno()
    except (AttributeError, OSError, ValueError):    # io.UnsupportedOperation is both
        return None
    poller = select.poll()
    poller.register(fd, select.POLLIN)
    return lambda: bool(poller.poll(0))


class ChunkReader:
    """
    Read ``--stdin`` lines in chunks that end as soon as no more input is waiting.

    A chunk ends after ``size`` lines, at the end of the input, or when the lines read so far
    are all there is for now: no complete line is left in what was read and the file
    descriptor has nothing ready. So a file or a fast pipe is converted ``size`` lines at a
    time, while a slow or interactive source gets each line's output right after the line,
    and a burst of lines from a pipe is converted together. A stream with a file descriptor
    and a binary buffer (``sys.stdin``) is read in blocks of ``block`` bytes and split at
    line feeds only, as ``sys.stdin`` splits lines on POSIX; any other stream, or a platform
    without ``poll``, is iterated ``size`` lines a chunk.

    Where the stream's error handler is ``strict``, bytes that do not decode become lone
    surrogates instead (as ``sys.stdin`` has them in the C locale): their line then fails
    to parse as one bad line, rather than ending the whole run.

    Ctrl-C (SIGINT) sets :attr:`interrupted` and ends the chunk at the lines read so far; a
    line whose end was not read yet is dropped, as it may stop in the middle of a number. In
    the main thread, where SIGINT has Python's default handler, :meth:`__enter__` installs a
    handler that interrupts only a read that waits for input: a Ctrl-C while a chunk is
    converted or written takes effect once it is written, so no line read is lost.
    Elsewhere the KeyboardInterrupt of a Ctrl-C outside reading passes through.
    """

    def __init__(self, stream: Iterable[str], size: int = CHUNK_LINES,
                 block: int = BLOCK_BYTES) -> None:
        self.size = size
        self.block = block
        self.line_number = 0
        self.at_end = False
        self.interrupted = False
        self.reading = False
        self.previous_handler: object = None
        self.waiting = input_waiting(stream)
        self.read1 = getattr(getattr(stream, 'buffer', None), 'read1', None)
        if self.waiting is None or self.read1 is None:
            self.waiting = None
            self.lines = iter(stream)
            return
        errors = getattr(stream, 'errors', None)
        self.decoder = codecs.getincrementaldecoder(getattr(stream, 'encoding', None) or 'utf-8')(
            'surrogateescape' if errors in (None, 'strict') else errors)
        self.pending: List[str] = []     # complete lines read and not yet in a chunk
        self.taken = 0                   # how many of them are in a chunk
        self.tail = ''                   # the start of a line whose end is not read yet

    def __enter__(self) -> 'ChunkReader':
        if (threading.current_thread() is threading.main_thread()
                and signal.getsignal(signal.SIGINT) is signal.default_int_handler):
            self.previous_handler = signal.signal(signal.SIGINT, self.on_interrupt)
        return self

    def __exit__(self, *exc_info: object) -> None:
        if self.previous_handler is not None:
            signal.signal(signal.SIGINT, self.previous_handler)
            self.previous_handler = None

    def on_interrupt(self, signum: int, frame: object) -> None:
        """Interrupt a read that waits for input; otherwise end at the end of this chunk."""
        if self.reading:
            raise KeyboardInterrupt
        self.interrupted = True

    def read(self) -> Tuple[int, List[str]]:
        """Return the next chunk as (number of its first line, its lines); no lines at the end."""
        chunk: List[str] = []
        try:
            if self.waiting is None:
                self.iterate(chunk)
            else:
                self.split(chunk)
        except KeyboardInterrupt:
            self.interrupted = True
        finally:
            self.reading = False
        first = self.line_number + 1
        self.line_number += len(chunk)
        return first, chunk

    def iterate(self, chunk: List[str]) -> None:
        """Fill ``chunk`` with up to ``size`` lines of a stream without a file descriptor."""
        self.reading = True
        for line in self.lines:
            chunk.append(line)
            if len(chunk) >= self.size:
                return
        self.at_end = True

    def split(self, chunk: List[str]) -> None:
        """Fill ``chunk`` from the blocks read; wait for input only while it is empty."""
        while len(chunk) < self.size and not self.interrupted:
            if self.taken < len(self.pending):
                end = self.taken + self.size - len(chunk)
                chunk.extend(self.pending[self.taken:end])
                self.taken = min(end, len(self.pending))
                continue
            if self.at_end or (chunk and not self.waiting()):
                return
            self.reading = True
            data = self.read1(self.block)
            self.reading = False
            text = self.tail + self.decoder.decode(data, final=not data)
            self.pending = text.split('\n')
            self.taken = 0
            if data:
                self.tail = self.pending.pop()
            else:
                self.at_end = True
                self.tail = ''
                if not text:
                    self.pending = []


def convert_chunk(opts: Options, first: int, lines: Sequence[str]) -> List[dict]:
    """
    Convert ``lines`` (numbered from ``first``) through the batch path, one result each.

    A result is the JSON layout of a conversion, or ``{'line': N, 'error': ...}``; blank
    lines and comments have none.
    """
    import numpy as np

    from rot_convert.core import batch

    results: List[Optional[dict]] = []
    groups: dict = {}
    for line_number, line in enumerate(lines, start=first):
        text = line.strip()
        if not text or text.startswith('#'):
            continue
        try:
            kind, values = parse_line(text, opts.kind)
        except UsageError as error:
            results.append({'line': line_number, 'error': str(error)})
            continue
        if kind == 'quaternion':
            values = quaternion_from_xyzw(values)
        groups.setdefault(kind, []).append((len(results), line_number, values))
        results.append(None)
    for kind, rows in groups.items():
        array = np.array([values for _, _, values in rows], dtype=float)
        if kind == 'matrix':
            array = array.reshape(-1, 3, 3)
        elif kind == 'euler' and opts.degrees:
            array = np.radians(array)
        result = batch.CONVERTERS[kind](
            array, sequence=opts.sequence, sign=opts.sign, on_error='mask', frames=opts.frames)
        matrices = result.matrix
        for i, (slot, line_number, _) in enumerate(rows):
            if not result.valid[i]:
                error = RotationError(result.errors[i], result.reasons[i])
                if kind == 'quaternion':
                    error = in_ros_order(error, rows[i][2])
                results[slot] = {'line': line_number, 'error': str(error)}
                continue
            results[slot] = as_json(
                result.quaternion[i], result.euler[i], opts.sequence, result.axis[i],
                result.angle[i], result.rotation_vector[i], matrices[i], result.report(i),
                opts.degrees)
    return results


def convert_stream(opts: Options, lines: Iterable[str], out: TextIO,
                   size: int = CHUNK_LINES, block: int = BLOCK_BYTES) -> int:
    """
    Convert every orientation of ``lines`` as it arrives, one JSON line each, in input order.

    Lines are converted in the chunks of :class:`ChunkReader` (``size`` lines, ``block``
    bytes read at once) and each chunk's output is flushed at once, so that
    ``source | rot-convert --stdin`` prints as the source writes. On Ctrl-C the lines read
    so far are converted and printed, then KeyboardInterrupt is raised. Return 1 if any
    line was bad, else 0.
    """
    # Load numpy and the batch path before the first read, not while the first line waits.
    importlib.import_module('rot_convert.core.batch')
    bad = False
    with ChunkReader(lines, size, block) as reader:
        while not reader.at_end and not reader.interrupted:
            first, chunk = reader.read()
            results = convert_chunk(opts, first, chunk)
            if results:
                bad = bad or any('error' in data for data in results)
                out.write(''.join(json.dumps(data) + '\n' for data in results))
                out.flush()
    if reader.interrupted:
        raise KeyboardInterrupt
    return 1 if bad else 0


def run(
    argv: Sequence[str],
    stdin: TextIO,
    stdout: TextIO,
    stderr: TextIO,
) -> int:
    """Run the command with explicit streams; return the exit status."""
    if list(argv[:1]) == ['bag']:     # rot-convert bag ...: recorded data (rosbags, no ROS)
        from rot_convert.cli.bag.command import run as run_bag
        return run_bag(argv[1:], stdout, stderr)
    try:
        opts = parse_arguments(argv)
        if opts is None:
            return 0
        if opts.stdin:
            if stdin is None:       # started with standard input closed (<&-)
                raise UsageError('--stdin: standard input is closed')
            return convert_stream(opts, stdin, stdout)
        return convert_one(opts, stdout)
    except (UsageError, RotationError) as error:
        stderr.write('rot-convert: error: ' + ' '.join(str(error).split()) + '\n')
        return 2
    except KeyboardInterrupt:       # Ctrl-C: what was printed stands (all lines read, --stdin)
        stderr.write('rot-convert: error: interrupted\n')
        return 130
    except BrokenPipeError:
        return 0


def main(argv: Optional[Sequence[str]] = None) -> int:
    """Run ``rot-convert`` on ``sys.argv`` and exit with its status."""
    status = run(sys.argv[1:] if argv is None else argv, sys.stdin, sys.stdout, sys.stderr)
    sys.exit(status)
