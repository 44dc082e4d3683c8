"""
The first minutes of a ROS 2 user with the installed executables, as separate processes.

Every bad start-up value ends with one line on stderr and exit status 2; integers are
numbers; ``--help`` never starts a node; a publisher or a subscriber of another type is
reported within 2 s of its discovery; a namespaced, renamed node reports under its fully
qualified name; parameter changes are logged; rejection texts give quaternions in ROS
order; a node advertises only the topics its mode publishes.
"""

from concurrent.futures import ThreadPoolExecutor
import math
from pathlib import Path
import re
import signal
import subprocess
import sys
import threading
import time
from typing import Any, Dict, List

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import QuaternionStamped
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from sensor_msgs.msg import Imu
from std_msgs.msg import Header
from support.params_cases import BAD_VALUES
from support.ros import executable
from support.ros import Harness
from support.ros import params_file
from support.ros import ProcessLauncher
from support.ros import ros_env
from support.ros import run_executable
from support.ros import wait_for
import yaml

#: Bound on start-up and discovery of a freshly started process.
START_TIMEOUT = 20.0


@pytest.mark.parametrize('source', ['-p', 'params-file'])
def test_every_bad_start_up_value_is_one_line_and_exit_2(
        ros_domain: int, tmp_path: Path, source: str) -> None:
    def run_case(i: int) -> Any:
        name, text, expected = BAD_VALUES[i]
        if source == '-p':
            args = ['--ros-args', '--params-file', str(params_file()), '-p', f'{name}:={text}']
        else:
            path = tmp_path / f'bad{i}.yaml'
            path.write_text(yaml.safe_dump(
                {'/**': {'ros__parameters': {name: yaml.safe_load(text)}}}))
            args = ['--ros-args', '--params-file', str(params_file()),
                    '--params-file', str(path)]
        result = run_executable('converter', args, ros_domain)
        lines = result.stderr.strip().splitlines()
        if (result.returncode == 2 and len(lines) == 1 and name in lines[0]
                and expected in lines[0] and 'Traceback' not in result.stderr):
            return None
        return (name, text, result.returncode, result.stderr[-300:])

    with ThreadPoolExecutor(max_workers=4) as pool:
        failures = [f for f in pool.map(run_case, range(len(BAD_VALUES))) if f is not None]
    assert not failures, failures


def test_an_empty_outputs_list_is_refused_at_run_time(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any) -> None:
    process = ros_processes.start('converter', '--ros-args', '--params-file', str(params_file()))
    assert process.wait_for_output('converting quaternion', START_TIMEOUT), process.output()
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    client = AsyncParameterClient(harness.node, '/rot_convert')
    assert client.wait_for_services(timeout_sec=START_TIMEOUT)
    future = client.set_parameters([
        Parameter('outputs', type_=Parameter.Type.STRING_ARRAY, value=[])])
    assert harness.spin_until(future.done)
    (result,) = future.result().results
    assert not result.successful
    assert result.reason == ('outputs: got []; expected a list of quaternion, euler, '
                             'axis_angle, matrix, euler_covariance, euler_stddev, euler_rate, '
                             'imu, odometry, pose, pose_with_covariance, transform, '
                             'magnetic_field (euler_covariance, euler_stddev, euler_rate and '
                             'the whole messages, imu to magnetic_field, for the input types '
                             'docs/node.md gives; one or more)'), result.reason
    future = client.get_parameters(['outputs'])
    assert harness.spin_until(future.done)
    assert list(future.result().values[0].string_array_value) == [
        'quaternion', 'euler', 'axis_angle']
    assert 'changed from' not in process.output()


def test_help_prints_usage_without_a_node(ros_domain: int) -> None:
    # With ROS_SECURITY_ENABLE=true and no keystore, creating a node would fail: --help
    # succeeding shows that it creates none.
    for name in ('converter', 'demo_source', 'monitor'):
        for flag in ('-h', '--help'):
            result = run_executable(name, [flag], ros_domain, timeout=10.0,
                                    extra_env={'ROS_SECURITY_ENABLE': 'true'})
            assert result.returncode == 0, (name, result.stderr)
            assert result.stdout.startswith(f'usage: {name}'), result.stdout
            assert re.search(r'^examples?:$', result.stdout, flags=re.M), result.stdout
            assert 'parameters' in result.stdout
            assert result.stderr == '', result.stderr
    text = run_executable('converter', ['--help'], ros_domain).stdout
    assert all(name in text for name in ('input_type', 'euler_sequence', 'executor'))
    assert max(len(line) for line in text.splitlines()) <= 100


