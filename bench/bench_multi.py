"""
Several inputs in one converter against one converter per input: memory, CPU, start-up.

Usage, from the repository root, with the install space built::

    .venv/bin/python bench/bench_multi.py [--inputs 8] [--rate 200] [--seconds 10]

* RSS: the VmRSS of one converter with ``--inputs`` quaternion inputs against the sum of as
  many single-input converters, each once every ``converting`` line is out and 1 s later;
* CPU per message: utime + stime of the converter while ``--inputs`` publishers send
  ``--rate`` msg/s each for ``--seconds``, against one single-input converter at
  ``--inputs`` × ``--rate`` msg/s from one publisher;
* start-up: spawn to the last ``converting`` line of the multi-input converter against the
  one line of a single-input converter (best of 3 alternating starts each).

Prints one JSON object with the figures and the ratios the README and BENCHMARKS.md quote.
The publishers are ``test/support/reliability_publisher.py`` (reliable, keep-all).
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import List, Sequence

import common

ROOT = Path(__file__).resolve().parents[1]
CONVERTER = ROOT / 'install' / 'rot_convert' / 'lib' / 'rot_convert' / 'converter'
PUBLISHER = ROOT / 'test' / 'support' / 'reliability_publisher.py'


class Process:
    """A child process whose output goes to a file, read while it runs."""

    def __init__(self, args: Sequence[str], env: dict, log: Path) -> None:
        self.log = log
        self._out = open(log, 'w')
        self.started = time.monotonic()
        self.popen = subprocess.Popen(
            list(args), env=env, stdout=self._out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)

    def text(self) -> str:
        return self.log.read_text(errors='replace')

    def wait_count(self, word: str, count: int, timeout: float = 60.0) -> float:
        """Return the seconds from spawn until ``word`` is out ``count`` times, or raise."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if self.text().count(word) >= count:
                return time.monotonic() - self.started
            if self.popen.poll() is not None:
                break
            time.sleep(0.002)
        raise RuntimeError(f'{word!r} x{count} not seen: {self.text()[-500:]}')

    def stop(self) -> None:
        self.popen.terminate()
        try:
            self.popen.wait(10)
        except subprocess.TimeoutExpired:
            self.popen.kill()
            self.popen.wait(10)
        self._out.close()


def names(n: int) -> List[str]:
    return [f'in{i}' for i in range(n)]


def multi_args(n: int) -> List[str]:
    args = [sys.executable, str(CONVERTER), '--ros-args', '-r', '__node:=multi',
            '-p', 'inputs:=[' + ', '.join(names(n)) + ']']
    for name in names(n):
        args += ['-p', f'{name}.input_type:=quaternion', '-p', f'{name}.input_qos:=reliable',
                 '-p', f'{name}.input_qos_depth:=1000', '-r', f'{name}:=/multi_in/{name}']
    return args


def single_args(name: str) -> List[str]:
    return [sys.executable, str(CONVERTER), '--ros-args', '-r', f'__node:={name}',
            '-p', 'input_qos:=reliable', '-p', 'input_qos_depth:=1000',
            '-r', f'input:=/single_in/{name}']


def rss(env: dict, tmp: Path, n: int) -> dict:
    multi = Process(multi_args(n), env, tmp / 'rss_multi.log')
    try:
        multi.wait_count('converting ', n)
        time.sleep(1.0)
        multi_kib = common.status_kib(multi.popen.pid, 'VmRSS')
    finally:
        multi.stop()
    singles = [Process(single_args(name), env, tmp / f'rss_{name}.log') for name in names(n)]
    try:
        for single in singles:
            single.wait_count('converting ', 1)
        time.sleep(1.0)
        single_kib = [common.status_kib(s.popen.pid, 'VmRSS') for s in singles]
    finally:
        for single in singles:
            single.stop()
    return {'multi_rss_kib': multi_kib, 'singles_rss_kib_sum': sum(single_kib),
            'single_rss_kib_median': sorted(single_kib)[n // 2],
            'rss_ratio': round(multi_kib / sum(single_kib), 3)}


def cpu(env: dict, tmp: Path, n: int, rate: float, seconds: float) -> dict:
    def run(converter: Process, topics: List[str], each: float) -> float:
        converter.wait_count('converting ', len(topics))
        publishers = [Process(
            [sys.executable, str(PUBLISHER), '--topic', topic, '--rate', str(each),
             '--duration', str(seconds), '--keep-all'], env, tmp / f'pub{i}.log')
            for i, topic in enumerate(topics)]
        try:
            for publisher in publishers:
                publisher.wait_count('publishing', 1)
            before = common.cpu_seconds(converter.popen.pid)
            for publisher in publishers:
                publisher.popen.wait(seconds + 60)
            time.sleep(0.5)
            used = common.cpu_seconds(converter.popen.pid) - before
            sent = sum(int(p.text().split('sent ')[1].split()[0]) for p in publishers)
        finally:
            for publisher in publishers:
                publisher.stop()
        return used / sent

    multi = Process(multi_args(n), env, tmp / 'cpu_multi.log')
    try:
        multi_cpu = run(multi, [f'/multi_in/{name}' for name in names(n)], rate)
    finally:
        multi.stop()
    single = Process(single_args('one'), env, tmp / 'cpu_single.log')
    try:
        single_cpu = run(single, ['/single_in/one'], rate * n)
    finally:
        single.stop()
    return {'multi_cpu_s_per_1000_msg': round(1e3 * multi_cpu, 4),
            'single_cpu_s_per_1000_msg': round(1e3 * single_cpu, 4),
            'cpu_ratio': round(multi_cpu / single_cpu, 3)}


def start_up(env: dict, tmp: Path, n: int, rounds: int = 3) -> dict:
    multi_s, single_s = [], []
    for i in range(rounds):
        for args, count, out in ((multi_args(n), n, multi_s),
                                 (single_args('start'), 1, single_s)):
            process = Process(args, env, tmp / f'start{i}_{count}.log')
            try:
                out.append(process.wait_count('converting ', count))
            finally:
                process.stop()
    return {'multi_start_s': round(min(multi_s), 3), 'single_start_s': round(min(single_s), 3),
            'start_ratio': round(min(multi_s) / min(single_s), 3)}


def main() -> None:
    """Run the three comparisons and print their figures."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--inputs', type=int, default=8)
    parser.add_argument('--rate', type=float, default=200.0)
    parser.add_argument('--seconds', type=float, default=10.0)
    args = parser.parse_args()
    domain, lock = common.lock_domain()
    env = common.child_env(domain)
    # As sourcing install/setup.bash would: the installed executables import the installed
    # package; the publisher imports its helpers from test/support.
    site = ROOT / 'install' / 'rot_convert' / 'lib' / (
        f'python{sys.version_info.major}.{sys.version_info.minor}') / 'site-packages'
    env['PYTHONPATH'] = os.pathsep.join(
        p for p in (str(site), str(ROOT / 'test' / 'support'), env.get('PYTHONPATH')) if p)
    try:
        with tempfile.TemporaryDirectory() as name:
            tmp = Path(name)
            figures = {'inputs': args.inputs, 'rate_each': args.rate}
            figures.update(rss(env, tmp, args.inputs))
            figures.update(start_up(env, tmp, args.inputs))
            figures.update(cpu(env, tmp, args.inputs, args.rate, args.seconds))
    finally:
        lock.release()
    print(json.dumps(figures), flush=True)


if __name__ == '__main__':
    main()
