"""
Tests of what ``make run`` shows: the ``monitor`` node and ``run_demo``.

At three levels: the formatters as pure functions (no DDS), the Monitor node in-process on
a private rclpy Context fed with fake converter outputs, and ``run_demo`` (what ``make run``
runs) with the installed converter, demo_source and monitor in their own processes.
"""

import io
import math
from pathlib import Path
import re
import signal
import string
import subprocess
import sys
import time
from typing import Any, List, Tuple

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import pytest
from rclpy.parameter import Parameter
from rot_convert.cli.display import fit
from rot_convert.cli.display import fixed
from rot_convert.cli.display import no_negative_zero
from rot_convert.cli.display import number
from rot_convert.cli.display import relative_time
from rot_convert.demo import run as run_demo
from rot_convert.demo.monitor import MISSING_AFTER
from rot_convert.demo.monitor import Monitor
from rot_convert.demo.monitor import usage
from rot_convert.demo.monitor_format import format_diagnostics
from rot_convert.demo.monitor_format import format_live_line
from rot_convert.demo.monitor_format import format_singularity
from rot_convert.demo.monitor_format import input_label
from rot_convert.demo.monitor_format import KindThrottle
from rot_convert.demo.monitor_format import LABEL_WIDTH
from rot_convert.demo.monitor_format import message_kind
from rot_convert.demo.monitor_format import missing_line
from rot_convert.demo.monitor_format import settings_lines
from rot_convert.demo.monitor_format import status_names
from rot_convert.demo.monitor_format import topic_group
from rot_convert.node.converter import ConverterNode
from rot_convert.node.messages import LEVEL_BYTES
from std_msgs.msg import Header
from support.ros import executable
from support.ros import Harness
from support.ros import INSTALL_BASE
from support.ros import params_file
from support.ros import ros_env
from support.ros import RosProcess
from support.ros import wait_for

ROOT = Path(__file__).resolve().parents[2]

#: A negative zero as a person would read it: -0, -0.0, -0.00, ... not followed by digits.
NEGATIVE_ZERO = re.compile(r'(?<![\w.])-0(\.0*)?(?![\d.eE])')

GIMBAL = 'gimbal lock of xyz: third angle set to 0, first angle carries the combined rotation'
NEAR = 'near gimbal lock of xyz: middle angle {:.3f} deg from its singular value'
NAN = ('input rejected (non_finite): expected a quaternion of 4 finite numbers, '
       'got (nan, 0.0, 0.0, 1.0)')


def header(seconds: float, frame_id: str = 'odom') -> Header:
    """Return a header stamped ``seconds``."""
    sec = math.floor(seconds)
    return Header(stamp=Time(sec=sec, nanosec=round((seconds - sec) * 1e9)), frame_id=frame_id)


def vector(h: Header, x: float, y: float, z: float) -> Vector3Stamped:
    """Return a Vector3Stamped."""
    msg = Vector3Stamped(header=h)
    msg.vector.x, msg.vector.y, msg.vector.z = x, y, z
    return msg


def status(level: str, message: str, name: str = '/rot_convert: singularity',
           values: tuple = ()) -> DiagnosticStatus:
    """Return a DiagnosticStatus."""
    return DiagnosticStatus(
        level=LEVEL_BYTES[{'OK': 0, 'WARN': 1, 'ERROR': 2}[level]], name=name, message=message,
        hardware_id='odom', values=[KeyValue(key=k, value=v) for k, v in values])


#: The ``frames`` of a converter of NED/FRD input mounted turned 90 degrees.
FRAMES = 'input NED/FRD, mounting rpy (0, 0, 90) deg -> output ENU/FLU'


def conversion_status(name: str = '/rot_convert: conversion', **counts: str
                      ) -> DiagnosticStatus:
    """Return a conversion status like the converter's, with ``counts`` over the defaults."""
    values = {
        'received': '20', 'converted': '19', 'rejected': '1', 'rejected non_finite': '1',
        'rejected zero_norm': '0', 'skipped (imu without orientation)': '0',
        'normalised': '0', 'projected': '0', 'near gimbal lock': '5', 'at gimbal lock': '1',
        'axis-angle near 0': '0', 'axis-angle near pi': '0', 'incompatible QoS events': '0',
        'input rate (Hz)': '20.001', 'input type': 'quaternion', 'input topic': '/input',
        'input publishers': '1', 'euler sequence': 'xyz', 'angle unit': 'rad',
        'quaternion sign': 'keep', 'unwrap euler': 'False',
        'outputs': 'quaternion,euler,axis_angle',
        'convention': 'euler xyz (extrinsic) in rad, quaternion sign keep, unwrap False',
        'frames': FRAMES,
        'raw CDR messages': '20', 'typed messages': '0',
        'security': 'off (ROS_SECURITY_ENABLE is not true): unsecured'}
    values.update(counts)
    return status('ERROR', 'near gimbal lock: 4, at gimbal lock: 1, rejected (non_finite): 1',
                  name, tuple(values.items()))


def joined(lines: List[str]) -> str:
    """Return wrapped lines as the one line they were."""
    return ' '.join(line.strip() for line in lines)


def check_lines(lines: List[str]) -> None:
    """Every line fits in 100 columns and shows no negative zero."""
    for line in lines:
        assert len(line) <= 100, f'{len(line)} columns: {line!r}'
        assert not NEGATIVE_ZERO.search(line), line


# --- pure functions --------------------------------------------------------------------------

@pytest.mark.parametrize('value, spec, text', [
    (-0.0, '.2f', '0.00'), (-0.001, '8.2f', '    0.00'), (-0.004999, '.2f', '0.00'),
    (-0.005001, '.2f', '-0.01'), (-1e-20, '.10g', '-1e-20'), (-0.0, '>16.10g', ' ' * 15 + '0'),
    (0.0, '.3f', '0.000'), (-12.5, '.1f', '-12.5'), (math.nan, '.2f', 'nan'),
    (-math.inf, '.2f', '-inf'),
])
def test_number_never_writes_a_negative_zero(value: float, spec: str, text: str) -> None:
    assert number(value, spec) == text


def test_no_negative_zero_changes_no_value() -> None:
    data = {'a': [-0.0, 0.0, -1e-300, (-0.0, 2.5)], 'b': {'c': -0.0}, 'd': 'x', 'e': True}
    result = no_negative_zero(data)
    assert result == data
    assert math.copysign(1.0, result['a'][0]) == 1.0
    assert math.copysign(1.0, result['b']['c']) == 1.0
    assert result['a'][2] == -1e-300 and result['e'] is True


def test_relative_time() -> None:
    assert relative_time(12.35) == 't=+12.350 s'
    assert relative_time(0.0) == 't=+0.000 s'
    assert relative_time(-0.0001) == 't=+0.000 s'
    assert relative_time(-1.5) == 't=-1.500 s'
    # A time from another clock (a stamp of 0 against the epoch) stays short.
    assert relative_time(-1797493413.497) == 't=-1.7975e+09 s'
    assert max(len(relative_time(t)) for t in (1e300, -1e300, 9999999.9995)) <= 17


@pytest.mark.parametrize('value, width, decimals, text', [
    (12.345, 8, 2, '   12.35'), (-0.0001, 8, 2, '    0.00'), (1e300, 8, 2, '1.0e+300'),
    (-1.5e300, 8, 2, ' -2e+300'), (-123456789.0, 8, 2, '-1.2e+08'), (math.inf, 6, 3, '   inf'),
])
def test_fixed_keeps_its_column_for_any_number(value: float, width: int, decimals: int,
                                               text: str) -> None:
    assert fixed(value, width, decimals) == text


