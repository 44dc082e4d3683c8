"""
Hold the frame corrections (world NED/ENU/NWU, body FRD/FLU, mounting) to scipy and to physics.

scipy is the reference: its rotations are built here from the axes in words (NED is x north,
y east, z down in ENU coordinates, and so on), not from the tables of the module under test,
and composed as R_out = W R_in B with B = (M F)^T. Both backends, the scalar functions and
the numpy batch path, run through the same tests (``backend``). The first-principles cases
say in their names what a user checks with a vehicle in front of them.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import batch
from rot_convert.core import frames
from rot_convert.core.convert import convert_matrix
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.convert import CONVERTERS
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import matrix_from_quaternion
from rot_convert.core.quaternion import quaternion_from_matrix
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from scipy.spatial.transform import Rotation

TOL = 1e-12
G = 9.81

EAST, NORTH, UP = np.eye(3)
FORWARD, LEFT = EAST, NORTH         # FLU body axes in FLU coordinates
#: The x, y, z axes of each world frame in ENU coordinates, from their names.
WORLD = {'enu': (EAST, NORTH, UP), 'ned': (NORTH, EAST, -UP), 'nwu': (NORTH, -EAST, UP)}
#: The x, y, z axes of each body frame in FLU coordinates.
BODY = {'flu': (FORWARD, LEFT, UP), 'frd': (FORWARD, -LEFT, -UP)}
COMBINATIONS = [(w, b) for w in WORLD for b in BODY]


def reference(world: str, body: str, mounting) -> tuple:
    """Return scipy's (W, A) for a setting: W input world -> ENU, A = B^T input -> output body."""
    w = Rotation.from_matrix(np.column_stack(WORLD[world]))
    f = Rotation.from_matrix(np.column_stack(BODY[body]))
    m = Rotation.from_euler('xyz', mounting, degrees=True)
    return w, m * f


def expected_orientations(world: str, body: str, mounting, q_wxyz: np.ndarray) -> np.ndarray:
    """Return scipy's W R_in B as (N, 4) quaternions w, x, y, z."""
    w, a = reference(world, body, mounting)
    r_in = Rotation.from_quat(q_wxyz[:, [1, 2, 3, 0]])
    return (w * r_in * a.inv()).as_quat()[:, [3, 0, 1, 2]]


def sign_free_error(got: np.ndarray, expected: np.ndarray) -> float:
    """Return the largest row difference of two quaternion arrays, q and -q being equal."""
    got = np.asarray(got, dtype=float)
    plus = np.abs(got - expected).max(axis=1)
    minus = np.abs(got + expected).max(axis=1)
    return float(np.minimum(plus, minus).max())


def unit_quaternions(rng, n: int) -> np.ndarray:
    """Return n random unit quaternions (w, x, y, z), uniform on the sphere."""
    q = rng.normal(size=(n, 4))
    return q / np.linalg.norm(q, axis=1)[:, None]


def random_mountings(rng, n: int) -> list:
    """Return mountings: quarter turns, the identity, and random angles up to two turns."""
    quarter = [(0.0, 0.0, 0.0), (180.0, 0.0, 0.0), (0.0, 0.0, 90.0), (90.0, -90.0, 270.0)]
    return quarter + [tuple(row) for row in rng.uniform(-720.0, 720.0, (n, 3))]


def apply_orientations(backend: str, correction, q: np.ndarray) -> np.ndarray:
    """Correct (N, 4) quaternions with one backend; the result as an (N, 4) array."""
    if backend == 'batch':
        return batch.output_quaternions_from_input(correction, q)
    return np.array([frames.output_quaternion_from_input(correction, tuple(row))
                     for row in q.tolist()])


BACKENDS = ['scalar', 'batch']


def euler_deg(conversion) -> np.ndarray:
    """Return the xyz (roll, pitch, yaw) angles of a conversion in degrees."""
    return np.degrees(conversion.euler)


# --------------------------------------------------------------------------- against scipy

@pytest.mark.parametrize('backend', BACKENDS)
@pytest.mark.parametrize('world, body', COMBINATIONS)
def test_orientations_match_scipy_composition(world, body, backend):
    rng = np.random.default_rng(sum(map(ord, world + body)))
    q = unit_quaternions(rng, 200)
    for mounting in random_mountings(rng, 12):
        correction = frames.frame_correction(world, body, mounting)
        got = apply_orientations(backend, correction, q)
        assert sign_free_error(got, expected_orientations(world, body, mounting, q)) <= TOL


