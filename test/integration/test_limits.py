"""
Test the ``converter`` node at its limits: loss, overload, oversized input, DDS security.

* loss the middleware reports (``message_lost``) is counted on ``/diagnostics`` with WARN;
* a 3 s stall (SIGSTOP) in a 1 kHz stream overflows the input: the node stays
  responsive, its latency and memory stay bounded and it is lossless again soon after;
  the same for a best-effort source at twice the node's measured capacity (long);
* a PoseArray above ``max_batch_size`` and a matrix of the wrong length are refused
  unconverted, with bounded memory, between normal messages that still convert;
* with ``ROS_SECURITY_ENABLE=true`` on a middleware without DDS security every executable
  ends with one line on stderr and exit status 2; the permissive fallback is reported;
* the reliable soak for every input type (250 Hz for 20 s; 1 kHz for 10 minutes long).

Process tests run the installed executables (``make build``) on a private domain, with
bounded waits. Long variants are marked ``long``. Figures go to ``log/reliability/``.
"""

import json
import math
import os
from pathlib import Path
import random
import signal
import statistics
import struct
import subprocess
import sys
import time
from typing import Dict

import numpy as np
import pytest
from rot_convert import cdr
from rot_convert.core.errors import RotationError
from rot_convert.node.security import enclave_from_args
from rot_convert.node.security import security_error_line
from rot_convert.node.security import security_mode
from support import typed as messages
from support.limits import converter_args
from support.limits import identity_poses
from support.limits import memory_kib
from support.limits import multiarray_cdr
from support.limits import pose_array_cdr
from support.limits import POSES_PER_ARRAY
from support.limits import typed_message
from support.reliability import conversion_statuses
from support.reliability import counts
from support.reliability import finish
from support.reliability import header_index
from support.reliability import kill_group
from support.reliability import python_script
from support.reliability import quaternion_stamped_values
from support.reliability import RawSink
from support.reliability import sink_fell_behind
from support.reliability import skip_for_harness
from support.reliability import status_values
from support.reliability import wait_for_line
from support.reliability import warm_up_outputs
from support.reliability_publisher import quaternion_of
from support.ros import executable
from support.ros import Harness
from support.ros import reliable_qos
from support.ros import ros_env

ROOT = Path(__file__).resolve().parents[2]
FIGURES = ROOT / 'log' / 'reliability'
NODE_UP = 'converting'
ALL_TYPES = ('quaternion', 'imu', 'pose', 'pose_with_covariance', 'odometry', 'transform',
             'euler', 'axis_angle', 'matrix', 'pose_array')


def write_figures(name: str, figures: dict) -> None:
    """Write the figures of one run to ``log/reliability/<name>.json`` and print them."""
    FIGURES.mkdir(parents=True, exist_ok=True)
    (FIGURES / f'{name}.json').write_text(json.dumps(figures, indent=2) + '\n')
    print(f'{name}: {json.dumps(figures)}')


def best_effort_qos(depth: int = 10) -> object:
    """Return a best-effort keep-last profile."""
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.BEST_EFFORT)


def newest_status(harness: Harness, diagnostics: list, node: str, predicate,
                  timeout: float = 20.0):
    """Spin until a ``<node>: conversion`` status satisfies ``predicate``; return it."""
    def found():
        matching = [s for s in conversion_statuses(diagnostics, node) if predicate(s)]
        return matching[-1] if matching else None

    harness.spin_until(lambda: found() is not None, timeout)
    status = found()
    statuses = conversion_statuses(diagnostics, node)
    assert status is not None, (
        f'{node}: {status_values(statuses[-1]) if statuses else "no status"}')
    return status


# -- the message boundary: raw CDR readers -------------------------------------------------

