"""
Tests of the Euler angles' Jacobian, covariance and rates, over both backends.

Each property test runs on the scalar functions of ``rot_convert.core.euler_uncertainty``
and on the numpy ones of ``rot_convert.core.batch.euler_uncertainty`` (the ``backend``
fixture), against independent references: central finite differences of scipy's
``as_euler`` for J, a Monte Carlo sample for the covariance, finite differences of the
angles of ``R exp(+-omega dt)`` for the rates. scipy is never imported by rot_convert.
"""

import math
import warnings

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import euler_uncertainty as eu
from rot_convert.core.batch import euler_uncertainty as beu
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import quaternion_from_euler
from rot_convert.core.euler import SEQUENCES
from rot_convert.core.report import Thresholds
from scipy.spatial.transform import Rotation

SETTINGS = settings(derandomize=True, max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.function_scoped_fixture])
#: Finite-difference step of the reference Jacobian and rates.
H = 1e-6
#: Away from lock: the references' error grows as h^2 / margin^3.
FAR = 0.05
#: Gimbal margins at and near lock, all within the default 1 degree warn margin.
NEAR_MARGINS = [0.0, 1e-300, 4e-16, 1e-12, 1e-6, 1e-3, math.radians(0.99)]


class Scalar:
    """The scalar functions, one row at a time, as lists of EulerResult."""

    name = 'scalar'

    @staticmethod
    def jacobian(qs, sequence, side, thresholds=Thresholds()):
        """Return the Jacobian of each quaternion."""
        return [eu.euler_jacobian(tuple(q), sequence, side, thresholds) for q in qs]

    @staticmethod
    def covariance(qs, covariances, sequence, side, thresholds=Thresholds()):
        """Return J Sigma J^T of each row."""
        return [eu.euler_covariance_from_rotation_covariance(
            tuple(q), tuple(s), sequence, side, thresholds) for q, s in zip(qs, covariances)]

    @staticmethod
    def stddev(qs, covariances, sequence, side):
        """Return the standard deviations of each row."""
        return [eu.euler_stddev_from_euler_covariance(result)
                for result in Scalar.covariance(qs, covariances, sequence, side)]

    @staticmethod
    def rates(qs, omegas, sequence, side='body'):
        """Return the Euler rates of each row."""
        return [eu.euler_rates_from_angular_velocity(tuple(q), tuple(w), sequence, side)
                for q, w in zip(qs, omegas)]


def _rows_of(batch: beu.BatchEulerResult, shape) -> list:
    """Return a batch result as scalar-like EulerResults (values None where undefined)."""
    out = []
    for index in range(len(batch)):
        values = batch.values[index]
        middle = batch.middle[index]
        if len(shape) == 2:
            values = tuple(tuple(row) for row in values.tolist())
            middle = tuple(middle.tolist())
        else:
            values = tuple(values.tolist())
            middle = float(middle)
        defined = bool(batch.defined[index])
        out.append(eu.EulerResult(values if defined else None, middle, batch.sequence,
                                  float(batch.margin[index]), '' if defined else 'near_lock'))
    return out


class Batch:
    """The numpy functions on all rows at once, returned as scalar-like rows."""

    name = 'batch'

    @staticmethod
    def jacobian(qs, sequence, side, thresholds=Thresholds()):
        """Return the Jacobian of each quaternion."""
        return _rows_of(beu.euler_jacobians(np.asarray(qs), sequence, side, thresholds), (3, 3))

    @staticmethod
    def covariance(qs, covariances, sequence, side, thresholds=Thresholds()):
        """Return J Sigma J^T of each row."""
        return _rows_of(beu.euler_covariances_from_rotation_covariances(
            np.asarray(qs), np.asarray(covariances), sequence, side, thresholds), (9,))

    @staticmethod
    def stddev(qs, covariances, sequence, side):
        """Return the standard deviations of each row."""
        return _rows_of(beu.euler_stddevs_from_euler_covariances(
            beu.euler_covariances_from_rotation_covariances(
                np.asarray(qs), np.asarray(covariances), sequence, side)), (3,))

    @staticmethod
    def rates(qs, omegas, sequence, side='body'):
        """Return the Euler rates of each row."""
        return _rows_of(beu.euler_rates_from_angular_velocities(
            np.asarray(qs), np.asarray(omegas), sequence, side), (3,))


