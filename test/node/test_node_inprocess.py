"""
Test the converter node in-process, over real DDS on a private domain.

The node runs in a private rclpy Context with a SingleThreadedExecutor; test publishers and
subscribers live in a node of the same context.

Every input_type; outputs equal to rot_convert.core (bit for bit) and to scipy; near-singular
and bad input with the expected ~/singularity and /diagnostics content; runtime parameter
changes accepted and rejected; QoS compatibility and incompatibility events.
"""

import math
from typing import Any, Dict, Optional

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import numpy as np
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rot_convert.core.convert import convert_quaternion
from rot_convert.node.converter import ConverterNode
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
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
from support.ros import spin_for

TIMEOUT = 10.0
RELIABLE = QoSProfile(depth=50, reliability=ReliabilityPolicy.RELIABLE)
BEST_EFFORT = QoSProfile(depth=50, reliability=ReliabilityPolicy.BEST_EFFORT)
ALL_OUTPUTS = ['quaternion', 'euler', 'axis_angle', 'matrix']


def make_converter(executor: Any, context: Any, input_type: str, namespace: str = '/',
                   **params: Any) -> ConverterNode:
    overrides = [Parameter('input_type', value=input_type)]
    overrides += [Parameter(name, value=value) for name, value in params.items()]
    node = ConverterNode(context=context, namespace=namespace, parameter_overrides=overrides)
    executor.add_node(node)
    return node


