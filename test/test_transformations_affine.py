"""
Tests of rot_convert.transformations' affine and projective transforms, Arcball and the names.

Each function is checked for the properties tf_transformations' own suite checks (fixed
points, traces, determinants, round trips through its inverse), over several random seeds;
against independent references (scipy's ``Rotation`` for the rotations, and the geometric
definitions: points land on the plane, on the line of projection, the cell has its lengths
and angles); and against values of tf_transformations 1.1 (on transforms3d 0.4.2, numpy
2.4.6) recorded as numbers below, each with the call that produced it. Neither
tf_transformations nor transforms3d is imported here or by the package.
"""

import math
from types import SimpleNamespace

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert import transformations as tft
from rot_convert.core.errors import RotationError
from scipy.spatial.transform import Rotation
from test_transformations import assert_clear_error

SEEDS = range(6)
SETTINGS = settings(derandomize=True, max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

#: The public names of tf_transformations 1.1.1 (its modules math, numpy, transforms3d aside).
TF_NAMES = (
    'Arcball', 'ROTATION_IDENTITY', 'SHEAR_IDENTITY', 'TRANSLATION_IDENTITY', 'ZOOM_IDENTITY',
    'arcball_constrain_to_axis', 'arcball_map_to_sphere', 'arcball_nearest_axis', 'clip_matrix',
    'compose_matrix', 'concatenate_matrices', 'decompose_matrix', 'euler_from_matrix',
    'euler_from_quaternion', 'euler_matrix', 'identity_matrix', 'inverse_matrix',
    'is_same_transform', 'orthogonalization_matrix', 'projection_from_matrix',
    'projection_matrix', 'quaternion_about_axis', 'quaternion_conjugate', 'quaternion_from_euler',
    'quaternion_from_matrix', 'quaternion_inverse', 'quaternion_matrix', 'quaternion_multiply',
    'quaternion_slerp', 'random_quaternion', 'random_rotation_matrix', 'random_vector',
    'reflection_from_matrix', 'reflection_matrix', 'rotation_from_matrix', 'rotation_matrix',
    'scale_from_matrix', 'scale_matrix', 'shear_from_matrix', 'shear_matrix',
    'superimposition_matrix', 'translation_from_matrix', 'translation_matrix', 'unit_vector',
    'vector_norm')

finite = st.floats(-3.0, 3.0)
vectors = st.tuples(finite, finite, finite)
directions = vectors.filter(lambda v: math.hypot(*v) > 0.1)


def homogeneous(points: np.ndarray) -> np.ndarray:
    """Return (3, N) points with a row of ones added."""
    return np.vstack([points, np.ones(points.shape[1])])


def same(m0, m1, tol=1e-9) -> bool:
    """Tell whether two homogeneous 4x4 matrices are one transform (equal up to a factor)."""
    m0 = np.asarray(m0, dtype=float)
    m1 = np.asarray(m1, dtype=float)
    m0 = m0 / np.linalg.norm(m0)
    m1 = m1 / np.linalg.norm(m1)
    return np.abs(m0 - np.sign(np.sum(m0 * m1)) * m1).max() <= tol


def random_perpendicular(rng, d) -> np.ndarray:
    """Return a random vector perpendicular to ``d``."""
    return np.cross(d, rng.random(3) - 0.5)


# -- every name ----------------------------------------------------------------------------------

def test_every_public_name_of_tf_transformations_is_here() -> None:
    missing = [name for name in TF_NAMES if not hasattr(tft, name)]
    assert missing == []
    assert set(TF_NAMES) <= set(tft.__all__)
    # the private tables code and tf_transformations' own tests import
    assert tft._AXES2TUPLE['rzyx'] == (0, 0, 0, 1)
    assert {tft._TUPLE2AXES[code] for code in tft._AXES2TUPLE.values()} == set(tft._AXES2TUPLE)
    assert tft._AXES2TUPLE is tft.AXES_TUPLES
    assert tft.TRANSLATION_IDENTITY == [0.0, 0.0, 0.0] == tft.SHEAR_IDENTITY
    assert tft.ZOOM_IDENTITY == [1.0, 1.0, 1.0]
    np.testing.assert_array_equal(tft.ROTATION_IDENTITY, np.identity(3))


def test_star_import_brings_every_name() -> None:
    namespace = {}
    exec('from rot_convert.transformations import *', namespace)  # noqa: S102 (a literal)
    assert set(TF_NAMES) <= set(namespace)


# -- values of tf_transformations, recorded ------------------------------------------------------

#: (call, result of tf_transformations 1.1, flattened) for calls whose result is unique.
TF_VALUES = [
    ('reflection_matrix([1.0, 2.0, 3.0], [0.0, 0.0, 2.0])',
     (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 6.0, 0.0, 0.0, 0.0, 1.0)),
    ('reflection_matrix(np.array([0.5, -0.2, 0.1, 1.0]), np.array([1.0, 2.0, -2.0]))',
     (0.7777777777777778, -0.4444444444444444, 0.4444444444444444, -0.022222222222222227,
      -0.4444444444444444, 0.11111111111111116, 0.8888888888888888, -0.04444444444444445,
      0.4444444444444444, 0.8888888888888888, 0.11111111111111116, 0.04444444444444445, 0.0, 0.0,
      0.0, 1.0)),
    ('scale_matrix(-1.234)',
     (-1.234, 0.0, 0.0, 0.0, 0.0, -1.234, 0.0, 0.0, 0.0, 0.0, -1.234, 0.0, 0.0, 0.0, 0.0, 1.0)),
    ('scale_matrix(2.5, np.array([1.0, 2.0, 3.0]))',
     (2.5, 0.0, 0.0, -1.5, 0.0, 2.5, 0.0, -3.0, 0.0, 0.0, 2.5, -4.5, 0.0, 0.0, 0.0, 1.0)),
    ('scale_matrix(0.5, np.array([1.0, 2.0, 3.0]), np.array([1.0, 1.0, 0.0]))',
     (0.75, -0.24999999999999994, 0.0, 0.7499999999999999, -0.24999999999999994, 0.75, 0.0,
      0.7499999999999999, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)),
    ('shear_matrix(0.3, np.array([1.0, 0.0, 0.0]), np.array([0.0, 0.0, 2.0]), '
     'np.array([0.0, 0.0, 1.0]))',
     (1.0, 0.0, 0.30933624960962325, -0.6186724992192465, 0.0, 1.0, 0.0, -0.0, 0.0, 0.0, 1.0, -0.0,
      0.0, 0.0, 0.0, 1.0)),
    ('shear_matrix(-1.0, np.array([1.0, -1.0, 0.5]), np.array([0.2, 0.3, 0.4]), '
     'np.array([1.0, 1.0, 0.0]))',
     (0.26583095788280486, -0.7341690421171951, 0.0, 0.36708452105859757, 0.7341690421171951,
      1.7341690421171951, 0.0, -0.36708452105859757, -0.36708452105859757, -0.36708452105859757,
      1.0, 0.18354226052929878, 0.0, 0.0, 0.0, 1.0)),
    ('projection_matrix(np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 2.0]))',
     (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)),
    ('projection_matrix(np.array([3.0, 0.0, 0.0]), np.array([1.0, 1.0, 0.0]), '
     'np.array([1.0, 0.0, 0.0]))',
     (0.0, -1.0, 0.0, 3.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)),
    ('projection_matrix(np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]), '
     'perspective=np.array([-1.0, 0.5, 2.0]))',
     (1.4966629547095764, 0.5345224838248488, 0.8017837257372732, -0.3741657386773941,
      -0.1336306209562122, 0.9621404708847278, -0.4008918628686366, 0.18708286933869706,
      -0.5345224838248488, -1.0690449676496976, -0.3741657386773942, 0.7483314773547882,
      -0.2672612419124244, -0.5345224838248488, -0.8017837257372732, 1.6035674514745464)),
    ('projection_matrix(np.array([0.1, 0.2, 0.3]), np.array([1.0, 2.0, 3.0]), '
     'perspective=np.array([-1.0, 0.5, 2.0]), pseudo=True)',
     (1.425234383281005, 0.3916653409677059, 0.5874980114515589, -0.27416573867739413,
      -0.27648776381335505, 0.6764261851704421, -0.8294632914400653, 0.38708286933869707,
      -0.7488081981105631, -1.4976163962211262, -1.0170228815345372, 1.0483314773547883,
      -0.2672612419124244, -0.5345224838248488, -0.8017837257372732, 1.6035674514745464)),
    ('clip_matrix(-1.0, 2.0, -0.5, 0.5, 0.1, 10.0)',
     (0.6666666666666666, 0.0, 0.0, -0.3333333333333333, 0.0, 2.0, 0.0, -0.0, 0.0, 0.0,
      0.20202020202020202, -1.02020202020202, 0.0, 0.0, 0.0, 1.0)),
    ('clip_matrix(-1.0, 2.0, -0.5, 0.5, 0.1, 10.0, perspective=True)',
     (-0.06666666666666667, 0.0, 0.3333333333333333, 0.0, 0.0, -0.2, 0.0, 0.0, 0.0, 0.0,
      -1.02020202020202, 0.20202020202020202, 0.0, 0.0, -1.0, 0.0)),
    ('compose_matrix([1.0, 2.0, 3.0], [0.1, -0.2, 0.3], [0.4, -0.5, 0.6], [7.0, 8.0, 9.0])',
     (0.7243001433518016, -1.2758858304585539, -0.9830638805729892, 7.0, 0.49552038835413176,
      1.359086699595205, -1.4184509070099827, 8.0, 0.479425538604203, 0.7314360468410757,
      2.5340841404963914, 9.0, 0.0, 0.0, 0.0, 1.0)),
    ('np.hstack(decompose_matrix(np.array([[1.0, 2, 3, 4], [-2, 1, 0.5, 5], [0.3, '
     '0.2, 2, 6], [0, 0, 0, 1]]))[:4])',
     (2.2561028345356955, 2.244836905177032, 1.5993419699495497, 0.011787819253438114,
      0.5108055009823184, 1.363157894736842, 0.088417314298093, -0.13336767777472905,
      -1.1071487177940904, 4.0, 5.0, 6.0)),
    ('orthogonalization_matrix([9.8, 12.0, 15.5], [87.2, 80.7, 69.7])',
     (9.08106419889546, 0.0, 0.0, 0.0, 3.326576628337229, 11.985673648097208, 0.0, 0.0,
      1.5837174468129387, 0.586197237547358, 15.5, 0.0, 0.0, 0.0, 0.0, 1.0)),
    ('superimposition_matrix(np.array([[0.0, 1, 0, 0, 2], [0, 0, 1, 0, 1], [0, 0, 0, '
     '1, -1]]), np.array([[1.0, 1, 0, 1, 2], [0, 1, 0, 0, -1], [2, 2, 2, 3, 4]]))',
     (0.9269111372454989, -0.22263514548582425, 0.30210815223154963, 0.5329073758470304,
      -0.22104255062489872, -0.9744469216072683, -0.03991726172167254, 0.5224042990178466,
      0.30327534430529357, -0.029779002075675243, -0.9524375447093014, 2.4299463942470942, 0.0,
      0.0, 0.0, 1.0)),
    ('superimposition_matrix(np.array([[0.0, 1, 0, 0, 2], [0, 0, 1, 0, 1], [0, 0, 0, '
     '1, -1]]), np.array([[1.0, 1, 0, 1, 2], [0, 1, 0, 0, -1], [2, 2, 2, 3, 4]]), scaling=True)',
     (0.9831377260554403, -0.23614023165521983, 0.3204340846419998, 0.5045734570288238,
      -0.2344510297164549, -1.0335570392622833, -0.042338649674689276, 0.5540934335347862,
      0.3216720787874371, -0.031585401457017354, -1.0102125697809188, 2.419630913310345, 0.0, 0.0,
      0.0, 1.0)),
]


@pytest.mark.parametrize('call, expected', TF_VALUES, ids=[c for c, _ in TF_VALUES])
def test_equals_tf_transformations(call: str, expected: tuple) -> None:
    names = {name: getattr(tft, name) for name in tft.__all__}
    got = eval(call, {**names, 'np': np})  # noqa: S307 (a literal table)
    np.testing.assert_allclose(np.ravel(got), expected, rtol=0, atol=5e-15)


#: The 3x3 blocks of Arcball(initial=[0.1, 0.2, 0.3, 0.9]) placed at (320, 240) radius 200
#: after down((400, 200)), drag((300, 100)); then next(); then setaxes([1, 1, 0], [0, 0, 1]),
#: setconstrain(True), down((100, 300)), drag((500, 400)), in tf_transformations 1.1.
ARCBALL_VALUES = (
    0.6103183882440146, -0.6117919848568643, -0.5032117171093361, 0.6414228020812105,
    0.008892374208735232, 0.7671360470289611, -0.46485293797234034, -0.790968705414968,
    0.39784450871245325, 0.6695684631513192, 0.328601659630968, -0.666107365550745,
    0.48686342867893984, -0.8714497184812031, 0.059492772451947395, -0.5609296524236951,
    -0.3641378000795932, -0.7434793793946322, 0.1755795132499568, -0.9299671223870613,
    0.3230061699194564, -0.8090301351363501, 0.05064399107814033, 0.5855812724199231,
    -0.560929652423695, -0.3641378000795931, -0.7434793793946317)


def test_arcball_as_tf_transformations() -> None:
    ball = tft.Arcball(initial=np.array([0.1, 0.2, 0.3, 0.9]))
    ball.place([320, 240], 200)
    ball.down([400, 200])
    ball.drag([300, 100])
    got = [ball.matrix()]
    ball.next()
    got.append(ball.matrix())
    ball.setaxes(np.array([1.0, 1, 0]), np.array([0.0, 0, 1]))
    ball.setconstrain(True)
    assert ball.getconstrain()
    ball.down([100, 300])
    ball.drag([500, 400])
    got.append(ball.matrix())
    np.testing.assert_allclose(np.ravel([m[:3, :3] for m in got]), ARCBALL_VALUES, atol=5e-15)
    np.testing.assert_allclose(tft.arcball_map_to_sphere([400, 200], [320, 240], 200),
                               (0.4, 0.2, 0.8944271909999159), atol=1e-15)
    np.testing.assert_allclose(tft.arcball_map_to_sphere([900, 200], [320, 240], 200),
                               (0.9976303284229832, 0.06880209161537815, 0.0), atol=1e-15)
    np.testing.assert_array_equal(tft.arcball_constrain_to_axis([0.0, 0, 1], [0.0, 0, 1]),
                                  (1, 0, 0))
    np.testing.assert_array_equal(tft.arcball_constrain_to_axis([1.0, 0, 0], [1.0, 0, 0]),
                                  (0, 1, 0))


# -- the properties tf_transformations' suite checks, over several seeds --------------------------

@pytest.mark.parametrize('seed', SEEDS)
def test_reflection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    point = np.append(rng.random(3) - 0.5, 1.0)
    normal = rng.random(3) - 0.5
    m = tft.reflection_matrix(point, normal)
    assert np.trace(m) == pytest.approx(2.0, abs=1e-14)
    np.testing.assert_allclose(m @ point, point, atol=1e-14)
    above = point.copy()
    above[:3] += normal
    below = point.copy()
    below[:3] -= normal
    np.testing.assert_allclose(m @ above, below, atol=1e-14)
    assert np.linalg.det(m) == pytest.approx(-1.0)
    found_point, found_normal = tft.reflection_from_matrix(m)
    assert same(tft.reflection_matrix(found_point, found_normal), m)
    # the canonical answer: unit normal, largest component positive, the nearest point
    unit = normal / np.linalg.norm(normal)
    assert np.abs(found_normal).max() == found_normal.max()
    np.testing.assert_allclose(np.abs(found_normal @ unit), 1.0, atol=1e-14)
    np.testing.assert_allclose(found_point, (point[:3] @ unit) * unit, atol=1e-14)


@pytest.mark.parametrize('seed', SEEDS)
def test_scale(seed: int) -> None:
    rng = np.random.default_rng(seed)
    v = (rng.random((4, 5)) - 0.5) * 20.0
    v[3] = 1.0
    factor = rng.random() * 10 - 5
    np.testing.assert_allclose((tft.scale_matrix(factor) @ v)[:3], factor * v[:3], atol=1e-13)
    origin = rng.random(3) - 0.5
    direction = rng.random(3) - 0.5
    d = direction / np.linalg.norm(direction)
    uniform = tft.scale_matrix(factor, origin)
    np.testing.assert_allclose(uniform @ np.append(origin, 1), np.append(origin, 1), atol=1e-14)
    along = tft.scale_matrix(factor, origin, direction)
    # the origin is fixed; a step along d is scaled, a step across it is not
    np.testing.assert_allclose(along @ np.append(origin, 1), np.append(origin, 1), atol=1e-14)
    np.testing.assert_allclose(along[:3, :3] @ d, factor * d, atol=1e-14)
    across = random_perpendicular(rng, d)
    np.testing.assert_allclose(along[:3, :3] @ across, across, atol=1e-14)
    for m, has_direction in ((uniform, False), (along, True)):
        f, o, found = tft.scale_from_matrix(m)
        assert f == pytest.approx(factor, abs=1e-13)
        assert (found is not None) == has_direction
        assert same(tft.scale_matrix(f, o, found), m)


@pytest.mark.parametrize('seed', SEEDS)
def test_shear(seed: int) -> None:
    rng = np.random.default_rng(seed)
    angle = (rng.random() - 0.5) * 4 * math.pi
    direction = rng.random(3) - 0.5
    point = rng.random(3) - 0.5
    normal = random_perpendicular(rng, direction)
    m = tft.shear_matrix(angle, direction, point, normal)
    assert np.linalg.det(m) == pytest.approx(1.0)
    # the plane is fixed; a point at height h moves by tan(angle) h along the direction
    on_plane = point + random_perpendicular(rng, normal)
    np.testing.assert_allclose(m @ np.append(on_plane, 1), np.append(on_plane, 1), atol=1e-12)
    n = normal / np.linalg.norm(normal)
    d = direction / np.linalg.norm(direction)
    np.testing.assert_allclose((m @ np.append(point + n, 1))[:3], point + n + math.tan(angle) * d,
                               atol=1e-9)
    found = tft.shear_from_matrix(m)
    assert same(tft.shear_matrix(*found), m)
    assert 0.0 <= found[0] < math.pi / 2
    assert found[0] == pytest.approx(math.atan(abs(math.tan(angle))))


@pytest.mark.parametrize('seed', SEEDS)
def test_projection(seed: int) -> None:
    rng = np.random.default_rng(seed)
    point, normal, direction, eye = (rng.random((4, 3)) - 0.5)
    orthogonal = tft.projection_matrix(point, normal)
    np.testing.assert_allclose(tft.projection_matrix((0, 0, 0), (1, 0, 0))[1:, 1:],
                               np.identity(4)[1:, 1:])
    central = tft.projection_matrix(point, normal, perspective=eye)
    pseudo = tft.projection_matrix(point, normal, perspective=eye, pseudo=True)
    assert same(central, orthogonal @ pseudo)
    m = tft.projection_matrix((3, 0, 0), (1, 1, 0), (1, 0, 0))
    v0 = (rng.random((4, 5)) - 0.5) * 20.0
    v0[3] = 1.0
    v1 = m @ v0
    np.testing.assert_allclose(v1[1], v0[1])
    np.testing.assert_allclose(v1[0], 3.0 - v1[1])
    # against the definitions: each image is on the plane and on its line of projection
    n = normal / np.linalg.norm(normal)
    x = homogeneous(rng.random((3, 6)) - 0.5)
    parallel = tft.projection_matrix(point, normal, direction)
    for matrix, line in ((orthogonal, lambda p: n), (parallel, lambda p: direction),
                         (central, lambda p: p - eye)):
        images = matrix @ x
        images = images[:3] / images[3]
        np.testing.assert_allclose((images.T - point) @ n, 0.0, atol=1e-9)
        for p, image in zip(x[:3].T, images.T):
            assert np.linalg.norm(np.cross(image - p, line(p))) <= 1e-9 * (
                1 + np.linalg.norm(image - p))
    np.testing.assert_allclose(orthogonal @ orthogonal, orthogonal, atol=1e-14)
    np.testing.assert_allclose(parallel @ parallel, parallel, atol=1e-9)


@pytest.mark.parametrize('seed', SEEDS)
def test_projection_from_matrix_rebuilds_each_kind(seed: int) -> None:
    rng = np.random.default_rng(seed)
    point, normal, direction, eye = (rng.random((4, 3)) - 0.5)
    for kwargs, pseudo in (({}, False), ({'direction': direction}, False),
                           ({'perspective': eye}, False),
                           ({'perspective': eye, 'pseudo': True}, True)):
        m = tft.projection_matrix(point, normal, **kwargs)
        result = tft.projection_from_matrix(m, pseudo=pseudo)
        assert same(tft.projection_matrix(*result), m, tol=1e-8), kwargs
        got_point, got_normal, got_direction, got_eye, got_pseudo = result
        assert got_pseudo is pseudo
        assert got_point.shape == (4,) and got_point[3] == 1.0
        assert (got_direction is None) == ('direction' not in kwargs)
        assert (got_eye is None) == ('perspective' not in kwargs)
        if got_eye is not None:
            np.testing.assert_allclose(got_eye, eye, atol=1e-9)


@pytest.mark.parametrize('seed', SEEDS)
def test_clip_maps_the_frustum_corners(seed: int) -> None:
    rng = np.random.default_rng(seed)
    frustum = rng.random(6)
    frustum[1] += frustum[0]
    frustum[3] += frustum[2]
    frustum[5] += frustum[4]
    left, right, bottom, top, near, far = frustum
    box = tft.clip_matrix(*frustum)
    np.testing.assert_allclose(box @ (left, bottom, near, 1), (-1, -1, -1, 1), atol=1e-12)
    np.testing.assert_allclose(box @ (right, top, far, 1), (1, 1, 1, 1), atol=1e-12)
    pyramid = tft.clip_matrix(*frustum, perspective=True)
    for corner, expected in (((left, bottom, near), (-1, -1, -1)),
                             ((right, top, near), (1, 1, -1))):
        v = pyramid @ (*corner, 1)
        np.testing.assert_allclose(v[:3] / v[3], expected, atol=1e-10)
    # the far plane: a point of the far plane on the axis of the pyramid maps to z = +1
    v = pyramid @ (far * (left + right) / (2 * near), far * (bottom + top) / (2 * near), far, 1)
    np.testing.assert_allclose(v[:3] / v[3], (0, 0, 1), atol=1e-9)


@pytest.mark.parametrize('seed', SEEDS)
def test_compose_and_decompose(seed: int) -> None:
    rng = np.random.default_rng(seed)
    beta = -1.234
    t = tft.translation_matrix((1, 2, 3))
    r = tft.random_rotation_matrix(rng.random(3))
    z = tft.shear_matrix(beta, (1, 0, 0), (0, 0, 0), (0, 0, 1))
    s = tft.scale_matrix(1.23, (0, 0, 0))
    m = tft.concatenate_matrices(t, r, z, s)
    scale, shear, angles, translate, perspective = tft.decompose_matrix(m)
    np.testing.assert_allclose(scale, 1.23)
    np.testing.assert_allclose(translate, (1, 2, 3))
    np.testing.assert_allclose(shear, (0, math.tan(beta), 0), atol=1e-14)
    assert same(r, tft.euler_matrix(*angles, axes='sxyz'))
    assert perspective is None
    assert same(tft.compose_matrix(scale, shear, angles, translate, perspective), m)
    np.testing.assert_array_equal(
        tft.decompose_matrix(tft.translation_matrix((1, 2, 3)))[3], (1, 2, 3))
    assert tft.decompose_matrix(tft.scale_matrix(0.123))[0][0] == 0.123
    r0 = tft.euler_matrix(1, 2, 3)
    np.testing.assert_allclose(tft.euler_matrix(*tft.decompose_matrix(r0)[2]), r0, atol=1e-15)
    # any parts, perspective too: compose(decompose(M)) is M
    parts = (rng.random(3) - 0.5, rng.random(3) - 0.5, (rng.random(3) - 0.5) * 2 * math.pi,
             rng.random(3) - 0.5, rng.random(4) - 0.5)
    m0 = tft.compose_matrix(*parts)
    assert same(tft.compose_matrix(*tft.decompose_matrix(m0)), m0)
    np.testing.assert_allclose(tft.compose_matrix(*tft.decompose_matrix(m0)), m0, atol=1e-12)


def test_orthogonalization_matrix_has_the_cell() -> None:
    np.testing.assert_allclose(
        tft.orthogonalization_matrix((10.0, 10.0, 10.0), (90.0, 90.0, 90.0))[:3, :3],
        10 * np.identity(3), atol=1e-14)
    rng = np.random.default_rng(3)
    for _ in range(20):
        lengths = rng.random(3) * 20 + 1
        angles = rng.random(3) * 50 + 65
        cell = tft.orthogonalization_matrix(lengths, angles)[:3, :3]
        a, b, c = cell.T
        np.testing.assert_allclose(np.linalg.norm(cell, axis=0), lengths)
        for u, v, angle in ((b, c, angles[0]), (a, c, angles[1]), (a, b, angles[2])):
            cosine = u @ v / (np.linalg.norm(u) * np.linalg.norm(v))
            assert math.degrees(math.acos(cosine)) == pytest.approx(angle)


@pytest.mark.parametrize('seed', SEEDS)
def test_superimposition(seed: int) -> None:
    rng = np.random.default_rng(seed)
    v0 = rng.random((3, 10))
    np.testing.assert_allclose(tft.superimposition_matrix(v0, v0), np.identity(4), atol=1e-12)
    r = tft.random_rotation_matrix(rng.random(3))
    # three points, homogeneous, one per column: the fewest that fix a rotation
    corners = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1))
    v1 = r @ corners
    np.testing.assert_allclose(tft.superimposition_matrix(corners, v1) @ corners, v1,
                               atol=1e-12)
    v0 = homogeneous((rng.random((3, 100)) - 0.5) * 20.0)
    np.testing.assert_allclose(tft.superimposition_matrix(v0, r @ v0) @ v0, r @ v0, atol=1e-10)
    m = tft.concatenate_matrices(tft.translation_matrix(rng.random(3) - 0.5), r,
                                 tft.scale_matrix(rng.random() + 0.1))
    v1 = m @ v0
    noisy = v0.copy()
    noisy[:3] += rng.normal(0.0, 1e-9, (3, 100))
    for usesvd in (True, False):
        got = tft.superimposition_matrix(noisy, v1, scaling=True, usesvd=usesvd)
        np.testing.assert_allclose(got @ noisy, v1, atol=1e-6)
        np.testing.assert_allclose(got, m, atol=1e-8)


