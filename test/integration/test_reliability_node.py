"""
Test the reliability of the ``converter`` node over real DDS.

Fuzzed input, sustained load, faults and restarts, QoS and time.

Every test runs installed executables (``install/rot_convert/lib/rot_convert/converter``,
``make test`` builds them) on a private ROS domain with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (the ``ros_domain`` fixture),
waits with bounds, seeds its generators, and kills the process groups it started.

Long variants (marked ``long``, which ``pytest.ini`` deselects by default): ``make
test-long`` or ``pytest -m long test/integration/test_reliability_node.py`` runs the
sustained load for 10 minutes (``ROT_CONVERT_LONG_LOAD_SECONDS`` changes that) and a fuzz
of 5000 messages per input type. ``ROT_CONVERT_LOAD_SECONDS=N`` sets the load duration of
the default run (20 s at 500 Hz).
Figures of each run are written to ``log/reliability/*.json``.
"""

import json
import math
import os
from pathlib import Path
import random
import signal
import statistics
import subprocess
import time
from typing import Callable, Dict, List, Sequence

import pytest
from scipy.spatial.transform import Rotation
from support.reliability import allowed_reasons
from support.reliability import conversion_statuses
from support.reliability import counts
from support.reliability import finish
from support.reliability import header_index
from support.reliability import INPUT_TYPES
from support.reliability import kill_group
from support.reliability import make_case
from support.reliability import proc_stats
from support.reliability import python_script
from support.reliability import quaternion_stamped_values
from support.reliability import RawSink
from support.reliability import rotation_of_quaternion_msg
from support.reliability import sink_fell_behind
from support.reliability import skip_for_harness
from support.reliability import stamped_doubles
from support.reliability import status_values
from support.reliability import wait_for_line
from support.reliability import warm_up_outputs
from support.reliability_publisher import quaternion_of
from support.ros import Harness
from support.ros import reliable_qos
from support.ros import ros_env

ROOT = Path(__file__).resolve().parents[2]
FIGURES = ROOT / 'log' / 'reliability'
OUTPUTS = ('quaternion', 'euler', 'axis_angle', 'matrix')
NODE_UP = 'converting'   # the converter's first log line


def write_figures(name: str, figures: dict) -> None:
    """Write the figures of one run to ``log/reliability/<name>.json`` and print them."""
    FIGURES.mkdir(parents=True, exist_ok=True)
    (FIGURES / f'{name}.json').write_text(json.dumps(figures, indent=2) + '\n')
    print(f'{name}: {json.dumps(figures)}')


def converter_args(name: str, topic: str, **params) -> List[str]:
    """Return the --ros-args of a converter called ``name`` reading ``topic``."""
    args = ['--ros-args', '-r', f'__node:={name}', '-r', f'input:={topic}']
    for key, value in params.items():
        args += ['-p', f'{key}:={value}']
    return args


def keep_all_qos():
    """Return a reliable keep-all profile: a publisher that never drops a sample."""
    from rclpy.qos import HistoryPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy
    return QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL,
                      reliability=ReliabilityPolicy.RELIABLE)


class Publisher:
    """The numbered-stream publisher script in its own process group."""

    def __init__(self, domain: int, log: Path, topic: str, rate: float, duration: float,
                 start: int = 0, keep_all: bool = True, qos: str = 'reliable',
                 extra: Sequence[str] = (), nice: int = 0) -> None:
        self.log = log
        args = (['nice', '-n', str(nice)] if nice else []) + python_script(
            'reliability_publisher.py') + [
            '--topic', topic, '--rate', str(rate), '--duration', str(duration),
            '--start', str(start), '--qos', qos, *extra]
        if keep_all:
            args.append('--keep-all')
        self._out = open(log, 'w')
        self.popen = subprocess.Popen(
            args, env=ros_env(domain), stdout=self._out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)

    def wait_publishing(self, timeout: float = 30.0) -> None:
        """Wait until it found its subscriber and started, or fail."""
        assert wait_for_line(self.log, 'publishing', timeout, self.popen), self.output()

    def sent(self) -> int:
        """Return the count it printed at its end."""
        for line in self.output().splitlines():
            if line.startswith('sent '):
                return int(line.split()[1])
        raise AssertionError(f'publisher printed no count: {self.output()}')

    def output(self) -> str:
        """Return what it printed."""
        return self.log.read_text(errors='replace') if self.log.exists() else ''

    def kill(self, sig: int = signal.SIGINT) -> None:
        """Signal the group and reap it (SIGKILL if it has not ended in 5 s)."""
        kill_group(self.popen, sig)
        self._out.close()