def test_every_input_type_matches_core_and_scipy(ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    rotations = Rotation.from_euler('xyz', np.random.default_rng(7).uniform(
        [-3.0, -1.4, -3.0], [3.0, 1.4, 3.0], size=(4, 3)))
    setups = {}
    for input_type in messages.INPUT_TYPES:
        ns = f'/t_{input_type}'
        make_converter(ros_executor, ros_context, input_type, ns, outputs=ALL_OUTPUTS,
                       frame_id='matrix_frame')
        setups[input_type] = (
            harness.publisher(messages.INPUTS[input_type].msg_type, f'{ns}/input'),
            {name: harness.collect(t, f'{ns}/rot_convert/{name}') for name, t in (
                ('quaternion', QuaternionStamped), ('euler', Vector3Stamped),
                ('axis_angle', Vector3Stamped), ('matrix', Float64MultiArray))})
    harness.wait_matched()
    expected = {}
    for input_type, (publisher, _) in setups.items():
        expected[input_type] = []
        for i, rotation in enumerate(rotations):
            header = Header(stamp=stamp(i), frame_id=f'frame_{input_type}')
            msg, conversion = make_input(input_type, rotation, header)
            expected[input_type].append(conversion)
            publisher.publish(msg)
    assert harness.spin_until(lambda: all(
        len(out) == len(rotations) for _, outs in setups.values() for out in outs.values()))
    for input_type, (_, outs) in setups.items():
        for i, (rotation, conversion) in enumerate(zip(rotations, expected[input_type])):
            q_msg, e_msg, a_msg = outs['quaternion'][i], outs['euler'][i], outs['axis_angle'][i]
            if input_type == 'matrix':
                for m in (q_msg, e_msg, a_msg):
                    assert m.header.frame_id == 'matrix_frame'
                    assert m.header.stamp.sec > 0
            else:
                for m in (q_msg, e_msg, a_msg):
                    assert key(m) == (stamp(i).sec, stamp(i).nanosec)
                    assert m.header.frame_id == f'frame_{input_type}'
            # Bit for bit what rot_convert.core gives.
            assert quat_wxyz(q_msg) == tuple(conversion.quaternion), input_type
            assert vec(e_msg) == conversion.euler, input_type
            assert vec(a_msg) == conversion.rotation_vector, input_type
            assert tuple(outs['matrix'][i].data) == tuple(
                v for row in conversion.matrix for v in row)
            # And scipy's numbers.
            x, y, z, w = rotation.as_quat()
            dot = abs(np.dot(quat_wxyz(q_msg), (w, x, y, z)))
            assert dot == pytest.approx(1.0, abs=1e-12)
            assert vec(e_msg) == pytest.approx(tuple(rotation.as_euler('xyz')), abs=1e-9)
            assert vec(a_msg) == pytest.approx(tuple(rotation.as_rotvec()), abs=1e-9)
            assert list(outs['matrix'][i].data) == pytest.approx(
                list(rotation.as_matrix().reshape(-1)), abs=1e-12)
            assert [d.size for d in outs['matrix'][i].layout.dim] == [3, 3]


def _ros_q(wxyz: tuple) -> Any:
    return messages.quaternion_to_msg(wxyz)


def test_singular_and_bad_inputs(ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    make_converter(ros_executor, ros_context, 'quaternion', diagnostics_period=0.2)
    publisher = harness.publisher(QuaternionStamped, '/input')
    outputs = harness.collect(QuaternionStamped, '/rot_convert/quaternion')
    singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()

    s = math.sqrt(0.5)
    near = Rotation.from_euler('xyz', [0.1, math.pi / 2 - 1e-3, 0.2]).as_quat()
    cases = [
        # (w, x, y, z), expected level on ~/singularity (None: nothing), text in its message
        ((1.0, 0.0, 0.0, 0.0), None, None),                         # at rest: OK, not sent
        ((math.cos(1e-4), math.sin(1e-4), 0.0, 0.0), None, None),   # near 0: OK, not sent
        ((near[3], near[0], near[1], near[2]), DiagnosticStatus.WARN, 'near gimbal lock'),
        ((s, 0.0, s, 0.0), DiagnosticStatus.WARN, 'gimbal lock of xyz'),
        ((0.0, 1.0, 0.0, 0.0), DiagnosticStatus.WARN, 'axis sign ambiguous near angle pi'),
        ((1.0001, 0.0, 0.0, 0.0), DiagnosticStatus.WARN, 'quaternion normalised'),
        ((0.0, 0.0, 0.0, 0.0), DiagnosticStatus.ERROR, 'input rejected (zero_norm)'),
        ((math.nan, 0.0, 0.0, 1.0), DiagnosticStatus.ERROR, 'input rejected (non_finite)'),
        ((0.0, 0.0, 0.0, 1.5), DiagnosticStatus.ERROR, 'input rejected (norm_error)'),
        ((0.0, 0.0, math.inf, 0.0), DiagnosticStatus.ERROR, 'input rejected (non_finite)'),
    ]
    for i, (wxyz, _, _) in enumerate(cases):
        publisher.publish(QuaternionStamped(
            header=Header(stamp=stamp(i), frame_id='imu'), quaternion=_ros_q(wxyz)))
    n_reports = sum(1 for c in cases if c[1] is not None)
    n_good = sum(1 for c in cases if c[1] != DiagnosticStatus.ERROR)
    assert harness.spin_until(lambda: len(singularity) >= n_reports and len(outputs) >= n_good)
    assert harness.spin_until(lambda: any(
        diag_values(conversion_status(d) or DiagnosticStatus()).get('received') == str(
            len(cases)) for d in diagnostics))
    spin_for(ros_executor, 0.1)
    assert len(singularity) == n_reports and len(outputs) == n_good
    reports = {key(a): a for a in singularity}
    output_keys = {key(m) for m in outputs}
    for i, (wxyz, level, text) in enumerate(cases):
        k = (stamp(i).sec, stamp(i).nanosec)
        if level is None:
            assert k not in reports
        else:
            array = reports[k]
            assert array.header.frame_id == 'imu'
            (status,) = array.status
            assert status.level == level, (i, status.message)
            assert text in status.message, status.message
            assert status.name == '/rot_convert: singularity'
            values = diag_values(status)
            if level == DiagnosticStatus.WARN:
                expected = convert_quaternion(wxyz).report
                assert status.message == '; '.join(expected.messages)
                assert float(values['gimbal_margin_rad']) == expected.gimbal_margin
                assert float(values['axis_angle_margin_pi_rad']) == expected.axis_angle_margin_pi
            else:
                assert values['reason'] in status.message
        assert (k in output_keys) == (level != DiagnosticStatus.ERROR), i

    last = next(conversion_status(d) for d in reversed(diagnostics)
                if diag_values(conversion_status(d)).get('received') == str(len(cases)))
    values = diag_values(last)
    assert values['converted'] == str(n_good)
    assert values['rejected'] == '4'
    assert values['rejected zero_norm'] == '1' and values['rejected non_finite'] == '2'
    assert values['rejected norm_error'] == '1' and values['rejected shape'] == '0'
    assert values['normalised'] == '1'
    assert values['at gimbal lock'] == '1' and values['near gimbal lock'] == '2'
    assert values['axis-angle near pi'] == '1' and values['axis-angle near 0'] == '3'
    assert values['input type'] == 'quaternion' and values['input topic'] == '/input'
    assert values['euler sequence'] == 'xyz'
    assert 'extrinsic' in values['convention']
    # The level of a period is the worst seen in it: some period saw the rejections.
    assert any(conversion_status(d).level == DiagnosticStatus.ERROR for d in diagnostics)
    # and a later period without input is OK again.
    count = len(diagnostics)
    assert harness.spin_until(lambda: len(diagnostics) >= count + 2)
    assert diagnostics[-1].status[0].level == DiagnosticStatus.OK


def test_matrix_and_imu_special_cases(ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    make_converter(ros_executor, ros_context, 'matrix', '/m', frame_id='cam',
                   diagnostics_period=0.2)
    make_converter(ros_executor, ros_context, 'imu', '/i', diagnostics_period=0.2)
    matrix_pub = harness.publisher(Float64MultiArray, '/m/input')
    imu_pub = harness.publisher(Imu, '/i/input')
    matrix_sing = harness.collect(DiagnosticArray, '/m/rot_convert/singularity')
    matrix_out = harness.collect(Vector3Stamped, '/m/rot_convert/euler')
    imu_out = harness.collect(Vector3Stamped, '/i/rot_convert/euler')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()

    eps = 1e-4
    for data in ([1.0, 0, 0, 0, 1.0, 0, 0, 0, -1.0],          # reflection: det < 0
                 [1.0, 0, 0, 0, 1.0, 0],                      # wrong length
                 [1.0, eps, 0, 0, 1.0, 0, 0, 0, 1.0],         # slightly off: projected
                 [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]):          # identity
        matrix_pub.publish(Float64MultiArray(data=data))
    no_orientation = Imu(header=Header(stamp=stamp(1), frame_id='imu'))
    no_orientation.orientation_covariance[0] = -1.0
    imu_pub.publish(no_orientation)
    imu_pub.publish(Imu(header=Header(stamp=stamp(2), frame_id='imu'),
                        orientation=_ros_q((1.0, 0.0, 0.0, 0.0))))
    assert harness.spin_until(
        lambda: len(matrix_sing) >= 3 and len(matrix_out) >= 2 and len(imu_out) >= 1)
    levels = [(a.status[0].level, a.status[0].message) for a in matrix_sing]
    assert levels[0][0] == DiagnosticStatus.ERROR and '(determinant)' in levels[0][1]
    assert levels[1][0] == DiagnosticStatus.ERROR and '(shape)' in levels[1][1]
    assert 'got 6 values' in levels[1][1]
    assert levels[2][0] == DiagnosticStatus.WARN and 'matrix projected' in levels[2][1]
    assert all(a.header.frame_id == 'cam' for a in matrix_sing)
    assert key(imu_out[0]) == (stamp(2).sec, stamp(2).nanosec)

    def diag(name: str) -> Optional[Dict[str, str]]:
        for array in reversed(diagnostics):
            status = conversion_status(array, name)
            if status is not None:
                return diag_values(status)
        return None

    assert harness.spin_until(lambda: (diag('/i/rot_convert: conversion') or {}).get(
        'skipped (imu without orientation)') == '1' and any(
        diag_values(s).get('rejected shape') == '1' for d in diagnostics for s in d.status))
    spin_for(ros_executor, 0.1)
    assert len(imu_out) == 1
    matrix_values = [diag_values(s) for d in diagnostics for s in d.status
                     if diag_values(s).get('input type') == 'matrix'][-1]
    assert matrix_values['rejected determinant'] == '1'
    assert matrix_values['rejected shape'] == '1'
    assert matrix_values['projected'] == '1' and matrix_values['converted'] == '2'


def test_runtime_parameters(ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    node = make_converter(ros_executor, ros_context, 'quaternion')
    publisher = harness.publisher(QuaternionStamped, '/input')
    euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
    quaternion = harness.collect(QuaternionStamped, '/rot_convert/quaternion')
    harness.wait_matched()
    # Only what is published is advertised: matrix is not among the default outputs.
    assert harness.node.count_publishers('/rot_convert/matrix') == 0
    counter = iter(range(1000))

    def euler_publishers() -> int:
        return harness.node.count_publishers('/rot_convert/euler')

    def send(wxyz: tuple) -> None:
        publisher.publish(QuaternionStamped(header=Header(stamp=stamp(next(counter))),
                                            quaternion=_ros_q(wxyz)))

    def set_ok(**params: Any) -> None:
        results = node.set_parameters([Parameter(n, value=v) for n, v in params.items()])
        assert all(r.successful for r in results), [r.reason for r in results]

    def set_rejected(reason: str, **params: Any) -> None:
        before = {n: node.get_parameter(n).value for n in params}
        results = node.set_parameters([Parameter(n, value=v) for n, v in params.items()])
        assert not any(r.successful for r in results)
        assert reason in results[0].reason, results[0].reason
        assert {n: node.get_parameter(n).value for n in params} == before

    x, y, z, w = Rotation.from_euler('xyz', [0.3, -0.2, 2.9]).as_quat()
    q = (float(w), float(x), float(y), float(z))

    set_ok(euler_sequence='ZYX', angle_unit='deg')
    send(q)
    assert harness.spin_until(lambda: len(euler) == 1)
    expected = convert_quaternion(q, sequence='ZYX').euler
    assert vec(euler[0]) == pytest.approx(tuple(math.degrees(a) for a in expected), abs=1e-12)

    set_rejected('euler_sequence', euler_sequence='xxz')
    set_rejected('read-only', input_type='pose')
    set_rejected('read-only', input_qos='reliable')
    set_rejected('norm_tolerance', norm_tolerance=0.5)
    set_rejected('', gimbal_warn_margin_deg=120.0)
    set_rejected('outputs', outputs=['matrix', 'bogus'])
    set_rejected('angle_unit', angle_unit='grad')
    set_rejected('quaternion_sign', quaternion_sign='negative')
    # Several at once are applied atomically: one bad value rejects them all.
    result = node.set_parameters_atomically([Parameter('angle_unit', value='rad'),
                                             Parameter('euler_sequence', value='abc')])
    assert not result.successful and 'euler_sequence' in result.reason
    assert node.get_parameter('angle_unit').value == 'deg'

    # The parameter service (what `ros2 param set` uses) goes through the same checks.
    client = AsyncParameterClient(harness.node, '/rot_convert')
    assert client.wait_for_services(timeout_sec=TIMEOUT)
    future = client.set_parameters([Parameter('euler_sequence', value='bogus')])
    assert harness.spin_until(future.done)
    assert not future.result().results[0].successful
    future = client.set_parameters([Parameter('angle_unit', value='rad'),
                                    Parameter('euler_sequence', value='rpy')])
    assert harness.spin_until(future.done)
    assert all(r.successful for r in future.result().results)

    set_ok(outputs=['matrix', 'quaternion'], quaternion_sign='continuous')
    # ~/matrix is advertised from now on, ~/euler and ~/axis_angle no more.
    matrix = harness.collect(Float64MultiArray, '/rot_convert/matrix')
    assert harness.spin_until(lambda: harness.subscriptions[-1].get_publisher_count() == 1)
    assert harness.spin_until(lambda: euler_publishers() == 0
                              == harness.node.count_publishers('/rot_convert/axis_angle'))
    send(q)
    send(tuple(-c for c in q))     # the same rotation, other hemisphere
    assert harness.spin_until(lambda: len(matrix) == 2 and len(quaternion) == 3)
    spin_for(ros_executor, 0.1)
    assert len(euler) == 1         # euler disabled
    assert quat_wxyz(quaternion[2]) == pytest.approx(quat_wxyz(quaternion[1]), abs=1e-15)

    set_ok(quaternion_sign='positive_w')
    send(tuple(-c for c in q))
    assert harness.spin_until(lambda: len(quaternion) == 4)
    assert quaternion[3].quaternion.w > 0.0

    # unwrap_euler: yaw 3.0 then -3.0 is +0.28 rad on, not -6 rad back.
    set_ok(outputs=['euler'], unwrap_euler=True)
    assert harness.spin_until(lambda: euler_publishers() == 1)
    for yaw in (3.0, -3.0, -2.0):
        x, y, z, w = Rotation.from_euler('xyz', [0.0, 0.0, yaw]).as_quat()
        send((float(w), float(x), float(y), float(z)))
    assert harness.spin_until(lambda: len(euler) == 4)
    yaws = [euler[i].vector.z for i in (1, 2, 3)]
    assert yaws == pytest.approx([3.0, 2 * math.pi - 3.0, 2 * math.pi - 2.0], abs=1e-12)
    set_ok(unwrap_euler=False)
    send((float(w), float(x), float(y), float(z)))
    assert harness.spin_until(lambda: len(euler) == 5)
    assert euler[4].vector.z == pytest.approx(-2.0, abs=1e-12)


def test_qos_default_receives_reliable_and_best_effort(
        ros_context: Any, ros_executor: Any) -> None:
    harness = Harness(ros_executor, ros_context)
    make_converter(ros_executor, ros_context, 'quaternion', '/a')
    make_converter(ros_executor, ros_context, 'quaternion', '/b', input_qos='reliable',
                   diagnostics_period=0.2)
    reliable = harness.publisher(QuaternionStamped, '/a/input', RELIABLE)
    best_effort = harness.publisher(QuaternionStamped, '/a/input', BEST_EFFORT)
    out = harness.collect(QuaternionStamped, '/a/rot_convert/quaternion')
    # A reliable input cannot hear a best-effort publisher: an incompatible-QoS event.
    incompatible = harness.node.create_publisher(QuaternionStamped, '/b/input', BEST_EFFORT)
    # A transient-local subscriber cannot be served by the volatile output publishers.
    late_joiner = harness.node.create_subscription(
        QuaternionStamped, '/a/rot_convert/quaternion', lambda m: None,
        QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    reliable.publish(QuaternionStamped(header=Header(stamp=stamp(1)),
                                       quaternion=_ros_q((1.0, 0.0, 0.0, 0.0))))
    best_effort.publish(QuaternionStamped(header=Header(stamp=stamp(2)),
                                          quaternion=_ros_q((1.0, 0.0, 0.0, 0.0))))
    assert harness.spin_until(lambda: len(out) == 2)
    assert sorted(key(m) for m in out) == [(stamp(1).sec, stamp(1).nanosec),
                                           (stamp(2).sec, stamp(2).nanosec)]

    def events(topic: str) -> int:
        counts = [int(diag_values(s)['incompatible QoS events']) for d in diagnostics
                  for s in d.status if diag_values(s).get('input topic') == topic]
        return counts[-1] if counts else 0

    assert harness.spin_until(lambda: events('/b/input') >= 1 and events('/a/input') >= 1)
    assert incompatible.get_subscription_count() == 0
    assert late_joiner.get_publisher_count() == 0
    warned = [s for d in diagnostics for s in d.status
              if diag_values(s).get('input topic') == '/b/input'
              and s.level == DiagnosticStatus.WARN]
    assert warned and 'incompatible QoS' in warned[0].message


def test_rejects_log_at_most_once_a_second_per_reason(
        ros_context: Any, ros_executor: Any, capfd: pytest.CaptureFixture) -> None:
    harness = Harness(ros_executor, ros_context)
    node = make_converter(ros_executor, ros_context, 'quaternion', diagnostics_period=5.0)
    publisher = harness.publisher(QuaternionStamped, '/input')
    singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')
    harness.wait_matched()
    for i in range(40):
        bad = (math.nan, 0.0, 0.0, 1.0) if i % 2 else (0.0, 0.0, 0.0, 0.0)
        publisher.publish(QuaternionStamped(header=Header(stamp=stamp(i)),
                                            quaternion=_ros_q(bad)))
        # The input queue is 10 deep (best effort): let the node keep up.
        assert harness.spin_until(lambda: len(singularity) > i)
    node.set_parameters([Parameter('diagnostics_period', value=0.1)])
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    assert harness.spin_until(lambda: len(diagnostics) >= 3, timeout=2.0)
    err = capfd.readouterr().err
    assert err.count('input rejected (non_finite)') == 1, err
    assert err.count('input rejected (zero_norm)') == 1, err
