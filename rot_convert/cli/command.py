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

import json
import math
import sys
from typing import List, Optional, Sequence, TextIO

from rot_convert import __version__
from rot_convert.cli.conversion import ARITY
from rot_convert.cli.conversion import conversion_json
from rot_convert.cli.conversion import core_input
from rot_convert.cli.conversion import Options
from rot_convert.cli.conversion import parse_numbers
from rot_convert.cli.display import fit
from rot_convert.cli.display import no_negative_zero
from rot_convert.cli.display import table_number
from rot_convert.cli.options import FRAME_OPTIONS
from rot_convert.cli.options import scan
from rot_convert.cli.options import sequence_option
from rot_convert.cli.options import sign_option
from rot_convert.cli.options import UsageError
from rot_convert.cli.uncertainty import NUMBER_OPTIONS
from rot_convert.cli.uncertainty import side_option
from rot_convert.cli.uncertainty import uncertainty_json
from rot_convert.cli.uncertainty import uncertainty_rows
from rot_convert.core.convention import in_ros_order
from rot_convert.core.convert import CONVERTERS
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import frame_correction

USAGE = """\
usage: rot-convert [--json] [--sequence SEQ] [--degrees] [--quaternion-sign keep|positive_w]
                   [--covariance S11 ... S33] [--angular-velocity WX WY WZ]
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
  --covariance S11 ... S33   the covariance of a small rotation about the orientation (9
                             numbers, rad^2, row-major): prints the Euler angles' covariance
                             J S J^T and standard deviations, as the node's outputs
  --covariance-side SIDE     world (default: about the fixed axes, as a pose covariance) or
                             body (about the body axes, as an Imu orientation_covariance)
  --angular-velocity WX WY WZ  body angular velocity (rad/s): prints the Euler rates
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
SIGNS = ('keep', 'positive_w')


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
                            ('--sequence', '--quaternion-sign', '--covariance-side'),
                            'rot-convert --help', NUMBER_OPTIONS):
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
        elif name in NUMBER_OPTIONS:
            key, checked = value
            setattr(opts, key, checked)
        elif name == '--covariance-side':
            opts.covariance_side = side_option(value)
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
        if opts.covariance is not None or opts.angular_velocity is not None:
            raise UsageError('--covariance and --angular-velocity take the orientation of '
                             'the command line, not --stdin')
    elif opts.kind is None:
        raise UsageError('expected a KIND and its numbers, or --stdin (see rot-convert --help)')
    return opts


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
    angle_scale = 180.0 if euler['unit'] == 'deg' else math.pi
    # (label, values, note, scale): the scale below which a value is shown as rounding noise.
    rows = [
        ('quaternion (x, y, z, w)', data['quaternion'], '', 1.0),
        (f'euler {euler["sequence"]} [{euler["unit"]}]', euler['angles'],
         '(roll, pitch, yaw)' if euler['sequence'] == 'xyz' else '', angle_scale),
        ('axis', aa['axis'], '', 1.0),
        (f'angle [{euler["unit"]}]',
         [math.degrees(aa['angle']) if euler['unit'] == 'deg' else aa['angle']], '',
         angle_scale),
        ('rotation vector [rad]', aa['rotation_vector'], '', math.pi),
    ]
    rows.extend((f'matrix row {k + 1}', row, '', 1.0) for k, row in enumerate(data['matrix']))
    # The report's figures measure small things (a margin, an error): every digit is shown.
    figures = [
        ('  gimbal margin [rad]', [report['gimbal_margin']],
         '(at gimbal lock)' if report['at_gimbal_lock'] else '', 0.0),
        ('  angle margin to 0 [rad]', [report['axis_angle_margin_zero']], '', 0.0),
        ('  angle margin to pi [rad]', [report['axis_angle_margin_pi']], '', 0.0),
        ('  quaternion norm error', [report['norm_error']], '', 0.0),
        ('  orthonormality error', [report['orthonormality_error']], '', 0.0),
        ('  det R', [report['determinant']], '', 0.0),
    ]
    extra = uncertainty_rows(data['euler_uncertainty']) if 'euler_uncertainty' in data else []
    width = max(len(row[0]) for row in rows + figures + extra) + 2

    def row_text(label: str, values: Sequence[float], note: str, scale: float) -> str:
        cells = '  '.join(table_number(float(v), NUMBER_WIDTH, scale) for v in values)
        return f'{label:<{width}}{cells}{"  " + note if note else ""}'.rstrip()

    lines = [row_text(*row) for row in rows]
    lines.append(f'{"report":<{width}}{report["level"]:>{NUMBER_WIDTH}}')
    for message in report['messages']:
        lines.extend(fit(f'  - {message}', indent=4))
    lines.extend(row_text(*row) for row in figures)
    if 'euler_uncertainty' in data:
        lines.extend(row_text(*row) for row in uncertainty_rows(data['euler_uncertainty']))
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
    if opts.covariance is not None or opts.angular_velocity is not None:
        data['euler_uncertainty'] = no_negative_zero(uncertainty_json(
            conversion, opts.covariance, opts.covariance_side, opts.angular_velocity,
            opts.frames, opts.degrees))
    out.write(json.dumps(data) + '\n' if opts.json else format_table(data))
    return 0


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
            from rot_convert.cli.stdin import convert_stream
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
