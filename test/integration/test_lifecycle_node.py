"""
Test the installed converter as a managed node, over DDS, through its lifecycle services.

The converter runs in its own process (``install/rot_convert/lib/rot_convert/converter``,
what ``ros2 run`` runs) with ``-p autostart:=false`` or the default ``autostart: true``; the
test calls its ``~/change_state`` and ``~/get_state`` with ``lifecycle_msgs``, as
``ros2 lifecycle`` or a lifecycle manager does, and watches its outputs and ``/diagnostics``:

* every transition and its effect: nothing published before activate or after deactivate,
  the ``inactive`` drops counted, cleanup then a changed read-only parameter used by the next
  configure, shutdown from every state ending the process with status 0;
* a bad value fails configure with the line a bad value at start-up gives, and the node
  stays alive and unconfigured;
* transitions under a 1 kHz input, many times, on every executor: the node stays up, every
  request is answered, and no output is published while the node is inactive.

"Published while inactive" is judged on one clock, the node's: each output's source
timestamp (set by its writer) against the stamps of the node's own ``deactivated`` and
``activated`` log lines (the first said once its inputs stopped, the second before they
start), so the verdict does not depend on how fast the machine is.
"""

from pathlib import Path
import re
import signal
import subprocess
import time
from typing import Any, List, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from lifecycle_msgs.srv import GetState
import pytest
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rot_convert.node.params import EXECUTORS
from support.reliability import kill_group
from support.reliability import python_script
from support.reliability import wait_for_line
from support.ros import conversion_status
from support.ros import diag_values
from support.ros import Harness
from support.ros import ProcessLauncher
from support.ros import reliable_qos
from support.ros import ros_env
from support.ros import RosProcess
from support.ros import run_executable
from support.ros import spin_for
from test_node_process import start_converter

#: Bound on start-up and discovery of a freshly started process, and on a count to arrive.
START_TIMEOUT = 30.0
#: Bound on the reply to one lifecycle or parameter request.
REPLY_TIMEOUT = 10.0
#: Bound on the process's exit after a shutdown transition.
EXIT_TIMEOUT = 10.0
#: Seconds to let outputs that must not come, not come.
QUIET = 0.5
#: Deactivate/activate cycles under load; every CLEANUP_EVERY-th also cleans up and
#: configures again.
CYCLES = 20
LONG_CYCLES = 300
CLEANUP_EVERY = 5

#: The transitions by label (shutdown by label: its id depends on the state).
TRANSITIONS = {'configure': Transition.TRANSITION_CONFIGURE,
               'cleanup': Transition.TRANSITION_CLEANUP,
               'activate': Transition.TRANSITION_ACTIVATE,
               'deactivate': Transition.TRANSITION_DEACTIVATE}

_LOG_LINE = re.compile(r'^\[\w+\] \[(\d+)\.(\d+)\] \[[^\]]*\]: (deactivated|activated):')


class Lifecycle:
    """The lifecycle services of one node, called from a test node; every wait bounded."""

    def __init__(self, harness: Harness, node: str = '/rot_convert') -> None:
        self.harness = harness
        self._change = harness.node.create_client(ChangeState, f'{node}/change_state')
        self._get = harness.node.create_client(GetState, f'{node}/get_state')
        self.answered = 0

    def wait_ready(self, process: RosProcess) -> None:
        assert self.harness.spin_until(
            lambda: self._change.service_is_ready() and self._get.service_is_ready(),
            START_TIMEOUT), process.output()

    def _call(self, client: Any, request: Any) -> Any:
        future = client.call_async(request)
        assert self.harness.spin_until(future.done, REPLY_TIMEOUT), (
            f'no reply in {REPLY_TIMEOUT} s after {self.answered} answered')
        self.answered += 1
        return future.result()

    def change(self, label: str) -> bool:
        """Ask for the transition ``label``; return whether it succeeded."""
        request = ChangeState.Request()
        request.transition.label = label
        request.transition.id = TRANSITIONS.get(label, 0)
        return self._call(self._change, request).success

    def state(self) -> str:
        return self._call(self._get, GetState.Request()).current_state.label


def start_managed(ros_processes: ProcessLauncher, *args: str) -> RosProcess:
    """Start the installed converter with autostart false; wait for it to say so."""
    process = start_converter(ros_processes, '-p', 'autostart:=false', *args)
    assert process.wait_for_output('lifecycle state unconfigured', START_TIMEOUT), (
        process.output())
    return process


def last_status(arrays: List[Any]) -> dict:
    for array in reversed(arrays):
        status = conversion_status(array)
        if status is not None:
            return {'message': status.message, **diag_values(status)}
    return {}