def test_fit_wraps_every_line_to_100_columns() -> None:
    text = ' '.join(f'word{k}' for k in range(200)) + ' ' + 'x' * 250 + '\nshort'
    lines = fit(text, indent=12)
    assert all(len(line) <= 100 for line in lines)
    assert lines[-1] == 'short'
    assert all(line.startswith(' ' * 12) for line in lines[1:-1])
    assert ''.join(line.strip() for line in lines[:-1]).replace(' ', '') == text.split('\n')[
        0].replace(' ', '')


@pytest.mark.parametrize('text, expected', [
    # After a ';' or ',' when that is enough, never inside a phrase or a parenthesis.
    ('            near gimbal lock 5, at gimbal lock 1, axis-angle near 0 1, raw CDR messages '
     '100, security off (ROS_SECURITY_ENABLE is not true): unsecured',
     ['            near gimbal lock 5, at gimbal lock 1, axis-angle near 0 1, raw CDR '
      'messages 100,', '            security off (ROS_SECURITY_ENABLE is not true): unsecured']),
    ('t=+5.651 s  ERROR  input rejected (non_finite): expected a quaternion of 4 finite '
     'numbers (x, y, z, w), got (0.0, 0.0, 1.0, nan) [odom]',
     ['t=+5.651 s  ERROR  input rejected (non_finite):',
      '                   expected a quaternion of 4 finite numbers (x, y, z, w),',
      '                   got (0.0, 0.0, 1.0, nan) [odom]']),
    ('t=+2.354 s  WARN   gimbal lock of xyz: third angle set to 0, first angle carries the '
     'combined rotation [odom]',
     ['t=+2.354 s  WARN   gimbal lock of xyz: third angle set to 0,',
      '                   first angle carries the combined rotation [odom]']),
])
def test_fit_breaks_between_phrases(text: str, expected: List[str]) -> None:
    assert fit(text, indent=len(expected[-1]) - len(expected[-1].lstrip())) == expected


@settings(max_examples=300, deadline=None)
@given(st.lists(st.one_of(
    st.sampled_from(['; ', ', ', ': ', ' ', '  ', ' (', ') ', '[', ']']),
    st.text(alphabet=string.ascii_letters + string.digits + '.+-_/', min_size=1,
            max_size=130)), max_size=40), st.integers(0, 60))
def test_fit_keeps_every_word_in_100_columns(parts: List[str], indent: int) -> None:
    text = ''.join(parts)
    lines = fit(text, indent=indent)
    assert all(len(line) <= 100 for line in lines), lines
    assert ''.join(''.join(lines).split()) == ''.join(text.split())
    if len(text.rstrip()) <= 100:
        assert lines == [text.rstrip()]


def test_live_line_relative_time_degrees_and_width() -> None:
    h = header(1797350919.132)
    euler = vector(h, 0.1, -1e-5, -math.pi)
    aa = vector(h, 0.0, -1e-9, math.pi)
    lines = format_live_line(euler, aa, 'xyz', 'rad', 'WARN', 12.35)
    assert len(lines) == 1
    line = lines[0]
    assert line.startswith('t=+12.350 s  euler xyz ')
    assert '5.73' in line and '-180.00' in line and 'angle 180.00' in line
    assert 'rad' not in line
    check_lines(lines)
    # Degrees in, degrees out; an axis-angle of another message is left out.
    lines = format_live_line(vector(h, -179.999, -0.0, 89.9999), vector(h, 0, 0, 0), 'ZYX',
                             'deg', 'ERROR', 0.0)
    assert 'axis undefined' in lines[0] and '-180.00' in lines[0]
    check_lines(lines)
    assert 'angle' not in format_live_line(euler, vector(header(1.0), 1, 0, 0), 'xyz', 'rad',
                                           'OK', 0.0)[0]


@pytest.mark.parametrize('label', ['', 'front~_imu'])
def test_live_line_shows_sigma_and_rates_of_the_same_message_below(label: str) -> None:
    h = header(5.0)
    euler, aa = vector(h, 0.0, 0.5235987756, 0.0), vector(h, 0.0, 0.5235987756, 0.0)
    stddev, rate = vector(h, 0.01, 0.01, 0.02), vector(h, 0.057735, 0.0, 0.11547)
    lines = format_live_line(euler, aa, 'xyz', 'rad', 'OK', 1.0, label, stddev, rate)
    alone = format_live_line(euler, aa, 'xyz', 'rad', 'OK', 1.0, label)
    assert len(lines) == 2 and lines[0] == alone[0]
    assert 'sigma' in lines[1] and '0.57' in lines[1] and '1.15' in lines[1]
    assert 'rate' in lines[1] and '3.31' in lines[1] and '6.62 deg/s' in lines[1]
    check_lines(lines)
    # Of another message, or not published: left out.
    other = vector(header(6.0), 1.0, 1.0, 1.0)
    assert len(format_live_line(euler, aa, 'xyz', 'rad', 'OK', 1.0, label, other,
                                None)) == 1
    extreme = vector(h, 1e300, -math.inf, 5e-324)
    check_lines(format_live_line(euler, aa, 'x' * 150, 'rad', 'OK', -1e300, label, extreme,
                                 extreme))


@pytest.mark.parametrize('seconds', [0.0, -1797493413.497, 1e300, -1e300])
@pytest.mark.parametrize('value', [1e300, -1e300, -1.7976931348623157e308, 5e-324, math.inf])
def test_live_line_fits_for_extreme_numbers(seconds: float, value: float) -> None:
    h = header(0.0, frame_id='f' * 300)
    lines = format_live_line(vector(h, value, -value, 0.0), vector(h, value, value, -value),
                             'x' * 150, 'rad', 'WARN', seconds)
    check_lines(lines)
    assert 'nan' not in ' '.join(lines)


def test_singularity_line_width_and_hidden_count() -> None:
    lines = format_singularity(status('WARN', GIMBAL + '; ' + NEAR.format(0.0) * 3), 10.5,
                               hidden=7)
    check_lines(lines)
    assert lines[0].startswith('t=+10.500 s  WARN   gimbal lock of xyz')
    assert '(+7 earlier of this kind not shown)' in joined(lines)
    long = status('ERROR', 'x' * 400, values=())
    long.hardware_id = 'frame/' * 100
    check_lines(format_singularity(long, -1797493413.497, hidden=10 ** 30))


def test_diagnostics_summary_fits_and_leaves_out_zero_counts() -> None:
    long = conversion_status(**{f'new count {k}': str(k + 1) for k in range(30)})
    lines = format_diagnostics(long, 10.0)
    check_lines(lines)
    assert len(lines) >= 4
    text = '\n'.join(lines)
    assert lines[0].startswith('t=+10.000 s  /rot_convert: conversion  ERROR')
    assert 'received 20, converted 19, rejected 1, input rate 20.001 Hz' in text
    assert 'near gimbal lock 5' in text and 'new count 29 30' in text
    assert 'normalised' not in text and 'zero_norm' not in text
    # The settings, one line each; security among them, not among the counts.
    assert lines[-5:] == [
        '             converter: input quaternion on /input (1 publishers)',
        '             converter: outputs quaternion,euler,axis_angle',
        '             converter: publishes euler xyz (extrinsic) in rad, quaternion sign '
        'keep, unwrap False',
        f'             converter: frames {FRAMES}',
        '             converter: DDS security off (ROS_SECURITY_ENABLE is not true): '
        'unsecured']
    # Settings only when asked for (monitor asks when they change).
    assert 'converter:' not in '\n'.join(format_diagnostics(long, 0.0, settings=False))