@pytest.mark.parametrize('world, body', COMBINATIONS)
def test_vectors_and_covariances_match_scipy(world, body):
    rng = np.random.default_rng(sum(map(ord, body + world)))
    for mounting in random_mountings(rng, 12):
        correction = frames.frame_correction(world, body, mounting)
        a = reference(world, body, mounting)[1].as_matrix()
        for v in rng.normal(size=(20, 3)):
            got = frames.output_vector_from_input(correction, tuple(v))
            assert np.abs(np.array(got) - a @ v).max() <= TOL
        for _ in range(20):
            root = rng.normal(size=(3, 3))
            sigma = root @ root.T
            got = frames.output_covariance_from_input(correction, tuple(sigma.reshape(9)))
            assert len(got) == 9
            assert np.abs(np.array(got).reshape(3, 3) - a @ sigma @ a.T).max() <= TOL


finite_angles = st.floats(-1e4, 1e4, allow_nan=False)
quarter_angles = st.sampled_from([-270.0, -180.0, -90.0, 0.0, 45.0, 90.0, 180.0, 360.0])
angles = st.one_of(finite_angles, quarter_angles)
quaternion_rows = st.lists(
    st.tuples(*[st.floats(-1.0, 1.0, allow_nan=False)] * 4).filter(
        lambda q: 0.1 < math.hypot(*q)), min_size=1, max_size=8)


@settings(max_examples=200, deadline=None)
@given(rows=quaternion_rows, world=st.sampled_from(list(WORLD)),
       body=st.sampled_from(list(BODY)), mounting=st.tuples(angles, angles, angles))
def test_hypothesis_both_backends_match_scipy(rows, world, body, mounting):
    q = np.array(rows)
    q /= np.linalg.norm(q, axis=1)[:, None]
    correction = frames.frame_correction(world, body, mounting)
    expected = expected_orientations(world, body, mounting, q)
    scalar = apply_orientations('scalar', correction, q)
    assert sign_free_error(scalar, expected) <= TOL
    # The batch path is the scalar product on columns: the same bits.
    assert np.array_equal(apply_orientations('batch', correction, q), scalar)
    v = tuple(q[0, 1:])
    a = reference(world, body, mounting)[1]
    assert np.abs(np.array(frames.output_vector_from_input(correction, v)) - a.apply(v)).max() \
        <= TOL


@pytest.mark.parametrize('world, body', COMBINATIONS)
def test_quarter_turn_mountings_give_exact_signed_permutations(world, body):
    for mounting in [(0.0, 0.0, 90.0), (180.0, 0.0, 0.0), (90.0, 90.0, -90.0), (0, 0, 720)]:
        correction = frames.frame_correction(world, body, mounting)
        a = np.array(correction.vector_matrix)
        assert set(np.abs(a).reshape(9).tolist()) <= {0.0, 1.0}
        assert np.array_equal(np.abs(a).sum(axis=0), np.ones(3))
        assert np.array_equal(a, np.round(reference(world, body, mounting)[1].as_matrix()))


# --------------------------------------------------------------------------- the converters

@pytest.mark.parametrize('kind', ['quaternion', 'euler', 'axis_angle', 'matrix'])
@pytest.mark.parametrize('world, body', COMBINATIONS)
def test_every_converter_reports_on_the_output_orientation(world, body, kind):
    rng = np.random.default_rng(len(kind) + len(world))
    mounting = (10.0, -35.0, 120.0)
    correction = frames.frame_correction(world, body, mounting)
    q = unit_quaternions(rng, 40)
    expected = expected_orientations(world, body, mounting, q)
    r_in = Rotation.from_quat(q[:, [1, 2, 3, 0]])
    values = {'quaternion': q, 'euler': r_in.as_euler('xyz'), 'axis_angle': r_in.as_rotvec(),
              'matrix': r_in.as_matrix()}[kind]
    result = batch.CONVERTERS[kind](values, frames=correction)
    assert sign_free_error(result.quaternion, expected) <= TOL
    for i, value in enumerate(values):
        value = tuple(value) if kind != 'matrix' else tuple(map(tuple, value))
        scalar = CONVERTERS[kind](value, frames=correction)
        assert sign_free_error(np.array([scalar.quaternion]), expected[i:i + 1]) <= TOL
        assert np.abs(np.array(scalar.euler) - result.euler[i]).max() <= 1e-12
        # The report's margins are the output's: its rotation angle, its gimbal margin.
        out = Rotation.from_quat(expected[i, [1, 2, 3, 0]])
        assert scalar.angle == pytest.approx(out.magnitude(), abs=1e-12)
        pitch = out.as_euler('xyz')[1]
        assert scalar.report.gimbal_margin == pytest.approx(math.pi / 2 - abs(pitch), abs=1e-9)
        row = result.report(i)
        assert (row.level, row.messages) == (scalar.report.level, scalar.report.messages)
        assert row.gimbal_margin == pytest.approx(scalar.report.gimbal_margin, abs=1e-15)