def inactive_windows(output: str) -> List[Tuple[int, int]]:
    """
    Return (from, to) in ns of the node's clock when it was not active.

    From its start to its first ``activated`` line, then from each ``deactivated`` line to
    the next ``activated``.
    """
    windows: List[Tuple[int, int]] = []
    start: Optional[int] = 0
    for line in output.splitlines():
        match = _LOG_LINE.match(line)
        if match is None:
            continue
        stamp = int(match.group(1)) * 1_000_000_000 + int(match.group(2).ljust(9, '0')[:9])
        if match.group(3) == 'deactivated':
            start = stamp
        elif start is not None:
            windows.append((start, stamp))
            start = None
    if start is not None:
        windows.append((start, 2 ** 63))
    return windows


def published_while_inactive(stamps: List[int], output: str) -> List[int]:
    windows = inactive_windows(output)
    return [t for t in stamps if any(lo < t < hi for lo, hi in windows)]


def settled(executor: Any, count: Any, timeout: float = 10.0) -> int:
    """
    Return ``count()`` once it has stayed the same for QUIET seconds (bounded by ``timeout``).

    A warm-up publishes until the first message is counted, so more may still be on their
    way: the count is read when none is.
    """
    import time
    deadline = time.monotonic() + timeout
    value = count()
    while time.monotonic() < deadline:
        spin_for(executor, QUIET)
        again = count()
        if again == value:
            return value
        value = again
    return value


def exits_cleanly(process: RosProcess) -> None:
    status = process.wait(EXIT_TIMEOUT)
    assert status == 0, f'exit status {status}:\n{process.output()}'
    assert 'Traceback' not in process.output(), process.output()


def test_every_transition_over_dds(ros_processes: ProcessLauncher, ros_context: Any,
                                   ros_executor: Any) -> None:
    # Histories deep enough for every burst below: each message is counted, none replaced.
    process = start_managed(ros_processes, '-p', 'input_qos:=reliable',
                            '-p', 'input_qos_depth:=100', '-p', 'diagnostics_period:=0.1')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    lifecycle = Lifecycle(harness)
    publisher = harness.publisher(QuaternionStamped, '/input', reliable_qos(100))
    stamps: List[int] = []
    harness.node.create_subscription(
        QuaternionStamped, '/rot_convert/quaternion',
        lambda msg, info: stamps.append(info['source_timestamp']), reliable_qos())
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    lifecycle.wait_ready(process)

    def publish(n: int) -> None:
        for i in range(n):
            msg = QuaternionStamped()
            msg.header.frame_id = str(i)
            msg.quaternion.w = 1.0
            publisher.publish(msg)

    def dropped() -> int:
        return int(last_status(diagnostics).get('dropped inactive', -1))

    # Unconfigured: no subscription, no outputs, /diagnostics says so.
    assert lifecycle.state() == 'unconfigured'
    assert harness.spin_until(
        lambda: last_status(diagnostics).get('lifecycle state') == 'unconfigured')
    assert harness.node.count_publishers('/rot_convert/quaternion') == 0
    assert harness.node.count_subscribers('/input') == 0

    # Configure: the topics exist, input is dropped and counted, nothing is published.
    assert lifecycle.change('configure') and lifecycle.state() == 'inactive'
    harness.wait_matched()
    # The node's reader may match our writer after it was matched: warm the link up.
    assert harness.repeat_until(lambda: publish(1), lambda: dropped() > 0)
    base = settled(ros_executor, dropped)   # every warm-up message counted, none on its way
    publish(20)
    assert harness.spin_until(lambda: dropped() == base + 20), last_status(diagnostics)
    status = last_status(diagnostics)
    assert status['lifecycle state'] == 'inactive' and status['message'] == 'inactive'
    assert status['received'] == '0'
    spin_for(ros_executor, QUIET)
    assert stamps == []

    # Activate: outputs.
    assert lifecycle.change('activate') and lifecycle.state() == 'active'
    assert harness.repeat_until(lambda: publish(1), lambda: len(stamps) > 0)
    assert harness.spin_until(
        lambda: last_status(diagnostics).get('lifecycle state') == 'active')
    before = len(stamps)
    publish(10)
    assert harness.spin_until(lambda: len(stamps) >= before + 10)

    # Deactivate: nothing published, the drops counted on.
    assert lifecycle.change('deactivate') and lifecycle.state() == 'inactive'
    during = len(stamps)
    base = dropped()
    publish(10)
    assert harness.spin_until(lambda: dropped() == base + 10), last_status(diagnostics)
    spin_for(ros_executor, QUIET)
    assert len(stamps) == during

    # Cleanup, then a read-only parameter changed, then configure uses it.
    assert lifecycle.change('cleanup') and lifecycle.state() == 'unconfigured'
    assert harness.spin_until(
        lambda: harness.node.count_publishers('/rot_convert/quaternion') == 0)
    parameters = AsyncParameterClient(harness.node, '/rot_convert')
    assert harness.spin_until(parameters.services_are_ready)
    for value, accepted in (('rotation', False), ('euler', True)):
        future = parameters.set_parameters([Parameter('input_type', value=value)])
        assert harness.spin_until(future.done, REPLY_TIMEOUT)
        assert future.result().results[0].successful is accepted, future.result()
    assert lifecycle.change('configure')
    assert process.wait_for_output('converting euler (Vector3Stamped) on /input',
                                   START_TIMEOUT), process.output()
    assert harness.spin_until(lambda: [
        info.topic_type for info in harness.node.get_subscriptions_info_by_topic('/input')]
        == ['geometry_msgs/msg/Vector3Stamped'])

    # Shutdown: answered, then the process ends with status 0.
    assert lifecycle.change('shutdown')
    exits_cleanly(process)
    assert published_while_inactive(stamps, process.output()) == []