def wait_status(harness: Harness, diagnostics: List[Any], name: str, predicate: Any,
                timeout: float = START_TIMEOUT) -> DiagnosticStatus:
    found: List[DiagnosticStatus] = []

    def match() -> bool:
        for array in diagnostics:
            for status in array.status:
                if status.name == name and predicate(status):
                    found.append(status)
                    return True
        return False
    assert harness.spin_until(match, timeout), [
        (s.name, s.message) for a in diagnostics[-3:] for s in a.status]
    return found[0]


def values(status: DiagnosticStatus) -> Dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def test_integers_are_numbers_and_changes_are_logged(ros_processes: ProcessLauncher,
                                                     ros_context: Any, ros_executor: Any,
                                                     tmp_path: Path) -> None:
    path = tmp_path / 'ints.yaml'
    path.write_text('/**:\n  ros__parameters:\n    diagnostics_period: 1\n')
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()),
        '--params-file', str(path), '-p', 'gimbal_warn_margin_deg:=5')
    assert process.wait_for_output('converting quaternion', START_TIMEOUT), process.output()
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    client = AsyncParameterClient(harness.node, '/rot_convert')
    assert client.wait_for_services(timeout_sec=START_TIMEOUT)
    future = client.get_parameters(['gimbal_warn_margin_deg', 'diagnostics_period'])
    assert harness.spin_until(future.done)
    got = [v.double_value for v in future.result().values]
    assert got == [5.0, 1.0]
    # ros2 param set /rot_convert gimbal_warn_margin_deg 2  (an integer)
    future = client.set_parameters([Parameter('gimbal_warn_margin_deg', value=2),
                                    Parameter('euler_sequence', value='ZYX')])
    assert harness.spin_until(future.done)
    assert all(r.successful for r in future.result().results), future.result()
    assert process.wait_for_output(
        'parameter gimbal_warn_margin_deg changed from 5.0 to 2.0', 5.0), process.output()
    assert process.wait_for_output("parameter euler_sequence changed from 'xyz' to 'ZYX'",
                                   5.0), process.output()
    future = client.set_parameters([Parameter('gimbal_warn_margin_deg', value=500)])
    assert harness.spin_until(future.done)
    (result,) = future.result().results
    assert not result.successful and 'range' in result.reason
    assert process.output().count('changed from') == 2


def test_wrong_message_types_are_reported(ros_processes: ProcessLauncher, ros_context: Any,
                                          ros_executor: Any) -> None:
    process = ros_processes.start('converter', '--ros-args', '--params-file',
                                  str(params_file()), '-p', 'diagnostics_period:=0.5')
    assert process.wait_for_output('converting quaternion', START_TIMEOUT), process.output()
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    imu = harness.publisher(Imu, '/input')
    harness.node.create_subscription(QuaternionStamped, '/rot_convert/euler', lambda m: None,
                                     10)
    assert harness.spin_until(lambda: harness.node.count_publishers('/rot_convert/euler') > 0)
    discovered = time.monotonic()
    imu.publish(Imu())
    assert process.wait_for_output('sends sensor_msgs/msg/Imu', 5.0), process.output()
    assert process.wait_for_output('expects geometry_msgs/msg/QuaternionStamped', 5.0)
    assert time.monotonic() - discovered <= 2.5
    log = process.output()
    assert '[WARN]' in log and 'input_type imu would fit' in log
    status = wait_status(harness, diagnostics, '/rot_convert: conversion',
                         lambda s: 'input publisher type' in values(s))
    assert status.level == DiagnosticStatus.WARN
    v = values(status)
    assert v['input publisher type'] == 'sensor_msgs/msg/Imu'
    assert v['input expected type'] == 'geometry_msgs/msg/QuaternionStamped'
    assert v['input_type that fits'] == 'imu'
    assert v['subscriber type on /rot_convert/euler'] == 'geometry_msgs/msg/QuaternionStamped'
    assert v['published type on /rot_convert/euler'] == 'geometry_msgs/msg/Vector3Stamped'
    assert log.count('sends sensor_msgs/msg/Imu') == 1     # one WARN, not one a second


