"""
Tests of ``rot-convert --stdin`` as a stream: output follows input, and Ctrl-C keeps it.

A live source (``source | rot-convert --stdin``) must get each line's JSON as soon as the
line is read, not at the end of the input; Ctrl-C must print what was read, then one line
on stderr and status 130. The process tests run the installed executable on pipes, each
read bounded; the in-process tests drive :func:`rot_convert.cli.command.run` and
:mod:`rot_convert.cli.stdin`'s ``ChunkReader`` directly.
"""

import io
import json
import os
import select
import signal
import subprocess
import time
from typing import Iterator, List

import pytest
from rot_convert.cli import command as cli
from rot_convert.cli import stdin as cli_stdin
from support.ros import executable
from support.ros import INSTALL_BASE
from support.ros import python_site_packages

#: Bound on the first output line: the process imports numpy on a busy machine first.
FIRST_LINE_TIMEOUT = 60.0
#: Bound on every later output line.
LINE_TIMEOUT = 30.0
INTERRUPTED = b'rot-convert: error: interrupted\n'


class Command:
    """The installed ``rot-convert --stdin`` on pipes, its output read a line at a time."""

    def __init__(self, *args: str) -> None:
        path = executable('rot-convert')
        if not path.exists():
            pytest.fail(f'{path} not found: run `make build` first')
        env = dict(os.environ, PYTHONPATH=str(python_site_packages(INSTALL_BASE)))
        self.process = subprocess.Popen(
            [str(path), '--stdin', *args], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, bufsize=0, env=env)
        self.pending = b''
        self.first = True

    def write(self, data: bytes) -> None:
        """Write ``data`` to the command's stdin at once."""
        self.process.stdin.write(data)
        self.process.stdin.flush()

    def read_line(self) -> bytes:
        """Return the next output line; fail after the bound (the output was held back)."""
        timeout = FIRST_LINE_TIMEOUT if self.first else LINE_TIMEOUT
        self.first = False
        deadline = time.monotonic() + timeout
        fd = self.process.stdout.fileno()
        while b'\n' not in self.pending:
            left = deadline - time.monotonic()
            if left <= 0 or not select.select([fd], [], [], left)[0]:
                pytest.fail(f'no output line within {timeout} s (got {self.pending!r})')
            data = os.read(fd, 65536)
            if not data:
                pytest.fail(f'output ended before a line (got {self.pending!r})')
            self.pending += data
        line, self.pending = self.pending.split(b'\n', 1)
        return line

    def finish(self, timeout: float = 30.0) -> tuple:
        """Wait for the exit (bounded); return (status, rest of stdout, stderr)."""
        try:
            status = self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f'still running after {timeout} s')
        return status, self.pending + self.process.stdout.read(), self.process.stderr.read()

    def close(self) -> None:
        """Kill the process if a failed test left it running."""
        if self.process.poll() is None:
            self.process.kill()
            self.process.communicate(timeout=10)


@pytest.fixture
def command() -> Iterator[type]:
    """Start commands with :class:`Command`; kill any left running at the end."""
    started: List[Command] = []

    def start(*args: str) -> Command:
        started.append(Command(*args))
        return started[-1]

    yield start
    for each in started:
        each.close()


def test_each_line_is_answered_before_the_next_is_written(command) -> None:
    rot = command()
    answers = [
        (b'0 0 0 1\n', lambda d: d['quaternion'] == [0.0, 0.0, 0.0, 1.0]),
        (b'euler 0 0 1.5\n', lambda d: abs(d['euler']['angles'][2] - 1.5) < 1e-12),
        (b'1 2 3\n', lambda d: d['line'] == 3 and 'euler or axis_angle' in d['error']),
        (b'# a comment, then a blank line\n\nmatrix 1 0 0 0 1 0 0 0 1\n',
         lambda d: d['report']['level'] == 'OK' and d['matrix'][2] == [0.0, 0.0, 1.0]),
        (b'quaternion 0 0 0 0\n', lambda d: d['line'] == 7 and 'zero' in d['error']),
    ]
    for line, check in answers:
        rot.write(line)
        data = json.loads(rot.read_line())
        assert check(data), (line, data)
    rot.process.stdin.close()
    status, rest, err = rot.finish()
    assert (status, rest, err) == (1, b'', b'')