@pytest.mark.parametrize('state', ['unconfigured', 'inactive', 'active'])
def test_shutdown_from_every_state_exits_0(ros_processes: ProcessLauncher, ros_context: Any,
                                           ros_executor: Any, state: str) -> None:
    process = start_managed(ros_processes)
    lifecycle = Lifecycle(Harness(ros_executor, ros_context, timeout=START_TIMEOUT))
    lifecycle.wait_ready(process)
    for label in {'unconfigured': [], 'inactive': ['configure'],
                  'active': ['configure', 'activate']}[state]:
        assert lifecycle.change(label)
    assert lifecycle.state() == state
    assert lifecycle.change('shutdown')
    exits_cleanly(process)
    assert 'shutting down: lifecycle state finalized' in process.output()


def test_a_bad_value_fails_configure_and_the_node_stays(
        ros_processes: ProcessLauncher, ros_context: Any, ros_executor: Any,
        ros_domain: int) -> None:
    process = start_managed(ros_processes, '-p', 'input_type:=imu',
                            '-p', 'outputs:=[quaternion, imu]')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    lifecycle = Lifecycle(harness)
    parameters = AsyncParameterClient(harness.node, '/rot_convert')
    lifecycle.wait_ready(process)
    assert harness.spin_until(parameters.services_are_ready)

    def set_parameter(name: str, value: Any) -> None:
        future = parameters.set_parameters([Parameter(name, value=value)])
        assert harness.spin_until(future.done, REPLY_TIMEOUT)
        assert future.result().results[0].successful, future.result()

    # Accepted alone; with outputs it cannot run: configure fails, in the start-up line.
    set_parameter('input_type', 'quaternion')
    assert not lifecycle.change('configure')
    line = ('invalid parameter outputs: imu republishes an Imu input, expected input_type '
            'imu, got input_type quaternion')
    assert process.wait_for_output(line, START_TIMEOUT), process.output()
    assert process.popen.poll() is None and lifecycle.state() == 'unconfigured'
    at_start = run_executable('converter', ['--ros-args', '-p', 'input_type:=quaternion',
                                            '-p', 'outputs:=[quaternion, imu]'], ros_domain)
    assert at_start.returncode == 2
    assert at_start.stderr.strip() == f'rot_convert converter: {line}', at_start.stderr
    set_parameter('outputs', ['quaternion'])
    assert lifecycle.change('configure') and lifecycle.state() == 'inactive'
    assert lifecycle.change('shutdown')
    exits_cleanly(process)


