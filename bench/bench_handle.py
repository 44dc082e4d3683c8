"""
Time what ``with handle:`` would add to the node's per-message calls into rclpy.

Not a test: it prints a table. Run it from the repository root:

    .venv/bin/python bench/bench_handle.py

rclpy's ``Publisher.publish`` takes the publisher's handle (``with self.handle:``) around
``publish_raw``; the converter calls ``publish_raw`` and ``take_message`` on the handle
directly. Rows, in microseconds of this thread's CPU time per call (best of five passes of
100 000 calls, the rows taking turns): ``publish_raw`` of a QuaternionStamped with no
subscriber, with and without the handle taken; ``take_message`` of an empty subscription,
with and without it; and the ``with handle:`` alone. A converted message of the default
three outputs costs one take and three publishes.
"""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from common import lock_domain  # noqa: E402, I100

#: Calls per pass.
CALLS = 100_000

#: Passes of each row; the least CPU time of them is shown.
PASSES = 5


def main() -> None:
    """Print the table."""
    import rclpy
    from rclpy.context import Context
    from rclpy.serialization import serialize_message
    from geometry_msgs.msg import QuaternionStamped

    domain, lock = lock_domain()
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = Context()
    rclpy.init(context=context, domain_id=domain)
    node = rclpy.create_node('bench_handle', context=context)
    try:
        publisher = node.create_publisher(QuaternionStamped, 'bench_handle', 10)
        subscription = node.create_subscription(
            QuaternionStamped, 'bench_handle_empty', lambda _: None, 10, raw=True)
        payload = serialize_message(QuaternionStamped())
        out, into = publisher.handle, subscription.handle
        publish, take = out.publish_raw, into.take_message

        def publish_plain() -> None:
            for _ in range(CALLS):
                publish(payload)

        def publish_held() -> None:
            for _ in range(CALLS):
                with out:
                    publish(payload)

        def take_plain() -> None:
            for _ in range(CALLS):
                take(QuaternionStamped, True)

        def take_held() -> None:
            for _ in range(CALLS):
                with into:
                    take(QuaternionStamped, True)

        def held_alone() -> None:
            for _ in range(CALLS):
                with out:
                    pass

        rows = {'publish_raw': publish_plain, 'with handle: publish_raw': publish_held,
                'take_message (empty)': take_plain,
                'with handle: take_message (empty)': take_held, 'with handle: alone': held_alone}
        best = dict.fromkeys(rows, float('inf'))
        for _ in range(PASSES):
            for name, row in rows.items():
                start = time.thread_time()
                row()
                best[name] = min(best[name], (time.thread_time() - start) / CALLS)
        for name, seconds in best.items():
            print(f'{name:<36}{seconds * 1e6:8.3f} us')
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        lock.release()


if __name__ == '__main__':
    main()
