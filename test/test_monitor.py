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
import subprocess
import sys
from typing import Any, List

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import pytest
from rclpy.parameter import Parameter
from rot_convert import run_demo
from rot_convert.display import fit
from rot_convert.display import no_negative_zero
from rot_convert.display import number
from rot_convert.display import relative_time
from rot_convert.messages import LEVEL_BYTES
from rot_convert.monitor import format_diagnostics
from rot_convert.monitor import format_live_line
from rot_convert.monitor import format_singularity
from rot_convert.monitor import KindThrottle
from rot_convert.monitor import message_kind
from rot_convert.monitor import Monitor
from rot_convert.monitor import status_names
from std_msgs.msg import Header
from support.ros import executable
from support.ros import Harness
from support.ros import INSTALL_BASE
from support.ros import params_file
from support.ros import ros_env
from support.ros import RosProcess
from support.ros import wait_for

ROOT = Path(__file__).resolve().parents[1]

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
        'convention': 'euler xyz (extrinsic) in rad, quaternion sign keep, unwrap False'}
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


def test_fit_wraps_every_line_to_100_columns() -> None:
    text = ' '.join(f'word{k}' for k in range(200)) + ' ' + 'x' * 250 + '\nshort'
    lines = fit(text, indent=12)
    assert all(len(line) <= 100 for line in lines)
    assert lines[-1] == 'short'
    assert all(line.startswith(' ' * 12) for line in lines[1:-1])
    assert ''.join(line.strip() for line in lines[:-1]).replace(' ', '') == text.split('\n')[
        0].replace(' ', '')


def test_live_line_relative_time_degrees_and_width() -> None:
    h = header(1797350919.132)
    euler = vector(h, 0.1, -1e-5, -math.pi)
    aa = vector(h, 0.0, -1e-9, math.pi)
    line = format_live_line(euler, aa, 'xyz', 'rad', 'WARN', origin=1797350906.782)
    assert line.startswith('t=+12.350 s  euler xyz ')
    assert '5.73' in line and '-180.00' in line and 'angle 180.00' in line
    assert 'rad' not in line
    check_lines([line])
    # Degrees in, degrees out; an old origin and a long sequence name still fit.
    line = format_live_line(vector(h, -179.999, -0.0, 89.9999), vector(h, 0, 0, 0), 'ZYX', 'deg',
                            'ERROR', origin=0.0)
    assert 'axis undefined' in line and '-180.00' in line
    check_lines([line])


def test_singularity_line_width_and_hidden_count() -> None:
    lines = format_singularity(status('WARN', GIMBAL + '; ' + NEAR.format(0.0) * 3), 10.5, 0.0,
                               hidden=7)
    check_lines(lines)
    assert lines[0].startswith('t=+10.500 s  WARN   gimbal lock of xyz')
    assert '(+7 earlier of this kind not shown)' in joined(lines)


def test_diagnostics_summary_fits_and_leaves_out_zero_counts() -> None:
    long = conversion_status(**{f'new count {k}': str(k + 1) for k in range(30)})
    lines = format_diagnostics(long, 1797350920.0, 1797350910.0)
    check_lines(lines)
    assert len(lines) >= 4
    text = '\n'.join(lines)
    assert lines[0].startswith('t=+10.000 s  /rot_convert: conversion  ERROR')
    assert 'received 20, converted 19, rejected 1, input rate 20.001 Hz' in text
    assert 'near gimbal lock 5' in text and 'new count 29 30' in text
    assert 'normalised' not in text and 'zero_norm' not in text
    assert 'converter: input quaternion on /input (1 publishers)' in text
    # Settings only when asked for (monitor asks when they change).
    assert 'converter:' not in '\n'.join(format_diagnostics(long, 0.0, 0.0, settings=False))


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


def test_run_demo_formats_child_output() -> None:
    long = '[INFO] [demo_source]: ' + 'publishing a tumbling body ' * 10
    lines = run_demo.format_output(long + '\n', 3.25)
    check_lines(lines)
    assert lines[0].startswith('t=+3.250 s  INFO   demo_source: publishing')
    assert len(lines) > 1 and lines[1].startswith(' ' * 19)
    # The converter's log of a rejection is printed by monitor, from ~/singularity.
    assert run_demo.format_output(f'[ERROR] [rot_convert]: {NAN}\n', 1.0) == []
    assert run_demo.format_output('[ERROR] [other]: input rejected\n', 1.0) != []
    assert run_demo.format_output('t=+1.000 s  euler xyz\n', 9.0) == ['t=+1.000 s  euler xyz']


def test_run_demo_commands_pass_the_start_to_monitor() -> None:
    cmds = run_demo.commands(Path('/x'), 'imu', 20.0, 97, 1797350906.782)
    assert cmds[2][-1] == 'time_origin:=1797350906.782'
    assert 'input_type:=imu' in cmds[0] and 'input_type:=imu' in cmds[1]


# --- the node in-process ---------------------------------------------------------------------