class IndexSink:
    """
    Record the indices of a numbered stream of QuaternionStamped outputs; check values.

    The outputs arrive as bytes (cheap enough to keep up with the node on a busy machine);
    :attr:`lost` is what Fast DDS reported lost at this sink (see :class:`RawSink`).
    """

    def __init__(self, harness: Harness, topic: str) -> None:
        from geometry_msgs.msg import QuaternionStamped
        self.indices: List[int] = []
        self.bad_values = 0
        self.raw = RawSink(harness.node, QuaternionStamped, topic, self._on)

    @property
    def lost(self) -> int:
        """Return the outputs Fast DDS reported lost at this sink."""
        return self.raw.lost

    def _on(self, data: bytes) -> None:
        index = header_index(data)
        self.indices.append(index)
        if len(self.indices) % 7 == 0:
            x, y, z, w = quaternion_of(index)
            a, b, c, d = quaternion_stamped_values(data)
            if not abs(a * x + b * y + c * z + d * w) > 1.0 - 1e-12:
                self.bad_values += 1


def warm_publisher(harness: Harness, topic: str) -> Callable[[], None]:
    """Return a function that publishes message 0 of the numbered stream on ``topic``."""
    from geometry_msgs.msg import QuaternionStamped
    publisher = harness.node.create_publisher(QuaternionStamped, topic, reliable_qos())
    msg = QuaternionStamped()
    msg.header.frame_id = '0'
    q = msg.quaternion
    q.x, q.y, q.z, q.w = quaternion_of(0)
    return lambda: publisher.publish(msg)


def spin_to(harness: Harness, due: float) -> None:
    """Spin the harness until the monotonic time ``due`` (for pacing loops)."""
    while True:
        remaining = due - time.monotonic()
        if remaining <= 0.0:
            return
        harness.executor.spin_once(timeout_sec=remaining)


def wait_status(harness: Harness, diagnostics: list, node: str, predicate,
                timeout: float = 20.0, every: bool = False):
    """
    Spin until the newest ``<node>: conversion`` status satisfies ``predicate``.

    With ``every``, any status received so far may satisfy it (the first that does is
    returned).
    """
    def newest():
        statuses = conversion_statuses(diagnostics, node)
        if every:
            matching = [s for s in statuses if predicate(s)]
            return matching[0] if matching else (statuses[-1] if statuses else None)
        return statuses[-1] if statuses else None

    harness.spin_until(lambda: newest() is not None and predicate(newest()), timeout)
    status = newest()
    assert status is not None, f'no /diagnostics status from {node}'
    assert predicate(status), f'{node}: {status_values(status)}'
    return status


# -- 1. fuzzing the node over DDS -------------------------------------------------------------

def _good_case(input_type: str, rng: random.Random, index: int):
    while True:
        case = make_case(input_type, rng, index)
        if case.expected == 'converted':
            return case


def _check_output(case, name: str, msg) -> None:
    """Hold one output message to its input: header passed through, rotation rebuilt."""
    if case.input_type == 'matrix':
        assert msg.header.frame_id == 'mx' if name != 'matrix' else True
    elif name != 'matrix':
        assert msg.header.frame_id == case.msg.header.frame_id
        assert msg.header.stamp == case.msg.header.stamp
    if name == 'quaternion':
        q = msg.quaternion
        values = (q.x, q.y, q.z, q.w)
        rebuilt = rotation_of_quaternion_msg(q) if all(map(math.isfinite, values)) else None
    elif name == 'matrix':
        values = tuple(msg.data)
        assert len(values) == 9
        rebuilt = Rotation.from_matrix([values[0:3], values[3:6], values[6:9]]) if all(
            map(math.isfinite, values)) else None
    else:
        v = msg.vector
        values = (v.x, v.y, v.z)
        if not all(map(math.isfinite, values)):
            rebuilt = None
        elif name == 'euler':
            rebuilt = Rotation.from_euler('xyz', values)
        else:
            rebuilt = Rotation.from_rotvec(values)
    assert all(map(math.isfinite, values)), (case.input_type, name, values)
    if case.ref is not None:
        distance = float((rebuilt * case.ref.inv()).magnitude())
        assert distance <= case.tol + 1e-12, (case.input_type, name, distance)


def test_fuzz_every_input_type(ros_processes, ros_executor, ros_context) -> None:
    """Thousands of generated messages, good and bad, of all nine input types."""
    _fuzz(ros_processes, ros_executor, ros_context, 800, 'fuzz')


@pytest.mark.long
def test_fuzz_every_input_type_long(ros_processes, ros_executor, ros_context) -> None:
    """The same with 5000 messages per input type (``make test-long``)."""
    _fuzz(ros_processes, ros_executor, ros_context, 5000, 'fuzz_long')


