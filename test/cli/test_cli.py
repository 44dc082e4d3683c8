"""Tests of the rot-convert command: its JSON contract, --stdin and its error paths."""

import io
import json
import math
import os
from pathlib import Path
import re
import subprocess
import sys

import numpy as np
import pytest
from rot_convert.cli import command as cli
from scipy.spatial.transform import Rotation
from support.ros import executable
from support.ros import INSTALL_BASE
from support.ros import python_site_packages

ROOT = Path(__file__).resolve().parents[2]


def rot_convert(*args: str, stdin: str = '') -> subprocess.CompletedProcess:
    """Run ``python -m rot_convert`` as a user would, with a bound."""
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run(
        [sys.executable, '-m', 'rot_convert', *args], input=stdin, capture_output=True,
        text=True, timeout=60, env=env, cwd=ROOT)


def same_rotation(q_xyzw: list, r: Rotation, tol: float = 1e-12) -> bool:
    """Tell whether a quaternion in x, y, z, w order is the rotation ``r`` (q or -q)."""
    return float(np.linalg.norm((Rotation.from_quat(q_xyzw) * r.inv()).as_rotvec())) < tol


def test_quaternion_json_matches_scipy() -> None:
    q = [0.1, -0.2, 0.3, 0.9]
    result = rot_convert('--json', 'quaternion', *map(str, q))
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    r = Rotation.from_quat(q)
    assert np.allclose(data['euler']['angles'], r.as_euler('xyz'), atol=1e-12)
    assert data['euler'] == {'sequence': 'xyz', 'unit': 'rad', 'angles': data['euler']['angles']}
    assert np.allclose(data['axis_angle']['rotation_vector'], r.as_rotvec(), atol=1e-12)
    assert np.allclose(data['matrix'], r.as_matrix(), atol=1e-12)
    assert same_rotation(data['quaternion'], r)
    assert math.isclose(np.linalg.norm(data['quaternion']), 1.0, abs_tol=1e-15)
    report = data['report']
    assert report['level'] == 'WARN' and report['normalised']
    assert report['norm_error'] == pytest.approx(abs(np.linalg.norm(q) - 1.0), rel=1e-12)
    for key in ('messages', 'gimbal_margin', 'at_gimbal_lock', 'axis_angle_margin_zero',
                'axis_angle_margin_pi', 'orthonormality_error'):
        assert key in report


def test_euler_degrees_and_intrinsic_sequence() -> None:
    result = rot_convert('--json', '--degrees', '--sequence', 'ZYX', 'euler', '30', '-20', '10')
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data['euler']['unit'] == 'deg' and data['euler']['sequence'] == 'ZYX'
    assert np.allclose(data['euler']['angles'], [30, -20, 10], atol=1e-10)
    r = Rotation.from_euler('ZYX', [30, -20, 10], degrees=True)
    assert same_rotation(data['quaternion'], r)
    assert data['report']['level'] == 'OK'


def test_rpy_alias_and_positive_w() -> None:
    result = rot_convert('--json', '--sequence', 'rpy', '--quaternion-sign', 'positive_w',
                         'quaternion', '0', '0', '0.6', '-0.8')
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert data['euler']['sequence'] == 'xyz'
    assert data['quaternion'][3] >= 0
    assert np.allclose(data['quaternion'], [0, 0, -0.6, 0.8], atol=1e-15)


def test_axis_angle_and_matrix_inputs_agree() -> None:
    rv = Rotation.from_rotvec([0.3, -1.1, 0.4])
    a = json.loads(rot_convert('--json', 'axis_angle', '0.3', '-1.1', '0.4').stdout)
    m = rv.as_matrix().ravel()
    b = json.loads(rot_convert('--json', 'matrix', *(repr(float(v)) for v in m)).stdout)
    assert np.allclose(a['euler']['angles'], b['euler']['angles'], atol=1e-12)
    assert np.allclose(a['axis_angle']['rotation_vector'], [0.3, -1.1, 0.4], atol=1e-12)
    assert same_rotation(b['quaternion'], rv)


