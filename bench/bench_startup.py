"""
Compare the converter's start-up in two source trees: spawn to its first "converting" line.

Usage::

    python bench/bench_startup.py --baseline DIR [--starts 10] [-- CONVERTER ARGS...]

Each tree's installed converter (``<tree>/install/rot_convert/lib/rot_convert/converter``,
what ``ros2 run`` runs; the tree with this script first) is started in turn, A B A B ...,
``--starts`` times each, idle, on a locked domain, with the installed params file and the
arguments after ``--``. A start's time is from just before the spawn to the stamp of the
node's first log line that says ``converting`` (rcutils stamps it with the same wall clock);
then the process is stopped with SIGINT. The medians and their ratio (this tree / baseline,
taken pair by pair so that a drift of the machine's speed cancels) are printed.
"""

import argparse
import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from typing import List, Optional

from common import child_env
from common import lock_domain

HERE = Path(__file__).resolve().parent
#: Bound on one start: spawn to the line.
START_TIMEOUT = 60.0


def stamp_of_line(path: Path, text: str) -> Optional[int]:
    """Return the stamp (ns) of the first rcutils log line of ``path`` that contains ``text``."""
    try:
        lines = path.read_text(errors='replace').splitlines()
    except OSError:
        return None
    for line in lines:
        if text in line and line.startswith('['):
            try:
                seconds, _, fraction = line.split('] [', 2)[1].partition('.')
                return int(seconds) * 1_000_000_000 + int(fraction.ljust(9, '0')[:9])
            except (IndexError, ValueError):
                return None
    return None


def start_once(tree: Path, args: List[str], env: dict, log: Path) -> float:
    """Start the tree's converter once; return spawn to its "converting" line, in seconds."""
    install = tree / 'install'
    version = f'python{sys.version_info.major}.{sys.version_info.minor}'
    env = dict(env)
    env['PYTHONPATH'] = os.pathsep.join(
        [str(install / 'rot_convert' / 'lib' / version / 'site-packages')]
        + ([env['PYTHONPATH']] if env.get('PYTHONPATH') else []))
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    params = install / 'rot_convert' / 'share' / 'rot_convert' / 'config' / 'params.yaml'
    command = [str(install / 'rot_convert' / 'lib' / 'rot_convert' / 'converter'),
               '--ros-args', '--params-file', str(params), *args]
    with open(log, 'wb') as out:
        spawn_ns = time.time_ns()
        process = subprocess.Popen(command, env=env, stdout=out, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            deadline = time.monotonic() + START_TIMEOUT
            stamp = None
            while stamp is None and time.monotonic() < deadline and process.poll() is None:
                time.sleep(0.01)
                stamp = stamp_of_line(log, 'converting ')
            if stamp is None:
                raise RuntimeError(f'{command[0]}: no "converting" line:\n{log.read_text()}')
        finally:
            os.killpg(process.pid, signal.SIGINT)
            try:
                process.wait(10.0)
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(5.0)
    return (stamp - spawn_ns) / 1e9


def main() -> int:
    """Run the comparison; print the medians and the ratio."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--baseline', required=True, help='the source tree to compare with')
    parser.add_argument('--starts', type=int, default=10, help='starts of each tree')
    parser.add_argument('args', nargs='*', help='converter ROS arguments (after --)')
    options = parser.parse_args()
    trees = {'this': HERE.parent, 'baseline': Path(options.baseline).resolve()}
    domain, lock = lock_domain()
    times = {name: [] for name in trees}
    try:
        env = child_env(domain)
        with tempfile.TemporaryDirectory() as work:
            for start in range(options.starts + 1):
                for name, tree in trees.items():
                    took = start_once(tree, options.args, env, Path(work) / f'{name}.log')
                    if start:       # the first round warms the caches up
                        times[name].append(took)
    finally:
        lock.release()
    ratios = [a / b for a, b in zip(times['this'], times['baseline'])]
    for name, values in times.items():
        print(f'{name}: median {statistics.median(values):.3f} s, min {min(values):.3f}, '
              f'max {max(values):.3f} ({len(values)} starts)')
    print(f'ratio this / baseline: median {statistics.median(ratios):.3f} (pairwise), '
          f'min {min(ratios):.3f}, max {max(ratios):.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
