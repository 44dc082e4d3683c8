"""
Benchmark the core conversions against scipy, and measure their accuracy.

Not a test: it prints a table. Run it with OpenBLAS tuning variables unset, e.g.

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python bench/bench_core.py

Sections:

* scalar: one rotation per call (the node's per-message path) against scipy's single-rotation
  call chains ``Rotation.from_quat(q).as_euler('xyz')``, ``Rotation.from_quat(q).as_rotvec()``
  and ``Rotation.from_matrix(R).as_quat()``. Our inputs are Python tuples (what a message
  gives), scipy's numpy arrays (what it takes); scipy's quaternions are x, y, z, w. "checked"
  rows include our validation and normalisation (as scipy's ``from_*`` does its own), "bare"
  rows call the conversion alone.
* batch: N = 10^6 rotations at once, ours (numpy, ``rot_convert.core.batch``, validation
  included) against the same scipy chains on arrays.
* accuracy: over 10^5 random rotations in each of the 24 sequences, the worst round-trip
  error quaternion -> Euler -> quaternion (and matrix -> Euler -> quaternion), as the
  rotation angle between input and result; and the error of the rotation angle of rotations
  by 1e-9 and pi - 1e-9 rad against mpmath at 50 digits.

Times are the minimum over repeats of ``timeit`` (the least disturbed run).
"""

import math
import os
import platform
import sys
import timeit

import mpmath
import numpy as np
import scipy
from scipy.spatial.transform import Rotation

# Run from a source checkout: the package is the directory above bench/.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from rot_convert.core import axis_angle  # noqa: E402, I100
from rot_convert.core import batch  # noqa: E402
from rot_convert.core import euler  # noqa: E402
from rot_convert.core import matrix  # noqa: E402
from rot_convert.core import quaternion  # noqa: E402

SCALAR_CALLS = 2000
SCALAR_REPEATS = 7
BATCH_N = 10 ** 6
BATCH_REPEATS = 5
ACCURACY_N = 10 ** 5
EDGE_AXES = 2000
TARGET_SCALAR = 5.0       # scalar paths at least 5x faster than scipy's single calls
TARGET_BATCH = 1.0        # batch paths at most as slow as scipy (ratio ours / scipy)
TARGET_ROUND_TRIP = 1e-14
TARGET_EDGE = 1e-15


def cpu_model() -> str:
    """Return the CPU model name from /proc/cpuinfo."""
    try:
        with open('/proc/cpuinfo') as handle:
            for line in handle:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or 'unknown'


def print_machine() -> None:
    """Print what the figures were measured on."""
    print('## Machine')
    print(f'cpu: {cpu_model()} ({os.cpu_count()} logical CPUs)')
    print(f'python {platform.python_version()} ({sys.executable}), numpy {np.__version__}, '
          f'scipy {scipy.__version__}, mpmath {mpmath.__version__}')
    for name in ('OPENBLAS_CORETYPE', 'OPENBLAS_L2_SIZE', 'OPENBLAS_NUM_THREADS',
                 'OMP_NUM_THREADS', 'NUMPY_MADVISE_HUGEPAGE'):
        print(f'{name}: {os.environ.get(name, "(unset)")}')
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    print(f'load average at start (1, 5, 15 min): {load}')
    try:
        import threadpoolctl
    except ImportError:
        print('threadpoolctl: not installed')
    else:
        for pool in threadpoolctl.threadpool_info():
            print(f"threadpool: {pool.get('internal_api')} {pool.get('version')} "
                  f"threads={pool.get('num_threads')} {pool.get('architecture', '')}")
    print()


def best(function, number: int, repeats: int) -> float:
    """Return the minimum over ``repeats`` of the time of ``number`` calls, per call."""
    return min(timeit.repeat(function, number=number, repeat=repeats)) / number


def scalar_loop(function, inputs):
    """Return a callable that applies ``function`` to every input once."""
    def run():
        for value in inputs:
            function(value)
    return run


def table(title: str, rows: list, unit: str, scale: float) -> None:
    """Print a markdown table of (name, ours, scipy) rows with the ratio ours / scipy."""
    print(f'## {title}')
    print(f'| conversion | ours ({unit}) | scipy ({unit}) | ours / scipy | scipy / ours |')
    print('| --- | ---: | ---: | ---: | ---: |')
    for name, ours, theirs in rows:
        if theirs is None:
            print(f'| {name} | {ours * scale:.3f} | - | - | - |')
        else:
            print(f'| {name} | {ours * scale:.3f} | {theirs * scale:.3f} | '
                  f'{ours / theirs:.3f} | {theirs / ours:.1f}x |')
    print()


