"""
Benchmark ``rot-convert --stdin``: bulk throughput from a file, and latency on a live pipe.

Not a test: it prints a table. Usage, from the repository root::

    .venv/bin/python bench/bench_stdin.py [--lines N] [--repeat R] [--root DIR]
                                          [--against DIR]

* bulk: N lines (default 10^5; quaternions, Euler angles, rotation vectors and matrices in
  turn) from a file, ``python -m rot_convert --stdin < FILE > /dev/null``; the minimum wall
  time and CPU time (user + system) over R runs (the least disturbed), lines per second, and
  the largest peak RSS.
* latency: one line written to the command's stdin pipe at a time, the time until its JSON
  line is read back, after 5 lines of warm-up; median and 90th percentile over 50 lines.

``--against DIR`` also runs the package of another copy of the repository (``mkdir
/tmp/old && git archive main | tar -x -C /tmp/old``, say), its bulk runs interleaved with
those of ``--root`` (default: this checkout), so that two versions see the same load on a
shared machine. A version that prints nothing before the end of its input shows no
latency.
"""

import argparse
import os
from pathlib import Path
import random
import select
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

from scipy.spatial.transform import Rotation

HERE = Path(__file__).resolve().parents[1]
WARM_UP = 5
SAMPLES = 50


def write_input(path: Path, count: int) -> None:
    """Write ``count`` lines of the four kinds in turn, with a fixed seed."""
    rng = random.Random(1)
    rotations = Rotation.random(count, random_state=2)
    lines = []
    for i, (q, m) in enumerate(zip(rotations.as_quat(), rotations.as_matrix())):
        kind = i % 4
        if kind == 0:
            lines.append(' '.join(repr(float(v)) for v in q))
        elif kind == 1:
            lines.append('euler ' + ' '.join(repr(rng.uniform(-3, 3)) for _ in range(3)))
        elif kind == 2:
            lines.append('axis_angle ' + ' '.join(repr(rng.uniform(-2, 2)) for _ in range(3)))
        else:
            lines.append(' '.join(repr(float(v)) for v in m.ravel()))
    path.write_text('\n'.join(lines) + '\n')


def command(root: Path) -> Dict[str, object]:
    """Return the Popen arguments that run ``python -m rot_convert --stdin`` from ``root``."""
    env = dict(os.environ, PYTHONPATH=str(root))
    return {'args': [sys.executable, '-m', 'rot_convert', '--stdin'], 'env': env, 'cwd': root}


def bulk(root: Path, path: Path) -> tuple:
    """Run the command once on the file ``path``; return (wall s, CPU s, peak RSS MiB)."""
    with open(path, 'rb') as stdin:
        start = time.perf_counter()
        process = subprocess.Popen(stdin=stdin, stdout=subprocess.DEVNULL, **command(root))
        _, status, usage = os.wait4(process.pid, 0)
        elapsed = time.perf_counter() - start
    process.returncode = os.waitstatus_to_exitcode(status)
    if process.returncode != 0:
        raise SystemExit(f'rot-convert --stdin exited {process.returncode}')
    return elapsed, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def latencies(root: Path) -> List[float]:
    """
    Write one line at a time; return the seconds until each line's output was read.

    Empty if the first line gets no output within 30 s while the input stays open.
    """
    process = subprocess.Popen(stdin=subprocess.PIPE, stdout=subprocess.PIPE, bufsize=0,
                               **command(root))
    fd = process.stdout.fileno()
    times = []
    try:
        for k in range(WARM_UP + SAMPLES):
            start = time.perf_counter()
            process.stdin.write(b'0 0 %r 1\n' % (k / 100))
            data = b''
            while not data.endswith(b'\n'):
                if not select.select([fd], [], [], 30.0)[0]:
                    if k == 0:
                        return []
                    raise SystemExit(f'no output for line {k + 1} within 30 s')
                data += os.read(fd, 65536)
            times.append(time.perf_counter() - start)
        process.stdin.close()
        process.wait(timeout=60)
    finally:
        if process.poll() is None:
            process.kill()
            process.wait(timeout=10)
    return times[WARM_UP:]


def main() -> int:
    """Measure and print the table: one column per version measured."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--lines', type=int, default=100_000)
    parser.add_argument('--repeat', type=int, default=3)
    parser.add_argument('--root', type=Path, default=HERE)
    parser.add_argument('--against', type=Path, help='a second copy, its runs interleaved')
    args = parser.parse_args()
    roots = [args.root.resolve()] + ([args.against.resolve()] if args.against else [])
    runs: Dict[Path, list] = {root: [] for root in roots}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / 'input.txt'
        write_input(path, args.lines)
        for k in range(args.repeat):        # interleaved, each version first in turn
            for root in roots[k % len(roots):] + roots[:k % len(roots)]:
                runs[root].append(bulk(root, path))
    waits = {root: latencies(root) for root in roots}
    print(f'load average at the end: {os.getloadavg()[0]:.1f}')
    print('| measure | ' + ' | '.join(str(root) for root in roots) + ' |')
    print('|---|' + '---:|' * len(roots))
    rows = [
        (f'bulk, {args.lines} lines from a file, wall time (min of {args.repeat})',
         lambda r, w: f'{min(t for t, _, _ in r):.2f} s'),
        (f'bulk, CPU time (min of {args.repeat})',
         lambda r, w: f'{min(c for _, c, _ in r):.2f} s'),
        (f'bulk, CPU time (median of {args.repeat})',
         lambda r, w: f'{statistics.median(c for _, c, _ in r):.2f} s'),
        ('bulk, lines per second (best wall time)',
         lambda r, w: f'{args.lines / min(t for t, _, _ in r):,.0f}'),
        ('bulk, peak RSS', lambda r, w: f'{max(m for _, _, m in r):.0f} MiB'),
        ('one line on a pipe -> its output, median',
         lambda r, w: f'{statistics.median(w) * 1e3:.2f} ms' if w else 'none before EOF'),
        ('one line on a pipe -> its output, p90',
         lambda r, w: f'{statistics.quantiles(w, n=10)[-1] * 1e3:.2f} ms' if w else '-'),
    ]
    for label, cell in rows:
        print(f'| {label} | ' + ' | '.join(cell(runs[root], waits[root]) for root in roots)
              + ' |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
