"""Tests of rot_convert.core.quaternion: validation, Hamilton algebra, matrix conversions."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import (
    apply_sign_policy, check_quaternion, IDENTITY_QUATERNION, left_compound_matrix,
    matrix_from_quaternion, Quaternion, quaternion_conjugate, quaternion_from_matrix,
    quaternion_inverse, quaternion_multiply, quaternion_norm, right_compound_matrix,
    rotate_vector, SIGN_POLICIES, ZERO_NORM)
from scipy.spatial.transform import Rotation

SETTINGS = settings(max_examples=150, derandomize=True, deadline=None)

finite = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
raw_quaternions = st.tuples(finite, finite, finite, finite).filter(
    lambda q: math.hypot(*q) > 0.1)
unit_quaternions = raw_quaternions.map(lambda q: tuple(c / math.hypot(*q) for c in q))
vectors = st.tuples(
    st.floats(-10.0, 10.0), st.floats(-10.0, 10.0), st.floats(-10.0, 10.0))


def scipy_rotation(q):
    """Return the scipy rotation of a w-first quaternion."""
    return Rotation.from_quat(np.asarray(q, dtype=float), scalar_first=True)


def assert_same_rotation(q, p, atol=1e-15):
    """Assert q == p or q == -p elementwise to atol."""
    q = np.asarray(q)
    p = np.asarray(p)
    sign = 1.0 if np.dot(q, p) >= 0.0 else -1.0
    np.testing.assert_allclose(q, sign * p, rtol=0.0, atol=atol)


def as_array(M):
    """Return a nested tuple as a numpy array."""
    return np.array(M, dtype=float)


def lecture_product(q, p):
    """Return eq. 2.12 exactly as printed: (q0 p0 - q.p, q0 p + p0 q + p x q)."""
    q0, qv = q[0], np.array(q[1:])
    p0, pv = p[0], np.array(p[1:])
    v = q0 * pv + p0 * qv + np.cross(pv, qv)
    return (q0 * p0 - qv @ pv, *v)


# -- check_quaternion -------------------------------------------------------------------------

def test_identity_and_type():
    assert IDENTITY_QUATERNION == Quaternion(1.0, 0.0, 0.0, 0.0)
    assert Quaternion._fields == ('w', 'x', 'y', 'z')
    assert SIGN_POLICIES == ('keep', 'positive_w', 'continuous')
    q, err = check_quaternion(IDENTITY_QUATERNION)
    assert q == IDENTITY_QUATERNION and type(q) is Quaternion and err == 0.0


@pytest.mark.parametrize('value', [
    [0.5, 0.5, 0.5, 0.5],
    (1, 0, 0, 0),
    np.array([0.5, -0.5, 0.5, -0.5]),
    np.array([0.5, -0.5, 0.5, -0.5], dtype=np.float32),
    (np.int64(0), np.int64(1), np.float64(0.0), 0),
])
def test_check_quaternion_accepts_any_real_sequence(value):
    q, err = check_quaternion(value)
    assert type(q) is Quaternion
    assert all(type(c) is float for c in q)
    np.testing.assert_allclose(q, np.asarray(value, dtype=float), atol=1e-7)
    assert err < 1e-7


def test_check_quaternion_normalises_and_reports_input_error():
    q, err = check_quaternion((1.02, 0.0, 0.0, 0.0))
    assert q == (1.0, 0.0, 0.0, 0.0)
    assert err == pytest.approx(0.02, abs=1e-15)
    q, err = check_quaternion((0.0, 0.0, 0.0, 0.95))
    assert q == (0.0, 0.0, 0.0, 1.0)
    assert err == pytest.approx(0.05, abs=1e-15)


@SETTINGS
@given(raw_quaternions, st.floats(0.91, 1.09))
def test_check_quaternion_returns_unit(q, scale):
    n = math.hypot(*q)
    q = tuple(c * scale / n for c in q)
    u, err = check_quaternion(q)
    assert abs(math.fsum(c * c for c in u) - 1.0) <= 1e-15
    assert err == pytest.approx(abs(math.hypot(*q) - 1.0), abs=5e-16)
    np.testing.assert_allclose(u, np.array(q) / math.hypot(*q), rtol=0, atol=3e-16)


def test_check_quaternion_extreme_magnitudes_normalise_when_allowed():
    q, err = check_quaternion((1e200, 0.0, 1e200, 0.0), max_norm_error=math.inf)
    assert q == pytest.approx((math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0), abs=2e-16)
    assert err > 1e199
    q, _ = check_quaternion((0.0, 3e-11, 0.0, 4e-11), max_norm_error=math.inf)
    assert q == pytest.approx((0.0, 0.6, 0.0, 0.8), abs=2e-16)


BAD_QUATERNIONS = [
    (None, 'shape', r'expected a quaternion of 4 finite numbers \(w, x, y, z\), got None'),
    (1.0, 'shape', r'got float 1\.0'),
    ((1.0, 0.0, 0.0), 'shape', r'got 3 values \(1\.0, 0\.0, 0\.0\)'),
    ([1.0, 0.0, 0.0, 0.0, 0.0], 'shape', r'got 5 values'),
    ('abcd', 'shape', r"got str 'abcd'"),
    ('1000', 'shape', r"got str '1000'"),
    ({1.0, 2.0, 3.0, 4.0}, 'shape', r'got set'),
    ({'w': 1.0, 'x': 0.0, 'y': 0.0, 'z': 0.0}, 'shape', r'got dict'),
    ((True, False, False, False), 'shape', r'element True is bool, not a real number'),
    ((1.0, 0.0, 0.0, np.bool_(False)), 'shape', r'is bool, not a real number'),
    ((1.0, None, 0.0, 0.0), 'shape', r'element None is None, not a real number'),
    ((1.0, '0', 0.0, 0.0), 'shape', r"element '0' is str, not a real number"),
    ((1.0, 0j, 0.0, 0.0), 'shape', r'is complex, not a real number'),
    ((1.0, (0.0,), 0.0, 0.0), 'shape', r'is tuple, not a real number'),
    (np.zeros((2, 2)), 'shape', r'got 2 values'),
    ((math.nan, 0, 0, 1), 'non_finite', r'got \(nan, 0, 0, 1\)'),
    ((1.0, math.inf, 0.0, 0.0), 'non_finite', r'got \(1\.0, inf, 0\.0, 0\.0\)'),
    ((1.0, 0.0, -math.inf, 0.0), 'non_finite', r'-inf'),
    (np.array([1.0, 0.0, 0.0, np.nan]), 'non_finite', r'nan'),
    ((0.0, 0.0, 0.0, 0.0), 'zero_norm', r'non-zero norm.*norm 0 \(below 1e-12\)'),
    ((1e-13, 0.0, 0.0, 0.0), 'zero_norm', r'norm 1e-13'),
    ((1e-200, 1e-200, 0.0, 0.0), 'zero_norm', r'non-zero norm'),
    ((2.0, 0.0, 0.0, 0.0), 'norm_error', r'unit quaternion .*<= 0\.1.*norm 2\.0 \(error 1\)'),
    ((0.0, 0.0, 0.5, 0.0), 'norm_error', r'norm 0\.5'),
    ((1e200, 0.0, 0.0, 0.0), 'norm_error', r'norm 1e\+200'),
]


@pytest.mark.parametrize('value, reason, match', BAD_QUATERNIONS)
def test_check_quaternion_rejects(value, reason, match):
    with pytest.raises(RotationError, match=match) as info:
        check_quaternion(value)
    assert info.value.reason == reason
    assert isinstance(info.value, ValueError)


def test_check_quaternion_limits_are_parameters():
    with pytest.raises(RotationError, match='<= 0.01') as info:
        check_quaternion((1.02, 0.0, 0.0, 0.0), max_norm_error=0.01)
    assert info.value.reason == 'norm_error'
    q, err = check_quaternion((5.0, 0.0, 0.0, 0.0), max_norm_error=10.0)
    assert q == IDENTITY_QUATERNION and err == 4.0
    assert ZERO_NORM == 1e-12


# -- algebra ------------------------------------------------------------------------------------

I_, J_, K_ = (0.0, 1.0, 0.0, 0.0), (0.0, 0.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.0)
MINUS_ONE = (-1.0, 0.0, 0.0, 0.0)


def test_hamilton_basis():
    """Lecture §2.5: ii = jj = kk = ijk = -1, ij = -ji = k, jk = -kj = i, ki = -ik = j."""
    mul = quaternion_multiply
    assert mul(I_, I_) == MINUS_ONE and mul(J_, J_) == MINUS_ONE and mul(K_, K_) == MINUS_ONE
    assert mul(mul(I_, J_), K_) == MINUS_ONE
    assert mul(I_, J_) == K_ and mul(J_, I_) == tuple(-c for c in K_)
    assert mul(J_, K_) == I_ and mul(K_, J_) == tuple(-c for c in I_)
    assert mul(K_, I_) == J_ and mul(I_, K_) == tuple(-c for c in J_)
    assert type(mul(I_, J_)) is Quaternion


def test_lecture_eq_2_12_as_printed_is_the_reversed_product():
    """Eq. 2.12 prints p x q; with ij = k that is p (x) q, so it gives ji = k (a typo)."""
    assert lecture_product(I_, J_) == pytest.approx(tuple(-c for c in K_))
    rng = np.random.default_rng(12)
    for _ in range(20):
        q, p = rng.normal(size=4), rng.normal(size=4)
        np.testing.assert_allclose(lecture_product(q, p), quaternion_multiply(p, q), atol=1e-14)


@SETTINGS
@given(unit_quaternions, unit_quaternions)
def test_product_composes_like_matrices(q, p):
    """R(q (x) p) = R(q) R(p), and scipy's composition r_q * r_p."""
    qp = quaternion_multiply(q, p)
    np.testing.assert_allclose(
        as_array(matrix_from_quaternion(qp)),
        as_array(matrix_from_quaternion(q)) @ as_array(matrix_from_quaternion(p)),
        rtol=0, atol=2e-15)
    assert_same_rotation(qp, (scipy_rotation(q) * scipy_rotation(p)).as_quat(scalar_first=True),
                         atol=2e-15)


