"""
Benchmark the frame correction (rot_convert.core.frames) against the conversion it joins.

Not a test: it prints a table. Run it from the repository root with OpenBLAS tuning unset:

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python bench/bench_frames.py

Rows, per orientation. Each row is timed as the best of many short passes (a pass is one
call per input of a small set), the rows taking turns pass by pass, so that a machine busy
with other work slows every row alike and the minimum is the undisturbed figure:

* the conversion of one quaternion (``convert_quaternion``) as the node calls it by default,
  with ``frames`` not given, with the identity correction and with a NED/FRD input mounted
  at (0, 0, 90) degrees;
* the correction functions alone: the identity check, the orientation, one body vector and
  one covariance (an Imu has two vectors and three covariances), the covariance both for a
  quarter-turn mounting (a signed reordering) and for another (the products A S A^T);
* the batch path (N = 10^5 quaternions per call, the PoseArray path), with and without the
  correction, and the batch correction alone.

``ROT_CONVERT_ROOT`` points the script at another source tree (e.g. an export of an older
commit): the rows that tree cannot run are left out, so the default path of two trees can
be compared with one command.
"""

import os
import platform
import sys
import time

import numpy as np

# Run from a source checkout: the package is the directory above bench/ (or the one named).
sys.path.insert(0, os.environ.get('ROT_CONVERT_ROOT')
                or os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rot_convert.core import batch  # noqa: E402, I100
from rot_convert.core.convert import convert_quaternion  # noqa: E402

try:
    from rot_convert.core import frames  # noqa: E402
except ImportError:
    frames = None

CALLS = 200          # inputs of one scalar pass
ROUNDS = 300         # passes of every scalar row, taking turns
BATCH_N = 10 ** 5
BATCH_ROUNDS = 15


def loop(function, inputs):
    """Return a callable that applies ``function`` to every input once."""
    def run():
        for value in inputs:
            function(value)
    return run


def best_in_turns(rows: list, count: int, rounds: int) -> list:
    """Time (name, run) rows in turns, ``rounds`` passes each; return (name, best per item)."""
    best = [float('inf')] * len(rows)
    clock = time.perf_counter
    for _ in range(rounds):
        for index, (_, run) in enumerate(rows):
            start = clock()
            run()
            best[index] = min(best[index], clock() - start)
    return [(name, seconds / count) for (name, _), seconds in zip(rows, best)]


def main() -> None:
    """Time every row and print the table."""
    rng = np.random.default_rng(18)
    q = rng.normal(size=(CALLS, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    quaternions = [tuple(row) for row in q.tolist()]
    vectors = [tuple(row) for row in rng.normal(size=(CALLS, 3)).tolist()]
    covariances = [tuple(row) for row in rng.normal(size=(CALLS, 9)).tolist()]
    many = rng.normal(size=(BATCH_N, 4))
    many /= np.linalg.norm(many, axis=1)[:, None]

    rows = [('convert_quaternion(q), frames not given', loop(convert_quaternion, quaternions))]
    batch_rows = [('convert_quaternions(N), frames not given',
                   lambda: batch.convert_quaternions(many))]
    if frames is not None:
        identity = frames.IDENTITY_CORRECTION
        ned = frames.frame_correction('ned', 'frd', (0.0, 0.0, 90.0))
        tilted = frames.frame_correction('ned', 'frd', (0.0, 0.0, 30.0))
        rows += [
            ('convert_quaternion(q, frames=identity)',
             loop(lambda v: convert_quaternion(v, frames=identity), quaternions)),
            ('convert_quaternion(q, frames=NED/FRD, mounting 0 0 90)',
             loop(lambda v: convert_quaternion(v, frames=ned), quaternions)),
            ('output_quaternion_from_input, identity',
             loop(lambda v: frames.output_quaternion_from_input(identity, v), quaternions)),
            ('output_quaternion_from_input, NED/FRD + mounting',
             loop(lambda v: frames.output_quaternion_from_input(ned, v), quaternions)),
            ('output_vector_from_input, NED/FRD + mounting',
             loop(lambda v: frames.output_vector_from_input(ned, v), vectors)),
            ('output_covariance_from_input, NED/FRD + mounting',
             loop(lambda v: frames.output_covariance_from_input(ned, v), covariances)),
            ('output_covariance_from_input, NED/FRD, mounting 0 0 30 (A S A^T)',
             loop(lambda v: frames.output_covariance_from_input(tilted, v), covariances)),
        ]
        batch_rows += [
            ('convert_quaternions(N, frames=NED/FRD, mounting 0 0 90)',
             lambda: batch.convert_quaternions(many, frames=ned)),
            ('output_quaternions_from_input(N), NED/FRD + mounting',
             lambda: batch.output_quaternions_from_input(ned, many)),
        ]
    rows = best_in_turns(rows, CALLS, ROUNDS)
    batch_rows = best_in_turns(batch_rows, BATCH_N, BATCH_ROUNDS)
    print(f'python {platform.python_version()}, numpy {np.__version__}, '
          f'{os.cpu_count()} logical CPUs, load {os.getloadavg()[0]:.2f}')
    print(f'| per orientation (scalar: best of {ROUNDS} passes of {CALLS}) | us |')
    print('|---|---:|')
    for name, seconds in rows:
        print(f'| {name} | {seconds * 1e6:.3f} |')
    print()
    print(f'| per orientation (batch: N = {BATCH_N}, best of {BATCH_ROUNDS}) | ns |')
    print('|---|---:|')
    for name, seconds in batch_rows:
        print(f'| {name} | {seconds * 1e9:.1f} |')


if __name__ == '__main__':
    main()