def transitions_under_load(ros_processes: ProcessLauncher, ros_context: Any,
                           ros_executor: Any, ros_domain: int, tmp_path: Any, executor: str,
                           cycles: int) -> None:
    """Configure, activate, then deactivate and activate ``cycles`` times under 1 kHz."""
    process = start_managed(ros_processes, '-p', f'executor:={executor}')
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    lifecycle = Lifecycle(harness)
    stamps: List[int] = []
    harness.node.create_subscription(
        QuaternionStamped, '/rot_convert/quaternion',
        lambda data, info: stamps.append(info['source_timestamp']), reliable_qos(), raw=True)
    lifecycle.wait_ready(process)
    log = tmp_path / 'publisher.log'
    with open(log, 'w') as out:
        publisher = subprocess.Popen(
            python_script('reliability_publisher.py') + [
                '--topic', '/input', '--rate', '1000', '--duration', '3600',
                '--qos', 'best_effort'],
            env=ros_env(ros_domain), stdout=out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)
    try:
        assert lifecycle.change('configure') and lifecycle.change('activate')
        assert wait_for_line(log, 'publishing', START_TIMEOUT, publisher), log.read_text()
        assert harness.spin_until(lambda: len(stamps) > 0), process.output()
        for cycle in range(cycles):
            assert lifecycle.change('deactivate'), (cycle, process.output()[-3000:])
            if cycle % CLEANUP_EVERY == CLEANUP_EVERY - 1:
                assert lifecycle.change('cleanup') and lifecycle.change('configure'), cycle
            assert lifecycle.change('activate'), (cycle, process.output()[-3000:])
            assert process.popen.poll() is None, process.output()[-3000:]
        assert lifecycle.state() == 'active'
        after = len(stamps)
        assert harness.spin_until(lambda: len(stamps) > after), 'no output after the cycles'
    finally:
        kill_group(publisher)
    assert lifecycle.answered == 2 + cycles * 2 + 2 * (cycles // CLEANUP_EVERY) + 1
    output = process.output()
    assert len(inactive_windows(output)) == cycles + 1
    assert published_while_inactive(stamps, output) == []
    assert 'Traceback' not in output and '[ERROR]' not in output, output[-3000:]
    process.send_signal(signal.SIGINT)
    exits_cleanly(process)


@pytest.mark.parametrize('executor', EXECUTORS)
def test_transitions_under_load(ros_processes: ProcessLauncher, ros_context: Any,
                                ros_executor: Any, ros_domain: int, tmp_path: Any,
                                executor: str) -> None:
    transitions_under_load(ros_processes, ros_context, ros_executor, ros_domain, tmp_path,
                           executor, CYCLES)


@pytest.mark.long
@pytest.mark.parametrize('executor', EXECUTORS)
def test_transitions_under_load_long(ros_processes: ProcessLauncher, ros_context: Any,
                                     ros_executor: Any, ros_domain: int, tmp_path: Any,
                                     executor: str) -> None:
    transitions_under_load(ros_processes, ros_context, ros_executor, ros_domain, tmp_path,
                           executor, LONG_CYCLES)


def test_the_lifecycle_command_drives_the_converter(ros_processes: ProcessLauncher,
                                                    ros_domain: int) -> None:
    # The wheels-only stand-in for `ros2 lifecycle`, installed beside the converter.
    process = start_managed(ros_processes)

    def command(*args: str) -> Any:
        return run_executable('lifecycle', list(args), ros_domain, timeout=START_TIMEOUT)

    result = command('get', '/rot_convert')
    assert (result.returncode, result.stdout) == (0, 'unconfigured [1]\n'), result.stderr
    result = command('set', '/rot_convert', 'activate')
    assert result.returncode == 1
    assert result.stderr.startswith('Unknown transition requested, available ones are:\n'
                                    '- configure [1]\n'), result.stderr
    result = command('set', '/rot_convert', 'configure')
    assert (result.returncode, result.stdout) == (0, 'Transitioning successful\n'), (
        result.stderr)
    assert process.wait_for_output('converting quaternion ', START_TIMEOUT)
    result = command('list', 'rot_convert')
    assert result.returncode == 0 and '- activate [3]\n' in result.stdout, result.stdout
    result = command('get', '/elsewhere', '--timeout', '1')
    assert result.returncode == 1 and 'no service /elsewhere/get_state in 1 s' in (
        result.stderr)
    result = command('set', '/rot_convert', 'shutdown')
    assert (result.returncode, result.stdout) == (0, 'Transitioning successful\n'), (
        result.stderr)
    exits_cleanly(process)


def test_ctrl_c_ends_the_lifecycle_command_quietly_with_status_130(
        ros_processes: ProcessLauncher) -> None:
    # While it waits for a node that is not there, as a user who gave up waits: once its
    # DDS participant's threads run, rclpy is up and the command is waiting.
    process = ros_processes.start('lifecycle', 'get', '/nobody', '--timeout', '30')
    deadline = time.monotonic() + START_TIMEOUT
    while not dds_threads(process.pid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert dds_threads(process.pid), process.output()
    process.send_signal(signal.SIGINT)
    assert process.wait(10.0) == 130, process.output()
    assert 'Traceback' not in process.output() and 'RCLError' not in process.output(), (
        process.output())


def dds_threads(pid: int) -> List[str]:
    """Return the names of the Fast DDS threads of a process (none before rclpy is up)."""
    names = []
    for task in Path(f'/proc/{pid}/task').glob('*'):
        try:
            name = (task / 'comm').read_text().strip()
        except OSError:
            continue
        if name.startswith('dds.'):
            names.append(name)
    return names
