"""
Tests of rot_convert.core.euler: conventions, ranges, gimbal lock and accuracy.

scipy is used here as the reference of the convention only; rot_convert never imports it.
"""

import math
import warnings

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import check_euler
from rot_convert.core.euler import euler_from_matrix
from rot_convert.core.euler import euler_from_matrix_with_margin
from rot_convert.core.euler import euler_from_quaternion
from rot_convert.core.euler import euler_from_quaternion_with_margin
from rot_convert.core.euler import EulerSequence
from rot_convert.core.euler import matrix_from_euler
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import quaternion_from_euler
from rot_convert.core.euler import SEQUENCE_ALIASES
from rot_convert.core.euler import SEQUENCES
from rot_convert.core.euler import unwrap_euler
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.report import GIMBAL_LOCK_EPS
from scipy.spatial.transform import Rotation

PI = math.pi
TB = [s for s in SEQUENCES if s[0].lower() != s[2].lower()]
PROPER = [s for s in SEQUENCES if s[0].lower() == s[2].lower()]
#: Worst acceptable rebuild error (rotation angle between input and rebuilt rotation).
REBUILD_TOL = 1e-14
#: Distances from the singular middle angle, 1e-12 ... 1e-3 rad (and a few closer ones).
NEAR_MARGINS = [4e-15, 1e-14, 1e-13] + [10.0 ** e for e in range(-12, -2)]

SETTINGS = settings(derandomize=True, max_examples=400, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
angle = st.floats(-4.0, 4.0, allow_nan=False)
big_angle = st.floats(-1e4, 1e4, allow_nan=False)
sequence = st.sampled_from(SEQUENCES)
component = st.floats(-1.0, 1.0, allow_nan=False)
raw_quaternion = st.tuples(component, component, component, component).filter(
    lambda q: math.fsum(c * c for c in q) > 0.01)


def unit(q) -> Quaternion:
    """Return q normalised."""
    n = math.sqrt(math.fsum(c * c for c in q))
    return Quaternion(*(c / n for c in q))


def distance(q, p) -> float:
    """Return the rotation angle between the rotations of two (near) unit quaternions."""
    # Vector part and scalar part of conj(p) (x) q; 2 atan2 is accurate at tiny angles.
    w = p[0] * q[0] + p[1] * q[1] + p[2] * q[2] + p[3] * q[3]
    x = p[0] * q[1] - p[1] * q[0] - p[2] * q[3] + p[3] * q[2]
    y = p[0] * q[2] + p[1] * q[3] - p[2] * q[0] - p[3] * q[1]
    z = p[0] * q[3] - p[1] * q[2] + p[2] * q[1] - p[3] * q[0]
    return 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))