def test_matrix_input_keeps_its_repair_figures_under_a_correction():
    # A slightly non-orthonormal matrix is projected and reported as such; the correction
    # is applied to the projected rotation (orthonormality is invariant under rotation).
    correction = frames.frame_correction('ned', 'frd', (0.0, 0.0, 30.0))
    m = np.array(Rotation.from_euler('xyz', [0.3, -0.2, 1.0]).as_matrix()) * (1 + 1e-5)
    plain = convert_matrix(tuple(map(tuple, m)))
    corrected = convert_matrix(tuple(map(tuple, m)), frames=correction)
    assert corrected.report.projected and plain.report.projected
    assert corrected.report.orthonormality_error == plain.report.orthonormality_error
    expected = expected_orientations('ned', 'frd', (0.0, 0.0, 30.0), np.array([plain.quaternion]))
    assert sign_free_error(np.array([corrected.quaternion]), expected) <= TOL


def test_sign_policy_applies_to_the_output_quaternion():
    correction = frames.frame_correction('ned', 'frd', (0.0, 0.0, 0.0))
    for q in unit_quaternions(np.random.default_rng(3), 50):
        out = convert_quaternion(tuple(q), sign='positive_w', frames=correction)
        assert out.quaternion.w >= 0.0
    many = batch.convert_quaternions(unit_quaternions(np.random.default_rng(3), 50),
                                     sign='positive_w', frames=correction)
    assert np.all(many.quaternion[:, 0] >= 0.0)


def test_stream_options_carry_the_correction_to_single_and_array_messages():
    correction = frames.frame_correction('ned', 'frd')
    options = StreamOptions(frames=correction)
    single = OrientationStream('quaternion').convert((1.0, 0.0, 0.0, 0.0), options)
    assert np.allclose(euler_deg(single), (0.0, 0.0, 90.0), atol=1e-12)
    array = OrientationStream('quaternion').convert_array(np.array([[1.0, 0, 0, 0]] * 3), options)
    assert np.allclose(np.degrees(array.euler), [(0.0, 0.0, 90.0)] * 3, atol=1e-12)


# --------------------------------------------------------------------------- first principles

NED_FRD = frames.frame_correction('ned', 'frd')


def ned_attitude(roll_deg: float, pitch_deg: float, yaw_deg: float) -> tuple:
    """Return the quaternion (w, x, y, z) of an aerospace roll, pitch, yaw in NED/FRD."""
    xyzw = Rotation.from_euler('ZYX', [yaw_deg, pitch_deg, roll_deg], degrees=True).as_quat()
    return (xyzw[3], xyzw[0], xyzw[1], xyzw[2])


def test_level_vehicle_heading_north_identity_in_ned_frd_is_yaw_plus_90_in_enu_flu():
    out = convert_quaternion((1.0, 0.0, 0.0, 0.0), frames=NED_FRD)
    assert np.allclose(euler_deg(out), (0.0, 0.0, 90.0), atol=1e-12)
    nose = matrix_from_quaternion(out.quaternion)
    assert np.allclose(np.array(nose)[:, 0], NORTH, atol=1e-15)    # forward points north


@pytest.mark.parametrize('world', ['ned', 'enu', 'nwu'])
def test_frd_accelerometer_at_rest_reads_minus_g_and_flu_plus_g_on_z(world):
    # At rest the specific force points up: -z in FRD, +z in FLU, whatever the world frame.
    correction = frames.frame_correction(world, 'frd')
    assert frames.output_vector_from_input(correction, (0.0, 0.0, -G)) == (0.0, 0.0, G)


def test_nose_up_10_deg_in_frd_is_pitch_minus_10_in_flu():
    # REP 103: positive pitch turns the nose down, so nose up is negative.
    out = convert_quaternion(ned_attitude(0.0, 10.0, 0.0), frames=NED_FRD)
    assert np.allclose(euler_deg(out), (0.0, -10.0, 90.0), atol=1e-12)
    nose = np.array(matrix_from_quaternion(out.quaternion))[:, 0]
    assert nose[2] == pytest.approx(math.sin(math.radians(10.0)), abs=1e-15)   # nose up