def test_diagnostics_summary_fits_for_any_names() -> None:
    huge = conversion_status(
        name='/' + 'n' * 300 + ': conversion', **{'input topic': '/' + 't' * 300,
                                                  'security': 'enforce: ' + 'p/' * 200})
    check_lines(format_diagnostics(huge, 1e300))
    check_lines([missing_line('/' + 'c' * 300, 3.0, ['/' + 'o' * 200])])


def test_missing_line_names_the_converters_that_fit() -> None:
    assert missing_line('/rot_convert', 3.0, []) == (
        'monitor: no /rot_convert for 3 s; no converter status on /diagnostics')
    assert missing_line('/rot_convert', 3.0, ['/robot1/imu_conv']) == (
        'monitor: no /rot_convert for 3 s; converters on /diagnostics: '
        '/robot1/imu_conv')
    many = [f'/r{k}/conv' for k in range(20)]
    line = missing_line('/rot_convert', 3.0, many)
    assert len(line) <= 100 and line.endswith(' more)') and '/r0/conv, /r1/conv' in line
    shown = line.count('/conv')
    assert shown >= 2 and f'(+{20 - shown} more)' in line


def test_message_kinds_tell_conditions_apart_but_not_figures() -> None:
    near_a = message_kind('WARN', NEAR.format(0.493))
    near_b = message_kind('WARN', NEAR.format(0.125))
    at_lock = message_kind('WARN', GIMBAL)
    nan = message_kind('ERROR', NAN)
    zero = message_kind('ERROR', 'input rejected (zero_norm): got (0.0, 0.0, 0.0, 0.0)')
    assert near_a == near_b
    assert len({near_a, at_lock, nan, zero}) == 4
    assert message_kind('WARN', GIMBAL + '; ' + NEAR.format(0.0)) != at_lock


def test_throttle_hides_no_kind_and_counts_what_it_holds() -> None:
    throttle = KindThrottle(0.2)
    offered = {}
    shown = {}
    hidden = {}
    t = 0.0
    # 20 messages a second: near gimbal lock in bursts, at lock once per burst, NaN twice.
    for k in range(200):
        t = k * 0.05
        kinds = ['near'] if k % 40 < 6 else []
        if k % 40 == 3:
            kinds.append('at')
        if k in (50, 51):
            kinds.append('nan')
        for kind in kinds:
            offered[kind] = offered.get(kind, 0) + 1
            passed = throttle.offer(kind, (kind, k), t)
            if passed is not None:
                shown[kind] = shown.get(kind, 0) + 1
                hidden[kind] = hidden.get(kind, 0) + passed[1]
        for (kind, _), n in throttle.due(t):
            shown[kind] = shown.get(kind, 0) + 1
            hidden[kind] = hidden.get(kind, 0) + n
    for (kind, _), n in throttle.due(t + 1.0):
        shown[kind] = shown.get(kind, 0) + 1
        hidden[kind] = hidden.get(kind, 0) + n
    assert set(shown) == {'near', 'at', 'nan'}
    assert throttle.pending() == 0
    for kind, n in offered.items():
        assert shown[kind] + hidden[kind] == n, kind
    assert shown['at'] == offered['at'] and shown['nan'] == offered['nan'] == 2
    assert hidden['near'] > 0


def test_status_names_full_and_bare() -> None:
    assert status_names('/rot_convert') == ('/rot_convert: conversion', 'rot_convert: conversion')
    assert status_names('robot1/imu_conv/') == (
        '/robot1/imu_conv: conversion', 'imu_conv: conversion')


@settings(max_examples=200, deadline=None)
@given(st.lists(st.from_regex(r'[A-Za-z][A-Za-z0-9_]{0,40}', fullmatch=True), unique=True,
                min_size=1, max_size=12))
def test_input_labels_are_short_and_tell_inputs_apart(names: List[str]) -> None:
    labels: List[str] = []
    for name in names:
        labels.append(input_label(name, labels))
    assert len(set(labels)) == len(labels), labels
    for name, label in zip(names, labels):
        assert len(label) <= LABEL_WIDTH
        if len(name) <= LABEL_WIDTH:
            assert label == name
        else:
            assert '~' in label and label[:3] == name[:3]


def test_input_label_keeps_head_and_tail() -> None:
    assert input_label('odom') == 'odom'
    assert input_label('front_imu') == 'front_imu'
    assert input_label('front_left_imu') == 'front~_imu'
    assert input_label('front_left_imu', ['front~_imu']) == 'front_le~2'


@pytest.mark.parametrize('seconds', [0.0, 12.35, 1234.567, 99999.999])
@pytest.mark.parametrize('level', ['OK', 'ERROR'])
def test_labelled_live_line_stays_one_line(seconds: float, level: str) -> None:
    h = header(3.0)
    euler = vector(h, -math.pi, -math.pi / 2, -2.9)
    aa = vector(h, -0.3, -2.0, -1.0)
    label = input_label('front_left_imu')
    lines = format_live_line(euler, aa, 'xyz', 'rad', level, seconds, label)
    assert len(lines) == 1 and len(lines[0]) <= 100, lines
    assert lines[0].startswith(
        f'{relative_time(seconds)}  front~_imu: xyz -180.00  -90.00 -166.16 ')
    assert lines[0].endswith(f'  {level}') and 'angle' in lines[0] and 'axis -0.13' in lines[0]
    # The line of a converter without inputs is as it was.
    assert format_live_line(euler, aa, 'xyz', 'rad', level, seconds)[0].startswith(
        f'{relative_time(seconds)}  euler xyz  -180.00   -90.00 ')


@pytest.mark.parametrize('value', [1e300, -math.inf, 5e-324])
def test_labelled_lines_fit_for_any_name_and_number(value: float) -> None:
    label = input_label('n' * 300)
    h = header(0.0, frame_id='f' * 300)
    check_lines(format_live_line(vector(h, value, -value, 0.0), vector(h, value, 0.0, -value),
                                 'x' * 150, 'deg', 'WARN', -1797493413.497, label))
    lines = format_singularity(status('WARN', GIMBAL + '; ' + NEAR.format(0.0) * 3), 1e300,
                               hidden=10 ** 30, label=label)
    check_lines(lines)
    assert lines[0].startswith(f't=+1.0000e+300 s  {label}: WARN   gimbal lock of xyz')


def test_run_demo_formats_child_output() -> None:
    long = '[INFO] [demo_source]: ' + 'publishing a tumbling body ' * 10
    lines = run_demo.format_output(long + '\n', 3.25)
    check_lines(lines)
    assert lines[0].startswith('t=+3.250 s  INFO   demo_source: publishing')
    assert len(lines) > 1 and lines[1].startswith(' ' * 19)
    # The converter's log of a rejection is printed by monitor, from ~/singularity.
    assert run_demo.format_output(f'[ERROR] [rot_convert]: {NAN}\n', 1.0) == []
    assert run_demo.format_output('[ERROR] [other]: input rejected\n', 1.0) != []
    # Its security is printed by monitor with its other settings.
    security = 'DDS security off (ROS_SECURITY_ENABLE is not true): unsecured'
    assert run_demo.format_output(f'[INFO] [rot_convert]: {security}\n', 1.0) == []
    assert run_demo.format_output(f'[WARN] [rot_convert]: {security}\n', 1.0) != []
    assert run_demo.format_output('t=+1.000 s  euler xyz\n', 9.0) == ['t=+1.000 s  euler xyz']