def test_random_vector() -> None:
    v = tft.random_vector(10000)
    assert v.shape == (10000,) and (v >= 0.0).all() and (v < 1.0).all()
    assert not (tft.random_vector(10) == tft.random_vector(10)).any()
    np.random.seed(7)
    first = tft.random_vector((2, 3))
    np.random.seed(7)
    np.testing.assert_array_equal(tft.random_vector((2, 3)), first)


@pytest.mark.parametrize('seed', SEEDS)
def test_arcball_drag_turns_by_twice_the_arc(seed: int) -> None:
    rng = np.random.default_rng(seed)
    ball = tft.Arcball(initial=np.identity(4))
    ball.place([320, 320], 320)
    start, end = rng.random((2, 2)) * 400 + 120
    ball.down(start)
    ball.drag(end)
    a = tft.arcball_map_to_sphere(start, [320, 320], 320)
    b = tft.arcball_map_to_sphere(end, [320, 320], 320)
    expected = Rotation.from_rotvec(2 * math.atan2(np.linalg.norm(np.cross(a, b)), a @ b)
                                    * tft.unit_vector(np.cross(a, b)))
    np.testing.assert_allclose(ball.matrix()[:3, :3], expected.as_matrix(), atol=1e-12)
    # next() repeats the last step
    step = ball.matrix()
    ball.next()
    np.testing.assert_allclose(ball.matrix(), step @ step, atol=1e-12)
    # constrained: the rotation is about the axis whose circle is nearest the start
    ball = tft.Arcball(initial=[0, 0, 0, 1])
    ball.place([320, 320], 320)
    axes = [tft.unit_vector(v) for v in rng.random((3, 3)) - 0.5]
    ball.setaxes(*axes)
    ball.setconstrain(True)
    ball.down(start)
    ball.drag(end)
    axis = tft.arcball_nearest_axis(a, axes)
    rotvec = Rotation.from_matrix(ball.matrix()[:3, :3]).as_rotvec()
    assert np.linalg.norm(np.cross(rotvec, axis)) <= 1e-9