def test_namespaced_node_reports_its_full_name(ros_processes: ProcessLauncher,
                                               ros_context: Any, ros_executor: Any) -> None:
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()),
        '-r', '__ns:=/robot1', '-r', '__node:=imu_conv', '-p', 'diagnostics_period:=0.5',
        '-p', 'input_qos:=reliable')
    assert process.wait_for_output('converting quaternion', START_TIMEOUT), process.output()
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    singularity = harness.collect(DiagnosticArray, '/robot1/imu_conv/singularity')
    publisher = harness.publisher(QuaternionStamped, '/robot1/input')
    harness.wait_matched()
    bad = QuaternionStamped(header=Header(frame_id='imu_link'))
    bad.quaternion.x, bad.quaternion.w = math.nan, 1.0
    assert harness.repeat_until(lambda: publisher.publish(bad), lambda: len(singularity) > 0)
    (status,) = singularity[0].status
    assert status.name == '/robot1/imu_conv: singularity'
    assert status.hardware_id == 'imu_link'
    # The quaternion as the message had it, x, y, z, w, and saying so.
    assert '(x, y, z, w)' in status.message and '(nan, 0.0, 0.0, 1.0)' in status.message
    assert '(w, x, y, z)' not in status.message
    conversion = wait_status(harness, diagnostics, '/robot1/imu_conv: conversion',
                             lambda s: True)
    assert conversion.hardware_id == '/robot1/input'


def test_singularity_keys_carry_units(ros_processes: ProcessLauncher, ros_context: Any,
                                      ros_executor: Any) -> None:
    ros_processes.start('converter', '--ros-args', '--params-file', str(params_file()),
                        '-p', 'input_qos:=reliable')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')
    publisher = harness.publisher(QuaternionStamped, '/input')
    harness.wait_matched()
    near_pi = QuaternionStamped()
    near_pi.quaternion.x, near_pi.quaternion.w = 1.0, 1e-4
    assert harness.repeat_until(lambda: publisher.publish(near_pi),
                                lambda: len(singularity) > 0)
    keys = [kv.key for kv in singularity[0].status[0].values]
    angles = [k for k in keys if 'margin' in k]
    assert angles == ['gimbal_margin_rad', 'axis_angle_margin_zero_rad',
                      'axis_angle_margin_pi_rad']
    message = singularity[0].status[0].message
    assert not message.endswith(('...', '..', ' ')), message


@pytest.mark.parametrize('input_type,present,absent', [
    # Only what is published is advertised: matrix is not among the default outputs.
    ('quaternion', ['quaternion', 'euler', 'axis_angle', 'singularity'],
     ['quaternions', 'euler_array', 'axis_angle_array', 'matrix']),
    ('pose_array', ['quaternions', 'euler_array', 'axis_angle_array', 'singularity'],
     ['quaternion', 'euler', 'axis_angle', 'matrix']),
])
def test_only_the_published_topics_are_advertised(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any, input_type: str,
        present: List[str], absent: List[str]) -> None:
    process = ros_processes.start('converter', '--ros-args', '--params-file',
                                  str(params_file()), '-p', f'input_type:={input_type}')
    assert process.wait_for_output(f'converting {input_type}', START_TIMEOUT)
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)

    def topics() -> List[str]:
        return [name for name, _ in harness.node.get_topic_names_and_types()]
    assert harness.spin_until(lambda: all(f'/rot_convert/{t}' in topics() for t in present))
    harness.spin_until(lambda: False, 0.5)
    assert not [t for t in absent if f'/rot_convert/{t}' in topics()]


def test_a_later_params_file_overriding_p_is_logged(ros_processes: ProcessLauncher) -> None:
    process = ros_processes.start('converter', '--ros-args', '-p', 'input_type:=imu',
                                  '--params-file', str(params_file()))
    assert process.wait_for_output('converting', START_TIMEOUT), process.output()
    log = process.output()
    assert '[WARN]' in log and 'input_type: -p input_type:=imu is overridden' in log
    assert 'later one wins' in log


def test_python_m_imports_nothing_from_rclpy_for_the_cli() -> None:
    code = ('import sys; import rot_convert.cli.command; '
            'print(any(m.startswith("rclpy") for m in sys.modules))')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            timeout=30)
    assert result.stdout.strip() == 'False', result.stderr
    assert wait_for(lambda: True, 0.1)


#: The sub-packages that run without ROS installed, and what they may never import.
ROS_FREE = ('core', 'cdr', 'pipeline', 'cli')
ROS_PACKAGES = ('rclpy', 'rcl_interfaces', 'rosidl_runtime_py', 'rosidl_parser', 'rpyutils',
                'builtin_interfaces', 'service_msgs', 'std_msgs', 'geometry_msgs',
                'sensor_msgs', 'nav_msgs', 'diagnostic_msgs', 'tf2_msgs')


def ros_imports(path: Path) -> List[str]:
    """Return '<line>: <module>' for each import of a ROS package in ``path``, nested too."""
    import ast

    found = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and not node.level:
            names = [node.module or '']
        elif (isinstance(node, ast.Call) and getattr(node.func, 'attr', None) == 'import_module'
              and node.args and isinstance(node.args[0], ast.Constant)):
            names = [str(node.args[0].value)]
        else:
            continue
        found += [f'{node.lineno}: {name}' for name in names
                  if name.split('.')[0] in ROS_PACKAGES]
    return found