def test_run_demo_commands_pass_the_start_to_monitor() -> None:
    cmds = run_demo.commands(Path('/x'), 'imu', 20.0, 97, 1797350906.782)
    assert [Path(cmd[0]).name for cmd in cmds] == ['converter', 'monitor', 'demo_source']
    assert cmds[1][-1] == 'time_origin:=1797350906.782'
    assert 'input_type:=imu' in cmds[0] and 'input_type:=imu' in cmds[2]


# --- the node in-process ---------------------------------------------------------------------

def test_monitor_in_process(ros_context: Any, ros_executor: Any) -> None:
    out = io.StringIO()
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=[
        Parameter('lines_per_second', value=1.0)])
    ros_executor.add_node(monitor)
    harness = Harness(ros_executor, ros_context)
    euler = harness.publisher(Vector3Stamped, '/rot_convert/euler')
    axis_angle = harness.publisher(Vector3Stamped, '/rot_convert/axis_angle')
    singularity = harness.publisher(DiagnosticArray, '/rot_convert/singularity')
    diagnostics = harness.publisher(DiagnosticArray, '/diagnostics')
    harness.wait_matched()

    def lines() -> List[str]:
        return out.getvalue().splitlines()

    # A burst at gimbal lock: near, at, near, near; then one NaN. Stamped near 0, as
    # `ros2 topic pub` stamps: the times printed are when monitor received them.
    reports = [('WARN', NEAR.format(0.493)), ('WARN', GIMBAL), ('WARN', NEAR.format(0.2)),
               ('WARN', NEAR.format(0.493)), ('ERROR', NAN)]
    for k, (level, message) in enumerate(reports):
        h = header(0.05 * k)
        singularity.publish(DiagnosticArray(header=h, status=[status(level, message)]))
        if level != 'ERROR':
            euler.publish(vector(h, 0.5, math.pi / 2, -1e-9))
            axis_angle.publish(vector(h, 0.0, 1e-3, 0.0))
        harness.spin_until(lambda: False, 0.01)
    diagnostics.publish(DiagnosticArray(header=header(2 ** 31 - 1), status=[
        conversion_status(), conversion_status('/other: conversion')]))
    assert harness.spin_until(lambda: any('conversion' in line for line in lines())
                              and any('earlier of this kind' in line for line in lines()), 5.0)
    # The bare name of older converters; the same settings are not printed again.
    diagnostics.publish(DiagnosticArray(header=header(0.0), status=[
        conversion_status('rot_convert: conversion')]))
    assert harness.spin_until(
        lambda: any(re.match(r't=\S+ s  rot_convert: conversion', line) for line in lines()),
        5.0)
    # A status that differs only in its time is not printed again.
    diagnostics.publish(DiagnosticArray(header=header(0.0), status=[
        conversion_status('rot_convert: conversion')]))
    harness.spin_until(lambda: False, 0.5)
    text = lines()
    check_lines(text)
    assert any('angles in degrees' in line for line in text[:2])
    times = [float(m.group(1)) for m in (re.match(r't=([-+]\d+\.\d{3}) s  ', line)
                                         for line in text) if m]
    assert times and all(0.0 <= t < 60.0 for t in times), text
    # In time order: the time is when a line is shown, the live line's too.
    assert times == sorted(times), text
    events = [line for line in text if re.match(r't=\S+ s  (WARN|ERROR) ', line)]
    assert sum('gimbal lock of xyz: third angle' in line for line in events) == 1
    assert sum('input rejected (non_finite)' in line for line in events) == 1
    near = [line for line in events if 'near gimbal lock of xyz' in line]
    assert len(near) == 2 and '(+1 earlier of this kind not shown)' in joined(text)
    live = [line for line in text if re.match(r't=\S+ s  euler xyz ', line)]
    assert live and '90.00' in live[-1] and 'axis  0.000  1.000  0.000' in live[-1]
    assert sum('/rot_convert: conversion' in line for line in text) == 1
    assert sum(bool(re.match(r't=\S+ s  rot_convert: conversion', line)) for line in text) == 1
    assert not any('/other' in line for line in text)
    assert sum('converter: input quaternion' in line for line in text) == 1, 'settings once'
    assert sum('DDS security off' in line for line in text) == 1, 'security once'
    assert not any(line.startswith('monitor: no ') for line in text)


