"""Tests of rot_convert.core.axis_angle: axis-angle and rotation vectors, precise at 0 and pi."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import mpmath
import numpy as np
import pytest
from rot_convert.core.axis_angle import (
    axis_angle_from_matrix, axis_angle_from_quaternion, check_rotation_vector,
    matrix_from_axis_angle, matrix_from_rotation_vector, quaternion_from_axis_angle,
    quaternion_from_rotation_vector, rotation_vector_from_matrix,
    rotation_vector_from_quaternion)
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import matrix_from_quaternion, Quaternion
from scipy.spatial.transform import Rotation

SETTINGS = settings(max_examples=150, derandomize=True, deadline=None)

unit = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
axes = st.tuples(unit, unit, unit).filter(lambda a: math.hypot(*a) > 0.1).map(
    lambda a: tuple(c / math.hypot(*a) for c in a))
angles = st.floats(0.0, math.pi)
rotation_vectors = st.builds(lambda a, t: tuple(c * t for c in a), axes, st.floats(0.0, 3.14))
unit_quaternions = st.tuples(unit, unit, unit, unit).filter(
    lambda q: math.hypot(*q) > 0.1).map(lambda q: tuple(c / math.hypot(*q) for c in q))

AXES = [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (0.36, 0.48, -0.8),
        (-0.2672612419124244, 0.5345224838248488, 0.8017837257372732)]


# -- mpmath references ---------------------------------------------------------------------------

@pytest.fixture(autouse=True)
def mp_precision():
    """Run every test of this module with 60 significant digits in mpmath."""
    with mpmath.workdps(60):
        yield


def mp_quaternion(axis, theta):
    """Return the float quaternion (cos(theta/2), axis sin(theta/2)) rounded from mpmath."""
    a = [mpmath.mpf(c) for c in axis]
    n = mpmath.sqrt(sum(c * c for c in a))
    h = mpmath.mpf(theta) / 2
    s = mpmath.sin(h)
    return (float(mpmath.cos(h)),) + tuple(float(c / n * s) for c in a)


def mp_angle_and_rotvec(q):
    """Return the exact angle and rotation vector of the float quaternion q."""
    w, *v = [mpmath.mpf(c) for c in q]
    if w < 0:
        w, v = -w, [-c for c in v]
    n = mpmath.sqrt(sum(c * c for c in v))
    angle = 2 * mpmath.atan2(n, w)
    return angle, [c / n * angle for c in v]


def mp_rodrigues(rv):
    """Return the exact Rodrigues matrix (eq. 2.4) of the float rotation vector rv."""
    r = [mpmath.mpf(c) for c in rv]
    t = mpmath.sqrt(sum(c * c for c in r))
    K = mpmath.matrix([[0, -r[2], r[1]], [r[2], 0, -r[0]], [-r[1], r[0], 0]])
    return mpmath.eye(3) + K * (mpmath.sin(t) / t) + K * K * ((1 - mpmath.cos(t)) / t ** 2)


def mp_quaternion_of_rotvec(rv):
    """Return the exact quaternion (eq. 2.17) of the float rotation vector rv."""
    r = [mpmath.mpf(c) for c in rv]
    t = mpmath.sqrt(sum(c * c for c in r))
    return [mpmath.cos(t / 2)] + [c * mpmath.sin(t / 2) / t for c in r]


def max_abs_diff(a, b):
    """Return max |a - b| of two (nested) sequences, one may be an mpmath matrix."""
    a = np.array(a.tolist() if hasattr(a, 'tolist') else a, dtype=object).ravel()
    b = np.array(b.tolist() if hasattr(b, 'tolist') else b, dtype=object).ravel()
    return float(max(abs(mpmath.mpf(x) - mpmath.mpf(y)) for x, y in zip(a, b)))


def assert_same_quaternion(q, p, atol):
    """Assert q == +-p to atol."""
    sign = 1.0 if np.dot(q, p) >= 0 else -1.0
    np.testing.assert_allclose(q, sign * np.asarray(p), rtol=0, atol=atol)


# -- check_rotation_vector ---------------------------------------------------------------------

@pytest.mark.parametrize('value', [(0.1, -0.2, 0.3), [1, 0, 0], np.array([0.5, 0.5, 0.5]),
                                   np.array([1, 2, 3], dtype=np.int32)])
def test_check_rotation_vector_accepts(value):
    rv = check_rotation_vector(value)
    assert type(rv) is tuple and all(type(c) is float for c in rv)
    assert rv == tuple(float(c) for c in value)


@pytest.mark.parametrize('value, reason, match', [
    (None, 'shape', r'expected a rotation vector of 3 finite numbers \(rx, ry, rz\) in radians, '
                    r'got None'),
    ((0.0, 1.0), 'shape', r'got 2 values'),
    ((0.0, 1.0, 2.0, 3.0), 'shape', r'got 4 values'),
    ('xyz', 'shape', r"got str 'xyz'"),
    ((True, 0.0, 0.0), 'shape', r'element True is bool'),
    ((0.0, '1', 0.0), 'shape', r"element '1' is str"),
    ((0.0, None, 0.0), 'shape', r'element None is None'),
    ((math.nan, 0.0, 0.0), 'non_finite', r'got \(nan, 0\.0, 0\.0\)'),
    ((0.0, 0.0, -math.inf), 'non_finite', r'-inf'),
])
def test_check_rotation_vector_rejects(value, reason, match):
    with pytest.raises(RotationError, match=match) as info:
        check_rotation_vector(value)
    assert info.value.reason == reason


# -- conventions at 0 and pi ---------------------------------------------------------------------

@pytest.mark.parametrize('q', [(1.0, 0.0, 0.0, 0.0), (-1.0, 0.0, 0.0, 0.0),
                               (1.0, -0.0, 0.0, -0.0)])
def test_identity(q):
    axis, angle = axis_angle_from_quaternion(q)
    assert axis == (1.0, 0.0, 0.0) and angle == 0.0
    assert rotation_vector_from_quaternion(q) == (0.0, 0.0, 0.0)
    I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    assert axis_angle_from_matrix(I3) == ((1.0, 0.0, 0.0), 0.0)
    assert rotation_vector_from_matrix(I3) == (0.0, 0.0, 0.0)
    assert matrix_from_rotation_vector((0.0, 0.0, 0.0)) == I3
    assert quaternion_from_rotation_vector((0.0, 0.0, 0.0)) == (1.0, 0.0, 0.0, 0.0)


def test_exactly_pi():
    """At pi the axis follows the quaternion's vector part (w >= 0 after the flip)."""
    axis, angle = axis_angle_from_quaternion((0.0, 0.6, 0.8, 0.0))
    assert angle == math.pi and axis == pytest.approx((0.6, 0.8, 0.0), abs=1e-16)
    axis, angle = axis_angle_from_quaternion((-0.0, -0.6, -0.8, 0.0))
    assert angle == math.pi and axis == pytest.approx((-0.6, -0.8, 0.0), abs=1e-16)
    rv = rotation_vector_from_quaternion((0.0, 0.0, 0.0, 1.0))
    assert rv == (0.0, 0.0, math.pi)
    for a in AXES:
        R = matrix_from_axis_angle(a, math.pi)
        axis, angle = axis_angle_from_matrix(R)
        assert angle == pytest.approx(math.pi, abs=1e-15)
        assert_same_quaternion(axis, a, atol=1e-15)
        assert math.hypot(*rotation_vector_from_matrix(R)) == pytest.approx(math.pi, abs=1e-15)