def _fuzz(ros_processes, ros_executor, ros_context, per_type: int, name: str) -> None:
    from diagnostic_msgs.msg import DiagnosticArray
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import QuaternionStamped
    from geometry_msgs.msg import Vector3Stamped
    from std_msgs.msg import Float64MultiArray

    rng = random.Random(5)
    started = time.monotonic()
    processes = {t: ros_processes.start('converter', *converter_args(
        f'fz_{t}', f'/fz/{t}/input', input_type=t, input_qos='reliable',
        input_qos_depth=5000, output_qos_depth=5000, diagnostics_period=0.25, frame_id='mx',
        outputs='[quaternion,euler,axis_angle,matrix]')) for t in INPUT_TYPES}
    harness = Harness(ros_executor, ros_context, timeout=60.0)
    output_types = {'quaternion': QuaternionStamped, 'euler': Vector3Stamped,
                    'axis_angle': Vector3Stamped, 'matrix': Float64MultiArray,
                    'singularity': DiagnosticArray}
    cases = {t: [make_case(t, rng, i) for i in range(per_type)] for t in INPUT_TYPES}
    publishers = {t: harness.publisher(type(cases[t][0].msg), f'/fz/{t}/input', keep_all_qos())
                  for t in INPUT_TYPES}
    outputs = {t: {name: harness.collect(msg_type, f'/fz_{t}/{name}', reliable_qos(10000))
                   for name, msg_type in output_types.items()} for t in INPUT_TYPES}
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(1000))
    for t, process in processes.items():
        assert process.wait_for_output(NODE_UP, 60.0), process.output()
    harness.wait_matched(60.0)

    # Warm-up: repeat a good and a bad message until both ends of every link know each other
    # (volatile samples sent before that would be lost); they are counted like the others.
    warm = {t: _good_case(t, random.Random(2), 0) for t in INPUT_TYPES}
    warm_bad = dict.fromkeys(INPUT_TYPES, 0)
    warm_sent = dict.fromkeys(INPUT_TYPES, 0)
    nan_bad = {t: make_case(t, random.Random(3), 0) for t in INPUT_TYPES}
    for t in INPUT_TYPES:
        while nan_bad[t].expected != 'non_finite' or t == 'matrix' and len(
                nan_bad[t].msg.data) != 9:
            nan_bad[t] = make_case(t, rng, 0)

    def warm_up() -> None:
        for t in INPUT_TYPES:
            publishers[t].publish(warm[t].msg)
            publishers[t].publish(nan_bad[t].msg)
            warm_sent[t] += 1
            warm_bad[t] += 1

    assert harness.repeat_until(warm_up, lambda: all(
        all(outputs[t][name] for name in output_types) for t in INPUT_TYPES),
        period=0.3, timeout=60.0), 'warm-up messages never came through'
    harness.spin_until(lambda: False, 1.0)
    offsets = {t: {name: len(msgs) for name, msgs in outputs[t].items()} for t in INPUT_TYPES}

    # The fuzz: all types interleaved, in a seeded random order.
    # (each type's own messages in index order, so outputs can be matched by position).
    order = [t for t in INPUT_TYPES for _ in range(per_type)]
    rng.shuffle(order)
    position = dict.fromkeys(INPUT_TYPES, 0)
    fuzz_started = time.monotonic()
    for k, t in enumerate(order):
        publishers[t].publish(cases[t][position[t]].msg)
        position[t] += 1
        if k % 40 == 39:
            harness.spin_until(lambda: False, 0.01)
    good = {t: [c for c in cases[t] if c.expected == 'converted'] for t in INPUT_TYPES}
    bad = {t: [c for c in cases[t] if c.expected not in ('converted', 'skipped')]
           for t in INPUT_TYPES}
    skipped = {t: sum(c.expected == 'skipped' for c in cases[t]) for t in INPUT_TYPES}

    def errors_of(t: str) -> list:
        return [s for a in outputs[t]['singularity'][offsets[t]['singularity']:]
                for s in a.status if s.level == DiagnosticStatus.ERROR]

    assert harness.spin_until(lambda: all(
        len(outputs[t][output]) >= offsets[t][output] + len(good[t]) for t in INPUT_TYPES
        for output in OUTPUTS) and all(len(errors_of(t)) >= len(bad[t]) for t in INPUT_TYPES),
        120.0), {t: {n: len(outputs[t][n]) - offsets[t][n] for n in outputs[t]}
                 for t in INPUT_TYPES}
    fuzz_seconds = time.monotonic() - fuzz_started

    figures = {'messages_sent': 0, 'converted': 0, 'skipped_no_orientation': 0,
               'refused_by_reason': {}, 'per_input_type': {}}
    for t in INPUT_TYPES:
        # Every good message produced each output, in order, equal to its input.
        for output in OUTPUTS:
            produced = outputs[t][output][offsets[t][output]:]
            assert len(produced) == len(good[t]), (t, output, len(produced), len(good[t]))
            for case, msg in zip(good[t], produced):
                _check_output(case, output, msg)
        # Every bad message produced one ERROR on ~/singularity with an allowed reason.
        errors = errors_of(t)
        assert len(errors) == len(bad[t]), (t, len(errors), len(bad[t]))
        tally: Dict[str, int] = {}
        for case, status in zip(bad[t], errors):
            reason = status_values(status)['reason']
            assert reason in allowed_reasons(case), (t, reason, allowed_reasons(case))
            tally[reason] = tally.get(reason, 0) + 1
        warm_reason = 'non_finite'
        # /diagnostics counts equal what was sent, kind by kind.
        total = warm_sent[t] + warm_bad[t] + per_type
        status = wait_status(harness, diagnostics, f'fz_{t}',
                             lambda s: counts(s).get('received') == total)
        c = counts(status)
        assert c['converted'] == warm_sent[t] + len(good[t]), (t, c)
        assert c['skipped (imu without orientation)'] == skipped[t], (t, c)
        assert c['rejected'] == warm_bad[t] + len(bad[t]), (t, c)
        for reason in set(tally) | {warm_reason}:
            expected = tally.get(reason, 0) + (warm_bad[t] if reason == warm_reason else 0)
            assert c[f'rejected {reason}'] == expected, (t, reason, c)
        assert c['received'] == c['converted'] + c['rejected'] + c[
            'skipped (imu without orientation)'], (t, c)
        figures['messages_sent'] += per_type
        figures['converted'] += len(good[t])
        figures['skipped_no_orientation'] += skipped[t]
        for reason, n in tally.items():
            figures['refused_by_reason'][reason] = figures['refused_by_reason'].get(
                reason, 0) + n
        figures['per_input_type'][t] = {
            'sent': per_type, 'converted': len(good[t]), 'refused': len(bad[t]),
            'skipped': skipped[t]}
    # Every node is still alive and answers.
    probe = {t: _good_case(t, random.Random(4), 0) for t in INPUT_TYPES}
    before = {t: len(outputs[t]['quaternion']) for t in INPUT_TYPES}
    for t in INPUT_TYPES:
        assert processes[t].popen.poll() is None, processes[t].output()
        publishers[t].publish(probe[t].msg)
    assert harness.spin_until(lambda: all(
        len(outputs[t]['quaternion']) > before[t] for t in INPUT_TYPES), 20.0)
    for t in INPUT_TYPES:
        assert 'Traceback' not in processes[t].output(), processes[t].output()
    figures['fuzz_seconds'] = round(fuzz_seconds, 2)
    figures['test_seconds'] = round(time.monotonic() - started, 2)
    write_figures(name, figures)


