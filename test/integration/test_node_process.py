"""
Test the installed ``converter`` executable in its own process, end to end over DDS.

The process is ``install/rot_convert/lib/rot_convert/converter`` (what ``ros2 run`` runs)
with the installed params file, on a private domain, loopback only. A few input types are
driven end to end; SIGINT and SIGTERM must end it with status 0 within 2 s, leaving no
process behind.
"""

import math
import os
from pathlib import Path
import signal
import time
from typing import Any, Dict, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import pytest
from rot_convert.node.params import EXECUTORS
from scipy.spatial.transform import Rotation
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from support import typed as messages
from support.node_inputs import make_input
from support.node_inputs import quat_wxyz
from support.node_inputs import stamp
from support.node_inputs import vec
from support.ros import conversion_status
from support.ros import diag_values
from support.ros import Harness
from support.ros import key
from support.ros import params_file
from support.ros import ProcessLauncher
from support.ros import RosProcess

#: Bound on start-up and discovery of a freshly started process.
START_TIMEOUT = 20.0
#: Bound on a clean exit after SIGINT or SIGTERM.
STOP_TIMEOUT = 2.0


def stop_cleanly(process: RosProcess, sig: int, group: bool = True) -> None:
    """Send ``sig``, expect exit status 0 within STOP_TIMEOUT and no process left."""
    assert process.popen.poll() is None, process.output()
    start = time.monotonic()
    if group:
        process.send_signal(sig)
    else:
        os.kill(process.pid, sig)
    status = process.wait(STOP_TIMEOUT)
    elapsed = time.monotonic() - start
    assert status == 0, f'exit status {status} after {signal.Signals(sig).name}, ' \
                        f'{elapsed:.2f} s:\n{process.output()}'
    assert not process.group_alive()
    assert 'Traceback' not in process.output(), process.output()


def warm_up(harness: Harness, publisher: Any, input_type: str, outputs: list) -> None:
    """Send a rotation by pi until it came back on every output (~/singularity too)."""
    msg, _ = make_input(input_type, Rotation.from_rotvec([math.pi, 0.0, 0.0]),
                        Header(stamp=stamp(999)))
    assert harness.repeat_until(lambda: publisher.publish(msg),
                                lambda: all(len(out) > 0 for out in outputs)), 'no link'
    harness.spin_until(lambda: False, 0.2)
    for out in outputs:
        out.clear()


def start_converter(ros_processes: ProcessLauncher, *args: str) -> RosProcess:
    return ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()), *args)


@pytest.mark.parametrize('input_type,sig', [
    ('quaternion', signal.SIGINT),
    ('imu', signal.SIGTERM),
    ('euler', signal.SIGINT),
    ('matrix', signal.SIGTERM),
], ids=lambda v: v.name if isinstance(v, signal.Signals) else v)
def test_installed_converter_end_to_end(ros_processes: ProcessLauncher, ros_context: Any,
                                        ros_executor: Any, input_type: str,
                                        sig: int) -> None:
    process = start_converter(ros_processes, '-p', f'input_type:={input_type}')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    publisher = harness.publisher(messages.INPUTS[input_type].msg_type, '/input')
    quaternion = harness.collect(QuaternionStamped, '/rot_convert/quaternion')
    euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
    axis_angle = harness.collect(Vector3Stamped, '/rot_convert/axis_angle')
    singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')
    harness.wait_matched()
    assert process.wait_for_output(f'converting {input_type} ', 5.0), process.output()
    warm_up(harness, publisher, input_type, [quaternion, euler, axis_angle, singularity])

    rotations = Rotation.from_euler('xyz', np.random.default_rng(3).uniform(
        [-3.0, -1.4, -3.0], [3.0, 1.4, 3.0], size=(3, 3)))
    expected = []
    for i, rotation in enumerate(rotations):
        msg, conversion = make_input(input_type, rotation,
                                     Header(stamp=stamp(i), frame_id='body'))
        expected.append(conversion)
        publisher.publish(msg)
    bad = (Float64MultiArray(data=[1.0, 2.0]) if input_type == 'matrix' else
           make_input(input_type, rotations[0], Header(stamp=stamp(9)))[0])
    if input_type == 'euler':
        bad.vector.y = math.nan
    elif input_type != 'matrix':
        (bad.orientation if input_type == 'imu' else bad.quaternion).w = math.inf
    publisher.publish(bad)
    assert harness.spin_until(lambda: len(axis_angle) == 3 and len(singularity) >= 1), (
        process.output())
    for i, conversion in enumerate(expected):
        assert quat_wxyz(quaternion[i]) == tuple(conversion.quaternion)
        assert vec(euler[i]) == conversion.euler
        assert vec(axis_angle[i]) == conversion.rotation_vector
        assert vec(euler[i]) == pytest.approx(tuple(rotations[i].as_euler('xyz')), abs=1e-9)
        if input_type != 'matrix':
            assert key(euler[i]) == (stamp(i).sec, stamp(i).nanosec)
            assert euler[i].header.frame_id == 'body'
    status = singularity[-1].status[0]
    assert status.level == b'\x02' and 'input rejected' in status.message
    stop_cleanly(process, sig)


