"""
Hold the whole-message frame corrections (positions, twists, 6x6 covariances) to scipy.

The reference is test_frames.py's: scipy rotations built from the axes in words, W the
input world -> ENU and A = M F the input body -> output body. Positions are taken by W, body
vectors (twists, the magnetic field) by A, a pose covariance by blockdiag(W, W) and a twist
covariance by blockdiag(A, A), each as T S T^T. The physical cases say in their names what
a user checks with a vehicle in front of them.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import batch
from rot_convert.core import frames
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import matrix_multiply
from rot_convert.core.matrix import matrix_transpose
from scipy.linalg import block_diag
from scipy.spatial.transform import Rotation
from test_frames import COMBINATIONS
from test_frames import reference

TOL = 1e-12

#: The settings every test runs: a PX4 vehicle, a NWU IMU and an FRD IMU mounted at an angle.
SETTINGS = [('ned', 'frd', (0.0, 0.0, 0.0)), ('nwu', 'flu', (0.0, 0.0, 0.0)),
            ('enu', 'frd', (30.0, -20.0, 45.0))]
#: mavros PR #1998's covariance, symmetric and positive definite.
MAVROS_P = np.array([[0.1, 0.2, 0.3], [0.2, 0.4, 0.5], [0.3, 0.5, 0.6]])
#: A half turn about x, by hand: FRD -> FLU.
FLIP = np.diag([1.0, -1.0, -1.0])


def matrices(world: str, body: str, mounting) -> tuple:
    """Return scipy's W and A of a setting as 3x3 arrays."""
    w, a = reference(world, body, mounting)
    return w.as_matrix(), a.as_matrix()


def spd(rng, n: int) -> np.ndarray:
    """Return a random symmetric positive semi-definite n x n matrix."""
    root = rng.normal(size=(n, n))
    return root @ root.T


def flat(matrix: np.ndarray) -> tuple:
    """Return a square matrix as a row-major tuple of floats, as a message carries it."""
    return tuple(matrix.reshape(-1).tolist())


def square(values, n: int) -> np.ndarray:
    """Return n * n row-major numbers as an n x n array."""
    assert len(values) == n * n
    return np.array(values, dtype=float).reshape(n, n)


def negative_zeros(values) -> list:
    """Return the indices of the -0.0 entries of a flat result."""
    return [i for i, v in enumerate(values) if v == 0.0 and math.copysign(1.0, v) < 0.0]


def assert_symmetric_psd(matrix: np.ndarray) -> None:
    """Assert a covariance is symmetric and positive semi-definite, both to rounding."""
    scale = max(1.0, float(np.abs(matrix).max()))
    assert np.abs(matrix - matrix.T).max() <= 1e-15 * scale * len(matrix)
    assert np.linalg.eigvalsh(0.5 * (matrix + matrix.T)).min() >= -1e-14 * scale


# --------------------------------------------------------------------------- against scipy

@pytest.mark.parametrize('world, body, mounting', SETTINGS)
def test_positions_twists_and_covariances_match_scipy(world, body, mounting):
    rng = np.random.default_rng(sum(map(ord, world + body)))
    correction = frames.frame_correction(world, body, mounting)
    w, a = matrices(world, body, mounting)
    t_pose, t_twist = block_diag(w, w), block_diag(a, a)
    for _ in range(50):
        p, v = rng.normal(scale=100.0, size=3), rng.normal(size=3)
        assert np.abs(np.array(frames.output_position_from_input(correction, tuple(p)))
                      - w @ p).max() <= TOL * 100.0
        assert np.abs(np.array(frames.output_vector_from_input(correction, tuple(v)))
                      - a @ v).max() <= TOL
        # Symmetric PSD and asymmetric covariances alike: rotated as given.
        for sigma in (spd(rng, 6), rng.normal(size=(6, 6))):
            pose = frames.output_pose_covariance_from_input(correction, flat(sigma))
            twist = frames.output_twist_covariance_from_input(correction, flat(sigma))
            assert np.abs(square(pose, 6) - t_pose @ sigma @ t_pose.T).max() <= TOL * 10
            assert np.abs(square(twist, 6) - t_twist @ sigma @ t_twist.T).max() <= TOL * 10


