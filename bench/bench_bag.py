#!/usr/bin/env python3
"""
Benchmark ``rot-convert bag`` against a plain rosbags copy of the same bag.

Usage::

    python bench/bench_bag.py [N] [--small M] [--storage mcap|sqlite3] [--work DIR]

Writes a bag of N Imu messages (``bench/make_bag.py --imu-only``, default N = 10^6) and one
of M (default N / 10), then measures, each run in its own process (wall time and peak RSS
from ``wait4``):

* baseline: read every message with rosbags, deserialize it, serialize it and write it to
  a new bag unchanged (rosbags' Reader, typestore, Writer);
* convert: ``rot-convert bag IN OUT`` with the three default outputs;
* convert M: the same on the small bag (the bounded-memory check: peak RSS of N must stay
  within that of M + 50 MiB);
* convert --plot: the same as convert, with ``--plot`` (the difference is the plot's cost).

The four runs are repeated ``--repeat`` times (default 2), interleaved; the table shows the
fastest wall time and the highest peak RSS of each.

Prints one Markdown table. The targets: convert / baseline <= 1.5; RSS(N) <= RSS(M) + 50 MiB.
"""

import argparse
import os
from pathlib import Path
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from typing import List, Tuple

ROOT = Path(__file__).resolve().parents[1]


def baseline(source: Path, target: Path) -> None:
    """Copy ``source`` to ``target`` through rosbags' deserializer and serializer."""
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import get_typestore
    from rosbags.typesys import Stores

    typestore = get_typestore(Stores.ROS2_JAZZY)
    with Reader(source) as reader:
        writer = Writer(target, version=8, storage_plugin=StoragePlugin.MCAP)
        writer.open()
        connections = {c.id: writer.add_connection(c.topic, c.msgtype, typestore=typestore)
                       for c in reader.connections}
        deserialize, serialize = typestore.deserialize_cdr, typestore.serialize_cdr
        write = writer.write
        for connection, t, data in reader.messages():
            message = deserialize(data, connection.msgtype)
            write(connections[connection.id], t, serialize(message, connection.msgtype))
        writer.close()


def measure(args: List[str]) -> Tuple[float, float, int]:
    """Run ``args``; return (wall seconds, peak RSS in MiB, exit status)."""
    start = time.perf_counter()
    process = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    _, status, usage = os.wait4(process.pid, 0)
    wall = time.perf_counter() - start
    return wall, usage.ru_maxrss / 1024.0, os.waitstatus_to_exitcode(status)


def main() -> int:
    """Make the bags, run the four measurements, print the table."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('count', nargs='?', type=int, default=10 ** 6)
    parser.add_argument('--small', type=int, default=None)
    parser.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    parser.add_argument('--work', type=Path, default=None)
    parser.add_argument('--repeat', type=int, default=2,
                        help='rounds of the four runs; the table has the fastest of each')
    parser.add_argument('--baseline', nargs=2, type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.baseline:
        baseline(*args.baseline)
        return 0
    small = args.small or max(args.count // 10, 1)
    work = args.work or Path(tempfile.mkdtemp(prefix='bench_bag.'))
    work.mkdir(parents=True, exist_ok=True)
    python = sys.executable
    bags = {}
    for n in (args.count, small):
        bags[n] = work / f'imu-{n}-{args.storage}'
        if not bags[n].exists():
            start = time.perf_counter()
            subprocess.run([python, str(ROOT / 'bench' / 'make_bag.py'), str(bags[n]),
                            '--count', str(n), '--imu-only', '--storage', args.storage],
                           check=True, stdout=subprocess.DEVNULL)
            print(f'made {bags[n].name} in {time.perf_counter() - start:.1f} s',
                  file=sys.stderr)
    command = [python, '-m', 'rot_convert', 'bag']
    runs = [
        ('baseline: rosbags read, deserialize, serialize, write', args.count,
         lambda out: [python, str(Path(__file__).resolve()), '--baseline',
                      str(bags[args.count]), str(out)]),
        ('rot-convert bag', args.count,
         lambda out: command + [str(bags[args.count]), str(out)]),
        ('rot-convert bag (small bag)', small,
         lambda out: command + [str(bags[small]), str(out)]),
        ('rot-convert bag --plot', args.count,
         lambda out: command + [str(bags[args.count]), str(out), '--plot',
                                str(work / 'plots')]),
    ]
    best = {}
    for _ in range(args.repeat):            # interleaved, so that load hits every run alike
        for name, n, make_args in runs:
            out = work / 'out'
            shutil.rmtree(out, ignore_errors=True)
            wall, rss, status = measure(make_args(out))
            if status not in (0, 1):
                print(f'{name}: exit status {status}', file=sys.stderr)
                return 1
            old = best.get(name)
            best[name] = (name, n, min(wall, old[2]) if old else wall,
                          max(rss, old[3]) if old else rss)
            shutil.rmtree(out, ignore_errors=True)
    results = [best[name] for name, _, _ in runs]
    base = results[0][2]
    print(f'machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, '
          f'python {platform.python_version()}, load average '
          f'{", ".join(f"{v:.2f}" for v in os.getloadavg())}; storage {args.storage}')
    print()
    print('| run | messages | wall (s) | us / message | / baseline | peak RSS (MiB) |')
    print('| --- | ---: | ---: | ---: | ---: | ---: |')
    for name, n, wall, rss in results:
        print(f'| {name} | {n:,} | {wall:.2f} | {wall / n * 1e6:.1f} | '
              f'{wall / base * args.count / n:.2f} | {rss:.0f} |')
    convert, small_run, plotted = results[1], results[2], results[3]
    print()
    print(f'convert / baseline: {convert[2] / base:.2f} (target <= 1.5)')
    print(f'peak RSS {convert[1]:,} messages - {small_run[1]:,} messages: '
          f'{convert[3] - small_run[3]:.1f} MiB (target <= 50)')
    print(f'--plot adds {plotted[2] - convert[2]:.2f} s')
    if args.work is None:
        shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