@pytest.mark.parametrize('executor', EXECUTORS)
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_idle_converter_exits_cleanly(ros_processes: ProcessLauncher, sig: int,
                                      executor: str) -> None:
    process = start_converter(ros_processes, '-p', f'executor:={executor}')
    assert process.wait_for_output('converting quaternion ', START_TIMEOUT), process.output()
    # The venv's .pth hook re-executes Python in place (execve, same pid): the pid Popen
    # gave is the node itself, so the signal goes to the pid alone, not to the group.
    environ = Path(f'/proc/{process.pid}/environ').read_bytes()
    if b'_ROS_WHEELS_BOOTSTRAP_COMPLETE' in environ:
        assert b'_ROS_WHEELS_BOOTSTRAP_COMPLETE=1' in environ.split(b'\0')
    assert b'converter' in Path(f'/proc/{process.pid}/cmdline').read_bytes()
    stop_cleanly(process, sig, group=False)


def test_params_by_node_name_remap_and_diagnostics(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any,
        tmp_path: Path) -> None:
    config = tmp_path / 'params.yaml'
    config.write_text(
        'rot_convert:\n'
        '  ros__parameters:\n'
        '    euler_sequence: ZYX\n'
        '    angle_unit: deg\n'
        '    diagnostics_period: 0.25\n')
    process = start_converter(ros_processes, '--params-file', str(config),
                              '-r', 'input:=/imu/data')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    publisher = harness.publisher(QuaternionStamped, '/imu/data')
    euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
    singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    warm_up(harness, publisher, 'quaternion', [euler, singularity])
    rotation = Rotation.from_euler('ZYX', [0.5, 0.25, -0.75])
    msg, _ = make_input('quaternion', rotation, Header(stamp=stamp(0)))
    publisher.publish(msg)
    assert harness.spin_until(lambda: len(euler) == 1)
    assert vec(euler[0]) == pytest.approx(
        tuple(math.degrees(a) for a in (0.5, 0.25, -0.75)), abs=1e-9)
    # A status of a period that has seen both conversions (one published before the second
    # conversion may still be on its way to this test's reader).

    def statuses() -> List[Dict[str, str]]:
        return [diag_values(conversion_status(d)) for d in diagnostics if conversion_status(d)]

    assert harness.spin_until(lambda: any(int(v['converted']) >= 2 for v in statuses())), (
        statuses()[-1:])
    values = next(v for v in statuses() if int(v['converted']) >= 2)
    assert values['input topic'] == '/imu/data'
    assert values['euler sequence'] == 'ZYX' and values['angle unit'] == 'deg'
    stop_cleanly(process, signal.SIGINT)


def test_invalid_parameter_file_fails_with_reason(ros_processes: ProcessLauncher,
                                                  tmp_path: Path) -> None:
    config = tmp_path / 'bad.yaml'
    config.write_text('/**:\n  ros__parameters:\n    euler_sequence: xyx_bogus\n')
    process = start_converter(ros_processes, '--params-file', str(config))
    assert process.wait(START_TIMEOUT) == 2, process.output()
    assert 'euler_sequence' in process.output()
