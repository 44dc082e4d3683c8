"""
One converter with two inputs, one of them flooded: the other is served as if alone.

The installed converter runs with ``inputs: [flood, steady]``. A publisher sends on ``flood``
at FLOOD_RATE (best effort, about twice what the node converts without loss) for 20 s, and
the node takes less than it is sent, while another sends
``steady`` at 50 Hz reliable. The steady input loses nothing, its outputs arrive within
50 ms of their stamp (the wall time of publication) in 95 % of the messages (the 99th
percentile and the maximum are in the figures: on a shared 2-core machine they are the
scheduler's), and the
parameter services answer within 1 s throughout. The flooding publisher runs at a lower
CPU priority (``nice``), so on a 2-core machine the latency measured is the converter's,
not that of a test process waiting for a core; it still sends more than the converter
takes. Faster still, the flood fills the middleware's transport on this machine and the
reliable input's samples wait for the writer's next heartbeat to be repaired: that is the
middleware's latency, not the executor's. Figures are written to
``log/reliability/fairness.json``.
"""

import signal
import statistics
import time
from typing import List

from support.reliability import proc_stats
from support.reliability import status_values
from support.ros import Harness
from support.ros import reliable_qos
from test_reliability_node import NODE_UP
from test_reliability_node import Publisher
from test_reliability_node import write_figures

SECONDS = 20.0
FLOOD_RATE = 12000.0
STEADY_RATE = 50.0


def test_a_flooded_input_does_not_starve_another(ros_processes, ros_executor, ros_context,
                                                 tmp_path) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import QuaternionStamped
    from rcl_interfaces.srv import GetParameters

    node = ros_processes.start(
        'converter', '--ros-args', '-r', '__node:=fair', '-p', 'inputs:=[flood, steady]',
        '-p', 'flood.input_type:=quaternion', '-p', 'steady.input_type:=quaternion',
        '-p', 'steady.input_qos:=reliable', '-p', 'steady.input_qos_depth:=100',
        '-r', 'flood:=/fair/in/flood',
        '-r', 'steady:=/fair/in/steady')
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    latencies: List[float] = []
    indices: List[int] = []

    def on_steady(msg) -> None:
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        latencies.append(time.time() - stamp)
        indices.append(int(msg.header.frame_id))

    harness.node.create_subscription(
        QuaternionStamped, '/fair/steady/quaternion', on_steady, reliable_qos(1000))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(50))
    client = harness.node.create_client(GetParameters, '/fair/get_parameters')
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    assert client.wait_for_service(timeout_sec=20.0)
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
        harness.spin_until(lambda: len(indices) >= sent, 20.0)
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
    missing = sorted(set(range(sent)) - set(indices))
    assert not missing, ('the steady input lost messages', missing[:3], len(missing),
                         steadied[-1] if steadied else None)
    flooded = [status_values(s) for a in diagnostics for s in a.status
               if s.name == '/fair: flood conversion']
    assert flooded and int(flooded[-1]['converted']) > 0, 'the flood was not converted'
    ordered = sorted(latencies)
    p95 = ordered[int(0.95 * (len(ordered) - 1))]
    p99 = ordered[int(0.99 * (len(ordered) - 1))]
    figures = {
        'steady_sent': sent, 'steady_received': len(indices),
        'flood_sent': flood_sent, 'flood_converted': int(flooded[-1]['converted']),
        'latency_ms_median': round(1e3 * statistics.median(latencies), 2),
        'latency_ms_p95': round(1e3 * p95, 2), 'latency_ms_p99': round(1e3 * p99, 2),
        'latency_ms_max': round(1e3 * ordered[-1], 2),
        'parameter_answer_s_max': round(max(answers), 3), 'converter': cpu}
    write_figures('fairness', figures)
    assert int(flooded[-1]['converted']) < flood_sent, 'the flood was not past what it takes'
    assert p95 < 0.050, figures
    assert max(answers) < 1.0, figures
    assert node.popen.poll() is None and 'Traceback' not in node.output()
