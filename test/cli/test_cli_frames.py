"""Tests of the frame options of rot-convert: the single conversion, --stdin and bad values."""

import io
import json
import os
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
from rot_convert.cli import command as cli
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[2]
NED_FRD = ('--input-world-frame', 'ned', '--input-body-frame', 'frd')


def run(*args: str, stdin: str = '') -> tuple:
    """Run the command in-process; return (status, stdout, stderr)."""
    out = io.StringIO()
    err = io.StringIO()
    status = cli.run(list(args), io.StringIO(stdin), out, err)
    return status, out.getvalue(), err.getvalue()


def json_of(*args: str) -> dict:
    """Return the JSON object of a conversion that must succeed."""
    status, out, err = run('--json', *args)
    assert status == 0, err
    return json.loads(out)


def test_level_ned_frd_heading_north_is_enu_flu_yaw_90():
    data = json_of(*NED_FRD, '--degrees', 'euler', '0', '0', '0')
    assert np.allclose(data['euler']['angles'], [0.0, 0.0, 90.0], atol=1e-12)
    # The same attitude as a quaternion in (x, y, z, w) order.
    data = json_of(*NED_FRD, 'quaternion', '0', '0', '0', '1')
    assert np.allclose(data['quaternion'], [0.0, 0.0, 2 ** -0.5, 2 ** -0.5], atol=1e-15)


@pytest.mark.parametrize('kind, numbers', [
    ('quaternion', ['0.1', '-0.2', '0.3', '0.9']),
    ('euler', ['0.3', '-0.4', '2.0']),
    ('axis_angle', ['0.5', '-1.0', '0.25']),
])
def test_every_kind_is_corrected_as_scipy_composes(kind, numbers):
    mounting = ['10', '-20', '95']
    data = json_of(*NED_FRD, '--mounting-rpy-deg', *mounting, kind, *numbers)
    values = [float(n) for n in numbers]
    r_in = {'quaternion': Rotation.from_quat, 'euler': lambda v: Rotation.from_euler('xyz', v),
            'axis_angle': Rotation.from_rotvec}[kind](values)
    w = Rotation.from_matrix([[0, 1, 0], [1, 0, 0], [0, 0, -1]])
    a = Rotation.from_euler('xyz', [10, -20, 95], degrees=True) * Rotation.from_rotvec(
        [np.pi, 0, 0])
    expected = w * r_in * a.inv()
    assert np.allclose(data['euler']['angles'], expected.as_euler('xyz'), atol=1e-12)
    assert np.allclose(data['matrix'], expected.as_matrix(), atol=1e-12)
    if kind == 'quaternion':    # the input's repair is still reported
        assert data['report']['normalised']


def test_stdin_applies_the_same_correction_as_the_single_conversion():
    args = ('--input-world-frame', 'nwu', '--mounting-rpy-deg', '180', '0', '-90')
    lines = ['quaternion 0.1 -0.2 0.3 0.9', 'euler 0.3 -0.4 2.0', '0 0 0 1', 'bad 1 2 3']
    status, out, err = run(*args, '--stdin', stdin='\n'.join(lines) + '\n')
    assert status == 1, err         # the bad line
    results = [json.loads(line) for line in out.splitlines()]
    assert results[3]['line'] == 4 and 'unknown kind' in results[3]['error']
    for line, result in zip(lines[:3], results):
        single = json_of(*args, *line.split()) if line[0].isalpha() else json_of(
            *args, 'quaternion', *line.split())
        assert np.allclose(result['euler']['angles'], single['euler']['angles'], atol=1e-15)
        assert np.allclose(result['quaternion'], single['quaternion'], atol=1e-15)


def test_default_frames_change_nothing():
    plain = json_of('quaternion', '0.1', '-0.2', '0.3', '0.9')
    named = json_of('--input-world-frame', 'enu', '--input-body-frame', 'FLU',
                    '--mounting-rpy-deg', '0', '0', '360', 'quaternion', '0.1', '-0.2', '0.3',
                    '0.9')
    assert named == plain


@pytest.mark.parametrize('args, message', [
    (('--input-world-frame', 'xyz', 'quaternion', '0', '0', '0', '1'),
     "--input-world-frame: expected a world frame, one of 'enu', 'ned', 'nwu', got 'xyz'"),
    (('--input-body-frame=up', 'quaternion', '0', '0', '0', '1'),
     "--input-body-frame: expected a body frame, one of 'flu', 'frd', got 'up'"),
    (('--input-body-frame',), 'option --input-body-frame needs a value'),
    (('--mounting-rpy-deg', '0', '90'),
     "option --mounting-rpy-deg takes 3 numbers (--mounting-rpy-deg R P Y), got 2: '0 90'"),
    (('--mounting-rpy-deg=0,0,90', 'euler', '0', '0', '0'),
     'option --mounting-rpy-deg takes 3 numbers after a space'),
    (('--mounting-rpy-deg', '0', 'north', '0', 'euler', '0', '0', '0'),
     "--mounting-rpy-deg: not a number: 'north'"),
    (('--mounting-rpy-deg', '0', 'nan', '0', 'euler', '0', '0', '0'),
     '--mounting-rpy-deg: expected a mounting rotation: roll, pitch, yaw in degrees, 3 finite '
     'numbers, got (0.0, nan, 0.0)'),
])
def test_bad_frame_options_exit_2_with_one_line(args, message):
    status, out, err = run(*args)
    assert status == 2 and out == ''
    assert err.startswith('rot-convert: error: ') and err.count('\n') == 1
    assert message in err


def test_help_lists_the_frame_options(capsys):
    status, _, _ = run('--help')      # --help writes to sys.stdout
    out = capsys.readouterr().out
    assert status == 0
    for option in ('--input-world-frame FRAME', '--input-body-frame FRAME',
                   '--mounting-rpy-deg R P Y'):
        assert option in out


def test_command_line_as_a_user_types_it():
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    result = subprocess.run(
        [sys.executable, '-m', 'rot_convert', '--json', *NED_FRD, '--mounting-rpy-deg', '180',
         '0', '0', '--degrees', 'euler', '0', '0', '0'],
        capture_output=True, text=True, timeout=60, env=env, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    data = json.loads(result.stdout)
    # Mounted upside down, the sensor's FRD axes are the base's FLU axes: a sensor level in
    # NED (its z down) means a base upside down (its up axis down), heading north.
    assert np.allclose(data['euler']['angles'], [180.0, 0.0, 90.0], atol=1e-12)
    bad = subprocess.run(
        [sys.executable, '-m', 'rot_convert', '--input-world-frame', 'ecef', 'euler', '0', '0',
         '0'], capture_output=True, text=True, timeout=60, env=env, cwd=ROOT)
    assert bad.returncode == 2 and bad.stdout == ''
    assert bad.stderr.startswith('rot-convert: error: --input-world-frame') and \
        'Traceback' not in bad.stderr
