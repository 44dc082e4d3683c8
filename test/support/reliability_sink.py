"""
Receive a numbered stream of QuaternionStamped outputs and report it (a test helper).

Usage::

    python reliability_sink.py --topic /mh/quaternion --count 500 --timeout 60

It prints ``subscribed`` once its subscription exists, then, when ``--count`` messages
arrived or ``--timeout`` seconds passed, one line ``result {json}`` with the indices it got
(from ``header.frame_id``) and how many values differed from
:func:`reliability_publisher.quaternion_of`. SIGINT and SIGTERM end it early with the
same line.
"""

import argparse
import json
import sys
import time

from reliability_publisher import quaternion_of


def main() -> int:
    """Run the sink; return the exit status."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--topic', required=True)
    parser.add_argument('--count', type=int, required=True)
    parser.add_argument('--timeout', type=float, default=60.0)
    args = parser.parse_args()

    import rclpy
    from helper_node import qos
    from helper_node import start_node
    from geometry_msgs.msg import QuaternionStamped

    node, stop = start_node('reliability_sink')
    indices = []
    bad = []

    def on_message(msg) -> None:
        index = int(msg.header.frame_id)
        indices.append(index)
        q = msg.quaternion
        x, y, z, w = quaternion_of(index)
        if not abs(q.x * x + q.y * y + q.z * z + q.w * w) > 1.0 - 1e-12:
            bad.append(index)

    subscription = node.create_subscription(
        QuaternionStamped, args.topic, on_message,
        qos(10000))
    print('subscribed', flush=True)
    deadline = time.monotonic() + args.timeout
    # Tell the test when a publisher is matched, so that it starts the stream only once
    # the converter's output writer is known (a reliable volatile writer drops what it
    # publishes before it knows a reader).
    while subscription.get_publisher_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.1)
    print(f'matched {subscription.get_publisher_count()}', flush=True)
    try:
        while len(indices) < args.count and time.monotonic() < deadline and not stop:
            rclpy.spin_once(node, timeout_sec=0.1)
    finally:
        print('result ' + json.dumps({'indices': indices, 'bad_values': len(bad)}), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