def test_gimbal_lock_is_reported() -> None:
    result = rot_convert('--json', 'euler', '0.3', str(math.pi / 2), '0.2')
    data = json.loads(result.stdout)
    assert data['report']['level'] == 'WARN'
    assert data['report']['at_gimbal_lock'] is True
    assert data['euler']['angles'][2] == 0.0
    rebuilt = Rotation.from_euler('xyz', data['euler']['angles'])
    assert same_rotation(data['quaternion'], rebuilt, tol=1e-14)


def test_human_table() -> None:
    result = rot_convert('euler', '0.1', '0.2', '0.3')
    assert result.returncode == 0, result.stderr
    assert 'quaternion (x, y, z, w)' in result.stdout
    assert 'roll, pitch, yaw' in result.stdout
    assert 'report' in result.stdout and 'OK' in result.stdout


@pytest.mark.parametrize('args, message', [
    ((), 'expected a KIND'),
    (('quaternion', '1', '2', '3'), 'quaternion takes 4 numbers, got 3'),
    (('quaternion', '0', '0', '0', '0'), 'zero'),
    (('quaternion', 'nan', '0', '0', '1'), 'finite'),
    (('euler', '1', 'x', '2'), "not a number: 'x'"),
    (('--sequence', 'xyx y', 'euler', '1', '2', '3'), 'sequence'),
    (('--sequence', 'abc', 'euler', '1', '2', '3'), 'xyz'),
    (('--quaternion-sign', 'up', 'quaternion', '0', '0', '0', '1'), 'positive_w'),
    (('--bogus', 'quaternion', '0', '0', '0', '1'), 'unknown option'),
    (('rotor', '1'), 'unknown kind'),
    (('matrix', '1', '0', '0', '0', '1', '0', '0', '0', '-1'), 'det'),
    (('matrix', '1', '0', '0', '0', '2', '0', '0', '0', '1'), '||r^t r - i||_f <= 0.1'),
])
def test_bad_arguments_exit_2_with_one_line(args: tuple, message: str) -> None:
    result = rot_convert(*args)
    assert result.returncode == 2
    assert result.stdout == ''
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith('rot-convert: error: ')
    assert message.lower() in lines[0].lower()
    assert 'Traceback' not in result.stderr


def test_negative_exponent_numbers_are_not_options() -> None:
    result = rot_convert('--json', 'axis_angle', '-1e-3', '-2.5e-4', '1e-3')
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    assert np.allclose(data['axis_angle']['rotation_vector'], [-1e-3, -2.5e-4, 1e-3],
                       rtol=1e-14, atol=0)


def test_double_dash_ends_the_options() -> None:
    result = rot_convert('--json', '--', 'quaternion', '-0.5', '0.5', '0.5', '0.5')
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)['quaternion'] == [-0.5, 0.5, 0.5, 0.5]
    table = rot_convert('quaternion', '--', '-0.5', '0.5', '0.5', '0.5')
    assert table.returncode == 0, table.stderr
    assert table.stdout == rot_convert('quaternion', '-0.5', '0.5', '0.5', '0.5').stdout
    after = rot_convert('quaternion', '--', '--json', '0', '0', '1')
    assert after.returncode == 2
    assert after.stderr.strip() == "rot-convert: error: not a number: '--json'"


def test_table_angle_in_the_unit_of_the_euler_angles() -> None:
    rows = {line[:30].strip(): line[30:].split()
            for line in rot_convert('--degrees', 'euler', '0', '0', '90').stdout.splitlines()}
    assert 'angle [rad]' not in rows
    assert float(rows['angle [deg]'][0]) == pytest.approx(90.0, abs=1e-9)
    assert float(rows['euler xyz [deg]'][2]) == pytest.approx(90.0, abs=1e-9)
    assert float(rows['rotation vector [rad]'][2]) == pytest.approx(math.pi / 2, abs=1e-9)
    data = json.loads(rot_convert('--json', '--degrees', 'euler', '0', '0', '90').stdout)
    assert data['axis_angle']['angle'] == pytest.approx(math.pi / 2, abs=1e-12)
    rows = {line[:30].strip(): line[30:].split()
            for line in rot_convert('euler', '0', '0', '1').stdout.splitlines()}
    assert float(rows['angle [rad]'][0]) == pytest.approx(1.0, abs=1e-9)


