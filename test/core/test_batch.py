"""
Hold the numpy batch path to the scalar path, row by row, and both to scipy.

The batch functions must give the scalar results to about 1e-15 (they follow the same
formulas; the only differences are math.hypot against a sqrt of a sum of squares and, for
projected matrices, SVD against Newton iteration), the same gimbal-lock decisions, the same
reports, errors and reason codes. scipy is a test-only reference here.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import axis_angle as sa
from rot_convert.core import batch
from rot_convert.core import convert as sc
from rot_convert.core import euler as se
from rot_convert.core import matrix as sm
from rot_convert.core import quaternion as sq
from rot_convert.core.errors import RotationError
from rot_convert.core.report import GIMBAL_LOCK_EPS
from rot_convert.core.report import Level
from rot_convert.core.report import Thresholds
from rot_convert.core.report import warn_rules
from scipy.spatial.transform import Rotation

TOL = 2e-15
#: Margins this close to GIMBAL_LOCK_EPS may be decided either way by a 1 ulp difference.
LOCK_BAND = 4.5e-16
SEQUENCES = se.SEQUENCES


def unit_quaternions(rng, n):
    """Return n random unit quaternions (w, x, y, z), uniform on the sphere."""
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def near_lock_angles(rng, sequence, n):
    """Return Euler angles whose middle angle is at or within 1e-4 rad of gimbal lock."""
    proper = se.parse_sequence(sequence).proper
    angles = rng.uniform(-math.pi, math.pi, (n, 3))
    offset = rng.choice(
        [0.0, 1e-17, 2e-16, 4e-16, 8e-16, 2e-15, 1e-12, 1e-8, 1e-4], n)
    side = rng.choice([True, False], n)
    if proper:
        angles[:, 1] = np.where(side, offset, math.pi - offset)
    else:
        angles[:, 1] = np.where(side, 1.0, -1.0) * (math.pi / 2 - offset)
    return angles


def special_quaternions():
    """Return quaternions on and next to the singular cases of every conversion."""
    s = math.sqrt(0.5)
    rows = [
        (1.0, 0.0, 0.0, 0.0), (-1.0, 0.0, 0.0, 0.0), (0.0, 1.0, 0.0, 0.0),
        (0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.0, s, s, 0.0), (0.0, s, -s, 0.0),
        (s, s, 0.0, 0.0), (s, 0.0, s, 0.0), (s, 0.0, -s, 0.0), (0.5, 0.5, 0.5, 0.5),
        (0.5, -0.5, 0.5, -0.5), (math.cos(5e-10), math.sin(5e-10), 0.0, 0.0),
        (math.sin(5e-10), 0.0, math.cos(5e-10), 0.0), (1.0, 1e-200, 0.0, 0.0),
        (-0.0, 0.0, -0.0, 1.0), (0.0, -0.0, 0.0, -1.0),
    ]
    return np.array(rows)


def rows_of(array):
    """Return the rows of an array as nested Python lists of floats."""
    return [row.tolist() for row in array]


def wrapped(a, b):
    """Return |a - b| for angles, modulo 2 pi (pi and -pi + tiny are neighbours)."""
    d = np.asarray(a) - np.asarray(b)
    return np.abs(d - 2 * math.pi * np.round(d / (2 * math.pi)))


# --------------------------------------------------------------------------- scalar agreement

@pytest.mark.parametrize('path', ['quaternion', 'matrix'])
@pytest.mark.parametrize('sequence', SEQUENCES)
def test_euler_matches_scalar_in_every_sequence(sequence, path):
    rng = np.random.default_rng(sum(map(ord, sequence)))
    q = np.vstack([
        unit_quaternions(rng, 400), special_quaternions(),
        batch._quaternion_from_euler(near_lock_angles(rng, sequence, 400), sequence)])
    values = q if path == 'quaternion' else batch._matrix_from_quaternion(q)
    scalar = getattr(se, f'euler_from_{path}_with_margin')
    function = getattr(batch, f'_euler_from_{path}_with_margin')
    angles, margin, locked = function(values, sequence)
    expected = [scalar(row, sequence) for row in rows_of(values)]
    s_angles = np.array([e[0] for e in expected])
    s_margin = np.array([e[1] for e in expected])
    s_locked = np.array([e[2] for e in expected])
    assert wrapped(angles, s_angles).max() <= TOL, path
    assert np.abs(margin - s_margin).max() <= TOL, path
    decided = np.abs(s_margin - GIMBAL_LOCK_EPS) > LOCK_BAND
    assert np.array_equal(locked[decided], s_locked[decided]), path
    assert locked.sum() > 50, 'the inputs must exercise the lock rule'
    # Lock rule: third angle exactly 0 at lock; ranges as documented.
    assert np.all(angles[locked, 2] == 0.0)
    assert np.all((angles[:, [0, 2]] > -math.pi) & (angles[:, [0, 2]] <= math.pi))


@pytest.mark.parametrize('sequence', ['xyz', 'ZYX', 'zxz', 'YXY'])
def test_quaternion_from_euler_matches_scalar(sequence):
    rng = np.random.default_rng(7)
    angles = np.vstack([rng.uniform(-7, 7, (300, 3)), near_lock_angles(rng, sequence, 100)])
    got = batch._quaternion_from_euler(angles, sequence)
    expected = np.array([se.quaternion_from_euler(row, sequence) for row in rows_of(angles)])
    assert np.abs(got - expected).max() <= TOL


def test_quaternion_and_matrix_maps_match_scalar():
    rng = np.random.default_rng(11)
    q = np.vstack([unit_quaternions(rng, 2000), special_quaternions()])
    rows = rows_of(q)
    r = batch._matrix_from_quaternion(q)
    assert np.abs(r - np.array([sq.matrix_from_quaternion(row) for row in rows])).max() <= TOL
    back = batch._quaternion_from_matrix(r)
    expected = np.array([sq.quaternion_from_matrix(m) for m in rows_of(r)])
    assert np.abs(back - expected).max() <= TOL
    assert np.all(back[:, 0] >= 0.0)
    axis, angle = batch._axis_angle_from_quaternion(q)
    s_axis_angle = [sa.axis_angle_from_quaternion(row) for row in rows]
    assert np.abs(axis - np.array([a for a, _ in s_axis_angle])).max() <= TOL
    assert np.abs(angle - np.array([t for _, t in s_axis_angle])).max() <= TOL
    rv = batch._rotation_vector_from_quaternion(q)
    expected = np.array([sa.rotation_vector_from_quaternion(row) for row in rows])
    assert np.abs(rv - expected).max() <= 4e-15
    rv_m = batch._rotation_vector_from_matrix(r)
    expected = np.array([sa.rotation_vector_from_matrix(m) for m in rows_of(r)])
    assert np.abs(rv_m - expected).max() <= 4e-15


def test_rotation_vector_maps_match_scalar():
    rng = np.random.default_rng(13)
    scale = rng.choice([0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.9e-3, 1.0, 3.0, 10.0, 1e3], 3000)
    rv = rng.normal(size=(3000, 3)) * scale[:, None]
    rows = rows_of(rv)
    # One ulp of a long rotation vector's norm moves its angle by that much: scale the bound.
    bound = 2e-15 * np.maximum(1.0, np.linalg.norm(rv, axis=1))
    q = batch._quaternion_from_rotation_vector(rv)
    expected = np.array([sa.quaternion_from_rotation_vector(row) for row in rows])
    assert np.all(np.abs(q - expected).max(axis=1) <= bound)
    r = batch._matrix_from_rotation_vector(rv)
    expected = np.array([sa.matrix_from_rotation_vector(row) for row in rows])
    assert np.all(np.abs(r - expected).max(axis=(1, 2)) <= 2 * bound)
    huge = np.array([(1.0, 0.0, 0.0), (1.5e308, 1.5e308, 1.5e308)])
    for function in (batch._quaternion_from_rotation_vector, batch._matrix_from_rotation_vector):
        with pytest.raises(RotationError, match='^row 1: ') as info:
            function(huge)
        assert info.value.reason == 'non_finite'
    # Tiny rotations keep full relative precision in both directions.
    tiny = rng.normal(size=(100, 3)) * 1e-9
    back = batch._rotation_vector_from_quaternion(batch._quaternion_from_rotation_vector(tiny))
    assert np.abs(back - tiny).max() <= 1e-24


def test_matrix_checks_match_scalar():
    rng = np.random.default_rng(17)
    n = 600
    r = batch._matrix_from_quaternion(unit_quaternions(rng, n))
    noise = rng.choice([0.0, 1e-12, 1e-7, 1e-5, 1e-3, 0.05, 1.0], n)
    r = r + rng.normal(size=(n, 3, 3)) * noise[:, None, None]
    r[1] = -r[1]
    r[2] = 0.0
    r[3, 1, 2] = np.nan
    r[4, 0, 0] = np.inf
    rotations, error, det, valid, reasons = batch._check_matrices(r, on_error='mask')
    for index, m in enumerate(rows_of(r)):
        try:
            s_rotation, s_error, s_det = sm.check_matrix(m)
        except RotationError as exc:
            assert not valid[index]
            assert reasons[index] == exc.reason
            assert np.isnan(rotations[index]).all() and np.isnan(error[index])
            continue
        assert valid[index] and reasons[index] is None
        assert abs(error[index] - s_error) <= 1e-15 * max(1.0, s_error)
        assert abs(det[index] - s_det) <= 1e-15
        assert np.abs(rotations[index] - np.array(s_rotation)).max() <= 1e-14
    assert set(reasons[~valid]) == {'determinant', 'orthonormality', 'non_finite'}
    assert np.abs(batch._determinant(r[valid]) - det[valid]).max() == 0.0


def test_nearest_rotation_matches_scalar_newton():
    rng = np.random.default_rng(19)
    r = batch._matrix_from_quaternion(unit_quaternions(rng, 300))
    r = r + rng.normal(size=r.shape) * 0.05
    got = batch._nearest_rotation(r)
    expected = np.array([sm.nearest_rotation(m) for m in rows_of(r)])
    assert np.abs(got - expected).max() <= 1e-14
    assert np.abs(batch._orthonormality_error(got)).max() <= 4e-15
    with pytest.raises(RotationError, match=r'row 1: .*det') as info:
        batch._nearest_rotation(np.stack([np.eye(3), -np.eye(3)]))
    assert info.value.reason == 'determinant'


def previous_quaternions(rng, q):
    """Return an (N, 4) previous output for ``q``: random rows, ties (dot 0) and NaN rows."""
    previous = unit_quaternions(rng, len(q))
    # Rows orthogonal to q (a dot of exactly 0 keeps the row), and rejected previous rows.
    previous[::7] = np.column_stack((-q[::7, 1], q[::7, 0], -q[::7, 3], q[::7, 2]))
    previous[3::11] = np.nan
    return previous


@pytest.mark.parametrize('policy', ['keep', 'positive_w', 'continuous'])
def test_sign_policies_match_scalar(policy):
    rng = np.random.default_rng(23)
    q = np.vstack([unit_quaternions(rng, 500), special_quaternions()])
    q[100:200] = np.cumsum(rng.normal(size=(100, 4)) * 0.05, axis=0) + (1.0, 0.0, 0.0, 0.0)
    q[100:200] *= rng.choice([-1.0, 1.0], (100, 1))
    q[300:306] = [(1, 0, 0, 0), (0, 1, 0, 0), (0, -1, 0, 0), (0, 0, 1, 0), (-1, 0, 0, 0),
                  (0, 0, 0, 1)]
    previous = previous_quaternions(rng, q)
    got = batch.apply_sign_policy(q, policy, previous)
    for index, row in enumerate(rows_of(q)):
        expected = sq.apply_sign_policy(row, policy, previous[index].tolist())
        assert got[index].tolist() == list(expected), index
    if policy == 'continuous':
        assert (got[:, 0] != q[:, 0]).any(), 'some rows must flip'
    # No previous, or one of another N: every row kept as the scalar policy without one.
    for other in (None, previous[:-1], previous[0]):
        got = batch.apply_sign_policy(q, policy, other)
        for index, row in enumerate(rows_of(q)):
            assert got[index].tolist() == list(sq.apply_sign_policy(row, policy)), index
    with pytest.raises(RotationError, match='sign policy') as info:
        batch.apply_sign_policy(q, 'flip')
    assert info.value.reason == 'option'


quaternion_rows = st.lists(st.tuples(*[st.floats(-1.0, 1.0)] * 4), min_size=1, max_size=12)


@settings(max_examples=200, deadline=None)
@given(quaternion_rows.flatmap(lambda rows: st.tuples(
    st.just(rows), st.lists(st.one_of(st.tuples(*[st.floats(-1.0, 1.0)] * 4),
                                      st.just((math.nan,) * 4),
                                      st.sampled_from(rows).map(
                                          lambda r: (-r[1], r[0], -r[3], r[2]))),
                            min_size=len(rows), max_size=len(rows)))))
def test_hypothesis_continuous_is_elementwise(case):
    """Batch continuous row i is the scalar continuous policy of q[i] against previous[i]."""
    rows, previous_rows = case
    q = np.array(rows)
    previous = np.array(previous_rows)
    got = batch.apply_sign_policy(q, 'continuous', previous)
    converted = batch.convert_quaternions(
        q, sign='continuous', previous=previous, on_error='mask')
    for index, row in enumerate(rows):
        expected = sq.apply_sign_policy(row, 'continuous', previous_rows[index])
        assert got[index].tolist() == list(expected), index
        if converted.valid[index]:
            unit, _ = sq.check_quaternion(row)
            expected = sq.apply_sign_policy(unit, 'continuous', previous_rows[index])
            assert np.abs(converted.quaternion[index] - expected).max() <= TOL


# --------------------------------------------------------------------------- conversions

def assert_same_report(got, expected):
    """Assert two reports equal: every field, floats to ~1e-15 (hypot vs sqrt rounding)."""
    tol = 1e-13 if expected.projected else 2e-15
    for name in expected.__slots__:
        a, b = getattr(got, name), getattr(expected, name)
        if isinstance(b, float):
            assert abs(a - b) <= tol, (name, a, b)
        else:
            assert a == b, (name, a, b)


def check_against_scalar(values, kind, **options):
    """Convert ``values`` both ways and compare every row, output, report and error."""
    function = {'quaternion': batch.convert_quaternions, 'matrix': batch.convert_matrices,
                'rotation_vector': batch.convert_rotation_vectors,
                'euler': batch.convert_eulers}[kind]
    scalar = {'quaternion': sc.convert_quaternion, 'matrix': sc.convert_matrix,
              'rotation_vector': sc.convert_rotation_vector, 'euler': sc.convert_euler}[kind]
    result = function(values, on_error='mask', **options)
    previous = options.pop('previous', None)
    if previous is not None and np.shape(previous) != np.shape(result.quaternion):
        previous = None   # the batch keeps every row, as the scalar path without previous
    assert len(result) == len(values)
    first_bad = None
    for index, row in enumerate(rows_of(np.asarray(values, dtype=float))):
        try:
            expected = scalar(
                row, previous=None if previous is None else previous[index].tolist(),
                **options)
        except RotationError as exc:
            first_bad = index if first_bad is None else first_bad
            assert not result.valid[index]
            assert result.reasons[index] == exc.reason
            assert result.errors[index] == str(exc)
            assert result.level[index] == Level.ERROR
            assert not result.at_gimbal_lock[index]
            for name in ('quaternion', 'euler', 'axis', 'angle', 'rotation_vector',
                         'gimbal_margin', 'norm_error', 'orthonormality_error', 'determinant'):
                assert np.isnan(getattr(result, name)[index]).all(), name
            with pytest.raises(RotationError):
                result.report(index)
            continue
        assert result.valid[index] and result.reasons[index] is None
        assert result.errors[index] is None
        # A projected matrix is projected by SVD here and by Newton iteration in the scalar
        # path: the rotations agree to ~1e-15, and the Euler split near lock amplifies that
        # by 1 / margin (the rebuilt rotation does not move).
        tol = 1e-14 if expected.report.projected else 4e-15
        euler_tol = tol / min(1.0, max(expected.report.gimbal_margin, 1e-300))
        angle_tol = tol / min(1.0, max(expected.angle, 1e-3))
        assert np.abs(result.quaternion[index] - expected.quaternion).max() <= tol
        assert wrapped(result.euler[index], expected.euler).max() <= euler_tol
        rebuilt = batch._quaternion_from_euler(
            np.array([result.euler[index], expected.euler]), result.sequence)
        assert min(np.abs(rebuilt[0] - rebuilt[1]).max(),
                   np.abs(rebuilt[0] + rebuilt[1]).max()) <= 4 * tol
        assert np.abs(result.axis[index] - expected.axis).max() <= angle_tol
        assert np.abs(result.rotation_vector[index] - expected.rotation_vector).max() <= tol
        assert result.sequence == expected.sequence
        report = result.report(index)
        assert_same_report(report, expected.report)
        assert result.level[index] == expected.report.level
        assert result.at_gimbal_lock[index] == expected.report.at_gimbal_lock
    if first_bad is not None:
        with pytest.raises(RotationError, match=f'^row {first_bad}: ') as info:
            function(values, on_error='raise', previous=None, **options)
        assert info.value.reason == result.reasons[first_bad]
    return result


def bad_quaternions():
    """Return quaternion rows that the scalar check rejects (one per reason)."""
    return np.array([
        (np.nan, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 0.0), (1e-13, 0.0, 0.0, 0.0),
        (1.2, 0.0, 0.0, 0.0), (0.0, np.inf, 0.0, 0.0), (1e200, 1e200, 0.0, 0.0),
        (1e-170, 0.0, 0.0, 1e-170)])


@pytest.mark.parametrize('sign', ['keep', 'positive_w', 'continuous'])
def test_convert_quaternions_matches_scalar(sign):
    rng = np.random.default_rng(29)
    q = np.vstack([
        unit_quaternions(rng, 300) * rng.choice([1.0, 1 + 1e-9, 1 + 1e-5, 0.95], (300, 1)),
        special_quaternions(), bad_quaternions(),
        batch._quaternion_from_euler(near_lock_angles(rng, 'ZYX', 100), 'ZYX')])
    q = q[rng.permutation(len(q))]
    result = check_against_scalar(q, 'quaternion', sequence='ZYX', sign=sign,
                                  previous=previous_quaternions(rng, q))
    assert result.at_gimbal_lock.sum() > 10
    assert set(result.reasons[~result.valid]) == {'non_finite', 'zero_norm', 'norm_error'}


def test_convert_matrices_matches_scalar():
    rng = np.random.default_rng(31)
    r = batch._matrix_from_quaternion(np.vstack([
        unit_quaternions(rng, 300), special_quaternions(),
        batch._quaternion_from_euler(near_lock_angles(rng, 'xzx', 100), 'xzx')]))
    noise = rng.choice([0.0, 0.0, 1e-9, 1e-5, 0.02, 1.0], len(r))
    r = r + rng.normal(size=r.shape) * noise[:, None, None]
    r[5] = -r[5]
    r[6, 2, 2] = np.nan
    result = check_against_scalar(r, 'matrix', sequence='xzx', sign='continuous')
    assert result.at_gimbal_lock.sum() > 10


def test_convert_eulers_and_rotation_vectors_match_scalar():
    rng = np.random.default_rng(37)
    e = np.vstack([rng.uniform(-4, 4, (300, 3)), near_lock_angles(rng, 'yzy', 100)])
    e[3, 1] = np.nan
    e[4, 0] = -np.inf
    check_against_scalar(e, 'euler', sequence='yzy', sign='positive_w')
    rv = rng.normal(size=(400, 3)) * rng.choice([0.0, 1e-9, 1e-4, 1.0, 3.14159, 20.0],
                                                (400, 1))
    rv[7, 2] = np.nan
    rv[8] = (1.5e308, -1.5e308, 1.5e308)
    rv[9] = (1e200, -1e200, 1e200)
    check_against_scalar(rv, 'rotation_vector', sequence='rpy', sign='continuous')


def test_thresholds_reach_levels_and_reports():
    rng = np.random.default_rng(41)
    q = unit_quaternions(rng, 200) * 1.00001
    thresholds = Thresholds(gimbal_warn_margin=0.3, axis_angle_warn_margin=0.5,
                            norm_tolerance=1e-4, max_norm_error=0.05)
    check_against_scalar(q, 'quaternion', thresholds=thresholds)


def test_warn_rules_are_the_same_on_floats_and_arrays():
    rng = np.random.default_rng(53)
    thresholds = Thresholds(gimbal_warn_margin=0.3, axis_angle_warn_margin=0.5,
                            norm_tolerance=1e-4, orthonormality_tolerance=1e-3)
    n = 400
    figures = (rng.uniform(0.0, 0.6, n), rng.random(n) < 0.1, rng.uniform(0.0, 1.0, n),
               rng.choice([0.0, 1e-5, 2e-4, np.nan], n), rng.choice([0.0, 5e-4, 2e-3], n))
    arrays = warn_rules(*figures, thresholds)
    for index in range(n):
        row = [f[index].item() for f in figures]
        assert [bool(a[index]) for a in arrays] == list(warn_rules(*row, thresholds)), row


float_or_special = st.one_of(
    st.floats(-1.0, 1.0), st.sampled_from([0.0, -0.0, 1.0, -1.0, 0.5, math.sqrt(0.5),
                                           1e-9, 1e-17, 1e-200, math.nan, math.inf]))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(float_or_special, float_or_special, float_or_special,
                          float_or_special), min_size=1, max_size=12),
       st.sampled_from(SEQUENCES), st.sampled_from(['keep', 'positive_w', 'continuous']))
def test_hypothesis_quaternions(rows, sequence, sign):
    check_against_scalar(np.array(rows, dtype=float), 'quaternion', sequence=sequence,
                         sign=sign)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3),
                          st.sampled_from([0.0, math.pi / 2, -math.pi / 2, math.pi]),
                          st.floats(-1e3, 1e3), st.floats(-1e-15, 1e-15)),
                min_size=1, max_size=10),
       st.sampled_from(SEQUENCES))
def test_hypothesis_euler_at_and_near_lock(rows, sequence):
    angles = np.array([(a, b + d, c) for a, b, c, d in rows])
    check_against_scalar(angles, 'euler', sequence=sequence)
    q = batch._quaternion_from_euler(angles, sequence)
    check_against_scalar(batch._matrix_from_quaternion(q), 'matrix', sequence=sequence)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-1.5, 1.5)] * 9), min_size=1, max_size=8))
def test_hypothesis_matrices(rows):
    check_against_scalar(np.array(rows).reshape(-1, 3, 3), 'matrix', sign='positive_w')


# --------------------------------------------------------------------------- errors, shapes

def test_check_quaternions_raise_and_mask():
    q = np.array([(1.0, 0.0, 0.0, 0.0), (2.0, 0.0, 0.0, 0.0), (np.nan, 0.0, 0.0, 0.0)])
    with pytest.raises(RotationError, match=r'^row 1: expected a unit quaternion') as info:
        batch._check_quaternions(q)
    assert info.value.reason == 'norm_error'
    unit, error, valid, reasons = batch._check_quaternions(q, on_error='mask')
    assert valid.tolist() == [True, False, False]
    assert reasons.tolist() == [None, 'norm_error', 'non_finite']
    assert np.isnan(unit[1:]).all() and np.isnan(error[1:]).all()
    unit, error = batch._check_quaternions(q[:1] * 1.01)
    assert unit.tolist() == [[1.0, 0.0, 0.0, 0.0]] and abs(error[0] - 0.01) < 1e-15


@pytest.mark.parametrize('call, match', [
    (lambda: batch.convert_quaternions(np.zeros((3, 3))), r'shape \(N, 4\).*\(3, 3\)'),
    (lambda: batch.convert_matrices(np.zeros((2, 9))), r'shape \(N, 3, 3\)'),
    (lambda: batch.convert_eulers([1.0, 2.0, 3.0]), r'shape \(N, 3\)'),
    (lambda: batch.convert_rotation_vectors([['a', 'b', 'c']]), 'not numbers'),
])
def test_bad_shapes_always_raise(call, match):
    with pytest.raises(RotationError, match=match) as info:
        call()
    assert info.value.reason == 'shape'


def test_bad_options_raise():
    q = np.array([(1.0, 0.0, 0.0, 0.0)])
    with pytest.raises(RotationError, match='Euler sequence') as info:
        batch.convert_quaternions(q, sequence='xxy')
    assert info.value.reason == 'sequence'
    with pytest.raises(RotationError, match='sign policy') as info:
        batch.convert_quaternions(q, sign='up')
    assert info.value.reason == 'option'
    with pytest.raises(RotationError, match='on_error') as info:
        batch.convert_quaternions(q, on_error='ignore')
    assert info.value.reason == 'option'


def test_empty_batches():
    result = batch.convert_quaternions(np.zeros((0, 4)), sign='continuous')
    assert len(result) == 0 and result.euler.shape == (0, 3)
    assert result.matrix.shape == (0, 3, 3)
    assert batch.convert_matrices(np.zeros((0, 3, 3))).quaternion.shape == (0, 4)


EMPTY_Q, EMPTY_R, EMPTY_V = np.empty((0, 4)), np.empty((0, 3, 3)), np.empty((0, 3))


@pytest.mark.parametrize('name, args, shapes', [
    ('_check_quaternions', (EMPTY_Q,), [(0, 4), (0,)]),
    ('_matrix_from_quaternion', (EMPTY_Q,), [(0, 3, 3)]),
    ('_quaternion_from_matrix', (EMPTY_R,), [(0, 4)]),
    ('apply_sign_policy', (EMPTY_Q, 'positive_w'), [(0, 4)]),
    ('apply_sign_policy', (EMPTY_Q, 'continuous', EMPTY_Q), [(0, 4)]),
    ('_axis_angle_from_quaternion', (EMPTY_Q,), [(0, 3), (0,)]),
    ('_rotation_vector_from_quaternion', (EMPTY_Q,), [(0, 3)]),
    ('_quaternion_from_rotation_vector', (EMPTY_V,), [(0, 4)]),
    ('_matrix_from_rotation_vector', (EMPTY_V,), [(0, 3, 3)]),
    ('_rotation_vector_from_matrix', (EMPTY_R,), [(0, 3)]),
    ('_axis_angle_from_matrix', (EMPTY_R,), [(0, 3), (0,)]),
    ('_check_matrices', (EMPTY_R,), [(0, 3, 3), (0,), (0,)]),
    ('_determinant', (EMPTY_R,), [(0,)]),
    ('_orthonormality_error', (EMPTY_R,), [(0,)]),
    ('_nearest_rotation', (EMPTY_R,), [(0, 3, 3)]),
    ('_quaternion_from_euler', (EMPTY_V, 'ZYX'), [(0, 4)]),
    ('_euler_from_quaternion_with_margin', (EMPTY_Q, 'xyx'), [(0, 3), (0,), (0,)]),
    ('_euler_from_matrix_with_margin', (EMPTY_R, 'XZX'), [(0, 3), (0,), (0,)]),
])
def test_every_batch_function_takes_n_0(name, args, shapes):
    out = getattr(batch, name)(*args)
    out = out if isinstance(out, tuple) else (out,)
    assert [o.shape for o in out] == shapes


@pytest.mark.parametrize('kind, empty', [
    ('quaternion', EMPTY_Q), ('euler', EMPTY_V), ('axis_angle', EMPTY_V), ('matrix', EMPTY_R)])
def test_every_converter_takes_n_0(kind, empty):
    result = batch.CONVERTERS[kind](empty, on_error='mask')
    assert len(result) == 0 and result.matrix.shape == (0, 3, 3)
    assert result.quaternion.shape == (0, 4) and result.level.shape == (0,)


def test_continuous_follows_the_previous_call_element_by_element():
    q = np.array([(1.0, 0.0, 0.0, 0.0), (np.nan, 0.0, 0.0, 0.0), (-1.0, 0.1, 0.0, 0.0)])
    # Within one call rows are not chained: without a previous call every row is kept.
    result = batch.convert_quaternions(q, sign='continuous', on_error='mask')
    assert result.quaternion[2, 0] < 0.0 and not result.valid[1]
    # The next call follows this one row by row; the rejected (NaN) row keeps its element.
    following = batch.convert_quaternions(
        -q, sign='continuous', previous=result.quaternion, on_error='mask')
    assert np.array_equal(following.quaternion[[0, 2]], result.quaternion[[0, 2]])
    assert not following.valid[1]
    identity = np.tile((1.0, 0.0, 0.0, 0.0), (3, 1))
    result = batch.convert_quaternions(q, sign='continuous', previous=identity,
                                       on_error='mask')
    assert result.quaternion[2, 0] > 0.0 and not result.valid[1]
    # A previous call of another N keeps every row.
    result = batch.convert_quaternions(q, sign='continuous', previous=identity[:2],
                                       on_error='mask')
    assert result.quaternion[2, 0] < 0.0


# --------------------------------------------------------------------------- scipy

@pytest.mark.parametrize('sequence', SEQUENCES)
def test_agrees_with_scipy(sequence):
    rng = np.random.default_rng(43)
    q = unit_quaternions(rng, 2000)
    rotation = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    angles = batch._euler_from_quaternion(q, sequence)
    middle = angles[:, 1] if se.parse_sequence(sequence).proper else angles[:, 1] + math.pi / 2
    away = np.minimum(middle, math.pi - middle) > 1e-6  # scipy zeroes the third within 1e-7
    assert wrapped(angles[away], rotation[away].as_euler(sequence)).max() <= 1e-13
    rebuilt = Rotation.from_euler(sequence, angles).as_matrix()
    assert np.abs(rebuilt - rotation.as_matrix()).max() <= 1e-14
    assert np.abs(batch._quaternion_from_euler(angles, sequence)
                  - Rotation.from_euler(sequence, angles).as_quat()[:, [3, 0, 1, 2]]
                  * np.sign(batch._quaternion_from_euler(angles, sequence)[:, :1])
                  * np.sign(Rotation.from_euler(sequence, angles).as_quat()[:, 3:])
                  ).max() <= 1e-14


def test_agrees_with_scipy_on_other_maps():
    rng = np.random.default_rng(47)
    q = unit_quaternions(rng, 5000)
    rotation = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    r = rotation.as_matrix()
    assert np.abs(batch._matrix_from_quaternion(q) - r).max() <= 1e-14
    positive = batch.apply_sign_policy(q, 'positive_w')
    assert np.abs(batch._quaternion_from_matrix(r) - positive).max() <= 1e-14
    rv = rotation.as_rotvec()
    assert np.abs(batch._rotation_vector_from_quaternion(q) - rv).max() <= 1e-14
    assert np.abs(batch._rotation_vector_from_matrix(r) - rv).max() <= 1e-14
    assert np.abs(batch._matrix_from_rotation_vector(rv) - r).max() <= 1e-14
    assert np.abs(batch.apply_sign_policy(batch._quaternion_from_rotation_vector(rv),
                                          'positive_w') - positive).max() <= 1e-14
    noisy = r + rng.normal(size=r.shape) * 1e-3
    assert np.abs(batch._nearest_rotation(noisy) - Rotation.from_matrix(noisy).as_matrix()
                  ).max() <= 1e-14


def test_converters_are_keyed_as_the_scalar_ones():
    assert list(batch.CONVERTERS) == list(sc.CONVERTERS)
    assert batch.CONVERTERS['axis_angle'] is batch.convert_rotation_vectors