@SETTINGS
@given(raw_quaternions, raw_quaternions)
def test_compound_matrices(q, p):
    """Q+(q) p = Q(+)(p) q = q (x) p (eqs. 2.13-2.15 with the Hamilton signs)."""
    qp = np.array(quaternion_multiply(q, p))
    np.testing.assert_allclose(as_array(left_compound_matrix(q)) @ p, qp, rtol=0, atol=1e-15)
    np.testing.assert_allclose(as_array(right_compound_matrix(p)) @ q, qp, rtol=0, atol=1e-15)


def test_compound_matrix_blocks():
    """Q+ = [[q0, -q^T], [q, q0 I + hat(q)]], Q(+) = [[q0, -q^T], [q, q0 I - hat(q)]]."""
    w, x, y, z = 0.1, 0.2, 0.3, 0.4
    hat = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]])
    for compound, sign in ((left_compound_matrix, 1.0), (right_compound_matrix, -1.0)):
        M = as_array(compound((w, x, y, z)))
        assert M.shape == (4, 4)
        assert M[0, 0] == w
        np.testing.assert_array_equal(M[0, 1:], [-x, -y, -z])
        np.testing.assert_array_equal(M[1:, 0], [x, y, z])
        np.testing.assert_allclose(M[1:, 1:], w * np.eye(3) + sign * hat, atol=0)