@pytest.mark.parametrize('frames', [('ned', 'frd'), ('ned', 'flu')])
def test_table_shows_the_rounding_of_a_zero_as_0_and_json_keeps_it(frames: tuple) -> None:
    # An exact quarter turn of yaw through NED or NWU: the output yaw is 0 but for rounding
    # (1.27e-14 deg through NED/FRD); the table shows 0, the JSON every digit.
    args = ('--degrees', '--input-world-frame', frames[0], '--input-body-frame', frames[1],
            'euler', '0', '0', '90')
    table = rot_convert(*args).stdout
    rows = {line[:30].strip(): line[30:].split() for line in table.splitlines()}
    for label in ('quaternion (x, y, z, w)', 'euler xyz [deg]', 'axis', 'angle [deg]',
                  'rotation vector [rad]', 'matrix row 1', 'matrix row 2', 'matrix row 3'):
        cells = rows[label][:4] if label != 'euler xyz [deg]' else rows[label][:3]
        assert all('e-' not in v and (float(v) == 0.0 or abs(float(v)) >= 1e-3)
                   for v in cells), table
    data = json.loads(rot_convert('--json', *args).stdout)
    expected = Rotation.from_euler('xyz', data['euler']['angles'], degrees=True)
    assert same_rotation(data['quaternion'], expected)
    assert 0.0 < abs(data['euler']['angles'][2]) < 1e-12    # every digit, not rounded


def test_table_keeps_a_small_angle_that_is_not_rounding() -> None:
    rows = {line[:30].strip(): line[30:].split()
            for line in rot_convert('axis_angle', '1e-6', '0', '0').stdout.splitlines()}
    assert float(rows['rotation vector [rad]'][0]) == pytest.approx(1e-6, rel=1e-9)


def test_stdin_batch_matches_scalar_and_reports_bad_lines() -> None:
    text = '\n'.join([
        '# a comment',
        '0 0 0 1',
        '',
        '0.1, 0.2, 0.3, 0.9',
        'euler 0.1 0.2 0.3',
        'quaternion 0 0 0 0',
        '1 2 3',
        'axis_angle 0 0 3.14159',
        'matrix 1 0 0 0 1 0 0 0 1',
        '0 0 nan 1',
    ]) + '\n'
    result = rot_convert('--stdin', stdin=text)
    assert result.returncode == 1
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert len(rows) == 8
    bad = [('error' in r) for r in rows]
    assert bad == [False, False, False, True, True, False, False, True]
    assert rows[3]['line'] == 6 and 'zero' in rows[3]['error']
    assert rows[4]['line'] == 7 and 'euler or axis_angle' in rows[4]['error']
    assert rows[7]['line'] == 10
    for args, row in [(('quaternion', '0.1', '0.2', '0.3', '0.9'), rows[1]),
                      (('euler', '0.1', '0.2', '0.3'), rows[2]),
                      (('axis_angle', '0', '0', '3.14159'), rows[5])]:
        scalar = json.loads(rot_convert('--json', *args).stdout)
        assert np.allclose(scalar['quaternion'], row['quaternion'], atol=1e-15)
        assert np.allclose(scalar['euler']['angles'], row['euler']['angles'], atol=1e-14)
        assert scalar['report']['level'] == row['report']['level']
        assert scalar['report']['messages'] == row['report']['messages']
    assert rows[5]['report']['level'] == 'WARN'   # near pi
    assert rows[0]['report']['level'] == 'OK'     # at rest: axis undefined but OK


def test_stdin_all_good_exits_0_with_kind_argument() -> None:
    result = rot_convert('--stdin', '--degrees', 'euler', stdin='10 20 30\n-5,0,5\n')
    assert result.returncode == 0, result.stderr
    rows = [json.loads(line) for line in result.stdout.splitlines()]
    assert np.allclose(rows[0]['euler']['angles'], [10, 20, 30], atol=1e-10)
    assert np.allclose(rows[1]['euler']['angles'], [-5, 0, 5], atol=1e-10)


