"""
The installed ``converter`` with frame settings, in its own process, over DDS.

A NED/FRD Imu (PX4's convention) goes in; ``~/imu`` and ``~/euler`` come out in ENU/FLU
with ``output_frame_id``; the REP 145 cases (no orientation, a covariance unknown) keep
their flags; ``/diagnostics`` states the conversion under ``frames``. A NED/FRD Odometry
comes out whole in ENU/FLU with the REP 105 frame ids; an Imu and its magnetometer share
their frames in one node (``config/imu_mag.yaml``). A whole message of another input type
in ``outputs`` is one line on stderr and exit status 2 (the bad values of the frame
parameters are in ``support/params_cases.py``, run by test_first_contact.py).
"""

import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
import pytest
from sensor_msgs.msg import Imu
from sensor_msgs.msg import MagneticField
from support.ros import Harness
from support.ros import params_file
from support.ros import ProcessLauncher
from support.ros import run_executable

START_TIMEOUT = 20.0
FRAMES = ('input NED/FRD, mounting rpy (0, 0, 0) deg -> output ENU/FLU; '
          'header frame_id base_link')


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


@pytest.mark.parametrize('input_type, output', [
    ('quaternion', 'imu'), ('pose_array', 'imu'), ('imu', 'odometry'),
    ('pose', 'pose_with_covariance'), ('magnetic_field', 'imu')])
def test_a_whole_message_of_another_input_type_is_one_line_and_exit_2(
        ros_domain: int, input_type: str, output: str) -> None:
    result = run_executable('converter', [
        '--ros-args', '--params-file', str(params_file()), '-p', f'input_type:={input_type}',
        '-p', f'outputs:=[quaternion, {output}]'], ros_domain)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    assert f'expected input_type {output}, got input_type {input_type}' in lines[0]


def ned_odometry(k: int) -> Odometry:
    """Return a NED/FRD Odometry: 10 m north, 2 m up, heading north at 5 m/s, turning right."""
    msg = Odometry()
    msg.header.stamp.sec = 200 + k
    msg.header.frame_id = 'odom_ned'
    msg.child_frame_id = 'base_frd'
    msg.pose.pose.position.x, msg.pose.pose.position.z = 10.0, -2.0
    msg.pose.pose.orientation.w = 1.0
    msg.pose.covariance[0] = 0.5                        # x (north) variance
    msg.pose.covariance[35] = 0.04                      # rotation about z (down) variance
    msg.pose.covariance[21] = msg.pose.covariance[28] = 0.01
    msg.twist.twist.linear.x = 5.0
    msg.twist.twist.angular.z = 0.2
    msg.twist.covariance[7] = 0.3                       # y (right) variance
    return msg


def test_a_ned_frd_odometry_comes_out_enu_flu_whole_over_dds(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any) -> None:
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()),
        '-p', 'input_type:=odometry', '-p', 'input_world_frame:=ned',
        '-p', 'input_body_frame:=frd', '-p', 'output_frame_id:=base_link',
        '-p', 'output_world_frame_id:=odom', '-p', 'angle_unit:=deg',
        '-p', 'outputs:=[euler, euler_stddev, euler_rate, odometry]',
        '-p', 'input_qos:=reliable')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    publisher = harness.publisher(Odometry, '/input')
    odometry = harness.collect(Odometry, '/rot_convert/odometry')
    euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
    stddev = harness.collect(Vector3Stamped, '/rot_convert/euler_stddev')
    rates = harness.collect(Vector3Stamped, '/rot_convert/euler_rate')
    harness.wait_matched()
    frames = ('input NED/FRD, mounting rpy (0, 0, 0) deg -> output ENU/FLU; '
              'header frame_id odom, child_frame_id base_link')
    assert process.wait_for_output(f'frames: {frames}', START_TIMEOUT), process.output()
    assert harness.repeat_until(lambda: publisher.publish(ned_odometry(0)),
                                lambda: len(odometry) > 0 and len(rates) > 0), (
        process.output())
    out = odometry[-1]
    assert (out.header.frame_id, out.child_frame_id) == ('odom', 'base_link')
    p, v, w = out.pose.pose.position, out.twist.twist.linear, out.twist.twist.angular
    assert (p.x, p.y, p.z) == (0.0, 10.0, 2.0)          # north is y, up is z in ENU
    assert (v.x, v.y, v.z) == (5.0, 0.0, 0.0)           # forward stays forward in the body
    assert (w.x, w.y, w.z) == (0.0, 0.0, -0.2)          # turning right: negative yaw rate
    o = out.pose.pose.orientation
    assert o.z == pytest.approx(math.sqrt(0.5), abs=1e-15)       # heading north: yaw 90
    assert out.pose.covariance[7] == 0.5                # north variance: now on y
    assert out.pose.covariance[35] == 0.04              # yaw variance: about up, the same
    assert out.twist.covariance[7] == 0.3               # right is -left: variance kept
    e, s, r = euler[-1], stddev[-1], rates[-1]
    assert e.header.frame_id == 'odom' and e.vector.z == pytest.approx(90.0, abs=1e-12)
    assert s.vector.z == pytest.approx(math.degrees(0.2), rel=1e-12)     # sqrt(0.04) rad
    assert r.vector.z == pytest.approx(math.degrees(-0.2), rel=1e-12)    # yaw rate


def test_an_imu_and_its_magnetometer_in_one_node_share_the_frames(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any) -> None:
    example = params_file().parent / 'imu_mag.yaml'
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(example),
        '-p', 'imu.input_qos:=reliable', '-p', 'mag.input_qos:=reliable')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    imu_in = harness.publisher(Imu, '/imu')
    mag_in = harness.publisher(MagneticField, '/mag')
    imu = harness.collect(Imu, '/rot_convert/imu/imu')
    mag = harness.collect(MagneticField, '/rot_convert/mag/magnetic_field')
    harness.wait_matched()
    field = MagneticField()
    field.header.frame_id = 'mag_link'
    field.magnetic_field.x, field.magnetic_field.y, field.magnetic_field.z = 2e-5, 1e-6, 4e-5
    field.magnetic_field_covariance[4] = 1e-12
    assert harness.repeat_until(lambda: (imu_in.publish(frd_imu(0)), mag_in.publish(field)),
                                lambda: len(imu) > 0 and len(mag) > 0), process.output()
    m = mag[-1]
    assert m.header.frame_id == 'base_link'
    assert (m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z) == (2e-5, -1e-6, -4e-5)
    assert m.magnetic_field_covariance[4] == 1e-12
    assert imu[-1].header.frame_id == 'base_link'
    assert imu[-1].linear_acceleration.z == 9.81


def test_orientation_outputs_asked_of_a_magnetometer_are_said_at_start_up(
        ros_processes: ProcessLauncher) -> None:
    process = ros_processes.start(
        'converter', '--ros-args', '--params-file', str(params_file()),
        '-p', 'input_type:=magnetic_field', '-p', 'outputs:=[euler, magnetic_field]')
    words = ('input_type magnetic_field carries no orientation: outputs euler are not '
             'published for it; its output is magnetic_field')
    assert process.wait_for_output(words, START_TIMEOUT), process.output()
