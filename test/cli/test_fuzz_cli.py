"""
Fuzz the ``rot-convert`` command: its argument form and ``--stdin``.

Properties, from the README's contract:

* the argument form exits 0 with a correct conversion, or 2 with exactly one line
  ``rot-convert: error: ...`` on stderr; never 1, never a traceback;
* ``--stdin`` prints exactly one JSON line per input line that is neither blank nor a
  ``#`` comment, in input order: a correct conversion, or ``{"line": N, "error": "..."}``
  for a line that cannot be converted; the exit status is 1 if any line was bad, else 0;
* no output ever holds NaN or Inf (which ``json`` would write as ``NaN`` / ``Infinity``).

Results are held against an independent oracle (``fuzz_strategies``: which inputs must
convert, and the rotation they describe, rebuilt with scipy). Most examples run in process
through ``rot_convert.cli.command.run``; a few run ``python -m rot_convert`` as a user would,
to see exit codes, stderr and the absence of tracebacks end to end.
"""

import io
import json
import math
import os
from pathlib import Path
import random
import select
import subprocess
import sys
import tempfile
import threading

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
from rot_convert.cli import command as cli
from rot_convert.cli import stdin as cli_stdin
from scipy.spatial.transform import Rotation
from support.fuzz_strategies import canonical_sequence
from support.fuzz_strategies import EDGE_FLOATS
from support.fuzz_strategies import matrix_inputs
from support.fuzz_strategies import matrix_oracle
from support.fuzz_strategies import nearest_rotation
from support.fuzz_strategies import orthonormality_error
from support.fuzz_strategies import quaternion_oracle
from support.fuzz_strategies import rotation_distance
from support.fuzz_strategies import SEQUENCES
from support.fuzz_strategies import unit_rotations
from support.fuzz_strategies import vector_inputs
from support.fuzz_strategies import vector_oracle

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = int(os.environ.get('ROT_CONVERT_FUZZ_EXAMPLES', '300'))
FUZZ = settings(
    max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much,
                           HealthCheck.data_too_large])
ARITY = {'quaternion': 4, 'euler': 3, 'axis_angle': 3, 'matrix': 9}
REPORT_KEYS = {'level', 'messages', 'gimbal_margin', 'at_gimbal_lock', 'axis_angle_margin_zero',
               'axis_angle_margin_pi', 'norm_error', 'orthonormality_error'}

#: Tokens that are not finite numbers, or not numbers at all.
BAD_TOKENS = ('nan', 'NaN', '-nan', 'inf', '-inf', 'Infinity', '1e400', '-1e400', 'abc', '',
              '0x1p3', '1e', '--', '-', '\u22121', '1.0.0', 'None', 'true', '#', '1;2', '+-1',
              '\x00', '\udcff', 'euler', 'quaternion')
#: Tokens that Python's float() takes although they look odd.
ODD_NUMBERS = ('1_0', '+1', '.5', '5.', ' 1 ', '1e-400', '-0', '\u0661', '0e0', '1E2')


# -- the oracle ------------------------------------------------------------------------------

def _number(token: str):
    """Return float(token), or None where float() refuses it."""
    try:
        return float(token)
    except ValueError:
        return None


def line_oracle(text: str, default_kind, degrees: bool) -> tuple:
    """
    Say what one orientation (a --stdin line, or KIND NUMBER... of the argument form) gives.

    :returns: ``(allowed, kind, floats)``: ``allowed`` is a set of outcomes, 'ok' and/or
        'error' (both on a tolerance boundary); ``floats`` are the numbers as the core gets
        them (radians for Euler angles).
    """
    return token_oracle(text.replace(',', ' ').split(), default_kind, degrees)