@SETTINGS
@given(unit_quaternions)
def test_angle_range_and_sign_invariance(q):
    axis, angle = axis_angle_from_quaternion(q)
    assert 0.0 <= angle <= math.pi
    assert math.hypot(*axis) == pytest.approx(1.0, abs=1e-15)
    axis2, angle2 = axis_angle_from_quaternion(tuple(-c for c in q))
    if q[0] != 0.0:
        assert angle2 == angle and axis2 == axis
        assert rotation_vector_from_quaternion(tuple(-c for c in q)) == pytest.approx(
            rotation_vector_from_quaternion(q), abs=0)


# -- precision near 0 and pi against mpmath ------------------------------------------------------

@pytest.mark.parametrize('axis', AXES)
@pytest.mark.parametrize('theta', [1e-9, math.pi - 1e-9])
def test_angle_precision_at_0_and_pi(axis, theta):
    """The angle of 1e-9 and pi - 1e-9 rad rotations is correct to 1e-15 absolute."""
    q = mp_quaternion(axis, theta)
    exact, exact_rv = mp_angle_and_rotvec(q)
    theta_mp = mpmath.mpf(math.pi) - mpmath.mpf('1e-9') if theta > 1 else mpmath.mpf('1e-9')
    out_axis, angle = axis_angle_from_quaternion(q)
    assert abs(angle - exact) <= 1e-15
    assert abs(angle - theta_mp) <= 1e-15
    assert max_abs_diff(out_axis, axis) <= 1e-15
    assert max_abs_diff(rotation_vector_from_quaternion(q), exact_rv) <= 1e-15
    # The same through the matrix, rounded from the exact Rodrigues matrix of the angle.
    R = mp_rodrigues([mpmath.mpf(c) * theta_mp for c in axis])
    R = tuple(tuple(float(R[i, j]) for j in range(3)) for i in range(3))
    out_axis, angle = axis_angle_from_matrix(R)
    assert abs(angle - theta_mp) <= 1e-15
    assert max_abs_diff(out_axis, axis) <= 1e-15


