"""
Share the pieces of the node benchmark that every process of it needs.

Domain locking, the QoS profile, CDR encoding of the source's messages (so the source spends
its time publishing, not building messages), CDR decoding of the header stamp in the sink, and
/proc readings of the system under test. Imported by the scripts in this folder only.
"""

import os
from pathlib import Path
import struct
import sys
import time
from typing import Optional, Tuple

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
from support.domain import DomainLock  # noqa: E402 (after the path to the test helpers)

#: QoS of every publisher and subscription of the benchmark: reliable, keep last, depth 100.
QOS_DEPTH = 100

#: CDR (XCDR1, little endian) encapsulation header that rmw_fastrtps writes.
CDR_LE = b'\x00\x01\x00\x00'

#: Where the benchmark's processes meet.
INPUT_TOPIC = '/bench/input'

#: Timeout of each ``spin_once`` of an EventsExecutor loop, as in the converter's ``spin``.
SPIN_TIMEOUT = 0.5

_CLK_TCK = os.sysconf('SC_CLK_TCK')


def reliable_qos(depth: int = QOS_DEPTH) -> 'object':
    """Return the benchmark's QoS profile (imported lazily so helpers stay rclpy-free)."""
    from rclpy.qos import DurabilityPolicy
    from rclpy.qos import HistoryPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=depth,
        reliability=ReliabilityPolicy.RELIABLE, durability=DurabilityPolicy.VOLATILE)


def lock_domain(preferred: Optional[int] = None) -> Tuple[int, DomainLock]:
    """
    Pick a free ROS domain id and hold its lock (``test/support/domain.py``, the tests' own).

    A benchmark thus never shares a domain with a test or another benchmark. Keep the
    returned lock for as long as the domain is in use; ``release()`` frees it.
    """
    lock = DomainLock(preferred=preferred)
    return lock.domain_id, lock


def child_env(domain: int) -> dict:
    """Return the environment of a child process: loopback discovery, the locked domain."""
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    return env


# --- CDR --------------------------------------------------------------------------------

def _pad(offset: int, alignment: int) -> int:
    """Return the padding that aligns a CDR body offset."""
    return (-offset) % alignment


def encode_quaternion_stamped(stamp_ns: int, frame_id: bytes,
                              xyzw: Tuple[float, float, float, float]) -> bytes:
    """Return the serialized geometry_msgs/msg/QuaternionStamped of these fields."""
    sec, nanosec = divmod(stamp_ns, 1_000_000_000)
    text = frame_id + b'\x00'
    body = struct.pack('<iII', sec, nanosec, len(text)) + text
    body += b'\x00' * _pad(len(body), 8)
    return CDR_LE + body + struct.pack('<4d', *xyzw)


class StampedTemplate:
    """
    A serialized QuaternionStamped with everything but the stamp built once.

    ``at(stamp_ns)`` returns the message stamped ``stamp_ns``: the encapsulation, the packed
    stamp and the pre-built rest (frame_id, padding, quaternion), one join.
    """

    __slots__ = ('_tail', '_stamp')

    def __init__(self, frame_id: bytes, xyzw: Tuple[float, float, float, float]) -> None:
        self._tail = encode_quaternion_stamped(0, frame_id, xyzw)[12:]
        self._stamp = struct.Struct('<iI').pack

    def at(self, stamp_ns: int) -> bytes:
        """Return the serialized message stamped ``stamp_ns`` (wall clock, ns)."""
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        return CDR_LE + self._stamp(sec, nanosec) + self._tail


def encode_matrix_array(values: Tuple[float, ...]) -> bytes:
    """Return the serialized std_msgs/msg/Float64MultiArray with no dims and these data."""
    body = struct.pack('<III', 0, 0, len(values))
    body += b'\x00' * _pad(len(body), 8)
    return CDR_LE + body + struct.pack('<%dd' % len(values), *values)


def percentiles(values: list) -> dict:
    """Return p50, p99 and max of sorted ns values, in ms, and their number."""
    if not values:
        return {}
    last = len(values) - 1
    return {
        'p50': values[int(0.50 * last)] / 1e6,
        'p99': values[int(0.99 * last)] / 1e6,
        'max': values[last] / 1e6,
        'n': len(values),
    }


def stamp_ns_of(data: bytes) -> int:
    """Return the header stamp, in ns, of a serialized message that starts with a Header."""
    sec, nanosec = struct.unpack_from('<iI', data, 4)
    return sec * 1_000_000_000 + nanosec


# --- /proc ------------------------------------------------------------------------------

