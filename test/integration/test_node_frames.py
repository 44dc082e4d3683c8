"""
The installed ``converter`` with frame settings, in its own process, over DDS.

A NED/FRD Imu (PX4's convention) goes in; ``~/imu`` and ``~/euler`` come out in ENU/FLU
with ``output_frame_id``; the REP 145 cases (no orientation, a covariance unknown) keep
their flags; ``/diagnostics`` states the conversion under ``frames``. ``imu`` in
``outputs`` for another input type is one line on stderr and exit status 2 (the bad values
of the frame parameters are in ``support/params_cases.py``, run by test_first_contact.py).
"""

import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import pytest
from sensor_msgs.msg import Imu
from support.ros import Harness
from support.ros import params_file
from support.ros import ProcessLauncher
from support.ros import run_executable

START_TIMEOUT = 20.0
FRAMES = 'input NED/FRD, mounting rpy (0, 0, 0) deg -> output ENU/FLU base_link'


def frd_imu(k: int, orientation: bool = True) -> Imu:
    """Return a level NED/FRD Imu heading north at rest, turning right at 0.1 rad/s."""
    msg = Imu()
    msg.header.stamp.sec = 100 + k
    msg.header.frame_id = 'imu_link'
    msg.orientation.w = 1.0 if orientation else 0.0
    msg.orientation_covariance[0] = 0.01 if orientation else -1.0
    msg.angular_velocity.z = 0.1
    msg.angular_velocity_covariance = [1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0]
    msg.linear_acceleration.z = -9.81
    msg.linear_acceleration_covariance[0] = -1.0         # unknown (REP 145)
    return msg


def frames_value(array: DiagnosticArray) -> Any:
    for status in array.status:
        if status.name.endswith(': conversion'):
            return next((kv.value for kv in status.values if kv.key == 'frames'), None)
    return None


def test_a_ned_frd_imu_comes_out_enu_flu_over_dds(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any) -> None:
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()),
        '-p', 'input_type:=imu', '-p', 'input_world_frame:=ned', '-p', 'input_body_frame:=frd',
        '-p', 'mounting_rpy_deg:=[0, 0, 0]', '-p', 'output_frame_id:=base_link',
        '-p', 'outputs:=[euler, imu]', '-p', 'angle_unit:=deg', '-p', 'input_qos:=reliable')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    publisher = harness.publisher(Imu, '/input')
    imu = harness.collect(Imu, '/rot_convert/imu')
    euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    assert process.wait_for_output(f'frames: {FRAMES}', START_TIMEOUT), process.output()
    assert harness.repeat_until(lambda: publisher.publish(frd_imu(0)),
                                lambda: len(imu) > 0 and len(euler) > 0), process.output()
    harness.spin_until(lambda: False, 0.2)
    imu.clear()
    euler.clear()
    publisher.publish(frd_imu(1))
    publisher.publish(frd_imu(2, orientation=False))
    assert harness.spin_until(lambda: len(imu) >= 2 and len(euler) >= 1), process.output()
    harness.spin_until(lambda: False, 0.2)

    level, no_orientation = imu[0], imu[1]
    assert level.header.frame_id == 'base_link' and level.header.stamp.sec == 101
    o = level.orientation
    assert (o.x, o.y) == (0.0, 0.0)
    assert o.z == pytest.approx(math.sqrt(0.5), abs=1e-15)
    assert o.w == pytest.approx(math.sqrt(0.5), abs=1e-15)           # heading north: yaw 90
    a, w = level.linear_acceleration, level.angular_velocity
    assert (a.x, a.y, a.z) == (0.0, 0.0, 9.81)          # at rest: +g up in FLU
    assert (w.x, w.y, w.z) == (0.0, 0.0, -0.1)          # turning right: negative yaw rate
    assert level.linear_acceleration_covariance[0] == -1.0        # unknown, kept
    assert list(level.angular_velocity_covariance[::4]) == [1.0, 2.0, 3.0]

    assert no_orientation.header.stamp.sec == 102
    assert no_orientation.orientation_covariance[0] == -1.0
    assert no_orientation.linear_acceleration.z == 9.81
    assert no_orientation.angular_velocity.z == -0.1

    assert len(euler) == 1                              # the Imu without orientation: none
    e = euler[0]
    assert e.header.frame_id == 'base_link'
    assert (e.vector.x, e.vector.y) == (0.0, 0.0)
    assert e.vector.z == pytest.approx(90.0, abs=1e-12)
    assert harness.spin_until(lambda: any(frames_value(d) == FRAMES for d in diagnostics),
                              START_TIMEOUT), [frames_value(d) for d in diagnostics]


@pytest.mark.parametrize('input_type', ['quaternion', 'pose_array'])
def test_imu_in_outputs_for_another_input_type_is_one_line_and_exit_2(
        ros_domain: int, input_type: str) -> None:
    result = run_executable('converter', [
        '--ros-args', '--params-file', str(params_file()), '-p', f'input_type:={input_type}',
        '-p', 'outputs:=[quaternion, imu]'], ros_domain)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    assert f'expected input_type imu, got input_type {input_type}' in lines[0]
