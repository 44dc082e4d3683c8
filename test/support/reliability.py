"""
Helpers of the reliability tests.

Generated messages with their expected fate, /proc figures, /diagnostics parsing, and
network namespaces for the multi-host test.

The node fixtures (``ros_domain``, ``ros_processes``, :class:`Harness`) come from
``conftest.py`` and :mod:`support.ros`; everything here only adds to them.
"""

import math
import os
from pathlib import Path
import random
import shutil
import signal
import struct
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from support.fuzz_strategies import EDGE_FLOATS
from support.fuzz_strategies import matrix_oracle
from support.fuzz_strategies import nearest_rotation
from support.fuzz_strategies import quaternion_oracle
from support.fuzz_strategies import vector_oracle

HERE = Path(__file__).resolve().parent

#: Every input_type of the node and what the message carries.
INPUT_TYPES = ('quaternion', 'imu', 'pose', 'pose_with_covariance', 'odometry', 'transform',
               'euler', 'axis_angle', 'matrix')
QUATERNION_TYPES = INPUT_TYPES[:6]

NAN = float('nan')
INF = float('inf')


# -- /proc ----------------------------------------------------------------------------------

def proc_stats(pid: int) -> Dict[str, int]:
    """Return the resident set size (KiB), open file descriptors and threads of ``pid``."""
    stats = {}
    with open(f'/proc/{pid}/status') as status:
        for line in status:
            key, _, value = line.partition(':')
            if key == 'VmRSS':
                stats['rss_kib'] = int(value.split()[0])
            elif key == 'Threads':
                stats['threads'] = int(value)
    stats['fds'] = len(os.listdir(f'/proc/{pid}/fd'))
    return stats


# -- /diagnostics ---------------------------------------------------------------------------