def monitor_of_diagnostics(ros_context: Any, ros_executor: Any, *overrides: Parameter,
                           **kwargs: Any) -> Tuple[io.StringIO, Harness, Any]:
    """Start a Monitor with these parameters; return its output, a harness, /diagnostics."""
    out = io.StringIO()
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=list(overrides),
                      **kwargs)
    ros_executor.add_node(monitor)
    harness = Harness(ros_executor, ros_context)
    diagnostics = harness.publisher(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    return out, harness, diagnostics


def send_statuses(out: Any, harness: Any, diagnostics: Any, statuses: List[Any]) -> None:
    """Publish each conversion status in turn; wait until monitor has printed it."""
    for status in statuses:
        count = out.getvalue().count('/rot_convert: conversion')
        diagnostics.publish(DiagnosticArray(status=[status]))
        assert harness.spin_until(
            lambda: out.getvalue().count('/rot_convert: conversion') > count, 5.0)


def test_monitor_changed_settings_only(ros_context: Any, ros_executor: Any) -> None:
    out, harness, diagnostics = monitor_of_diagnostics(ros_context, ros_executor)
    send_statuses(out, harness, diagnostics, [
        conversion_status(), conversion_status(**{'input publishers': '2'}),
        conversion_status(**{'input publishers': '2', 'received': '40'})])
    text = out.getvalue().splitlines()
    check_lines(text)
    settings = [line.strip() for line in text if line.strip().startswith('converter: ')]
    assert settings == [
        'converter: input quaternion on /input (1 publishers)',
        'converter: outputs quaternion,euler,axis_angle',
        'converter: publishes euler xyz (extrinsic) in rad, quaternion sign keep, unwrap False',
        f'converter: frames {FRAMES}',
        'converter: DDS security off (ROS_SECURITY_ENABLE is not true): unsecured',
        'converter: input quaternion on /input (2 publishers)']
    assert sum('received 40' in line for line in text) == 1


def test_monitor_shows_the_lifecycle_state_when_it_changes(ros_context: Any,
                                                           ros_executor: Any) -> None:
    out, harness, diagnostics = monitor_of_diagnostics(ros_context, ros_executor)
    states = ['unconfigured', 'inactive', 'inactive', 'active', 'inactive']
    send_statuses(out, harness, diagnostics, [
        conversion_status(**{'lifecycle state': state, 'received': str(k)})
        for k, state in enumerate(states)])
    text = out.getvalue().splitlines()
    check_lines(text)
    shown = [line.strip() for line in text if 'lifecycle state' in line]
    assert shown == [f'converter: lifecycle state {state}'
                     for state in ('unconfigured', 'inactive', 'active', 'inactive')], text
    assert settings_lines({'lifecycle state': 'active'}) == [
        'converter: lifecycle state active']


def test_monitor_says_when_its_converter_is_missing(
        ros_context: Any, ros_executor: Any) -> None:
    out, harness, diagnostics = monitor_of_diagnostics(ros_context, ros_executor)
    started = time.monotonic()

    def said(prefix: str) -> List[str]:
        return [line for line in out.getvalue().splitlines() if line.startswith(prefix)]

    others = [conversion_status('/robot1/imu_conv: conversion'),
              conversion_status('/robot2/imu_conv: conversion'),
              status('OK', 'ok', name='/robot1/imu_conv: node')]
    assert harness.repeat_until(
        lambda: diagnostics.publish(DiagnosticArray(status=others)),
        lambda: bool(said('monitor: no /rot_convert')), period=0.5, timeout=15.0), (
        out.getvalue())
    assert time.monotonic() - started >= MISSING_AFTER - 0.1
    assert said('monitor: no /rot_convert') == [
        'monitor: no /rot_convert for 3 s; converters on /diagnostics: '
        '/robot1/imu_conv, /robot2/imu_conv']
    # Once a topic of the converter has a publisher, monitor says it found it.
    harness.publisher(Vector3Stamped, '/rot_convert/euler')
    assert harness.spin_until(lambda: bool(said('monitor: found /rot_convert')), 10.0)
    check_lines(out.getvalue().splitlines())


def test_help_lists_every_parameter(ros_context: Any) -> None:
    node = Monitor(out=io.StringIO(), context=ros_context)
    try:
        names = {name for name in node.get_parameters_by_prefix('')
                 if name not in ('use_sim_time', 'start_type_description_service')}
    finally:
        node.destroy_node()
    text = usage()
    listed = set(re.findall(r'^  (\w+) \(', text, re.MULTILINE))
    assert listed == names == {'converter', 'input', 'lines_per_second', 'time_origin'}
    check_lines(text.splitlines())
    # How to watch any converter, every input of it or one; '*' is not needed for that.
    words = ' '.join(text.split())
    assert 'Watch any converter by its node name: -p converter:=/NAMESPACE/NAME.' in words
    assert 'Without input, monitor follows every input of it' in words
    assert '-p input:=N follows input N only' in words
    assert 'monitor --ros-args -p converter:=/robot1/imu_conv -p input:=front_imu' in text
    assert "'*'" not in text


# --- make run: run_demo with the installed executables ---------------------------------------

#: The page that shows what ``make run`` prints.
MONITOR_PAGE = ROOT / 'docs' / 'monitor.md'


def docs_sample() -> List[str]:
    """Return the lines of docs/monitor.md's sample of what ``make run`` shows."""
    page = MONITOR_PAGE.read_text()
    section = page[page.index('## What `make run` shows'):]
    return re.search(r'```text\n(.*?)```', section, re.S).group(1).splitlines()


#: A number as the demo prints it, with its sign: masked when comparing lines.
NUMBER = re.compile(r'[-+]?\d+(\.\d+)?(e[-+]?\d+)?')


def entries(lines: List[str]) -> List[List[str]]:
    """Group lines into entries: a line that starts in column 0 and its continuations."""
    grouped: List[List[str]] = []
    for line in lines:
        if line.startswith(' ') and grouped:
            grouped[-1].append(line)
        else:
            grouped.append([line])
    return grouped


def shapes(lines: List[str]) -> List[tuple]:
    """
    Return the shape of each entry: its lines with numbers masked and spaces collapsed.

    What depends on the run is left out: the level and message of a conversion status, its
    counts other than the first line, and a setting shown again because one of its numbers
    changed (the publishers of the input, as the source is discovered). A setting shown again
    unchanged is kept.
    """
    result = []
    seen: dict = {}     # the last text of each setting, by its first two words
    for entry in entries(lines):
        masked = [' '.join(NUMBER.sub('#', line).split()) for line in entry]
        masked = [re.sub(r'input rate (# Hz|unknown)', 'input rate #', line) for line in masked]
        head = re.match(r't=# s \S+: conversion', masked[0])
        if head:
            kept = [head.group(0)] + [line for line in masked[1:] if line.startswith('received')]
            for raw, line in zip(entry[1:], masked[1:]):
                if not line.startswith('converter:'):
                    continue
                kind = ' '.join(line.split()[:2])
                last = seen.get(kind)
                seen[kind] = raw
                if last is None or last.strip() == raw.strip() or ' '.join(
                        NUMBER.sub('#', last).split()) != line:
                    kept.append(line)
            masked = kept
        result.append(tuple(masked))
    return result


def source(shape: tuple) -> str:
    """
    Return what printed an entry: a node's log, run_demo, monitor's live line or its others.

    monitor prints the live line on a timer and the reports as they come, so the two
    interleave by the machine's timing too.
    """
    log = re.match(r't=# s [A-Z]+ ([\w/.-]+): ', shape[0])
    if log:
        return log.group(1)
    if shape[0].startswith('run_demo:'):
        return 'run_demo'
    return 'live' if shape[0].startswith('t=# s euler ') else 'monitor'


def count_keys(lines: List[str]) -> List[str]:
    """
    Return the name of every count a conversion status of ``lines`` shows, in order.

    The counts are the lines from ``received`` to the first ``converter:`` setting; each
    count is its words without its number (``near gimbal lock 5``: ``near gimbal lock``;
    ``input rate 2.667 Hz`` and ``input rate unknown``: ``input rate``).
    """
    keys: List[str] = []
    for entry in entries(lines):
        if not re.match(r't=\S+ s  \S+: (\w+ )?conversion ', entry[0]):
            continue
        body = [line.strip() for line in entry[1:]]
        first = next((k for k, line in enumerate(body) if line.startswith('received ')), None)
        if first is None:
            continue
        counts = []
        for line in body[first:]:
            if line.startswith('converter:'):
                break
            counts.append(line)
        for part in ', '.join(counts).split(','):
            key = re.sub(r'\s+[-+]?\d+(\.\d+)?( Hz)?$', '', ' '.join(part.split()))
            key = re.sub(r'^input rate unknown$', 'input rate', key)
            if key and key not in keys:
                keys.append(key)
    return keys


def first_unmatched(sample: List[str], output: List[str]) -> Any:
    """
    Return the first entry of ``sample`` not found in ``output``, in order; else None.

    The order is that of each :func:`source`'s entries: how the lines of two sources
    interleave depends on the machine's load, and so does the number of live lines between
    two reports. Which counts a status shows depends on the
    run too, so the counts are compared by name: a count the sample shows that no status of
    ``output`` has is returned as ``('count', name)``.
    """
    printed = count_keys(output)
    for key in count_keys(sample):
        if key not in printed:
            return ('count', key)
    found: dict = {}
    for shape in shapes(output):
        found.setdefault(source(shape), []).append(shape)
    remaining = {name: iter(shapes) for name, shapes in found.items()}
    last: dict = {}
    for entry in shapes(sample):
        # How many live lines or statuses of one form come in a row depends on the timing:
        # a repeat of the entry before it, of the same source, asks for nothing more.
        if last.get(source(entry)) == entry:
            continue
        last[source(entry)] = entry
        if not any(entry == candidate for candidate in remaining.get(source(entry), ())):
            return entry
    return None


def test_monitor_page_sample_comparison_fails_on_drift() -> None:
    sample = docs_sample()
    assert len(entries(sample)) > 10
    assert first_unmatched(sample, sample) is None

    def changed(old: str, new: List[str]) -> List[str]:
        index = next(k for k, line in enumerate(sample) if old in line)
        return sample[:index] + new + sample[index + 1:]

    security = next(line for line in sample if 'converter: DDS security' in line)
    counts = next(line for line in sample if line.strip().startswith('axis-angle near 0'))
    status = next(k for k, line in enumerate(sample) if line.strip().startswith('received 0'))
    drifted = {
        'a count the code does not print': changed(counts, [
            counts, '            raw CDR messages 17']),
        'a count word changed': changed(counts, ['            axis angle near 0 1']),
        'a setting written otherwise': changed('converter: outputs ', [
            '            converter: outputs euler']),
        'a line wrapped elsewhere': changed('  WARN   gimbal lock of xyz: third angle', [
            't=+6.354 s  WARN   gimbal lock of xyz: third angle set to 0, first angle carries',
            '                   the combined rotation [odom]']),
        'the security shown again': changed(counts, [counts, security]),
        'a live line of another form': changed('  euler xyz ', [
            't=+5.110 s  euler xyz    11.86    23.29  -165.00  OK']),
    }
    for name, lines in drifted.items():
        assert first_unmatched(lines, sample) is not None, name
    # The first status may say the rate is unknown, or give it.
    for rate in ('input rate unknown', 'input rate 0.000 Hz'):
        lines = list(sample)
        lines[status] = re.sub(r'input rate (unknown|\S+ Hz)', rate, lines[status])
        assert first_unmatched(lines, sample) is None, rate
        assert first_unmatched(sample, lines) is None, rate
    # The entries in another order do not match.
    grouped = entries(sample)
    swapped = [line for entry in grouped[:3] + grouped[3:5][::-1] + grouped[5:]
               for line in entry]
    assert first_unmatched(swapped, sample) is not None


def test_run_demo_output(ros_domain: int, tmp_path: Path) -> None:
    for name in ('converter', 'demo_source', 'monitor'):
        if not executable(name).exists():
            pytest.fail(f'{executable(name)} not found: run `make build` first')
    # What `make run` runs.
    process = RosProcess(
        [sys.executable, '-m', 'rot_convert.demo.run', '--install-base', str(INSTALL_BASE)],
        ros_env(ros_domain), tmp_path / 'run_demo.log')

    def two_passes() -> bool:
        # Two passes through gimbal lock, a rejection, and two statuses after them.
        text = process.output()
        parts = text.split('WARN   gimbal lock of xyz')
        return (len(parts) > 2 and parts[-1].count(': conversion  ') >= 2
                and 'input rejected' in text) or process.popen.poll() is not None

    try:
        # The first pass through gimbal lock is about 2.3 s after the first sample, the
        # second 3 s later; the first rejection is the 97th sample.
        assert wait_for(two_passes, 90.0), process.output()
        assert process.popen.poll() is None, process.output()
        process.send_signal(signal.SIGINT)
        assert process.wait(15.0) == 0, process.output()
        text = process.output().splitlines()
    finally:
        process.kill()
    assert text[-1] == 'run_demo: stopped'
    check_lines(text)
    matches = [re.match(r't=([-+]\d+\.\d{3}) s  ', line) for line in text]
    times = [float(m.group(1)) for m in matches if m]
    assert times and all(-1.0 < t < 120.0 for t in times), times
    assert not any(re.search(r'\d{10}\.\d', line) for line in text), 'epoch time printed'
    logs = [joined(entry) for entry in entries(text) if re.match(r't=\S+ s  INFO ', entry[0])]
    assert any(re.search(r' INFO +rot_convert: converting quaternion', line) for line in logs)
    live = [line for line in text if re.match(r't=\S+ s  euler xyz ', line)]
    assert live and not any('rad' in line for line in live)
    assert any('WARN   near gimbal lock of xyz' in line for line in text)
    # Each rejection once: from monitor (its message stamp), never again from the log.
    rejections = [joined(entry) for entry in entries(text) if 'input rejected' in joined(entry)]
    assert rejections and all(re.match(r't=\S+ s  ERROR  input rejected', line)
                              for line in rejections), rejections
    stamps = [line.split()[0] for line in rejections]
    assert len(stamps) == len(set(stamps)), rejections
    # Settings and security once each but for what changed; the status block never repeats
    # an identical body.
    assert sum('DDS security' in line for line in text) == 1, text
    assert sum('converter: outputs' in line for line in text) == 1, text
    assert sum('converter: input quaternion on /input' in line for line in text) <= 2, text
    # docs/monitor.md shows what it prints: the same entries in the same order (of each
    # process), numbers masked, and the counts by name.
    missing = first_unmatched(docs_sample(), text)
    assert missing is None, ('docs/monitor.md sample entry not printed:', missing,
                             '\n'.join(text))


def test_make_run_is_run_demo() -> None:
    result = subprocess.run(['make', '-n', 'run'], cwd=ROOT, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert '-m rot_convert.demo.run' in result.stdout


def test_docs_monitor_line_beside_a_renamed_converter(
        ros_processes: Any, ros_context: Any, ros_executor: Any) -> None:
    page = MONITOR_PAGE.read_text()
    line = re.search(r'^(install/rot_convert/lib/rot_convert/monitor .+)$', page,
                     re.MULTILINE).group(1)
    args = line.split()[1:]
    assert args == ['--ros-args', '-p', 'converter:=/robot1/imu_conv']
    ros_processes.start('converter', '--ros-args', '--params-file', str(params_file()),
                        '-r', '__ns:=/robot1', '-r', '__node:=imu_conv')
    monitor = ros_processes.start('monitor', *args)
    # One left at the default converter:=/rot_convert, which is not there.
    lost = ros_processes.start('monitor')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    publisher = harness.publisher(QuaternionStamped, '/robot1/input')
    k = [0]

    def publish() -> None:
        k[0] += 1
        msg = QuaternionStamped(header=Header(stamp=harness.node.get_clock().now().to_msg()))
        msg.quaternion.z, msg.quaternion.w = math.sin(0.01 * k[0]), math.cos(0.01 * k[0])
        publisher.publish(msg)

    def shown() -> bool:
        text = monitor.output()
        return (re.search(r'^t=\S+ s  euler xyz ', text, re.MULTILINE) is not None
                and re.search(r'^t=\S+ s  /?(robot1/)?imu_conv: conversion', text,
                              re.MULTILINE) is not None)

    assert harness.repeat_until(publish, shown, period=0.05, timeout=30.0), monitor.output()
    monitor.send_signal(signal.SIGINT)
    assert monitor.wait(10.0) == 0, monitor.output()
    text = monitor.output().splitlines()
    check_lines(text)
    assert text[0].startswith('monitor: /robot1/imu_conv/{euler,axis_angle,singularity}')
    assert not any(line.startswith('monitor: no ') for line in text), text
    assert lost.wait_for_output('/diagnostics: /robot1/imu_conv\n', 30.0), lost.output()
    lost.send_signal(signal.SIGINT)
    assert lost.wait(10.0) == 0, lost.output()
    text = lost.output().splitlines()
    check_lines(text)
    said = [line for line in text if line.startswith('monitor: no ')]
    assert said[-1] == ('monitor: no /rot_convert for 3 s; converters on /diagnostics: '
                        '/robot1/imu_conv'), text
    assert not any(line.startswith('t=') for line in text), text


@pytest.mark.parametrize('follow', ['odom', '*', None])
def test_monitor_follows_one_input_or_every_input(ros_context: Any, ros_executor: Any,
                                                  follow: str) -> None:
    out = io.StringIO()
    # No input (None) is every input, as '*' is.
    given = [] if follow is None else [Parameter('input', value=follow)]
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=[
        Parameter('converter', value='/m'), *given])
    ros_executor.add_node(monitor)
    harness = Harness(ros_executor, ros_context)
    diagnostics = harness.publisher(DiagnosticArray, '/diagnostics')
    euler = harness.publisher(Vector3Stamped, '/m/odom/euler') if follow == 'odom' else None
    harness.wait_matched()
    diagnostics.publish(DiagnosticArray(status=[
        conversion_status('/m: front_imu conversion'), conversion_status('/m: odom conversion'),
        conversion_status('/other: odom conversion')]))
    assert harness.spin_until(lambda: '/m: odom conversion' in out.getvalue(), 5.0)
    if follow != 'odom':
        assert harness.spin_until(lambda: '/m: front_imu conversion' in out.getvalue(), 5.0)
        # Each input is followed from its status; of another converter, none.
        found = [line for line in out.getvalue().splitlines()
                 if line.startswith('monitor: found input')]
        assert found == [f'monitor: found input {name}: /m/{name}/{{euler,axis_angle,singularity}}'
                         for name in ('front_imu', 'odom')], found
    else:
        assert '/m/odom/{euler,axis_angle,singularity}' in joined(out.getvalue().splitlines())
        euler.publish(Vector3Stamped())
        assert harness.spin_until(lambda: 'euler xyz' in out.getvalue(), 5.0), out.getvalue()
        assert '/m: front_imu conversion' not in out.getvalue()
    assert '/other: odom conversion' not in out.getvalue()
    check_lines(out.getvalue().splitlines())


def labelled(text: str, label: str, what: str) -> List[str]:
    """Return the entries of ``text``, joined, that start with the time, ``label: what``."""
    return [joined(entry) for entry in entries(text.splitlines())
            if re.match(rf't=\S+ s  {re.escape(label)}: {what}', entry[0])]


def test_monitor_every_input_found_labelled_and_throttled_apart(
        ros_context: Any, ros_executor: Any) -> None:
    out = io.StringIO()
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=[
        Parameter('converter', value='/m'), Parameter('lines_per_second', value=2.0)])
    ros_executor.add_node(monitor)
    harness = Harness(ros_executor, ros_context)
    diagnostics = harness.publisher(DiagnosticArray, '/diagnostics')
    # odom is found in the graph: its topics have publishers before any status of it.
    odom = [harness.publisher(msg_type, f'/m/odom/{topic}') for msg_type, topic in (
        (Vector3Stamped, 'euler'), (Vector3Stamped, 'axis_angle'),
        (DiagnosticArray, 'singularity'))]
    harness.wait_matched()
    text = out.getvalue().splitlines()
    assert text[:4] == [
        'monitor: /m/{euler,axis_angle,singularity} and /diagnostics; Ctrl-C to stop',
        'monitor: t = time shown, s since start; angles in degrees; '
        'at most 2 lines a second per kind',
        'monitor: /m has inputs: lines of input N start N:; at most 2 lines a second per '
        'input and kind',
        'monitor: found input odom: /m/odom/{euler,axis_angle,singularity}'], text
    # front_left_imu is found from its status, before it publishes anything; it appears
    # after monitor started, as a converter's input whose first message comes later.
    diagnostics.publish(DiagnosticArray(status=[conversion_status(
        '/m: front_left_imu conversion', **{'euler sequence': 'ZYX', 'angle unit': 'deg'})]))
    following = ('monitor: found input front_left_imu as front~_imu: '
                 '/m/front_left_imu/{euler,axis_angle,singularity}')
    assert harness.spin_until(lambda: following in out.getvalue(), 5.0), out.getvalue()
    front = [harness.publisher(msg_type, f'/m/front_left_imu/{topic}') for msg_type, topic in (
        (Vector3Stamped, 'euler'), (Vector3Stamped, 'axis_angle'),
        (DiagnosticArray, 'singularity'))]
    harness.wait_matched()

    # odom floods near gimbal lock, front_left_imu reports it once in the middle: a report
    # of the same kind, which odom's reports must not hold back or replace.
    started = time.monotonic()
    for k in range(200):
        h = header(0.001 * k)
        odom[2].publish(DiagnosticArray(header=h, status=[status('WARN', NEAR.format(0.1))]))
        odom[0].publish(vector(h, 0.1, math.pi / 2 - 1e-3, 0.2))
        odom[1].publish(vector(h, 0.0, 1.0, 0.0))
        if k == 100:
            h = header(7.0)
            front[2].publish(DiagnosticArray(header=h, status=[status('WARN', NEAR.format(0.7))]))
            front[0].publish(vector(h, 30.0, 89.3, -10.0))
            front[1].publish(vector(h, 0.0, 0.0, 2.0))
        harness.spin_until(lambda: False, 0.002)
    flooded = time.monotonic() - started

    def shown() -> bool:
        text = out.getvalue()
        return (bool(labelled(text, 'front~_imu', r'WARN   near gimbal lock'))
                and bool(labelled(text, 'front~_imu', 'ZYX '))
                and any('earlier of this kind' in line
                        for line in labelled(text, 'odom', 'WARN   near')))

    assert harness.spin_until(shown, 10.0), out.getvalue()
    text = out.getvalue()
    check_lines(text.splitlines())
    # front_left_imu's report as sent, none of its kind hidden; odom's with its hidden count.
    report = labelled(text, 'front~_imu', 'WARN   near gimbal lock')
    assert len(report) == 1 and 'middle angle 0.700 deg' in joined(report), report
    assert 'earlier of this kind' not in report[0]
    # Its live line in its own sequence and unit, in degrees.
    live = labelled(text, 'front~_imu', 'ZYX ')
    assert len(live) == 1 and re.search(r'ZYX +30\.00 +89\.30 +-10\.00 +angle 114\.59 '
                                        r'axis +0\.00 +0\.00 +1\.00  WARN$', live[0]), live
    odom_live = labelled(text, 'odom', 'xyz ')
    assert odom_live and '89.94' in odom_live[-1]
    # At most one live line of an input per timer tick: 2 a second.
    assert len(odom_live) <= 2 * (time.monotonic() - started) + 2, (flooded, odom_live)
    odom_reports = labelled(text, 'odom', 'WARN   near gimbal lock')
    hidden = sum(int(m.group(1)) for m in re.finditer(
        r'\(\+(\d+) earlier of this kind not shown\)', joined(odom_reports)))
    # Best effort: the flood may lose some on a busy machine, never count one twice.
    assert 1 < len(odom_reports) and len(odom_reports) + hidden <= 200, odom_reports
    times = [float(m.group(1))
             for m in re.finditer(r'^t=([-+]\d+\.\d{3}) s  ', text, re.MULTILINE)]
    assert times == sorted(times), text
    # Nothing unlabelled: no line of a converter without inputs.
    assert not re.search(r'^t=\S+ s  (euler|WARN|ERROR)', text, re.MULTILINE)