def token_oracle(tokens: list, default_kind, degrees: bool) -> tuple:
    """Say what an orientation given as a list of words gives (see :func:`line_oracle`)."""
    tokens = list(tokens)
    kind = default_kind
    if tokens and tokens[0] in ARITY:
        kind = tokens.pop(0)
    if kind is None:
        kind = {4: 'quaternion', 9: 'matrix'}.get(len(tokens))
    if kind is None or len(tokens) != ARITY[kind]:
        return {'error'}, kind, None
    floats = [_number(t) for t in tokens]
    if any(f is None for f in floats):
        return {'error'}, kind, None
    if kind == 'quaternion':
        x, y, z, w = floats
        reasons, _ = quaternion_oracle((w, x, y, z))
        floats = [w, x, y, z]
    elif kind == 'matrix':
        reasons, _ = matrix_oracle([floats[0:3], floats[3:6], floats[6:9]])
    else:
        if kind == 'euler' and degrees:
            floats = [math.radians(f) for f in floats]
        reasons, _ = vector_oracle(floats, rotation_vector=kind == 'axis_angle')
    allowed = {'error'} if reasons else {'ok'}
    if None in reasons:
        allowed.add('ok')
    return allowed, kind, floats


def no_constants(name: str) -> None:
    """Refuse NaN and Infinity in JSON output."""
    raise AssertionError(f'JSON output holds {name}')


def check_result(data: dict, kind: str, floats: list, sequence: str, degrees: bool,
                 sign: str) -> None:
    """Hold one JSON conversion to the rotation its input describes."""
    assert set(data) == {'quaternion', 'euler', 'axis_angle', 'matrix', 'report'}, data
    if kind == 'quaternion':
        ref = Rotation.from_quat(floats, scalar_first=True)
        tol = 1e-13
    elif kind == 'euler':
        ref = Rotation.from_euler(sequence, floats)
        tol = 1e-12 + 1e-15 * max(abs(f) for f in floats)
    elif kind == 'axis_angle':
        theta = math.hypot(*floats)
        if theta >= 1e15:
            ref = None
        else:
            ref = Rotation.from_rotvec(floats)
        tol = 1e-12 + 4e-16 * theta
    else:
        m = np.array(floats).reshape(3, 3)
        ref = nearest_rotation(m)
        err = orthonormality_error(m)
        tol = 1e-12 + 4 * err if err <= 2e-6 else 1e-11
    q = data['quaternion']
    assert len(q) == 4 and abs(math.hypot(*q) - 1.0) < 1e-15 * 4
    if ref is None:
        ref = Rotation.from_quat(q)
    assert rotation_distance(Rotation.from_quat(q), ref) <= tol, (data, floats)
    if sign == 'positive_w':
        assert q[3] >= 0.0
    euler = data['euler']
    assert euler['sequence'] == sequence
    assert euler['unit'] == ('deg' if degrees else 'rad')
    angles = [math.radians(a) for a in euler['angles']] if degrees else euler['angles']
    assert rotation_distance(Rotation.from_euler(sequence, angles), ref) <= tol + 1e-13
    aa = data['axis_angle']
    assert 0.0 <= aa['angle'] <= math.pi
    assert abs(math.hypot(*aa['axis']) - 1.0) < 1e-15 * 4
    assert rotation_distance(Rotation.from_rotvec(aa['rotation_vector']), ref) <= tol
    matrix = np.array(data['matrix'])
    assert matrix.shape == (3, 3)
    assert rotation_distance(Rotation.from_matrix(matrix), ref) <= tol
    report = data['report']
    assert REPORT_KEYS <= set(report), report
    assert report['level'] in ('OK', 'WARN'), report


def run_cli(argv: list, stdin: str = '') -> tuple:
    """Run the command in process; return (status, stdout, stderr). It must not raise."""
    out = io.StringIO()
    err = io.StringIO()
    status = cli.run(argv, io.StringIO(stdin), out, err)
    return status, out.getvalue(), err.getvalue()


# -- strategies ------------------------------------------------------------------------------

def _format(value: float, style: int) -> str:
    """Write a float as repr, %.17g or %e."""
    if style == 0:
        return repr(value)
    if style == 1:
        return f'{value:.17g}'
    return f'{value:e}'