def test_matrix_input_read_from_bytes_matches_the_typed_path() -> None:
    """Same values bit for bit and the same shape error as the typed Float64MultiArray."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import Float64MultiArray
    from std_msgs.msg import MultiArrayDimension
    from std_msgs.msg import MultiArrayLayout

    rng = random.Random(7)
    converted = 0
    for _ in range(2000):
        dims = [MultiArrayDimension(label='d' * rng.randrange(9), size=rng.randrange(9),
                                    stride=rng.randrange(99)) for _ in range(rng.randrange(4))]
        offset = rng.choice((0, 0, 0, 1, 3, 20))
        length = rng.choice((9 + offset, 9 + offset, 0, 1, 8, 10, offset, 9))
        values = [struct.unpack('<d', struct.pack('<Q', rng.getrandbits(64)))[0]
                  if rng.random() < 0.3 else rng.uniform(-1, 1) for _ in range(length)]
        msg = Float64MultiArray(layout=MultiArrayLayout(dim=dims, data_offset=offset),
                                data=values)
        outcomes = []
        for read in (lambda: [v for row in messages.matrix_from_multiarray(msg) for v in row],
                     lambda: cdr.read_float64_multiarray(serialize_message(msg)).values):
            try:
                outcomes.append(struct.pack('<9d', *read()))
            except RotationError as error:
                outcomes.append((str(error), error.reason))
        assert outcomes[0] == outcomes[1]
        converted += isinstance(outcomes[0], bytes)
    assert converted > 500
    big = multiarray_cdr(np.zeros(10 ** 6))
    with pytest.raises(RotationError, match='got 1000000 values') as error:
        cdr.read_float64_multiarray(big)
    assert error.value.reason == 'shape'
    good = multiarray_cdr(np.arange(9.0))
    for cut in (0, 2, 5, 8, 12, len(good) - 1):
        with pytest.raises(RotationError) as error:
            cdr.read_float64_multiarray(good[:cut] if cut else b'\x00\x01\x00\x00')
        assert error.value.reason == 'malformed'


def test_pose_array_length_reads_the_header_only() -> None:
    from rclpy.serialization import serialize_message
    from geometry_msgs.msg import Pose
    from geometry_msgs.msg import PoseArray

    for count, frame in ((0, ''), (1, 'a'), (5, 'abc'), (3, 'x' * 37)):
        msg = PoseArray(poses=[Pose() for _ in range(count)])
        msg.header.frame_id = frame
        assert cdr.pose_array_length(serialize_message(msg)) == count
    data = pose_array_cdr(identity_poses(10 ** 6))
    assert cdr.pose_array_length(data[:64]) == 10 ** 6
    assert cdr.pose_array_length(b'\x00\x00\x00\x00' + data[4:64]) is None
    assert cdr.pose_array_length(b'\x00\x01') is None


# -- DDS security --------------------------------------------------------------------------

def test_security_mode_follows_rcl(tmp_path: Path) -> None:
    (tmp_path / 'enclaves' / 'rot_convert').mkdir(parents=True)
    args = ['x', '--ros-args', '--enclave', '/rot_convert']
    assert enclave_from_args(args) == '/rot_convert'
    assert enclave_from_args(['x', '--enclave', '/no']) is None
    assert enclave_from_args(['x', '--ros-args', '-e', '/a', '--', '-e', '/b']) == '/a'
    assert security_mode(args, {}).mode == 'off'
    assert security_mode(args, {'ROS_SECURITY_ENABLE': 'false'}).mode == 'off'
    unsecured = security_mode(args, {'ROS_SECURITY_ENABLE': 'true'})
    assert unsecured.mode == 'permissive' and unsecured.secure_root is None
    assert 'UNSECURED' in unsecured.describe()
    found = security_mode(args, {'ROS_SECURITY_ENABLE': 'true',
                                 'ROS_SECURITY_KEYSTORE': str(tmp_path)})
    assert found.secure_root == tmp_path / 'enclaves' / 'rot_convert'
    enforce = security_mode(['x'], {'ROS_SECURITY_ENABLE': 'true',
                                    'ROS_SECURITY_STRATEGY': 'Enforce'})
    assert enforce.mode == 'enforce' and enforce.enclave == '/'


def test_security_error_line_only_when_security_was_requested(
        monkeypatch: pytest.MonkeyPatch) -> None:
    error = RuntimeError("error creating node: This Fast DDS version doesn't have the "
                         'security libraries\nPlease compile Fast DDS')
    monkeypatch.delenv('ROS_SECURITY_ENABLE', raising=False)
    assert security_error_line(error, ['converter'], 'converter') is None
    monkeypatch.setenv('ROS_SECURITY_ENABLE', 'true')
    line = security_error_line(error, ['converter'], 'converter')
    assert line.startswith('rot_convert converter: error: ROS_SECURITY_ENABLE=true')
    assert '\n' not in line


def _fake_keystore(tmp_path: Path) -> Path:
    """Return a keystore with an (empty) enclave ``/rot_convert``: rcl finds it."""
    keystore = tmp_path / 'keystore'
    (keystore / 'enclaves' / 'rot_convert').mkdir(parents=True)
    return keystore


@pytest.mark.parametrize('name', ['converter', 'demo_source', 'monitor'])
def test_security_unavailable_ends_with_one_line(ros_domain: int, tmp_path: Path,
                                                 name: str) -> None:
    """ROS_SECURITY_ENABLE=true, an enclave, no DDS security: one stderr line, exit 2."""
    cases = {'enclave found': {'ROS_SECURITY_KEYSTORE': str(_fake_keystore(tmp_path))}}
    if name == 'converter':
        cases['Enforce without keystore'] = {'ROS_SECURITY_STRATEGY': 'Enforce'}
    for case, extra in cases.items():
        env = ros_env(ros_domain, extra={'ROS_SECURITY_ENABLE': 'true', **extra})
        result = subprocess.run(
            [str(executable(name)), '--ros-args', '--enclave', '/rot_convert'], env=env,
            capture_output=True, text=True, timeout=60)
        lines = result.stderr.strip().splitlines()
        assert result.returncode == 2, (case, result.stderr)
        assert 'Traceback' not in result.stderr + result.stdout, (case, result.stderr)
        assert lines and lines[-1].startswith(f'rot_convert {name}: error: '), lines
        assert 'ROS_SECURITY' in lines[-1] and 'sros2' in lines[-1], lines[-1]
        # Nothing but rcl's own log lines before it.
        assert all(line.startswith('[') for line in lines[:-1]), lines
    # The ROS-free command does not care.
    result = subprocess.run([str(executable('rot-convert')), '--json', 'quaternion', '0', '0',
                             '0', '1'], env=env, capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and json.loads(result.stdout)['quaternion'] == [0, 0, 0, 1]


def test_permissive_security_is_logged_and_reported(ros_processes, ros_executor,
                                                    ros_context) -> None:
    """Permissive without an enclave runs unsecured: said at start and on /diagnostics."""
    from diagnostic_msgs.msg import DiagnosticArray

    node = ros_processes.start(
        'converter', *converter_args('sec', '/sec/input', diagnostics_period=0.2),
        extra_env={'ROS_SECURITY_ENABLE': 'true', 'ROS_SECURITY_STRATEGY': 'Permissive'})
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    assert node.wait_for_output('DDS security', 30.0), node.output()
    line = [x for x in node.output().splitlines() if 'DDS security' in x][0]
    assert line.startswith('[WARN]') and 'permissive' in line and 'UNSECURED' in line, line
    status = newest_status(harness, diagnostics, 'sec', lambda s: 'security' in status_values(s))
    assert status_values(status)['security'].startswith('permissive: no enclave /')
    plain = ros_processes.start('converter', *converter_args('plain', '/plain/input'))
    assert plain.wait_for_output('DDS security', 30.0), plain.output()
    assert 'DDS security off' in plain.output()


# -- loss the middleware reports -----------------------------------------------------------

#: Depth of the keep-last writer of the loss test: it keeps only the newest samples, so the
#: ones the stopped node never acknowledged are gone from it.
LOSS_WRITER_DEPTH = 10
#: Messages published while the node is stopped: hundreds of times the writer's depth and
#: ten times what the transport queues for a reader (a shared-memory port holds 512).
LOSS_BURST = 5000
#: The input depth of the loss test: more than the transport can hand the node at once, so
#: that nothing is dropped from the node's own history (which Fast DDS never reports).
LOSS_INPUT_DEPTH = 5000


def test_message_lost_is_counted(ros_processes, ros_executor, ros_context) -> None:
    """
    Samples a keep-last writer dropped before the node had them: counted, level WARN.

    The node's input is reliable and deep. While the node is stopped (SIGSTOP, at most a
    few seconds) a reliable keep-last writer of depth 10 publishes 5000 messages: it keeps
    only the newest, the rest were never acknowledged and are gone. When the node runs
    again the writer's heartbeat says so and Fast DDS reports every sample it can no longer
    deliver with the ``message_lost`` event; what the transport had queued arrives. So,
    whatever the machine's load: some loss is reported, and received + reported lost is
    exactly what was sent.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import QuaternionStamped

    node = ros_processes.start('converter', *converter_args(
        'lost', '/lost/input', input_qos='reliable', input_qos_depth=LOSS_INPUT_DEPTH,
        diagnostics_period=0.5))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    publisher = harness.publisher(QuaternionStamped, '/lost/input',
                                  reliable_qos(LOSS_WRITER_DEPTH))
    outputs = harness.collect(QuaternionStamped, '/lost/quaternion', reliable_qos(1000))
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    harness.wait_matched(30.0)
    sent = 0

    def publish() -> None:
        nonlocal sent
        publisher.publish(typed_message('quaternion', sent))
        sent += 1

    assert harness.repeat_until(publish, lambda: bool(outputs), timeout=30.0)
    # Everything sent so far has arrived (and was acknowledged) before the node stops.
    first = newest_status(harness, diagnostics, 'lost',
                          lambda s: counts(s)['received'] == sent)
    assert counts(first)['input messages lost'] == 0
    stopped = time.monotonic()
    os.kill(node.pid, signal.SIGSTOP)
    try:
        for _ in range(LOSS_BURST):
            publish()
        harness.spin_until(lambda: False, max(0.0, stopped + 1.0 - time.monotonic()))
    finally:
        os.kill(node.pid, signal.SIGCONT)
    stopped_for = time.monotonic() - stopped
    for _ in range(20):     # a short tail after the stop, 20 ms apart
        publish()
        harness.spin_until(lambda: False, 0.02)

    def accounted(status) -> bool:
        c = counts(status)
        return c['received'] + c['input messages lost'] >= sent

    status = newest_status(harness, diagnostics, 'lost', accounted, 30.0)
    harness.spin_until(lambda: False, 1.0)     # nothing more comes
    status = conversion_statuses(diagnostics, 'lost')[-1]
    c = counts(status)
    lossy = [s for s in conversion_statuses(diagnostics, 'lost')
             if 'input messages lost' in s.message]
    figures = {'sent': sent, 'stopped_s': round(stopped_for, 2),
               'sent_while_stopped': LOSS_BURST, 'writer_depth': LOSS_WRITER_DEPTH,
               'received': c['received'], 'lost_reported': c['input messages lost'],
               'converted': c['converted'], 'outputs': len(outputs)}
    write_figures('message_lost', figures)
    assert c['input messages lost'] > 0, figures
    assert c['received'] + c['input messages lost'] == sent, figures
    assert c['converted'] == c['received'], figures
    assert lossy and all(s.level == DiagnosticStatus.WARN for s in lossy), figures
    assert node.popen.poll() is None and 'Traceback' not in node.output()