def test_ctrl_c_keeps_the_lines_read_and_exits_130(command) -> None:
    rot = command('quaternion')
    rot.write(b'0 0 0 1\n0 0 1 0\n')                       # a burst of two lines
    first = [json.loads(rot.read_line()) for _ in range(2)]
    rot.write(b'0 1 0 0\n')
    first.append(json.loads(rot.read_line()))
    assert [d['quaternion'][3] for d in first] == [1.0, 0.0, 0.0]
    rot.write(b'0 0 0.7071 0.70')       # half a line: cut in the middle of a number
    rot.process.send_signal(signal.SIGINT)
    status, rest, err = rot.finish()
    assert (status, rest, err) == (130, b'', INTERRUPTED)


def test_closed_stdin_is_one_error_line() -> None:
    out, err = io.StringIO(), io.StringIO()
    assert cli.run(['--stdin'], None, out, err) == 2
    assert out.getvalue() == ''
    assert err.getvalue() == 'rot-convert: error: --stdin: standard input is closed\n'


# -- in process: Ctrl-C while reading and while converting ------------------------------------

def interrupted_after(lines: List[str]) -> Iterator[str]:
    """Yield ``lines``, then raise KeyboardInterrupt as Ctrl-C during a read would."""
    yield from lines
    raise KeyboardInterrupt


def test_ctrl_c_while_reading_converts_the_lines_read() -> None:
    out, err = io.StringIO(), io.StringIO()
    lines = ['0 0 0 1\n', '# comment\n', 'euler 0 0 0\n', 'bad\n']
    status = cli.run(['--stdin'], interrupted_after(lines), out, err)
    assert (status, err.getvalue()) == (130, INTERRUPTED.decode())
    rows = [json.loads(line) for line in out.getvalue().splitlines()]
    assert len(rows) == 3 and rows[0]['quaternion'] == [0.0, 0.0, 0.0, 1.0]
    assert rows[2]['line'] == 4 and 'unknown kind' in rows[2]['error']


def test_ctrl_c_while_converting_finishes_the_chunk(monkeypatch) -> None:
    convert = cli_stdin.convert_chunk
    calls = []

    def convert_with_ctrl_c(opts, first, lines):
        calls.append(first)
        if len(calls) == 1:
            os.kill(os.getpid(), signal.SIGINT)     # Ctrl-C in the middle of the chunk
        return convert(opts, first, lines)

    monkeypatch.setattr(cli_stdin, 'convert_chunk', convert_with_ctrl_c)
    opts = cli.parse_arguments(['--stdin'])
    out = io.StringIO()
    with pytest.raises(KeyboardInterrupt):
        cli_stdin.convert_stream(opts, io.StringIO('0 0 0 1\n' * 10), out, size=4)
    assert calls == [1], 'reading stops after the interrupted chunk'
    assert len(out.getvalue().splitlines()) == 4, 'the whole chunk is printed'
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_ignored_sigint_stays_ignored() -> None:
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        assert cli.run(['--stdin'], io.StringIO('0 0 0 1\n'), io.StringIO(), io.StringIO()) == 0
        assert signal.getsignal(signal.SIGINT) is signal.SIG_IGN
    finally:
        signal.signal(signal.SIGINT, previous)


# -- the chunks ------------------------------------------------------------------------------

def all_chunks(reader: 'cli_stdin.ChunkReader') -> List[tuple]:
    """Return every chunk of ``reader`` (first line number, lines), to the end of its input."""
    out = []
    while not reader.at_end:
        out.append(reader.read())
    return out


def test_a_file_is_read_in_chunks_of_the_chunk_size(tmp_path) -> None:
    path = tmp_path / 'in.txt'
    path.write_bytes(b''.join(b'%d 0 0 1\r\n' % k for k in range(10)) + b'last')
    with open(path, encoding='utf-8', errors='strict', newline='\n') as stream:
        got = all_chunks(cli_stdin.ChunkReader(stream, size=4, block=7))
    assert [(first, len(lines)) for first, lines in got] == [(1, 4), (5, 4), (9, 3)]
    assert got[0][1][0] == '0 0 0 1\r' and got[-1][1][-1] == 'last'


def test_a_pipe_chunk_ends_when_no_more_input_is_waiting() -> None:
    read_fd, write_fd = os.pipe()
    with os.fdopen(read_fd, encoding='utf-8', newline='\n') as stream, \
            os.fdopen(write_fd, 'wb', buffering=0) as writer:
        reader = cli_stdin.ChunkReader(stream, size=100, block=4096)
        writer.write(b'a\nb\nc')
        assert reader.read() == (1, ['a', 'b']), 'a burst is one chunk, without its half line'
        writer.write(b'\xc3')                   # half of a two-byte character
        writer.write(b'\xa9\nd\n')
        assert reader.read() == (3, ['c\u00e9', 'd'])
        writer.close()
        assert reader.read() == (5, []) and reader.at_end
