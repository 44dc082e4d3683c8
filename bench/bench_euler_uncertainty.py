"""
Benchmark the Euler uncertainty and rate functions against the Euler conversion they build on.

Not a test: it prints a table. Run it with

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python bench/bench_euler_uncertainty.py

Scalar: the cost of one call (Python tuples in, as a message gives them) of each function of
``rot_convert.core.euler_uncertainty``, in the default sequence ``xyz``, side by side with
``euler_from_quaternion`` of a checked quaternion (``check_quaternion`` then the conversion:
every function here validates its quaternion and converts it), and the ratio. Batch: the
same on N = 10^5 rows with ``rot_convert.core.batch.euler_uncertainty``, against
``batch.convert_quaternions``. Times are CPU times of the process (``time.process_time``,
so that the other processes of a busy machine do not count), the minimum over repeats of
``timeit``: 60 runs of 250 calls for the scalar functions, 7 runs for the batch ones.
"""

import os
import sys
import time
import timeit

import numpy as np

# Run from a source checkout: the package is the directory above bench/.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bench_core import cpu_model  # noqa: E402, I100
from rot_convert.core import batch  # noqa: E402, I100
from rot_convert.core import euler  # noqa: E402
from rot_convert.core import euler_uncertainty as eu  # noqa: E402
from rot_convert.core import quaternion  # noqa: E402
from rot_convert.core.batch import euler_uncertainty as beu  # noqa: E402

SCALAR_CALLS = 250
REPEATS = 7
#: Scalar timings: the minimum over many short runs, which a busy machine disturbs least.
SCALAR_REPEATS = 60
BATCH_N = 10 ** 5


def best(function, number: int, repeats: int = REPEATS) -> float:
    """Return the minimum over the repeats of the CPU time of ``number`` calls, per call."""
    return min(timeit.repeat(function, number=number, repeat=repeats,
                             timer=time.process_time)) / number


def main() -> int:
    """Time every function, print the tables; return 0."""
    rng = np.random.default_rng(0)
    q = rng.normal(size=(SCALAR_CALLS, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    qs = [tuple(row) for row in q.tolist()]
    sigma = (1e-4, 1e-5, 0.0, 1e-5, 2e-4, 0.0, 0.0, 0.0, 1e-2)
    omega = (0.01, -0.02, 0.3)
    check = quaternion.check_quaternion

    def reference():
        for value in qs:
            euler.euler_from_quaternion(check(value)[0], 'xyz')

    covariances = [eu.euler_covariance_from_rotation_covariance(value, sigma) for value in qs]
    cases = [
        ('euler_jacobian (world)', lambda: [eu.euler_jacobian(v) for v in qs]),
        ('euler_covariance_from_rotation_covariance (world)',
         lambda: [eu.euler_covariance_from_rotation_covariance(v, sigma) for v in qs]),
        ('euler_covariance_from_rotation_covariance (body)',
         lambda: [eu.euler_covariance_from_rotation_covariance(v, sigma, side='body')
                  for v in qs]),
        ('euler_stddev_from_euler_covariance',
         lambda: [eu.euler_stddev_from_euler_covariance(c) for c in covariances]),
        ('euler_rates_from_angular_velocity',
         lambda: [eu.euler_rates_from_angular_velocity(v, omega) for v in qs]),
        ('covariance_state + check_rotation_covariance',
         lambda: [(eu.covariance_state(sigma), eu.check_rotation_covariance(sigma))
                  for _ in qs]),
    ]
    base = best(reference, 1, SCALAR_REPEATS) / SCALAR_CALLS
    print('# Euler uncertainty benchmark')
    print(f'cpu: {cpu_model()}; load average {os.getloadavg()[0]:.2f}')
    print()
    print(f'## scalar, per call (xyz, {SCALAR_CALLS} random rotations)')
    print('| function | us / call | check_quaternion + euler_from_quaternion (us) | ratio |')
    print('| --- | ---: | ---: | ---: |')
    for name, function in cases:
        cost = best(function, 1, SCALAR_REPEATS) / SCALAR_CALLS
        print(f'| {name} | {cost * 1e6:.2f} | {base * 1e6:.2f} | {cost / base:.2f} |')
    print()

    qb = rng.normal(size=(BATCH_N, 4))
    qb /= np.linalg.norm(qb, axis=1)[:, None]
    sb = np.tile(sigma, (BATCH_N, 1))
    wb = np.tile(omega, (BATCH_N, 1))
    batch_base = best(lambda: batch.convert_quaternions(qb), 1)
    batch_cases = [
        ('euler_jacobians', lambda: beu.euler_jacobians(qb)),
        ('euler_covariances_from_rotation_covariances',
         lambda: beu.euler_covariances_from_rotation_covariances(qb, sb)),
        ('euler_rates_from_angular_velocities',
         lambda: beu.euler_rates_from_angular_velocities(qb, wb)),
    ]
    print(f'## batch, N = {BATCH_N}')
    print('| function | ns / row | batch.convert_quaternions (ns / row) | ratio |')
    print('| --- | ---: | ---: | ---: |')
    for name, function in batch_cases:
        cost = best(function, 1)
        print(f'| {name} | {cost / BATCH_N * 1e9:.1f} | {batch_base / BATCH_N * 1e9:.1f} | '
              f'{cost / batch_base:.2f} |')
    return 0


if __name__ == '__main__':
    sys.exit(main())