# -- 2. sustained load -------------------------------------------------------------------------

#: Rate and duration of the sustained load in ``make test``; the long variant runs 1 kHz
#: for 10 minutes.
LOAD_RATE = 500.0
LOAD_SECONDS = 20.0
LOAD_RATE_LONG = 1000.0


def _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, rate: float,
                    seconds: float, name: str) -> None:
    from diagnostic_msgs.msg import DiagnosticArray

    node = ros_processes.start('converter', *converter_args(
        'load', '/load/input', input_qos='reliable', input_qos_depth=1000,
        output_qos_depth=1000))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    sink = IndexSink(harness, '/load/quaternion')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    warm = warm_up_outputs(harness, warm_publisher(harness, '/load/input'),
                           lambda: len(sink.indices), diagnostics, 'load')
    offset = len(sink.indices)
    publisher = Publisher(ros_processes.domain_id, tmp_path / 'load-pub.log', '/load/input',
                          rate, seconds)
    planned = int(round(rate * seconds))
    bound = 2.0 * seconds + 60.0
    samples = []
    try:
        publisher.wait_publishing()
        started = time.monotonic()
        next_sample = started
        while publisher.popen.poll() is None and time.monotonic() < started + bound:
            harness.spin_until(lambda: False, 0.05)
            if time.monotonic() >= next_sample:
                samples.append((time.monotonic() - started, proc_stats(node.pid),
                                len(sink.indices)))
                next_sample += 1.0
        on_time = finish(publisher.popen, 30.0)
        sent = publisher.sent()
        harness.spin_until(lambda: len(sink.indices) - offset + sink.lost >= sent, 30.0)
        elapsed = time.monotonic() - started
        samples.append((elapsed, proc_stats(node.pid), len(sink.indices)))
        status = wait_status(harness, diagnostics, 'load',
                             lambda s: counts(s).get('received') == warm + sent)
    finally:
        publisher.kill()
    indices = sink.indices[offset:]
    lost = sent - len(set(indices))
    duplicated = len(indices) - len(set(indices))
    c = counts(status)
    settled = min(15.0, 0.25 * seconds)
    after = [s for t, s, _ in samples if t >= settled]
    base = after[:5]
    tail = after[-5:]
    rss_growth = statistics.median(s['rss_kib'] for s in tail) - statistics.median(
        s['rss_kib'] for s in base)
    rss_max_growth = max(s['rss_kib'] for s in after) - statistics.median(
        s['rss_kib'] for s in base)
    figures = {
        'duration_s': round(elapsed, 1), 'rate_hz': rate, 'messages_sent': sent,
        'publisher_on_time': on_time, 'converted': c['converted'],
        'warm_up': warm, 'received_by_sink': len(indices), 'lost': lost,
        'lost_reported_at_sink': sink.lost, 'duplicated': duplicated,
        'refused': c['rejected'], 'lost_reported': c['input messages lost'],
        'rss_kib_after_warmup': statistics.median(s['rss_kib'] for s in base),
        'rss_kib_end': statistics.median(s['rss_kib'] for s in tail),
        'rss_growth_kib': rss_growth, 'rss_max_growth_kib': rss_max_growth,
        'fds': [base[0]['fds'], max(s['fds'] for s in after)],
        'threads': [base[0]['threads'], max(s['threads'] for s in after)],
        'input_rate_reported_hz': status_values(status).get('input rate (Hz)'),
    }
    write_figures(name, figures)
    # The node's own counters and /proc figures first: a failure here is the node's.
    assert c['converted'] == warm + sent and c['rejected'] == 0, figures
    assert c['input messages lost'] == 0, figures
    assert rss_growth < 2048, figures
    assert max(s['fds'] for s in after) <= max(s['fds'] for s in base), figures
    assert max(s['threads'] for s in after) <= max(s['threads'] for s in base), figures
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    # Then the test's publisher and sink: a machine too busy for them is not the node's fault.
    reasons = [] if on_time else [
        f'the publisher had sent {sent} of {planned} messages after {bound:.0f} s']
    behind = sink_fell_behind(sent, len(set(indices)), sink.lost)
    if behind:
        reasons.append(behind)
    skip_for_harness(reasons, figures)
    assert sent == planned, figures
    assert set(indices) == set(range(sent)), f'{lost} lost'
    assert duplicated == 0 and sink.bad_values == 0, figures
    assert indices == sorted(indices), 'reordered'


