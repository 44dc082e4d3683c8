"""
Receive the ``~/quaternion`` outputs of a numbered, wall-clock-stamped stream (a test helper).

Usage::

    python overload_sink.py --topic /ov/quaternion --seconds 60

It prints ``subscribed``, then after ``--seconds`` (or SIGINT / SIGTERM) one line
``result {json}``: the indices received (from ``header.frame_id``) and, per second of
reception: the count, the median and largest latency (reception minus the stamp), the
largest of its three parts, read from the middleware's timestamps: the node's share (the
stamp to the output's ``source_timestamp``: the input's transport, the wait in the node's
input history, the conversion), the output's transport (to the sink's ``received_timestamp``,
a sample dropped in a full shared-memory port and sent again included) and the wait in the
sink's own history; and the largest delivery latency (the stamp to ``received_timestamp``:
the first two parts, what the node and the middleware took). Its
history (2000: a quarter of a second at the calm rate) rides out a scheduling stall of this
process without dropping outputs, and adds at most that to the latency it measures. It has
to keep up with the converter at its lossless rate (up to 16,000 outputs a second here): the
subscription is raw, a message costs one append of its bytes and its reception time (the
header is read after the run), and the node is spun by the converter's WaitSetExecutor.
"""

import argparse
import gc
import json
import statistics
import struct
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
    from helper_node import qos
    from helper_node import start_node
    from geometry_msgs.msg import QuaternionStamped
    from rot_convert.node.executor import WaitSetExecutor

    # Every output becomes a tuple and a dict kept to the end: millions of objects that the
    # cyclic garbage collector walks in each full collection, a pause that grows with them
    # (0.4 s, then 1.0 s, then 1.1 s in a 5-minute run) and outlasts the history above. No
    # cycle is ever made here, so the collector is off.
    gc.disable()
    node, stop = start_node('overload_sink')
    indices: List[int] = []
    latencies: Dict[int, List[tuple]] = {}
    start = time.time()

    received = []
    clock = time.time

    def on_message(data: bytes, info: dict) -> None:
        received.append((clock(), data, info))

    node.create_subscription(
        QuaternionStamped, args.topic, on_message,
        qos(2000), raw=True)
    executor = WaitSetExecutor(context=node.context)
    executor.add_node(node)
    print('subscribed', flush=True)
    deadline = time.monotonic() + args.seconds
    head = struct.Struct('<iII').unpack_from       # stamp sec, nanosec; frame_id length
    try:
        while time.monotonic() < deadline and not stop:
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown()
        for now, data, info in received:
            sec, nanosec, length = head(data, 4)
            frame_id = data[16:16 + length - 1].decode()
            indices.append(int(frame_id))
            stamp = sec + nanosec * 1e-9
            written, arrived = info['source_timestamp'] * 1e-9, info['received_timestamp'] * 1e-9
            latencies.setdefault(int(now - start), []).append(
                (now - stamp, written - stamp, arrived - written, now - arrived,
                 arrived - stamp))
        seconds = {str(t): [len(v), round(statistics.median(x[0] for x in v), 4)] + [
            round(max(x[k] for x in v), 4) for k in range(5)]
            for t, v in sorted(latencies.items())}
        print('result ' + json.dumps({'start': start, 'indices': indices,
                                      'seconds': seconds}), flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
