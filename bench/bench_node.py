#!/usr/bin/env python3
"""
Benchmark the converter node against rclpy's own ceiling, all in one run.

A paced source process publishes reliable (depth 100) input at a ladder of rates to the
system under test (SUT), whose outputs a sink process counts and times. Systems:

- ``direct``: no SUT, the sink subscribes to the source (the harness's own ceiling);
- ``direct3``: no SUT, three sinks subscribed to the source: the harness's ceiling for
  systems with three outputs;
- ``relay``: a plain rclpy relay, one output per input (the ceiling: republishing alone);
- ``relay_events``: the same relay on the EventsExecutor;
- ``raw_relay3``: raw subscription, three ``publish(bytes)`` of outputs built from the input
  bytes, EventsExecutor: the limit of any Python node with three outputs;
- ``raw_relay3_imu`` and ``raw_relay6_imu``: the same with Imu input, and with three more
  outputs of the sizes of the Euler uncertainty outputs: what three more outputs cost a
  node that does no math (beside ``converter_imu`` and ``converter_imu_uncertainty``);
- ``equal_relay``: a relay publishing the converter's default outputs without converting;
- ``converter``: the installed ``converter`` with its default outputs,
  :data:`CONVERTER_RAW_PARAMETERS` and ``--raw-param``;
- ``converter_imu`` and ``converter_imu_uncertainty``: Imu input, the default outputs, and
  those with ``euler_covariance``, ``euler_stddev`` and ``euler_rate``;
- ``converter_odometry`` (Odometry in, the default outputs: the orientation alone),
  ``converter_odometry_whole`` (those and the whole ``odometry``, NED/FRD, a mounting of
  (5, 0, 30) degrees), ``converter_odometry_quaternion`` and
  ``converter_odometry_only_whole`` (one output each: ``quaternion`` or ``odometry``, the
  same frames);
- ``converter_fastdds_default``: the same with Fast DDS's own transports
  (``FASTDDS_BUILTIN_TRANSPORTS=DEFAULT``) instead of its profile ``config/fastdds.xml``;
- ``equal_relay_matrix`` and ``converter_all_matrix``: matrix input, all four outputs;
- ``converter_baseline``: with ``--baseline DIR``, the converter installed in the tree
  ``DIR`` (an export of an older commit, built), as ``converter``: the before/after of a
  change side by side in one run (and ``converter_imu_uncertainty_baseline``, as
  ``converter_imu_uncertainty``).

Each system runs ``--rounds`` ladders, the systems alternating, and keeps its best. One sink
process per output topic (``--one-sink`` for one process with every topic), so that the
figures measure the system, not the sink. For each: the highest rate with zero loss (a ladder
doubling to the first loss, then steps of ``--step`` (15 %) up from the last lossless rate),
latency header stamp -> sink receipt (p50, p99, max), CPU seconds
of the SUT per 1,000 input messages (utime + stime from /proc), peak RSS (VmHWM), and ratios
against the relays. Start-up: process spawn -> first output at the sink, for the converter and
the relay, against a bare rclpy node's spawn -> its first publish. ``--imports`` measures import
times and checks that scipy is never imported by the node or the CLI. ``--pose-array``
compares PoseArray input (N poses a message) with single QuaternionStamped input.

The targets of the raw-CDR path (``converter`` against the relays, the harness's ceiling
``direct3`` beside them) are printed from the same run.

Usage (from the repository root, after ``colcon build``)::

    python bench/bench_node.py --quick     # about 4 minutes: checks that everything runs
    python bench/bench_node.py             # the full run of BENCHMARKS.md
"""

import argparse
import contextlib
import json
import os
import queue
import signal
import statistics
import subprocess
import sys
import threading
import time
from typing import Callable, Dict, Iterator, List, Optional, Tuple

import common

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
CONVERTER = os.path.join(ROOT, 'install', 'rot_convert', 'lib', 'rot_convert', 'converter')
PARAMS = os.path.join(ROOT, 'install', 'rot_convert', 'share', 'rot_convert', 'config',
                      'params.yaml')
DEFAULT_OUTPUTS = ('quaternion', 'euler', 'axis_angle')
#: A start slower than this waited for a periodic discovery announcement (3 s in Fast DDS).
SLOW_DISCOVERY_S = 2.0
ALL_OUTPUTS = ('quaternion', 'euler', 'axis_angle', 'matrix')
#: The Euler uncertainty outputs of an Imu.
UNCERTAINTY_OUTPUTS = ('euler_covariance', 'euler_stddev', 'euler_rate')

#: Frame parameters of the whole-message systems: NED/FRD and a mounting that is no quarter
#: turn, so that every field is rotated with arithmetic (not reordered).
NED_FRD_MOUNTED = {'input_world_frame': 'ned', 'input_body_frame': 'frd',
                   'mounting_rpy_deg': '[5.0,0.0,30.0]'}
#: Extra parameters of ``converter`` (the installed converter, whose path is raw CDR).
CONVERTER_RAW_PARAMETERS: Dict[str, str] = {}


