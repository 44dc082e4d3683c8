"""
One converter with two inputs, one of them flooded: the other is served as if alone.

The installed converter runs with ``inputs: [flood, steady]``. A publisher sends on ``flood``
at FLOOD_RATE (best effort, about twice what the node converts without loss) for 20 s, and
the node takes less than it is sent, while another sends ``steady`` at 50 Hz reliable,
each message stamped with the wall time of its publication. The flooding publisher runs at
a lower CPU priority (``nice``), so that on a 2-core machine it still sends more than the
node takes and mostly yields its core when the node or the test wakes.

Bounded in both variants: the steady input loses nothing, and the parameter services
answer within 1 s throughout. The latency of a steady message is measured from outside, from
the middleware's timestamps at the test's subscription, in two parts:

* the node's share: the stamp to the output's ``source_timestamp`` (when the converter
  published it): the publisher's write, the transport to the node, the wait for the node's
  executor and the conversion;
* end to end: the stamp to the output's ``received_timestamp`` at the test's reader, which
  adds the transport from the node. The wait for the test's own executor (rclpy's, in
  Python, on a core the flood's publisher competes for) comes after that and is not the
  node's: it is in the figures (``test_callback``), not bounded.

``make test`` (CI, a 2-core machine that other work loads) bounds the 99th percentile of
both parts by 50 ms: there a message now and then waits for a core while other processes
run, which is the scheduler's latency, not the node's. The long variant (``make test-long``,
a quiet machine) bounds every message, end to end, by 50 ms. Both write their figures
(median, p95, p99 and max of each part) to ``log/reliability/<test>.json``. The bounds
hold from the second second of the stream on (:data:`WARM_UP`): the first sample of a
new reliable writer can wait for discovery to finish on the node's side (a run saw 137 ms
for message 0 and at most 7 ms after it); those messages must still arrive.
``bench/probe_fairness.py`` splits the node's share further, inside the node.
"""

import signal
import statistics
import time
from typing import Dict, List

import pytest
from support.reliability import proc_stats
from support.reliability import status_values
from support.ros import Harness
from support.ros import reliable_qos
from support.ros import shm_ports
from test_reliability_node import NODE_UP
from test_reliability_node import Publisher
from test_reliability_node import write_figures

SECONDS = 20.0
FLOOD_RATE = 12000.0
STEADY_RATE = 50.0
BOUND = 0.050
#: The first steady messages, whose latency may be the discovery's (not bounded).
WARM_UP = 50


def latency_figures(name: str, seconds: List[float]) -> Dict[str, float]:
    """Return the median, p95, p99 and max of latencies in s, in ms, keyed ``name_...``."""
    ordered = sorted(seconds)
    last = len(ordered) - 1
    return {f'{name}_ms_{key}': round(1e3 * value, 2) for key, value in (
        ('median', statistics.median(ordered)), ('p95', ordered[int(0.95 * last)]),
        ('p99', ordered[int(0.99 * last)]), ('max', ordered[-1]))}


