"""
Benchmark rot_convert.transformations against transforms3d, which tf_transformations runs.

Not a test: it prints a table. Run it from the repository root with

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python bench/bench_transformations.py

transforms3d (pinned in ``requirements-dev.txt``) is needed here only. Each row times one call
on one rotation, both sides on numpy arrays (what ``tf_transformations`` users pass):
``euler_from_quaternion(q)`` against ``transforms3d.euler.quat2euler`` (``tf_transformations``
runs ``mat2euler(quat2mat(q))`` plus building a 4x4 matrix in between) and
``quaternion_from_matrix(M)`` on a 4x4 against ``transforms3d.quaternions.mat2quat`` on the
3x3 block (``tf_transformations`` adds ``affines.decompose``), and the other conversions the
same way. Ours include their validation; transforms3d does none. Times are the minimum over
repeats of ``timeit``; the ratios are from the same run.

Accuracy: rotations at 1e-8, 1e-10 and 1e-12 rad from gimbal lock in all 24 sequences, turned
into Euler angles by ``transforms3d.euler.quat2euler`` (what ``tf_transformations``'
``euler_from_quaternion`` computes) and by ours, and rebuilt; the worst rotation angle between
input and rebuilt rotation.
"""

import math
import os
import platform
import sys

import numpy as np
import transforms3d
from transforms3d import euler as t3d_euler
from transforms3d import quaternions as t3d_quaternions

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bench_core import best  # noqa: E402, I100
from bench_core import cpu_model  # noqa: E402
from rot_convert import transformations as tft  # noqa: E402, I100

CALLS = 2000
REPEATS = 7
#: The speed target: ours at most as slow as transforms3d (ratio ours / transforms3d).
TARGET = 1.0
#: The rows the target applies to.
TARGET_ROWS = ('euler_from_quaternion', 'quaternion_from_matrix')


def per_call(function, inputs) -> float:
    """Return the best time of one call of ``function`` over ``inputs``, in seconds."""
    def run():
        for value in inputs:
            function(value)
    return best(run, 1, REPEATS) / len(inputs)


def rebuild_error(a, b) -> float:
    """Return the angle of the rotation between two rotation matrices (3x3 or 4x4)."""
    r = np.asarray(a)[:3, :3].T @ np.asarray(b)[:3, :3]
    v = (r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1])
    return abs(math.atan2(math.hypot(*v), np.trace(r) - 1.0))


def accuracy() -> list:
    """Return (margin, worst transforms3d, worst ours) of the rebuild near gimbal lock."""
    rows = []
    for margin in (1e-8, 1e-10, 1e-12):
        worst_t3d = worst_ours = 0.0
        for axes, (_, parity, repetition, _) in tft.AXES_TUPLES.items():
            if repetition:
                middles = (margin, math.pi - margin)
                middles = tuple(-m for m in middles) if parity else middles
            else:
                middles = (math.pi / 2 - margin, margin - math.pi / 2)
            for middle in middles:
                for first, third in ((0.3, 0.2), (-2.5, 1.0), (3.0, -3.1)):
                    q = tft.quaternion_from_euler(first, middle, third, axes)
                    expected = tft.quaternion_matrix(q)
                    theirs = t3d_euler.quat2euler(q[[3, 0, 1, 2]], axes)
                    ours = tft.euler_from_quaternion(q, axes)
                    worst_t3d = max(worst_t3d, rebuild_error(
                        t3d_euler.euler2mat(*theirs, axes=axes), expected))
                    worst_ours = max(worst_ours, rebuild_error(
                        tft.euler_matrix(*ours, axes=axes), expected))
        rows.append((margin, worst_t3d, worst_ours))
    return rows


def main() -> int:
    """Print the machine and the table; return 1 if a target row is slower than transforms3d."""
    rng = np.random.default_rng(19)
    q = rng.normal(size=(CALLS, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    xyzw = list(q)
    wxyz = [row[[3, 0, 1, 2]].copy() for row in q]
    m4 = [tft.quaternion_matrix(row) for row in q]
    m3 = [m[:3, :3].copy() for m in m4]
    e = [np.array(tft.euler_from_quaternion(row)) for row in q]
    rows = [
        ('euler_from_quaternion', per_call(tft.euler_from_quaternion, xyzw),
         per_call(t3d_euler.quat2euler, wxyz)),
        ('quaternion_from_matrix', per_call(tft.quaternion_from_matrix, m4),
         per_call(t3d_quaternions.mat2quat, m3)),
        ('euler_from_matrix', per_call(tft.euler_from_matrix, m4),
         per_call(t3d_euler.mat2euler, m3)),
        ('quaternion_from_euler', per_call(lambda a: tft.quaternion_from_euler(*a), e),
         per_call(lambda a: t3d_euler.euler2quat(*a), e)),
        ('euler_matrix', per_call(lambda a: tft.euler_matrix(*a), e),
         per_call(lambda a: t3d_euler.euler2mat(*a), e)),
        ('quaternion_matrix', per_call(tft.quaternion_matrix, xyzw),
         per_call(t3d_quaternions.quat2mat, wxyz)),
        ('quaternion_multiply', per_call(lambda a: tft.quaternion_multiply(a, a), xyzw),
         per_call(lambda a: t3d_quaternions.qmult(a, a), wxyz)),
    ]
    print('## Machine')
    print(f'cpu: {cpu_model()} ({os.cpu_count()} logical CPUs)')
    print(f'python {platform.python_version()}, numpy {np.__version__}, '
          f'transforms3d {transforms3d.__version__}')
    print('load average at start (1, 5, 15 min): '
          + ', '.join(f'{x:.2f}' for x in os.getloadavg()))
    print()
    print('| function (one rotation, numpy input) | ours (us) | transforms3d (us) | '
          'ours / transforms3d |')
    print('| --- | ---: | ---: | ---: |')
    failed = []
    for name, ours, theirs in rows:
        ratio = ours / theirs
        print(f'| `{name}` | {ours * 1e6:.2f} | {theirs * 1e6:.2f} | {ratio:.2f} |')
        if name in TARGET_ROWS and ratio > TARGET:
            failed.append(name)
    print()
    print('| distance from gimbal lock (rad) | worst rebuild, transforms3d (rad) | '
          'worst rebuild, ours (rad) |')
    print('| ---: | ---: | ---: |')
    for margin, theirs, ours in accuracy():
        print(f'| {margin:.0e} | {theirs:.2g} | {ours:.2g} |')
    print()
    print('target (ours / transforms3d <= 1 for ' + ', '.join(TARGET_ROWS) + '): '
          + ('met' if not failed else 'NOT met for ' + ', '.join(failed)))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