def test_arcball_starts_from_a_quaternion_a_matrix_or_a_message() -> None:
    q = [0.1, 0.2, 0.3, 0.9]
    expected = tft.quaternion_matrix(q)
    for initial in (q, np.array(q), SimpleNamespace(x=0.1, y=0.2, z=0.3, w=0.9), expected,
                    expected[:3, :3]):
        np.testing.assert_allclose(tft.Arcball(initial).matrix(), expected, atol=1e-15)
    np.testing.assert_array_equal(tft.Arcball().matrix(), np.identity(4))


# -- property tests against independent references -----------------------------------------------

@SETTINGS
@given(scale=st.tuples(st.floats(0.2, 5.0), st.floats(0.2, 5.0), st.floats(0.2, 5.0)),
       negative=st.booleans(), shear=vectors, angles=vectors,
       translate=vectors, perspective=st.one_of(st.none(), st.tuples(
           st.floats(-0.5, 0.5), st.floats(-0.5, 0.5), st.floats(-0.5, 0.5),
           st.floats(0.5, 2.0))))
def test_decompose_gives_back_what_compose_was_given(scale, negative, shear, angles, translate,
                                                     perspective) -> None:
    scale = (-scale[0],) + scale[1:] if negative else scale
    m = tft.compose_matrix(scale, shear, angles, translate, perspective)
    # the reference: T R Z S with scipy's rotation, then the perspective row
    upper = np.diag(scale) @ np.array(((1, shear[0], shear[1]), (0, 1, shear[2]), (0, 0, 1)))
    affine = np.identity(4)
    affine[:3, :3] = Rotation.from_euler('xyz', angles).as_matrix() @ upper
    affine[:3, 3] = translate
    if perspective is not None:
        affine[3] = np.asarray(perspective) @ affine
    np.testing.assert_allclose(m, affine, rtol=0, atol=1e-12)
    got_scale, got_shear, got_angles, got_translate, got_perspective = tft.decompose_matrix(m)
    np.testing.assert_allclose(got_scale, scale, atol=1e-11)
    np.testing.assert_allclose(got_shear, shear, atol=1e-11)
    np.testing.assert_allclose(Rotation.from_euler('xyz', got_angles).as_matrix(),
                               Rotation.from_euler('xyz', angles).as_matrix(), atol=1e-11)
    np.testing.assert_allclose(got_translate, translate, atol=1e-14)
    if perspective is None:
        assert got_perspective is None
    else:
        np.testing.assert_allclose(got_perspective, perspective, atol=1e-11)


