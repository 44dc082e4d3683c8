"""
Publish a numbered stream of QuaternionStamped messages at a fixed rate (a test helper).

Each message's ``header.frame_id`` is its index, so a sink can tell lost, duplicated and
reordered messages apart. Usage::

    python reliability_publisher.py --topic /load/input --rate 1000 --duration 60 \
        [--start 0] [--qos reliable|best_effort] [--depth 1000] [--keep-all] [--stamp-wall]

It waits (bounded) for a subscriber, prints ``publishing`` and, at the end, ``sent N``.
SIGINT and SIGTERM end it early, still printing ``sent N``. The rotation of message ``i``
is :func:`quaternion_of` ``(i)``, so a sink can check every value. With ``--stamp-wall`` the
header stamp is the wall time of publication (a sink on the same machine measures latency),
and the rate 0 publishes as fast as it can.
"""

import argparse
import math
import sys
import time


def quaternion_of(index: int) -> tuple:
    """Return the (x, y, z, w) unit quaternion of message ``index`` (a slow tumble)."""
    angle = 0.001 * index
    half = 0.5 * math.fmod(angle, 2.0 * math.pi)
    ax, ay, az = math.cos(0.37 * angle), math.sin(0.37 * angle), 0.5
    n = math.sqrt(ax * ax + ay * ay + az * az)
    s = math.sin(half) / n
    return (ax * s, ay * s, az * s, math.cos(half))


def main() -> int:
    """Run the publisher; return the exit status."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--topic', required=True)
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--duration', type=float, default=10.0)
    parser.add_argument('--start', type=int, default=0)
    parser.add_argument('--qos', default='reliable', choices=('reliable', 'best_effort'))
    parser.add_argument('--depth', type=int, default=1000)
    parser.add_argument('--keep-all', action='store_true')
    parser.add_argument('--match-timeout', type=float, default=20.0)
    parser.add_argument('--stamp-wall', action='store_true')
    args = parser.parse_args()

    import rclpy
    from helper_node import qos
    from helper_node import start_node
    from geometry_msgs.msg import QuaternionStamped

    node, stop = start_node('reliability_publisher')
    publisher = node.create_publisher(QuaternionStamped, args.topic, qos(
        args.depth, args.qos == 'reliable', args.keep_all))
    sent = 0
    try:
        deadline = time.monotonic() + args.match_timeout
        while publisher.get_subscription_count() == 0 and not stop:
            if time.monotonic() > deadline:
                print('no subscriber', flush=True)
                return 3
            time.sleep(0.01)
        time.sleep(0.2)   # let the subscriber's side of discovery finish as well
        print('publishing', flush=True)
        period = 1.0 / args.rate if args.rate > 0.0 else 0.0
        total = int(round(args.rate * args.duration)) if period else None
        start = time.monotonic()
        end = start + args.duration
        msg = QuaternionStamped()
        while (sent < total if total is not None else time.monotonic() < end) and not stop:
            due = start + sent * period
            delay = due - time.monotonic()
            if delay > 0.0:
                time.sleep(delay)
            index = args.start + sent
            msg.header.frame_id = str(index)
            if args.stamp_wall:
                now = time.time_ns()
                msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(now, 1_000_000_000)
            else:
                msg.header.stamp.sec = index // 1000
                msg.header.stamp.nanosec = (index % 1000) * 1_000_000
            q = msg.quaternion
            q.x, q.y, q.z, q.w = quaternion_of(index)
            publisher.publish(msg)
            sent += 1
        # Give reliable delivery of the tail a moment before the writer goes away.
        time.sleep(0.5)
    finally:
        print(f'sent {sent}', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