def test_lecture_eq_2_18_arccos_fails_where_atan2_does_not():
    q = mp_quaternion(AXES[3], 1e-9)
    assert 2.0 * math.acos(q[0]) == 0.0              # eq. 2.18 as printed loses the rotation
    assert axis_angle_from_quaternion(q)[1] == pytest.approx(1e-9, rel=1e-15)


@pytest.mark.parametrize('theta', [1e-9, 1e-12, 1e-20, 1e-150, 1e-300, 1e-5, 0.9e-3, 1.1e-3])
@pytest.mark.parametrize('axis', AXES[3:])
def test_rotation_vector_relative_precision_tiny(theta, axis):
    """Tiny rotations keep ~1e-16 relative precision (series branch and its boundary)."""
    q = mp_quaternion(axis, theta)
    _, exact = mp_angle_and_rotvec(q)
    rv = rotation_vector_from_quaternion(q)
    norm = mpmath.sqrt(sum(c * c for c in exact))
    err = mpmath.sqrt(sum((mpmath.mpf(a) - b) ** 2 for a, b in zip(rv, exact)))
    assert err / norm <= 1e-15
    assert float(norm) == pytest.approx(theta, rel=1e-15)
    # ... and through the matrix of the quaternion.
    rv_m = rotation_vector_from_matrix(matrix_from_quaternion(q))
    err_m = mpmath.sqrt(sum((mpmath.mpf(a) - b) ** 2 for a, b in zip(rv_m, exact)))
    assert err_m / norm <= 2e-15


@pytest.mark.parametrize('t', [0.0, 1e-300, 1e-12, 1e-6, 9.999e-4, 1.0001e-3, 0.1, 1.0, 3.0,
                               math.pi, 5.0, 2 * math.pi, 20.0])