def bench_scalar(rng) -> list:
    """Time the per-rotation paths; return the rows of the table."""
    q = rng.normal(size=(SCALAR_CALLS, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    r = batch._matrix_from_quaternion(q)
    q_ours = [tuple(row) for row in q.tolist()]
    r_ours = [tuple(tuple(x) for x in m) for m in r.tolist()]
    q_scipy = [np.array(row[[1, 2, 3, 0]]) for row in q]
    r_scipy = [np.array(m) for m in r]

    def time_it(function, inputs):
        return best(scalar_loop(function, inputs), 1, SCALAR_REPEATS) / len(inputs)

    check_q = quaternion.check_quaternion
    check_m = matrix.check_matrix

    def euler_checked(value):
        return euler.euler_from_quaternion(check_q(value)[0], 'xyz')

    def rotvec_checked(value):
        return axis_angle.rotation_vector_from_quaternion(check_q(value)[0])

    def quat_checked(value):
        return quaternion.quaternion_from_matrix(check_m(value)[0])

    def euler_bare(value):
        return euler.euler_from_quaternion(value, 'xyz')

    from_quat = Rotation.from_quat
    from_matrix = Rotation.from_matrix
    scipy_euler = time_it(lambda value: from_quat(value).as_euler('xyz'), q_scipy)
    scipy_rotvec = time_it(lambda value: from_quat(value).as_rotvec(), q_scipy)
    scipy_quat = time_it(lambda value: from_matrix(value).as_quat(), r_scipy)
    return [
        ('quaternion -> Euler xyz, checked', time_it(euler_checked, q_ours), scipy_euler),
        ('quaternion -> Euler xyz, bare', time_it(euler_bare, q_ours), scipy_euler),
        ('quaternion -> rotation vector, checked', time_it(rotvec_checked, q_ours),
         scipy_rotvec),
        ('quaternion -> rotation vector, bare',
         time_it(axis_angle.rotation_vector_from_quaternion, q_ours), scipy_rotvec),
        ('matrix -> quaternion, checked', time_it(quat_checked, r_ours), scipy_quat),
        ('matrix -> quaternion, bare', time_it(quaternion.quaternion_from_matrix, r_ours),
         scipy_quat),
    ]


def bench_batch(rng) -> list:
    """Time the N = 10^6 array paths; return the rows of the table."""
    q = rng.normal(size=(BATCH_N, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    q_scipy = np.ascontiguousarray(q[:, [1, 2, 3, 0]])
    r = batch._matrix_from_quaternion(q)

    def ours_euler():
        return batch._euler_from_quaternion(batch._check_quaternions(q)[0], 'xyz')

    def ours_rotvec():
        return batch._rotation_vector_from_quaternion(batch._check_quaternions(q)[0])

    def ours_quat():
        return batch._quaternion_from_matrix(batch._check_matrices(r)[0])

    def time_it(function):
        return best(function, 1, BATCH_REPEATS)

    rows = [
        ('quaternion -> Euler xyz', time_it(ours_euler),
         time_it(lambda: Rotation.from_quat(q_scipy).as_euler('xyz'))),
        ('quaternion -> rotation vector', time_it(ours_rotvec),
         time_it(lambda: Rotation.from_quat(q_scipy).as_rotvec())),
        ('matrix -> quaternion', time_it(ours_quat),
         time_it(lambda: Rotation.from_matrix(r).as_quat())),
        ('convert_quaternions (every output + report figures)',
         time_it(lambda: batch.convert_quaternions(q)), None),
    ]
    return rows


def rotation_angle_between(q: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Return the angle of the rotation q^-1 p for unit quaternion arrays (N, 4)."""
    w = np.sum(q * p, axis=1)
    qw, qx, qy, qz = q.T
    pw, px, py, pz = p.T
    x = qw * px - qx * pw - qy * pz + qz * py
    y = qw * py + qx * pz - qy * pw - qz * px
    z = qw * pz - qx * py + qy * px - qz * pw
    return 2.0 * np.arctan2(np.sqrt(x * x + y * y + z * z), np.abs(w))


def near_lock(rng, sequence: str, n: int) -> np.ndarray:
    """Return quaternions whose middle Euler angle is within 1e-6 rad of gimbal lock."""
    proper = euler.parse_sequence(sequence).proper
    angles = rng.uniform(-math.pi, math.pi, (n, 3))
    offset = 10.0 ** rng.uniform(-17, -6, n) * rng.choice([0.0, 1.0], n, p=[0.1, 0.9])
    side = rng.choice([True, False], n)
    if proper:
        angles[:, 1] = np.where(side, offset, math.pi - offset)
    else:
        angles[:, 1] = np.where(side, 1.0, -1.0) * (math.pi / 2 - offset)
    return batch._quaternion_from_euler(angles, sequence)


def round_trips(rng) -> tuple:
    """Return per sequence the worst round-trip errors, and the overall worst."""
    q = rng.normal(size=(ACCURACY_N, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    r = batch._matrix_from_quaternion(q)
    scalar_q = [tuple(row) for row in q[:ACCURACY_N // 10].tolist()]
    results = []
    for sequence in euler.SEQUENCES:
        lock_q = near_lock(rng, sequence, ACCURACY_N // 10)
        worst = {}
        for label, values in (('random', q), ('near lock', lock_q)):
            angles = batch._euler_from_quaternion(values, sequence)
            back = batch._quaternion_from_euler(angles, sequence)
            worst[f'batch quaternion, {label}'] = rotation_angle_between(values, back).max()
        angles = batch._euler_from_matrix(r, sequence)
        back = batch._quaternion_from_euler(angles, sequence)
        worst['batch matrix, random'] = rotation_angle_between(q, back).max()
        angles = batch._euler_from_matrix(batch._matrix_from_quaternion(lock_q), sequence)
        back = batch._quaternion_from_euler(angles, sequence)
        worst['batch matrix, near lock'] = rotation_angle_between(lock_q, back).max()
        back = np.array([
            euler.quaternion_from_euler(euler.euler_from_quaternion(value, sequence), sequence)
            for value in scalar_q])
        worst['scalar quaternion, random'] = rotation_angle_between(
            q[:len(scalar_q)], back).max()
        results.append((sequence, worst))
    return results


def edge_angles(rng) -> list:
    """Return (case, worst absolute angle error) for rotations by 1e-9 and pi - 1e-9."""
    mpmath.mp.dps = 50
    axes = rng.normal(size=(EDGE_AXES, 3))
    axes /= np.linalg.norm(axes, axis=1)[:, None]
    rows = []
    for label, theta in (('1e-9', mpmath.mpf('1e-9')),
                         ('pi - 1e-9', mpmath.pi - mpmath.mpf('1e-9'))):
        quats, exact_q, mats = [], [], []
        for u in axes.tolist():
            u = [mpmath.mpf(c) for c in u]
            norm = mpmath.sqrt(sum(c * c for c in u))
            u = [c / norm for c in u]
            s, c = mpmath.sin(theta / 2), mpmath.cos(theta / 2)
            qd = [float(c)] + [float(s * x) for x in u]
            quats.append(qd)
            # The exact angle of the double quaternion, as rounded.
            qm = [mpmath.mpf(x) for x in qd]
            exact_q.append(2 * mpmath.atan2(mpmath.sqrt(sum(x * x for x in qm[1:])), abs(qm[0])))
            st, ct = mpmath.sin(theta), mpmath.cos(theta)
            m = [[float((1 - ct) * u[a] * u[b] + (ct if a == b else 0)
                        + st * (0 if a == b else (-u[3 - a - b] if (b - a) % 3 == 1
                                                  else u[3 - a - b])))
                  for b in range(3)] for a in range(3)]
            mats.append(m)
        quats = np.array(quats)
        mats = np.array(mats)
        exact_q = np.array([float(x) for x in exact_q])
        exact_m = float(theta)

        def worst(got, exact):
            return float(np.max(np.abs(np.asarray(got) - exact)))

        rows.append((f'{label}: quaternion -> angle, scalar', worst(
            [axis_angle.axis_angle_from_quaternion(row)[1] for row in quats.tolist()],
            exact_q)))
        rows.append((f'{label}: quaternion -> angle, batch',
                     worst(batch._axis_angle_from_quaternion(quats)[1], exact_q)))
        rows.append((f'{label}: quaternion -> norm of rotation vector, batch', worst(
            np.linalg.norm(batch._rotation_vector_from_quaternion(quats), axis=1), exact_q)))
        rows.append((f'{label}: matrix -> angle, scalar', worst(
            [axis_angle.axis_angle_from_matrix(m)[1] for m in mats.tolist()], exact_m)))
        rows.append((f'{label}: matrix -> angle, batch',
                     worst(batch._axis_angle_from_matrix(mats)[1], exact_m)))
        rows.append((f'{label}: scipy from_quat().magnitude() (reference)', worst(
            Rotation.from_quat(quats[:, [1, 2, 3, 0]]).magnitude(), exact_q)))
        rows.append((f'{label}: 2 acos(w) (the formula we avoid)', worst(
            2.0 * np.arccos(np.clip(np.abs(quats[:, 0]), -1, 1)), exact_q)))
    return rows


def main() -> int:
    """Run every section and print the tables; return 0."""
    rng = np.random.default_rng(20260513)
    print('# rot_convert core benchmark')
    print()
    print_machine()
    scalar_rows = bench_scalar(rng)
    table(f'Scalar, one rotation per call (mean of {SCALAR_CALLS} calls, best of '
          f'{SCALAR_REPEATS})', scalar_rows, 'us', 1e6)
    batch_rows = bench_batch(rng)
    table(f'Batch, N = {BATCH_N:,} (best of {BATCH_REPEATS})', batch_rows, 'ms', 1e3)

    trips = round_trips(rng)
    print(f'## Round trip, worst rotation angle error (rad) over {ACCURACY_N:,} random '
          f'rotations per sequence ({ACCURACY_N // 10:,} for scalar and near lock)')
    kinds = list(trips[0][1])
    print('| sequence | ' + ' | '.join(kinds) + ' |')
    print('| --- |' + ' ---: |' * len(kinds))
    overall = dict.fromkeys(kinds, 0.0)
    for sequence, worst in trips:
        print(f'| {sequence} | ' + ' | '.join(f'{worst[k]:.2e}' for k in kinds) + ' |')
        for kind in kinds:
            overall[kind] = max(overall[kind], worst[kind])
    print('| **all 24** | ' + ' | '.join(f'**{overall[k]:.2e}**' for k in kinds) + ' |')
    print()

    edges = edge_angles(rng)
    print(f'## Rotation angle error (rad, absolute) against mpmath, {EDGE_AXES} random axes')
    print('| case | worst error |')
    print('| --- | ---: |')
    for name, error in edges:
        print(f'| {name} | {error:.2e} |')
    print()

    print('## Targets')
    ok = True
    for name, ours, theirs in scalar_rows:
        if 'checked' in name:
            met = theirs / ours >= TARGET_SCALAR
            ok &= met
            print(f'- scalar {name}: {theirs / ours:.1f}x faster than scipy '
                  f'(target >= {TARGET_SCALAR:g}x): {"met" if met else "MISSED"}')
    for name, ours, theirs in batch_rows:
        if theirs is not None:
            met = ours / theirs <= TARGET_BATCH
            ok &= met
            print(f'- batch {name}: ratio {ours / theirs:.3f} (target <= {TARGET_BATCH:g}): '
                  f'{"met" if met else "MISSED"}')
    worst_trip = max(overall.values())
    met = worst_trip <= TARGET_ROUND_TRIP
    ok &= met
    print(f'- worst round trip {worst_trip:.2e} rad (target <= {TARGET_ROUND_TRIP:g}): '
          f'{"met" if met else "MISSED"}')
    ours_edges = [e for name, e in edges if 'scipy' not in name and 'acos' not in name]
    met = max(ours_edges) <= TARGET_EDGE
    ok &= met
    print(f'- worst angle error at 1e-9 and pi - 1e-9: {max(ours_edges):.2e} rad '
          f'(target <= {TARGET_EDGE:g}): {"met" if met else "MISSED"}')
    print(f'- all targets: {"met" if ok else "NOT all met"}')
    load = ', '.join(f'{x:.2f}' for x in os.getloadavg())
    print(f'\nload average at end (1, 5, 15 min): {load}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