@SETTINGS
@given(unit_quaternions, vectors)
def test_eq_2_16_rotation(q, v):
    """Eq. 2.16: q (x) (0, v) (x) q^-1 = Q+(q) Q(+)(q^-1) (0, v) = R(q) v = rotate_vector."""
    qinv = quaternion_inverse(q)
    sandwich = quaternion_multiply(quaternion_multiply(q, (0.0, *v)), qinv)
    compound = (as_array(left_compound_matrix(q)) @ as_array(right_compound_matrix(qinv))
                @ np.array([0.0, *v]))
    rv = as_array(matrix_from_quaternion(q)) @ np.array(v)
    atol = 1e-14 * max(1.0, float(np.abs(v).max()))
    assert abs(sandwich[0]) <= atol and abs(compound[0]) <= atol
    np.testing.assert_allclose(sandwich[1:], rv, rtol=0, atol=atol)
    np.testing.assert_allclose(compound[1:], rv, rtol=0, atol=atol)
    np.testing.assert_allclose(rotate_vector(q, v), rv, rtol=0, atol=atol)
    np.testing.assert_allclose(rotate_vector(q, v), scipy_rotation(q).apply(v), rtol=0,
                               atol=atol)


def test_conjugate_norm_inverse():
    q = (1.0, -2.0, 3.0, -4.0)
    assert quaternion_conjugate(q) == (1.0, 2.0, -3.0, 4.0)
    assert type(quaternion_conjugate(q)) is Quaternion
    assert quaternion_norm(q) == pytest.approx(math.sqrt(30.0), rel=1e-16)
    assert quaternion_norm((1e200, 1e200, 0.0, 0.0)) == pytest.approx(math.sqrt(2) * 1e200)
    assert quaternion_norm((3e-200, 4e-200, 0.0, 0.0)) == pytest.approx(5e-200)
    np.testing.assert_allclose(
        quaternion_multiply(q, quaternion_inverse(q)), IDENTITY_QUATERNION, atol=1e-16)
    np.testing.assert_allclose(
        quaternion_multiply(quaternion_inverse(q), q), IDENTITY_QUATERNION, atol=1e-16)
    np.testing.assert_allclose(quaternion_inverse((0.0, 1e-200, 0.0, 0.0)), (0, -1e200, 0, 0))
    assert quaternion_inverse((1e-300, 0.0, 0.0, 0.0)) == pytest.approx((1e300, 0, 0, 0))
    with pytest.raises(RotationError, match='no inverse') as info:
        quaternion_inverse((0.0, 0.0, 0.0, 0.0))
    assert info.value.reason == 'zero_norm'