@st.composite
def orientations(draw) -> tuple:
    """Draw (kind word or None, number tokens) for one orientation, good or bad."""
    kind = draw(st.sampled_from(sorted(ARITY)))
    if kind == 'quaternion':
        r = draw(unit_rotations())
        x, y, z, w = r.as_quat()
        scale = draw(st.sampled_from((1.0,) * 6 + (-1.0, 1.05, 1.2, 0.0, 1e-13, 16384.0,
                                                   1e308)))
        values = [float(c) * scale for c in (x, y, z, w)]
    elif kind == 'matrix':
        m = draw(st.one_of(matrix_inputs(), unit_rotations().map(lambda r: r.as_matrix())))
        try:
            values = [float(v) for row in m for v in row]
        except (TypeError, ValueError, OverflowError):
            values = [float(v) for v in draw(unit_rotations()).as_matrix().ravel()]
        if len(values) != 9:
            values = values[:9] + [0.0] * (9 - len(values[:9]))
    else:
        v = draw(vector_inputs(singular_middle=kind == 'euler'))
        try:
            values = [float(c) for c in v]
        except (TypeError, ValueError, OverflowError):
            values = list(draw(st.lists(st.sampled_from(EDGE_FLOATS), min_size=3, max_size=3)))
    style = draw(st.integers(0, 2))
    tokens = [_format(v, style) for v in values]
    mutation = draw(st.sampled_from(('none',) * 6 + ('bad', 'odd', 'drop', 'add')))
    if mutation == 'bad' and tokens:
        tokens[draw(st.integers(0, len(tokens) - 1))] = draw(st.sampled_from(BAD_TOKENS))
    elif mutation == 'odd' and tokens:
        tokens[draw(st.integers(0, len(tokens) - 1))] = draw(st.sampled_from(ODD_NUMBERS))
    elif mutation == 'drop' and tokens:
        tokens.pop(draw(st.integers(0, len(tokens) - 1)))
    elif mutation == 'add':
        tokens.append('0')
    word = kind if draw(st.integers(0, 3)) or kind in ('euler', 'axis_angle') else None
    if draw(st.integers(0, 9)) == 0:
        word = draw(st.sampled_from(sorted(ARITY) + ['rotation', 'Quaternion']))
    return word, tokens


@st.composite
def stdin_lines(draw) -> str:
    """Draw one line of --stdin input: an orientation, a comment or a blank line."""
    what = draw(st.sampled_from(('orientation',) * 6 + ('comment', 'blank', 'junk')))
    if what == 'comment':
        return draw(st.sampled_from(('#', '# a comment', '  # indented', '#1 0 0 0')))
    if what == 'blank':
        return draw(st.sampled_from(('', ' ', '\t', '  \t ')))
    if what == 'junk':
        return draw(st.text(
            alphabet=st.characters(blacklist_characters='\n\r\x0b\x0c\x1c\x1d\x1e\x85'
                                   '\u2028\u2029', blacklist_categories=('Cs',)),
            max_size=30))
    word, tokens = draw(orientations())
    separator = draw(st.sampled_from((' ', ',', ', ', '\t', '  ', ' ,')))
    text = separator.join(tokens)
    if word is not None:
        text = word + draw(st.sampled_from((' ', '\t', ', '))) + text
    return draw(st.sampled_from(('', ' ', '\t'))) + text


options = st.fixed_dictionaries({
    'sequence': st.sampled_from(SEQUENCES + ('rpy',)),
    'degrees': st.booleans(),
    'sign': st.sampled_from(('keep', 'positive_w')),
    'json': st.booleans(),
})


def option_argv(opts: dict) -> list:
    """Write the options as arguments."""
    argv = ['--sequence', opts['sequence'], '--quaternion-sign', opts['sign']]
    if opts['degrees']:
        argv.append('--degrees')
    if opts['json']:
        argv.append('--json')
    return argv


# -- --stdin ---------------------------------------------------------------------------------

