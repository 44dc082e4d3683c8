"""
The Euler uncertainty outputs of the converter node over DDS: in process and installed.

An Imu converter from NED/FRD publishes ``~/euler_covariance``, ``~/euler_stddev`` and
``~/euler_rate``; their values are held to central differences of scipy's Euler angles of
the output orientation (as in ``test/pipeline/test_pipeline_euler_uncertainty.py``), and
what a message cannot give (an "unknown" covariance, gimbal lock) is counted on
``/diagnostics`` and never published as NaN.
"""

import math
from typing import Any, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
import numpy as np
from rclpy.parameter import Parameter
from rot_convert.node.converter import ConverterNode
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from support.euler_reference import body_jacobian
from support.euler_reference import body_rates
from support.node_inputs import stamp
from support.ros import conversion_status
from support.ros import diag_values
from support.ros import Harness
from support.ros import reliable_qos
from support.ros import spin_for

OUTPUTS = ['euler', 'euler_covariance', 'euler_stddev', 'euler_rate']
COVARIANCE = np.array([[4e-4, 1e-5, 0.0], [1e-5, 1e-4, 2e-5], [0.0, 2e-5, 9e-4]])
GYRO = (0.05, -0.02, 0.3)
#: NED to ENU (world) and FRD to FLU (body).
W = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
A = np.diag([1.0, -1.0, -1.0])


def imu(index: int, rotation: Rotation, covariance: Any = COVARIANCE) -> Imu:
    """Return an Imu stamped ``index`` with an orientation, a covariance and a gyro."""
    msg = Imu(header=Header(stamp=stamp(index), frame_id='imu_link'))
    o = msg.orientation
    o.x, o.y, o.z, o.w = rotation.as_quat()
    msg.orientation_covariance = [float(v) for v in np.ravel(covariance)]
    msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z = GYRO
    msg.linear_acceleration.z = -9.81
    return msg


def expected(rotation: Rotation) -> tuple:
    """Return (Euler covariance in deg^2, rates in deg/s) of the NED/FRD Imu, from scipy."""
    r_out = Rotation.from_matrix(W @ rotation.as_matrix() @ A.T)
    j = body_jacobian(r_out, 'ZYX')
    s = 180.0 / math.pi
    return (j @ (A @ COVARIANCE @ A.T) @ j.T * s * s,
            body_rates(r_out, A @ np.array(GYRO), 'ZYX') * s)


def vector(msg: Vector3Stamped) -> np.ndarray:
    return np.array([msg.vector.x, msg.vector.y, msg.vector.z])


def test_a_ned_imu_gives_its_euler_covariance_stddev_and_rates(
        ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    node = ConverterNode(context=ros_context, namespace='/u', parameter_overrides=[
        Parameter('input_type', value='imu'), Parameter('outputs', value=OUTPUTS),
        Parameter('input_world_frame', value='ned'), Parameter('input_body_frame', value='frd'),
        Parameter('euler_sequence', value='ZYX'), Parameter('angle_unit', value='deg'),
        Parameter('input_qos', value='reliable'), Parameter('diagnostics_period', value=0.2)])
    ros_executor.add_node(node)
    publisher = harness.publisher(Imu, '/u/input')
    got: Dict[str, List[Any]] = {
        name: harness.collect(Float64MultiArray if name == 'euler_covariance'
                              else Vector3Stamped, f'/u/rot_convert/{name}')
        for name in OUTPUTS}
    singularity = harness.collect(DiagnosticArray, '/u/rot_convert/singularity')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(50))
    harness.wait_matched()
    rotations = Rotation.from_euler('ZYX', [[30.0, 20.0, 10.0], [-120.0, -45.0, 60.0],
                                            [10.0, 5.0, 170.0]], degrees=True)
    for index, rotation in enumerate(rotations):
        publisher.publish(imu(index, rotation))
    publisher.publish(imu(10, rotations[0], np.zeros((3, 3))))     # "unknown" (REP 145)
    lock = Rotation.from_euler('ZYX', [0.0, 0.0, 0.0]) * Rotation.from_euler(
        'y', -90.0, degrees=True)   # NED/FRD level nose up: ENU/FLU pitch -90 deg
    publisher.publish(imu(11, lock))
    assert harness.spin_until(lambda: len(got['euler']) >= 5 and len(singularity) >= 1)
    spin_for(ros_executor, 0.3)

    def stamps(name: str) -> List[int]:
        return [m.header.stamp.sec - stamp(0).sec for m in got[name]]
    assert stamps('euler_rate') == [0, 1, 2, 10]
    assert stamps('euler_stddev') == [0, 1, 2]
    assert len(got['euler_covariance']) == 3
    for index, rotation in enumerate(rotations):
        covariance, rates = expected(rotation)
        out = np.array(got['euler_covariance'][index].data).reshape(3, 3)
        assert np.allclose(out, covariance, rtol=1e-6, atol=1e-9), (index, out, covariance)
        assert np.allclose(vector(got['euler_stddev'][index]), np.sqrt(np.diag(covariance)),
                           rtol=1e-6)
        assert np.allclose(vector(got['euler_rate'][index]), rates, rtol=1e-5, atol=1e-9)
        assert got['euler_rate'][index].header.frame_id == 'imu_link'
    for name in OUTPUTS:
        for msg in got[name]:
            values = msg.data if name == 'euler_covariance' else vector(msg)
            assert all(math.isfinite(v) for v in values), (name, msg)
    assert 'gimbal lock' in singularity[-1].status[0].message

    def counts() -> Optional[Dict[str, str]]:
        for array in reversed(diagnostics):
            status = conversion_status(array, '/u/rot_convert: conversion')
            if status is not None:
                return diag_values(status)
        return None

    assert harness.spin_until(lambda: (counts() or {}).get('converted') == '5')
    values = counts()
    assert values['euler covariance skipped (no usable covariance)'] == '1'
    assert values['euler uncertainty skipped (near gimbal lock)'] == '1'
    assert values['euler rate skipped (no angular velocity)'] == '0'


def test_the_installed_converter_publishes_them_as_typed(ros_processes: Any,
                                                         ros_executor: Any,
                                                         ros_context: Any) -> None:
    """``-p outputs:=[euler_stddev,euler_rate]`` on the command line, default frames, rad."""
    node = ros_processes.start(
        'converter', '--ros-args', '-r', '__node:=sigma', '-p', 'input_type:=imu',
        '-p', 'outputs:=[euler_stddev,euler_rate]', '-r', 'input:=/sigma/input')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    publisher = harness.publisher(Imu, '/sigma/input', reliable_qos(10))
    stddev = harness.collect(Vector3Stamped, '/sigma/euler_stddev', reliable_qos(10))
    rates = harness.collect(Vector3Stamped, '/sigma/euler_rate', reliable_qos(10))
    assert node.wait_for_output('converting', 30.0), node.output()
    rotation = Rotation.from_euler('xyz', [10.0, 20.0, 30.0], degrees=True)
    assert harness.repeat_until(lambda: publisher.publish(imu(0, rotation)),
                                lambda: stddev and rates, period=0.3), node.output()
    j = body_jacobian(rotation, 'xyz')
    assert np.allclose(vector(stddev[0]), np.sqrt(np.diag(j @ COVARIANCE @ j.T)), rtol=1e-6)
    assert np.allclose(vector(rates[0]), body_rates(rotation, np.array(GYRO), 'xyz'),
                       rtol=1e-5, atol=1e-9)
    assert 'Traceback' not in node.output()
