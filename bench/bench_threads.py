"""
Measure CPU per message by thread: where a system under test spends its time at one rate.

Each system of ``bench/bench_node.py`` (and two probes, ``probe_relay`` and ``probe_steps``:
``bench/probe_converter.py`` in the converter's place; ``probe_relay_fastdds_default`` and
``converter_fastdds_default`` without the converter's Fast DDS profile, ``raw_relay3_profile``
the raw relay with it) runs in the node benchmark's harness
for one rung (default 10 s at 1,000 msg/s), the systems alternating ``--repeats`` times.
Printed per run: CPU seconds per 1,000 messages of the whole process, of its main thread
(Python, the executor, the publishes) and of the Fast DDS threads; the probes' step timings
land in their log (``bench/results/<stamp>/``).

    .venv/bin/python bench/bench_threads.py raw_relay3,converter --repeats 3
"""

import argparse
import copy
import os
import statistics
import sys
import types
from typing import Dict, List, Tuple

import bench_node

HERE = os.path.dirname(os.path.abspath(__file__))
_CLK_TCK = os.sysconf('SC_CLK_TCK')


def thread_cpu(pid: int) -> Dict[str, Tuple[str, float]]:
    """Return {thread id: (name, utime + stime in seconds)} of a process."""
    found = {}
    for tid in os.listdir('/proc/%d/task' % pid):
        try:
            with open('/proc/%d/task/%s/stat' % (pid, tid)) as handle:
                text = handle.read()
        except OSError:
            continue
        fields = text[text.rindex(')') + 2:].split()
        found[tid] = (text[text.index('(') + 1:text.rindex(')')],
                      (int(fields[11]) + int(fields[12])) / _CLK_TCK)
    return found


def probe_systems(systems: Dict[str, bench_node.System]) -> None:
    """
    Add the probes and the Fast DDS profile variants (see the module docstring).

    ``probe_relay`` and ``probe_steps`` take the converter's command line and run another
    program; the variants put their system's command line under ``env``.
    """
    base = systems['converter']
    for mode in ('relay', 'steps'):
        probe = copy.copy(base)
        probe.name = 'probe_' + mode
        probe.label = 'converter node, callback: %s (bench/probe_converter.py)' % mode
        probe.argv = ['env', 'PROBE=' + mode, sys.executable,
                      os.path.join(HERE, 'probe_converter.py')] + base.argv[1:]
        systems[probe.name] = probe
    variant = copy.copy(systems['probe_relay'])
    variant.name = 'probe_relay_fastdds_default'
    variant.argv = ['env', 'FASTDDS_BUILTIN_TRANSPORTS=DEFAULT'] + variant.argv
    systems[variant.name] = variant
    relay = systems['raw_relay3']
    variant = copy.copy(relay)
    variant.name = 'raw_relay3_profile'
    variant.argv = ['env', 'FASTRTPS_DEFAULT_PROFILES_FILE=' + os.path.join(
        os.path.dirname(HERE), 'config', 'fastdds.xml')] + relay.argv
    systems[variant.name] = variant


def main() -> int:
    """Run the systems alternately and print CPU per 1,000 messages by thread."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('systems', help='comma-separated system names of bench_node.py')
    parser.add_argument('--rate', type=float, default=1000.0)
    parser.add_argument('--seconds', type=float, default=10.0)
    parser.add_argument('--repeats', type=int, default=2)
    parser.add_argument('--domain', type=int, default=None)
    args = parser.parse_args()
    bench = bench_node.Bench(types.SimpleNamespace(
        domain=args.domain, sink_executor='events', one_sink=False, poses=1000))
    systems = bench_node.make_systems(None, 1000, dict(bench_node.CONVERTER_RAW_PARAMETERS))
    probe_systems(systems)
    names = args.systems.split(',')
    totals: Dict[str, List[Tuple[float, float]]] = {name: [] for name in names}
    print('| system | run | total | main thread | other threads | lost |')
    print('|---|---:|---:|---:|---:|---:|')
    try:
        for run in range(args.repeats):
            for name in names:
                with bench.running(systems[name]) as (source, sink, sut):
                    sink.ask('reset')
                    before = thread_cpu(sut.pid)
                    source.ask('burst %g %g' % (args.rate, args.seconds))
                    sent = source.ask('wait', timeout=args.seconds * 4 + 30)['sent']
                    after = thread_cpu(sut.pid)
                    report = bench.drain(sink, sent)
                used = {tid: cpu - before.get(tid, ('', 0.0))[1]
                        for tid, (_, cpu) in after.items()}
                total = sum(used.values()) * 1000.0 / sent
                main_thread = used.get(str(sut.pid), 0.0) * 1000.0 / sent
                totals[name].append((total, main_thread))
                print('| %s | %d | %.3f | %.3f | %.3f | %d |' % (
                    name, run + 1, total, main_thread, total - main_thread,
                    sent - min(report['counts'].values())), flush=True)
    finally:
        bench.stop_all()
    print()
    print('| system (median of %d runs), s per 1,000 messages at %g msg/s | total | main '
          'thread |' % (args.repeats, args.rate))
    print('|---|---:|---:|')
    for name, found in totals.items():
        print('| %s | %.3f | %.3f |' % (name, statistics.median(t for t, _ in found),
                                        statistics.median(m for _, m in found)))
    print('logs in %s' % bench.log_dir)
    return 0


if __name__ == '__main__':
    sys.exit(main())
