"""Tests of rot_convert.core.matrix: validation, projection to SO(3), hat / vee, 3x3 algebra."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import mpmath
import numpy as np
import pytest
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import (
    check_matrix, determinant, hat, matrix_multiply, matrix_transpose, nearest_rotation,
    orthonormality_error, vee)
from scipy.spatial.transform import Rotation

SETTINGS = settings(max_examples=150, derandomize=True, deadline=None)

components = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vectors = st.tuples(components, components, components)
matrices = st.lists(st.floats(-2.0, 2.0), min_size=9, max_size=9).map(
    lambda v: (tuple(v[0:3]), tuple(v[3:6]), tuple(v[6:9])))
seeds = st.integers(0, 2 ** 32 - 1)


def svd_polar(M):
    """Return U V^T of the SVD of M (the reference nearest orthogonal matrix)."""
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=float))
    return U @ Vt


def random_rotation(seed):
    """Return a random rotation matrix as a numpy array."""
    return Rotation.random(random_state=seed).as_matrix()


# -- hat / vee (lecture §2.3.1, §2.3.2 and the cross-product appendix) -------------------------

def test_hat_basis_is_lecture_so3_basis():
    e1 = ((0, 0, 0), (0, 0, -1), (0, 1, 0))
    e2 = ((0, 0, 1), (0, 0, 0), (-1, 0, 0))
    e3 = ((0, -1, 0), (1, 0, 0), (0, 0, 0))
    assert hat((1.0, 0.0, 0.0)) == e1
    assert hat((0.0, 1.0, 0.0)) == e2
    assert hat((0.0, 0.0, 1.0)) == e3


@SETTINGS
@given(vectors, vectors)
def test_hat_is_cross_product(a, b):
    A = np.array(hat(a))
    np.testing.assert_allclose(A @ np.array(b), np.cross(a, b), rtol=0, atol=1e-13)
    np.testing.assert_array_equal(A.T, -A)
    assert vee(hat(a)) == a
    # Relations (1) and (2) of §2.3.2: hat(a)^2 = a a^T - |a|^2 I, hat(a)^3 = -|a|^2 hat(a).
    a_ = np.array(a)
    n2 = a_ @ a_
    np.testing.assert_allclose(A @ A, np.outer(a_, a_) - n2 * np.eye(3), rtol=0,
                               atol=1e-13 * max(1.0, n2))
    np.testing.assert_allclose(A @ A @ A, -n2 * A, rtol=0, atol=1e-12 * max(1.0, n2) ** 1.5)


def test_vee_takes_the_skew_part():
    S = np.array(hat((1.0, -2.0, 3.0))) + np.array([[1, 2, 3], [2, 5, 6], [3, 6, 9]])
    assert vee(S.tolist()) == (1.0, -2.0, 3.0)


@SETTINGS
@given(seeds, vectors)
def test_appendix_result_1(seed, w):
    """R hat(w) R^T = hat(R w)."""
    R = random_rotation(seed)
    np.testing.assert_allclose(R @ np.array(hat(w)) @ R.T, hat(tuple(R @ np.array(w))),
                               rtol=0, atol=1e-13)


# -- algebra ----------------------------------------------------------------------------------

@SETTINGS
@given(matrices, matrices)
def test_multiply_transpose_determinant(A, B):
    np.testing.assert_allclose(matrix_multiply(A, B), np.array(A) @ np.array(B), rtol=0,
                               atol=1e-14)
    assert matrix_transpose(A) == tuple(zip(*A))
    assert determinant(A) == pytest.approx(np.linalg.det(np.array(A)), abs=1e-13)


@SETTINGS
@given(matrices)
def test_orthonormality_error_is_frobenius(A):
    M = np.array(A)
    expected = np.linalg.norm(M.T @ M - np.eye(3))
    assert orthonormality_error(A) == pytest.approx(expected, rel=1e-12, abs=1e-14)
    assert orthonormality_error(A) == pytest.approx(np.linalg.norm(M @ M.T - np.eye(3)),
                                                    rel=1e-12, abs=1e-14)


def test_rotation_properties():
    """§2.2.1: R^T R = I, det R = +1, trace = 1 + 2 cos(theta)."""
    for r in Rotation.random(50, random_state=7):
        R = r.as_matrix().tolist()
        assert orthonormality_error(R) < 3e-15
        assert determinant(R) == pytest.approx(1.0, abs=2e-15)
        theta = r.magnitude()
        assert R[0][0] + R[1][1] + R[2][2] == pytest.approx(1 + 2 * math.cos(theta), abs=1e-15)
        np.testing.assert_allclose(matrix_multiply(R, matrix_transpose(R)), np.eye(3), rtol=0,
                                   atol=2e-15)


# -- check_matrix -----------------------------------------------------------------------------

def test_check_matrix_accepts_rotations_unchanged():
    for r in Rotation.random(50, random_state=11):
        R = r.as_matrix()
        for value in (R, R.tolist(), tuple(map(tuple, R.tolist()))):
            M, err, det = check_matrix(value)
            assert type(M) is tuple and all(type(row) is tuple for row in M)
            assert all(type(x) is float for row in M for x in row)
            assert np.array_equal(np.array(M), R)
            assert err < 3e-15 and det == pytest.approx(1.0, abs=2e-15)


def test_check_matrix_accepts_integers_and_float32():
    M, err, det = check_matrix([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    assert M == ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    assert (err, det) == (0.0, 1.0)
    single = random_rotation(4).astype(np.float32)
    M, err, det = check_matrix(single)
    assert all(type(x) is float for row in M for x in row)
    assert np.array_equal(np.array(M), single.astype(float))
    assert 1e-9 < err < 1e-6                  # float32 rounding, within the tolerance


@SETTINGS
@given(seeds, st.floats(-7.0, -1.3))
def test_check_matrix_projects_to_the_frobenius_nearest_rotation(seed, log_noise):
    rng = np.random.default_rng(seed)
    noisy = random_rotation(seed) + rng.normal(scale=10.0 ** log_noise, size=(3, 3))
    in_err = np.linalg.norm(noisy.T @ noisy - np.eye(3))
    if not 1e-6 < in_err <= 0.1:
        return
    M, err, det = check_matrix(noisy)
    assert err == pytest.approx(in_err, rel=1e-9)           # error and det of the INPUT
    assert det == pytest.approx(np.linalg.det(noisy), rel=1e-12)
    Mn = np.array(M)
    assert orthonormality_error(M) <= 1e-15
    assert determinant(M) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(Mn, svd_polar(noisy), rtol=0, atol=1e-14)


def test_check_matrix_tolerances_are_parameters():
    noisy = (random_rotation(5) * 1.01).tolist()           # error ~ 0.035
    M, err, _ = check_matrix(noisy, orthonormality_tolerance=0.05)
    assert M == tuple(map(tuple, noisy)) and err == pytest.approx(0.0348, abs=1e-3)
    with pytest.raises(RotationError, match=r'<= 0\.01, got .* with error 0\.0348') as info:
        check_matrix(noisy, max_orthonormality_error=0.01)
    assert info.value.reason == 'orthonormality'
    M, _, _ = check_matrix((np.eye(3) * 3.0).tolist(), max_orthonormality_error=100.0)
    np.testing.assert_allclose(M, np.eye(3), rtol=0, atol=1e-16)


FORM = r'expected a 3x3 rotation matrix \(3 rows of 3 finite numbers\)'
NAN, INF = math.nan, math.inf
BAD_MATRICES = [
    (None, 'shape', FORM + r', got None'),
    (1.0, 'shape', r'got float 1\.0'),
    ('abc', 'shape', r"got str 'abc'"),
    ([[1, 0, 0], [0, 1, 0]], 'shape', r'got 2 rows \(\(1, 0, 0\), \(0, 1, 0\)\)'),
    ([[1, 0, 0]] * 4, 'shape', r'got 4 rows'),
    ([1, 0, 0, 0, 1, 0, 0, 0, 1], 'shape', r'a flat sequence of 9 numbers .*3 rows of 3'),
    (np.eye(4), 'shape', r'got 4 rows'),
    (np.eye(3).ravel(), 'shape', r'flat sequence of 9'),
    ([[1, 0, 0], [0, 1], [0, 0, 1]], 'shape', r'row 1 has 2 values'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, 1, 0]], 'shape', r'row 2 has 4 values'),
    ([[1, 0, 0], 'abc', [0, 0, 1]], 'shape', r"row 1 is str 'abc', not a sequence of 3"),
    ([[1, 0, 0], 5.0, [0, 0, 1]], 'shape', r'row 1 is float 5\.0'),
    ([[1, 0, 0], None, [0, 0, 1]], 'shape', r'row 1 is None'),
    ([[1, 0, 0], [0, True, 0], [0, 0, 1]], 'shape', r'element True is bool, not a real number'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, '1']], 'shape', r"element '1' is str"),
    ([[1, 0, 0], [0, 1, 0], [0, 0, 1j]], 'shape', r'is complex'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, None]], 'shape', r'element None is None'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, NAN]], 'non_finite', FORM + r', got .*nan'),
    ([[INF, 0, 0], [0, 1, 0], [0, 0, 1]], 'non_finite', r'inf'),
    ([[1, 0, 0], [0, -INF, 0], [0, 0, 1]], 'non_finite', r'-inf'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, -1]], 'determinant', r'det = \+1, got .* with det -1'),
    ((-np.eye(3)).tolist(), 'determinant', r'with det -1 \(a reflection or a singular'),
    (np.zeros((3, 3)), 'determinant', r'with det 0'),
    ([[1, 0, 0], [0, 1, 0], [0, 0, 0]], 'determinant', r'with det 0'),
    ([[0, 1, 0], [1, 0, 0], [0, 0, 1]], 'determinant', r'with det -1'),
    ((np.eye(3) * 2).tolist(), 'orthonormality', r'<= 0\.1, got .* with error 5\.2'),
    ([[1, 0.2, 0], [0, 1, 0], [0, 0, 1]], 'orthonormality', r'with error 0\.2'),
    ([[1e200, 0, 0], [0, 1e200, 0], [0, 0, 1e200]], 'orthonormality', r'with error inf'),
]


@pytest.mark.parametrize('value, reason, match', BAD_MATRICES)
def test_check_matrix_rejects(value, reason, match):
    with pytest.raises(RotationError, match=match) as info:
        check_matrix(value)
    assert info.value.reason == reason


def test_check_matrix_determinant_before_orthonormality():
    """A noisy reflection is a 'determinant' error, not an orthonormality one."""
    R = random_rotation(9)
    R[:, 2] *= -1.0
    with pytest.raises(RotationError) as info:
        check_matrix((R * 1.5).tolist())
    assert info.value.reason == 'determinant'


# -- nearest_rotation ---------------------------------------------------------------------------

@SETTINGS
@given(matrices)
def test_nearest_rotation_is_svd_polar_factor(A):
    M = np.array(A)
    s = np.linalg.svd(M, compute_uv=False)
    if np.linalg.det(M) <= 0.0 or s[-1] < 1e-3 * s[0]:
        return                                  # keep the reference (the SVD) well conditioned
    R = nearest_rotation(A)
    assert orthonormality_error(R) <= 1e-15
    assert determinant(R) == pytest.approx(1.0, abs=1e-15)
    cond = s[0] / s[-1]
    np.testing.assert_allclose(R, svd_polar(M), rtol=0, atol=1e-15 * max(10.0, cond))


def test_nearest_rotation_is_nearest():
    """No other rotation nearby is closer in the Frobenius norm."""
    rng = np.random.default_rng(21)
    for seed in range(20):
        noisy = random_rotation(seed) + rng.normal(scale=0.05, size=(3, 3))
        R = np.array(nearest_rotation(noisy.tolist()))
        best = np.linalg.norm(noisy - R)
        for _ in range(50):
            other = Rotation.from_rotvec(rng.normal(scale=1e-3, size=3)).as_matrix() @ R
            assert np.linalg.norm(noisy - other) >= best


def test_nearest_rotation_against_mpmath():
    """The Newton polar factor is exact to rounding (numpy's SVD is only good to ~5e-15)."""
    rng = np.random.default_rng(19)
    for seed in range(12):
        noisy = random_rotation(seed) + rng.normal(scale=0.05, size=(3, 3))
        with mpmath.workdps(40):
            X = mpmath.matrix(noisy.tolist())
            for _ in range(12):
                X = (X + (X ** -1).T) / 2
            exact = np.array(X.tolist(), dtype=float)
        np.testing.assert_allclose(nearest_rotation(noisy.tolist()), exact, rtol=0, atol=3e-16)


def test_nearest_rotation_keeps_a_rotation():
    for r in Rotation.random(20, random_state=3):
        R = r.as_matrix()
        np.testing.assert_allclose(nearest_rotation(R), R, rtol=0, atol=1e-15)


def test_nearest_rotation_scaled_and_ill_conditioned():
    R = random_rotation(17)
    np.testing.assert_allclose(nearest_rotation((1e6 * R).tolist()), R, rtol=0, atol=1e-15)
    np.testing.assert_allclose(nearest_rotation((1e-6 * R).tolist()), R, rtol=0, atol=1e-15)
    M = R @ np.diag([1e-4, 1.0, 1e3]) @ random_rotation(18)
    P = nearest_rotation(M.tolist())
    assert orthonormality_error(P) <= 1e-15
    np.testing.assert_allclose(P, svd_polar(M), rtol=0, atol=1e-11)


@pytest.mark.parametrize('value', [np.zeros((3, 3)), -np.eye(3), np.diag([1.0, 1.0, 0.0])])
def test_nearest_rotation_rejects_non_positive_determinant(value):
    with pytest.raises(RotationError, match='det > 0') as info:
        nearest_rotation(value.tolist())
    assert info.value.reason == 'determinant'