# -- matrices -------------------------------------------------------------------------------

def rx(t):
    """Return R_x(t) of lecture §2.3.3."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(t):
    """Return R_y(t) of lecture §2.3.3."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(t):
    """Return R_z(t) of lecture §2.3.3."""
    c, s = math.cos(t), math.sin(t)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@pytest.mark.parametrize('theta', [0.0, 0.3, -1.2, math.pi / 2, 2.5, math.pi])
@pytest.mark.parametrize('axis, elementary', [(0, rx), (1, ry), (2, rz)])
def test_lecture_elementary_rotations(theta, axis, elementary):
    """Eq. 2.17 for the x, y, z axes gives R_x, R_y, R_z of §2.3.3 through eq. 2.19."""
    q = [math.cos(theta / 2), 0.0, 0.0, 0.0]
    q[1 + axis] = math.sin(theta / 2)
    R = matrix_from_quaternion(q)
    np.testing.assert_allclose(as_array(R), elementary(theta), rtol=0, atol=3e-16)
    assert_same_rotation(quaternion_from_matrix(R), q, atol=3e-16)


@SETTINGS
@given(unit_quaternions)
def test_eq_2_19_equals_eq_2_20_and_scipy(q):
    w, x, y, z = q
    eq_2_20 = np.array([
        [w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), w * w + y * y - x * x - z * z, 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), w * w + z * z - x * x - y * y]])
    R = as_array(matrix_from_quaternion(q))
    np.testing.assert_allclose(R, eq_2_20, rtol=0, atol=2e-15)
    np.testing.assert_allclose(R, scipy_rotation(q).as_matrix(), rtol=0, atol=2e-15)
    np.testing.assert_array_equal(
        as_array(matrix_from_quaternion([-c for c in q])), R)


def test_scipy_random_rotations():
    rotations = Rotation.random(300, random_state=20240611)
    for r in rotations:
        q = tuple(float(c) for c in r.as_quat(scalar_first=True))
        R = r.as_matrix()
        np.testing.assert_allclose(matrix_from_quaternion(q), R, rtol=0, atol=2e-15)
        back = quaternion_from_matrix(R.tolist())
        assert back.w >= 0.0
        assert_same_rotation(back, q, atol=2e-15)
        assert_same_rotation(back, Rotation.from_matrix(R).as_quat(scalar_first=True),
                             atol=2e-15)


@SETTINGS
@given(unit_quaternions)
def test_quaternion_matrix_round_trip(q):
    back = quaternion_from_matrix(matrix_from_quaternion(q))
    assert type(back) is Quaternion and back.w >= 0.0
    assert abs(math.fsum(c * c for c in back) - 1.0) <= 1e-15
    assert_same_rotation(back, q, atol=2e-15)


@pytest.mark.parametrize('q', [
    (1.0, 0.0, 0.0, 0.0),                       # Solution 1 (q0 largest)
    (0.0, 1.0, 0.0, 0.0),                       # Solution 2: pi about x
    (0.0, 0.0, 1.0, 0.0),                       # Solution 3: pi about y
    (0.0, 0.0, 0.0, 1.0),                       # Solution 4: pi about z
    (0.5, 0.5, 0.5, 0.5),                       # a four-way tie
    (1e-9, 0.6, -0.8, 0.0),                     # within 2e-9 rad of pi
    (-1e-9, 0.0, 0.28, -0.96),
    (0.1, 0.3, -0.9, 0.2),
    (0.1, -0.2, 0.1, 0.9),
    (0.7, -0.7, 0.1, 0.1),
])
def test_shepperd_every_branch(q):
    q = tuple(c / math.hypot(*q) for c in q)
    R = matrix_from_quaternion(q)
    back = quaternion_from_matrix(R)
    assert back.w >= 0.0
    assert_same_rotation(back, q, atol=2e-16 * 4)
    assert_same_rotation(back, Rotation.from_matrix(R).as_quat(scalar_first=True), atol=1e-15)


def test_shepperd_normalises_a_noisy_matrix():
    R = as_array(matrix_from_quaternion((0.3, -0.5, 0.1, 0.8062257748298549)))
    noisy = R + np.random.default_rng(3).normal(scale=1e-7, size=(3, 3))
    q = quaternion_from_matrix(noisy.tolist())
    assert abs(math.fsum(c * c for c in q) - 1.0) <= 1e-15
    assert_same_rotation(q, (0.3, -0.5, 0.1, 0.8062257748298549), atol=1e-6)


