"""
Test the reliability of the ``converter`` node over real DDS.

Fuzzed input, sustained load, faults and restarts, QoS and time.

Every test runs installed executables (``install/rot_convert/lib/rot_convert/converter``,
``make test`` builds them) on a private ROS domain with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (the ``ros_domain`` fixture of ``conftest.py``),
waits with bounds, seeds its generators, and kills the process groups it started.

Long variants: ``pytest -m long test/test_reliability_node.py`` (or ``ROT_CONVERT_LONG=1``)
runs the sustained load for 10 minutes and a larger fuzz; ``ROT_CONVERT_LOAD_SECONDS=N``
sets the load duration of the default run (60 s). Figures of each run are written to
``log/reliability/*.json``.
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
from typing import Dict, List

from conftest import Harness
from conftest import reliable_qos
from conftest import ros_env
import pytest
from reliability_publisher import quaternion_of
from reliability_support import allowed_reasons
from reliability_support import conversion_statuses
from reliability_support import counts
from reliability_support import INPUT_TYPES
from reliability_support import kill_group
from reliability_support import make_case
from reliability_support import proc_stats
from reliability_support import python_script
from reliability_support import rotation_of_quaternion_msg
from reliability_support import status_values
from reliability_support import wait_for_line
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parents[1]
FIGURES = ROOT / 'log' / 'reliability'
OUTPUTS = ('quaternion', 'euler', 'axis_angle', 'matrix')
NODE_UP = 'converting'   # the converter's first log line


def long_run(config) -> bool:
    """Tell whether the long variants were asked for (``-m long`` or ROT_CONVERT_LONG=1)."""
    expression = (config.getoption('markexpr') or '').replace('not long', '')
    return 'long' in expression or os.environ.get('ROT_CONVERT_LONG') == '1'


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
                 start: int = 0, keep_all: bool = True, qos: str = 'reliable') -> None:
        self.log = log
        args = python_script('reliability_publisher.py') + [
            '--topic', topic, '--rate', str(rate), '--duration', str(duration),
            '--start', str(start), '--qos', qos]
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

    def kill(self, sig: int = signal.SIGKILL) -> None:
        """Signal the group and reap it."""
        kill_group(self.popen, sig)
        self._out.close()


class IndexSink:
    """Record the indices of a numbered stream of QuaternionStamped outputs; check values."""

    def __init__(self, harness: Harness, topic: str, depth: int = 10000) -> None:
        from geometry_msgs.msg import QuaternionStamped
        self.indices: List[int] = []
        self.bad_values = 0
        self._check = 0
        harness.node.create_subscription(
            QuaternionStamped, topic, self._on, reliable_qos(depth))

    def _on(self, msg) -> None:
        index = int(msg.header.frame_id)
        self.indices.append(index)
        self._check += 1
        if self._check % 7 == 0:
            q = msg.quaternion
            x, y, z, w = quaternion_of(index)
            dot = abs(q.x * x + q.y * y + q.z * z + q.w * w)
            if not dot > 1.0 - 1e-12:
                self.bad_values += 1


def wait_status(harness: Harness, diagnostics: list, node: str, predicate,
                timeout: float = 20.0):
    """Spin until the newest ``<node>: conversion`` status satisfies ``predicate``."""
    def newest():
        statuses = conversion_statuses(diagnostics, node)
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


def test_fuzz_every_input_type(ros_processes, ros_executor, ros_context, request) -> None:
    """Thousands of generated messages, good and bad, of all nine input types."""
    from diagnostic_msgs.msg import DiagnosticArray
    from diagnostic_msgs.msg import DiagnosticStatus
    from geometry_msgs.msg import QuaternionStamped
    from geometry_msgs.msg import Vector3Stamped
    from std_msgs.msg import Float64MultiArray

    per_type = 5000 if long_run(request.config) else 800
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
        len(outputs[t][name]) >= offsets[t][name] + len(good[t]) for t in INPUT_TYPES
        for name in OUTPUTS) and all(len(errors_of(t)) >= len(bad[t]) for t in INPUT_TYPES),
        120.0), {t: {n: len(outputs[t][n]) - offsets[t][n] for n in outputs[t]}
                 for t in INPUT_TYPES}
    fuzz_seconds = time.monotonic() - fuzz_started

    figures = {'messages_sent': 0, 'converted': 0, 'skipped_no_orientation': 0,
               'refused_by_reason': {}, 'per_input_type': {}}
    for t in INPUT_TYPES:
        # Every good message produced each output, in order, equal to its input.
        for name in OUTPUTS:
            produced = outputs[t][name][offsets[t][name]:]
            assert len(produced) == len(good[t]), (t, name, len(produced), len(good[t]))
            for case, msg in zip(good[t], produced):
                _check_output(case, name, msg)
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
    write_figures('fuzz', figures)


# -- 2. sustained load -------------------------------------------------------------------------

def _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, seconds: float,
                    name: str) -> None:
    from diagnostic_msgs.msg import DiagnosticArray

    rate = 1000.0
    node = ros_processes.start('converter', *converter_args(
        'load', '/load/input', input_qos='reliable', input_qos_depth=1000,
        output_qos_depth=1000))
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    sink = IndexSink(harness, '/load/quaternion')
    diagnostics = harness.collect(DiagnosticArray, '/diagnostics', reliable_qos(100))
    assert node.wait_for_output(NODE_UP, 30.0), node.output()
    publisher = Publisher(ros_processes.domain_id, tmp_path / 'load-pub.log', '/load/input',
                          rate, seconds)
    samples = []
    try:
        publisher.wait_publishing()
        started = time.monotonic()
        next_sample = started
        while publisher.popen.poll() is None and time.monotonic() < started + seconds + 60:
            harness.spin_until(lambda: False, 0.05)
            if time.monotonic() >= next_sample:
                samples.append((time.monotonic() - started, proc_stats(node.pid),
                                len(sink.indices)))
                next_sample += 1.0
        assert publisher.popen.wait(30) == 0, publisher.output()
        sent = publisher.sent()
        harness.spin_until(lambda: len(sink.indices) >= sent, 30.0)
        elapsed = time.monotonic() - started
        samples.append((elapsed, proc_stats(node.pid), len(sink.indices)))
        status = wait_status(harness, diagnostics, 'load',
                             lambda s: counts(s).get('received') == sent)
    finally:
        publisher.kill()
    assert sent == int(rate * seconds)
    lost = sent - len(set(sink.indices))
    duplicated = len(sink.indices) - len(set(sink.indices))
    assert set(sink.indices) == set(range(sent)), f'{lost} lost'
    assert duplicated == 0 and sink.bad_values == 0
    assert sink.indices == sorted(sink.indices), 'reordered'
    c = counts(status)
    assert c['converted'] == sent and c['rejected'] == 0, c
    warm = min(15.0, 0.25 * seconds)
    after = [s for t, s, _ in samples if t >= warm]
    base = after[:5]
    tail = after[-5:]
    rss_growth = statistics.median(s['rss_kib'] for s in tail) - statistics.median(
        s['rss_kib'] for s in base)
    rss_max_growth = max(s['rss_kib'] for s in after) - statistics.median(
        s['rss_kib'] for s in base)
    figures = {
        'duration_s': round(elapsed, 1), 'rate_hz': rate, 'messages_sent': sent,
        'converted': c['converted'], 'received_by_sink': len(sink.indices), 'lost': lost,
        'duplicated': duplicated, 'refused': c['rejected'],
        'rss_kib_after_warmup': statistics.median(s['rss_kib'] for s in base),
        'rss_kib_end': statistics.median(s['rss_kib'] for s in tail),
        'rss_growth_kib': rss_growth, 'rss_max_growth_kib': rss_max_growth,
        'fds': [base[0]['fds'], max(s['fds'] for s in after)],
        'threads': [base[0]['threads'], max(s['threads'] for s in after)],
        'input_rate_reported_hz': status_values(status).get('input rate (Hz)'),
    }
    write_figures(name, figures)
    assert rss_growth < 2048, figures
    assert max(s['fds'] for s in after) <= max(s['fds'] for s in base), figures
    assert max(s['threads'] for s in after) <= max(s['threads'] for s in base), figures
    assert node.popen.poll() is None and 'Traceback' not in node.output()


def test_sustained_load(ros_processes, ros_executor, ros_context, tmp_path, request) -> None:
    """Reliable QoS at 1 kHz for 60 s: zero loss, flat RSS, fds and threads."""
    if long_run(request.config):
        pytest.skip('the long run replaces this one (test_sustained_load_long)')
    seconds = float(os.environ.get('ROT_CONVERT_LOAD_SECONDS', '60'))
    _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, seconds, 'load')


@pytest.mark.long
def test_sustained_load_long(ros_processes, ros_executor, ros_context, tmp_path,
                             request) -> None:
    """Reliable QoS at 1 kHz for 10 minutes (``pytest -m long``)."""
    if not long_run(request.config):
        pytest.skip('long variant: run with `pytest -m long` or ROT_CONVERT_LONG=1')
    seconds = float(os.environ.get('ROT_CONVERT_LONG_LOAD_SECONDS', '600'))
    _sustained_load(ros_processes, ros_executor, ros_context, tmp_path, seconds, 'load_long')