@SETTINGS
@given(seed=st.integers(0, 2 ** 32 - 1), count=st.integers(3, 40),
       scaling=st.booleans(), usesvd=st.booleans(),
       noise=st.sampled_from([0.0, 1e-6, 1e-3]))
def test_superimposition_recovers_the_transform_as_scipy(seed, count, scaling, usesvd,
                                                         noise) -> None:
    rng = np.random.default_rng(seed)
    rotation = Rotation.random(random_state=rng)
    factor = rng.uniform(0.2, 5.0) if scaling else 1.0
    shift = rng.normal(size=3)
    v0 = rng.normal(size=(3, count)) * 2.0
    # points far from a line: at least three non-collinear directions
    v0[:, :3] = np.identity(3) * 3.0
    v1 = factor * rotation.as_matrix() @ v0 + shift[:, None] + rng.normal(
        scale=noise, size=(3, count))
    m = tft.superimposition_matrix(v0, v1, scaling=scaling, usesvd=usesvd)
    got_factor = np.cbrt(np.linalg.det(m[:3, :3]))
    got_rotation = m[:3, :3] / got_factor
    c0 = v0.mean(axis=1)
    c1 = v1.mean(axis=1)
    expected, _ = Rotation.align_vectors((v1 - c1[:, None]).T, (v0 - c0[:, None]).T)
    np.testing.assert_allclose(got_rotation, expected.as_matrix(), atol=1e-9)
    np.testing.assert_allclose(m[:3, 3], c1 - m[:3, :3] @ c0, atol=1e-9)
    assert rotation_error(got_rotation, rotation.as_matrix()) <= 1e-9 + 100 * noise
    if scaling:
        assert got_factor == pytest.approx(factor, rel=1e-9 + 100 * noise)
    else:
        assert got_factor == pytest.approx(1.0, abs=1e-12)