def cpu_seconds(pid: int) -> float:
    """Return utime + stime of a process, in seconds."""
    with open('/proc/%d/stat' % pid) as handle:
        text = handle.read()
    fields = text[text.rindex(')') + 2:].split()
    return (int(fields[11]) + int(fields[12])) / _CLK_TCK


def status_kib(pid: int, key: str) -> int:
    """Return one kB figure (VmHWM, VmRSS) of /proc/<pid>/status."""
    with open('/proc/%d/status' % pid) as handle:
        for line in handle:
            if line.startswith(key + ':'):
                return int(line.split()[1])
    raise KeyError(key)


def cmdline(pid: int) -> str:
    """Return the command line of a process, for checking which program a pid runs."""
    with open('/proc/%d/cmdline' % pid, 'rb') as handle:
        return handle.read().replace(b'\x00', b' ').decode(errors='replace').strip()


def children(pid: int) -> list:
    """Return the pids of the direct children of a process."""
    found = []
    for task in os.listdir('/proc/%d/task' % pid):
        try:
            with open('/proc/%d/task/%s/children' % (pid, task)) as handle:
                found.extend(int(p) for p in handle.read().split())
        except OSError:
            continue
    return found


def now_ns() -> int:
    """Return the wall clock in ns: the clock of header stamps, shared by all processes."""
    return time.time_ns()


def make_executor(kind: str) -> 'object':
    """Return a SingleThreadedExecutor (``single``), EventsExecutor or WaitSetExecutor."""
    if kind == 'wait_set':
        import rclpy
        from rot_convert.node.executor import WaitSetExecutor
        return WaitSetExecutor(context=rclpy.get_default_context())
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    from rclpy.executors import SingleThreadedExecutor
    return SingleThreadedExecutor()


def spin(executor: 'object', kind: str) -> None:
    """
    Spin an executor until the context shuts down.

    Jazzy's EventsExecutor (rclpy 7.1.6 wheels) never returns from ``spin()`` here: it busy
    loops with the GIL held, delivers nothing and ignores SIGINT. A ``spin_once`` loop with a
    timeout works (messages, timers, other threads and signals), so that is what we run, with
    the converter's timeout (:data:`SPIN_TIMEOUT`).
    """
    if kind != 'events':
        executor.spin()
        return
    import rclpy
    while rclpy.ok():
        executor.spin_once(timeout_sec=SPIN_TIMEOUT)


def run(node: 'object', kind: str, executor: Optional['object'] = None) -> None:
    """Spin ``node`` in ``executor`` (or a new one of ``kind``) until shutdown; clean up."""
    import rclpy
    from rclpy.executors import ExternalShutdownException
    if executor is None:
        executor = make_executor(kind)
    executor.add_node(node)
    try:
        spin(executor, kind)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown()


def imu_message(orientation_xyzw: Tuple[float, float, float, float]) -> object:
    """
    Return the benchmarks' Imu: ``orientation_xyzw``, its covariances, a yaw rate, gravity.

    Every covariance is usable (none REP 145 flagged), so that every output of an Imu,
    the Euler uncertainty ones too, is computed for each message.
    """
    from sensor_msgs.msg import Imu
    msg = Imu()
    msg.header.frame_id = 'imu_link'
    o = msg.orientation
    o.x, o.y, o.z, o.w = orientation_xyzw
    msg.orientation_covariance = [1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 4e-4]
    msg.angular_velocity.z = 0.1
    msg.angular_velocity_covariance = [4e-4, 1e-4, 0.0, 1e-4, 4e-4, 0.0, 0.0, 0.0, 9e-4]
    msg.linear_acceleration.z = -9.81
    msg.linear_acceleration_covariance = [1e-2, 0.0, 0.0, 0.0, 1e-2, 0.0, 0.0, 0.0, 1e-2]
    return msg


def odometry_message(orientation_xyzw: Tuple[float, float, float, float]) -> object:
    """
    Return the benchmarks' Odometry: a position, ``orientation_xyzw``, a twist, covariances.

    Every covariance is full (none zero), so that the whole Odometry's frame step rotates
    each block of both 6x6 covariances.
    """
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.frame_id = 'odom'
    msg.child_frame_id = 'base_link'
    p = msg.pose.pose.position
    p.x, p.y, p.z = 10.0, -3.0, 1.5
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = orientation_xyzw
    msg.pose.covariance = [0.01 + 0.001 * (i % 7) for i in range(36)]
    msg.twist.twist.linear.x = 2.0
    msg.twist.twist.angular.z = 0.1
    msg.twist.covariance = [0.02 + 0.001 * (i % 5) for i in range(36)]
    return msg