def test_right_wing_down_is_positive_roll_in_frd_and_flu():
    out = convert_quaternion(ned_attitude(15.0, 0.0, 0.0), frames=NED_FRD)
    assert np.allclose(euler_deg(out), (15.0, 0.0, 90.0), atol=1e-12)
    right_wing = np.array(matrix_from_quaternion(out.quaternion)) @ -LEFT
    assert right_wing[2] < -0.25                   # the right wing points below the horizon
    level = convert_quaternion(tuple(Rotation.from_euler('x', 15, degrees=True).as_quat()[
        [3, 0, 1, 2]]))
    assert (np.array(matrix_from_quaternion(level.quaternion)) @ -LEFT)[2] < -0.25


def test_yaw_rate_turning_right_about_frd_z_is_negative_about_flu_z():
    rate = frames.output_vector_from_input(NED_FRD, (0.0, 0.0, 0.1))
    assert rate == (0.0, 0.0, -0.1)


def test_imu_mounted_upside_down_with_mounting_180_0_0_gives_base_attitude():
    correction = frames.frame_correction('enu', 'flu', (180.0, 0.0, 0.0))
    upside_down = Rotation.from_euler('x', 180, degrees=True)
    for base_xyzw in Rotation.random(50, random_state=5).as_quat():
        base = Rotation.from_quat(base_xyzw)
        sensor = (base * upside_down).as_quat()
        out = frames.output_quaternion_from_input(correction, tuple(sensor[[3, 0, 1, 2]]))
        assert sign_free_error(np.array([out]), base_xyzw[None, [3, 0, 1, 2]]) <= TOL
    # Level and at rest, the upside-down accelerometer reads -g on its own z.
    assert frames.output_vector_from_input(correction, (0.0, 0.0, -G)) == (0.0, 0.0, G)


def test_sensor_turned_90_deg_left_swaps_the_x_and_y_variances():
    correction = frames.frame_correction('enu', 'flu', (0.0, 0.0, 90.0))
    variances = (1.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 3.0)
    assert frames.output_covariance_from_input(correction, variances) == \
        (2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 3.0)
    # The sensor's x (its forward) is the base's left.
    assert frames.output_vector_from_input(correction, (1.0, 0.0, 0.0)) == (0.0, 1.0, 0.0)


def test_frd_flip_keeps_variances_and_negates_the_y_z_covariances():
    correction = frames.frame_correction('ned', 'frd')
    sigma = (1.0, 0.1, 0.2, 0.1, 2.0, 0.3, 0.2, 0.3, 3.0)
    assert frames.output_covariance_from_input(correction, sigma) == \
        (1.0, -0.1, -0.2, -0.1, 2.0, 0.3, -0.2, 0.3, 3.0)


# --------------------------------------------------------------------------- identity, REP 145

@pytest.mark.parametrize('mounting', [(0.0, 0.0, 0.0), (0, 0, 360), (-360.0, 720.0, 0.0)])
def test_identity_correction_returns_its_inputs_themselves(mounting):
    correction = frames.frame_correction('ENU', 'flu', mounting)
    assert correction.is_identity
    q = (0.5, 0.5, -0.5, 0.5)
    v = [1.0, 2.0, 3.0]
    sigma = [0.5] * 9
    array = unit_quaternions(np.random.default_rng(1), 5)
    assert frames.output_quaternion_from_input(correction, q) is q
    assert frames.output_vector_from_input(correction, v) is v
    assert frames.output_covariance_from_input(correction, sigma) is sigma
    assert batch.output_quaternions_from_input(correction, array) is array
    assert convert_quaternion(q, frames=correction) == convert_quaternion(q)
    assert frames.IDENTITY_CORRECTION.is_identity


def test_world_only_correction_leaves_body_vectors_untouched():
    correction = frames.frame_correction('ned', 'flu')
    assert not correction.is_identity and correction.body_is_identity
    v = (0.0, 0.0, G)
    sigma = (1.0,) * 9
    assert frames.output_vector_from_input(correction, v) is v
    assert frames.output_covariance_from_input(correction, sigma) is sigma


def test_rep145_absent_covariance_is_left_as_it_is():
    absent = [-1.0] + [0.0] * 8
    assert frames.output_covariance_from_input(NED_FRD, absent) is absent
    unknown = (0.0,) * 9
    assert frames.output_covariance_from_input(NED_FRD, unknown) == unknown