def watch_converter(ros_context: Any, ros_executor: Any, input_types: dict,
                    *overrides: Parameter) -> Tuple[io.StringIO, Harness]:
    """
    Start a converter /m with these inputs and a monitor of it without input (every input).

    Return what monitor prints and a harness on the same executor.
    """
    converter = ConverterNode('m', context=ros_context, parameter_overrides=[
        Parameter('inputs', value=list(input_types)),
        *(Parameter(f'{name}.input_type', value=kind) for name, kind in input_types.items()),
        *overrides, Parameter('diagnostics_period', value=0.5)])
    ros_executor.add_node(converter)
    out = io.StringIO()
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=[
        Parameter('converter', value='/m')])
    ros_executor.add_node(monitor)
    return out, Harness(ros_executor, ros_context, timeout=30.0)


def test_monitor_every_input_of_a_converter(ros_context: Any, ros_executor: Any) -> None:
    out, harness = watch_converter(
        ros_context, ros_executor, {'odom': 'quaternion', 'front_left_imu': 'quaternion'},
        Parameter('front_left_imu.euler_sequence', value='ZYX'))
    publishers = {name: harness.publisher(QuaternionStamped, f'/{name}')
                  for name in ('odom', 'front_left_imu')}
    harness.wait_matched()
    k = [0]

    def publish() -> None:
        # odom turns about z; front_left_imu pitches through 90 degrees: gimbal lock of ZYX.
        k[0] += 1
        stamp = harness.node.get_clock().now().to_msg()
        yaw = QuaternionStamped(header=Header(stamp=stamp, frame_id='odom'))
        yaw.quaternion.z, yaw.quaternion.w = math.sin(0.01 * k[0]), math.cos(0.01 * k[0])
        publishers['odom'].publish(yaw)
        pitch = QuaternionStamped(header=Header(stamp=stamp, frame_id='imu'))
        half = math.radians(90.0 + (k[0] % 5 - 2) * 0.5) / 2
        pitch.quaternion.y, pitch.quaternion.w = math.sin(half), math.cos(half)
        publishers['front_left_imu'].publish(pitch)

    def shown() -> bool:
        text = out.getvalue()
        return (bool(labelled(text, 'odom', 'xyz ')) and bool(labelled(text, 'front~_imu', 'ZYX '))
                and bool(labelled(text, 'front~_imu', 'WARN   gimbal lock of ZYX'))
                and '/m: odom conversion' in text and '/m: front_left_imu conversion' in text)

    assert harness.repeat_until(publish, shown, period=0.05), out.getvalue()
    text = out.getvalue()
    check_lines(text.splitlines())
    assert 'monitor: found input odom: /m/odom/{euler,axis_angle,singularity}' in text
    assert ('monitor: found input front_left_imu as front~_imu: '
            '/m/front_left_imu/{euler,axis_angle,singularity}') in text
    # Each input's lines carry its own label: odom never reaches gimbal lock.
    assert not labelled(text, 'odom', '(WARN|ERROR) ')
    assert all(line.count('front~_imu: ') == 1 and 'odom' not in line
               for line in labelled(text, 'front~_imu', ''))
    # One line each, the axis to 2 decimals; the axis-angle left out of a line when the
    # latest one came of another message than the Euler angles.
    live = labelled(text, 'odom', 'xyz ') + labelled(text, 'front~_imu', 'ZYX ')
    axis_angle = r'  angle +\d+\.\d\d axis( +-?\d\.\d\d){3}'
    assert all(re.search(rf'( +-?\d+\.\d\d){{3}}({axis_angle})?  (OK|WARN)$', line)
               for line in live), text
    assert re.search(axis_angle, '\n'.join(live)), text
    # The node's DDS security once, each input's settings each.
    assert sum('converter: DDS security' in line for line in text.splitlines()) == 1, text
    assert sum('converter: outputs' in line for line in text.splitlines()) == 2, text
    # The converter is there: never said to be missing.
    assert not any(line.startswith('monitor: no ') for line in text.splitlines()), text


