"""
Fuzz the installed ``converter`` over DDS with random, truncated and bit-flipped payloads.

Each payload is published raw (``publisher.publish(bytes)`` on a publisher of the input
type) on a reliable link to the node's input. Every one must be counted (received on
``/diagnostics`` equals sent, other encodings included), the damaged ones
rejected as ``malformed`` or converted as rclpy reads them, the node must stay alive and end
cleanly on SIGINT, and its resident memory must stay flat from round to round.
"""

import random
import signal
import time
from typing import Any, Dict, List

from diagnostic_msgs.msg import DiagnosticArray
import pytest
from rot_convert.cdr.inputs import INPUTS
from support.raw_path import big_endian_quaternion
from support.raw_path import mutations
from support.raw_path import valid_payload
from support.ros import Harness
from support.ros import ProcessLauncher
from support.ros import reliable_qos

ROUNDS = 6
PER_ROUND = 300         # valid payloads per round, each with its 5 damaged variants
#: Resident memory the node may gain from the end of the first round to the last, and from
#: the end of the second (allocator pools warmed up) to the last.
RSS_GROWTH_KIB = 3 * 1024
#: Payloads the test lets the node fall behind by (its input depth is 2000).
MAX_BEHIND = 300
RSS_WARM_GROWTH_KIB = 1024


def rss_kib(pid: int) -> int:
    """Return the resident set size of a process (VmRSS, KiB)."""
    with open(f'/proc/{pid}/status') as handle:
        for line in handle:
            if line.startswith('VmRSS:'):
                return int(line.split()[1])
    raise AssertionError(f'no VmRSS for {pid}')


def last_values(diagnostics: List[Any]) -> Dict[str, str]:
    """Return the key/values of the newest conversion status on /diagnostics."""
    for array in reversed(diagnostics):
        for status in array.status:
            if status.name.endswith(': conversion'):
                return {kv.key: kv.value for kv in status.values}
    return {}


@pytest.mark.parametrize('input_type', ['quaternion', 'odometry', 'matrix', 'magnetic_field'])
def test_fuzzed_payloads_are_all_counted(ros_processes: ProcessLauncher, ros_context: Any,
                                         ros_executor: Any, input_type: str) -> None:
    node = ros_processes.start(
        'converter', '--ros-args', '-p', f'input_type:={input_type}',
        '-p', 'input_qos:=reliable', '-p', 'input_qos_depth:=2000',
        '-p', 'diagnostics_period:=0.1')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    publisher = harness.publisher(INPUTS[input_type].msg_type, '/input',
                                  reliable_qos(2000))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    rng = random.Random(f'dds {input_type}')
    sent = 0
    rss = []
    for _ in range(ROUNDS):
        for index in range(PER_ROUND):
            payload = valid_payload(input_type, rng.choice(('', 'map', 'x' * rng.randrange(300))))
            batch = [payload, *mutations(payload, rng)]
            if input_type == 'quaternion' and index % 50 == 0:
                batch.append(big_endian_quaternion(1, 2, b'be', (0.0, 0.0, 0.0, 1.0)))
            for data in batch:
                if not data:
                    # An empty payload never reaches the node over Fast DDS, and nothing
                    # published after it on the reliable link either (the link stalls);
                    # the node's reading of b'' is tested without DDS (test_raw_path).
                    continue
                publisher.publish(data)
                sent += 1
            if index % 20 == 0:
                harness.spin_until(lambda: False, 0.005)
            if index % 100 == 99:
                # Let the node catch up: how far it falls behind depends on the machine's
                # load, and the middleware keeps the buffers of the deepest queue it held.
                assert harness.spin_until(lambda: int(last_values(diagnostics).get(
                    'received', 0)) >= sent - MAX_BEHIND), last_values(diagnostics)
        assert harness.spin_until(
            lambda: last_values(diagnostics).get('received') == str(sent)), (
            f'received {last_values(diagnostics).get("received")} of {sent}:\n'
            f'alive: {node.popen.poll() is None}\n{node.output()[-3000:]}')
        assert node.popen.poll() is None, node.output()
        rss.append(rss_kib(node.pid))
    values = last_values(diagnostics)
    assert int(values['received']) == sent
    assert int(values['converted']) >= ROUNDS * PER_ROUND
    assert int(values['rejected malformed']) >= ROUNDS * PER_ROUND
    print(f'{input_type}: sent {sent}, RSS by round (KiB): {rss}')
    assert rss[-1] - rss[0] <= RSS_GROWTH_KIB, f'RSS by round (KiB): {rss}'
    assert rss[-1] - rss[1] <= RSS_WARM_GROWTH_KIB, f'RSS by round (KiB): {rss}'
    start = time.monotonic()
    node.send_signal(signal.SIGINT)
    assert node.wait(5.0) == 0, node.output()
    assert time.monotonic() - start < 5.0
    assert 'Traceback' not in node.output(), node.output()[-3000:]