# -- oversized input -----------------------------------------------------------------------

#: Oversized messages sent to each node, one after the other.
BIG_MESSAGES = 4


def test_oversized_input_is_refused(ros_processes, ros_executor, ros_context) -> None:
    """10⁶ poses and 10⁷ numbers: refused unconverted, counted, peak memory bounded."""
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import PoseArray
    from geometry_msgs.msg import QuaternionStamped
    from std_msgs.msg import Float64MultiArray

    nodes = {
        'pose_array': ros_processes.start('converter', *converter_args(
            'big_pa', '/big_pa/input', input_type='pose_array', input_qos='reliable',
            diagnostics_period=0.25)),
        'matrix': ros_processes.start('converter', *converter_args(
            'big_mx', '/big_mx/input', input_type='matrix', input_qos='reliable',
            diagnostics_period=0.25)),
    }
    harness = Harness(ros_executor, ros_context, timeout=60.0)
    publishers = {'pose_array': harness.publisher(PoseArray, '/big_pa/input', reliable_qos(4)),
                  'matrix': harness.publisher(Float64MultiArray, '/big_mx/input',
                                              reliable_qos(4))}
    outputs = {'pose_array': harness.collect(PoseArray, '/big_pa/quaternions'),
               'matrix': harness.collect(QuaternionStamped, '/big_mx/quaternion')}
    errors = {'pose_array': harness.collect(DiagnosticArray, '/big_pa/singularity'),
              'matrix': harness.collect(DiagnosticArray, '/big_mx/singularity')}
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(200))
    for node in nodes.values():
        assert node.wait_for_output(NODE_UP, 30.0), node.output()
    harness.wait_matched(30.0)
    small = {'pose_array': pose_array_cdr(identity_poses(3), 'small'),
             'matrix': multiarray_cdr(np.eye(3).ravel())}
    warm = dict.fromkeys(nodes, 0)

    def warm_up() -> None:
        for kind, publisher in publishers.items():
            publisher.publish(small[kind])
            warm[kind] += 1

    assert harness.repeat_until(warm_up, lambda: all(outputs.values()), timeout=30.0)
    harness.spin_until(lambda: False, 1.0)
    payloads = {'pose_array': lambda: pose_array_cdr(identity_poses(10 ** 6), 'big'),
                'matrix': lambda: multiarray_cdr(np.zeros(10 ** 7))}
    figures = {}
    for kind, node in nodes.items():
        before = memory_kib(node.pid)
        done = len(outputs[kind])
        peaks = []
        for _ in range(BIG_MESSAGES):
            payload = payloads[kind]()
            size_kib = len(payload) / 1024
            publishers[kind].publish(payload)
            del payload
            publishers[kind].publish(small[kind])
            assert harness.spin_until(lambda: len(outputs[kind]) >= done + 1, 60.0), kind
            done = len(outputs[kind])
            harness.spin_until(lambda: False, 0.3)
            peaks.append(memory_kib(node.pid)['peak'])
        after = memory_kib(node.pid)
        refused = [s for a in errors[kind] for s in a.status
                   if status_values(s).get('reason') in ('too_large', 'shape')]
        assert len(refused) == BIG_MESSAGES, [s.message for a in errors[kind] for s in a.status]
        figures[kind] = {
            'payload_mib': round(size_kib / 1024, 1), 'rss_before_kib': before['rss'],
            'peak_after_each_kib': peaks, 'rss_after_kib': after['rss'],
            'first_peak_growth_over_payload': round((peaks[0] - before['rss']) / size_kib, 2),
            'peak_growth_over_payload': round((peaks[-1] - before['rss']) / size_kib, 2),
            'message': refused[0].message}
        # The middleware holds the sample while it reassembles it, rmw copies it out and
        # rclpy copies it into Python bytes: three copies, the node adds none. The
        # middleware then keeps two sample buffers for reuse, so the peak grows once more
        # with the second message and stays there.
        assert peaks[0] - before['rss'] < 3.5 * size_kib, figures
        assert peaks[-1] - peaks[1] < 0.25 * size_kib, figures
        assert nodes[kind].popen.poll() is None, nodes[kind].output()
    pa = figures['pose_array']['message']
    assert 'too_large' in pa and '1000000 poses' in pa, pa
    assert 'got 10000000 values' in figures['matrix']['message']
    status = newest_status(harness, diagnostics, 'big_pa',
                           lambda s: counts(s)['rejected too_large'] == BIG_MESSAGES * 10 ** 6)
    assert counts(status)['converted'] == 3 * (warm['pose_array'] + BIG_MESSAGES)
    status = newest_status(harness, diagnostics, 'big_mx',
                           lambda s: counts(s)['rejected shape'] == BIG_MESSAGES)
    assert counts(status)['converted'] == warm['matrix'] + BIG_MESSAGES
    write_figures('oversized_input', figures)
    for node in nodes.values():
        assert 'Traceback' not in node.output()


# -- overload ------------------------------------------------------------------------------