def status_values(status) -> Dict[str, str]:
    """Return the key/values of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in status.values}


def conversion_statuses(arrays: List, node_name: str) -> List:
    """Return the ``/<node_name>: conversion`` statuses found in DiagnosticArrays, in order."""
    name = f'/{node_name.lstrip("/")}: conversion'
    return [s for a in arrays for s in a.status if s.name == name]


def counts(status) -> Dict[str, int]:
    """Return the integer counts of a conversion status."""
    out = {}
    for key, value in status_values(status).items():
        try:
            out[key] = int(value)
        except ValueError:
            continue
    return out


# -- sinks of the converter's outputs -----------------------------------------------------

#: The start of a serialized message with a Header: encapsulation, stamp, frame_id length.
_HEAD = struct.Struct('<4xiII').unpack_from


def header_frame(data: bytes) -> Tuple[bytes, int]:
    """
    Return ``(header.frame_id, offset after it)`` of a serialized stamped message.

    The message is little-endian plain CDR, as Fast DDS sends it here.
    """
    _, _, length = _HEAD(data)
    return data[16:15 + length], 16 + length


def header_index(data: bytes) -> int:
    """Return the index a numbered stream of the tests put in ``header.frame_id``."""
    return int(header_frame(data)[0])


def stamped_doubles(data: bytes, count: int) -> tuple:
    """Return the ``count`` doubles after the header of a serialized stamped message."""
    end = header_frame(data)[1]
    body = (end - 4 + 7) & ~7           # CDR aligns the doubles to 8 in the body
    return struct.unpack_from(f'<{count}d', data, 4 + body)


def quaternion_stamped_values(data: bytes) -> tuple:
    """Return the (x, y, z, w) of a serialized QuaternionStamped."""
    return stamped_doubles(data, 4)


class RawSink:
    """
    Record the outputs of a converter as the bytes that arrive, and what Fast DDS reports lost.

    The callback only appends, so that the sink keeps up with the node on a shared machine
    (messages are read after the run). The reader is reliable and keep-all: one that falls
    behind keeps the outputs in its own history (the test's memory) where a keep-last one
    would drop the oldest without a report. Should its resource limits be reached, the
    reader stops acknowledging, the node's keep-last writer drops samples and Fast DDS
    reports those with the ``message_lost`` event, counted in :attr:`lost`: a gap that
    :attr:`lost` explains is the sink's, not the node's.
    """

    def __init__(self, node, msg_type: type, topic: str,
                 on_message: Optional[Callable[[bytes], None]] = None) -> None:
        from rclpy.event_handler import SubscriptionEventCallbacks
        from rclpy.qos import HistoryPolicy
        from rclpy.qos import QoSProfile
        from rclpy.qos import ReliabilityPolicy

        self.received: List[bytes] = []
        self.lost = 0
        self.subscription = node.create_subscription(
            msg_type, topic, on_message or self.received.append,
            QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                       reliability=ReliabilityPolicy.RELIABLE),
            event_callbacks=SubscriptionEventCallbacks(message_lost=self._on_lost), raw=True)

    def _on_lost(self, event) -> None:
        self.lost += event.total_count_change


def warm_up_outputs(harness, publish: Callable[[], None], arrived: Callable[[], int],
                    diagnostics: List, node: str, timeout: float = 60.0) -> int:
    """
    Publish warm-up inputs until an output reaches the sink and no more come.

    Discovery is asymmetric: the sink may know the node's output writer while that writer
    does not know the sink yet, and volatile outputs written before it does are lost
    without a report (on a loaded machine, the first few hundred of a stream); so may the
    first warm-up inputs. The caller holds to the stream only what arrived after the
    ``arrived()`` of this return. Returns what the node had received by then (its
    ``received`` count in a ``/diagnostics`` status stamped after the warm-up).
    """
    assert harness.repeat_until(publish, lambda: arrived() > 0, period=0.2,
                                timeout=timeout), 'no output reached the sink'
    deadline = time.monotonic() + timeout
    count = -1
    while count != arrived() and time.monotonic() < deadline:
        count = arrived()
        harness.spin_until(lambda: False, 0.5)
    after = time.time()
    name = f'/{node.lstrip("/")}: conversion'

    def status() -> Optional[Any]:
        for array in diagnostics:
            if array.header.stamp.sec + array.header.stamp.nanosec * 1e-9 > after:
                for candidate in array.status:
                    if candidate.name == name:
                        return candidate
        return None

    assert harness.spin_until(lambda: status() is not None, timeout), (
        f'no /diagnostics status from {node} after the warm-up')
    return counts(status())['received']


def sink_fell_behind(sent: int, received: int, lost_at_sink: int) -> Optional[str]:
    """
    Return why a sink that missed outputs is to blame, or None if it missed nothing.

    Call it only after the node's own counters showed that it converted all ``sent``
    messages. Outputs the sink missed without a ``message_lost`` report are not explained
    by the sink: the caller's ordinary checks then fail.
    """
    if received >= sent or received + lost_at_sink < sent:
        return None
    return (f'the sink of the test fell behind the node: it got {received} of {sent} '
            f'outputs and Fast DDS reported the other {sent - received} dropped by the '
            'keep-last output writer of the node because the sink had not acknowledged them')


def skip_for_harness(reasons: List[str], figures: Any) -> None:
    """
    Skip the test, naming the reasons, when its own publisher or sink could not keep up.

    Call it only after the node's counters proved the node did its job: the machine was
    too busy for the test's harness, and the node is not to blame.
    """
    if reasons:
        pytest.skip('the machine was too busy for the test harness (the counters of the '
                    'node show it converted everything it was sent): '
                    f'{"; ".join(reasons)}; {figures}')


def finish(popen: subprocess.Popen, timeout: float) -> bool:
    """
    Wait for a helper publisher to end; return whether it ended by itself in ``timeout``.

    One still running is sent SIGINT, which makes it print its count and end.
    """
    try:
        popen.wait(timeout)
        return True
    except subprocess.TimeoutExpired:
        popen.send_signal(signal.SIGINT)
        popen.wait(30)
        return False


# -- generated messages ---------------------------------------------------------------------

class Case:
    """One generated input message, what must become of it, and the rotation it holds."""

    __slots__ = ('input_type', 'msg', 'expected', 'ref', 'tol')

    def __init__(self, input_type: str, msg, expected: str, ref: Optional[Rotation],
                 tol: float) -> None:
        self.input_type = input_type
        self.msg = msg
        self.expected = expected      # 'converted', 'skipped' or a RotationError reason
        self.ref = ref
        self.tol = tol


def _random_rotation(rng: random.Random) -> Rotation:
    """Return a rotation: random, or at gimbal lock of xyz, or at theta = 0 or pi."""
    kind = rng.random()
    if kind < 0.6:
        return Rotation.random(random_state=rng.randrange(2 ** 31))
    if kind < 0.75:
        return Rotation.from_euler('xyz', [rng.uniform(-3, 3), rng.choice((1, -1)) * math.pi / 2
                                           - rng.choice((0.0, 1e-12, 1e-6)),
                                           rng.uniform(-3, 3)])
    if kind < 0.9:
        axis = np.array([rng.uniform(-1, 1) for _ in range(3)]) + [1e-3, 0, 0]
        return Rotation.from_rotvec(axis / np.linalg.norm(axis) * (math.pi - rng.choice(
            (0.0, 1e-9, 1e-3))))
    return Rotation.from_rotvec([rng.choice((0.0, 1e-12, 1e-9)), 0.0, 0.0])


def _bad_float(rng: random.Random) -> float:
    return rng.choice((NAN, INF, -INF, -NAN))


def _quaternion_values(rng: random.Random) -> tuple:
    """Return (x, y, z, w) values, good or bad, for a quaternion-carrying message."""
    kind = rng.random()
    x, y, z, w = (float(c) for c in _random_rotation(rng).as_quat())
    if kind < 0.45:
        scale = rng.choice((1.0, 1.0, -1.0, 1.0 + 1e-9, 1.00001, 0.97, 1.05))
        return (x * scale, y * scale, z * scale, w * scale)
    if kind < 0.55:
        values = [x, y, z, w]
        values[rng.randrange(4)] = _bad_float(rng)
        return tuple(values)
    if kind < 0.65:
        return (0.0, 0.0, 0.0, 0.0)
    if kind < 0.75:
        scale = rng.choice((2.0 ** 14, 1e308, 1e-13, 1e-300, 5e-324, 1.5, 0.5))
        return (x * scale, y * scale, z * scale, w * scale)
    if kind < 0.85:
        v = np.array([rng.uniform(-1, 1) for _ in range(3)]) + [1e-3, 0, 0]
        v /= np.linalg.norm(v)
        return (float(v[0]), float(v[1]), float(v[2]), 0.0)   # w = 0: theta = pi
    return tuple(rng.choice(EDGE_FLOATS) for _ in range(4))


def _vector_values(rng: random.Random, input_type: str) -> tuple:
    """Return 3 values, good or bad, for euler or axis_angle input."""
    kind = rng.random()
    if kind < 0.6:
        if input_type == 'euler':
            r = _random_rotation(rng)
            return tuple(float(a) for a in r.as_euler('xyz') + rng.choice(
                (0.0, 0.0, 2 * math.pi, -4 * math.pi)))
        return tuple(float(c) for c in _random_rotation(rng).as_rotvec() * rng.choice(
            (1.0, 1.0, 1e-9, 3.0)))
    if kind < 0.75:
        values = [rng.uniform(-3, 3) for _ in range(3)]
        values[rng.randrange(3)] = _bad_float(rng)
        return tuple(values)
    if kind < 0.85 and input_type == 'euler':
        return (rng.uniform(-3, 3), rng.choice((math.pi / 2, -math.pi / 2)), rng.uniform(-3, 3))
    return tuple(rng.choice(EDGE_FLOATS) for _ in range(3))


def _matrix_values(rng: random.Random) -> list:
    """Return the data of a Float64MultiArray: 9 values good or bad, or a wrong length."""
    kind = rng.random()
    m = _random_rotation(rng).as_matrix()
    if kind < 0.4:
        noise = rng.choice((0.0, 0.0, 1e-12, 1e-8, 1e-4, 1e-2))
        m = m + np.random.default_rng(rng.randrange(2 ** 31)).normal(0.0, noise, (3, 3))
    elif kind < 0.5:
        m = -m
    elif kind < 0.58:
        m[rng.randrange(3)] = 0.0
    elif kind < 0.66:
        m = m * rng.choice((2.0 ** 14, 1e308, 0.5))
    elif kind < 0.74:
        m[rng.randrange(3), rng.randrange(3)] = _bad_float(rng)
    elif kind < 0.9:
        length = rng.choice((0, 1, 3, 4, 8, 10, 12, 16, 1000))
        return [rng.uniform(-1, 1) for _ in range(length)]
    else:
        m = np.array([[rng.choice(EDGE_FLOATS) for _ in range(3)] for _ in range(3)])
    return [float(v) for v in m.ravel()]


def _classify(input_type: str, values) -> tuple:
    """Return (allowed outcomes, reference rotation, tolerance) of one orientation."""
    if input_type in QUATERNION_TYPES:
        x, y, z, w = values
        allowed, floats = quaternion_oracle((w, x, y, z))
        ref = Rotation.from_quat([w, x, y, z], scalar_first=True) if not allowed else None
        return allowed, ref, 1e-12
    if input_type == 'matrix':
        if len(values) != 9:
            return {'shape'}, None, 0.0
        allowed, m = matrix_oracle([values[0:3], values[3:6], values[6:9]])
        if allowed:
            return allowed, None, 0.0
        return allowed, nearest_rotation(m), 1e-10 + 4e-6
    allowed, floats = vector_oracle(values, rotation_vector=input_type == 'axis_angle')
    if allowed:
        return allowed, None, 0.0
    if input_type == 'euler':
        return allowed, Rotation.from_euler('xyz', floats), 1e-12 + 1e-15 * max(
            abs(v) for v in floats)
    theta = math.hypot(*floats)
    return allowed, (Rotation.from_rotvec(floats) if theta < 1e15 else None), (
        1e-12 + 4e-16 * theta)


def _header(rng: random.Random, index: int):
    from std_msgs.msg import Header
    header = Header()
    kind = rng.random()
    if kind < 0.1:
        header.frame_id = ''
    elif kind < 0.15:
        header.frame_id = f'long{index}-' + 'x' * rng.choice((255, 4096, 20000))
    else:
        header.frame_id = f'frame{index}'
    stamp = rng.random()
    if stamp < 0.15:
        header.stamp.sec, header.stamp.nanosec = 0, 0
    elif stamp < 0.3:
        header.stamp.sec, header.stamp.nanosec = 2 ** 31 - 1, 999_999_999
    elif stamp < 0.35:
        header.stamp.sec, header.stamp.nanosec = -2 ** 31, 0
    else:
        header.stamp.sec = rng.randrange(0, 2 ** 31)
        header.stamp.nanosec = rng.randrange(0, 10 ** 9)
    return header


def make_case(input_type: str, rng: random.Random, index: int) -> Case:
    """Generate one message of ``input_type`` (good or bad) with its expected fate."""
    from geometry_msgs.msg import PoseStamped
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from geometry_msgs.msg import QuaternionStamped
    from geometry_msgs.msg import TransformStamped
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64MultiArray

    while True:
        if input_type in QUATERNION_TYPES:
            values = _quaternion_values(rng)
        elif input_type == 'matrix':
            values = _matrix_values(rng)
        else:
            values = _vector_values(rng, input_type)
        allowed, ref, tol = _classify(input_type, values)
        if None not in allowed:     # no case on a tolerance boundary
            break
    expected = 'converted' if not allowed else sorted(allowed)[0]
    if input_type == 'matrix':
        return Case(input_type, Float64MultiArray(data=values), expected, ref, tol)
    header = _header(rng, index)
    if input_type in ('euler', 'axis_angle'):
        msg = Vector3Stamped(header=header)
        msg.vector.x, msg.vector.y, msg.vector.z = values
        return Case(input_type, msg, expected, ref, tol)
    msg = {'quaternion': QuaternionStamped, 'imu': Imu, 'pose': PoseStamped,
           'pose_with_covariance': PoseWithCovarianceStamped, 'odometry': Odometry,
           'transform': TransformStamped}[input_type](header=header)
    if input_type == 'quaternion':
        target = msg.quaternion
    elif input_type == 'imu':
        target = msg.orientation
        if rng.random() < 0.1:
            # REP 145: no orientation; RealSense sends a zero quaternion with it.
            msg.orientation_covariance[0] = -1.0
            values = rng.choice(((0.0, 0.0, 0.0, 0.0), values))
            expected, ref = 'skipped', None
    elif input_type == 'pose':
        target = msg.pose.orientation
    elif input_type == 'transform':
        target = msg.transform.rotation
        msg.child_frame_id = 'child'
    else:
        target = msg.pose.pose.orientation
    target.x, target.y, target.z, target.w = values
    return Case(input_type, msg, expected, ref, tol)


def allowed_reasons(case: Case) -> set:
    """Return every reason the node may count a bad case under (the oracle's set)."""
    if case.expected in ('converted', 'skipped'):
        return {case.expected}
    if case.input_type in QUATERNION_TYPES:
        target = _orientation_values(case)
        allowed, _ = quaternion_oracle((target[3], target[0], target[1], target[2]))
        return allowed
    if case.input_type == 'matrix':
        data = list(case.msg.data)
        if len(data) != 9:
            return {'shape'}
        return matrix_oracle([data[0:3], data[3:6], data[6:9]])[0]
    v = case.msg.vector
    return vector_oracle((v.x, v.y, v.z), rotation_vector=case.input_type == 'axis_angle')[0]


def _orientation_values(case: Case) -> tuple:
    msg = case.msg
    target = {'quaternion': lambda: msg.quaternion, 'imu': lambda: msg.orientation,
              'pose': lambda: msg.pose.orientation,
              'pose_with_covariance': lambda: msg.pose.pose.orientation,
              'odometry': lambda: msg.pose.pose.orientation,
              'transform': lambda: msg.transform.rotation}[case.input_type]()
    return (target.x, target.y, target.z, target.w)


def rotation_of_quaternion_msg(q) -> Rotation:
    """Build a scipy rotation from a geometry_msgs Quaternion (x, y, z, w)."""
    return Rotation.from_quat([q.x, q.y, q.z, q.w])


# -- processes --------------------------------------------------------------------------------

def python_script(name: str) -> List[str]:
    """Return the command that runs the helper script ``test/<name>`` with this Python."""
    return [sys.executable, str(HERE / name)]


def kill_group(popen: subprocess.Popen, sig: int = signal.SIGINT, wait: float = 5.0) -> None:
    """
    Send ``sig`` to the process group of ``popen`` and reap it (SIGKILL after ``wait`` s).

    SIGINT first: a participant killed outright leaves its shared-memory ports behind
    (:meth:`support.ros.RosProcess.stop`).
    """
    try:
        os.killpg(popen.pid, sig)
    except ProcessLookupError:
        pass
    try:
        popen.wait(wait)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(popen.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        popen.wait(wait)


def wait_for_line(path: Path, text: str, timeout: float,
                  popen: Optional[subprocess.Popen] = None) -> bool:
    """Wait until the file at ``path`` contains ``text`` (or ``popen`` ended)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors='replace'):
            return True
        if popen is not None and popen.poll() is not None:
            break
        time.sleep(0.05)
    return path.exists() and text in path.read_text(errors='replace')


# -- network namespaces ---------------------------------------------------------------------

class NetnsUnavailable(Exception):
    """Raise where network namespaces cannot be created here."""


class Netns:
    """
    Private test hosts: network namespaces joined by veth pairs to a bridge.

    The bridge lives in a namespace of its own, so nothing is added to the machine's own
    network namespace: every address (10.213.<net>.x/24) exists only inside the namespaces
    made here, and :meth:`cleanup` deletes them all (which deletes their links too).
    """

    def __init__(self, prefix: str, hosts: List[str], net: int) -> None:
        if shutil.which('ip') is None:
            raise NetnsUnavailable('the ip command (iproute2) is not installed')
        if os.geteuid() != 0:
            raise NetnsUnavailable('creating network namespaces needs root')
        self.prefix = prefix
        self.switch = f'{prefix}sw'
        self.hosts = {name: f'{prefix}{name}' for name in hosts}
        self.addresses = {name: f'10.213.{net}.{10 + i}' for i, name in enumerate(hosts)}
        self.created: List[str] = []
        try:
            self._build()
        except (subprocess.CalledProcessError, OSError) as error:
            self.cleanup()
            raise NetnsUnavailable(f'cannot create network namespaces: {error}') from None

    def _ip(self, *args: str, netns: Optional[str] = None) -> None:
        command = ['ip'] + (['netns', 'exec', netns, 'ip'] if netns else []) + list(args)
        subprocess.run(command, check=True, capture_output=True, timeout=20)

    def _build(self) -> None:
        for ns in [self.switch] + list(self.hosts.values()):
            subprocess.run(['ip', 'netns', 'delete', ns], capture_output=True, timeout=20)
            self._ip('netns', 'add', ns)
            self.created.append(ns)
            self._ip('link', 'set', 'lo', 'up', netns=ns)
        self._ip('link', 'add', 'br0', 'type', 'bridge', netns=self.switch)
        self._ip('link', 'set', 'br0', 'up', netns=self.switch)
        for i, (name, ns) in enumerate(self.hosts.items()):
            outer, inner = f'{self.prefix}p{i}', 'eth0'
            # Created inside the switch namespace: no link ever exists in the root namespace.
            self._ip('link', 'add', outer, 'type', 'veth', 'peer', 'name', inner, 'netns', ns,
                     netns=self.switch)
            self._ip('link', 'set', outer, 'master', 'br0', netns=self.switch)
            self._ip('link', 'set', outer, 'up', netns=self.switch)
            self._ip('addr', 'add', f'{self.addresses[name]}/24', 'dev', inner, netns=ns)
            self._ip('link', 'set', inner, 'up', netns=ns)
            self._ip('link', 'set', inner, 'multicast', 'on', netns=ns)

    def command(self, host: str, args: List[str]) -> List[str]:
        """Return ``args`` wrapped to run inside the namespace of ``host``."""
        return ['ip', 'netns', 'exec', self.hosts[host]] + list(args)

    def counters(self, host: str) -> Dict[str, int]:
        """Return the packet counters of the host's eth0 (traffic that crossed the veth)."""
        out = {}
        for key in ('rx_packets', 'tx_packets'):
            result = subprocess.run(
                ['ip', 'netns', 'exec', self.hosts[host], 'cat',
                 f'/sys/class/net/eth0/statistics/{key}'],
                capture_output=True, text=True, timeout=10)
            out[key] = int(result.stdout.strip() or 0)
        return out

    def cleanup(self) -> None:
        """Delete every namespace made here (their veths and the bridge go with them)."""
        for ns in reversed(self.created):
            subprocess.run(['ip', 'netns', 'delete', ns], capture_output=True, timeout=20)
        self.created = []