def rotation_error(a, b) -> float:
    """Return the angle of the rotation between two rotation matrices."""
    return float(np.linalg.norm(Rotation.from_matrix(a.T @ b).as_rotvec()))


@SETTINGS
@given(point=vectors, normal=directions, direction=directions, eye=vectors,
       kind=st.sampled_from(['orthogonal', 'parallel', 'perspective', 'pseudo']))
def test_projection_round_trip(point, normal, direction, eye, kind) -> None:
    n = np.asarray(normal) / np.linalg.norm(normal)
    kwargs = {'parallel': {'direction': direction}, 'perspective': {'perspective': eye},
              'pseudo': {'perspective': eye, 'pseudo': True}}.get(kind, {})
    if kind == 'parallel' and abs(np.asarray(direction) @ n) < 0.1 * np.linalg.norm(direction):
        return
    if kind in ('perspective', 'pseudo') and abs((np.asarray(eye) - point) @ n) < 0.1:
        return
    m = tft.projection_matrix(point, normal, **kwargs)
    result = tft.projection_from_matrix(m, pseudo=kind == 'pseudo')
    assert same(tft.projection_matrix(*result), m, tol=1e-8)
    got_point, got_normal, got_direction, got_eye, _ = result
    np.testing.assert_allclose(abs(got_normal @ n), 1.0, atol=1e-9)
    assert (got_point[:3] - point) @ n == pytest.approx(0.0, abs=1e-8)
    if kind == 'parallel':
        # a direction along the normal is an orthogonal projection: direction None
        along = got_normal if got_direction is None else got_direction
        assert np.linalg.norm(np.cross(along, direction)) <= 1e-8 * np.linalg.norm(direction)
    if got_eye is not None:
        np.testing.assert_allclose(got_eye, eye, atol=1e-8)