class Child:
    """A child process with a JSON-lines command channel and bounded waits."""

    started = 0

    def __init__(self, name: str, argv: List[str], env: dict, log_dir: str,
                 commands: bool = True) -> None:
        self.name = name
        Child.started += 1
        self.log = open(os.path.join(log_dir, '%03d-%s.log' % (Child.started, name)), 'w')
        self.spawn_ns = time.time_ns()
        self.proc = subprocess.Popen(
            argv, env=env, cwd=HERE, stdin=subprocess.PIPE if commands else subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=self.log, text=True)
        self.lines: 'queue.Queue[str]' = queue.Queue()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    @property
    def pid(self) -> int:
        """Return the pid that runs the program (the venv's re-exec keeps the pid)."""
        return self.proc.pid

    def _read(self) -> None:
        """Forward stdout lines to the queue."""
        assert self.proc.stdout is not None
        for line in self.proc.stdout:
            self.lines.put(line)

    def line(self, timeout: float) -> dict:
        """Return the next JSON line of stdout, waiting at most ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise TimeoutError('%s said nothing in %.0f s' % (self.name, timeout))
            try:
                text = self.lines.get(timeout=remaining)
            except queue.Empty:
                continue
            text = text.strip()
            if text.startswith('{'):
                return json.loads(text)

    def send(self, command: str) -> None:
        """Send a command without waiting for its answer."""
        assert self.proc.stdin is not None
        self.proc.stdin.write(command + '\n')
        self.proc.stdin.flush()

    def ask(self, command: str, timeout: float = 30.0) -> dict:
        """Send a command and return its JSON answer."""
        self.send(command)
        return self.line(timeout)

    def stop(self, timeout: float = 5.0) -> Optional[int]:
        """End the process: ``quit`` or SIGINT, then SIGKILL after ``timeout``."""
        if self.proc.poll() is None:
            try:
                if self.proc.stdin is not None:
                    self.proc.stdin.write('quit\n')
                    self.proc.stdin.flush()
                    self.proc.stdin.close()
                else:
                    self.proc.send_signal(signal.SIGINT)
            except (BrokenPipeError, OSError):
                self.proc.send_signal(signal.SIGINT)
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.proc.send_signal(signal.SIGINT)
                try:
                    self.proc.wait(timeout)
                except subprocess.TimeoutExpired:
                    self.proc.kill()
                    self.proc.wait(timeout)
        self.log.close()
        return self.proc.returncode


class SinkGroup:
    """
    Several sink processes (one per output topic) that answer like one sink.

    A command goes to every sink before any answer is read. Counts and first receipt times
    are merged (a topic that two sinks count, as in ``direct3``, becomes ``NAME#2``), and
    latencies are pooled from every sink's raw values before the percentiles.
    """

    def __init__(self, sinks: List[Child]) -> None:
        self.sinks = sinks
        self.name = '+'.join(sink.name for sink in sinks)

    def line(self, timeout: float) -> dict:
        """Return the next JSON line of every sink (the first one's)."""
        return [sink.line(timeout) for sink in self.sinks][0]

    @staticmethod
    def _merge(answers: List[dict]) -> dict:
        merged: dict = {}
        for answer in answers:
            for name, value in answer.items():
                key, index = name, 1
                while key in merged:
                    index += 1
                    key = '%s#%d' % (name, index)
                merged[key] = value
        return merged

    def ask(self, command: str, timeout: float = 30.0) -> dict:
        """Send a command to every sink and return the merged answer."""
        word = 'report raw' if command == 'report' else command
        for sink in self.sinks:
            sink.send(word)
        answers = [sink.line(timeout) for sink in self.sinks]
        if command == 'counts':
            return self._merge(answers)
        if command == 'report':
            pooled = sorted(v for answer in answers for v in answer.get('latency_ns', ()))
            return {'counts': self._merge([a['counts'] for a in answers]),
                    'first_ns': self._merge([a['first_ns'] for a in answers]),
                    'latency_ms': common.percentiles(pooled)}
        return answers[0]


class System:
    """One system under test: how to start it and which topics it outputs."""

    def __init__(self, name: str, input_type: str, topics: List[str],
                 argv: Optional[List[str]], label: str) -> None:
        self.name = name
        self.input_type = input_type
        self.topics = topics
        self.argv = argv
        self.label = label


def _site(root: str) -> str:
    """Return the install space's site-packages of the source tree ``root``."""
    return os.path.join(root, 'install', 'rot_convert', 'lib', 'python%d.%d' % (
        sys.version_info.major, sys.version_info.minor), 'site-packages')


def _converter_argv(input_type: str, outputs: tuple, executor: Optional[str],
                    extra: Optional[Dict[str, str]] = None,
                    root: Optional[str] = None) -> List[str]:
    """
    Return the command line of the installed converter under the benchmark's QoS.

    ``root``: another source tree whose install space runs instead (``env`` sets its
    ``PYTHONPATH`` and execs the converter, so the pid measured is the converter's).
    """
    argv = [CONVERTER, '--ros-args']
    params = PARAMS
    if root is not None:
        argv[0] = os.path.join(root, 'install', 'rot_convert', 'lib', 'rot_convert',
                               'converter')
        argv = ['env', 'PYTHONPATH=' + _site(root)] + argv
        params = os.path.join(root, 'install', 'rot_convert', 'share', 'rot_convert',
                              'config', 'params.yaml')
    if os.path.exists(params):
        argv += ['--params-file', params]
    overrides = {
        'input_type': input_type, 'outputs': '[%s]' % ','.join(outputs),
        'input_qos': 'reliable', 'output_qos': 'reliable',
        'input_qos_depth': str(common.QOS_DEPTH), 'output_qos_depth': str(common.QOS_DEPTH),
    }
    if executor:
        overrides['executor'] = executor
    overrides.update(extra or {})
    for key, value in overrides.items():
        argv += ['-p', '%s:=%s' % (key, value)]
    return argv + ['-r', 'input:=' + common.INPUT_TOPIC]


def make_systems(executor: Optional[str], poses: int,
                 raw_parameters: Optional[Dict[str, str]] = None,
                 baseline: Optional[str] = None) -> Dict[str, System]:
    """Return every system the benchmark knows, by name (``baseline``: see --baseline)."""
    py = sys.executable
    relay = [py, os.path.join(HERE, 'relay.py')]

    def stamped(prefix: str, outputs: tuple) -> List[str]:
        return ['%s/%s:%s' % (prefix, name, 'count' if name == 'matrix' else 'stamped')
                for name in outputs]

    systems = {
        'direct': System('direct', 'quaternion', [common.INPUT_TOPIC + ':stamped'], None,
                         'no SUT: source -> sink'),
        'direct3': System('direct3', 'quaternion', [common.INPUT_TOPIC + ':stamped'] * 3, None,
                          'no SUT: source -> 3 sinks (the ceiling for 3 outputs)'),
        'raw_relay3': System(
            'raw_relay3', 'quaternion', stamped('/bench_relay', DEFAULT_OUTPUTS),
            relay + ['--mode', 'raw3', '--executor', 'events'],
            'raw 3-output relay, EventsExecutor'),
        'raw_relay3_wait_set': System(
            'raw_relay3_wait_set', 'quaternion', stamped('/bench_relay', DEFAULT_OUTPUTS),
            relay + ['--mode', 'raw3', '--executor', 'wait_set'],
            "raw 3-output relay, the converter's WaitSetExecutor"),
        'raw_relay3_imu': System(
            'raw_relay3_imu', 'imu', stamped('/bench_relay', DEFAULT_OUTPUTS),
            relay + ['--mode', 'raw3', '--input-type', 'imu', '--executor', 'events'],
            'raw 3-output relay, Imu in, EventsExecutor'),
        'raw_relay6_imu': System(
            'raw_relay6_imu', 'imu', stamped('/bench_relay', DEFAULT_OUTPUTS)
            + ['/bench_relay/euler_covariance:count', '/bench_relay/euler_stddev:stamped',
               '/bench_relay/euler_rate:stamped'],
            relay + ['--mode', 'raw6', '--input-type', 'imu', '--executor', 'events'],
            'raw 6-output relay, Imu in (the sizes of the Euler uncertainty outputs), '
            'EventsExecutor'),
        'relay': System('relay', 'quaternion', ['/bench_relay/out:stamped'],
                        relay + ['--mode', 'plain'], 'plain relay (1 output)'),
        'relay_events': System('relay_events', 'quaternion', ['/bench_relay/out:stamped'],
                               relay + ['--mode', 'plain', '--executor', 'events'],
                               'plain relay, EventsExecutor'),
        'equal_relay_events': System(
            'equal_relay_events', 'quaternion', stamped('/bench_relay', DEFAULT_OUTPUTS),
            relay + ['--mode', 'equal', '--executor', 'events'],
            'equal-output relay, EventsExecutor'),
        'equal_relay': System(
            'equal_relay', 'quaternion', stamped('/bench_relay', DEFAULT_OUTPUTS),
            relay + ['--mode', 'equal'], 'equal-output relay (3 outputs)'),
        'converter': System(
            'converter', 'quaternion', stamped('/rot_convert', DEFAULT_OUTPUTS),
            _converter_argv('quaternion', DEFAULT_OUTPUTS, executor, raw_parameters),
            'converter, default outputs'),
        'converter_fastdds_default': System(
            'converter_fastdds_default', 'quaternion', stamped('/rot_convert', DEFAULT_OUTPUTS),
            ['env', 'FASTDDS_BUILTIN_TRANSPORTS=DEFAULT'] + _converter_argv(
                'quaternion', DEFAULT_OUTPUTS, executor, raw_parameters),
            "converter, default outputs, Fast DDS's own transports (not config/fastdds.xml)"),
        'converter_imu': System(
            'converter_imu', 'imu', stamped('/rot_convert', DEFAULT_OUTPUTS),
            _converter_argv('imu', DEFAULT_OUTPUTS, executor), 'converter, Imu in'),
        'converter_imu_uncertainty': System(
            'converter_imu_uncertainty', 'imu', stamped('/rot_convert', DEFAULT_OUTPUTS)
            + ['/rot_convert/euler_covariance:count', '/rot_convert/euler_stddev:stamped',
               '/rot_convert/euler_rate:stamped'],
            _converter_argv('imu', DEFAULT_OUTPUTS + UNCERTAINTY_OUTPUTS, executor),
            'converter, Imu in, + euler_covariance, euler_stddev, euler_rate'),
        'converter_odometry': System(
            'converter_odometry', 'odometry', stamped('/rot_convert', DEFAULT_OUTPUTS),
            _converter_argv('odometry', DEFAULT_OUTPUTS, executor),
            'converter, Odometry in, default outputs (the orientation alone)'),
        'converter_odometry_whole': System(
            'converter_odometry_whole', 'odometry', stamped('/rot_convert', DEFAULT_OUTPUTS)
            + ['/rot_convert/odometry:stamped'],
            _converter_argv('odometry', DEFAULT_OUTPUTS + ('odometry',), executor,
                            NED_FRD_MOUNTED),
            'converter, Odometry in, default outputs + odometry (whole), NED/FRD mounted'),
        'converter_odometry_quaternion': System(
            'converter_odometry_quaternion', 'odometry', stamped('/rot_convert',
                                                                 ('quaternion',)),
            _converter_argv('odometry', ('quaternion',), executor, NED_FRD_MOUNTED),
            'converter, Odometry in, quaternion only, NED/FRD mounted'),
        'converter_odometry_only_whole': System(
            'converter_odometry_only_whole', 'odometry', ['/rot_convert/odometry:stamped'],
            _converter_argv('odometry', ('odometry',), executor, NED_FRD_MOUNTED),
            'converter, Odometry in, odometry (whole) only, NED/FRD mounted'),
        'converter_single': System(
            'converter_single', 'quaternion', stamped('/rot_convert', DEFAULT_OUTPUTS),
            _converter_argv('quaternion', DEFAULT_OUTPUTS, 'single'),
            'converter (raw-CDR path), default outputs, executor single'),
        'equal_relay_matrix': System(
            'equal_relay_matrix', 'matrix', stamped('/bench_relay', ALL_OUTPUTS),
            relay + ['--mode', 'equal', '--input-type', 'matrix', '--outputs',
                     ','.join(ALL_OUTPUTS)], 'equal-output relay, matrix in, 4 outputs'),
        'converter_all_matrix': System(
            'converter_all_matrix', 'matrix', stamped('/rot_convert', ALL_OUTPUTS),
            _converter_argv('matrix', ALL_OUTPUTS, executor),
            'converter, matrix in, all outputs'),
        'converter_pose_array': System(
            'converter_pose_array', 'pose_array', ['/rot_convert/quaternions:stamped',
                                                   '/rot_convert/euler_array:count',
                                                   '/rot_convert/axis_angle_array:count'],
            _converter_argv('pose_array', DEFAULT_OUTPUTS, executor),
            'converter, pose_array in (N=%d)' % poses),
    }
    if baseline is not None:
        systems['converter_baseline'] = System(
            'converter_baseline', 'quaternion', stamped('/rot_convert', DEFAULT_OUTPUTS),
            _converter_argv('quaternion', DEFAULT_OUTPUTS, executor, raw_parameters,
                            root=os.path.abspath(baseline)),
            'converter of %s, default outputs' % baseline)
        systems['converter_imu_uncertainty_baseline'] = System(
            'converter_imu_uncertainty_baseline', 'imu',
            systems['converter_imu_uncertainty'].topics,
            _converter_argv('imu', DEFAULT_OUTPUTS + UNCERTAINTY_OUTPUTS, executor,
                            root=os.path.abspath(baseline)),
            'converter of %s, Imu in, + the Euler uncertainty outputs' % baseline)
    return systems


class Bench:
    """Run systems through the rate ladder and collect the figures."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.args = args
        self.domain, self.lock = common.lock_domain(args.domain)
        self.env = common.child_env(self.domain)
        # As sourcing install/setup.bash would: the installed executables import the
        # installed package.
        self.env['PYTHONPATH'] = os.pathsep.join(
            p for p in (_site(ROOT), self.env.get('PYTHONPATH')) if p)
        stamp = time.strftime('%Y%m%d-%H%M%S')
        self.log_dir = os.path.join(HERE, 'results', stamp)
        os.makedirs(self.log_dir, exist_ok=True)
        self.children: List[Child] = []

    def spawn(self, name: str, argv: List[str], commands: bool = True) -> Child:
        """Start a child process and remember it for clean-up."""
        child = Child(name, argv, self.env, self.log_dir, commands)
        self.children.append(child)
        return child

    def stop(self, child: 'Child | SinkGroup') -> Optional[int]:
        """Stop a child (or every sink of a group) and forget it."""
        if isinstance(child, SinkGroup):
            codes = [self.stop(sink) for sink in child.sinks]
            return next((code for code in codes if code), codes[0])
        code = child.stop()
        if child in self.children:
            self.children.remove(child)
        return code

    def stop_all(self) -> None:
        """Stop every child still running."""
        for child in list(self.children):
            self.stop(child)

    def harness(self, system: System, best_effort: bool = False) -> tuple:
        """Start the source and the sink (best-effort subscriptions if asked) of a system."""
        py = sys.executable
        sink_argv = [py, os.path.join(HERE, 'sink.py'), '--executor', self.args.sink_executor]
        if best_effort:
            sink_argv.append('--best-effort')
        groups = [[topic] for topic in system.topics] if not self.args.one_sink else [
            system.topics]
        sinks = []
        for topics in groups:
            argv = list(sink_argv)
            for topic in topics:
                argv += ['--topic', topic]
            sinks.append(self.spawn('sink-' + system.name, argv))
        sink = SinkGroup(sinks)
        source = self.spawn('source-' + system.name, [
            py, os.path.join(HERE, 'source.py'), '--input-type', system.input_type,
            '--poses', str(self.args.poses)])
        sink.line(30)
        source.line(30)
        return source, sink

    @contextlib.contextmanager
    def running(self, system: System) -> Iterator[Tuple[Child, 'SinkGroup', Child]]:
        """Start the harness and a fresh system, wait until connected; stop all after."""
        source, sink = self.harness(system)
        sut = self.spawn(system.name, system.argv, commands=False)
        try:
            self.wait_connected(source, sink, sut)
            yield source, sink, sut
        finally:
            self.stop(sut)
            self.stop(source)
            self.stop(sink)

    def wait_connected(self, source: Child, sink: Child, sut: Optional[Child],
                       timeout: float = 30.0) -> None:
        """Publish at 200 msg/s until every output topic has been received."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if sut is not None and sut.proc.poll() is not None:
                raise RuntimeError('%s exited with %s; see %s' % (
                    sut.name, sut.proc.returncode, self.log_dir))
            source.ask('burst 200 0.1')
            source.ask('wait')
            counts = sink.ask('counts')
            if all(counts.values()):
                self.settle(sink)
                return
        raise TimeoutError('no output from %s within %.0f s' % (
            sut.name if sut else 'source', timeout))

    def settle(self, sink: Child, timeout: float = 8.0) -> None:
        """Wait until the counts stay put for 0.5 s, so no warm-up message lands in a rung."""
        deadline = time.monotonic() + timeout
        last = sink.ask('counts')
        while time.monotonic() < deadline:
            time.sleep(0.5)
            counts = sink.ask('counts')
            if counts == last:
                return
            last = counts

    def drain(self, sink: Child, sent: int) -> dict:
        """Wait until every topic got ``sent`` messages or the counts stop moving."""
        deadline = time.monotonic() + 15.0
        last: dict = {}
        still = 0
        while time.monotonic() < deadline:
            counts = sink.ask('counts')
            if all(value >= sent for value in counts.values()):
                break
            still = still + 1 if counts == last else 0
            if still >= 5:
                break
            last = counts
            time.sleep(0.2)
        return sink.ask('report')

    def rung(self, source: Child, sink: Child, sut: Optional[Child], rate: float,
             seconds: float) -> dict:
        """Run one rate and return its figures."""
        sink.ask('reset')
        cpu0 = common.cpu_seconds(sut.pid) if sut else 0.0
        source.ask('burst %g %g' % (rate, seconds))
        sent = source.ask('wait', timeout=seconds * 4 + 30)
        report = self.drain(sink, sent['sent'])
        cpu1 = common.cpu_seconds(sut.pid) if sut else 0.0
        received = min(report['counts'].values())
        extra = max(report['counts'].values()) - sent['sent']
        return {
            'rate': rate, 'sent': sent['sent'], 'achieved_rate': sent['achieved_rate'],
            'received': received, 'lost': max(0, sent['sent'] - received),
            'extra': max(0, extra),
            'counts': report['counts'], 'latency_ms': report['latency_ms'],
            'cpu_per_1000': (cpu1 - cpu0) * 1000.0 / sent['sent'] if sut else None,
        }

    def ladder(self, system: System) -> dict:
        """Run a system through the ladder and the bisection; return its figures."""
        source, sink = self.harness(system)
        sut = None
        try:
            if system.argv is not None:
                sut = self.spawn(system.name, system.argv, commands=False)
            self.wait_connected(source, sink, sut)
            rungs = []
            good: Optional[float] = None
            bad: Optional[float] = None
            for rate in self.args.rates:
                result = self.rung(source, sink, sut, rate, self.args.seconds)
                rungs.append(result)
                _print_rung(system.name, result)
                if result['lost']:
                    bad = rate
                    break
                good = rate
                if result['achieved_rate'] < 0.95 * rate:
                    # The source could not keep up: the rung counts at the rate it reached,
                    # and the ladder ends there (a lower bound of the SUT's lossless rate).
                    good = result['achieved_rate']
                    result['source_limited'] = True
                    print('  (the source reached only %.0f msg/s)' % good)
                    break
                time.sleep(0.3)
            # Steps of --step up from the last lossless rate, to the first loss (at most
            # --refine of them, and never to the rate already lost).
            rate = good
            for _ in range(self.args.refine if bad is not None and good is not None else 0):
                rate = round(rate * self.args.step)
                if rate >= bad:
                    break
                time.sleep(0.5)
                result = self.rung(source, sink, sut, rate, self.args.seconds)
                rungs.append(result)
                _print_rung(system.name, result)
                if result['lost']:
                    bad = rate
                    break
                good = rate
            figures = {'name': system.name, 'label': system.label, 'rungs': rungs,
                       'lossless_rate': good, 'first_lossy_rate': bad,
                       'at_ladder_top': bad is None}
            if sut is not None:
                figures['vm_hwm_kib'] = common.status_kib(sut.pid, 'VmHWM')
                figures['cmdline'] = common.cmdline(sut.pid)
                figures['scipy_loaded'] = _maps_mention(sut.pid, '/site-packages/scipy/')
            return figures
        finally:
            if sut is not None:
                code = self.stop(sut)
                if code not in (0, -signal.SIGINT):
                    print('  note: %s exited with %s' % (system.name, code))
            self.stop(source)
            self.stop(sink)

    def startup_of(self, system: System) -> dict:
        """Return spawn -> first output at the sink, and the idle VmHWM, of one start."""
        source, sink = self.harness(system, best_effort=True)
        sut = None
        try:
            time.sleep(0.5)
            source.ask('burst 200 60')
            # Best-effort links, as the converter's shipped params.yaml has for its input: a
            # reliable link that misses its first sample (the writer matched the reader before
            # the reader matched the writer) waits for the writer's next heartbeat, 3 s in
            # Fast DDS, which would time the middleware, not the node.
            argv = [a.replace('input_qos:=reliable', 'input_qos:=sensor_data')
                    for a in system.argv]
            if 'relay.py' in ' '.join(argv):
                argv += ['--input-qos', 'best_effort']
            sut = self.spawn(system.name + '-startup', argv, commands=False)
            deadline = time.monotonic() + 30
            while time.monotonic() < deadline:
                counts = sink.ask('counts')
                if any(counts.values()):
                    break
                time.sleep(0.02)
            first = [ns for ns in sink.ask('report')['first_ns'].values() if ns]
            if not first:
                raise TimeoutError('%s gave no output in 30 s' % system.name)
            time.sleep(1.0)
            found = {'startup_s': (min(first) - sut.spawn_ns) / 1e9,
                     'vm_hwm_kib': common.status_kib(sut.pid, 'VmHWM')}
            ready = _log_stamp_ns(sut.log.name, 'converting ')
            if ready:
                found['ready_s'] = (ready - sut.spawn_ns) / 1e9
            return found
        finally:
            if sut is not None:
                self.stop(sut)
            self.stop(source)
            self.stop(sink)

    def bare_startup(self) -> dict:
        """Return spawn -> first publish, -> first delivery, and the VmHWM of a bare node."""
        sink = self.spawn('sink-bare', [sys.executable, os.path.join(HERE, 'sink.py'),
                                        '--topic', '/bench_bare/out:stamped', '--best-effort'])
        bare = None
        try:
            sink.line(30)
            time.sleep(0.5)
            bare = self.spawn('bare_node', [
                sys.executable, os.path.join(HERE, 'bare_node.py')], commands=False)
            first = bare.line(30)['first_publish_ns']
            deadline = time.monotonic() + 30
            delivered = 0
            while not delivered and time.monotonic() < deadline:
                time.sleep(0.02)
                delivered = sink.ask('report')['first_ns']['/bench_bare/out']
            time.sleep(1.0)
            return {'startup_s': (first - bare.spawn_ns) / 1e9,
                    'delivered_s': (delivered - bare.spawn_ns) / 1e9 if delivered else None,
                    'vm_hwm_kib': common.status_kib(bare.pid, 'VmHWM')}
        finally:
            if bare is not None:
                self.stop(bare)
            self.stop(sink)


def _log_stamp_ns(path: str, text: str) -> Optional[int]:
    """Return the stamp (ns) of the first rcutils log line of a file that contains ``text``."""
    try:
        with open(path) as handle:
            for line in handle:
                if text in line and line.startswith('['):
                    stamp = line.split('] [', 2)[1]
                    seconds, _, fraction = stamp.partition('.')
                    return int(seconds) * 1_000_000_000 + int(fraction.ljust(9, '0')[:9])
    except (OSError, IndexError, ValueError):
        return None
    return None


def _maps_mention(pid: int, word: str) -> bool:
    """Tell whether a process has a file whose path contains ``word`` mapped."""
    with open('/proc/%d/maps' % pid) as handle:
        return any(word in line for line in handle)


def _print_rung(name: str, result: dict) -> None:
    """Print one rung as it finishes."""
    lat = result['latency_ms']
    cpu = result['cpu_per_1000']
    print('  %-22s %6.0f msg/s (sent at %6.0f): lost %5d  p50 %6.2f p99 %6.2f max %6.2f ms'
          '  cpu %s s/1000' % (
              name, result['rate'], result['achieved_rate'], result['lost'],
              lat.get('p50', float('nan')), lat.get('p99', float('nan')),
              lat.get('max', float('nan')), '%.3f' % cpu if cpu is not None else '-'),
          flush=True)


def _rung_at(figures: dict, rate: float) -> Optional[dict]:
    """Return the rung of a system at a rate, if it ran."""
    for rung in figures['rungs']:
        if rung['rate'] == rate:
            return rung
    return None


def _fmt(value: Optional[float], spec: str = '%.2f') -> str:
    """Format a figure or a dash."""
    return spec % value if value is not None else '-'


def _ratio(a: Optional[float], b: Optional[float]) -> Optional[float]:
    """Return a / b, or None."""
    if a is None or b is None or b == 0:
        return None
    return a / b


def print_table(results: Dict[str, dict], latency_rate: float, cpu_rate: float) -> None:
    """Print the summary table in Markdown, and the ratios."""
    print()
    print('| system | lossless msg/s | p50 / p99 / max ms @ %g | CPU s/1000 msg @ %g '
          '| peak RSS MiB |' % (latency_rate, cpu_rate))
    print('|---|---:|---:|---:|---:|')
    for figures in results.values():
        rung = _rung_at(figures, latency_rate)
        lat = rung['latency_ms'] if rung else {}
        cpu_rung = _rung_at(figures, cpu_rate)
        cpu = cpu_rung['cpu_per_1000'] if cpu_rung else None
        hwm = figures.get('vm_hwm_kib')
        print('| %s | %s%s | %s / %s / %s | %s | %s |' % (
            figures['label'], '>= ' if figures.get('at_ladder_top') else '',
            _fmt(figures['lossless_rate'], '%.0f'),
            _fmt(lat.get('p50')), _fmt(lat.get('p99')), _fmt(lat.get('max')),
            _fmt(cpu, '%.3f'), _fmt(hwm / 1024 if hwm else None, '%.1f')))


def print_ratios(results: Dict[str, dict], startup: Dict[str, dict], latency: Dict[str, dict],
                 latency_rate: float) -> List[tuple]:
    """Print the target ratios; return (target, value, limit, met, upper) rows."""
    rows = []

    def lossless(name: str) -> Optional[float]:
        return results[name]['lossless_rate'] if name in results else None

    def p99(name: str) -> Optional[float]:
        if name in latency:
            return latency[name]['p99']
        if name not in results:
            return None
        rung = _rung_at(results[name], latency_rate)
        return rung['latency_ms'].get('p99') if rung else None

    def add(target: str, value: Optional[float], limit: float, upper: bool) -> None:
        met = None if value is None else (value <= limit if upper else value >= limit)
        rows.append((target, value, limit, met, upper))

    add('converter lossless / relay lossless', _ratio(lossless('converter'), lossless('relay')),
        0.75, False)
    add('converter lossless / equal-output relay lossless',
        _ratio(lossless('converter'), lossless('equal_relay')), 0.95, False)
    add('converter lossless / equal-output relay (EventsExecutor) lossless',
        _ratio(lossless('converter'), lossless('equal_relay_events')), 0.95, False)
    add('converter lossless / plain relay (EventsExecutor) lossless',
        _ratio(lossless('converter'), lossless('relay_events')), 0.75, False)
    add('converter p99 / relay p99 @ %g msg/s' % latency_rate,
        _ratio(p99('converter'), p99('relay')), 1.5, True)
    bare = startup.get('bare')
    conv = startup.get('converter')
    if bare and conv:
        add('converter peak RSS / bare node peak RSS',
            _ratio(results.get('converter', {}).get('vm_hwm_kib'), bare['vm_hwm_kib']),
            1.15, True)
        add('converter idle RSS / bare node peak RSS',
            _ratio(conv['vm_hwm_kib'], bare['vm_hwm_kib']), 1.15, True)
        add('converter start-up / bare node first publish',
            _ratio(conv['startup_s'], bare['startup_s']), 1.3, True)
        add('converter start-up / bare node first delivered message',
            _ratio(conv['startup_s'], bare.get('delivered_s')), 1.3, True)
        add('converter constructed / bare node first publish',
            _ratio(conv.get('ready_s'), bare['startup_s']), 1.3, True)
        add('converter start-up / bare node first delivered message, fastest starts',
            _ratio(conv.get('startup_s_min'), bare.get('delivered_s_min')), 1.3, True)
    relay_start = startup.get('relay')
    if relay_start and conv:
        add('converter start-up / relay start-up (both to first output)',
            _ratio(conv['startup_s'], relay_start['startup_s']), 1.3, True)
        add('converter start-up / relay start-up, fastest starts',
            _ratio(conv.get('startup_s_min'), relay_start.get('startup_s_min')), 1.3, True)
    if 'converter_all_matrix' in results and 'equal_relay_matrix' in results:
        add('converter (matrix, all) lossless / equal relay (matrix, all)',
            _ratio(lossless('converter_all_matrix'), lossless('equal_relay_matrix')),
            0.95, False)
    print()
    capped = [name for name, figures in results.items() if figures.get('at_ladder_top')]
    if capped:
        print('No loss up to the top of the ladder: %s; those lossless rates are lower '
              'bounds, and so is a ratio with one of them.' % ', '.join(capped))
        print()
    print('| target | measured | limit | met |')
    print('|---|---:|---:|---|')
    for target, value, limit, met, upper in rows:
        print('| %s | %s | %s %.2f | %s |' % (
            target, _fmt(value), '<=' if upper else '>=', limit,
            {True: 'yes', False: 'NO', None: 'not measured'}[met]))
    return rows


def best_of(rounds: List[dict]) -> dict:
    """
    Return the figures of a system's best round (highest lossless rate), with every round.

    ``rounds`` keeps each round's figures; ``lossless_rates`` lists their lossless rates.
    """
    best = max(rounds, key=lambda figures: figures['lossless_rate'] or 0.0)
    merged = dict(best)
    merged['rounds'] = rounds
    merged['lossless_rates'] = [figures['lossless_rate'] for figures in rounds]
    merged['at_ladder_top'] = any(figures['at_ladder_top'] for figures in rounds)
    return merged


def best_at(figures: dict, rate: float, pick: Callable[[dict], Optional[float]]) -> \
        Optional[float]:
    """Return the lowest value ``pick`` gives for the lossless rungs at ``rate`` of any round."""
    found = []
    for one in figures.get('rounds', [figures]):
        rung = _rung_at(one, rate)
        if rung is not None and not rung['lost']:
            value = pick(rung)
            if value is not None:
                found.append(value)
    return min(found) if found else None


def print_raw_targets(results: Dict[str, dict], startup: Dict[str, dict],
                      latency: Dict[str, dict], cpu_rate: float,
                      latency_rate: float) -> List[tuple]:
    """
    Print the targets of the raw-CDR path, from best-of-rounds figures; return the rows.

    Lossless rates: each system's best round. CPU per 1,000 messages and p99 latency: the
    lowest of the rounds' lossless rungs at ``cpu_rate`` and ``latency_rate`` (p99 from the
    alternating fresh starts of :func:`run_latency` where they ran). Start-up: the median
    of the starts under 2 s.
    """
    def lossless(name: str) -> Optional[float]:
        return results[name]['lossless_rate'] if name in results else None

    def cpu(name: str) -> Optional[float]:
        if name not in results:
            return None
        return best_at(results[name], cpu_rate, lambda rung: rung['cpu_per_1000'])

    def p99(name: str) -> Optional[float]:
        if name in latency:
            return latency[name]['p99']
        if name not in results:
            return None
        return best_at(results[name], latency_rate, lambda rung: rung['latency_ms'].get('p99'))

    print()
    print('| system (best of %s rounds) | lossless msg/s, each round | CPU s/1000 msg @ %g '
          '| p99 ms @ %g |' % (
              '/'.join(sorted({str(len(f.get('rounds', [f]))) for f in results.values()})),
              cpu_rate, latency_rate))
    print('|---|---:|---:|---:|')
    for name, figures in results.items():
        print('| %s | %s%s (%s) | %s | %s |' % (
            figures['label'], '>= ' if figures.get('at_ladder_top') else '',
            _fmt(figures['lossless_rate'], '%.0f'),
            ', '.join(_fmt(r, '%.0f') for r in figures.get('lossless_rates', [])),
            _fmt(cpu(name), '%.3f'), _fmt(p99(name))))
    rows: List[tuple] = []

    def add(target: str, value: Optional[float], limit: Optional[float], upper: bool) -> None:
        met = None if value is None or limit is None else (
            value <= limit if upper else value >= limit)
        rows.append((target, value, limit, met, upper))

    raw = 'converter'
    add('converter lossless / plain relay (SingleThreadedExecutor) lossless',
        _ratio(lossless(raw), lossless('relay')), 1.0, False)
    add('converter lossless / raw 3-output relay lossless',
        _ratio(lossless(raw), lossless('raw_relay3')), 0.95, False)
    add('converter lossless / plain relay (EventsExecutor) lossless (reported)',
        _ratio(lossless(raw), lossless('relay_events')), None, False)
    add('converter CPU / raw 3-output relay CPU @ %g msg/s' % cpu_rate,
        _ratio(cpu(raw), cpu('raw_relay3')), 1.10, True)
    add('converter p99 / plain relay (EventsExecutor) p99 @ %g msg/s' % latency_rate,
        _ratio(p99(raw), p99('relay_events')), 1.0, True)
    bare = startup.get('bare', {})
    add('converter "converting" log line / bare node first publish',
        _ratio(startup.get(raw, {}).get('ready_s'), bare.get('startup_s')), 1.15, True)
    ceiling = lossless('direct3')
    print()
    print('| raw-CDR target | measured | limit | met |')
    print('|---|---:|---:|---|')
    for target, value, limit, met, upper in rows:
        print('| %s | %s | %s | %s |' % (
            target, _fmt(value), '-' if limit is None else '%s %.2f' % (
                '<=' if upper else '>=', limit),
            {True: 'yes', False: 'NO', None: '-' if limit is None else 'not measured'}[met]))
    if ceiling is not None:
        capped = [name for name in (raw, 'relay', 'raw_relay3', 'relay_events')
                  if name in results and (lossless(name) or 0.0) >= ceiling / 1.15]
        top = results['direct3'].get('at_ladder_top')
        print()
        print('harness ceiling (source -> 3 sinks, no SUT): %s%.0f msg/s%s' % (
            '>= ' if top else '', ceiling,
            '; within one step of it: %s (those figures measure the harness)' % ', '.join(
                capped) if capped else ''))
    return rows


def run_startup(bench: Bench, systems: Dict[str, System], repeats: int) -> Dict[str, dict]:
    """Measure start-up times: median over ``repeats`` starts each."""
    found: Dict[str, List[dict]] = {'bare': [], 'relay': [], 'converter': []}
    for _ in range(repeats):
        found['bare'].append(bench.bare_startup())
        found['relay'].append(bench.startup_of(systems['relay']))
        if os.path.exists(CONVERTER):
            found['converter'].append(bench.startup_of(systems['converter']))
    summary = {}
    print()
    print('| start-up (spawn -> first output; bare: -> first publish) | median s '
          '| median s of starts < %g s | min s | max s | starts >= %g s | idle peak RSS MiB |'
          % (SLOW_DISCOVERY_S, SLOW_DISCOVERY_S))
    print('|---|---:|---:|---:|---:|---:|---:|')
    for name, runs in found.items():
        if not runs:
            continue
        hwm = statistics.median(run['vm_hwm_kib'] for run in runs)
        summary[name] = {'vm_hwm_kib': hwm}
        for key, label in (('startup_s', ''), ('delivered_s', ', first delivered'),
                           ('ready_s', ', node constructed (its log line)')):
            times = [run[key] for run in runs if run.get(key) is not None]
            if not times:
                continue
            # Discovery sometimes waits for the next SPDP announcement (3 s in Fast DDS):
            # those starts are counted apart, the others give the 'fast' median.
            fast = [t for t in times if t < SLOW_DISCOVERY_S]
            summary[name][key] = statistics.median(fast or times)
            summary[name][key + '_min'] = min(times)
            summary[name][key + '_slow'] = len(times) - len(fast)
            print('| %s%s | %.3f | %s | %.3f | %.3f | %d of %d | %.1f |' % (
                name, label, statistics.median(times), _fmt(
                    statistics.median(fast) if fast else None, '%.3f'), min(times),
                max(times), len(times) - len(fast), len(times), hwm / 1024))
    return summary


def run_latency(bench: Bench, systems: Dict[str, System], names: List[str]) -> Dict[str, dict]:
    """Alternate fresh starts of the systems at the latency rate; return median figures."""
    args = bench.args
    runs: Dict[str, List[dict]] = {name: [] for name in names}
    for _ in range(args.latency_repeats):
        for name in names:
            with bench.running(systems[name]) as (source, sink, sut):
                time.sleep(0.5)
                result = bench.rung(source, sink, sut, args.latency_rate, args.seconds)
            _print_rung(name + ' (latency)', result)
            if not result['lost'] and result['latency_ms']:
                runs[name].append(result['latency_ms'])
    summary = {}
    if any(runs.values()):
        print()
        print('| latency @ %g msg/s, %d alternating starts | median p50 ms | median p99 ms '
              '| median max ms |' % (args.latency_rate, args.latency_repeats))
        print('|---|---:|---:|---:|')
    for name, found in runs.items():
        if not found:
            continue
        summary[name] = {key: statistics.median(run[key] for run in found)
                         for key in ('p50', 'p99', 'max')}
        summary[name]['p99_all'] = [run['p99'] for run in found]
        print('| %s | %.2f | %.2f | %.2f |' % (
            name, summary[name]['p50'], summary[name]['p99'], summary[name]['max']))
    return summary


def run_imports(repeats: int) -> dict:
    """Time imports in fresh processes and check that scipy is never imported."""
    probe = (
        'import sys, time\n'
        't = time.perf_counter()\n'
        'import {module}\n'
        'dt = time.perf_counter() - t\n'
        '{extra}'
        'import json\n'
        'print(json.dumps({{"s": dt, "scipy": any(m.split(".")[0] == "scipy" '
        'for m in sys.modules), "numpy": "numpy" in sys.modules}}))\n')
    cli_extra = (
        'import contextlib, io\n'
        'for argv in (["quaternion", "0", "0", "0", "1"], ["--json", "euler", "1", "2", "3"]):\n'
        '    with contextlib.redirect_stdout(io.StringIO()):\n'
        '        try:\n'
        '            rot_convert.cli.command.main(argv)\n'
        '        except SystemExit:\n'
        '            pass\n')
    modules = [('rclpy', 'rclpy', ''), ('rot_convert.core', 'rot_convert.core.convert', ''),
               ('rot_convert.node.converter', 'rot_convert.node.converter', ''),
               ('rot_convert.cli.command (+ 2 conversions)', 'rot_convert.cli.command', cli_extra)]
    results = {}
    print()
    print('| import (fresh process) | median ms | scipy imported | numpy imported |')
    print('|---|---:|---|---|')
    for label, module, extra in modules:
        runs = []
        for _ in range(repeats):
            out = subprocess.run(
                [sys.executable, '-c', probe.format(module=module, extra=extra)],
                cwd=ROOT, capture_output=True, text=True, timeout=120)
            lines = [line for line in out.stdout.splitlines() if line.startswith('{')]
            if out.returncode != 0 or not lines:
                runs = []
                print('| %s | failed: %s | | |' % (label, out.stderr.strip().splitlines()[-1:]))
                break
            runs.append(json.loads(lines[-1]))
        if runs:
            median = statistics.median(run['s'] for run in runs) * 1000
            results[label] = {'ms': median, 'scipy': runs[0]['scipy'], 'numpy': runs[0]['numpy']}
            print('| %s | %.1f | %s | %s |' % (
                label, median, 'YES' if runs[0]['scipy'] else 'no',
                'yes' if runs[0]['numpy'] else 'no'))
    return results


def run_pose_array(bench: Bench, systems: Dict[str, System],
                   results: Dict[str, dict]) -> dict:
    """Compare orientations/s of PoseArray input with single-message input, in one run."""
    poses = bench.args.poses
    system = systems['converter_pose_array']
    old = (bench.args.rates, bench.args.refine)
    bench.args.rates = [r for r in (10.0, 20.0, 40.0, 80.0, 160.0, 320.0, 640.0, 1280.0)
                        if r * poses <= 2_000_000]
    bench.args.refine = 3
    try:
        print('%s:' % system.label, flush=True)
        figures = bench.ladder(system)
    finally:
        bench.args.rates, bench.args.refine = old
    single = results.get('converter')
    rate = figures['lossless_rate'] or 0.0
    summary = {
        'poses': poses, 'lossless_msgs': rate, 'orientations_per_s': rate * poses,
        'single_lossless_msgs': single['lossless_rate'] if single else None,
        'figures': figures,
    }
    cpu = [r['cpu_per_1000'] for r in figures['rungs'] if not r['lost']]
    single_cpu = [r['cpu_per_1000'] for r in single['rungs']
                  if not r['lost']] if single else []
    summary['cpu_s_per_1000_orientations'] = min(cpu) / poses if cpu else None
    summary['single_cpu_s_per_1000'] = min(single_cpu) if single_cpu else None
    print()
    print('| input | lossless msg/s | orientations/s | CPU s per 1000 orientations (best rung) |')
    print('|---|---:|---:|---:|')
    print('| pose_array, N = %d | %.0f | %.0f | %s |' % (
        poses, rate, rate * poses, _fmt(summary['cpu_s_per_1000_orientations'], '%.4f')))
    if single:
        print('| quaternion, 1 a message | %s | %s | %s |' % (
            _fmt(single['lossless_rate'], '%.0f'), _fmt(single['lossless_rate'], '%.0f'),
            _fmt(summary['single_cpu_s_per_1000'], '%.4f')))
        ratio = _ratio(rate * poses, single['lossless_rate'])
        cpu_ratio = _ratio(summary['single_cpu_s_per_1000'],
                           summary['cpu_s_per_1000_orientations'])
        summary['ratio'] = ratio
        summary['cpu_ratio'] = cpu_ratio
        print()
        print('pose_array N=%d / single messages: %s x the orientations/s (target >= 20), '
              '%s x less CPU per orientation' % (poses, _fmt(ratio, '%.1f'),
                                                 _fmt(cpu_ratio, '%.1f')))
    return summary


def main(argv: Optional[List[str]] = None) -> int:
    """Parse the options and run the chosen parts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--quick', action='store_true',
                        help='short rungs, the raw-CDR systems only, fewer repeats (~4 min)')
    parser.add_argument('--systems', help='comma-separated subset of the systems')
    parser.add_argument('--rates', help='comma-separated ladder (msg/s)')
    parser.add_argument('--seconds', type=float, help='duration of one rung')
    parser.add_argument('--refine', type=int,
                        help='at most this many --step steps up after the first loss')
    parser.add_argument('--step', type=float, default=1.15,
                        help='factor of the steps after the first loss (1.15: 15 %%)')
    parser.add_argument('--rounds', type=int,
                        help='alternating ladders per system; the best one counts')
    parser.add_argument('--one-sink', action='store_true',
                        help='one sink process for every output topic (default: one each)')
    parser.add_argument('--raw-param', action='append', default=[], metavar='NAME:=VALUE',
                        help='parameter of converter, on top of CONVERTER_RAW_PARAMETERS')
    parser.add_argument('--latency-rate', type=float, default=1000.0)
    parser.add_argument('--cpu-rate', type=float, default=1000.0)
    parser.add_argument('--startup-repeats', type=int)
    parser.add_argument('--executor', choices=('wait_set', 'single'),
                        help="converter's executor parameter (default: its own default)")
    parser.add_argument('--sink-executor', choices=('single', 'events'), default='events',
                        help='the sink is faster with the EventsExecutor (spin_once loop)')
    parser.add_argument('--latency-repeats', type=int,
                        help='alternate relay / converter starts at --latency-rate this often')
    parser.add_argument('--baseline', metavar='DIR',
                        help='also run the converter installed in the source tree DIR')
    parser.add_argument('--poses', type=int, default=1000)
    parser.add_argument('--pose-array', action='store_true', help='also run the batch input')
    parser.add_argument('--imports', action='store_true', help='only the import-time checks')
    parser.add_argument('--no-startup', action='store_true')
    parser.add_argument('--domain', type=int, help='preferred ROS domain id (0..101)')
    parser.add_argument('--json', help='write every figure to this file')
    parser.add_argument('--report', metavar='FIGURES_JSON',
                        help='print the tables of an earlier run from its figures.json')
    args = parser.parse_args(argv)
    if args.report:
        return report(args.report)
    quick = args.quick
    args.rates = [float(r) for r in args.rates.split(',')] if args.rates else (
        ([] if quick else [250.0, 500.0]) + [1000.0, 2000.0, 4000.0, 8000.0, 16000.0])
    args.seconds = args.seconds or (1.0 if quick else 5.0)
    # 5 steps of 15 % span the doubling between the last lossless and the first lossy rung.
    args.refine = args.refine if args.refine is not None else (2 if quick else 5)
    args.rounds = args.rounds or 2
    args.startup_repeats = args.startup_repeats or (2 if quick else 10)
    if args.latency_repeats is None:
        args.latency_repeats = 0 if quick else 3
    have_converter = os.path.exists(CONVERTER)
    args.pose_array = args.pose_array or not quick
    if args.systems:
        names = args.systems.split(',')
    elif quick:
        names = ['direct3', 'relay', 'relay_events', 'raw_relay3', 'converter']
    else:
        names = ['direct', 'direct3', 'relay', 'relay_events', 'raw_relay3',
                 'raw_relay3_wait_set', 'equal_relay', 'equal_relay_events', 'converter',
                 'converter_single',
                 'equal_relay_matrix', 'converter_all_matrix']
    if not have_converter:
        print('note: %s not built yet; converter systems skipped' % CONVERTER)
        names = [name for name in names if not name.startswith('converter')]

    print('machine: %s, %d cores, Python %s; load average %s' % (
        os.uname().machine, os.cpu_count() or 0, sys.version.split()[0],
        ' '.join('%.2f' % v for v in os.getloadavg())))
    output: dict = {'args': dict(vars(args))}
    output['imports'] = run_imports(3 if quick else 7)
    if args.imports:
        _write_json(args.json, output)
        return 0

    bench = Bench(args)
    print('ROS_DOMAIN_ID %d (locked), discovery LOCALHOST, logs in %s' % (
        bench.domain, bench.log_dir))
    raw_parameters = dict(CONVERTER_RAW_PARAMETERS)
    raw_parameters.update(item.split(':=', 1) for item in args.raw_param)
    systems = make_systems(args.executor, args.poses, raw_parameters, args.baseline)
    started = time.monotonic()
    try:
        startup = {} if args.no_startup else run_startup(bench, systems, args.startup_repeats)
        rounds: Dict[str, List[dict]] = {name: [] for name in names}
        for index in range(args.rounds):
            for name in names:     # alternating: the load of the machine moves between rounds
                print('%s (round %d of %d):' % (systems[name].label, index + 1, args.rounds),
                      flush=True)
                rounds[name].append(bench.ladder(systems[name]))
                if rounds[name][-1].get('scipy_loaded'):
                    print('  WARNING: scipy is mapped into %s' % name)
        results = {name: best_of(found) for name, found in rounds.items()}
        latency = run_latency(bench, systems, [
            n for n in ('relay', 'converter', 'relay_events', 'converter') if n in names])
        if args.pose_array and have_converter:
            output['pose_array'] = run_pose_array(bench, systems, results)
    finally:
        bench.stop_all()
    print_table(results, args.latency_rate, args.cpu_rate)
    rows = print_ratios(results, startup, latency, args.latency_rate)
    rows += print_raw_targets(results, startup, latency, args.cpu_rate, args.latency_rate)
    print()
    print('wall time %.0f s; load average %s' % (
        time.monotonic() - started, ' '.join('%.2f' % v for v in os.getloadavg())))
    output.update({'startup': startup, 'latency': latency, 'results': results, 'targets': rows})
    _write_json(args.json or os.path.join(bench.log_dir, 'figures.json'), output)
    return 0


def report(path: str) -> int:
    """Print the summary tables of an earlier run from its figures.json."""
    with open(path) as handle:
        data = json.load(handle)
    args = data['args']
    results = data['results']
    for figures in results.values():
        figures.setdefault('at_ladder_top', figures.get('first_lossy_rate') is None)
    print_table(results, args['latency_rate'], args['cpu_rate'])
    print_ratios(results, data.get('startup', {}), data.get('latency', {}), args['latency_rate'])
    print_raw_targets(results, data.get('startup', {}), data.get('latency', {}),
                      args['cpu_rate'], args['latency_rate'])
    return 0


def _write_json(path: Optional[str], data: dict) -> None:
    """Write the figures as JSON, if asked."""
    if path:
        with open(path, 'w') as handle:
            json.dump(data, handle, indent=1, default=str)


if __name__ == '__main__':
    sys.exit(main())