def test_monitor_shows_reports_only_of_a_pose_array_input(ros_context: Any,
                                                          ros_executor: Any) -> None:
    out, harness = watch_converter(ros_context, ros_executor,
                                   {'odom': 'quaternion', 'objects': 'pose_array'})
    objects = harness.publisher(PoseArray, '/objects')
    harness.wait_matched()

    def publish() -> None:
        msg = PoseArray(header=Header(frame_id='map'))
        for k in range(3):
            pose = Pose()
            # Pose 1 pitches through 90 degrees: gimbal lock of xyz.
            half = math.radians(90.0 if k == 1 else 10.0 * k) / 2
            pose.orientation.y, pose.orientation.w = math.sin(half), math.cos(half)
            msg.poses.append(pose)
        objects.publish(msg)

    note = ('monitor: input objects of /m converts pose_array: shown are its singularity '
            'reports and status, not its arrays /m/objects/{quaternions,euler_array,'
            'axis_angle_array}')

    def shown() -> bool:
        text = out.getvalue()
        return (note in joined(text.splitlines()) and '/m: objects conversion' in text
                and bool(labelled(text, 'objects', 'WARN ')))

    assert harness.repeat_until(publish, shown, period=0.1), out.getvalue()
    text = out.getvalue()
    check_lines(text.splitlines())
    assert joined(text.splitlines()).count(note) == 1, text
    # Never claimed to follow Euler angles that do not exist, never a live line of it.
    assert '/m/objects/{euler' not in text
    assert not labelled(text, 'objects', r'xyz ')
    assert not any(line.startswith('monitor: no ') for line in text.splitlines()), text