@SETTINGS
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_the_inverses_raise_or_return_finite_numbers(seed) -> None:
    # any 4x4 matrix, a rank-one perturbation of the identity, or a random transform
    rng = np.random.default_rng(seed)
    candidates = [rng.normal(size=(4, 4)), np.identity(4) + np.outer(
        np.append(rng.normal(size=3), 0), np.append(rng.normal(size=3), 0)),
        tft.compose_matrix(rng.random(3) + 0.5, rng.random(3), rng.random(3), rng.random(3))]
    for matrix in candidates:
        for function, args in ((tft.reflection_from_matrix, ()), (tft.scale_from_matrix, ()),
                               (tft.shear_from_matrix, ()), (tft.projection_from_matrix, ()),
                               (tft.projection_from_matrix, (True,)),
                               (tft.decompose_matrix, ())):
            try:
                result = function(matrix, *args)
            except RotationError:
                continue
            values = [v for v in result if v is not None and not isinstance(v, bool)]
            assert all(np.isfinite(np.hstack(v)).all() for v in values), function.__name__


# -- input types ---------------------------------------------------------------------------------

def test_lists_tuples_float32_and_0d_arrays() -> None:
    expected = tft.reflection_matrix(np.array([1.0, 2, 3]), np.array([0.0, 0, 1]))
    for point, normal in (([1, 2, 3], (0, 0, 1)),
                          (np.array([1, 2, 3], dtype=np.float32), np.array([0, 0, 1]))):
        np.testing.assert_array_equal(tft.reflection_matrix(point, normal), expected)
    np.testing.assert_array_equal(tft.scale_matrix(np.array(2.0), (1, 2, 3)),
                                  tft.scale_matrix(2.0, np.array([1.0, 2, 3])))
    np.testing.assert_allclose(tft.shear_matrix(np.float32(0.5), [1, 0, 0], [0, 0, 0], [0, 0, 1]),
                               tft.shear_matrix(0.5, [1.0, 0, 0], [0.0, 0, 0], [0.0, 0, 1]),
                               atol=1e-7)
    np.testing.assert_array_equal(tft.projection_matrix((0, 0, 0), (1, 0, 0)),
                                  tft.projection_matrix(np.zeros(3), np.array([1.0, 0, 0])))
    np.testing.assert_array_equal(tft.clip_matrix(-1, 1, -1, 1, 1, 2, True),
                                  tft.clip_matrix(*np.array([-1.0, 1, -1, 1, 1, 2]), True))
    m = tft.compose_matrix([1, 2, 3], (0, 0, 0), np.array([0.1, 0.2, 0.3], dtype=np.float32),
                           [1, 2, 3])
    for form in (m.tolist(), tuple(map(tuple, m)), m.astype(np.float32)):
        np.testing.assert_allclose(tft.decompose_matrix(form)[0], (1, 2, 3), rtol=1e-6)
    corners = ((1, 0, 0), (0, 1, 0), (0, 0, 1), (1, 1, 1))
    np.testing.assert_allclose(tft.superimposition_matrix(corners, corners), np.identity(4),
                               atol=1e-15)
    assert tft.orthogonalization_matrix([1, 2, 3], (90, 90, 90)).dtype == np.float64


