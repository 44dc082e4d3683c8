"""
Publish paced input messages for the node benchmark, on command.

Reads one command a line on stdin and answers on stdout with one JSON line:

- ``burst RATE SECONDS``: start publishing RATE msg/s for SECONDS in the background; answers
  ``{"started": true}`` at once.
- ``wait``: wait for the running burst to end; answers with what was sent
  (``sent``, ``seconds``, ``achieved_rate``, ``first_seq``, ``last_seq``).
- ``quit``: end the process.

QuaternionStamped input carries the send time (wall clock) in its header stamp and the
``frame_id`` ``base_link``; the message is serialized once and only its stamp is packed per
message (``common.StampedTemplate``), so the source spends its time in ``publish``. Matrix
input (std_msgs/Float64MultiArray) has no header: it carries a fixed rotation. PoseArray
input carries N poses (serialized once) and the send time.
"""

import argparse
import json
import math
import struct
import sys
import threading
import time
from typing import Callable, Optional

import common
import rclpy
from rclpy.executors import ExternalShutdownException


#: A generic orientation, away from every singularity of the default sequence.
_Q = (0.1825741858350554, 0.3651483716701107, 0.5477225575051661, 0.7302967433402214)


def _matrix_values() -> tuple:
    """Return the row-major rotation matrix of ``_Q``."""
    x, y, z, w = _Q
    return (
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y))


class Source:
    """Own the publisher and run one burst at a time in a thread."""

    def __init__(self, input_type: str, poses: int) -> None:
        self.node = rclpy.create_node('bench_source')
        self.input_type = input_type
        if input_type == 'quaternion':
            from geometry_msgs.msg import QuaternionStamped
            msg_type = QuaternionStamped
            stamped = common.StampedTemplate(b'base_link', _Q).at
            clock = time.time_ns
            self.make: Callable[[int], object] = lambda seq: stamped(clock())
        elif input_type == 'matrix':
            from std_msgs.msg import Float64MultiArray
            msg_type = Float64MultiArray
            payload = common.encode_matrix_array(_matrix_values())
            self.make = lambda seq: payload
        elif input_type == 'pose_array':
            from geometry_msgs.msg import PoseArray
            msg_type = PoseArray
            self.template = self._pose_array_template(poses)
            self.make = self._stamped_now
        elif input_type == 'imu':
            from sensor_msgs.msg import Imu
            msg_type = Imu
            from rclpy.serialization import serialize_message
            self.template = serialize_message(common.imu_message(_Q))
            self.make = self._stamped_now
        elif input_type == 'odometry':
            from nav_msgs.msg import Odometry
            msg_type = Odometry
            from rclpy.serialization import serialize_message
            self.template = serialize_message(common.odometry_message(_Q))
            self.make = self._stamped_now
        else:
            raise SystemExit('unknown input type %r' % input_type)
        self.publisher = self.node.create_publisher(
            msg_type, common.INPUT_TOPIC, common.reliable_qos())
        self.seq = 0
        self.thread: Optional[threading.Thread] = None
        self.result: dict = {}

    @staticmethod
    def _pose_array_template(poses: int) -> bytes:
        """Return a serialized PoseArray of ``poses`` distinct, valid orientations."""
        from geometry_msgs.msg import Pose
        from geometry_msgs.msg import PoseArray
        msg = PoseArray()
        items = []
        for index in range(poses):
            angle = 0.001 + 3.0 * index / max(poses, 1)
            pose = Pose()
            pose.position.x = float(index)
            pose.orientation.x = math.sin(angle / 2) * 0.6
            pose.orientation.y = math.sin(angle / 2) * 0.8
            pose.orientation.w = math.cos(angle / 2)
            items.append(pose)
        msg.poses = items
        msg.header.frame_id = 'bench'
        from rclpy.serialization import serialize_message
        return serialize_message(msg)

    def _stamped_now(self, seq: int) -> bytes:
        """Return the serialized template (its header first) stamped now: CDR bytes 4..12."""
        return self.template[:4] + struct.pack(
            '<iI', *divmod(time.time_ns(), 1_000_000_000)) + self.template[12:]

    def start(self, rate: float, seconds: float) -> None:
        """Start a burst in the background."""
        self.thread = threading.Thread(target=self._burst, args=(rate, seconds), daemon=True)
        self.thread.start()

    def _burst(self, rate: float, seconds: float) -> None:
        """Publish ``rate`` msg/s for ``seconds``, catching up in bursts when late."""
        count = max(1, int(round(rate * seconds)))
        period = 1.0 / rate
        publish = self.publisher.publish
        make = self.make
        first = self.seq
        start = time.perf_counter() + 0.001
        for index in range(count):
            target = start + index * period
            delay = target - time.perf_counter()
            if delay > 0:
                time.sleep(delay)
            publish(make(self.seq))
            self.seq += 1
        elapsed = time.perf_counter() - start
        self.result = {
            'sent': count, 'seconds': elapsed, 'achieved_rate': count / elapsed,
            'first_seq': first, 'last_seq': self.seq - 1}

    def wait(self, timeout: float = 120.0) -> dict:
        """Wait for the running burst and return its result."""
        if self.thread is not None:
            self.thread.join(timeout)
            self.thread = None
        return self.result


def main() -> None:
    """Run the command loop."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--input-type', default='quaternion',
                        choices=('quaternion', 'matrix', 'pose_array', 'imu', 'odometry'))
    parser.add_argument('--poses', type=int, default=1000)
    args = parser.parse_args()
    rclpy.init()
    source = Source(args.input_type, args.poses)
    print(json.dumps({'ready': True}), flush=True)
    try:
        for line in sys.stdin:
            words = line.split()
            if not words:
                continue
            if words[0] == 'burst':
                source.wait()
                source.start(float(words[1]), float(words[2]))
                answer: dict = {'started': True}
            elif words[0] == 'wait':
                answer = source.wait()
            elif words[0] == 'quit':
                break
            else:
                answer = {'error': 'unknown command %r' % words[0]}
            print(json.dumps(answer), flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        source.node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