def check_stream(stdin: str, default_kind, opts: dict, status: int, stdout: str,
                 stderr: str) -> tuple:
    """Check a --stdin run against the oracle; return (good, bad) counts."""
    sequence = canonical_sequence(opts['sequence'])
    assert stderr == '', stderr
    expected = []
    for number, line in enumerate(stdin.split('\n'), start=1):
        text = line.strip()
        if text and not text.startswith('#'):
            expected.append((number, text))
    out_lines = stdout.split('\n')
    assert out_lines[-1] == '', 'output ends with a newline'
    out_lines = out_lines[:-1] if stdout else []
    assert len(out_lines) == len(expected), (len(out_lines), len(expected))
    bad = 0
    for (number, text), line in zip(expected, out_lines):
        data = json.loads(line, parse_constant=no_constants)
        allowed, kind, floats = line_oracle(text, default_kind, opts['degrees'])
        if 'error' in data:
            bad += 1
            assert set(data) == {'line', 'error'}, data
            assert data['line'] == number, (data, number)
            assert isinstance(data['error'], str) and data['error'], data
            assert 'error' in allowed, f'line {number} {text!r} refused: {data["error"]}'
        else:
            assert 'ok' in allowed, f'line {number} {text!r} converted, expected an error'
            check_result(data, kind, floats, sequence, opts['degrees'], opts['sign'])
    assert status == (1 if bad else 0), (status, bad)
    return len(expected) - bad, bad


#: Lines only the reading of bytes sees: a CR LF ending, bytes that are not UTF-8, and
#: characters of two and three bytes that a block may cut.
RAW_LINES = (b'0 0 0 1\r', b'\xff\xfe 1 0 0', b'euler 0.1 0.2 0.3 \xc3\xa9', b'\xc3(',
             b'# \xe2\x82\xac', b'quaternion 0 0 0 1\x80')


def stream_result(argv: list, stream, size: int, block: int = cli_stdin.BLOCK_BYTES) -> tuple:
    """Run --stdin on ``stream`` in chunks of ``size`` lines; return (status, stdout)."""
    out = io.StringIO()
    status = cli_stdin.convert_stream(cli.parse_arguments(argv), stream, out, size, block)
    return status, out.getvalue()