@pytest.mark.parametrize('world, body', COMBINATIONS)
def test_every_frame_combination_and_mounting_matches_scipy(world, body):
    rng = np.random.default_rng(sum(map(ord, body + world)) + 7)
    mountings = [(0.0, 0.0, 0.0), (180.0, 0.0, 0.0), (0.0, 90.0, -90.0)]
    for mounting in mountings + [tuple(row) for row in rng.uniform(-360.0, 360.0, (6, 3))]:
        correction = frames.frame_correction(world, body, mounting)
        w, a = matrices(world, body, mounting)
        p, sigma = rng.normal(size=3), spd(rng, 6)
        got = frames.output_position_from_input(correction, tuple(p))
        assert np.abs(np.array(got) - w @ p).max() <= TOL
        t = block_diag(w, w)
        got = frames.output_pose_covariance_from_input(correction, flat(sigma))
        assert np.abs(square(got, 6) - t @ sigma @ t.T).max() <= TOL * 10
        t = block_diag(a, a)
        got = frames.output_twist_covariance_from_input(correction, flat(sigma))
        assert np.abs(square(got, 6) - t @ sigma @ t.T).max() <= TOL * 10


finite = st.floats(-1e3, 1e3, allow_nan=False)
unit_rows = st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4).filter(
    lambda q: 0.1 < math.hypot(*q))


@settings(max_examples=200, deadline=None)
@given(setting=st.sampled_from(SETTINGS), q=unit_rows, p=st.tuples(finite, finite, finite),
       root=st.lists(finite, min_size=36, max_size=36))
def test_hypothesis_whole_message_matches_scipy(setting, q, p, root):
    # A random orientation becomes a random mounting; the covariance is root root^T.
    world, body, _ = setting
    mounting = tuple(Rotation.from_quat(q).as_euler('xyz', degrees=True))
    correction = frames.frame_correction(world, body, mounting)
    w, a = matrices(world, body, mounting)
    root = np.array(root).reshape(6, 6)
    sigma = root @ root.T
    scale = 1.0 + float(np.abs(sigma).max())
    got = frames.output_position_from_input(correction, p)
    assert np.abs(np.array(got) - w @ np.array(p)).max() <= TOL * 1e3
    assert np.abs(np.array(frames.output_vector_from_input(correction, p))
                  - a @ np.array(p)).max() <= TOL * 1e3
    for function, r in ((frames.output_pose_covariance_from_input, w),
                        (frames.output_twist_covariance_from_input, a)):
        t = block_diag(r, r)
        got = square(function(correction, flat(sigma)), 6)
        assert np.abs(got - t @ sigma @ t.T).max() <= TOL * scale
        assert_symmetric_psd(got)
        assert not negative_zeros(got.reshape(-1))


# --------------------------------------------------------------------------- covariances

def test_mavros_example_is_symmetric_and_r_p_rt_with_the_spectrum_of_p():
    # A half turn about x: an FRD body, or an upside-down FLU sensor. P is symmetric but not
    # positive semi-definite (an eigenvalue is about -0.052): a rotation keeps its spectrum,
    # so the result is as PSD as its input; P + 0.06 I is PSD and stays so.
    r = Rotation.from_euler('x', 180.0, degrees=True).as_matrix()
    assert np.linalg.eigvalsh(MAVROS_P).min() == pytest.approx(-0.0516, abs=1e-4)
    for p in (MAVROS_P, MAVROS_P + 0.06 * np.eye(3)):
        expected = r @ p @ r.T
        assert not np.allclose(p @ r, expected)     # mavros' old C R is another matrix
        for correction in (frames.frame_correction('enu', 'frd'),
                           frames.frame_correction('enu', 'flu', (180.0, 0.0, 0.0))):
            got = square(frames.output_covariance_from_input(correction, flat(p)), 3)
            assert np.abs(got - expected).max() <= 1e-15
            assert np.array_equal(got, FLIP @ p @ FLIP)     # a signed permutation: exact
            assert np.array_equal(got, got.T)
            assert np.allclose(np.linalg.eigvalsh(got), np.linalg.eigvalsh(p), atol=1e-15)
            six = frames.output_twist_covariance_from_input(
                correction, flat(block_diag(p, 2.0 * p)))
            assert np.abs(square(six, 6) - block_diag(expected, 2.0 * expected)).max() <= 1e-15
            assert np.array_equal(square(six, 6), square(six, 6).T)
        if p is not MAVROS_P:
            assert_symmetric_psd(got)