@pytest.mark.parametrize('statuses,says', [
    (('/m: front_imu conversion', '/m: odom conversion'),
     'monitor: /m has no input nosuch; its inputs: front_imu, odom (-p input:=NAME follows '
     'one, no input all); waiting for input nosuch'),
    (('/m: conversion',),
     'monitor: /m has no input nosuch: it has a single input, followed without -p input'),
])
def test_monitor_names_the_inputs_that_exist(ros_context: Any, ros_executor: Any,
                                             statuses: tuple, says: str) -> None:
    clock = [0.0]
    out, harness, diagnostics = monitor_of_diagnostics(
        ros_context, ros_executor, Parameter('converter', value='/m'),
        Parameter('input', value='nosuch'), monotonic=lambda: clock[0])
    array = DiagnosticArray(status=[conversion_status(name) for name in statuses])
    assert harness.repeat_until(lambda: diagnostics.publish(array),
                                lambda: says in joined(out.getvalue().splitlines()),
                                period=0.2, timeout=10.0), out.getvalue()
    # Statuses keep coming: said once, and the converter is never said to be missing.
    for _ in range(5):
        clock[0] += 1.0
        diagnostics.publish(array)
        harness.spin_until(lambda: False, 0.3)
    lines = out.getvalue().splitlines()
    check_lines(lines)
    assert joined(lines).count(says) == 1, lines
    assert not any(line.startswith('monitor: no ') for line in lines), lines
    assert not any(re.match(r't=\S+ s  /m: ', line) for line in lines), lines


def test_a_single_pose_array_input_is_said_once(ros_context: Any, ros_executor: Any) -> None:
    out, harness, diagnostics = monitor_of_diagnostics(ros_context, ros_executor)
    array = DiagnosticArray(status=[conversion_status(**{'input type': 'pose_array'})])
    note = ('monitor: /rot_convert converts pose_array: shown are its singularity reports and '
            'status, not its arrays /rot_convert/{quaternions,euler_array,axis_angle_array}')
    assert harness.repeat_until(lambda: diagnostics.publish(array),
                                lambda: note in joined(out.getvalue().splitlines()),
                                period=0.2, timeout=10.0), out.getvalue()
    diagnostics.publish(array)
    harness.spin_until(lambda: False, 0.5)
    assert joined(out.getvalue().splitlines()).count(note) == 1


@pytest.mark.parametrize('base', [
    '/robot_with_a_long_name/namespace_of_the_fleet/converter_node_name/front_left_imu_sensor',
    '/fleet/' + 'r' * 60 + '/conv/' + 'i' * 40,
])
def test_a_long_topic_breaks_between_its_names(base: str) -> None:
    text = f'monitor: found input x: {topic_group(base)}'
    lines = fit(text, indent=9)
    check_lines(lines)
    assert ''.join(''.join(lines).split()) == ''.join(text.split())
    # Each line ends after a / or , (or the : before the topic), never inside a name.
    assert all(line[-1] in '/,:' for line in lines[:-1]), lines