@pytest.fixture(params=[Scalar, Batch], ids=['scalar', 'batch'])
def backend(request):
    """Run a test over both backends."""
    return request.param


# --------------------------------------------------------------------------- references

def wxyz(rotation: Rotation) -> tuple:
    """Return a scipy rotation's quaternion as w, x, y, z."""
    x, y, z, w = rotation.as_quat()
    return (w, x, y, z)


def angle_diff(a, b):
    """Return a - b of angles, each element wrapped to (-pi, pi]."""
    d = np.asarray(a) - np.asarray(b)
    return d - 2.0 * math.pi * np.round(d / (2.0 * math.pi))


def reference_jacobian(r0: Rotation, sequence: str, side: str) -> np.ndarray:
    """Return J by central differences of scipy's as_euler of exp(h e_k) R0 or R0 exp(h e_k)."""
    jacobian = np.zeros((3, 3))
    for k in range(3):
        step = np.zeros(3)
        step[k] = H
        plus, minus = Rotation.from_rotvec(step), Rotation.from_rotvec(-step)
        if side == 'world':
            up, down = plus * r0, minus * r0
        else:
            up, down = r0 * plus, r0 * minus
        jacobian[:, k] = angle_diff(up.as_euler(sequence), down.as_euler(sequence)) / (2 * H)
    return jacobian


def margin_of(r0: Rotation, sequence: str) -> float:
    """Return the gimbal margin of a rotation in a sequence (from scipy's angles)."""
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', UserWarning)   # scipy's gimbal lock warning
        middle = r0.as_euler(sequence)[1]
    if parse_sequence(sequence).proper:
        return min(middle, math.pi - middle)
    return math.pi / 2 - abs(middle)


def unit(values) -> Rotation:
    """Return the rotation of a raw quaternion (w, x, y, z)."""
    w, x, y, z = values
    return Rotation.from_quat([x, y, z, w])


component = st.floats(-1.0, 1.0, allow_nan=False)
raw_quaternion = st.tuples(component, component, component, component).filter(
    lambda q: math.fsum(c * c for c in q) > 0.01)
matrix_entries = st.lists(component, min_size=9, max_size=9)
scale_exponent = st.floats(-8.0, 2.0)


def spd(entries, exponent) -> np.ndarray:
    """Return a symmetric positive definite 3x3 matrix A A^T + 1e-3 I, scaled by 10^exponent."""
    a = np.array(entries).reshape(3, 3)
    return (a @ a.T + 1e-3 * np.eye(3)) * 10.0 ** exponent


def assert_close_covariance(got, expected, tolerance):
    """Assert covariances agree to ``tolerance`` relative to sqrt(S_ii S_jj) of each entry."""
    got = np.asarray(got).reshape(3, 3)
    expected = np.asarray(expected).reshape(3, 3)
    scale = np.sqrt(np.outer(np.diag(expected), np.diag(expected)))
    assert (np.abs(got - expected) <= tolerance * scale + 1e-300).all(), (got, expected)


# --------------------------------------------------------------------------- the Jacobian