def distances(Q: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Vectorised :func:`distance` over rows of (N, 4) arrays."""
    s = np.where(np.sum(Q * P, axis=1) < 0.0, -1.0, 1.0)[:, None]
    chord = np.linalg.norm(Q - s * P, axis=1)
    other = np.linalg.norm(Q + s * P, axis=1)
    return 4.0 * np.arctan2(chord, other)


def wrapped(x: float) -> float:
    """Return |x| modulo 2 pi, in [0, pi]."""
    return abs(math.remainder(x, 2.0 * PI))


def singular_values(seq: str) -> tuple:
    """Return the middle angles at which a sequence is at gimbal lock."""
    return (0.0, PI) if parse_sequence(seq).proper else (0.5 * PI, -0.5 * PI)


def toward(singular: float, margin: float) -> float:
    """Return the middle angle ``margin`` inside the range from a singular value."""
    if singular == 0.0:
        return margin
    if singular == PI:
        return PI - margin
    return singular - math.copysign(margin, singular)


def scipy_euler(q, seq: str) -> np.ndarray:
    """Return scipy's Euler angles of a quaternion (w, x, y, z)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        return Rotation.from_quat(list(q), scalar_first=True).as_euler(seq)


def check_ranges(angles, seq: str) -> None:
    """Assert the output ranges of the contract."""
    t1, t2, t3 = angles
    assert -PI < t1 <= PI and -PI < t3 <= PI
    if parse_sequence(seq).proper:
        assert 0.0 <= t2 <= PI
    else:
        assert -0.5 * PI <= t2 <= 0.5 * PI


def eq_2_9(gamma: float, beta: float, alpha: float) -> tuple:
    """Return lecture eq. 2.9 / 2.10 written out (roll gamma, pitch beta, yaw alpha)."""
    ca, sa = math.cos(alpha), math.sin(alpha)
    cb, sb = math.cos(beta), math.sin(beta)
    cg, sg = math.cos(gamma), math.sin(gamma)
    return ((ca * cb, ca * sb * sg - sa * cg, ca * sb * cg + sa * sg),
            (sa * cb, sa * sb * sg + ca * cg, sa * sb * cg - ca * sg),
            (-sb, cb * sg, cb * cg))


def max_abs_diff(A, B) -> float:
    """Return the largest entry of |A - B|."""
    return float(np.max(np.abs(np.asarray(A, dtype=float) - np.asarray(B, dtype=float))))


# -- sequences -----------------------------------------------------------------------------

def test_sequence_names():
    assert len(SEQUENCES) == 24 and len(set(SEQUENCES)) == 24
    assert sum(s.islower() for s in SEQUENCES) == 12
    assert sum(s.isupper() for s in SEQUENCES) == 12
    assert len(TB) == 12 and len(PROPER) == 12
    assert SEQUENCE_ALIASES == {'rpy': 'xyz'}


@pytest.mark.parametrize('name', SEQUENCES)
def test_parse_sequence(name):
    parsed = parse_sequence(name)
    assert isinstance(parsed, EulerSequence)
    assert parsed.name == name
    assert parsed.extrinsic == name.islower()
    assert parsed.axes == tuple('xyz'.index(c) for c in name.lower())
    assert parsed.proper == (name[0] == name[2])
    assert parse_sequence(name) is parsed  # cached


def test_sequence_fields():
    zyx = parse_sequence('ZYX')
    assert (zyx.name, zyx.extrinsic, zyx.axes, zyx.proper) == ('ZYX', False, (2, 1, 0), False)
    assert zyx.fixed_axes == (0, 1, 2) and zyx.parity == -1 and zyx.fixed_parity == 1
    zyz = parse_sequence('zyz')
    assert (zyz.extrinsic, zyz.axes, zyz.proper, zyz.parity) == (True, (2, 1, 2), True, -1)
    assert parse_sequence('rpy') is parse_sequence('xyz')
    assert parse_sequence('rpy').name == 'xyz'


BAD_SEQUENCES = ['xYz', 'XYz', 'xxy', 'xyy', 'XXZ', 'abc', '', 'xy', 'xyzx', 'x', ' xyz',
                 'RPY', 'sxyz', 'rzyx', None, 3, b'xyz', ('x', 'y', 'z'), ['x', 'y', 'z']]


@pytest.mark.parametrize('bad', BAD_SEQUENCES, ids=repr)
def test_bad_sequence(bad):
    q = Quaternion(1.0, 0.0, 0.0, 0.0)
    R = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    calls = [
        lambda: parse_sequence(bad),
        lambda: quaternion_from_euler((0.0, 0.0, 0.0), bad),
        lambda: matrix_from_euler((0.0, 0.0, 0.0), bad),
        lambda: euler_from_quaternion(q, bad),
        lambda: euler_from_quaternion_with_margin(q, bad),
        lambda: euler_from_matrix(R, bad),
        lambda: euler_from_matrix_with_margin(R, bad),
    ]
    for call in calls:
        with pytest.raises(RotationError, match=r'one of xyz, xzy, .*ZYZ.*rpy') as info:
            call()
        assert info.value.reason == 'sequence'
        assert repr(bad) in str(info.value)


# -- conventions ---------------------------------------------------------------------------

def test_lecture_eq_2_9_and_2_10():
    gamma, beta, alpha = 0.3, -0.7, 1.2          # roll, pitch, yaw
    expected = eq_2_9(gamma, beta, alpha)
    assert max_abs_diff(matrix_from_euler((gamma, beta, alpha)), expected) < 1e-15
    assert max_abs_diff(matrix_from_euler((gamma, beta, alpha), 'rpy'), expected) < 1e-15
    assert max_abs_diff(matrix_from_euler((alpha, beta, gamma), 'ZYX'), expected) < 1e-15
    # Lecture 2.4.3: beta = atan2(-r31, sqrt(r11^2 + r21^2)) and so on.
    assert euler_from_matrix(expected) == pytest.approx((gamma, beta, alpha), abs=1e-15)
    assert euler_from_matrix(expected, 'ZYX') == pytest.approx((alpha, beta, gamma), abs=1e-15)
    q = quaternion_from_euler((gamma, beta, alpha))
    assert euler_from_quaternion(q) == pytest.approx((gamma, beta, alpha), abs=1e-15)
    assert euler_from_quaternion(q, 'ZYX') == pytest.approx((alpha, beta, gamma), abs=1e-15)
    assert quaternion_from_euler((alpha, beta, gamma), 'ZYX') == pytest.approx(q, abs=1e-16)
    # REP 103 / tf2 closed form of the roll-pitch-yaw quaternion
    cr, sr = math.cos(gamma / 2), math.sin(gamma / 2)
    cp, sp = math.cos(beta / 2), math.sin(beta / 2)
    cy, sy = math.cos(alpha / 2), math.sin(alpha / 2)
    assert q == pytest.approx((cr * cp * cy + sr * sp * sy, sr * cp * cy - cr * sp * sy,
                               cr * sp * cy + sr * cp * sy, cr * cp * sy - sr * sp * cy),
                              abs=1e-16)


@pytest.mark.parametrize('seq', SEQUENCES)
def test_elementary_rotations(seq):
    # One non-zero angle: the rotation about that axis, quaternion (cos t/2, sin t/2 e).
    t = 0.8
    for slot in range(3):
        angles = [0.0, 0.0, 0.0]
        angles[slot] = t
        axis = 'xyz'.index(seq[slot].lower())
        expected = [math.cos(t / 2), 0.0, 0.0, 0.0]
        expected[1 + axis] = math.sin(t / 2)
        assert tuple(quaternion_from_euler(angles, seq)) == pytest.approx(expected, abs=1e-16)


def test_composition_order():
    # Extrinsic: first rotation about a fixed axis, multiplied from the right.
    a, b, c = 0.4, -0.9, 1.3
    Rx = matrix_from_euler((a, 0.0, 0.0), 'xyz')
    Ry = matrix_from_euler((0.0, b, 0.0), 'xyz')
    Rz = matrix_from_euler((0.0, 0.0, c), 'xyz')
    ext = np.asarray(Rz) @ np.asarray(Ry) @ np.asarray(Rx)
    assert max_abs_diff(matrix_from_euler((a, b, c), 'xyz'), ext) < 1e-15
    intr = np.asarray(Rx) @ np.asarray(Ry) @ np.asarray(Rz)
    assert max_abs_diff(matrix_from_euler((a, b, c), 'XYZ'), intr) < 1e-15
    # Intrinsic 'ABC' (t1, t2, t3) == extrinsic 'cba' (t3, t2, t1) for all 12 pairs.
    for seq in SEQUENCES[:12]:
        rev = seq[::-1].upper()
        assert max_abs_diff(quaternion_from_euler((a, b, c), seq),
                            quaternion_from_euler((c, b, a), rev)) < 1e-16


@SETTINGS
@given(sequence, st.tuples(big_angle, big_angle, big_angle))
def test_from_euler_matches_scipy(seq, angles):
    ref = Rotation.from_euler(seq, angles)
    q = quaternion_from_euler(angles, seq)
    assert isinstance(q, Quaternion)
    assert abs(math.fsum(c * c for c in q) - 1.0) < 1e-15
    assert distance(q, ref.as_quat(scalar_first=True)) < 1e-14
    assert max_abs_diff(matrix_from_euler(angles, seq), ref.as_matrix()) < 1e-14


@SETTINGS
@given(sequence, raw_quaternion)
def test_as_euler_matches_scipy_away_from_lock(seq, raw):
    q = unit(raw)
    angles, margin, locked = euler_from_quaternion_with_margin(q, seq)
    if margin < 1e-3:
        return
    ref = scipy_euler(q, seq)
    for ours in (angles, euler_from_matrix(Rotation.from_quat(
            list(q), scalar_first=True).as_matrix().tolist(), seq)):
        assert all(wrapped(x - r) < 1e-11 for x, r in zip(ours, ref)), (ours, ref)
    assert not locked


# -- round trips and accuracy --------------------------------------------------------------

@SETTINGS
@given(sequence, st.tuples(big_angle, angle, big_angle))
def test_round_trip_from_angles(seq, angles):
    q = quaternion_from_euler(angles, seq)
    outs = [euler_from_quaternion(q, seq)] + [
        euler_from_matrix(R, seq) for R in matrix_inputs(angles, seq, q)]
    for out in outs:
        check_ranges(out, seq)
        assert distance(quaternion_from_euler(out, seq), q) <= REBUILD_TOL


@SETTINGS
@given(sequence, raw_quaternion)
def test_round_trip_from_quaternion(seq, raw):
    q = unit(raw)
    out = euler_from_quaternion(q, seq)
    check_ranges(out, seq)
    back = quaternion_from_euler(out, seq)
    sign = 1.0 if sum(a * b for a, b in zip(q, back)) >= 0.0 else -1.0
    assert max(abs(a - sign * b) for a, b in zip(q, back)) <= 1e-14
    # Only the direction of q matters.
    # (Angles within rounding of +-pi may come out on either side: compare modulo 2 pi.)
    scaled = euler_from_quaternion([2.5 * c for c in q], seq)
    assert all(abs(math.remainder(a - b, 2 * math.pi)) <= 1e-15 for a, b in zip(scaled, out))


@SETTINGS
@given(sequence, raw_quaternion)
def test_quaternion_path_equals_matrix_path(seq, raw):
    q = unit(raw)
    R = Rotation.from_quat(list(q), scalar_first=True).as_matrix().tolist()
    from_q, margin_q, lock_q = euler_from_quaternion_with_margin(q, seq)
    from_m, margin_m, lock_m = euler_from_matrix_with_margin(R, seq)
    assert abs(from_q[1] - from_m[1]) < 1e-14
    assert abs(margin_q - margin_m) < 1e-14
    tol = 1e-14 / max(margin_q, 1e-300)
    if tol < 1e-6:
        assert all(wrapped(a - b) < tol for a, b in zip(from_q, from_m))
    assert distance(quaternion_from_euler(from_m, seq), q) <= REBUILD_TOL


def near_lock_quaternions(seq: str, n: int, rng) -> list:
    """Return n quaternions whose middle angle is 1e-16 ... 1e-1 rad from a singular value."""
    singular = singular_values(seq)
    margins = 10.0 ** rng.uniform(-16.0, -1.0, n)
    outer = rng.uniform(-PI, PI, (n, 2))
    picks = rng.integers(0, 2, n)
    return [quaternion_from_euler((t1, toward(singular[pick], margin), t3), seq)
            for (t1, t3), margin, pick in zip(outer.tolist(), margins.tolist(), picks.tolist())]


def matrices(Q: np.ndarray) -> list:
    """Return the rotation matrix, as nested lists, of each row of an (N, 4) array."""
    w, x, y, z = Q.T
    M = np.stack([
        1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)
    return M.reshape(len(Q), 3, 3).tolist()


def sweep(n: int, seed: int) -> float:
    """
    Return the worst round-trip error in every sequence, both paths.

    n uniformly random rotations plus n / 4 rotations near gimbal lock per sequence.
    """
    rng = np.random.default_rng(seed)
    Q = rng.standard_normal((n, 4))
    Q /= np.linalg.norm(Q, axis=1)[:, None]
    worst = 0.0
    for seq in SEQUENCES:
        Qs = np.concatenate([Q, np.array(near_lock_quaternions(seq, n // 4, rng))])
        quats = [Quaternion(*row) for row in Qs.tolist()]
        back_q = [quaternion_from_euler(euler_from_quaternion(q, seq), seq) for q in quats]
        back_m = [quaternion_from_euler(euler_from_matrix(R, seq), seq) for R in matrices(Qs)]
        worst = max(worst, float(np.max(distances(Qs, np.array(back_q)))),
                    float(np.max(distances(Qs, np.array(back_m)))))
    return worst


def test_accuracy_sweep():
    assert sweep(10_000, seed=7) <= REBUILD_TOL


@pytest.mark.long
def test_accuracy_sweep_1e5():
    assert sweep(100_000, seed=8) <= REBUILD_TOL


# -- gimbal lock ---------------------------------------------------------------------------

def matrix_inputs(angles, seq: str, q) -> list:
    """
    Return the matrix of a rotation computed three ways.

    From the angles (small entries then carry only relative rounding), from the quaternion
    (small entries carry absolute rounding ~eps, as in real data), and by scipy.
    """
    return [matrix_from_euler(angles, seq), matrices(np.array([q]))[0],
            Rotation.from_euler(seq, angles).as_matrix().tolist()]


def lock_first_angle(seq: str, t1: float, singular: float, t3: float) -> float:
    """Return the first angle of the lock rule table of the module docstring."""
    parsed = parse_sequence(seq)
    if parsed.proper:
        return t1 + t3 if singular == 0.0 else t1 - t3
    sign = parsed.parity * (1.0 if singular > 0.0 else -1.0)
    return t1 - sign * t3 if parsed.extrinsic else t1 + sign * t3


OUTER = [0.0, 0.3, -2.0, 2.9, PI, -PI, 0.5 * PI, 1.0, -1.0]


@pytest.mark.parametrize('seq', SEQUENCES)
def test_exact_gimbal_lock_same_in_both_paths(seq):
    for singular in singular_values(seq):
        for t1 in OUTER:
            for t3 in OUTER[::-1]:
                angles = (t1, singular, t3)
                q = quaternion_from_euler(angles, seq)
                from_q, margin_q, lock_q = euler_from_quaternion_with_margin(q, seq)
                assert lock_q and margin_q <= GIMBAL_LOCK_EPS, (angles, margin_q)
                assert from_q[2] == 0.0
                assert wrapped(from_q[0] - lock_first_angle(seq, t1, singular, t3)) < 1e-14
                assert abs(from_q[1] - singular) < 1e-15
                check_ranges(from_q, seq)
                assert distance(quaternion_from_euler(from_q, seq), q) <= REBUILD_TOL
                for R in matrix_inputs(angles, seq, q):
                    from_m, margin_m, lock_m = euler_from_matrix_with_margin(R, seq)
                    assert lock_m and margin_m <= GIMBAL_LOCK_EPS, (angles, margin_m)
                    assert from_m[2] == 0.0
                    assert wrapped(from_q[0] - from_m[0]) < 1e-14
                    assert abs(from_m[1] - singular) < 1e-15
                    check_ranges(from_m, seq)
                    assert distance(quaternion_from_euler(from_m, seq), q) <= REBUILD_TOL


def test_lock_rule_examples():
    # 'xyz' at pitch +pi/2: roll carries roll - yaw; 'ZYX': yaw carries yaw - roll.
    out = euler_from_quaternion(quaternion_from_euler((0.5, 0.5 * PI, 0.2), 'xyz'), 'xyz')
    assert out == pytest.approx((0.3, 0.5 * PI, 0.0), abs=1e-15)
    out = euler_from_matrix(matrix_from_euler((0.5, 0.5 * PI, 0.2), 'ZYX'), 'ZYX')
    assert out == pytest.approx((0.3, 0.5 * PI, 0.0), abs=1e-15)
    out = euler_from_quaternion(quaternion_from_euler((0.5, -0.5 * PI, 0.2), 'xyz'), 'xyz')
    assert out == pytest.approx((0.7, -0.5 * PI, 0.0), abs=1e-15)
    out = euler_from_matrix(matrix_from_euler((0.5, 0.0, 0.2), 'zyz'), 'zyz')
    assert out == pytest.approx((0.7, 0.0, 0.0), abs=1e-15)
    out = euler_from_quaternion(quaternion_from_euler((0.5, PI, 0.2), 'ZXZ'), 'ZXZ')
    assert out == pytest.approx((0.3, PI, 0.0), abs=1e-15)
    # Identity in a proper sequence: exactly at lock, all zero.
    assert euler_from_quaternion(Quaternion(1.0, 0.0, 0.0, 0.0), 'zxz') == (0.0, 0.0, 0.0)


@pytest.mark.parametrize('seq', SEQUENCES)
def test_near_gimbal_lock_rebuilds_exactly(seq):
    rng = np.random.default_rng(sum(map(ord, seq)))
    for singular in singular_values(seq):
        for margin in NEAR_MARGINS:
            for _ in range(6):
                t1, t3 = rng.uniform(-PI, PI, 2)
                angles = (float(t1), toward(singular, margin), float(t3))
                ref = Rotation.from_euler(seq, angles).as_quat(scalar_first=True)
                q = quaternion_from_euler(angles, seq)
                results = [euler_from_quaternion_with_margin(q, seq)] + [
                    euler_from_matrix_with_margin(R, seq)
                    for R in matrix_inputs(angles, seq, q)]
                for out, got, locked in results:
                    assert not locked
                    assert abs(got - margin) < 1e-15 + 1e-12 * margin
                    check_ranges(out, seq)
                    assert distance(quaternion_from_euler(out, seq), ref) <= REBUILD_TOL
                    if margin >= 1e-8:
                        # the split itself is determined to ~eps / margin
                        assert wrapped(out[0] - t1) < 1e-14 / margin
                        assert wrapped(out[2] - t3) < 1e-14 / margin
                    if margin >= 1e-12:
                        # scipy agrees on the middle angle (it zeroes the third within 1e-7)
                        assert abs(scipy_euler(q, seq)[1] - out[1]) < 1e-14


def test_scipy_near_lock_is_what_we_improve_on():
    # Sensitivity of the rebuild metric: scipy zeroes the third angle within 1e-7 of lock.
    angles = (0.4, 0.5 * PI - 1e-9, -1.3)
    q = quaternion_from_euler(angles, 'xyz')
    ours = distance(quaternion_from_euler(euler_from_quaternion(q), 'xyz'), q)
    theirs = distance(quaternion_from_euler(tuple(scipy_euler(q, 'xyz')), 'xyz'), q)
    assert ours <= REBUILD_TOL
    if theirs < 1e-12:
        pytest.skip('this scipy no longer zeroes the third angle near lock')
    assert theirs > 1e-10


# -- ranges --------------------------------------------------------------------------------

@pytest.mark.parametrize('first, third', [
    (-PI, -PI), (PI, PI), (-PI, 0.1), (3 * PI, -5 * PI)])
@pytest.mark.parametrize('seq', SEQUENCES)
def test_minus_pi_maps_to_pi(seq, first, third):
    middle = 0.5 if parse_sequence(seq).proper else 0.25
    angles = (first, middle, third)
    expected = [PI if abs(abs(a) % (2 * PI) - PI) < 1e-9 else a for a in angles]
    for out in (euler_from_quaternion(quaternion_from_euler(angles, seq), seq),
                euler_from_matrix(matrix_from_euler(angles, seq), seq)):
        check_ranges(out, seq)
        assert all(wrapped(a - b) < 1e-14 for a, b in zip(out, expected))


def test_signed_zero_matrices_give_plus_pi():
    # Exact matrices with signed zeros: atan2(-0.0, -1.0) = -pi must come out as +pi.
    rx_pi = ((1.0, 0.0, 0.0), (0.0, -1.0, -0.0), (0.0, -0.0, -1.0))
    assert euler_from_matrix(rx_pi, 'xyz') == (PI, 0.0, 0.0)
    assert euler_from_matrix(rx_pi, 'ZYX') == (0.0, 0.0, PI)


@SETTINGS
@given(sequence, st.tuples(big_angle, big_angle, big_angle))
def test_output_ranges(seq, angles):
    q = quaternion_from_euler(angles, seq)
    check_ranges(euler_from_quaternion(q, seq), seq)
    check_ranges(euler_from_matrix(matrix_from_euler(angles, seq), seq), seq)


def test_large_input_angles():
    mpmath = pytest.importorskip('mpmath')
    base = (0.3, -1.1, 2.0)
    turns = (1e6 * 2 * PI, -3e5 * 2 * PI, 77 * 2 * PI)
    big = tuple(a + t for a, t in zip(base, turns))
    # Reduce modulo the true 2 pi (the float 2 pi is off by 2.4e-16 per turn).
    with mpmath.workdps(40):
        reduced = tuple(float(mpmath.mpf(a) - 2 * mpmath.pi * mpmath.nint(
            mpmath.mpf(a) / (2 * mpmath.pi))) for a in big)
    assert distance(quaternion_from_euler(big, 'zyx'),
                    quaternion_from_euler(reduced, 'zyx')) < 1e-14
    assert euler_from_quaternion(quaternion_from_euler(big, 'zyx'), 'zyx') == pytest.approx(
        reduced, abs=1e-14)


# -- validation and unwrapping ---------------------------------------------------------------

def test_check_euler():
    assert check_euler((1, 2.5, np.float32(0.5))) == (1.0, 2.5, 0.5)
    assert all(type(a) is float for a in check_euler([1, 2, np.int64(3)]))


@pytest.mark.parametrize('bad, reason', [
    ((0.0, 0.0), 'shape'), ((0.0, 0.0, 0.0, 0.0), 'shape'), (None, 'shape'), ('abc', 'shape'),
    ((0.0, '1', 0.0), 'shape'), (1.0, 'shape'), ((0.0, 1j, 0.0), 'shape'),
    ((True, 0.0, 0.0), 'shape'), ((math.nan, False, 0.0), 'shape'),
    ((0.0, math.nan, 0.0), 'non_finite'), ((math.inf, 0.0, 0.0), 'non_finite')])
def test_check_euler_rejects(bad, reason):
    with pytest.raises(RotationError, match='Euler angles: 3 finite numbers') as info:
        check_euler(bad)
    assert info.value.reason == reason
    with pytest.raises(RotationError) as info:
        quaternion_from_euler(bad)
    assert info.value.reason == reason
    with pytest.raises(RotationError) as info:
        matrix_from_euler(bad, 'ZXZ')
    assert info.value.reason == reason


def test_unwrap_euler():
    assert unwrap_euler((PI - 0.1, 0.2, -PI + 0.1), (-PI + 0.05, 0.2, PI - 0.05)) == \
        pytest.approx((-PI - 0.1, 0.2, PI + 0.1), abs=1e-15)
    assert unwrap_euler((0.1, 0.2, 0.3), (0.0, 0.0, 4 * PI)) == pytest.approx(
        (0.1, 0.2, 0.3 + 4 * PI), abs=1e-14)
    assert unwrap_euler((0.1, 0.2, 0.3), (0.1, 0.2, 0.3)) == (0.1, 0.2, 0.3)
    with pytest.raises(RotationError, match='Euler angles') as info:
        unwrap_euler((0.0, 0.0, 0.0), (0.0, math.nan, 0.0))
    assert info.value.reason == 'non_finite'
    # same rotation
    out = unwrap_euler((3.0, 0.4, -3.0), (-3.0, 0.4, 3.0))
    assert distance(quaternion_from_euler(out), quaternion_from_euler((3.0, 0.4, -3.0))) < 1e-14