def test_monitor_in_process(ros_context: Any, ros_executor: Any) -> None:
    origin = 1797350900.0
    out = io.StringIO()
    monitor = Monitor(out=out, context=ros_context, parameter_overrides=[
        Parameter('time_origin', value=origin), Parameter('lines_per_second', value=1.0)])
    ros_executor.add_node(monitor)
    harness = Harness(ros_executor, ros_context)
    euler = harness.publisher(Vector3Stamped, '/rot_convert/euler')
    axis_angle = harness.publisher(Vector3Stamped, '/rot_convert/axis_angle')
    singularity = harness.publisher(DiagnosticArray, '/rot_convert/singularity')
    diagnostics = harness.publisher(DiagnosticArray, '/diagnostics')
    harness.wait_matched()

    def lines() -> List[str]:
        return out.getvalue().splitlines()

    # A burst at gimbal lock: near, at, near, near; then one NaN.
    reports = [('WARN', NEAR.format(0.493)), ('WARN', GIMBAL), ('WARN', NEAR.format(0.2)),
               ('WARN', NEAR.format(0.493)), ('ERROR', NAN)]
    for k, (level, message) in enumerate(reports):
        h = header(origin + 2.0 + 0.05 * k)
        singularity.publish(DiagnosticArray(header=h, status=[status(level, message)]))
        if level != 'ERROR':
            euler.publish(vector(h, 0.5, math.pi / 2, -1e-9))
            axis_angle.publish(vector(h, 0.0, 1e-3, 0.0))
        harness.spin_until(lambda: False, 0.01)
    h = header(origin + 3.0)
    diagnostics.publish(DiagnosticArray(header=h, status=[
        conversion_status(), conversion_status('/other: conversion')]))
    assert harness.spin_until(lambda: any('conversion' in line for line in lines())
                              and any('earlier of this kind' in line for line in lines()), 5.0)
    diagnostics.publish(DiagnosticArray(header=header(origin + 4.0), status=[
        conversion_status('rot_convert: conversion')]))
    assert harness.spin_until(lambda: any('t=+4.000 s' in line for line in lines()), 5.0)
    harness.spin_until(lambda: False, 0.5)
    text = lines()
    check_lines(text)
    assert any('angles in degrees' in line for line in text[:2])
    events = [line for line in text if re.match(r't=\S+ s  (WARN|ERROR) ', line)]
    assert sum('gimbal lock of xyz: third angle' in line for line in events) == 1
    assert sum('input rejected (non_finite)' in line for line in events) == 1
    near = [line for line in events if 'near gimbal lock of xyz' in line]
    assert near[0].startswith('t=+2.000 s')
    assert len(near) == 2 and '(+1 earlier of this kind not shown)' in joined(text)
    live = [line for line in text if re.match(r't=\S+ s  euler xyz ', line)]
    assert live and all(line.startswith('t=+2.') for line in live)
    assert '90.00' in live[-1] and 'axis  0.000  1.000  0.000' in live[-1]
    assert sum('/rot_convert: conversion' in line for line in text) == 1
    assert sum(line.startswith('t=+4.000 s  rot_convert: conversion') for line in text) == 1
    assert not any('/other' in line for line in text)
    assert sum('converter: input quaternion' in line for line in text) == 1, 'settings once'


# --- make run: run_demo with the installed executables ---------------------------------------

def test_run_demo_output(ros_domain: int, tmp_path: Path) -> None:
    for name in ('converter', 'demo_source', 'monitor'):
        if not executable(name).exists():
            pytest.fail(f'{executable(name)} not found: run `make build` first')
    process = RosProcess(
        [sys.executable, '-m', 'rot_convert.run_demo', '--install-base', str(INSTALL_BASE),
         '--bad-input-every', '10'], ros_env(ros_domain), tmp_path / 'run_demo.log')
    try:
        # The first pass through gimbal lock is about 2.3 s after the first sample.
        assert wait_for(lambda: 'at gimbal lock' in process.output()
                        or process.popen.poll() is not None, 40.0), process.output()
        wait_for(lambda: process.popen.poll() is not None, 2.0)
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
    assert any(re.match(r't=\S+ s  INFO   rot_convert: converting', line) for line in text)
    live = [line for line in text if re.match(r't=\S+ s  euler xyz ', line)]
    assert live and not any('rad' in line for line in live)
    assert any('WARN   near gimbal lock of xyz' in line for line in text)
    assert any('WARN   gimbal lock of xyz' in line for line in text)
    # Each rejection once: from monitor (its message stamp), never again from the log.
    rejections = [line for line in text if 'input rejected' in line]
    assert rejections and all(re.match(r't=\S+ s  ERROR  input rejected', line)
                              for line in rejections), rejections
    stamps = [line.split()[0] for line in rejections]
    assert len(stamps) == len(set(stamps)), rejections


def test_make_run_is_run_demo() -> None:
    result = subprocess.run(['make', '-n', 'run'], cwd=ROOT, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr
    assert '-m rot_convert.run_demo' in result.stdout


def test_readme_monitor_line_beside_a_renamed_converter(
        ros_processes: Any, ros_context: Any, ros_executor: Any) -> None:
    readme = (ROOT / 'README.md').read_text()
    line = re.search(r'`(install/rot_convert/lib/rot_convert/monitor [^`]+)`', readme).group(1)
    args = line.split()[1:]
    assert args == ['--ros-args', '-p', 'converter:=/robot1/imu_conv']
    ros_processes.start('converter', '--ros-args', '--params-file', str(params_file()),
                        '-r', '__ns:=/robot1', '-r', '__node:=imu_conv')
    monitor = ros_processes.start('monitor', *args)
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