# --- what a person reads: the table, and no negative zero ----------------------------------

#: A negative zero as a person would read it: -0, -0.0, -0.00, ... not followed by digits.
NEGATIVE_ZERO = re.compile(r'(?<![\w.])-0(\.0*)?(?![\d.eE])')

#: Inputs whose outputs have negative zeros, exponents, long and short numbers.
TABLE_INPUTS = [
    ('quaternion', '1', '0', '0', '0'),
    ('quaternion', '-0', '-0', '-0', '1'),
    ('--degrees', '--sequence', 'ZYX', 'euler', '-0', '-0', '-0'),
    ('euler', '0.3', str(math.pi / 2), '0.2'),
    ('axis_angle', '0', '0', '3.14159'),
    ('axis_angle', '-1e-3', '-2.5e-4', '1e-3'),
    ('matrix', '1', '0', '0', '0', '1', '0', '0', '0', '1.0000001'),
    ('quaternion', '0.1', '-0.2', '0.3', '0.9'),
]


def check_table(text: str) -> None:
    """Labels have one width, numbers fill fixed-width columns, 100 columns, no -0."""
    lines = text.splitlines()
    assert lines[0].startswith('quaternion (x, y, z, w)')
    n = cli.NUMBER_WIDTH
    label_width = len(lines[0]) - 4 * n - 3 * 2    # the quaternion row has 4 numbers
    rows = 0
    for line in lines:
        assert len(line) <= 100, line
        assert not NEGATIVE_ZERO.search(line), line
        if line.startswith('  - ') or line.startswith('    '):
            continue    # a message of the report, and its continuation lines
        rows += 1
        label, rest = line[:label_width], line[label_width:]
        assert label.strip() and label.endswith('  '), line
        cells, note = [], ''
        while rest:
            cell, rest = rest[:n], rest[n:]
            assert cell == cell.rjust(n) and ' ' not in cell.strip(), (line, cell)
            cells.append(cell.strip())
            if rest.startswith('  ('):
                note = rest
                break
            assert rest == '' or rest.startswith('  '), line
            rest = rest[2:]
        assert cells, line
        for cell in cells:
            if cell not in ('OK', 'WARN', 'ERROR'):
                assert math.isfinite(float(cell)), line
        assert note == '' or note.endswith(')'), line
    assert rows == 15


@pytest.mark.parametrize('args', TABLE_INPUTS)
def test_table_aligns_in_process(args: tuple) -> None:
    out, err = io.StringIO(), io.StringIO()
    assert cli.run(list(args), io.StringIO(), out, err) == 0, err.getvalue()
    check_table(out.getvalue())


def test_json_has_no_negative_zero_and_same_values() -> None:
    out = io.StringIO()
    assert cli.run(['--json', 'quaternion', '-0', '-0', '-0', '1'], io.StringIO(), out,
                   io.StringIO()) == 0
    assert not NEGATIVE_ZERO.search(out.getvalue()), out.getvalue()
    data = json.loads(out.getvalue())
    assert data['quaternion'] == [0.0, 0.0, 0.0, 1.0]
    out = io.StringIO()
    assert cli.run(['--stdin', 'euler'], io.StringIO('-0 -0 -0\n0 0 3.14159\n'), out,
                   io.StringIO()) == 0
    assert not NEGATIVE_ZERO.search(out.getvalue()), out.getvalue()


def test_installed_rot_convert_table_and_json() -> None:
    path = executable('rot-convert')
    if not path.exists():
        pytest.fail(f'{path} not found: run `make build` first')
    env = dict(os.environ, PYTHONPATH=str(python_site_packages(INSTALL_BASE)))
    for args in TABLE_INPUTS[:4]:
        result = subprocess.run([str(path), *args], capture_output=True, text=True,
                                timeout=60, env=env)
        assert result.returncode == 0, result.stderr
        check_table(result.stdout)
        result = subprocess.run([str(path), '--json', *args], capture_output=True, text=True,
                                timeout=60, env=env)
        assert result.returncode == 0, result.stderr
        assert not NEGATIVE_ZERO.search(result.stdout), result.stdout
