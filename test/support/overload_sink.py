"""
Receive the ``~/quaternion`` outputs of a numbered, wall-clock-stamped stream (a test helper).

Usage::

    python overload_sink.py --topic /ov/quaternion --seconds 60

It prints ``subscribed``, then after ``--seconds`` (or SIGINT / SIGTERM) one line
``result {json}``: the indices received (from ``header.frame_id``) and, per second of
reception, the count and the median and largest latency (reception minus the stamp). Its
history is shallow (100), so a sink that falls behind drops outputs rather than adding its
own queueing to the latency it measures.
"""

import argparse
import json
import signal
import statistics
import sys
import time
from typing import Dict, List


def main() -> int:
    """Run the sink; return the exit status."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--topic', required=True)
    parser.add_argument('--seconds', type=float, required=True)
    args = parser.parse_args()

    import rclpy
    from geometry_msgs.msg import QuaternionStamped
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions

    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('overload_sink')
    indices: List[int] = []
    latencies: Dict[int, List[float]] = {}
    start = time.time()

    received = []

    def on_message(msg: QuaternionStamped) -> None:
        received.append((time.time(), msg.header.frame_id, msg.header.stamp.sec,
                         msg.header.stamp.nanosec))

    node.create_subscription(
        QuaternionStamped, args.topic, on_message,
        QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))
    print('subscribed', flush=True)
    deadline = time.monotonic() + args.seconds
    try:
        while time.monotonic() < deadline and not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        for now, frame_id, sec, nanosec in received:
            indices.append(int(frame_id))
            latencies.setdefault(int(now - start), []).append(now - sec - nanosec * 1e-9)
        seconds = {str(t): [len(v), round(statistics.median(v), 4), round(max(v), 4)]
                   for t, v in sorted(latencies.items())}
        print('result ' + json.dumps({'start': start, 'indices': indices,
                                      'seconds': seconds}), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