@pytest.mark.parametrize('package', ROS_FREE)
def test_the_ros_free_packages_import_nothing_of_ros(package: str) -> None:
    """Not at import time, nor inside a function: every import statement of the package."""
    root = Path(__file__).resolve().parents[2] / 'rot_convert' / package
    files = sorted(root.rglob('*.py'))
    assert files, root
    found = {str(path.relative_to(root.parent)): ros_imports(path) for path in files}
    assert not {path: lines for path, lines in found.items() if lines}


def test_the_ros_import_check_finds_a_nested_import(tmp_path: Path) -> None:
    module = tmp_path / 'lazy.py'
    module.write_text('def f():\n    from rclpy.serialization import serialize_message\n'
                      '    import geometry_msgs.msg\n'
                      '    return importlib.import_module("sensor_msgs.msg")\n')
    assert ros_imports(module) == [
        '2: rclpy.serialization', '3: geometry_msgs.msg', '4: sensor_msgs.msg']


#: (executable, arguments, a module it imports, exit status after Ctrl-C, its stderr then).
CTRL_C_CASES = [
    ('converter', [], 'rclpy', 0, ''),
    ('converter', [], 'numpy', 0, ''),
    ('demo_source', [], 'rclpy', 0, ''),
    ('monitor', [], 'rclpy', 0, ''),
    ('rot-convert', ['--stdin', 'quaternion'], 'numpy', 130,
     'rot-convert: error: interrupted\n'),
]


@pytest.mark.parametrize('name, args, module, status, stderr', CTRL_C_CASES)
def test_ctrl_c_while_an_executable_imports_is_quiet(
        ros_domain: int, name: str, args: List[str], module: str, status: int,
        stderr: str) -> None:
    # Python reports each import on stderr as it ends (PYTHONPROFILEIMPORTTIME). Ctrl-C
    # comes when the import of `module` ends, inside the import of the package's modules.
    # Python's own start (site, the .pth files of the environment) comes before the first
    # `rot_convert` import and is not the package's to guard.
    process = subprocess.Popen(
        [str(executable(name)), *args],
        env=ros_env(ros_domain, extra={'PYTHONPROFILEIMPORTTIME': '1'}),
        stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: List[str] = []
    interrupted = threading.Event()
    imported = re.compile(rf'\|\s+{module}$')

    def read() -> None:
        package = False
        for line in process.stderr:
            lines.append(line)
            package = package or re.search(r'\|\s+rot_convert', line) is not None
            if package and not interrupted.is_set() and imported.search(line.rstrip()):
                process.send_signal(signal.SIGINT)
                interrupted.set()

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    try:
        assert interrupted.wait(START_TIMEOUT), ''.join(lines)
        process.wait(timeout=START_TIMEOUT)
        reader.join(timeout=5)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
    err = ''.join(line for line in lines if not line.startswith('import time:'))
    assert (process.returncode, err) == (status, stderr)


@pytest.mark.parametrize('name', ['converter', 'monitor', 'demo_source'])
@pytest.mark.parametrize('args, says', [
    (['-r', 'badremap'], "Couldn't parse remap rule: '-r badremap'"),
    (['-p', 'x'], "Couldn't parse parameter override rule: '-p x'"),
    (['--log-level', 'loud'], "Couldn't parse log level: '--log-level loud'"),
    (['--params-file', 'ALIASES'], 'Will not support aliasing at line 4'),
])
def test_ros_arguments_rcl_refuses_are_one_line_and_exit_2(
        ros_domain: int, tmp_path: Path, name: str, args: List[str], says: str) -> None:
    # rcl parses --ros-args itself; YAML aliases are valid YAML that rcl refuses.
    aliases = tmp_path / 'aliases.yaml'
    aliases.write_text('/**:\n  ros__parameters:\n    a: &shared [1, 2]\n    b: *shared\n')
    args = [str(aliases) if a == 'ALIASES' else a for a in args]
    result = run_executable(name, ['--ros-args', *args], ros_domain)
    ours = [line for line in result.stderr.splitlines() if not line.startswith('[ERROR] [')]
    assert result.returncode == 2 and 'Traceback' not in result.stderr, result.stderr
    assert len(ours) == 1 and says in ours[0], result.stderr
    assert ours[0].startswith(f'rot_convert {name}: error: invalid ROS arguments: ')
    assert ' at /' not in ours[0] and not ours[0].endswith(' ')
