"""
Test changing every runtime parameter of the installed converter many times while it converts.

The converter runs in its own process on each choice of ``executor``; a numbered stream of
QuaternionStamped messages (``support/reliability_publisher.py``, its own process) flows in
at 1 kHz while the test sets the parameters through the node's parameter services,
``diagnostics_period`` in every request. The node must stay up, answer every request within
a bound, and publish one ``~/quaternion`` for every message: every QoS on the way is
reliable with a history deeper than the whole stream, so nothing may be lost, however slow
the machine.
"""

import signal
import subprocess
import time
from typing import Any, Dict, List

from geometry_msgs.msg import QuaternionStamped
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rot_convert.node.params import EXECUTORS
from rot_convert.node.params import RUNTIME_PARAMETERS
from support.reliability import kill_group
from support.reliability import python_script
from support.reliability import wait_for_line
from support.ros import Harness
from support.ros import ProcessLauncher
from support.ros import reliable_qos
from support.ros import ros_env
from test_node_process import start_converter
from test_node_process import stop_cleanly

#: Bound on start-up and discovery, and on the tail of the stream after the publisher ends.
START_TIMEOUT = 30.0
#: Bound on the reply to one parameter request.
REPLY_TIMEOUT = 10.0
#: The input stream: rate (Hz) and duration (s).
RATE = 1000.0
DURATION = 5.0

#: Two values for each runtime parameter, applied in turn; ``quaternion`` stays an output.
VALUES: Dict[str, List[Any]] = {
    'euler_sequence': ['ZYX', 'xyz'],
    'angle_unit': ['deg', 'rad'],
    'quaternion_sign': ['positive_w', 'continuous'],
    'unwrap_euler': [True, False],
    'outputs': [['quaternion', 'euler', 'axis_angle', 'matrix'], ['quaternion']],
    'gimbal_warn_margin_deg': [5.0, 1.0],
    'axis_angle_warn_margin_deg': [2.0, 1.0],
    'norm_tolerance': [1e-3, 1e-6],
    'max_norm_error': [0.2, 0.1],
    'orthonormality_tolerance': [1e-3, 1e-6],
    'max_orthonormality_error': [0.2, 0.1],
    'frame_id': ['elsewhere', ''],
    'diagnostics_period': [0.02, 2.0, 0.01, 0.5, 1.0],
}


def test_every_runtime_parameter_has_values() -> None:
    assert sorted(VALUES) == sorted(RUNTIME_PARAMETERS)


def requests() -> List[List[Parameter]]:
    """Return the requests: each runtime parameter in turn, with diagnostics_period."""
    periods = VALUES['diagnostics_period']
    others = [name for name in RUNTIME_PARAMETERS if name != 'diagnostics_period']
    out = []
    for round_ in range(2):
        for index, name in enumerate(others):
            period = periods[(round_ * len(others) + index) % len(periods)]
            out.append([Parameter(name, value=VALUES[name][round_ % len(VALUES[name])]),
                        Parameter('diagnostics_period', value=period)])
    return out


@pytest.mark.parametrize('executor', EXECUTORS)
def test_parameters_change_under_load(ros_processes: ProcessLauncher, ros_context: Any,
                                      ros_executor: Any, ros_domain: int, tmp_path: Any,
                                      executor: str) -> None:
    total = int(RATE * DURATION)
    process = start_converter(
        ros_processes, '-p', f'executor:={executor}', '-p', 'input_qos:=reliable',
        '-p', f'input_qos_depth:={2 * total}', '-p', f'output_qos_depth:={2 * total}',
        '-p', 'diagnostics_period:=0.05')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    received: List[int] = []
    harness.node.create_subscription(
        QuaternionStamped, '/rot_convert/quaternion',
        lambda msg: received.append(int(msg.header.frame_id)), reliable_qos(2 * total))
    client = AsyncParameterClient(harness.node, '/rot_convert')
    assert harness.spin_until(lambda: client.services_are_ready()), process.output()

    log = tmp_path / 'publisher.log'
    with open(log, 'w') as out:
        publisher = subprocess.Popen(
            python_script('reliability_publisher.py') + [
                '--topic', '/input', '--rate', str(RATE), '--duration', str(DURATION),
                '--keep-all'],
            env=ros_env(ros_domain), stdout=out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        assert wait_for_line(log, 'publishing', START_TIMEOUT, publisher), log.read_text()
        answered = 0
        for parameters in requests():
            future = client.set_parameters(parameters)
            assert harness.spin_until(future.done, REPLY_TIMEOUT), (
                f'no reply to {[p.name for p in parameters]} in {REPLY_TIMEOUT} s '
                f'({answered} answered):\n{process.output()}')
            assert all(r.successful for r in future.result().results), future.result()
            answered += 1
            assert process.popen.poll() is None, process.output()
        publisher.wait(DURATION + START_TIMEOUT)
        sent_lines = [line for line in log.read_text().splitlines()
                      if line.startswith('sent ')]
        assert sent_lines, log.read_text()
        sent = int(sent_lines[-1].split()[1])
        assert sent == total
        assert harness.spin_until(lambda: len(received) >= sent, START_TIMEOUT), (
            f'{len(received)} of {sent} outputs:\n{process.output()}')
        assert sorted(received) == list(range(sent))
        deadline = time.monotonic() + 0.5     # nothing more comes: no duplicates
        harness.spin_until(lambda: time.monotonic() > deadline, 1.0)
        assert len(received) == sent
    finally:
        kill_group(publisher)
    assert 'parameter diagnostics_period changed' in process.output()
    assert 'RCLError' not in process.output(), process.output()
    stop_cleanly(process, signal.SIGINT)