@pytest.mark.parametrize('axis', AXES[3:])
def test_rotation_vector_forward_maps_against_mpmath(t, axis):
    rv = tuple(c * t for c in axis)
    q = quaternion_from_rotation_vector(rv)
    R = matrix_from_rotation_vector(rv)
    assert type(q) is Quaternion
    if t == 0.0:
        assert q == (1.0, 0.0, 0.0, 0.0)
        return
    exact_q = mp_quaternion_of_rotvec(rv)
    assert max_abs_diff(q, exact_q) <= 2.3e-16
    if t < 1e-2:                # relative precision of the vector part for tiny angles
        for a, b in zip(q[1:], exact_q[1:]):
            assert abs(mpmath.mpf(a) - b) <= 2.3e-16 * abs(b)
    assert max_abs_diff(R, mp_rodrigues(rv)) <= 6.7e-16
    np.testing.assert_allclose(R, matrix_from_quaternion(q), rtol=0, atol=1e-15)


def test_series_boundary_is_continuous():
    for axis in AXES:
        below = tuple(c * math.nextafter(1e-3, 0.0) for c in axis)
        above = tuple(c * 1e-3 for c in axis)
        np.testing.assert_allclose(matrix_from_rotation_vector(below),
                                   matrix_from_rotation_vector(above), rtol=0, atol=2e-16)
        np.testing.assert_allclose(quaternion_from_rotation_vector(below),
                                   quaternion_from_rotation_vector(above), rtol=0, atol=2e-16)


# -- agreement with scipy and round trips -----------------------------------------------------

def test_scipy_random_rotations():
    rotations = Rotation.random(300, random_state=99)
    for r in rotations:
        q = tuple(float(c) for c in r.as_quat(scalar_first=True))
        rv_ref = r.as_rotvec()
        np.testing.assert_allclose(rotation_vector_from_quaternion(q), rv_ref, rtol=0,
                                   atol=4e-15)
        np.testing.assert_allclose(rotation_vector_from_matrix(r.as_matrix()), rv_ref, rtol=0,
                                   atol=4e-15)
        rv = tuple(float(c) for c in rv_ref)
        np.testing.assert_allclose(matrix_from_rotation_vector(rv),
                                   Rotation.from_rotvec(rv).as_matrix(), rtol=0, atol=2e-15)
        assert_same_quaternion(quaternion_from_rotation_vector(rv),
                               Rotation.from_rotvec(rv).as_quat(scalar_first=True), atol=2e-15)
        axis, angle = axis_angle_from_quaternion(q)
        assert angle == pytest.approx(r.magnitude(), abs=2e-15)


@SETTINGS
@given(rotation_vectors)
def test_rotation_vector_round_trips(rv):
    q = quaternion_from_rotation_vector(rv)
    assert abs(math.fsum(c * c for c in q) - 1.0) <= 1e-15
    np.testing.assert_allclose(rotation_vector_from_quaternion(q), rv, rtol=0, atol=2e-15)
    R = matrix_from_rotation_vector(rv)
    np.testing.assert_allclose(R, matrix_from_quaternion(q), rtol=0, atol=2e-15)
    np.testing.assert_allclose(rotation_vector_from_matrix(R), rv, rtol=0, atol=4e-15)


@SETTINGS
@given(unit_quaternions)
def test_quaternion_round_trips(q):
    """Quaternion -> rotation vector / axis-angle / matrix -> quaternion gives q or -q."""
    rv = rotation_vector_from_quaternion(q)
    assert math.hypot(*rv) <= math.pi * (1.0 + 2.3e-16)
    assert_same_quaternion(quaternion_from_rotation_vector(rv), q, atol=2e-15)
    axis, angle = axis_angle_from_quaternion(q)
    assert_same_quaternion(quaternion_from_axis_angle(axis, angle), q, atol=2e-15)
    np.testing.assert_allclose(matrix_from_axis_angle(axis, angle), matrix_from_quaternion(q),
                               rtol=0, atol=2e-15)
    axis_m, angle_m = axis_angle_from_matrix(matrix_from_quaternion(q))
    assert angle_m == pytest.approx(angle, abs=4e-15)
    assert_same_quaternion(quaternion_from_axis_angle(axis_m, angle_m), q, atol=4e-15)