class Script:
    """A helper script of ``test/support`` in its own process group, output to a file."""

    def __init__(self, domain: int, log: Path, name: str, *args: str) -> None:
        self.log = log
        self._out = open(log, 'w')
        self.popen = subprocess.Popen(
            python_script(name) + list(args), env=ros_env(domain), stdout=self._out,
            stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL, start_new_session=True)

    def output(self) -> str:
        """Return what it printed."""
        return self.log.read_text(errors='replace') if self.log.exists() else ''

    def line(self, prefix: str) -> str:
        """Return the first printed line that starts with ``prefix``, or fail."""
        for line in self.output().splitlines():
            if line.startswith(prefix):
                return line
        raise AssertionError(f'no {prefix!r} line: {self.output()[-2000:]}')

    def wait(self, text: str, timeout: float) -> None:
        """Wait until ``text`` is printed, or fail."""
        assert wait_for_line(self.log, text, timeout, self.popen), self.output()[-2000:]

    def kill(self) -> None:
        """Signal the group and reap it."""
        kill_group(self.popen)
        self._out.close()


#: Input depth of the overload test, sized as the README says: it rides out a 0.4 s
#: scheduling stall at the calm rate (the machine is shared) and bounds the queueing
#: latency to depth / lossless rate (about 0.2 s).
OVERLOAD_INPUT_DEPTH = 1000


#: The steps of the lossless-rate ladder (Hz), each LADDER_STEP_S long, with pauses.
LADDER = (1000, 2000, 3000, 4000, 5000, 6500, 8000, 10000, 13000, 16000, 20000, 25000)
LADDER_STEP_S = 2.0
LADDER_PAUSE_S = 0.6

#: /diagnostics period of the overloaded node.
DIAGNOSTICS_PERIOD = 0.2


def _ladder_steps(output: str, arrays: list, node: str) -> list:
    """
    Return [(rate, sent, received by the node)] of each ladder step.

    The publisher's first step and pause are a warm-up (discovery). The node's
    ``received`` count is read at the last status stamped before the end of the pause
    after a step (the node's clock and the publisher's are the same wall clock).
    """
    ends = []
    for line in output.splitlines():
        if line.startswith('phase '):
            words = line.split()
            ends.append((int(words[3]), float(words[-1])))
    stamped = [(a.header.stamp.sec + a.header.stamp.nanosec * 1e-9, counts(s)['received'])
               for a in arrays for s in a.status if s.name == f'/{node}: conversion']

    def received_at(wall: float) -> int:
        inside = [r for t, r in stamped if t <= wall - 0.05]
        return inside[-1] if inside else 0

    steps = []
    previous_sent, previous_received = ends[1][0], received_at(ends[1][1])
    for k, rate in enumerate(LADDER):
        sent_k = ends[2 + 2 * k][0]
        received = received_at(ends[3 + 2 * k][1])
        steps.append((rate, sent_k - previous_sent, received - previous_received))
        previous_sent, previous_received = sent_k, received
    return steps


def latency_parts(seconds) -> dict:
    """
    Return the worst of each part of the latency over ``overload_sink.py``'s seconds.

    The parts: the node's share (the stamp to the output's write), the output's transport
    to the sink, and the wait in the sink's history; and the delivery (the first two).
    """
    seconds = list(seconds)
    return {f'latency_worst_{part}_s': max((v[3 + k] for v in seconds), default=0.0)
            for k, part in enumerate(('node_share', 'output_transport', 'at_sink',
                                      'delivered'))}


def _parameter_latency(harness: Harness, client) -> float:
    """Return the seconds a get_parameters call to the node takes (inf: no answer in 5 s)."""
    from rcl_interfaces.srv import GetParameters
    started = time.monotonic()
    future = client.call_async(GetParameters.Request(names=['euler_sequence']))
    if not harness.spin_until(future.done, 5.0):
        client.remove_pending_request(future)
        return math.inf
    return time.monotonic() - started


