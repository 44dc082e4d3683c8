"""
The options ``rot-convert`` and ``rot-convert bag`` share: one scanner, the same words.

Each bad command line of the table is given to both commands (``rot-convert`` with a
conversion to do, ``rot-convert bag`` with two paths) and must end with exit status 2 and
the same one line; what a command does not share is tested with it (test_cli.py,
test_cli_frames.py, test_bag.py).
"""

import io
from pathlib import Path

import pytest
from rot_convert.cli import command as cli
from rot_convert.cli.bag import command as bag
from rot_convert.cli.options import scan
from rot_convert.cli.options import UsageError


def run_command(*args: str) -> tuple:
    out, err = io.StringIO(), io.StringIO()
    status = cli.run(['euler', '0', '0', '0', *args], io.StringIO(), out, err)
    return status, out.getvalue(), err.getvalue()


def run_bag(tmp_path: Path, *args: str) -> tuple:
    out, err = io.StringIO(), io.StringIO()
    status = bag.run([str(tmp_path / 'in'), str(tmp_path / 'out'), *args], out, err)
    return status, out.getvalue(), err.getvalue()


@pytest.mark.parametrize('args, message', [
    (('--degrees=yes',), "option --degrees takes no value, got '--degrees=yes'"),
    (('--json=1',), "option --json takes no value, got '--json=1'"),
    (('--sequence',), 'option --sequence needs a value'),
    (('--sequence', 'abc'), 'expected an Euler sequence'),
    (('--sequence=xyx',), None),     # valid in both: the error comes after, or none
    (('--quaternion-sign', 'up'), '--quaternion-sign must be one of keep, positive_w'),
    (('--input-world-frame',), 'option --input-world-frame needs a value'),
    (('--input-world-frame', 'ecef'),
     "--input-world-frame: expected a world frame, one of 'enu', 'ned', 'nwu', got 'ecef'"),
    (('--input-body-frame=up',),
     "--input-body-frame: expected a body frame, one of 'flu', 'frd', got 'up'"),
    (('--mounting-rpy-deg', '0', '90'),
     "option --mounting-rpy-deg takes 3 numbers (--mounting-rpy-deg R P Y), got 2: '0 90'"),
    (('--mounting-rpy-deg=0,0,90',),
     'option --mounting-rpy-deg takes 3 numbers after a space (--mounting-rpy-deg R P Y), '
     "got '--mounting-rpy-deg=0,0,90'"),
    (('--mounting-rpy-deg', '0', 'north', '0'), "--mounting-rpy-deg: not a number: 'north'"),
    (('--mounting-rpy-deg', '0', 'inf', '0'), '--mounting-rpy-deg: expected a mounting'),
])
def test_both_commands_refuse_a_bad_option_in_the_same_words(tmp_path: Path, args: tuple,
                                                             message: str) -> None:
    if message is None:
        assert run_command(*args)[0] == 0
        return
    for status, out, err in (run_command(*args), run_bag(tmp_path, *args)):
        assert status == 2 and out == ''
        assert err.startswith('rot-convert: error: ') and err.count('\n') == 1, err
        assert message in err, err


def test_an_unknown_option_names_the_help_of_its_command(tmp_path: Path) -> None:
    _, _, err = run_command('--bogus')
    assert err == "rot-convert: error: unknown option '--bogus' (see rot-convert --help)\n"
    _, _, err = run_bag(tmp_path, '--bogus')
    assert err == ("rot-convert: error: unknown option '--bogus' "
                   '(see rot-convert bag --help)\n')


def test_the_sign_choices_are_each_commands_own(tmp_path: Path) -> None:
    # One orientation has no previous one, so rot-convert has no 'continuous' policy.
    _, _, err = run_command('--quaternion-sign', 'continuous')
    assert 'must be one of keep, positive_w, got' in err
    assert bag.parse_arguments(['a', 'b', '--quaternion-sign', 'continuous']).sign == (
        'continuous')


def test_scan_yields_the_arguments_in_order() -> None:
    scanned = list(scan(
        ['-1e-3', '--flag', '--name', 'v', '--name=w', '--mounting-rpy-deg', '0', '0', '90',
         '-h', '--', '--flag', '-x'], ('--flag',), ('--name',), 'x --help'))
    assert scanned == [
        (None, '-1e-3'), ('--flag', True), ('--name', 'v'), ('--name', 'w'),
        ('--mounting-rpy-deg', ('mounting_rpy_deg', (0.0, 0.0, 90.0))), ('--help', True),
        (None, '--flag'), (None, '-x')]


def test_double_dash_ends_the_options_of_both_commands(tmp_path: Path) -> None:
    out, err = io.StringIO(), io.StringIO()
    status = cli.run(['--json', '--', 'quaternion', '-0.5', '0.5', '0.5', '0.5'],
                     io.StringIO(), out, err)
    assert (status, err.getvalue()) == (0, '')
    assert '"quaternion"' in out.getvalue()
    _, _, err = run_command('--', '--json')     # after --, even --json is a number: bad
    assert err == "rot-convert: error: euler takes 3 numbers, got 4: '0 0 0 --json'\n"
    opts = bag.parse_arguments(['--degrees', '--', '--in.mcap', '--out'])
    assert (opts.input, opts.output, opts.degrees) == (Path('--in.mcap'), Path('--out'), True)
    with pytest.raises(UsageError, match='needs a value'):
        list(scan(['--name'], (), ('--name',), 'x --help'))