@pytest.mark.parametrize('world, body, mounting', SETTINGS)
def test_a_symmetric_6x6_stays_symmetric_and_psd(world, body, mounting):
    rng = np.random.default_rng(len(world) + len(body) + int(mounting[0]))
    correction = frames.frame_correction(world, body, mounting)
    for _ in range(50):
        # Rank-deficient too: a PSD matrix with zero eigenvalues must not turn negative.
        root = rng.normal(size=(6, int(rng.integers(1, 7))))
        sigma = root @ root.T
        for function in (frames.output_pose_covariance_from_input,
                         frames.output_twist_covariance_from_input):
            assert_symmetric_psd(square(function(correction, flat(sigma)), 6))


@pytest.mark.parametrize('world, body, mounting', SETTINGS)
def test_signed_permutations_are_exact(world, body, mounting):
    # NED, NWU and FRD are reorderings with sign changes: no rounding, and an infinite
    # variance stays infinite where it belongs (no 0 * inf).
    correction = frames.frame_correction(world, body, mounting)
    w, a = matrices(world, body, mounting)
    sigma = np.random.default_rng(3).normal(size=(6, 6))
    sigma[4, 4] = math.inf
    for function, r, exact in ((frames.output_pose_covariance_from_input, w,
                                correction.pose_covariance_reordering is not None),
                               (frames.output_twist_covariance_from_input, a,
                                correction.twist_covariance_reordering is not None)):
        got = square(function(correction, flat(sigma)), 6)
        if not exact:
            continue
        r = np.round(r)
        finite_sigma = np.where(np.isinf(sigma), 7.0, sigma)
        t = block_diag(r, r)
        expected = t @ finite_sigma @ t.T
        k = int(np.argmax(np.abs(t[:, 4])))     # where the variance of element 4 goes
        assert got[k, k] == math.inf
        got[k, k] = expected[k, k]
        assert np.array_equal(got, expected)
    assert (correction.twist_covariance_reordering is None) == (mounting == (30.0, -20.0, 45.0))
    assert correction.pose_covariance_reordering is not None


@pytest.mark.parametrize('world, body, mounting', SETTINGS)
def test_zeros_stay_zeros_and_no_negative_zero(world, body, mounting):
    # What a rotation computes has no -0.0 (an identity returns its input object as given).
    correction = frames.frame_correction(world, body, mounting)
    rotated = [function for function, identity in (
        (frames.output_pose_covariance_from_input, correction.world_is_identity),
        (frames.output_twist_covariance_from_input, correction.body_is_identity)) if not identity]
    assert rotated
    diagonal = flat(np.diag([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]))
    for function in rotated:
        for zeros in ((0.0,) * 36, (-0.0,) * 36, tuple(-0.0 if i % 3 else 0.0 for i in range(36))):
            got = function(correction, zeros)
            assert got == (0.0,) * 36 and not negative_zeros(got)
        # A diagonal covariance: its zeros off the diagonal move with sign changes.
        assert not negative_zeros(function(correction, diagonal))
    vectors = [function for function, identity in (
        (frames.output_position_from_input, correction.world_is_identity),
        (frames.output_vector_from_input, correction.body_is_identity)) if not identity]
    for v in ((0.0, 0.0, 0.0), (-0.0, -0.0, -0.0), (-1.0, 0.0, -1.0), (1.0, -0.0, 2.0)):
        for function in vectors:
            assert not negative_zeros(function(correction, v))


def test_minus_one_in_a_6x6_is_a_number_not_a_flag():
    # geometry_msgs gives -1 no meaning (REP 145 is sensor_msgs'): it is rotated like any
    # number, as it is linear; NED takes the x variance to the y place.
    correction = frames.frame_correction('ned', 'frd')
    sigma = (-1.0,) + (0.0,) * 35
    got = frames.output_pose_covariance_from_input(correction, sigma)
    assert got[0] == 0.0 and got[7] == -1.0
    # The 3x3 body covariance keeps REP 145's flag.
    flagged = (-1.0,) + (0.0,) * 8
    assert frames.output_covariance_from_input(correction, flagged) is flagged


