#!/usr/bin/env python3
"""
Split the latency of a steady input under a flood of another into its stages.

The scene of ``test/integration/test_fairness_node.py``: a converter with
``inputs: [flood, steady]``, a best-effort publisher flooding ``flood`` (at a lower CPU
priority) and a reliable one sending ``steady`` at 50 Hz, each message stamped with the wall
time of its publication.
The converter here is the installed node spun by a :class:`ProbeExecutor`, which records,
for every ``steady`` message, what the middleware says of it at the take (its
``source_timestamp`` and ``received_timestamp``) and the wall time after the take and
after the callback (the outputs published). The sink, in this process, records the
output's own timestamps and the time of its callback. Printed (and written as JSON with
``--out``), each stage's median, p95, p99 and max, in ms:

* ``write``: the publisher's stamp to its writer's ``source_timestamp``;
* ``to_node``: that to the converter's ``received_timestamp`` (the transport);
* ``in_node_queue``: reception to the executor's take (the wait for the executor);
* ``callback``: the take to the callback's end (read, convert, publish the outputs);
* ``to_sink``: the output's ``source_timestamp`` to the sink's ``received_timestamp``;
* ``in_sink_queue``: that to the sink's callback;
* ``end_to_end``: the stamp to the sink's callback (what the test measures), and
  ``node_share``: the stamp to the output's ``source_timestamp`` (everything before the
  converter's output left it), both of which the test can measure from outside.

Usage (from the repository root, after ``colcon build``)::

    python bench/probe_fairness.py --seconds 20 --flood-rate 12000 --out log/probe.json

``python bench/probe_fairness.py node <converter arguments>`` is the probed converter.
"""

import argparse
import json
import os
from pathlib import Path
import signal
import struct
import subprocess
import sys
import tempfile
import time
from typing import Any, Dict, List

import common  # noqa: F401 (puts the test helpers on the path)
from support.domain import DomainLock
from support.ros import ros_env

ROOT = Path(__file__).resolve().parents[1]
PUBLISHER = ROOT / 'test' / 'support' / 'reliability_publisher.py'
_HEAD = struct.Struct('<4xiII')
STAGES = ('write', 'to_node', 'in_node_queue', 'callback', 'to_sink', 'in_sink_queue',
          'node_share', 'end_to_end')


def header_of(data: bytes) -> tuple:
    """Return (stamp in ns, index in frame_id) of a serialized QuaternionStamped."""
    sec, nanosec, length = _HEAD.unpack_from(data)
    return sec * 1_000_000_000 + nanosec, int(data[16:15 + length])


def run_node(argv: List[str]) -> None:
    """Run the converter with a WaitSetExecutor that records the steady input's stages."""
    from rot_convert.node import runtime
    from rot_convert.node.converter import ConverterNode
    from rot_convert.node.executor import WaitSetExecutor

    out = os.environ['PROBE_OUT']
    topic = os.environ.get('PROBE_TOPIC', 'steady')
    records: List[tuple] = []

    class ProbeExecutor(WaitSetExecutor):
        """The node's executor, with the take and callback of one input wrapped."""

        def _gather(self) -> None:
            super()._gather()
            wrapped = []
            for take, handle, msg_type, raw, callback, limit in self._subscriptions:
                if handle.get_topic_name().endswith('/' + topic):
                    take, callback = self._wrap(take, callback)
                wrapped.append((take, handle, msg_type, raw, callback, limit))
            self._subscriptions = wrapped

        @staticmethod
        def _wrap(take: Any, callback: Any) -> tuple:
            pending: List[tuple] = []

            def probed_take(msg_type: Any, raw: bool) -> Any:
                taken = take(msg_type, raw)
                if taken is not None:
                    info = taken[1]
                    pending.append((info['source_timestamp'], info['received_timestamp'],
                                    time.time_ns()))
                return taken

            def probed_callback(data: bytes) -> None:
                callback(data)
                stamp, index = header_of(data)
                records.append((index, stamp) + pending.pop() + (time.time_ns(),))
            return probed_take, probed_callback

    runtime.WaitSetExecutor = ProbeExecutor
    try:
        runtime.spin_node(ConverterNode, argv)
    finally:
        with open(out, 'w') as handle:
            json.dump(records, handle)


def stats(values: List[int]) -> Dict[str, float]:
    """Return median, p95, p99 and max of ns values, in ms."""
    ordered = sorted(values)
    last = len(ordered) - 1
    return {name: round(ordered[int(q * last)] / 1e6, 2)
            for name, q in (('median', 0.5), ('p95', 0.95), ('p99', 0.99), ('max', 1.0))}


