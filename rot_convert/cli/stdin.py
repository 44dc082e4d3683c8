"""
``rot-convert --stdin``: a stream of orientations, one a line, converted as it arrives.

:class:`ChunkReader` cuts standard input into chunks that end as soon as no more input is
waiting; :func:`convert_chunk` converts a chunk's lines through the numpy batch path
(:mod:`rot_convert.core.batch`), one JSON result a line, in input order; and
:func:`convert_stream` joins the two, flushing each chunk's output. The layout of a result
and the numbers of each kind are the one-orientation command's
(:mod:`rot_convert.cli.command`), which imports this module only for ``--stdin``.
"""

import codecs
import importlib
import json
import select
import signal
import threading
from typing import Callable, Iterable, List, Optional, Sequence, TextIO, Tuple

from rot_convert.cli.conversion import ARITY
from rot_convert.cli.conversion import as_json
from rot_convert.cli.conversion import Options
from rot_convert.cli.conversion import parse_numbers
from rot_convert.cli.options import UsageError
from rot_convert.core.convention import in_ros_order
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import quaternion_from_xyzw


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