@pytest.mark.parametrize('side', eu.SIDES)
@pytest.mark.parametrize('sequence', SEQUENCES)
def test_jacobian_matches_finite_differences_of_scipy(backend, sequence, side):
    """J is d(angles)/d(delta) of scipy's as_euler, in every sequence and on both sides."""
    rotations = Rotation.random(40, random_state=len(sequence) + SEQUENCES.index(sequence))
    rotations = [r for r in rotations if margin_of(r, sequence) > FAR]
    results = backend.jacobian([wxyz(r) for r in rotations], sequence, side)
    for rotation, result in zip(rotations, results):
        assert result.defined and result.reason == ''
        expected = reference_jacobian(rotation, sequence, side)
        np.testing.assert_allclose(np.array(result.values), expected, rtol=0, atol=1e-7 * (
            1.0 + np.abs(expected).max()))
        assert result.middle == result.values[1]
        assert result.sequence == parse_sequence(sequence).name


@SETTINGS
@given(raw_quaternion, matrix_entries, scale_exponent, st.sampled_from(SEQUENCES),
       st.sampled_from(eu.SIDES))
def test_covariance_is_j_sigma_jt_of_the_finite_difference_jacobian(
        backend, q, entries, exponent, sequence, side):
    """Sigma_euler = J Sigma J^T to 1e-6 relative, J by finite differences of scipy."""
    rotation = unit(q)
    if margin_of(rotation, sequence) <= FAR:
        return
    sigma = spd(entries, exponent)
    [result] = backend.covariance([wxyz(rotation)], [sigma.reshape(9)], sequence, side)
    jacobian = reference_jacobian(rotation, sequence, side)
    assert result.defined
    assert_close_covariance(result.values, jacobian @ sigma @ jacobian.T, 1e-6)
    values = np.asarray(result.values).reshape(3, 3)
    assert (values == values.T).all()
    assert result.middle == values[1, 1]
    [stddev] = backend.stddev([wxyz(rotation)], [sigma.reshape(9)], sequence, side)
    assert stddev.values == pytest.approx(np.sqrt(np.diag(values)), rel=1e-15)


MONTE_CARLO_CASES = [
    ('xyz', 'world', (0.3, 0.6, -2.0), np.diag([1e-4, 4e-4, 9e-4])),
    ('ZYX', 'body', (1.0, -0.9, 0.4), [[4e-4, 1e-4, 0.0], [1e-4, 2e-4, -5e-5],
                                       [0.0, -5e-5, 1e-4]]),
    ('zxz', 'world', (2.5, 1.2, -0.7), [[1e-4, 0.0, 3e-5], [0.0, 1e-4, 0.0],
                                        [3e-5, 0.0, 2e-4]]),
    ('YXY', 'body', (-1.5, 0.4, 3.0), np.diag([2e-4, 1e-4, 1e-4])),
]


@pytest.mark.parametrize('sequence, side, angles, sigma', MONTE_CARLO_CASES)
def test_covariance_agrees_with_a_monte_carlo_sample(backend, sequence, side, angles, sigma):
    """The sample covariance of the angles of perturbed rotations agrees to its error."""
    sigma = np.asarray(sigma, dtype=float)
    q0 = quaternion_from_euler(angles, sequence)
    r0 = unit(q0)
    rng = np.random.default_rng(7)
    n = 40000
    delta = Rotation.from_rotvec(rng.multivariate_normal(np.zeros(3), sigma, n))
    samples = (delta * r0) if side == 'world' else (r0 * delta)
    offsets = angle_diff(samples.as_euler(sequence), r0.as_euler(sequence))
    sample = np.cov(offsets, rowvar=False)
    [result] = backend.covariance([q0], [sigma.reshape(9)], sequence, side)
    expected = np.asarray(result.values).reshape(3, 3)
    # Standard error of a sample covariance entry: sqrt((S_ii S_jj + S_ij^2) / n).
    error = np.sqrt((np.outer(np.diag(expected), np.diag(expected)) + expected ** 2) / n)
    assert (np.abs(sample - expected) <= 5.0 * error).all(), (sample, expected)


# --------------------------------------------------------------------------- rates