@SETTINGS
@given(axes, angles)
def test_axis_angle_round_trip(axis, angle):
    q = quaternion_from_axis_angle(axis, angle)
    out_axis, out_angle = axis_angle_from_quaternion(q)
    assert out_angle == pytest.approx(angle, abs=2e-15)
    if 1e-7 < angle:
        np.testing.assert_allclose(out_axis, axis, rtol=0, atol=2e-15 / min(1.0, angle))
    np.testing.assert_allclose(matrix_from_axis_angle(axis, angle),
                               matrix_from_rotation_vector(tuple(c * angle for c in axis)),
                               rtol=0, atol=2e-15)


# -- lecture worked examples ----------------------------------------------------------------------

@pytest.mark.parametrize('theta', [0.0, 0.25, -0.7, math.pi / 2, 2.0, math.pi])
def test_lecture_rx_ry_rz(theta):
    """§2.3.3: exp(hat(x) theta) = R_x(theta), and R_y, R_z."""
    c, s = math.cos(theta), math.sin(theta)
    expected = {
        (1.0, 0.0, 0.0): [[1, 0, 0], [0, c, -s], [0, s, c]],
        (0.0, 1.0, 0.0): [[c, 0, s], [0, 1, 0], [-s, 0, c]],
        (0.0, 0.0, 1.0): [[c, -s, 0], [s, c, 0], [0, 0, 1]],
    }
    for axis, R in expected.items():
        np.testing.assert_allclose(matrix_from_axis_angle(axis, theta), R, rtol=0, atol=3e-16)
        np.testing.assert_allclose(matrix_from_rotation_vector(tuple(a * theta for a in axis)),
                                   R, rtol=0, atol=3e-16)
        h = theta / 2
        q = quaternion_from_axis_angle(axis, theta)
        assert q == pytest.approx((math.cos(h), *(a * math.sin(h) for a in axis)), abs=1e-16)


@pytest.mark.parametrize('axis', AXES)
@pytest.mark.parametrize('theta', [0.3, 1.0, 2.0, 2.9])
def test_lecture_eq_2_6_to_2_8(axis, theta):
    """Eq. 2.6 entries; eqs. 2.7-2.8 recover the angle and axis away from 0 and pi."""
    w1, w2, w3 = axis
    C, S, V = math.cos(theta), math.sin(theta), 1.0 - math.cos(theta)
    eq_2_6 = [[w1 * w1 * V + C, w1 * w2 * V - w3 * S, w1 * w3 * V + w2 * S],
              [w1 * w2 * V + w3 * S, w2 * w2 * V + C, w2 * w3 * V - w1 * S],
              [w1 * w3 * V - w2 * S, w2 * w3 * V + w1 * S, w3 * w3 * V + C]]
    R = matrix_from_axis_angle(axis, theta)
    np.testing.assert_allclose(R, eq_2_6, rtol=0, atol=1e-15)
    trace = R[0][0] + R[1][1] + R[2][2]
    theta_2_7 = math.acos((trace - 1.0) / 2.0)
    axis_2_8 = np.array([R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]) / (
        2.0 * math.sin(theta_2_7))
    out_axis, out_angle = axis_angle_from_matrix(R)
    assert out_angle == pytest.approx(theta_2_7, abs=1e-14)
    np.testing.assert_allclose(out_axis, axis_2_8, rtol=0, atol=1e-14)


def test_eq_2_17_negative_angle_and_axis_are_the_same_rotation():
    a = AXES[4]
    np.testing.assert_allclose(matrix_from_axis_angle(a, -1.0),
                               matrix_from_axis_angle(tuple(-c for c in a), 1.0), atol=1e-16)
    np.testing.assert_allclose(matrix_from_rotation_vector(tuple(c * (2 * math.pi) for c in a)),
                               np.eye(3), rtol=0, atol=1e-15)
    assert quaternion_from_rotation_vector(tuple(c * 4.0 for c in a)).w < 0.0