def _overloaded_node(ros_processes, ros_executor, ros_context, name: str,
                     prefix: tuple = (), **params: str) -> tuple:
    """
    Start the converter ``name`` of the overload tests; return it with its harness.

    Best-effort input of OVERLOAD_INPUT_DEPTH and every output: the most work per message,
    so that more than the node can take stays within what the test's publisher can send.
    Returns (node, harness, the /diagnostics list, a get_parameters client), discovered.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from rcl_interfaces.srv import GetParameters

    node = ros_processes.start('converter', *converter_args(
        name, f'/{name}/input', input_qos='sensor_data', input_qos_depth=OVERLOAD_INPUT_DEPTH,
        # A deep reliable output history: the test's sink, on the same two cores, lags
        # behind the node after an overload and must still get every later output.
        output_qos_depth=5000, outputs='[quaternion, euler, axis_angle, matrix]',
        diagnostics_period=DIAGNOSTICS_PERIOD, **params), prefix=prefix)
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(10000))
    client = harness.node.create_client(GetParameters, f'/{name}/get_parameters')
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    assert client.wait_for_service(timeout_sec=30.0)
    return node, harness, diagnostics, client


def _end_of_run(harness: Harness, diagnostics: list, name: str, sink: 'Script') -> tuple:
    """Let the last outputs arrive; return the node's last status and the sink's result."""
    harness.spin_until(lambda: False, 2.0)
    status = conversion_statuses(diagnostics, name)[-1]
    sink.popen.send_signal(signal.SIGINT)
    sink.popen.wait(30)
    return status, json.loads(sink.line('result ')[len('result '):])


class SplitCpus:
    """
    The node under test on a CPU of its own; this process, its threads and children, on the rest.

    On entry every thread of the test process moves to the CPUs but the first (processes it
    starts inherit that); :attr:`node_prefix` starts the node on the first. On exit the
    threads get their CPUs back.
    """

    def __init__(self) -> None:
        cpus = sorted(os.sched_getaffinity(0))
        if len(cpus) < 2:
            pytest.skip('the overload test needs 2 CPUs: one for the node, one for the rest')
        self.node_cpu, self.others = cpus[0], set(cpus[1:])
        self.node_prefix = ('taskset', '-c', str(self.node_cpu))
        self._saved: Dict[int, set] = {}

    def __enter__(self) -> 'SplitCpus':
        for task in os.listdir('/proc/self/task'):
            tid = int(task)
            try:
                self._saved[tid] = os.sched_getaffinity(tid)
                os.sched_setaffinity(tid, self.others)
            except OSError:         # the thread has just ended
                self._saved.pop(tid, None)
        return self

    def __exit__(self, *_: object) -> None:
        for tid, cpus in self._saved.items():
            try:
                os.sched_setaffinity(tid, cpus)
            except OSError:
                pass


def _overload(ros_processes, ros_executor, ros_context, tmp_path: Path, burst: float,
              calm: float, name: str) -> None:
    # The node has a CPU to itself, and the test's publisher and sink (and this process)
    # share the other: the node is what is overloaded, at its own full capacity, and none of
    # its threads (the middleware's receive thread included) waits for a CPU that the
    # harness holds. (At nice 19 instead, as this test used to run it, the node's receive
    # thread was starved while the burst's publisher took the CPU: its shared-memory port
    # filled, parameter requests were dropped there and sent again seconds later, and its
    # throughput in the burst fell far below the lossless rate measured before.)
    with SplitCpus() as split:
        _overload_split(ros_processes, ros_executor, ros_context, tmp_path, burst, calm, name,
                        split)


def _overload_split(ros_processes, ros_executor, ros_context, tmp_path: Path, burst: float,
                    calm: float, name: str, split: SplitCpus) -> None:
    node, harness, diagnostics, client = _overloaded_node(
        ros_processes, ros_executor, ros_context, 'ov', split.node_prefix,
        **({'executor': os.environ['ROT_CONVERT_OVERLOAD_EXECUTOR']}
           if 'ROT_CONVERT_OVERLOAD_EXECUTOR' in os.environ else {}))
    domain = ros_processes.domain_id
    total = 5.0 + burst + calm + 20.0
    sink = Script(domain, tmp_path / 'sink.log', 'overload_sink.py', '--topic',
                  '/ov/quaternion', '--seconds', str(total + 30.0))
    scripts = [sink]
    try:
        sink.wait('subscribed', 30.0)
        # The lossless rate: a ladder of short steps with pauses between them; a step is
        # lossless when the node's received count grew by exactly what was sent in it.
        ladder = ','.join(f'{rate}:{LADDER_STEP_S},0:{LADDER_PAUSE_S}' for rate in (
            200,) + LADDER)
        probe = Script(domain, tmp_path / 'probe.log', 'typed_publisher.py', '--topic',
                       '/ov/input', '--qos', 'best_effort', '--stamp-now', '--raw',
                       '--phases', ladder)
        scripts.append(probe)
        probe.wait('\nsent ', 120.0)
        harness.spin_until(lambda: False, 1.0)
        probe_sent = int(probe.line('sent ').split()[1])
        steps = _ladder_steps(probe.output(), diagnostics, 'ov')
        lossless = [rate for rate, sent_k, received_k in steps if received_k == sent_k]
        assert lossless and lossless[0] == LADDER[0], steps
        rate_lossless = max(r for r in lossless if all(
            x in lossless for x in LADDER if x <= r))
        assert rate_lossless < LADDER[-1], steps   # the ladder found the limit
        status = conversion_statuses(diagnostics, 'ov')[-1]
        received_before = counts(status)['received']
        lost_before = counts(status)['input messages lost']
        capacity_status = float(status_values(status)['input rate (Hz)'])
        capacity = rate_lossless
        # Twice the lossless rate, then half of the lossless rate.
        rate_high, rate_low = 2.0 * rate_lossless, 0.5 * rate_lossless
        publisher = Script(domain, tmp_path / 'pub.log', 'typed_publisher.py', '--topic',
                           '/ov/input', '--qos', 'best_effort', '--stamp-now', '--raw',
                           '--start',
                           str(probe_sent), '--phases',
                           f'{rate_high:.0f}:{burst},{rate_low:.0f}:{calm}')
        scripts.append(publisher)
        publisher.wait('publishing', 30.0)
        started, publish_wall = time.monotonic(), time.time()
        memory, params = [], []
        while publisher.popen.poll() is None and time.monotonic() < started + total + 60:
            memory.append((time.monotonic() - started, memory_kib(node.pid)['rss']))
            params.append((time.monotonic() - started, _parameter_latency(harness, client)))
            harness.spin_until(lambda: False, max(0.0, 0.5 - params[-1][1]))
        assert publisher.popen.wait(30) == 0, publisher.output()[-2000:]
        sent = int(publisher.line('sent ').split()[1])
        burst_sent = int(publisher.line('phase 0').split()[3])
        burst_seconds = float(publisher.line('phase 0').split()[5])
        calm_wall = float(publisher.line('phase 0').split()[-1])
        end_wall = float(publisher.line('phase 1').split()[-1])
        status, result = _end_of_run(harness, diagnostics, 'ov', sink)
    finally:
        for script in scripts:
            script.kill()
    c = counts(status)
    received = c['received'] - received_before
    lost = c['input messages lost'] - lost_before
    # Reception (and latency) during the calm phase, by index: the calm phase starts at
    # message burst_sent; lossless again means no gap after the first 2 s of it.
    indices = [i for i in result['indices'] if i >= probe_sent]
    got = {i - probe_sent for i in indices}
    calm_start = burst_sent
    settle = calm_start + int(2.0 * rate_low)
    calm_missing = [i for i in range(settle, sent) if i not in got]
    # The node's own input rate (over 5 diagnostics periods) in the calm phase, for the
    # figures.
    calm_rate = (sent - burst_sent) / calm
    calm_windows = [(t, float(status_values(s)['input rate (Hz)'])) for t, s in (
        (a.header.stamp.sec + a.header.stamp.nanosec * 1e-9, s) for a in diagnostics
        for s in a.status if s.name == '/ov: conversion')
        if calm_wall + 2.0 + 5 * DIAGNOSTICS_PERIOD <= t <= end_wall]
    calm_rates = [r for _, r in calm_windows]
    latencies = list(result['seconds'].values())
    worst_latency = max(v[2] for v in latencies)
    slow_params = max(v for _, v in params)
    base = statistics.median(r for t, r in memory if t < 5.0)
    end = statistics.median(r for t, r in memory[-5:])
    figures = {
        'lossless_hz': round(capacity, 1), 'ladder': steps,
        'rate_reported_after_ladder_hz': capacity_status,
        'burst_hz_asked': round(rate_high), 'burst_hz_achieved':
            round(burst_sent / burst_seconds, 1), 'burst_s': burst, 'calm_hz': round(rate_low),
        'calm_s': calm, 'sent': sent, 'received': received, 'lost_reported': lost,
        'not_observable': sent - received - lost, 'outputs_at_sink': len(got),
        'calm_missing_at_sink_after_2s': len(calm_missing),
        'calm_rate_sent_hz': round(calm_rate, 1),
        'calm_rates_received_hz': [round(r, 1) for r in calm_rates],
        'latency_worst_s': worst_latency,
        'latency_median_worst_second_s': max(v[1] for v in latencies),
        **latency_parts(latencies),
        'parameter_call_worst_s': round(slow_params, 3),
        'parameter_calls_over_0_2s': [(round(t, 1), round(v, 3)) for t, v in params
                                      if v > 0.2],
        'burst_ended_at_s': round(calm_wall - publish_wall, 1),
        'calm_dips': [(round(t - publish_wall, 1), round(r, 1)) for t, r in calm_windows
                      if r < 0.99 * calm_rate],
        'parameter_calls': len(params),
        'rss_kib_start': base, 'rss_kib_end': end, 'rss_growth_kib': end - base,
        'rss_max_kib': max(r for _, r in memory)}
    write_figures(name, figures)
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    assert received + lost <= sent, figures
    assert received + lost < sent, figures       # the burst really overloaded the node
    assert c['converted'] == c['received'], figures
    assert len(got) <= received, figures
    assert slow_params < 1.0, figures
    # Every output reached the sink's middleware within 1 s of its stamp. The wait in the
    # sink's own history after that is the harness's (it shares a CPU with the source),
    # and is in the figures (latency_worst_at_sink_s, and latency_worst_s end to end).
    assert figures['latency_worst_delivered_s'] < 1.0, figures
    assert end - base < 5 * 1024, figures
    # Lossless again: every message sent from 2 s after the burst on came out. (The node's
    # input rate over short windows is not a measure of loss with a deep input queue: it
    # follows the processing, which stalls and catches up on a shared machine.)
    assert not calm_missing, figures


@pytest.mark.long
def test_overload(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """
    Twice the node's capacity for 30 s, then half of it: responsive, bounded, lossless.

    A rate figure: the node has one CPU to itself and the test's publisher and sink the
    other, so that they outrun it; on a machine that other work loads, the node's CPU is
    not its own and the 1 s bounds do not hold (``make test-long``; ``make test`` runs
    :func:`test_backlog_after_a_stall`).
    """
    _overload(ros_processes, ros_executor, ros_context, tmp_path, 30.0, 20.0, 'overload')


#: The stall test: the stream's rate, its length, and when and how long the node stops.
STALL_RATE = 1000
STALL_STREAM_S = 12.0
STALL_AT_S = 4.0
STALL_S = 3.0


def test_backlog_after_a_stall(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """
    More input than the node can take, at a rate any machine manages: a 3 s stall.

    The node (best-effort input, depth 1000, every output) is stopped with SIGSTOP for 3 s
    in a 1 kHz stream: the input queue fills and overflows, and when the node runs again it
    faces a full queue under a stream that goes on. Then, as in the overload test, it must
    answer ``get_parameters`` within 1 s, convert every message it received, keep its
    memory, and be lossless again (every message sent from 2 s after the stall on comes out,
    at the sink's middleware less than 1 s after it was sent). It fails when a backlog
    starves the services, grows memory, or is never worked off; it does not depend on how
    fast the machine is.
    """
    node, harness, diagnostics, client = _overloaded_node(
        ros_processes, ros_executor, ros_context, 'st')
    domain = ros_processes.domain_id
    sink = Script(domain, tmp_path / 'sink.log', 'overload_sink.py', '--topic',
                  '/st/quaternion', '--seconds', str(STALL_STREAM_S + 60.0))
    scripts = [sink]
    memory, params = [], []
    try:
        sink.wait('subscribed', 30.0)
        publisher = Script(domain, tmp_path / 'pub.log', 'typed_publisher.py', '--topic',
                           '/st/input', '--qos', 'best_effort', '--stamp-now', '--raw',
                           '--phases', f'{STALL_RATE}:{STALL_STREAM_S}')
        scripts.append(publisher)
        publisher.wait('publishing', 30.0)
        started, publish_wall = time.monotonic(), time.time()
        harness.spin_until(lambda: False, STALL_AT_S)
        memory.append(memory_kib(node.pid)['rss'])
        os.kill(node.pid, signal.SIGSTOP)
        try:
            harness.spin_until(lambda: False, STALL_S)
        finally:
            os.kill(node.pid, signal.SIGCONT)
        resumed, resumed_wall = time.monotonic(), time.time()
        while publisher.popen.poll() is None and time.monotonic() < started + 3 * (
                STALL_STREAM_S + 20.0):
            params.append((time.monotonic() - resumed, _parameter_latency(harness, client)))
            memory.append(memory_kib(node.pid)['rss'])
            harness.spin_until(lambda: False, max(0.0, 0.5 - params[-1][1]))
        on_time = finish(publisher.popen, 30.0)
        sent = int(publisher.line('sent ').split()[1])
        stream_seconds = float(publisher.line('phase 0').split()[5])
        status, result = _end_of_run(harness, diagnostics, 'st', sink)
    finally:
        for script in scripts:
            script.kill()
    c = counts(status)
    # Message i was sent i / rate after the first (the stream is paced; a publisher that
    # falls behind sends later, never earlier). Latency is taken of what arrived from 3 s
    # after the stall on.
    settle = int((resumed_wall + 2.0 - publish_wall) * STALL_RATE)
    got = set(result['indices'])
    missing = [i for i in range(settle, sent) if i not in got]
    late_seconds = {int(t): v for t, v in result['seconds'].items()
                    if float(t) >= resumed_wall + 3.0 - result['start']}
    worst_latency = max((v[2] for v in late_seconds.values()), default=0.0)
    figures = {
        'sent': sent, 'stream_s': stream_seconds, 'publisher_on_time': on_time,
        'stalled_s': round(resumed - started - STALL_AT_S, 2), 'received': c['received'],
        'converted': c['converted'], 'lost_reported': c['input messages lost'],
        'not_observable': sent - c['received'] - c['input messages lost'],
        'outputs_at_sink': len(got), 'missing_from_2s_after_stall': len(missing),
        'latency_worst_from_2s_after_stall_s': worst_latency,
        **latency_parts(late_seconds.values()),
        'parameter_calls_s': [(round(t, 1), round(v, 3)) for t, v in params],
        'rss_kib_before': memory[0],
        'rss_growth_kib': max(memory) - memory[0]}
    write_figures('backlog_after_a_stall', figures)
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    assert c['received'] < sent, figures       # the stall dropped input
    assert c['received'] + c['input messages lost'] <= sent, figures
    assert c['converted'] == c['received'], figures
    # Every call is answered. One sent just after the stall can find the node's
    # shared-memory port still full of input and dropped there; the client's writer sends
    # it again after its heartbeat period (3 s in Fast DDS). From 2 s after the stall on,
    # each call is answered within 1 s.
    assert all(math.isfinite(v) for _, v in params), figures
    assert all(v < 1.0 for t, v in params if t >= 2.0), figures
    assert max(memory) - memory[0] < 5 * 1024, figures
    if not on_time or stream_seconds > 1.5 * STALL_STREAM_S:
        skip_for_harness([f'the publisher took {stream_seconds:.1f} s for a '
                          f'{STALL_STREAM_S:.0f} s stream'], figures)
    assert not missing, figures
    # Delivered to the sink's middleware within 1 s (its own wait after that: the figures).
    assert figures['latency_worst_delivered_s'] < 1.0, figures


@pytest.mark.long
def test_overload_long(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """The same with a 5-minute burst (``make test-long``)."""
    burst = float(os.environ.get('ROT_CONVERT_LONG_OVERLOAD_SECONDS', '300'))
    _overload(ros_processes, ros_executor, ros_context, tmp_path, burst, 60.0,
              'overload_long')


# -- the soak for every input type ---------------------------------------------------------

class OrderSink:
    """Receive a converter's outputs; after the run, hold them to the numbered stream."""

    def __init__(self, harness: Harness, node: str, input_type: str) -> None:
        from geometry_msgs.msg import PoseArray
        from geometry_msgs.msg import QuaternionStamped
        self.input_type = input_type
        self.offset = 0       # the warm-up outputs before the stream
        if input_type == 'pose_array':
            self.raw = RawSink(harness.node, PoseArray, f'/{node}/quaternions')
        else:
            self.raw = RawSink(harness.node, QuaternionStamped, f'/{node}/quaternion')

    def check(self) -> Dict[str, int]:
        """
        Return the outputs received, those out of order and those with a wrong rotation.

        Every type but ``matrix`` carries the index in ``header.frame_id``; a matrix
        output is numbered by its position. Every 7th rotation is checked.
        """
        from geometry_msgs.msg import PoseArray
        from rclpy.serialization import deserialize_message
        previous, out_of_order, bad = -1, 0, 0
        stream = self.raw.received[self.offset:]
        for position, data in enumerate(stream):
            index = position if self.input_type == 'matrix' else header_index(data)
            out_of_order += index <= previous
            previous = index
            if index % 7:
                continue
            if self.input_type == 'pose_array':
                o = deserialize_message(data, PoseArray).poses[-1].orientation
                q = (o.x, o.y, o.z, o.w)
            else:
                q = quaternion_stamped_values(data)
            if not abs(sum(a * b for a, b in zip(q, quaternion_of(index)))) > 1.0 - 1e-9:
                bad += 1
        return {'received_by_sink': len(stream), 'out_of_order': out_of_order,
                'bad': bad, 'lost_reported_at_sink': self.raw.lost}


#: Input and output depth of the soak. A reliable keep-last reader that falls more than its
#: depth behind drops the oldest samples without a word (see the README): the node's input
#: rides out a 5 s stall at 1 kHz, and so does its output for the test's sink.
SOAK_DEPTH = 5000
#: A bound on what the histories of a soak converter can add to its resident memory as they
#: fill: SOAK_DEPTH samples (payload and bookkeeping) for the input and each of 3 outputs.
SOAK_HISTORY_KIB = 10 * 1024
#: Rate and duration of the soak in ``make test``; the long variant runs 1 kHz for 10 min.
SOAK_RATE = 250.0
SOAK_SECONDS = 20.0
SOAK_RATE_LONG = 1000.0
#: The long variant's PoseArray rate: 2000 poses a second. A 4-pose array costs the node
#: about 2.5 single messages (BENCHMARKS.md, "Small arrays"); at 1 kHz its group of three
#: converters, three publishers and the sink needed all of two cores, and over 10 minutes
#: the PoseArray converter fell more than its depth behind.
SOAK_POSE_ARRAY_RATE_LONG = 500.0


def _soak(ros_processes, ros_context, tmp_path: Path, types: tuple, rate: float,
          seconds: float, name: str, pose_array_rate: float = 0.0) -> Dict[str, dict]:
    from diagnostic_msgs.msg import DiagnosticArray
    from rot_convert.node.executor import WaitSetExecutor

    # Three converters at once on two shared cores, on the default executor (the soak
    # holds loss and memory of every input type over time; overload is test_overload's).
    nodes = {t: ros_processes.start('converter', *converter_args(
        f'soak_{t}', f'/soak_{t}/input', input_type=t, input_qos='reliable',
        input_qos_depth=SOAK_DEPTH, output_qos_depth=SOAK_DEPTH))
        for t in types}
    # The sink spins on the node's own executor, the cheapest per message here (rclpy's
    # SingleThreadedExecutor rebuilds its wait set for every message).
    executor = WaitSetExecutor(context=ros_context)
    harness = Harness(executor, ros_context, name='soak_sink', timeout=30.0)
    sinks = {t: OrderSink(harness, f'soak_{t}', t) for t in types}
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    rates = {t: pose_array_rate if t == 'pose_array' and pose_array_rate else rate
             for t in types}
    planned = {t: int(round(rates[t] * seconds)) for t in types}
    bound = 2.0 * seconds + 60.0
    try:
        for node in nodes.values():
            assert node.wait_for_output(NODE_UP, 30.0), node.output()
        # Outputs are volatile: the node's writers must know the sinks before the stream.
        warm = {}
        for t in types:
            inputs = harness.node.create_publisher(type(typed_message(t, 0)), f'/soak_{t}/input',
                                                   reliable_qos())
            warm[t] = warm_up_outputs(harness, lambda inputs=inputs, t=t: inputs.publish(
                typed_message(t, 0)), lambda t=t: len(sinks[t].raw.received), diagnostics,
                f'soak_{t}')
            sinks[t].offset = len(sinks[t].raw.received)
        publishers = {t: Script(ros_processes.domain_id, tmp_path / f'pub-{t}.log',
                                'typed_publisher.py', '--input-type', t, '--topic',
                                f'/soak_{t}/input', '--rate', str(rates[t]), '--duration',
                                str(seconds), '--keep-all') for t in types}
        samples: Dict[str, list] = {t: [] for t in types}
        try:
            for publisher in publishers.values():
                publisher.wait('publishing', 60.0)
            started = time.monotonic()
            next_sample = started
            while any(p.popen.poll() is None for p in publishers.values()) and (
                    time.monotonic() < started + bound):
                harness.spin_until(lambda: False, 0.05)
                if time.monotonic() >= next_sample:
                    for t in types:
                        samples[t].append((time.monotonic() - started,
                                           memory_kib(nodes[t].pid)['rss']))
                    next_sample += 1.0
            on_time = {t: finish(p.popen, 30.0) for t, p in publishers.items()}
            sent = {t: int(p.line('sent ').split()[1]) for t, p in publishers.items()}
            harness.spin_until(lambda: all(sinks[t].raw.lost + len(
                sinks[t].raw.received) - sinks[t].offset >= sent[t] for t in types), 60.0)
            for t in types:
                samples[t].append((time.monotonic() - started,
                                   memory_kib(nodes[t].pid)['rss']))
            statuses = {t: newest_status(
                harness, diagnostics, f'soak_{t}', lambda s, t=t: counts(s)['converted'] >= (
                    warm[t] + sent[t] * (POSES_PER_ARRAY if t == 'pose_array' else 1)), 30.0)
                for t in types}
        finally:
            for publisher in publishers.values():
                publisher.kill()
    finally:
        executor.shutdown()
        harness.node.destroy_node()
    figures = {}
    settled = min(15.0, 0.25 * seconds)
    for t in types:
        after = [r for s, r in samples[t] if s >= settled]
        base, end = statistics.median(after[:5]), statistics.median(after[-5:])
        half = [r for s, r in samples[t] if s >= 0.5 * seconds]
        c = counts(statuses[t])
        figures[t] = {'sent': sent[t], 'warm_up': warm[t], 'publisher_on_time': on_time[t],
                      **sinks[t].check(), 'received': c['received'],
                      'converted': c['converted'], 'rejected': c['rejected'],
                      'lost_reported': c['input messages lost'],
                      'rss_kib_after_warmup': base, 'rss_growth_kib': end - base,
                      'rss_growth_second_half_kib': end - statistics.median(half[:5]),
                      'rss_kib_every_10_percent': [
                          r for s, r in samples[t][::max(1, len(samples[t]) // 10)]]}
    write_figures(name, {'seconds': seconds, 'rate_hz': rates, 'types': figures})
    # The node's own counters and memory first: a failure here is the node's.
    for t in types:
        f = figures[t]
        per_message = POSES_PER_ARRAY if t == 'pose_array' else 1     # counted by pose
        # (warm_up: what the node had received before the stream)
        assert f['received'] == f['converted'] == f['warm_up'] + f['sent'] * per_message, (
            t, f)
        assert f['rejected'] == 0 and f['lost_reported'] == 0, (t, f)
        # Memory: the node's writer and reader histories (depth SOAK_DEPTH) take memory as
        # they fill, up to a few MiB when the sink or the node falls behind on a loaded
        # machine; that is bounded by the depth and is no leak. A leak grows all the time, so
        # the second half of the run must not grow. (test_channel_memory_is_flat holds the
        # node's own code to no growth at all, without DDS.)
        assert f['rss_growth_kib'] < SOAK_HISTORY_KIB, (t, f)
        assert f['rss_growth_second_half_kib'] < 1024, (t, f)
        assert nodes[t].popen.poll() is None and 'Traceback' not in nodes[t].output()
    # Then the test's own publisher and sink: a machine too busy for them is no failure of
    # the node, which has just been shown to have converted all it was sent.
    reasons = []
    for t in types:
        f = figures[t]
        if not f['publisher_on_time']:
            reasons.append(f'{t}: the publisher had sent {f["sent"]} of {planned[t]} '
                           f'messages after {bound:.0f} s')
        behind = sink_fell_behind(f['sent'], f['received_by_sink'], f['lost_reported_at_sink'])
        if behind:
            reasons.append(f'{t}: {behind}')
    skip_for_harness(reasons, figures)
    # Every output arrived, in order, with its rotation.
    for t in types:
        f = figures[t]
        assert f['sent'] == planned[t], (t, f)
        assert f['received_by_sink'] == f['sent'], (t, f)
        assert f['out_of_order'] == 0 and f['bad'] == 0, (t, f)
    return figures


#: The input types of the soak, in groups that run side by side (quaternion input is the
#: sustained-load test of test_reliability_node.py).
SOAK_GROUPS = (('imu', 'pose', 'pose_with_covariance'), ('odometry', 'transform', 'euler'),
               ('axis_angle', 'matrix', 'pose_array'))


@pytest.mark.parametrize('types', SOAK_GROUPS, ids=['-'.join(g) for g in SOAK_GROUPS])
def test_soak_every_input_type(ros_processes, ros_context, tmp_path, types) -> None:
    """Reliable, three converters side by side: no loss, in order, flat memory."""
    seconds = float(os.environ.get('ROT_CONVERT_LOAD_SECONDS', str(SOAK_SECONDS)))
    _soak(ros_processes, ros_context, tmp_path, types, SOAK_RATE, seconds,
          'soak_' + '_'.join(types))


@pytest.mark.long
@pytest.mark.parametrize('types', SOAK_GROUPS, ids=['-'.join(g) for g in SOAK_GROUPS])
def test_soak_every_input_type_long(ros_processes, ros_context, tmp_path, types) -> None:
    """The same at 1 kHz (PoseArray 500 Hz) for 10 minutes (``make test-long``)."""
    seconds = float(os.environ.get('ROT_CONVERT_LONG_LOAD_SECONDS', '600'))
    _soak(ros_processes, ros_context, tmp_path, types, SOAK_RATE_LONG, seconds,
          'soak_long_' + '_'.join(types), SOAK_POSE_ARRAY_RATE_LONG)


#: Messages of the in-process memory test, after as many to warm up.
FLAT_MESSAGES = 20000


@pytest.mark.parametrize('input_type', ['imu', 'pose_with_covariance', 'pose_array'])
def test_channel_memory_is_flat(ros_context, input_type: str) -> None:
    """
    The node's own code keeps no memory per message: bytes in, every output's bytes out.

    The converter's input channel (codec, pipeline, counters, stream state) converts
    FLAT_MESSAGES distinct messages after as many to warm up; its process's resident
    memory must not grow by more than 256 KiB, about 13 bytes a message: less than any
    Python object. The soak over DDS
    cannot hold the node to this, since the middleware's histories take memory as they fill.
    """
    import gc

    from rclpy.parameter import Parameter
    from rclpy.serialization import serialize_message
    from rot_convert.node.converter import ConverterNode

    node = ConverterNode(context=ros_context, parameter_overrides=[
        Parameter('input_type', value=input_type),
        Parameter('outputs', value=['quaternion', 'euler', 'axis_angle', 'matrix'])])
    try:
        channel = node.channels[0]
        data = [serialize_message(typed_message(input_type, i)) for i in range(1000)]
        rss = []
        for _ in range(2):
            for i in range(FLAT_MESSAGES):
                channel.handle_bytes(data[i % len(data)])
            gc.collect()
            rss.append(memory_kib(os.getpid())['rss'])
        per_message = POSES_PER_ARRAY if input_type == 'pose_array' else 1   # counted by pose
        assert channel.counters.received == 2 * FLAT_MESSAGES * per_message
    finally:
        node.destroy_node()
    assert rss[1] - rss[0] < 256, rss


def test_helpers_make_every_input_type() -> None:
    """The numbered stream exists for every input type with an orientation (the table's)."""
    from rot_convert.cdr.inputs import VECTOR_INPUT_TYPES
    from rot_convert.node.params import ALL_INPUT_TYPES
    assert set(ALL_TYPES) == set(ALL_INPUT_TYPES) - set(VECTOR_INPUT_TYPES)
    for t in ALL_TYPES:
        assert typed_message(t, 3) is not None
    assert sys.version_info >= (3, 8)