@pytest.mark.parametrize('side', eu.SIDES)
@pytest.mark.parametrize('sequence', SEQUENCES)
def test_rates_match_finite_differences_of_the_angles(backend, sequence, side):
    """Euler rates = d(angles)/dt of R exp(+-omega dt) (body) or exp(+-omega dt) R (world)."""
    rng = np.random.default_rng(SEQUENCES.index(sequence))
    rotations = [r for r in Rotation.random(30, random_state=rng)
                 if margin_of(r, sequence) > FAR]
    omegas = rng.normal(0.0, 2.0, (len(rotations), 3))
    results = backend.rates([wxyz(r) for r in rotations], omegas, sequence, side)
    dt = 1e-6
    for rotation, omega, result in zip(rotations, omegas, results):
        step = Rotation.from_rotvec(omega * dt)
        if side == 'body':
            up, down = rotation * step, rotation * step.inv()
        else:
            up, down = step * rotation, step.inv() * rotation
        expected = angle_diff(up.as_euler(sequence), down.as_euler(sequence)) / (2 * dt)
        assert result.defined
        np.testing.assert_allclose(result.values, expected, rtol=0,
                                   atol=1e-6 * (1.0 + np.abs(expected).max()))
        assert result.middle == result.values[1]


def test_level_xyz_rates_are_the_body_rates(backend):
    """At zero roll and pitch the xyz Euler rates equal the body rates, at any yaw."""
    rng = np.random.default_rng(3)
    yaws = rng.uniform(-math.pi, math.pi, 20)
    qs = [quaternion_from_euler((0.0, 0.0, yaw), 'xyz') for yaw in yaws]
    omegas = rng.normal(0.0, 1.0, (20, 3))
    for omega, result in zip(omegas, backend.rates(qs, omegas, 'xyz')):
        assert result.values == pytest.approx(tuple(omega), abs=1e-15)


def test_worked_xyz_rates_at_pitch_30_degrees(backend):
    """Roll 0, pitch 30 deg, omega (0, 0, 0.1): rates 0.1 tan 30, 0, 0.1 / cos 30 rad/s."""
    q = quaternion_from_euler((0.0, math.radians(30.0), 0.7), 'xyz')
    [result] = backend.rates([q], [(0.0, 0.0, 0.1)], 'rpy')
    assert result.values == pytest.approx((0.057735, 0.0, 0.115470), abs=5e-7)
    assert result.values == pytest.approx(
        (0.1 * math.tan(math.radians(30)), 0.0, 0.1 / math.cos(math.radians(30))), abs=1e-15)
    assert result.sequence == 'xyz'


def test_world_side_yaw_variance_does_not_leak_into_roll_and_pitch(backend):
    """A huge variance about the world z axis (yaw unknown) leaves xyz roll and pitch alone."""
    q = quaternion_from_euler((0.4, -0.6, 2.0), 'xyz')
    sigma = (1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e6)
    [result] = backend.covariance([q], [sigma], 'xyz', 'world')
    values = np.asarray(result.values).reshape(3, 3)
    assert values[0, 0] < 1e-3 and values[1, 1] == pytest.approx(1e-4, rel=1e-12)
    assert values[2, 2] > 1e6


# --------------------------------------------------------------------------- near lock

def lock_quaternion(sequence: str, margin: float, high: bool, rng) -> tuple:
    """Return a quaternion whose middle angle in ``sequence`` is ``margin`` from lock."""
    t1, t3 = rng.uniform(-math.pi, math.pi, 2)
    if parse_sequence(sequence).proper:
        middle = math.pi - margin if high else margin
    else:
        middle = (math.pi / 2 - margin) * (1.0 if high else -1.0)
    return quaternion_from_euler((t1, middle, t3), sequence)


def assert_finite(value) -> None:
    """Assert a (nested) figure holds finite floats only."""
    assert np.isfinite(np.asarray(value, dtype=float)).all(), value