# -- bad input -----------------------------------------------------------------------------------

LINE = ((0, 1, 2, 3), (0, 2, 4, 6), (0, 0, 0, 0))
BAD = [
    (tft.reflection_matrix, ((0, 0, 0), (0, 0, 0)), 'zero_norm',
     r'normal of non-zero norm, got \(0, 0, 0\)'),
    (tft.reflection_matrix, ((0, 0), (0, 0, 1)), 'shape', r'point of 3 finite numbers'),
    (tft.reflection_matrix, ((0, 0, 0), (0, math.nan, 1)), 'non_finite', r'normal'),
    (tft.reflection_from_matrix, (np.identity(4),), 'shape',
     r'expected a reflection matrix, .*it mirrors nothing'),
    (tft.reflection_from_matrix, (tft.scale_matrix(2.0),), 'shape', r'it is not one'),
    (tft.reflection_from_matrix, (np.identity(3),), 'shape', r'4x4 matrix .* shape \(3, 3\)'),
    (tft.scale_matrix, (2.0, None, (0, 0, 0)), 'zero_norm', r'direction of non-zero norm'),
    (tft.scale_matrix, (math.inf,), 'non_finite', r'factor'),
    (tft.scale_from_matrix, (tft.translation_matrix((1, 2, 3)),), 'shape',
     r'expected a scaling matrix'),
    (tft.scale_from_matrix, (np.diag([2.0, 2.0, 1.0, 1.0]),), 'shape', r'it is not one'),
    (tft.scale_from_matrix, (tft.euler_matrix(0.1, 0.2, 0.3),), 'shape', r'scaling matrix'),
    (tft.shear_matrix, (0.5, (1, 0, 0), (0, 0, 0), (1, 1, 0)), 'shape',
     r'direction perpendicular to the normal, .* at 45 degrees'),
    (tft.shear_matrix, (0.5, (0, 0, 0), (0, 0, 0), (0, 0, 1)), 'zero_norm', r'direction'),
    (tft.shear_from_matrix, (tft.scale_matrix(2.0),), 'shape', r'expected a shear matrix'),
    (tft.shear_from_matrix, (tft.translation_matrix((1, 0, 0)),), 'shape', r'it is not one'),
    (tft.projection_matrix, ((0, 0, 0), (0, 0, 0)), 'zero_norm', r'normal of non-zero norm'),
    (tft.projection_matrix, ((0, 0, 0), (0, 0, 1), (1, 0, 0)), 'shape',
     r'direction not parallel to the plane'),
    (tft.projection_matrix, ((0, 0, 0), (0, 0, 1), None, (1, 2, 0)), 'shape',
     r'perspective point off the plane'),
    (tft.projection_from_matrix, (np.identity(4),), 'shape', r'it projects nothing'),
    (tft.projection_from_matrix, (np.identity(4), True), 'shape',
     r'pseudo-perspective projection matrix, .*no perspective part'),
    (tft.projection_from_matrix, (tft.projection_matrix((0, 0, 0), (0, 0, 1), None, (1, 2, 3),
                                                        True),), 'shape', r'it is not one'),
    (tft.projection_from_matrix, (np.zeros((4, 4)),), 'shape', r'M\[3, 3\] is 0'),
    (tft.clip_matrix, (1, 0, 0, 1, 0, 1), 'shape', r'left < right.*got left 1.0, right 0.0'),
    (tft.clip_matrix, (0, 1, 0, 1, 0, 1, True), 'shape', r'near > 0, got near 0.0'),
    (tft.clip_matrix, (0, 1, 0, 1, 0, math.nan), 'non_finite', r'frustum bounds'),
    (tft.decompose_matrix, (np.diag([1.0, 0.0, 1.0, 1.0]),), 'determinant', r'it is singular'),
    (tft.decompose_matrix, (np.ones((3, 3)),), 'shape', r'4x4 matrix'),
    (tft.compose_matrix, ([1, 2],), 'shape', r'scale: 3 finite numbers'),
    (tft.compose_matrix, (None, None, None, None, [0, 0, 1]), 'shape', r'perspective: 4'),
    (tft.orthogonalization_matrix, ((1, 1, 0), (90, 90, 90)), 'shape', r'lengths above 0'),
    (tft.orthogonalization_matrix, ((1, 1, 1), (30, 30, 100)), 'shape',
     r'angles of a cell, .*no parallelepiped'),
    (tft.orthogonalization_matrix, ((1, 1, 1), (0, 90, 90)), 'shape', r'angles of a cell'),
    (tft.superimposition_matrix, (np.ones((3, 2)), np.ones((3, 2))), 'shape',
     r'N >= 3 points .* shape \(3, 2\)'),
    (tft.superimposition_matrix, (np.ones((3, 4)), np.ones((3, 5))), 'shape',
     r'same shape, got 4 and 5 points'),
    (tft.superimposition_matrix, (LINE, LINE), 'shape', r'on one line or at one point'),
    (tft.superimposition_matrix, (np.ones((3, 4)), np.ones((3, 4))), 'shape', r'one line'),
    (tft.superimposition_matrix, (np.full((3, 4), math.nan), np.ones((3, 4))), 'non_finite',
     r'points'),
    (tft.superimposition_matrix, (np.ones((2, 4)), np.ones((2, 4))), 'shape', r'\(3, N\)'),
    (tft.arcball_map_to_sphere, ((1, 2), (0, 0), 0.0), 'shape', r'radius above 0'),
    (tft.arcball_map_to_sphere, ((1,), (0, 0), 1.0), 'shape', r'window point of 2'),
    (tft.arcball_constrain_to_axis, ((1, 0, 0), (0, 0)), 'shape', r'axis: 3 finite'),
    (tft.arcball_nearest_axis, ((1, 0, 0), []), 'shape', r'at least one axis'),
    (tft.Arcball, ([0, 0, 0, 0],), 'zero_norm', r'non-zero norm'),
    (tft.Arcball, (np.identity(2),), 'shape', r'quaternion'),
]


@pytest.mark.parametrize('function, args, reason, match', BAD,
                         ids=[f'{f.__name__}-{r}-{k}' for k, (f, _, r, _) in enumerate(BAD)])
def test_bad_input_raises_a_clear_error(function, args: tuple, reason: str, match: str) -> None:
    assert_clear_error(function, args, reason, match)