@pytest.mark.parametrize('world', frames.WORLD_FRAMES)
@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_a_world_3x3_covariance_is_w_s_wt_and_the_pose_rotation_block(world, seed):
    # W S W^T against scipy's W, and bit for bit the rotation block of the 6x6 rotation,
    # which the pipeline and rot-convert --covariance-side world both take.
    correction = frames.frame_correction(world, 'frd', (10.0, 20.0, 30.0))
    w, _ = matrices(world, 'frd', (10.0, 20.0, 30.0))
    s = spd(np.random.default_rng(seed), 3)
    got = frames.output_world_covariance_from_input(correction, flat(s))
    np.testing.assert_allclose(square(got, 3), w @ s @ w.T, rtol=0, atol=TOL * np.abs(s).max())
    pose = np.zeros((6, 6))
    pose[3:, 3:] = s
    pose[:3, :3] = spd(np.random.default_rng(seed + 1), 3)
    rotated = frames.output_pose_covariance_from_input(correction, flat(pose))
    assert got == tuple(square(rotated, 6)[3:, 3:].reshape(-1).tolist())


@pytest.mark.parametrize('world', ('ned', 'nwu'))
def test_a_world_3x3_covariance_is_reordered_exactly(world):
    correction = frames.frame_correction(world, 'flu')
    diagonal = (1.0, 0.0, -0.0, 0.0, math.inf, 0.0, -0.0, 0.0, 3.0)
    got = frames.output_world_covariance_from_input(correction, diagonal)
    # NED and NWU both swap the x and y variances: an infinite one stays infinite (no
    # 0 * inf), the zeros stay 0.0, never -0.0.
    assert got == (math.inf, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 3.0)
    assert not negative_zeros(got)
    # -1 first is a number here (geometry_msgs), moved as any other.
    moved = frames.output_world_covariance_from_input(correction, (-1.0,) + (0.0,) * 8)
    assert moved[4] == -1.0 and moved[0] == 0.0
    enu = frames.frame_correction('enu', 'frd')
    assert frames.output_world_covariance_from_input(enu, diagonal) is diagonal


# --------------------------------------------------------------------------- physical cases

def test_a_vehicle_10_m_north_and_2_m_up_in_ned_is_0_10_2_in_enu():
    correction = frames.frame_correction('ned', 'frd')
    assert frames.output_position_from_input(correction, (10.0, 0.0, -2.0)) == (0.0, 10.0, 2.0)
    got = batch.output_positions_from_input(correction, np.array([[10.0, 0.0, -2.0]]))
    assert got.tolist() == [[0.0, 10.0, 2.0]]
    # NWU: 10 m north, 3 m west, 2 m up is x -3 (west), y 10, z 2.
    nwu = frames.frame_correction('nwu', 'flu')
    assert frames.output_position_from_input(nwu, (10.0, 3.0, 2.0)) == (-3.0, 10.0, 2.0)


def test_flying_north_at_5_m_s_is_5_forward_in_flu():
    # The twist is in the body frame: forward stays forward, whatever the heading.
    correction = frames.frame_correction('ned', 'frd')
    assert frames.output_vector_from_input(correction, (5.0, 0.0, 0.0)) == (5.0, 0.0, 0.0)
    # Turning right (FRD +z yaw rate) is a negative yaw rate about FLU z (up).
    assert frames.output_vector_from_input(correction, (0.0, 0.0, 0.2)) == (0.0, 0.0, -0.2)


def test_a_magnetometer_in_frd_reads_y_and_z_negated_in_flu():
    # Earth's field near Zurich, sensor level and heading north: north and down in FRD.
    m_frd = (2.2e-5, -0.1e-5, 4.2e-5)
    correction = frames.frame_correction('ned', 'frd')
    assert frames.output_vector_from_input(correction, m_frd) == (2.2e-5, 0.1e-5, -4.2e-5)
    sigma = flat(np.array([[1.0, 0.1, 0.2], [0.1, 2.0, 0.3], [0.2, 0.3, 3.0]]) * 1e-12)
    got = square(frames.output_covariance_from_input(correction, sigma), 3)
    assert np.array_equal(got, FLIP @ square(sigma, 3) @ FLIP)