@pytest.mark.parametrize('sequence', SEQUENCES)
def test_near_lock_is_flagged_finite_and_keeps_the_middle(backend, sequence):
    """Within the warn margin: values None, reason near_lock, finite middle; never NaN."""
    rng = np.random.default_rng(SEQUENCES.index(sequence))
    qs = [lock_quaternion(sequence, margin, high, rng)
          for margin in NEAR_MARGINS for high in (False, True)]
    sigma = spd(rng.uniform(-1.0, 1.0, 9), -4).reshape(9)
    omegas = rng.normal(0.0, 1.0, (len(qs), 3))
    largest = np.linalg.eigvalsh(sigma.reshape(3, 3)).max()
    for side in eu.SIDES:
        results = (backend.jacobian(qs, sequence, side)
                   + backend.covariance(qs, [sigma] * len(qs), sequence, side)
                   + backend.stddev(qs, [sigma] * len(qs), sequence, side)
                   + backend.rates(qs, omegas, sequence, side))
        for result in results:
            assert not result.defined and result.values is None
            assert result.reason == eu.NEAR_LOCK and result.sequence == sequence
            assert 0.0 <= result.margin < math.radians(1.0)
            assert_finite(result.middle)
        for result in backend.jacobian(qs, sequence, side):
            assert math.fsum(c * c for c in result.middle) == pytest.approx(1.0, abs=1e-15)
        for result in backend.covariance(qs, [sigma] * len(qs), sequence, side):
            assert 0.0 <= result.middle <= largest * (1 + 1e-12)
        for omega, result in zip(omegas, backend.rates(qs, omegas, sequence, side)):
            assert abs(result.middle) <= np.linalg.norm(omega) * (1 + 1e-12)


def test_middle_near_lock_is_that_of_the_full_result_just_outside(backend):
    """The middle figure is continuous across the warn margin; the rest appears outside it."""
    q_in, q_out = (quaternion_from_euler((0.3, math.pi / 2 - m, -1.1), 'xyz')
                   for m in (math.radians(1.0) * (1 - 1e-9), math.radians(1.0) * (1 + 1e-9)))
    sigma = (1e-4, 2e-5, 0.0, 2e-5, 2e-4, 1e-5, 0.0, 1e-5, 3e-4)
    inside, outside = backend.covariance([q_in, q_out], [sigma] * 2, 'xyz', 'body')
    assert not inside.defined and outside.defined
    assert_finite(outside.values)
    assert inside.middle == pytest.approx(outside.middle, rel=1e-6)


def test_near_lock_follows_the_warn_margin_of_the_thresholds(backend):
    """gimbal_warn_margin sets where the first and third angle's figures stop."""
    q = quaternion_from_euler((0.3, math.pi / 2 - 0.05, -1.1), 'xyz')
    [default] = backend.jacobian([q], 'xyz', 'world')
    [wide] = backend.jacobian([q], 'xyz', 'world', Thresholds(gimbal_warn_margin=0.1))
    [narrow] = backend.jacobian([q], 'xyz', 'world', Thresholds(gimbal_warn_margin=0.0))
    assert default.defined and narrow.defined and not wide.defined
    assert wide.middle == pytest.approx(default.middle, abs=1e-15)


def test_a_zero_warn_margin_still_never_divides_by_zero(backend):
    """With no warn margin, exact lock is still flagged, and the rest is finite."""
    thresholds = Thresholds(gimbal_warn_margin=0.0)
    for sequence in ('xyz', 'ZXZ'):
        rng = np.random.default_rng(5)
        qs = [lock_quaternion(sequence, m, high, rng) for m in (0.0, 1e-10) for high in (0, 1)]
        for result in backend.jacobian(qs, sequence, 'body', thresholds):
            assert_finite(result.middle)
            if result.defined:
                assert_finite(result.values)
        assert not backend.jacobian(qs[:1], sequence, 'body', thresholds)[0].defined


# --------------------------------------------------------------------------- REP 145, errors

