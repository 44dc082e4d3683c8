"""
Be the bare rclpy node of the start-up and memory comparison.

Imports rclpy and geometry_msgs, creates a node and a QuaternionStamped publisher with the
benchmark's QoS, and publishes at once; prints the wall-clock time of that first publish as
``{"first_publish_ns": ...}``, then keeps publishing at 200 Hz (so that a sink can time its
first delivered message, discovery included) and spinning until SIGINT, so that its peak RSS
can be read from /proc like the converter's.
"""

import json
import time

# The time to first publish is taken inside the process, so nothing precedes these imports.
import common  # noqa: I100
from geometry_msgs.msg import QuaternionStamped
import rclpy


def main() -> None:
    """Publish once as early as possible, then at 200 Hz."""
    rclpy.init()
    node = rclpy.create_node('bench_bare')
    publisher = node.create_publisher(QuaternionStamped, '~/out', common.reliable_qos())
    msg = QuaternionStamped()
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
    publisher.publish(msg)
    print(json.dumps({'first_publish_ns': time.time_ns()}), flush=True)

    def tick() -> None:
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(time.time_ns(), 1_000_000_000)
        publisher.publish(msg)

    node.create_timer(0.005, tick)
    common.run(node, 'single')


if __name__ == '__main__':
    main()