# --------------------------------------------------------------------------- identity paths

def test_the_identity_returns_the_input_objects_themselves():
    p, sigma = (1.0, 2.0, 3.0), tuple(float(i) for i in range(36))
    positions = np.ones((4, 3))
    identity = frames.IDENTITY_CORRECTION
    for function in (frames.output_position_from_input, frames.output_vector_from_input):
        assert function(identity, p) is p
    for function in (frames.output_pose_covariance_from_input,
                     frames.output_twist_covariance_from_input):
        assert function(identity, sigma) is sigma
    assert batch.output_positions_from_input(identity, positions) is positions
    # Only W the identity: world things are kept, body things rotated; and the reverse.
    body_only = frames.frame_correction('enu', 'frd')
    assert frames.output_position_from_input(body_only, p) is p
    assert frames.output_pose_covariance_from_input(body_only, sigma) is sigma
    assert batch.output_positions_from_input(body_only, positions) is positions
    assert frames.output_twist_covariance_from_input(body_only, sigma) is not sigma
    world_only = frames.frame_correction('ned', 'flu')
    assert frames.output_twist_covariance_from_input(world_only, sigma) is sigma
    assert frames.output_pose_covariance_from_input(world_only, sigma) is not sigma


# --------------------------------------------------------------------------- batch positions

@pytest.mark.parametrize('world, body, mounting', SETTINGS + [('ned', 'flu', (5.0, 6.0, 7.0))])
def test_batch_positions_equal_the_scalar_ones_bit_for_bit(world, body, mounting):
    correction = frames.frame_correction(world, body, mounting)
    rng = np.random.default_rng(11)
    # A PoseArray's positions: the first 3 columns of its (N, 7) poses, a strided view.
    poses = rng.normal(scale=50.0, size=(200, 7))
    poses[:5, :3] = [[0.0, -0.0, 0.0], [-0.0, -0.0, -0.0], [1.0, 0.0, -1.0],
                     [-1.0, 0.0, -1.0], [0.0, 0.0, 0.0]]
    positions = poses[:, :3]
    got = batch.output_positions_from_input(correction, positions)
    if correction.world_is_identity:    # ENU in: the positions are the input's, as given
        assert got is positions
        return
    scalar = [frames.output_position_from_input(correction, tuple(row))
              for row in positions.tolist()]
    assert got.shape == (200, 3) and got.dtype == np.float64
    assert np.array_equal(got, np.array(scalar))
    assert not negative_zeros(got.reshape(-1))
    w = matrices(world, body, mounting)[0]
    assert np.abs(got - positions @ w.T).max() <= TOL * 100
    assert batch.output_positions_from_input(correction, positions.tolist()).tolist() == \
        got.tolist()


@pytest.mark.parametrize('bad, what', [
    (np.ones((3, 4)), r'shape \(3, 4\)'),
    ([(1.0, 'x', 0.0)], 'not'),
    (np.ones(3), r'shape \(3,\)'),
])
def test_batch_positions_of_another_shape_are_refused(bad, what):
    with pytest.raises(RotationError, match=what) as raised:
        batch.output_positions_from_input(frames.frame_correction('ned', 'frd'), bad)
    assert raised.value.reason == 'shape'
    assert 'positions (x, y, z)' in str(raised.value)


def test_the_general_6x6_path_is_two_matrix_products_a_block():
    # The written-out product gives the numbers of (m S_ij) m^T, bit for bit.
    correction = frames.frame_correction('enu', 'frd', (30.0, -20.0, 45.0))
    a = correction.vector_matrix
    sigma = np.random.default_rng(5).normal(size=(6, 6))
    got = square(frames.output_twist_covariance_from_input(correction, flat(sigma)), 6)
    for i in (0, 3):
        for j in (0, 3):
            block = tuple(map(tuple, sigma[i:i + 3, j:j + 3].tolist()))
            expected = matrix_multiply(matrix_multiply(a, block), matrix_transpose(a))
            assert got[i:i + 3, j:j + 3].tolist() == [list(row) for row in expected]