def test_sustained_load(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """Reliable QoS at 500 Hz for 20 s: zero loss, flat RSS, fds and threads."""
    seconds = float(os.environ.get('ROT_CONVERT_LOAD_SECONDS', str(LOAD_SECONDS)))
    _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, LOAD_RATE, seconds,
                    'load')


@pytest.mark.long
def test_sustained_load_long(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """Reliable QoS at 1 kHz for 10 minutes (``make test-long``)."""
    seconds = float(os.environ.get('ROT_CONVERT_LONG_LOAD_SECONDS', '600'))
    _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, LOAD_RATE_LONG,
                    seconds, 'load_long')


# -- 3. faults -------------------------------------------------------------------------------

def _rate(status):
    value = status_values(status).get('input rate (Hz)', 'unknown')
    return None if value == 'unknown' else float(value)


def test_publisher_killed_and_restarted(ros_processes, ros_executor, ros_context,
                                        tmp_path) -> None:
    """SIGKILL the publisher: the gap is a rate drop on /diagnostics, the new stream converts."""
    from diagnostic_msgs.msg import DiagnosticArray
    from diagnostic_msgs.msg import DiagnosticStatus

    node = ros_processes.start('converter', *converter_args(
        'pk', '/pk/input', input_qos='reliable', input_qos_depth=1000,
        diagnostics_period=0.25))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    sink = IndexSink(harness, '/pk/quaternion')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(1000))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    first = Publisher(ros_processes.domain_id, tmp_path / 'pk-1.log', '/pk/input', 200.0, 60.0)
    second = None
    try:
        first.wait_publishing()
        assert harness.spin_until(lambda: len(sink.indices) >= 400, 20.0)
        flowing = wait_status(harness, diagnostics, 'pk', lambda s: (_rate(s) or 0.0) > 150.0)
        first.kill(signal.SIGKILL)
        killed_at = len(conversion_statuses(diagnostics, 'pk'))
        harness.spin_until(lambda: False, 2.5)      # the gap: 10 diagnostics periods
        gap = conversion_statuses(diagnostics, 'pk')[killed_at:]
        second = Publisher(ros_processes.domain_id, tmp_path / 'pk-2.log', '/pk/input', 200.0,
                           5.0, start=1_000_000)
        second.wait_publishing()
        after = wait_status(harness, diagnostics, 'pk', lambda s: (_rate(s) or 0.0) > 100.0)
        assert second.popen.wait(30) == 0, second.output()
        sent = second.sent()
        assert harness.spin_until(lambda: sum(
            i >= 1_000_000 for i in sink.indices) >= sent, 20.0)
    finally:
        first.kill()
        if second is not None:
            second.kill()
    new_stream = [i for i in sink.indices if i >= 1_000_000]
    assert new_stream == list(range(1_000_000, 1_000_000 + sent)), 'new stream lost messages'
    assert len(gap) >= 6, len(gap)
    rates = [_rate(s) for s in gap]
    assert all(s.level == DiagnosticStatus.OK for s in gap), [
        (s.level, s.message) for s in gap]
    assert rates[-1] is not None and rates[-1] < 0.5 * _rate(flowing), rates
    assert any(s.message == 'no input in the last periods' for s in gap), [
        s.message for s in gap]
    assert after.level == DiagnosticStatus.OK
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    write_figures('publisher_killed', {
        'rate_before_hz': _rate(flowing), 'rates_in_gap_hz': rates,
        'levels_in_gap': sorted({int.from_bytes(s.level, 'little') for s in gap}),
        'new_stream_sent': sent, 'new_stream_converted': len(new_stream),
        'rate_after_hz': _rate(after)})


