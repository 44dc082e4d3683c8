"""
Receive the outputs of the system under test, count them and time them.

Subscribes raw (no deserialization: the stamp is read straight from the CDR bytes, so the sink
is as cheap as rclpy allows) to every ``--topic NAME:KIND`` (KIND ``stamped`` for a message
that starts with a std_msgs/Header, ``count`` for one without). Per message it records the
receipt time minus the header stamp. A topic given twice is counted twice, under ``NAME#2``
the second time (the harness's ceiling: three subscriptions to the source). Commands on stdin,
answers as JSON lines on stdout:

- ``reset``: forget everything received so far.
- ``counts``: the number received per topic.
- ``report``: counts, first receipt time per topic (wall clock ns) and the latency
  percentiles (ms) over every stamped topic; ``report raw`` adds every latency (ns), so that
  the reports of several sink processes (one per output topic) can be pooled exactly.
- ``quit``: end the process.
"""

import argparse
from array import array
import json
import sys
import threading
import time
from typing import Callable, Dict, List

import common
import rclpy


class Sink:
    """Hold the counters, one set per topic, replaced whole on reset."""

    def __init__(self, node: object, topics: List[str], best_effort: bool = False) -> None:
        self.node = node
        self.names: List[str] = []
        self.counts: Dict[str, List[int]] = {}
        self.first: Dict[str, List[int]] = {}
        self.latency: Dict[str, array] = {}
        self.subscriptions = []
        qos = common.reliable_qos()
        if best_effort:
            from rclpy.qos import ReliabilityPolicy
            qos.reliability = ReliabilityPolicy.BEST_EFFORT
        for spec in topics:
            topic, _, kind = spec.rpartition(':')
            name = topic
            if name in self.names:
                name = '%s#%d' % (topic, self.names.count(topic) + 1)
            self.names.append(name)
            msg_type = _type_of(topic, kind)
            callback = self._stamped(name) if kind != 'count' else self._counted(name)
            self.subscriptions.append(node.create_subscription(
                msg_type, topic, callback, qos, raw=True))
        self.reset()

    def reset(self) -> None:
        """Start counting afresh."""
        self.counts = {name: [0] for name in self.names}
        self.first = {name: [0] for name in self.names}
        self.latency = {name: array('q') for name in self.names}

    def _stamped(self, name: str) -> Callable[[bytes], None]:
        """Return the callback of a stamped topic."""
        stamp_of = common.stamp_ns_of
        clock = time.time_ns

        def callback(data: bytes) -> None:
            received = clock()
            counter = self.counts[name]
            if not counter[0]:
                self.first[name][0] = received
            counter[0] += 1
            self.latency[name].append(received - stamp_of(data))
        return callback

    def _counted(self, name: str) -> Callable[[bytes], None]:
        """Return the callback of a topic without a header."""
        clock = time.time_ns

        def callback(data: bytes) -> None:
            counter = self.counts[name]
            if not counter[0]:
                self.first[name][0] = clock()
            counter[0] += 1
        return callback

    def report(self, raw: bool = False) -> dict:
        """Return counts, first receipt times, latency percentiles (and every latency)."""
        pooled = sorted(v for values in self.latency.values() for v in values)
        answer = {
            'counts': {name: value[0] for name, value in self.counts.items()},
            'first_ns': {name: value[0] for name, value in self.first.items()},
            'latency_ms': common.percentiles(pooled),
        }
        if raw:
            answer['latency_ns'] = pooled
        return answer


def _type_of(name: str, kind: str) -> type:
    """Return the message type of an output topic, from its kind and its last name."""
    leaf = name.rsplit('/', 1)[-1]
    if kind == 'count':
        from std_msgs.msg import Float64MultiArray
        return Float64MultiArray
    if leaf in ('quaternion', 'out', 'input'):
        from geometry_msgs.msg import QuaternionStamped
        return QuaternionStamped
    if leaf in ('euler', 'axis_angle', 'euler_stddev', 'euler_rate'):
        from geometry_msgs.msg import Vector3Stamped
        return Vector3Stamped
    if leaf == 'quaternions':
        from geometry_msgs.msg import PoseArray
        return PoseArray
    if leaf == 'odometry':
        from nav_msgs.msg import Odometry
        return Odometry
    raise SystemExit('no message type known for topic %r' % name)


def _commands(sink: Sink, executor: object) -> None:
    """Answer commands until ``quit`` or end of input, then shut the context down."""
    try:
        for line in sys.stdin:
            word = line.strip()
            if word == 'reset':
                sink.reset()
                answer: dict = {'reset': True}
            elif word == 'counts':
                answer = {name: value[0] for name, value in sink.counts.items()}
            elif word in ('report', 'report raw'):
                answer = sink.report(raw=word == 'report raw')
            elif word == 'quit':
                break
            elif not word:
                continue
            else:
                answer = {'error': 'unknown command %r' % word}
            print(json.dumps(answer), flush=True)
    finally:
        rclpy.try_shutdown()
        wake = getattr(executor, 'wake', None)
        if wake is not None:
            wake()


def main() -> None:
    """Subscribe and spin until told to quit."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--topic', action='append', required=True, help='NAME:stamped|count')
    parser.add_argument('--executor', choices=('single', 'events'), default='single')
    parser.add_argument('--best-effort', action='store_true',
                        help='best-effort subscriptions (for start-up times; see bench_node)')
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node('bench_sink')
    sink = Sink(node, args.topic, args.best_effort)
    executor = common.make_executor(args.executor)
    reader = threading.Thread(target=_commands, args=(sink, executor), daemon=True)
    reader.start()
    print(json.dumps({'ready': True}), flush=True)
    common.run(node, args.executor, executor)


if __name__ == '__main__':
    main()