@pytest.mark.parametrize('covariance, state', [
    ((-1.0,) + (0.0,) * 8, 'not_present'),
    ((-1.0, math.nan, 5.0, math.inf, -3.0, 0.0, 0.0, 0.0, 0.0), 'not_present'),
    ((0.0,) * 9, 'unknown'),
    ((-0.0,) + (0.0,) * 8, 'unknown'),
    ((1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4), 'usable'),
    ((0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1e6), 'usable'),
    ([-0.5] + [0] * 8, 'usable'),
])
def test_covariance_state_reads_rep_145(covariance, state):
    """-1 in [0] is not present, all zeros unknown; anything else is to be validated."""
    assert eu.covariance_state(covariance) == state
    assert state in eu.COVARIANCE_STATES


@pytest.mark.parametrize('covariance, match', [
    ((-1.0,) + (0.0,) * 8, 'not present'),
    ((0.0,) * 9, 'unknown'),
])
def test_rep_145_covariances_are_not_propagated(backend, covariance, match):
    """A not-present or unknown covariance raises reason 'covariance', never zeros or NaN."""
    with pytest.raises(RotationError, match=match) as info:
        backend.covariance([(1.0, 0.0, 0.0, 0.0)], [covariance], 'xyz', 'world')
    assert info.value.reason == eu.NOT_A_COVARIANCE


BAD_COVARIANCES = [
    ((1.0,) * 8, 'shape', r'9 finite numbers.*got 8 values'),
    ((1e-4, 0, 0, 0, 1e-4, 0, 0, 0, math.nan), 'non_finite', '9 finite numbers'),
    ((1e-4, 0, 0, 0, 1e-4, 0, 0, 0, math.inf), 'non_finite', '9 finite numbers'),
    ((1e-4, 0, 0, 0, -1e-4, 0, 0, 0, 1e-4), 'covariance', 'negative'),
    ((1.0, 0.5, 0, 0.4, 1.0, 0, 0, 0, 1.0), 'covariance', 'not symmetric'),
    ((1.0, 1.5, 0, 1.5, 1.0, 0, 0, 0, 1.0), 'covariance', 'correlation above 1'),
    ((0.0, 1e-9, 0, 1e-9, 1.0, 0, 0, 0, 1.0), 'covariance', 'correlation above 1'),
    ((1.0, -0.6, -0.6, -0.6, 1.0, -0.6, -0.6, -0.6, 1.0), 'covariance', 'determinant'),
]


@pytest.mark.parametrize('covariance, reason, match', BAD_COVARIANCES)
def test_bad_covariances_raise_naming_the_problem(covariance, reason, match):
    """check_rotation_covariance names the expected form and what it got."""
    with pytest.raises(RotationError, match=match) as info:
        eu.check_rotation_covariance(covariance)
    assert info.value.reason == reason


@pytest.mark.parametrize('covariance, reason, match', BAD_COVARIANCES[1:])
def test_batch_reports_the_first_bad_covariance_row(covariance, reason, match):
    """The batch path raises the scalar error of the first bad row, prefixed 'row i:'."""
    good = (1e-4, 0.0, 0.0, 0.0, 1e-4, 0.0, 0.0, 0.0, 1e-4)
    with pytest.raises(RotationError, match=f'^row 1: .*{match}') as info:
        beu.euler_covariances_from_rotation_covariances(
            np.tile([1.0, 0.0, 0.0, 0.0], (3, 1)), np.array([good, covariance, covariance]))
    assert info.value.reason == reason


def test_singular_and_rounding_covariances_are_accepted():
    """A rank-1 covariance and one asymmetric by rounding pass; the symmetric part is used."""
    assert eu.check_rotation_covariance((1, 1, 0, 1, 1, 0, 0, 0, 0)) == (
        1.0, 1.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0)
    s = eu.check_rotation_covariance((1.0, 0.3, 0, 0.3 * (1 + 1e-12), 1.0, 0, 0, 0, 1.0))
    assert s[1] == s[3]
    for scale in (1e-200, 1e200):
        correlated = tuple(scale * c for c in (1.0, 0.5, 0.0, 0.5, 1.0, 0.5, 0.0, 0.5, 1.0))
        assert eu.check_rotation_covariance(correlated) == correlated