def flood_one_input(ros_processes, ros_executor, ros_context, tmp_path) -> tuple:
    """
    Run the scene once; check what both variants bound; return the figures and latencies.

    The latencies are ``(node's share, end to end)`` of each steady message, in seconds.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import QuaternionStamped
    from rcl_interfaces.srv import GetParameters
    from rclpy.event_handler import SubscriptionEventCallbacks

    node = ros_processes.start(
        'converter', '--ros-args', '-r', '__node:=fair', '-p', 'inputs:=[flood, steady]',
        '-p', 'flood.input_type:=quaternion', '-p', 'steady.input_type:=quaternion',
        '-p', 'steady.input_qos:=reliable', '-p', 'steady.input_qos_depth:=100',
        '-p', 'output_qos_depth:=1000', '-r', 'flood:=/fair/in/flood',
        '-r', 'steady:=/fair/in/steady')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    arrivals: Dict[int, tuple] = {}

    def on_steady(msg, info) -> None:
        now = time.time_ns()
        stamp = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        arrivals[int(msg.header.frame_id)] = (
            1e-9 * (info['source_timestamp'] - stamp),
            1e-9 * (info['received_timestamp'] - stamp), 1e-9 * (now - stamp))

    lost = []
    harness.node.create_subscription(
        QuaternionStamped, '/fair/steady/quaternion', on_steady, reliable_qos(1000),
        event_callbacks=SubscriptionEventCallbacks(
            message_lost=lambda event: lost.append(event.total_count_change)))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(50))
    client = harness.node.create_client(GetParameters, '/fair/get_parameters')
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    assert client.wait_for_service(timeout_sec=20.0)
    ports = shm_ports(node.pid)
    flood = Publisher(ros_processes.domain_id, tmp_path / 'flood.log', '/fair/in/flood',
                      FLOOD_RATE, SECONDS + 2.0, keep_all=False, qos='best_effort', nice=10)
    steady = None
    answers: List[float] = []
    try:
        flood.wait_publishing()
        steady = Publisher(ros_processes.domain_id, tmp_path / 'steady.log',
                           '/fair/in/steady', STEADY_RATE, SECONDS, extra=['--stamp-wall'])
        steady.wait_publishing()
        started = time.monotonic()
        while time.monotonic() < started + SECONDS:
            asked = time.monotonic()
            future = client.call_async(GetParameters.Request(names=['steady.euler_sequence']))
            assert harness.spin_until(future.done, 5.0), 'get_parameters did not answer'
            answers.append(time.monotonic() - asked)
            assert future.result().values[0].string_value == 'xyz'
            harness.spin_until(lambda: False, max(0.0, asked + 1.0 - time.monotonic()))
        assert steady.popen.wait(30) == 0, steady.output()
        sent = steady.sent()
        harness.spin_until(lambda: len(arrivals) >= sent, 20.0)
        cpu = proc_stats(node.popen.pid)
        flood.kill(signal.SIGINT)       # it prints its count on SIGINT
        flood_sent = flood.sent()
    finally:
        flood.kill()
        if steady is not None:
            steady.kill()
    assert sent >= 0.9 * STEADY_RATE * SECONDS
    steadied = [status_values(s) for a in diagnostics for s in a.status
                if s.name == '/fair: steady conversion']
    missing = sorted(set(range(sent)) - set(arrivals))
    assert not missing, ('steady outputs missing at the test', missing[:3], len(missing),
                         'reported lost at the test', sum(lost), 'the node',
                         steadied[-1] if steadied else None)
    flooded = [status_values(s) for a in diagnostics for s in a.status
               if s.name == '/fair: flood conversion']
    assert flooded and int(flooded[-1]['converted']) > 0, 'the flood was not converted'
    measured = range(WARM_UP, sent)
    shares = [arrivals[index][0] for index in measured]
    ends = [arrivals[index][1] for index in measured]
    called = [arrivals[index][2] for index in measured]
    figures = {
        'steady_sent': sent, 'steady_received': len(arrivals),
        'flood_sent': flood_sent, 'flood_converted': int(flooded[-1]['converted']),
        **latency_figures('node_share', shares), **latency_figures('latency', ends),
        'over_bound_end_to_end': sum(1 for value in ends if value >= BOUND),
        **latency_figures('test_callback', called),
        'warm_up_latency_ms_max': round(1e3 * max(arrivals[i][1] for i in range(WARM_UP)), 2),
        'parameter_answer_s_max': round(max(answers), 3), 'converter': cpu,
        'converter_shm_ports_bytes': ports}
    assert int(flooded[-1]['converted']) < flood_sent, ('the flood was not past what it takes',
                                                        figures)
    assert max(answers) < 1.0, figures
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    return figures, shares, ends


def test_a_flooded_input_does_not_starve_another(ros_processes, ros_executor, ros_context,
                                                 tmp_path) -> None:
    figures = flood_one_input(ros_processes, ros_executor, ros_context, tmp_path)[0]
    write_figures('fairness', figures)
    assert figures['node_share_ms_p99'] < 1e3 * BOUND, figures
    assert figures['latency_ms_p99'] < 1e3 * BOUND, figures


@pytest.mark.long
def test_a_flooded_input_does_not_starve_another_long(ros_processes, ros_executor,
                                                      ros_context, tmp_path) -> None:
    figures, shares, ends = flood_one_input(ros_processes, ros_executor, ros_context, tmp_path)
    write_figures('fairness_long', figures)
    late = [(WARM_UP + index, round(1e3 * value, 1), round(1e3 * share, 1))
            for index, (share, value) in enumerate(zip(shares, ends)) if value >= BOUND]
    assert not late, ('steady messages over 50 ms end to end (index, ms, the ms of it until '
                      'the node published the output)', late[:10], figures)