def test_node_killed_and_restarted(ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """SIGKILL the node while a publisher runs: a restarted node converts the same stream."""
    args = converter_args('nk', '/nk/input', input_qos='reliable', input_qos_depth=1000)
    node = ros_processes.start('converter', *args)
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    sink = IndexSink(harness, '/nk/quaternion')
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    # Keep-last: a reliable keep-all writer would block on the dead reader until its lease
    # runs out; a real driver uses keep-last, and so does this one.
    publisher = Publisher(ros_processes.domain_id, tmp_path / 'nk.log', '/nk/input', 200.0,
                          14.0, keep_all=False)
    try:
        publisher.wait_publishing()
        assert harness.spin_until(lambda: len(sink.indices) >= 300, 20.0)
        node.kill()
        # What the killed node had sent may still be on its way (a loaded machine delays
        # the sink): take the count once nothing has arrived for a second.
        killed = -1
        deadline = time.monotonic() + 20.0
        while killed != len(sink.indices) and time.monotonic() < deadline:
            killed = len(sink.indices)
            harness.spin_until(lambda: False, 1.0)
        restarted = ros_processes.start('converter', *args)
        assert restarted.wait_for_output(NODE_UP, 30.0), restarted.output()
        assert harness.spin_until(lambda: len(sink.indices) >= killed + 400, 30.0), (
            'the restarted node does not convert the stream')
        assert publisher.popen.poll() is None, 'the publisher died with the node'
        assert publisher.popen.wait(40) == 0, publisher.output()
        sent = publisher.sent()
        harness.spin_until(lambda: sink.indices and sink.indices[-1] == sent - 1, 20.0)
    finally:
        publisher.kill()
    resumed = sink.indices[killed:]
    assert resumed and resumed[-1] == sent - 1, 'the end of the stream was not converted'
    # After the restart the stream is converted without a gap.
    tail = [i for i in resumed if i >= resumed[0]]
    assert tail == list(range(tail[0], sent)), 'messages lost after the restart'
    assert restarted.popen.poll() is None and 'Traceback' not in restarted.output()
    write_figures('node_killed', {
        'sent': sent, 'converted_before_kill': killed,
        'first_index_after_restart': resumed[0], 'converted_after_restart': len(tail)})


def _param(name: str, value):
    from rcl_interfaces.msg import Parameter
    from rcl_interfaces.msg import ParameterType
    from rcl_interfaces.msg import ParameterValue
    if isinstance(value, bool):
        v = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    elif isinstance(value, int):
        v = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    elif isinstance(value, float):
        v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
    elif isinstance(value, list):
        v = ParameterValue(type=ParameterType.PARAMETER_STRING_ARRAY, string_array_value=value)
    else:
        v = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    return Parameter(name=name, value=v)


#: Two consistent settings: an Euler output is right in one of them or the node mixed them.
SETTINGS = ({'euler_sequence': 'xyz', 'angle_unit': 'rad'},
            {'euler_sequence': 'ZYX', 'angle_unit': 'deg'})
#: Changes that must be rejected with a reason (whole, even where one part is valid).
INVALID = (
    {'euler_sequence': 'xyzx'}, {'angle_unit': 'grad'}, {'quaternion_sign': 'sometimes'},
    {'outputs': ['quaternion', 'bogus']}, {'gimbal_warn_margin_deg': 100.0},
    {'norm_tolerance': 0.5}, {'input_type': 'imu'}, {'diagnostics_period': 0.0},
    {'euler_sequence': 5}, {'euler_sequence': 'ZYX', 'angle_unit': 'grad'},
    {'euler_sequence': 'XYZ', 'angle_unit': 'deg', 'max_norm_error': -1.0},
)


#: Parameter changes of the test below, one every 10 ms at most.
PARAMETER_CHANGES = 800


def test_parameters_changed_under_load(ros_processes, ros_executor, ros_context,
                                       tmp_path) -> None:
    """
    800 changes, valid and invalid, at up to 100 a second while 500 messages a second flow.

    The pace is the test's aim, not a requirement (on a busy machine the test itself may be
    slower): every change must be answered, and every output converted with one setting.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import Vector3Stamped
    from rcl_interfaces.srv import SetParametersAtomically

    node = ros_processes.start('converter', *converter_args(
        'pc', '/pc/input', input_qos='reliable', input_qos_depth=1000,
        output_qos_depth=1000, outputs='[euler]'))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    eulers: List[tuple] = []
    euler_sink = RawSink(harness.node, Vector3Stamped, '/pc/euler', on_message=lambda data: (
        eulers.append((header_index(data), *stamped_doubles(data, 3)))))
    client = harness.node.create_client(SetParametersAtomically, '/pc/set_parameters_atomically')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    assert client.wait_for_service(timeout_sec=20.0)
    warm = warm_up_outputs(harness, warm_publisher(harness, '/pc/input'), lambda: len(eulers),
                           diagnostics, 'pc')
    offset = len(eulers)
    bound = 60.0
    # The stream lasts until the changes are done (SIGINT ends it with its count).
    publisher = Publisher(ros_processes.domain_id, tmp_path / 'pc.log', '/pc/input', 500.0,
                          bound + 30.0)
    rng = random.Random(9)
    results = {'valid_accepted': 0, 'invalid_rejected': 0}
    try:
        publisher.wait_publishing()
        started = time.monotonic()
        calls = []
        # One change every 10 ms, with up to 4 requests in flight (a client that waited for
        # each answer would measure its own round trip; one that never waited would overrun
        # the service's request queue, depth 10 by the ROS default, and lose requests).
        while len(calls) < PARAMETER_CHANGES and time.monotonic() < started + bound:
            spin_to(harness, started + len(calls) * 0.01)
            assert harness.spin_until(lambda: sum(
                not f.done() for *_, f in calls) < 4, 15.0), 'parameter service did not answer'
            valid = len(calls) % 2 == 0
            change = SETTINGS[(len(calls) // 2) % 2] if valid else rng.choice(INVALID)
            request = SetParametersAtomically.Request(
                parameters=[_param(n, v) for n, v in change.items()])
            calls.append((change, valid, client.call_async(request)))
        k = len(calls)
        seconds = time.monotonic() - started
        assert harness.spin_until(lambda: all(f.done() for *_, f in calls), 20.0), (
            'parameter service did not answer')
        for change, valid, future in calls:
            result = future.result().result
            if valid:
                assert result.successful, (change, result.reason)
                results['valid_accepted'] += 1
            else:
                assert not result.successful, f'{change} was accepted'
                assert result.reason.strip(), f'{change} rejected without a reason'
                results['invalid_rejected'] += 1
        assert k == PARAMETER_CHANGES, f'only {k} changes answered in {seconds:.0f} s'
        publisher.popen.send_signal(signal.SIGINT)
        assert publisher.popen.wait(30) == 0, publisher.output()
        sent = publisher.sent()
        harness.spin_until(lambda: len(eulers) - offset + euler_sink.lost >= sent, 30.0)
        status = wait_status(harness, diagnostics, 'pc',
                             lambda s: counts(s).get('received') == warm + sent)
    finally:
        publisher.kill()
    changes_per_second = k / seconds
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    assert counts(status)['converted'] == warm + sent, counts(status)
    eulers = eulers[offset:]
    behind = sink_fell_behind(sent, len(eulers), euler_sink.lost)
    skip_for_harness([behind] if behind else [], {'sent': sent, 'euler_outputs': len(eulers)})
    assert sorted(i for i, *_ in eulers) == list(range(sent)), 'euler outputs lost'
    seen = [0, 0]
    for index, a, b, c in eulers:
        x, y, z, w = quaternion_of(index)
        ref = Rotation.from_quat([x, y, z, w])
        matches = []
        for n, setting in enumerate(SETTINGS):
            angles = [a, b, c]
            if setting['angle_unit'] == 'deg':
                angles = [math.radians(v) for v in angles]
            rebuilt = Rotation.from_euler(setting['euler_sequence'], angles)
            if float((rebuilt * ref.inv()).magnitude()) < 1e-9:
                matches.append(n)
        assert matches, f'message {index} was converted with a mixed setting: {(a, b, c)}'
        for n in matches:
            seen[n] += 1
    assert all(seen), f'only one setting was ever applied: {seen}'
    assert node.popen.poll() is None and 'Traceback' not in node.output()
    write_figures('parameters', {
        'messages_sent': sent, 'euler_outputs': len(eulers), 'changes': k,
        'changes_per_second': round(changes_per_second, 1), **results,
        'outputs_in_setting': {'xyz rad': seen[0], 'ZYX deg': seen[1]}})


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_under_load_ends_cleanly(ros_processes, ros_executor, ros_context, tmp_path,
                                        sig) -> None:
    """SIGINT and SIGTERM under 1 kHz load: exit status 0 within 2 s."""
    node = ros_processes.start('converter', *converter_args(
        'sg', '/sg/input', input_qos='reliable', input_qos_depth=1000))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    sink = IndexSink(harness, '/sg/quaternion')
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    publisher = Publisher(ros_processes.domain_id, tmp_path / 'sg.log', '/sg/input', 1000.0,
                          30.0, keep_all=False)
    try:
        publisher.wait_publishing()
        assert harness.spin_until(lambda: len(sink.indices) >= 2000, 20.0), len(sink.indices)
        sent_at = time.monotonic()
        os.kill(node.pid, sig)
        status = node.wait(5.0)
        took = time.monotonic() - sent_at
    finally:
        publisher.kill()
    assert status == 0, (status, node.output()[-2000:])
    assert took < 2.0, took
    assert 'Traceback' not in node.output()
    assert not node.group_alive()
    write_figures(f'signal_{signal.Signals(sig).name}', {
        'exit_status': status, 'seconds_to_exit': round(took, 3),
        'converted_before': len(sink.indices)})


# -- 4. QoS and time -------------------------------------------------------------------------

def test_incompatible_qos_is_reported(ros_processes, ros_executor, ros_context) -> None:
    """A best-effort publisher on a reliable input, a reliable reader of a best-effort output."""
    from diagnostic_msgs.msg import DiagnosticArray
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import QuaternionStamped
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy

    reliable_in = ros_processes.start('converter', *converter_args(
        'qi', '/qi/input', input_qos='reliable', diagnostics_period=0.25))
    best_effort_out = ros_processes.start('converter', *converter_args(
        'qo', '/qo/input', output_qos='sensor_data', diagnostics_period=0.25))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(1000))
    for process in (reliable_in, best_effort_out):
        assert process.wait_for_output(NODE_UP, 30.0), process.output()
    harness.node.create_publisher(
        QuaternionStamped, '/qi/input',
        QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT))
    harness.node.create_subscription(
        QuaternionStamped, '/qo/quaternion', lambda _: None,
        QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    figures = {}
    for name in ('qi', 'qo'):
        status = wait_status(harness, diagnostics, name, lambda s: counts(s).get(
            'incompatible QoS events', 0) >= 1, every=True)
        warned = [s for s in conversion_statuses(diagnostics, name)
                  if s.level == DiagnosticStatus.WARN]
        assert warned, 'no WARN status after an incompatible-QoS event'
        status = warned[0]
        assert 'incompatible QoS' in status.message, status.message
        figures[name] = {'level': 'WARN', 'message': status.message,
                         'events': counts(status)['incompatible QoS events']}
        # The next periods go back to OK: a mismatch is a warning, not a lasting error.
        later = wait_status(harness, diagnostics, name, lambda s: s.level == DiagnosticStatus.OK)
        assert counts(later)['incompatible QoS events'] >= 1
    for process in (reliable_in, best_effort_out):
        assert 'incompatible QoS' in process.output()
        assert process.popen.poll() is None
    write_figures('incompatible_qos', figures)


def test_sim_time_rates_follow_the_clock(ros_processes, ros_executor, ros_context) -> None:
    """use_sim_time: rates per simulated second; a clock that stands still breaks nothing."""
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray
    from geometry_msgs.msg import QuaternionStamped
    from rosgraph_msgs.msg import Clock

    node = ros_processes.start('converter', *converter_args(
        'simt', '/simt/input', use_sim_time='true', diagnostics_period=1.0))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    clock_pub = harness.publisher(Clock, '/clock')
    input_pub = harness.publisher(QuaternionStamped, '/simt/input')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(1000))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    harness.wait_matched(30.0)
    msg = QuaternionStamped()
    msg.quaternion.w = 1.0
    sim_ns = 1_000_000_000_000

    def run(wall_seconds: float, sim_per_tick_ns: int) -> None:
        nonlocal sim_ns
        end = time.monotonic() + wall_seconds
        start = time.monotonic()
        tick = 0
        while time.monotonic() < end:
            sim_ns += sim_per_tick_ns
            clock_pub.publish(Clock(clock=Time(sec=sim_ns // 10 ** 9,
                                               nanosec=sim_ns % 10 ** 9)))
            input_pub.publish(msg)       # one message per clock tick, 100 ticks a wall second
            tick += 1
            spin_to(harness, start + tick * 0.01)

    # Simulated time at twice the wall clock: one message per 20 simulated ms = 50 per
    # simulated second (100 per wall second).
    run(6.0, 20_000_000)
    statuses = conversion_statuses(diagnostics, 'simt')
    assert len(statuses) >= 6, len(statuses)    # 1 simulated s = 0.5 wall s
    fast_rates = [_rate(s) for s in statuses[-3:]]
    assert all(r is not None and 40.0 <= r <= 60.0 for r in fast_rates), fast_rates
    stamps = [a.header.stamp.sec for a in diagnostics[-3:]]
    assert all(1000 <= s < 10 ** 6 for s in stamps), stamps    # stamped in simulated time
    # The clock stands still (paused simulation): messages still flow, nothing divides by 0.
    before = len(conversion_statuses(diagnostics, 'simt'))
    run(3.0, 0)
    still = conversion_statuses(diagnostics, 'simt')[before:]
    assert len(still) <= 1, 'diagnostics published while simulated time stood still'
    assert node.popen.poll() is None
    # It runs again, at the wall clock's speed: 100 per simulated second once the window
    # (5 periods) no longer holds the messages that came while time stood still.
    run(7.5, 10_000_000)
    resumed = conversion_statuses(diagnostics, 'simt')[before + len(still):]
    assert len(resumed) >= 2, len(resumed)
    rates = [_rate(s) for s in resumed]
    assert all(r is None or math.isfinite(r) for r in rates), rates
    assert rates[-1] is not None and 85.0 <= rates[-1] <= 115.0, rates
    output = node.output()
    assert node.popen.poll() is None
    assert 'Traceback' not in output and 'ZeroDivisionError' not in output, output
    write_figures('sim_time', {'rates_at_2x_hz': fast_rates, 'statuses_while_still': len(still),
                               'rates_after_resume_hz': rates})