# -- axis-angle input handling -------------------------------------------------------------------

def test_axis_is_normalised():
    assert quaternion_from_axis_angle((0.0, 0.0, 2.0), math.pi / 2) == pytest.approx(
        (math.sqrt(0.5), 0.0, 0.0, math.sqrt(0.5)), abs=2e-16)
    np.testing.assert_allclose(matrix_from_axis_angle([0, 3, 0], 0.5),
                               matrix_from_axis_angle((0.0, 1.0, 0.0), 0.5), atol=1e-16)
    np.testing.assert_allclose(matrix_from_axis_angle((1e-11, 0.0, 0.0), 0.5),
                               matrix_from_axis_angle((1.0, 0.0, 0.0), 0.5), atol=0)
    with pytest.raises(RotationError, match=r'norm 1e-13 \(below 1e-12\)'):
        matrix_from_axis_angle((1e-13, 0.0, 0.0), 0.5)


def test_zero_axis():
    assert quaternion_from_axis_angle((0.0, 0.0, 0.0), 0.0) == (1.0, 0.0, 0.0, 0.0)
    assert matrix_from_axis_angle((0.0, 0.0, 0.0), 0) == (
        (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    for function in (quaternion_from_axis_angle, matrix_from_axis_angle):
        with pytest.raises(RotationError, match=r'axis of non-zero norm, got \(0\.0, 0\.0, '
                                                r'0\.0\) of norm 0') as info:
            function((0.0, 0.0, 0.0), 0.5)
        assert info.value.reason == 'zero_norm'


@pytest.mark.parametrize('axis, angle, reason, match', [
    ((1.0, 0.0), 0.5, 'shape', r'expected an axis of 3 finite numbers \(x, y, z\), got 2 values'),
    (None, 0.5, 'shape', r'got None'),
    ((1.0, 0.0, math.nan), 0.5, 'non_finite', r'nan'),
    ((1.0, 0.0, 0.0), math.inf, 'non_finite', r'expected a finite angle in radians, got inf'),
    ((1.0, 0.0, 0.0), None, 'shape', r'element None is None, not a real number'),
    ((1.0, 0.0, 0.0), '0.5', 'shape', r"element '0.5' is str"),
    ((1.0, 0.0, 0.0), True, 'shape', r'element True is bool'),
    ((True, 0.0, 0.0), 0.5, 'shape', r'element True is bool'),
])
def test_axis_angle_rejects(axis, angle, reason, match):
    for function in (quaternion_from_axis_angle, matrix_from_axis_angle):
        with pytest.raises(RotationError, match=match) as info:
            function(axis, angle)
        assert info.value.reason == reason


@pytest.mark.parametrize('rv', [(1e200, 0.0, 0.0), (1e200, 1e200, -1e200)])
def test_huge_rotation_vectors_stay_finite(rv):
    q = quaternion_from_rotation_vector(rv)
    assert abs(math.fsum(c * c for c in q) - 1.0) <= 1e-15
    R = matrix_from_rotation_vector(rv)
    assert all(math.isfinite(x) for row in R for x in row)


EPS = 2.0 ** -52


@pytest.mark.parametrize('rv', [(0.0, 1e-310, 1e-310), (3e-320, -1e-315, 2e-300)])
def test_subnormal_rotation_vector_keeps_a_unit_axis(rv: tuple) -> None:
    """Found by the fuzz tests: a subnormal norm used to leave the axis 2e-14 off unit."""
    from rot_convert.core import batch

    q = quaternion_from_rotation_vector(rv)
    axis, angle = axis_angle_from_quaternion(q)
    assert abs(math.hypot(*axis) - 1.0) <= 2 * EPS
    baxis, _ = batch._axis_angle_from_quaternion(np.array([q]))
    assert abs(float(np.linalg.norm(baxis[0])) - 1.0) <= 2 * EPS
    assert np.allclose(baxis[0], axis, rtol=0, atol=4 * EPS)