def test_bad_arguments_raise(backend):
    """A bad side, sequence, quaternion or angular velocity raises with its reason."""
    q = [(1.0, 0.0, 0.0, 0.0)]
    with pytest.raises(RotationError, match="one of 'world', 'body', got 'left'") as info:
        backend.jacobian(q, 'xyz', 'left')
    assert info.value.reason == 'option'
    with pytest.raises(RotationError, match='Euler sequence') as info:
        backend.rates(q, [(0.0, 0.0, 1.0)], 'xyy')
    assert info.value.reason == 'sequence'
    with pytest.raises(RotationError, match='quaternion') as info:
        backend.jacobian([(0.0, 0.0, 0.0, 0.0)], 'xyz', 'world')
    assert info.value.reason == 'zero_norm'
    with pytest.raises(RotationError, match='angular velocit') as info:
        backend.rates(q, [(0.0, math.nan, 1.0)], 'xyz')
    assert info.value.reason == 'non_finite'


def test_scalar_angular_velocity_must_be_three_numbers():
    """A wrong length or element type of omega is a 'shape' error naming the form."""
    for omega in ((1.0, 2.0), (1.0, 2.0, '3'), None):
        with pytest.raises(RotationError, match='angular velocity: 3 finite numbers') as info:
            eu.euler_rates_from_angular_velocity((1.0, 0.0, 0.0, 0.0), omega)
        assert info.value.reason == 'shape'


def test_overflow_raises_instead_of_returning_infinity(backend):
    """A result too large for a float raises 'non_finite'; nothing infinite is returned."""
    q = [quaternion_from_euler((0.3, 1.2, 0.1), 'xyz')]
    with pytest.raises(RotationError, match='overflows') as info:
        backend.rates(q, [(1e308, 1e308, 1e308)], 'xyz')
    assert info.value.reason == 'non_finite'
    with pytest.raises(RotationError, match='overflows'):
        backend.covariance(q, [(1e308, 0, 0, 0, 1e308, 0, 0, 0, 1e308)], 'xyz', 'world')


def test_batch_rows_must_match():
    """Covariances or angular velocities of another N than the quaternions raise 'shape'."""
    with pytest.raises(RotationError, match='as many covariances as quaternions'):
        beu.euler_covariances_from_rotation_covariances(
            np.tile([1.0, 0.0, 0.0, 0.0], (2, 1)), np.tile(np.eye(3).reshape(9), (3, 1)))
    with pytest.raises(RotationError, match=r'shape \(N, 3\)'):
        beu.euler_rates_from_angular_velocities(np.tile([1.0, 0.0, 0.0, 0.0], (2, 1)),
                                                np.zeros((2, 4)))


# --------------------------------------------------------------------------- equivalence