@settings(FUZZ, max_examples=max(EXAMPLES // 3, 20))
@given(st.lists(st.one_of(stdin_lines().map(lambda s: s.encode('utf-8', 'surrogateescape')),
                          st.sampled_from(RAW_LINES)), max_size=40),
       options, st.sampled_from([None] + sorted(ARITY)), st.booleans(), st.integers(1, 12),
       st.integers(1, 64))
def test_stdin_in_chunks_prints_what_the_whole_input_gives(
        lines, opts, default_kind, trailing_newline, size, block) -> None:
    data = b'\n'.join(lines) + (b'\n' if trailing_newline and lines else b'')
    text = data.decode('utf-8', 'surrogateescape')
    argv = option_argv(opts) + ['--stdin'] + ([default_kind] if default_kind else [])
    whole = stream_result(argv, io.StringIO(text), size=10 ** 9)     # one batch of all
    assert stream_result(argv, io.StringIO(text), size) == whole
    with tempfile.TemporaryFile() as raw:       # a file: the blocks of bytes, poll, decoding
        raw.write(data)
        raw.seek(0)
        stream = io.TextIOWrapper(raw, encoding='utf-8', errors='strict', newline='\n')
        assert stream_result(argv, stream, size, block) == whole
        raw.seek(0)
        reader = cli_stdin.ChunkReader(stream, size, block)
        read = []
        while not reader.at_end:
            first, chunk = reader.read()
            assert first == len(read) + 1 and len(chunk) <= size
            assert chunk or reader.at_end, 'only the last chunk is empty'
            read.extend(chunk)
    expected = text.split('\n')
    if expected[-1] == '':
        expected.pop()
    assert read == expected


@FUZZ
@given(st.lists(stdin_lines(), max_size=25), options,
       st.sampled_from((None, None, None, 'quaternion', 'euler', 'axis_angle', 'matrix')),
       st.booleans())
def test_stdin_stream(lines, opts, default_kind, trailing_newline) -> None:
    stdin = '\n'.join(lines) + ('\n' if trailing_newline and lines else '')
    argv = option_argv(opts) + ['--stdin'] + ([default_kind] if default_kind else [])
    status, stdout, stderr = run_cli(argv, stdin)
    check_stream(stdin, default_kind, opts, status, stdout, stderr)


# -- the argument form -----------------------------------------------------------------------

@FUZZ
@given(orientations(), options)
def test_argument_form(orientation, opts) -> None:
    word, tokens = orientation
    argv = option_argv(opts) + ([word] if word else []) + tokens
    status, stdout, stderr = run_cli(argv)
    if word not in ARITY:
        allowed = {'error'}
        kind = floats = None
    else:
        allowed, kind, floats = token_oracle(tokens, word, opts['degrees'])
    if status == 0:
        assert 'ok' in allowed, f'{argv!r} converted, expected an error'
        assert stderr == ''
        if opts['json']:
            lines = stdout.split('\n')
            assert len(lines) == 2 and lines[1] == '', stdout
            data = json.loads(lines[0], parse_constant=no_constants)
            check_result(data, kind, floats, canonical_sequence(opts['sequence']),
                         opts['degrees'], opts['sign'])
        else:
            assert stdout.startswith('quaternion (x, y, z, w)'), stdout
            assert 'nan' not in stdout.lower() and 'inf' not in stdout.lower(), stdout
    else:
        assert status == 2, (argv, status, stdout, stderr)
        assert 'error' in allowed, f'{argv!r} refused: {stderr}'
        assert stdout == ''
        assert stderr.startswith('rot-convert: error: ') and stderr.count('\n') == 1, stderr


ARGUMENT_TOKENS = (
    '--json', '--degrees', '--stdin', '--sequence', '--sequence=ZYX', '--sequence=xyzx',
    '--quaternion-sign', '--quaternion-sign=positive_w', '--quaternion-sign=always', '--frob',
    '--json=1', '--', '-', 'quaternion', 'euler', 'axis_angle', 'matrix', 'rpy', 'xyz', '0',
    '1', '-1', '0.5', 'nan', '-inf', '1e308', '-1e-3', 'keep', 'continuous', '')


@FUZZ
@given(st.lists(st.sampled_from(ARGUMENT_TOKENS), max_size=14))
def test_any_argument_list(argv) -> None:
    status, stdout, stderr = run_cli(argv, stdin='0 0 0 1\n1 0 0\n')
    assert status in (0, 1, 2), status
    if status == 2:
        assert stderr.startswith('rot-convert: error: ') and stderr.count('\n') == 1, stderr
        assert stdout == ''
    elif status == 1:
        assert '--stdin' in argv, 'only --stdin exits 1'
    assert 'Traceback' not in stderr


# -- end to end, as a user runs it -----------------------------------------------------------

def run_process(argv: list, stdin: bytes = b'', env: dict = None) -> subprocess.CompletedProcess:
    """Run ``python -m rot_convert`` with a bound."""
    full_env = dict(os.environ, PYTHONPATH=str(ROOT))
    full_env.update(env or {})
    return subprocess.run(
        [sys.executable, '-m', 'rot_convert', *argv], input=stdin, capture_output=True,
        timeout=120, env=full_env, cwd=ROOT)


def generated_stream(seed: int, count: int) -> str:
    """Write ``count`` lines of mixed good, bad, comment and blank --stdin input."""
    rng = random.Random(seed)
    numbers = [repr(v) for v in EDGE_FLOATS] + list(BAD_TOKENS[:12]) + list(ODD_NUMBERS)
    lines = []
    for _ in range(count):
        kind = rng.choice(('quaternion', 'euler', 'axis_angle', 'matrix', None, '#', ''))
        if kind == '#':
            lines.append('# comment ' + str(rng.random()))
            continue
        if kind == '':
            lines.append(rng.choice(('', '   ')))
            continue
        arity = ARITY.get(kind) or rng.choice((3, 4, 9))
        if rng.random() < 0.6:
            if arity == 4:
                values = list(Rotation.random(random_state=rng.randrange(2 ** 31)).as_quat())
            elif arity == 9:
                values = list(Rotation.random(
                    random_state=rng.randrange(2 ** 31)).as_matrix().ravel())
            else:
                values = [rng.uniform(-4.0, 4.0) for _ in range(3)]
            tokens = [repr(float(v)) for v in values]
        else:
            tokens = [rng.choice(numbers) for _ in range(arity + rng.choice((-1, 0, 0, 0, 1)))]
        sep = rng.choice((' ', ',', ', ', '\t'))
        lines.append(((kind + ' ') if kind else '') + sep.join(tokens))
    return '\n'.join(lines) + '\n'


def test_stdin_end_to_end_mixed_stream() -> None:
    stdin = generated_stream(seed=5, count=2000)
    for env in ({}, {'LC_ALL': 'C'}):
        result = run_process(['--stdin'], stdin.encode(), env)
        stderr = result.stderr.decode(errors='replace')
        assert 'Traceback' not in stderr and stderr == '', stderr
        stdout = result.stdout.decode()
        opts = {'sequence': 'xyz', 'degrees': False, 'sign': 'keep', 'json': True}
        good, bad = check_stream(stdin, None, opts, result.returncode, stdout, '')
        assert good > 500 and bad > 300, (good, bad)


def test_stdin_end_to_end_undecodable_bytes() -> None:
    stdin = b'\xff\xfe 1 0 0\n0 0 0 1\n\x00\x01\x02\n\xc3\x28 0 0 0 1\nquaternion 0 0 0 1\x80\n'
    result = run_process(['--stdin'], stdin)
    stderr = result.stderr.decode(errors='replace')
    assert 'Traceback' not in stderr and stderr == '', stderr
    lines = result.stdout.decode().splitlines()
    assert len(lines) == 5, lines
    data = [json.loads(line, parse_constant=no_constants) for line in lines]
    assert [d.get('line') for d in data] == [1, None, 3, 4, 5], data
    assert result.returncode == 1


def test_stdin_end_to_end_empty_and_comments_only() -> None:
    for stdin in (b'', b'\n\n', b'# only a comment\n   \n#\n'):
        result = run_process(['--stdin'], stdin)
        assert result.returncode == 0 and result.stdout == b'' and result.stderr == b''


def test_argument_form_end_to_end_errors() -> None:
    cases = (
        [], ['frobnicate'], ['quaternion', 'nan', '0', '0', '1'], ['quaternion', '0', '0', '0',
                                                                   '0'],
        ['quaternion', '0', '0', '0', '16384'], ['euler', '1', '2'],
        ['matrix', '-1', '0', '0', '0', '1', '0', '0', '0', '1'],
        ['matrix', '0', '0', '0', '0', '1', '0', '0', '0', '1'],
        ['--sequence', 'xyzx', 'euler', '0', '0', '0'], ['--json', 'axis_angle', '1e400', '0',
                                                         '0'],
        ['--quaternion-sign', 'continuous', 'quaternion', '0', '0', '0', '1'],
        ['--stdin', 'quaternion', '0', '0', '0', '1'], ['--sequence'], ['--json=yes'],
        ['quaternion', '0', '0', '0', '\udcff'],
    )
    for argv in cases:
        result = run_process(argv)
        stderr = result.stderr.decode(errors='replace')
        assert result.returncode == 2, (argv, result.returncode, stderr)
        assert result.stdout == b'', argv
        assert stderr.startswith('rot-convert: error: ') and stderr.count('\n') == 1, (
            argv, stderr)


def test_stdin_end_to_end_closed_pipe() -> None:
    """
    A reader that stops early (``| head -1``) ends the command quietly, status 0.

    The input is written from a thread, as the command before it in a pipeline would: the
    command prints as it reads, so it waits for its output to be read once the pipe is full.
    """
    stdin = ('0 0 0 1\n' * 40000).encode()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    process = subprocess.Popen(
        [sys.executable, '-m', 'rot_convert', '--stdin'], stdin=subprocess.PIPE,
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, cwd=ROOT)

    def feed() -> None:
        try:
            process.stdin.write(stdin)
            process.stdin.close()
        except BrokenPipeError:     # the command ended first: it stops when stdout closes
            pass

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        assert select.select([process.stdout], [], [], 60.0)[0], 'no output within 60 s'
        first = process.stdout.readline()
        process.stdout.close()
        status = process.wait(timeout=60)
        stderr = process.stderr.read().decode(errors='replace')
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
        writer.join(timeout=10)
    assert not writer.is_alive()
    assert json.loads(first)['quaternion'] == [0.0, 0.0, 0.0, 1.0]
    assert (status, stderr) == (0, '')