def publisher(env: dict, log: Path, topic: str, rate: float, seconds: float, nice: int,
              qos: str, extra: List[str]) -> subprocess.Popen:
    """Start the tests' numbered-stream publisher."""
    args = (['nice', '-n', str(nice)] if nice else []) + [
        sys.executable, str(PUBLISHER), '--topic', topic, '--rate', str(rate),
        '--duration', str(seconds), '--qos', qos] + extra
    return subprocess.Popen(args, env=env, stdout=open(log, 'w'), stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def wait_line(log: Path, text: str, timeout: float) -> None:
    """Wait for ``text`` in a child's log, or fail."""
    deadline = time.monotonic() + timeout
    while text not in log.read_text(errors='replace'):
        if time.monotonic() > deadline:
            raise SystemExit(f'no {text!r} in {log}: {log.read_text(errors="replace")}')
        time.sleep(0.05)


def stop(popen: subprocess.Popen, sig: int = signal.SIGINT) -> None:
    """Signal a child's process group and reap it (SIGKILL after 10 s)."""
    try:
        os.killpg(popen.pid, sig)
        popen.wait(10)
    except ProcessLookupError:
        return
    except subprocess.TimeoutExpired:
        os.killpg(popen.pid, signal.SIGKILL)
        popen.wait(10)


def main() -> int:
    """Run the scene once; print the stages."""
    if sys.argv[1:2] == ['node']:
        run_node(sys.argv[:1] + sys.argv[2:])
        return 0
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--seconds', type=float, default=20.0)
    parser.add_argument('--flood-rate', type=float, default=12000.0)
    parser.add_argument('--flood-nice', type=int, default=10)
    parser.add_argument('--flood-depth', type=int, default=10,
                        help="the flood input's history depth (the node's default: 10)")
    parser.add_argument('--out', help='write the figures as JSON here')
    args = parser.parse_args()

    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from geometry_msgs.msg import QuaternionStamped

    lock = DomainLock()
    env = ros_env(lock.domain_id)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    work = Path(tempfile.mkdtemp(prefix='probe_fairness_'))
    node_env = dict(env, PROBE_OUT=str(work / 'node.json'))
    node = subprocess.Popen(
        [sys.executable, __file__, 'node', '--ros-args', '-r', '__node:=fair',
         '-p', 'inputs:=[flood, steady]', '-p', 'flood.input_type:=quaternion',
         '-p', 'steady.input_type:=quaternion', '-p', 'steady.input_qos:=reliable',
         '-p', 'steady.input_qos_depth:=100',
         '-p', f'flood.input_qos_depth:={args.flood_depth}', '-r', 'flood:=/fair/in/flood',
         '-r', 'steady:=/fair/in/steady'],
        env=node_env, stdout=open(work / 'node.log', 'w'), stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL, start_new_session=True)
    rclpy.init()
    sink = rclpy.create_node('probe_fairness_sink')
    executor = SingleThreadedExecutor()
    executor.add_node(sink)
    outputs: Dict[int, tuple] = {}

    def on_output(data: bytes, info: Dict[str, int]) -> None:
        now = time.time_ns()
        outputs[header_of(data)[1]] = (info['source_timestamp'], info['received_timestamp'],
                                       now)

    sink.create_subscription(QuaternionStamped, '/fair/steady/quaternion', on_output,
                             QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE),
                             raw=True)
    children = [node]
    try:
        wait_line(work / 'node.log', 'converting', 30.0)
        flood = publisher(env, work / 'flood.log', '/fair/in/flood', args.flood_rate,
                          args.seconds + 2.0, args.flood_nice, 'best_effort', [])
        children.append(flood)
        wait_line(work / 'flood.log', 'publishing', 30.0)
        steady = publisher(env, work / 'steady.log', '/fair/in/steady', 50.0, args.seconds,
                           0, 'reliable', ['--stamp-wall'])
        children.append(steady)
        deadline = time.monotonic() + args.seconds + 60.0
        while steady.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        sent = int((work / 'steady.log').read_text().split('sent ')[1].split()[0])
        deadline = time.monotonic() + 10.0
        while len(outputs) < sent and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        stop(flood)
        stop(node)
        load = [round(value, 2) for value in os.getloadavg()]
    finally:
        for child in children:
            stop(child, signal.SIGKILL)
        executor.shutdown()
        sink.destroy_node()
        rclpy.try_shutdown()
        lock.release()
    stages: Dict[str, List[int]] = {name: [] for name in STAGES}
    for index, stamp, src_in, recv_in, take, done in json.load(open(work / 'node.json')):
        if index not in outputs:
            continue
        src_out, recv_out, called = outputs[index]
        for name, value in zip(STAGES, (
                src_in - stamp, recv_in - src_in, take - recv_in, done - take,
                recv_out - src_out, called - recv_out, src_out - stamp, called - stamp)):
            stages[name].append(value)
    figures = {'steady_sent': sent, 'steady_received': len(outputs),
               'flood_rate': args.flood_rate, 'flood_nice': args.flood_nice,
               'flood_depth': args.flood_depth, 'load_average': load,
               'stages_ms': {name: stats(values) for name, values in stages.items() if values}}
    print(f'steady: {sent} sent, {len(outputs)} received; flood {args.flood_rate:.0f} Hz '
          f'at nice {args.flood_nice}, depth {args.flood_depth}; load average {load}')
    print('%-14s %8s %8s %8s %8s  (ms)' % ('stage', 'median', 'p95', 'p99', 'max'))
    for name, row in figures['stages_ms'].items():
        print('%-14s %8.2f %8.2f %8.2f %8.2f' % (name, row['median'], row['p95'], row['p99'],
                                                 row['max']))
    if args.out:
        Path(args.out).write_text(json.dumps(figures, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
