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
repeats; the two sides of each row are timed alternately, repeat by repeat, in the same run.

Accuracy: rotations at 1e-8, 1e-10 and 1e-12 rad from gimbal lock in all 24 sequences, turned
into Euler angles by ``transforms3d.euler.quat2euler`` (what ``tf_transformations``'
``euler_from_quaternion`` computes) and by ours, and rebuilt; the worst rotation angle between
input and rebuilt rotation.

The affine, projective and registration functions that ``tf_transformations`` adds (the
reflection, scale, shear, projection and clip matrices, compose/decompose, superimposition,
Arcball) are timed against ``tf_transformations``' own functions when its module is given:

    env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE .venv/bin/python \
        bench/bench_transformations.py --original path/to/tf_transformations/__init__.py

(the file of tf_transformations 1.1.1, which imports transforms3d; it is loaded from that
path, never installed). With it a table also times every rotation and pose function against
tf_transformations' own. Without it the rows of functions that wrap transforms3d are timed
against the transforms3d call they make, and the others are skipped with a message. Each pair
of a row is timed alternately, repeat by repeat, so that the machine's load slows both alike.
"""

import argparse
import importlib.util
import math
import os
import platform
import sys
import timeit

import numpy as np
import transforms3d
from transforms3d import affines as t3d_affines
from transforms3d import euler as t3d_euler
from transforms3d import quaternions as t3d_quaternions
from transforms3d import reflections as t3d_reflections
from transforms3d import shears as t3d_shears
from transforms3d import zooms as t3d_zooms

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from bench_core import cpu_model  # noqa: E402, I100
from rot_convert import transformations as tft  # noqa: E402, I100

CALLS = 500
#: Calls per repeat of each row of the affine table, and its repeats (each pair alternately).
AFFINE_CALLS = 200
AFFINE_REPEATS = 21
#: The speed target: ours at most as slow as transforms3d (ratio ours / transforms3d).
TARGET = 1.0
#: random_vector is numpy.random.random(size) in both: the row shows the spread of the timing.
SAME_CALL = 'random_vector (both: numpy.random.random)'
#: The rows the target applies to.
TARGET_ROWS = ('euler_from_quaternion', 'quaternion_from_matrix')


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


def load_original(path: str):
    """Return tf_transformations loaded from its ``__init__.py`` (or package directory)."""
    if os.path.isdir(path):
        path = os.path.join(path, '__init__.py')
    spec = importlib.util.spec_from_file_location('tf_transformations_original', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def alternating(ours, theirs, inputs, their_inputs=None) -> tuple:
    """
    Return the best time of one call of each function, timed alternately repeat by repeat.

    Each input is a tuple of arguments; ``their_inputs`` (default ``inputs``) are theirs.
    """
    runs = []
    for function, values in ((ours, inputs), (theirs, their_inputs or inputs)):
        def run(function=function, values=values):
            for value in values:
                function(*value)
        runs.append(run)
    times = [math.inf, math.inf]
    for _ in range(AFFINE_REPEATS):
        for k, run in enumerate(runs):
            times[k] = min(times[k], timeit.timeit(run, number=1))
    return times[0] / len(inputs), times[1] / len(inputs)


def arcball_drag(module):
    """Return a function that places, presses and drags an Arcball of ``module``."""
    def run(start, end):
        ball = module.Arcball()
        ball.place([320.0, 320.0], 320.0)
        ball.down(start)
        ball.drag(end)
        return ball.matrix()
    return run


def affine_inputs(rng) -> dict:
    """Return the argument tuples of each affine row, numpy arrays as users pass them."""
    n = AFFINE_CALLS
    points, normals, directions, eyes = (rng.random((4, n, 3)) - 0.5)
    perpendicular = np.cross(directions, rng.random((n, 3)) - 0.5)
    factors = rng.random(n) * 4 + 0.5
    angles = (rng.random(n) - 0.5) * 2.0
    parts = [(rng.random(3) + 0.5, rng.random(3) - 0.5, (rng.random(3) - 0.5) * 6,
              rng.random(3) - 0.5) for _ in range(n)]
    frustums = [(-1.0 - a, 1.0 + a, -1.0, 1.0, 0.1 + a, 10.0) for a in rng.random(n)]
    v0 = [rng.normal(size=(3, 20)) for _ in range(n)]
    v1 = [tft.random_rotation_matrix(rng.random(3))[:3, :3] @ v + 0.1 for v in v0]
    windows = [(rng.random(2) * 640, rng.random(2) * 640) for _ in range(n)]
    sphere = [tft.arcball_map_to_sphere(w[0], [320, 320], 320) for w in windows]
    axes = [tft.unit_vector(a) for a in rng.random((3, 3)) - 0.5]
    return {
        'reflection': list(zip(points, normals)),
        'scale': list(zip(factors, points, directions)),
        'shear': list(zip(angles, directions, points, perpendicular)),
        'projection': list(zip(points, normals, [None] * n, eyes)),
        'compose': parts,
        'frustum': frustums,
        'cell': [(rng.random(3) * 10 + 5, rng.random(3) * 30 + 75) for _ in range(n)],
        'points': list(zip(v0, v1)),
        'windows': windows,
        'constrain': [(v, axes[0]) for v in sphere],
        'nearest': [(v, axes) for v in sphere],
    }


def affine_rows(original, rng) -> tuple:
    """Return the (name, ours, theirs, compared with) rows of the affine functions, skipped."""
    inputs = affine_inputs(rng)
    reflections = [(tft.reflection_matrix(*a),) for a in inputs['reflection']]
    scalings = [(tft.scale_matrix(*a),) for a in inputs['scale']]
    shears = [(tft.shear_matrix(*a),) for a in inputs['shear']]
    projections = [(tft.projection_matrix(*a),) for a in inputs['projection']]
    composed = [(tft.compose_matrix(*a),) for a in inputs['compose']]
    # name, ours, transforms3d's call (None: tf_transformations' own numpy code), inputs
    table = [
        ('reflection_matrix', tft.reflection_matrix,
         lambda p, n: t3d_reflections.rfnorm2aff(n, p[:3]), inputs['reflection']),
        ('reflection_from_matrix', tft.reflection_from_matrix, t3d_reflections.aff2rfnorm,
         reflections),
        ('scale_matrix', tft.scale_matrix,
         lambda f, o, d: t3d_zooms.zfdir2aff(f, direction=d, origin=o), inputs['scale']),
        ('scale_from_matrix', tft.scale_from_matrix, t3d_zooms.aff2zfdir, scalings),
        ('shear_matrix', tft.shear_matrix,
         lambda a, d, p, n: t3d_shears.sadn2aff(a, d, n, p), inputs['shear']),
        ('shear_from_matrix', tft.shear_from_matrix, t3d_shears.aff2sadn, shears),
        ('projection_matrix', tft.projection_matrix, None, inputs['projection']),
        ('projection_from_matrix', tft.projection_from_matrix, None, projections),
        ('clip_matrix', tft.clip_matrix, None, inputs['frustum']),
        ('compose_matrix', tft.compose_matrix,
         lambda z, s, a, t: t3d_affines.compose(t, t3d_euler.euler2mat(*a), z, s),
         inputs['compose']),
        ('decompose_matrix', tft.decompose_matrix,
         lambda m: t3d_euler.mat2euler(t3d_affines.decompose(m)[1]), composed),
        ('orthogonalization_matrix', tft.orthogonalization_matrix, None, inputs['cell']),
        ('superimposition_matrix', tft.superimposition_matrix, None, inputs['points']),
        ('superimposition_matrix (usesvd=False)',
         lambda a, b: tft.superimposition_matrix(a, b, usesvd=False), None, inputs['points']),
        (SAME_CALL, tft.random_vector, np.random.random, [(3,)] * AFFINE_CALLS),
        ('Arcball place, down, drag, matrix', arcball_drag(tft), None, inputs['windows']),
        ('arcball_map_to_sphere', lambda p: tft.arcball_map_to_sphere(p, [320, 320], 320),
         None, [(w[0],) for w in inputs['windows']]),
        ('arcball_constrain_to_axis', tft.arcball_constrain_to_axis, None,
         inputs['constrain']),
        ('arcball_nearest_axis', tft.arcball_nearest_axis, None, inputs['nearest']),
    ]
    originals = {
        SAME_CALL: lambda o: o.random_vector,
        'Arcball place, down, drag, matrix': lambda o: arcball_drag(o),
        'arcball_map_to_sphere': lambda o: lambda p: o.arcball_map_to_sphere(
            p, [320, 320], 320),
        'superimposition_matrix (usesvd=False)': lambda o: lambda a, b: (
            o.superimposition_matrix(a, b, usesvd=False)),
    }
    rows = []
    skipped = []
    for name, ours, t3d, args in table:
        if original is not None:
            theirs = originals.get(name, lambda o: getattr(o, name))(original)
            against = 'tf_transformations'
        elif t3d is not None:
            theirs, against = t3d, 'numpy' if name == SAME_CALL else 'transforms3d'
        else:
            skipped.append(name)
            continue
        rows.append((name, *alternating(ours, theirs, args), against))
    return rows, skipped


def rotation_rows(original, rng) -> list:
    """Return (name, ours, tf_transformations) rows of the rotation and pose functions."""
    n = AFFINE_CALLS
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    other = rng.normal(size=(n, 4))
    other /= np.linalg.norm(other, axis=1)[:, None]
    m4 = [tft.quaternion_matrix(row) for row in q]
    e = [tuple(tft.euler_from_quaternion(row)) for row in q]
    axes = (rng.random((n, 3)) - 0.5)
    points = (rng.random((n, 3)) - 0.5)
    angles = rng.random(n) * 3.0
    about = [tft.rotation_matrix(a, d, p) for a, d, p in zip(angles, axes, points)]
    poses = [m @ tft.translation_matrix(p) for m, p in zip(m4, points)]
    table = [
        ('euler_from_quaternion', [(v,) for v in q]),
        ('quaternion_from_euler', e),
        ('euler_from_matrix', [(m,) for m in m4]),
        ('euler_matrix', e),
        ('quaternion_matrix', [(v,) for v in q]),
        ('quaternion_from_matrix', [(m,) for m in m4]),
        ('quaternion_multiply', list(zip(q, other))),
        ('quaternion_conjugate', [(v,) for v in q]),
        ('quaternion_inverse', [(v,) for v in q]),
        ('quaternion_slerp', [(a, b, 0.3) for a, b in zip(q, other)]),
        ('quaternion_about_axis', list(zip(angles, axes))),
        ('rotation_matrix', list(zip(angles, axes, points))),
        ('rotation_from_matrix', [(m,) for m in about]),
        ('random_quaternion', [(r,) for r in rng.random((n, 3))]),
        ('random_rotation_matrix', [(r,) for r in rng.random((n, 3))]),
        ('identity_matrix', [()] * n),
        ('translation_matrix', [(p,) for p in points]),
        ('translation_from_matrix', [(m,) for m in poses]),
        ('inverse_matrix', [(m,) for m in poses]),
        ('concatenate_matrices', list(zip(poses, m4))),
        ('is_same_transform', list(zip(poses, m4))),
        ('vector_norm', [(p,) for p in points]),
        ('unit_vector', [(p,) for p in points]),
    ]
    return [(name, *alternating(getattr(tft, name), getattr(original, name), args))
            for name, args in table]


def main() -> int:
    """Print the machine and the tables; return 1 if a target row is slower than theirs."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--original', metavar='PATH',
                        help="tf_transformations' __init__.py (or its directory), to time "
                             'its own functions')
    arguments = parser.parse_args()
    original = load_original(arguments.original) if arguments.original else None
    rng = np.random.default_rng(19)
    q = rng.normal(size=(CALLS, 4))
    q /= np.linalg.norm(q, axis=1)[:, None]
    xyzw = list(q)
    wxyz = [row[[3, 0, 1, 2]].copy() for row in q]
    m4 = [tft.quaternion_matrix(row) for row in q]
    m3 = [m[:3, :3].copy() for m in m4]
    e = [np.array(tft.euler_from_quaternion(row)) for row in q]
    one = [(row,) for row in xyzw]
    rows = [
        ('euler_from_quaternion', *alternating(tft.euler_from_quaternion, t3d_euler.quat2euler,
                                               one, [(row,) for row in wxyz])),
        ('quaternion_from_matrix', *alternating(tft.quaternion_from_matrix,
                                                t3d_quaternions.mat2quat, [(m,) for m in m4],
                                                [(m,) for m in m3])),
        ('euler_from_matrix', *alternating(tft.euler_from_matrix, t3d_euler.mat2euler,
                                           [(m,) for m in m4], [(m,) for m in m3])),
        ('quaternion_from_euler', *alternating(tft.quaternion_from_euler,
                                               t3d_euler.euler2quat, [tuple(a) for a in e])),
        ('euler_matrix', *alternating(tft.euler_matrix, t3d_euler.euler2mat,
                                      [tuple(a) for a in e])),
        ('quaternion_matrix', *alternating(tft.quaternion_matrix, t3d_quaternions.quat2mat,
                                           one, [(row,) for row in wxyz])),
        ('quaternion_multiply', *alternating(tft.quaternion_multiply, t3d_quaternions.qmult,
                                             [(a, a) for a in xyzw], [(a, a) for a in wxyz])),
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
    if original is not None:
        print('| function (one call, numpy input) | ours (us) | tf_transformations (us) | '
              'ours / tf_transformations |')
        print('| --- | ---: | ---: | ---: |')
        for name, ours, theirs in rotation_rows(original, rng):
            ratio = ours / theirs
            print(f'| `{name}` | {ours * 1e6:.2f} | {theirs * 1e6:.2f} | {ratio:.2f} |')
            if ratio > TARGET:
                failed.append(name)
        print()
    rows, skipped = affine_rows(original, rng)
    print('| function (one call, numpy input) | ours (us) | theirs (us) | ours / theirs | '
          'theirs |')
    print('| --- | ---: | ---: | ---: | --- |')
    for name, ours, theirs, against in rows:
        ratio = ours / theirs
        print(f'| `{name}` | {ours * 1e6:.2f} | {theirs * 1e6:.2f} | {ratio:.2f} | {against} |')
        if ratio > TARGET and name != SAME_CALL:
            failed.append(name)
    if skipped:
        print()
        print("skipped (tf_transformations' own code; give --original to time them): "
              + ', '.join(skipped))
    print()
    print('target (ours / theirs <= 1 for ' + ', '.join(TARGET_ROWS)
          + ' and every function of the tables against tf_transformations but '
          'random_vector): '
          + ('met' if not failed else 'NOT met for ' + ', '.join(failed)))
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