def test_correction_is_frozen():
    with pytest.raises(AttributeError):
        NED_FRD.world_frame = 'enu'


# --------------------------------------------------------------------------- words

@pytest.mark.parametrize('args, frame_id, text', [
    (('ned', 'frd', (0, 0, 90)), 'base_link',
     'input NED/FRD, mounting rpy (0, 0, 90) deg -> output ENU/FLU base_link'),
    ((), '', 'input ENU/FLU, mounting rpy (0, 0, 0) deg -> output ENU/FLU'),
    (('nwu', 'flu', (-0.0, 12.5, -180)), 'imu',
     'input NWU/FLU, mounting rpy (0, 12.5, -180) deg -> output ENU/FLU imu'),
])
def test_description_says_what_is_converted(args, frame_id, text):
    assert frames.describe_correction(frames.frame_correction(*args), frame_id) == text


# --------------------------------------------------------------------------- bad values

@pytest.mark.parametrize('kwargs, reason, match', [
    ({'input_world_frame': 'xyz'}, 'option',
     r"input_world_frame: expected a world frame, one of 'enu', 'ned', 'nwu', got 'xyz'"),
    ({'input_world_frame': None}, 'option', r'input_world_frame: .* got None'),
    ({'input_body_frame': 'fru'}, 'option',
     r"input_body_frame: expected a body frame, one of 'flu', 'frd', got 'fru'"),
    ({'mounting_rpy_deg': (0.0, 90.0)}, 'shape',
     r'mounting_rpy_deg: expected a mounting rotation: roll, pitch, yaw in degrees, 3 finite '
     r'numbers, got .*2'),
    ({'mounting_rpy_deg': (0.0, math.nan, 0.0)}, 'non_finite', r'mounting_rpy_deg: .*nan'),
    ({'mounting_rpy_deg': (0.0, 0.0, math.inf)}, 'non_finite', r'mounting_rpy_deg: .*inf'),
    ({'mounting_rpy_deg': '0 0 90'}, 'shape', r'mounting_rpy_deg: .*3 finite numbers'),
    ({'mounting_rpy_deg': (True, 0, 0)}, 'shape', r'mounting_rpy_deg: .*bool'),
    ({'mounting_rpy_deg': None}, 'shape', r'mounting_rpy_deg: .*None'),
])
def test_bad_settings_raise_naming_expected_and_got(kwargs, reason, match):
    with pytest.raises(RotationError, match=match) as caught:
        frames.frame_correction(**kwargs)
    assert caught.value.reason == reason
    assert isinstance(caught.value, ValueError)


def test_checks_name_the_setting_they_are_given():
    with pytest.raises(RotationError, match=r'^--input-body-frame: expected a body frame'):
        frames.check_body_frame('up', '--input-body-frame')
    assert frames.check_world_frame('NED') == 'ned'
    assert frames.check_mounting([1, 2.5, np.float32(3)]) == (1.0, 2.5, 3.0)


def test_batch_form_rejects_a_wrong_shape():
    with pytest.raises(RotationError, match=r'shape \(2, 3\)') as caught:
        batch.output_quaternions_from_input(NED_FRD, np.zeros((2, 3)))
    assert caught.value.reason == 'shape'


def test_batch_form_takes_n_0():
    out = batch.output_quaternions_from_input(NED_FRD, np.zeros((0, 4)))
    assert out.shape == (0, 4)


def test_matrices_of_the_tables_are_their_quaternions():
    for axes in (frames.WORLD_AXES, frames.BODY_AXES):
        for _, matrix, q in axes.values():
            assert np.allclose(matrix_from_quaternion(q), matrix, atol=1e-15)
            assert sign_free_error(np.array([quaternion_from_matrix(matrix)]), np.array([q])) \
                <= 1e-15


@pytest.mark.parametrize('mounting', [(0.0, 0.0, 0.0), (0.0, 0.0, 90.0), (180.0, 90.0, 0.0)])
def test_quarter_turns_keep_an_infinite_variance_without_nan(mounting):
    correction = frames.frame_correction('ned', 'frd', mounting)
    assert correction.covariance_plan is not None
    sigma = (math.inf, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 2.0)
    out = frames.output_covariance_from_input(correction, sigma)
    assert not any(math.isnan(value) for value in out)
    assert sorted(abs(value) for value in out) == sorted(sigma)
    assert frames.frame_correction('ned', 'frd', (0.0, 0.0, 30.0)).covariance_plan is None