# -- sign policies --------------------------------------------------------------------------------

def test_sign_policy_keep():
    q = (-0.5, 0.5, -0.5, 0.5)
    assert apply_sign_policy(q, 'keep') == q
    assert type(apply_sign_policy(q, 'keep')) is Quaternion


@pytest.mark.parametrize('q, expected', [
    ((-0.5, 0.5, -0.5, 0.5), (0.5, -0.5, 0.5, -0.5)),
    ((0.5, 0.5, -0.5, 0.5), (0.5, 0.5, -0.5, 0.5)),
    ((0.0, -0.6, 0.8, 0.0), (0.0, 0.6, -0.8, 0.0)),
    ((0.0, 0.0, -1.0, 0.0), (0.0, 0.0, 1.0, 0.0)),
    ((0.0, 0.0, 0.0, -1.0), (0.0, 0.0, 0.0, 1.0)),
    ((-0.0, 0.0, 0.6, -0.8), (0.0, 0.0, 0.6, -0.8)),
    ((0.0, 0.6, -0.8, 0.0), (0.0, 0.6, -0.8, 0.0)),
])
def test_sign_policy_positive_w(q, expected):
    result = apply_sign_policy(q, 'positive_w')
    assert result == expected
    assert math.copysign(1.0, result.w) == 1.0


def test_sign_policy_continuous():
    previous = (0.6, 0.8, 0.0, 0.0)
    q = (-0.6, -0.7, 0.1, 0.0)
    assert apply_sign_policy(q, 'continuous', previous) == (0.6, 0.7, -0.1, -0.0)
    assert apply_sign_policy(q, 'continuous', [-c for c in previous]) == q
    assert apply_sign_policy(q, 'continuous') == q
    assert apply_sign_policy(q, 'continuous', None) == q
    orthogonal = (0.0, 0.0, 1.0, 0.0)       # dot == 0 keeps q
    assert apply_sign_policy(orthogonal, 'continuous', (1.0, 0.0, 0.0, 0.0)) == orthogonal


def test_sign_policy_continuous_follows_a_sequence():
    """A spinning body: q(t) and -q(t) alternate; 'continuous' keeps one hemisphere."""
    previous = None
    for k in range(40):
        t = 0.4 * k
        q = (math.cos(t / 2), 0.0, 0.0, math.sin(t / 2))
        if k % 2:
            q = tuple(-c for c in q)
        out = apply_sign_policy(q, 'continuous', previous)
        if previous is not None:
            assert np.dot(out, previous) > 0.9
        previous = out


@pytest.mark.parametrize('policy', ['Keep', 'positive', '', None, 1])
def test_sign_policy_rejects_unknown(policy):
    with pytest.raises(RotationError, match=r"expected a sign policy, one of 'keep', "
                                            r"'positive_w', 'continuous', got") as info:
        apply_sign_policy((1.0, 0.0, 0.0, 0.0), policy)
    assert info.value.reason == 'option'


def test_sign_policy_rejects_bad_previous():
    with pytest.raises(RotationError, match='previous quaternion') as info:
        apply_sign_policy((1.0, 0.0, 0.0, 0.0), 'continuous', (1.0, 0.0))
    assert info.value.reason == 'shape'


def test_norm_error_boundary_is_judged_like_the_batch_path() -> None:
    """Found by the fuzz tests: at |norm - 1| = 0.1 the scalar slow path used hypot."""
    from rot_convert.core import batch

    q = np.array([[0.0054999770833621744, 0.7778077366072166, 0.7778077366072166, 0.0]])
    _, _, valid, reasons = batch._check_quaternions(q, on_error='mask')
    try:
        check_quaternion(tuple(q[0]))
        scalar_ok = True
    except RotationError as error:
        scalar_ok = False
        assert error.reason == reasons[0]
    assert scalar_ok == bool(valid[0])


def test_an_iterator_is_checked_by_its_values() -> None:
    """Reported by the fuzz work: a used-up iterator used to be described as empty."""
    unit, _ = check_quaternion(iter([2.0, 0.0, 0.0, 0.0]), max_norm_error=1.5)
    assert unit == (1.0, 0.0, 0.0, 0.0)
    with pytest.raises(RotationError, match=r'finite.*got \(nan, 0, 0, 1\)') as raised:
        check_quaternion(iter([float('nan'), 0, 0, 1]))
    assert raised.value.reason == 'non_finite'