@pytest.mark.parametrize('side', eu.SIDES)
@pytest.mark.parametrize('sequence', ['xyz', 'ZYX', 'yxz', 'XZY', 'zxz', 'YXY', 'xzx', 'ZYZ'])
def test_batch_agrees_with_scalar_row_by_row(sequence, side):
    """Both backends give the same figures, flags and margins, near lock included."""
    rng = np.random.default_rng(11)
    qs = [wxyz(r) for r in Rotation.random(50, random_state=rng)]
    qs += [lock_quaternion(sequence, m, h, rng) for m in NEAR_MARGINS for h in (0, 1)]
    qs += [lock_quaternion(sequence, math.radians(1.0) * (1 + 1e-6), 1, rng)]
    sigmas = [spd(rng.uniform(-1, 1, 9), -3).reshape(9) for _ in qs]
    omegas = rng.normal(0.0, 1.0, (len(qs), 3))
    for method, args in (('jacobian', ()), ('covariance', (sigmas,)),
                         ('stddev', (sigmas,)), ('rates', (omegas,))):
        scalar = getattr(Scalar, method)(qs, *args, sequence, side)
        batch = getattr(Batch, method)(qs, *args, sequence, side)
        for one, other in zip(scalar, batch):
            assert (one.sequence, one.reason) == (other.sequence, other.reason)
            assert other.margin == pytest.approx(one.margin, rel=1e-15, abs=1e-300)
            assert np.asarray(other.middle) == pytest.approx(
                np.asarray(one.middle), rel=1e-13, abs=1e-300)
            if one.defined:
                np.testing.assert_allclose(np.asarray(other.values), np.asarray(one.values),
                                           rtol=1e-12, atol=1e-15)


def test_batch_keeps_only_the_middle_in_undefined_rows():
    """A near-lock row of the batch holds its middle figure and zeros, never NaN."""
    q = np.array([quaternion_from_euler((0.3, math.pi / 2, -1.1), 'xyz')])
    sigma = np.array([[1e-4, 0, 0, 0, 2e-4, 0, 0, 0, 3e-4]])
    result = beu.euler_covariances_from_rotation_covariances(q, sigma, 'xyz', 'world')
    assert not result.defined[0]
    expected = np.zeros(9)
    expected[4] = result.middle[0]
    assert (result.values[0] == expected).all() and result.middle[0] > 0.0
    rates = beu.euler_rates_from_angular_velocities(q, np.array([[1.0, 2.0, 3.0]]), 'xyz')
    assert rates.values[0, 0] == 0.0 and rates.values[0, 2] == 0.0
    assert rates.values[0, 1] == rates.middle[0] != 0.0


def test_batch_of_no_rows_gives_empty_figures():
    """N = 0 is a valid batch: every figure has 0 rows and its usual row shape."""
    none = np.zeros((0, 4))
    covariances = beu.euler_covariances_from_rotation_covariances(none, np.zeros((0, 9)))
    assert covariances.values.shape == (0, 9) and len(covariances) == 0
    assert beu.euler_stddevs_from_euler_covariances(covariances).values.shape == (0, 3)
    assert beu.euler_jacobians(none).values.shape == (0, 3, 3)
    assert beu.euler_rates_from_angular_velocities(none, np.zeros((0, 3))).values.shape == (0, 3)


def test_the_rows_kept_between_two_calls_are_never_of_another_orientation() -> None:
    """The last rows are given again only for the very same tuple, never a changed one."""
    from rot_convert.core.euler_uncertainty import euler_rates_from_angular_velocity as rates
    from rot_convert.core.quaternion import Quaternion
    omega = (0.1, 0.2, 0.3)
    q = [0.9, 0.1, 0.2, 0.3]                 # a list a caller changes in place
    first = rates(q, omega, 'xyz', 'body').values
    q[3] = -0.3
    assert rates(q, omega, 'xyz', 'body').values != first
    assert rates(tuple(q), omega, 'xyz', 'body').values == rates(
        list(q), omega, 'xyz', 'body').values
    same = Quaternion(1.0, 0.0, 0.0, 0.0)
    flipped = Quaternion(1.0, -0.0, 0.0, 0.0)
    sigma = (1e-4, 0, 0, 0, 1e-4, 0, 0, 0, 1e-4)
    a = eu.euler_covariance_from_rotation_covariance(same, sigma, 'xyz', 'body')
    b = eu.euler_covariance_from_rotation_covariance(flipped, sigma, 'xyz', 'body')
    assert a.values == b.values
    turned = Quaternion(0.9, 0.1, 0.2, 0.3)
    assert rates(turned, omega, 'xyz', 'world').values != rates(turned, omega, 'xyz',
                                                                'body').values
