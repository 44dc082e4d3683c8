"""
Tests of rot_convert.transformations, the drop-in for tf_transformations' rotation functions.

scipy is the reference of the math (property tests for every function, all 24 axes strings
and tuples); the values of tf_transformations 1.1 (on transforms3d 0.4.2, numpy 2.4.6) are
recorded as numbers below, each with the call that produced it. Neither tf_transformations nor
transforms3d is imported here or by the package.
"""

import math
from pathlib import Path
import re
import subprocess
import sys
from types import SimpleNamespace
import warnings

from hypothesis import example, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert import transformations as tft
from rot_convert.core.errors import RotationError
from scipy.spatial.transform import RigidTransform
from scipy.spatial.transform import Rotation
from scipy.spatial.transform import Slerp

ROOT = Path(__file__).resolve().parents[1]
PI = math.pi
S = math.sqrt(0.5)
AXES = list(tft.AXES_TUPLES)
AXES_AND_TUPLES = AXES + list(tft.AXES_TUPLES.values())
ODD_PROPER = ('sxzx', 'syxy', 'szyz', 'rxzx', 'ryxy', 'rzyz')
REBUILD_TOL = 1e-14
SETTINGS = settings(derandomize=True, max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

angles = st.floats(-7.0, 7.0)
unit_floats = st.floats(-1.0, 1.0)
quaternions = st.tuples(unit_floats, unit_floats, unit_floats, unit_floats).filter(
    lambda q: 0.1 < math.hypot(*q))
scales = st.floats(0.01, 100.0)
axes_st = st.sampled_from(AXES_AND_TUPLES)


def name_of(axes) -> str:
    """Return the axes string of an axes string or tuple."""
    return axes if isinstance(axes, str) else {v: k for k, v in tft.AXES_TUPLES.items()}[axes]


def scipy_sequence(axes) -> str:
    """Return scipy's sequence of a tf axes string: 'sxyz' -> 'xyz', 'rzyx' -> 'ZYX'."""
    name = name_of(axes)
    return name[1:] if name[0] == 's' else name[1:].upper()


def rotation_angle(a, b) -> float:
    """Return the angle of the rotation between two 3x3 (or 4x4) rotation matrices."""
    r = np.asarray(a)[:3, :3].T @ np.asarray(b)[:3, :3]
    v = (r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1])
    return abs(math.atan2(math.hypot(*v), np.trace(r) - 1.0))


def same_up_to_sign(a, b, tol=1e-12) -> bool:
    """Tell whether two quaternions are equal or opposite to ``tol``."""
    a = np.asarray(a)
    b = np.asarray(b)
    return min(np.abs(a - b).max(), np.abs(a + b).max()) <= tol


def tf_branch_of_scipy(axes, e) -> tuple:
    """Return scipy's Euler angles on tf_transformations' branch of the middle angle."""
    a, b, c = e
    if name_of(axes) in ODD_PROPER:
        return (a + PI, -b, c + PI)
    return (a, b, c)


def assert_same_angles(got, expected, tol=1e-9) -> None:
    """Assert two angle triples equal modulo 2 pi."""
    for g, e in zip(got, expected):
        assert abs(math.remainder(g - e, 2.0 * PI)) <= tol, (got, expected)


# -- values of tf_transformations, recorded ----------------------------------------------------

#: (call, result of tf_transformations 1.1) for calls whose result is unique.
TF_VALUES = [
    ('quaternion_from_euler(1, 2, 3, "ryxz")',
     (0.31062245106570396, -0.7182870182434113, 0.4444351134430007, 0.4359528440735657)),
    ('quaternion_from_euler(0.1, 0.2, 0.3)',
     (0.034270798550482096, 0.10602051106179562, 0.14357217502739192, 0.9833474432563558)),
    # the sign: w < 0 as the product of the three half-angle quaternions gives it
    ('quaternion_from_euler(3.0, -2.5, 4.0, "szyz")',
     (0.45496746226165646, -0.8328123534486356, -0.11060979604372836, -0.2952857349173813)),
    ('euler_matrix(1, 2, 3, "syxz")[:3, :3].ravel()',
     (-0.642872836134547, 0.05872664492762098, -0.7637183366502791, -0.6812427202564033,
      0.411982245665683, 0.6051272472413688, 0.35017548837401463, 0.9092974268256817,
      -0.2248450953661529)),
    ('euler_matrix(1, 2, 3, (0, 1, 0, 1))[:3, :3].ravel()',
     (-0.2248450953661529, 0.6051272472413688, -0.7637183366502791, 0.9092974268256817,
      0.411982245665683, 0.05872664492762098, 0.35017548837401463, -0.6812427202564033,
      -0.642872836134547)),
    # the six odd-parity proper sequences: middle angle in [-pi, 0]
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "sxzx")',
     (-2.44293282886833, -0.7578496013108427, 2.664247271216121)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "syxy")',
     (-1.6738779353175968, -0.6608452958229668, 2.1112158270654806)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "szyz")',
     (-2.356194490192345, -0.46295472794035675, 2.9996955989856295)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "rxzx")',
     (2.664247271216121, -0.7578496013108427, -2.44293282886833)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "ryxy")',
     (2.1112158270654806, -0.6608452958229668, -1.6738779353175968)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "rzyz")',
     (2.9996955989856295, -0.46295472794035675, -2.356194490192345)),
    # even-parity proper and Tait-Bryan sequences, the quaternion not unit (norm 0.995)
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "sxyx")',
     (-0.8721365020734333, 0.7578496013108427, 1.0934509444212248)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "rzxz")',
     (1.4288992721907328, 0.46295472794035675, -0.7853981633974483)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9])',
     (0.3392926144540447, 0.3212885892648103, 0.6989996140390012)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "rzyx")',
     (0.6989996140390012, 0.3212885892648103, 0.3392926144540447)),
    ('euler_from_quaternion([0.1, 0.2, 0.3, 0.9], "syxz")',
     (0.3392926144540447, 0.3212885892648103, 0.5880026035475675)),
    ('euler_from_quaternion([0.0, 0.0, 2.0, 2.0])', (0.0, 0.0, 1.5707963267948966)),
    # exact gimbal lock: static axes set the third angle to 0, rotating axes the first
    ('euler_from_quaternion(quaternion_from_euler(0.3, pi / 2, 0.2))',
     (0.10000000000000002, 1.5707963267948966, 0.0)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, -pi / 2, 0.2))',
     (0.5000000000000001, -1.5707963267948966, 0.0)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, pi / 2, 0.2, "rzyx"), "rzyx")',
     (0.0, 1.5707963267948966, -0.10000000000000002)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, 0.0, 0.2, "szyz"), "szyz")',
     (0.49999999999999994, 0.0, 0.0)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, -pi, 0.2, "szyz"), "szyz")',
     (0.09999999999999999, -3.141592653589793, 0.0)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, -pi, 0.2, "rzyz"), "rzyz")',
     (0.0, -3.141592653589793, -0.09999999999999999)),
    ('euler_from_quaternion(quaternion_from_euler(0.3, pi, 0.2, "rzxz"), "rzxz")',
     (0.0, 3.141592653589793, -0.09999999999999999)),
    ('euler_from_matrix(euler_matrix(0.3, pi / 2, 0.2))',
     (0.10000000000000002, 1.5707963267948966, 0.0)),
    ('euler_from_matrix(euler_matrix(0.3, pi / 2, 0.2, "rzyx"), "rzyx")',
     (0.0, 1.5707963267948966, -0.10000000000000002)),
    ('quaternion_from_matrix(rotation_matrix(0.123, (1, 2, 3)))',
     (0.016426207136339906, 0.03285241427268004, 0.04927862140901966, 0.9981094709838183)),
    ('quaternion_from_matrix(np.diag([1.0, -1, -1, 1]))', (1.0, 0.0, 0.0, 0.0)),
    ('quaternion_from_matrix(np.diag([-1.0, 1, -1, 1]))', (0.0, 1.0, 0.0, 0.0)),
    ('quaternion_from_matrix(np.diag([-1.0, -1, 1, 1]))', (0.0, 0.0, 1.0, 0.0)),
    ('quaternion_matrix([0.1, 0.2, 0.3, 0.9])[:3, :3].ravel()',
     (0.7263157894736842, -0.5263157894736842, 0.4421052631578948, 0.6105263157894737,
      0.7894736842105263, -0.06315789473684211, -0.3157894736842105, 0.3157894736842105,
      0.8947368421052632)),
    ('quaternion_multiply([1, -2, 3, 4], [-5, 6, 7, 8])', (-44.0, -14.0, 48.0, 28.0)),
    ('quaternion_inverse([1.0, -2, 3, 4])',
     (-0.03333333333333333, 0.06666666666666667, -0.1, 0.13333333333333333)),
    ('quaternion_about_axis(0.123, (1, 0, 0))',
     (0.061461239268365025, 0.0, 0.0, 0.9981094709838179)),
    ('quaternion_about_axis(4.0, (0, 0, 2))', (0.0, 0.0, 0.9092974268256817, -0.4161468365471424)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 0.5)',
     (0.0, 0.0, 0.38268343236508984, 0.9238795325112868)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], -0.5)',
     (0.0, 0.0, -0.38268343236508984, 0.9238795325112867)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 1.5)',
     (0.0, 0.0, 0.9238795325112868, 0.38268343236508984)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 0.25, 2)',
     (0.0, 0.0, 0.9807852804032308, -0.19509032201612853)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, -S, -S], 0.5)',
     (0.0, 0.0, 0.38268343236508984, 0.9238795325112868)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, -S, -S], 0.5, 0, False)',
     (0.0, 0.0, -0.9238795325112867, 0.3826834323650896)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, -S, -S], 2.0, 0, False)', (0.0, 0.0, 1.0, 0.0)),
    ('quaternion_slerp([0, 0, 0, 1], [0, 0, -S, -S], 1.0)', (0.0, 0.0, -S, -S)),
    ('quaternion_slerp([0.1, 0.2, 0.3, 0.9], [-0.5, 0.4, 0.1, -0.6], 0.3)',
     (0.2757405428577161, -0.0015080086472174792, 0.19523409215869147, 0.9411952657092064)),
    ('quaternion_slerp([0.1, 0.2, 0.3, 0.9], [-0.5, 0.4, 0.1, -0.6], 0.3, 0, False)',
     (-0.288637954685726, 0.5764154572314679, 0.45259055491758765, 0.6161129290794574)),
    ('quaternion_slerp([0.1, 0.2, 0.3, 0.9], [-0.5, 0.4, 0.1, -0.6], -0.4)',
     (-0.1392366236998887, 0.4505761125651111, 0.415489397431635, 0.7777936037460483)),
    ('rotation_matrix(0.5, [0, 0, 1], [1, 2, 3]).ravel()',
     (0.8775825618903728, -0.479425538604203, 0.0, 1.0812685153180333, 0.479425538604203,
      0.8775825618903728, 0.0, -0.23459066238494852, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0)),
    ('np.hstack(rotation_from_matrix(rotation_matrix(0.5, [0, 0, 1], [1, 2, 3])))',
     (0.5, 0.0, 0.0, 1.0, 1.0, 2.0, 0.0, 1.0)),
    ('random_quaternion([0.1, 0.2, 0.3])',
     (0.9022514325113185, 0.2931592613772822, 0.3007504775037729, -0.09771975379242738)),
]


@pytest.mark.parametrize('call, expected', TF_VALUES, ids=[c for c, _ in TF_VALUES])
def test_equals_tf_transformations(call: str, expected: tuple) -> None:
    names = {name: getattr(tft, name) for name in tft.__all__}
    got = eval(call, {**names, 'np': np, 'pi': PI, 'S': S})  # noqa: S307 (a literal table)
    np.testing.assert_allclose(np.ravel(got), expected, rtol=0, atol=2e-15)


def test_rotation_from_matrix_may_flip_angle_and_direction_against_tf() -> None:
    # tf_transformations: rotation_from_matrix(rotation_matrix(2.0, [1, 1, 0], [0, 0, 1]))
    # = (-2.0, (-0.7071067811865479, -0.707106781186547, -5.8e-17),
    #    (-0.14671821722367462, -0.14671821722367365, 1.0000000000000002, 1.0)): the same
    # rotation as ours, and another point of the same axis.
    matrix = tft.rotation_matrix(2.0, [1, 1, 0], [0, 0, 1])
    angle, direction, point = tft.rotation_from_matrix(matrix)
    assert angle == pytest.approx(2.0, abs=1e-15)
    np.testing.assert_allclose(direction, (S, S, 0.0), atol=1e-15)
    tf_point = np.array((-0.14671821722367462, -0.14671821722367365, 1.0000000000000002))
    along = np.cross(tf_point - point[:3], direction)
    np.testing.assert_allclose(along, 0.0, atol=1e-14)
    np.testing.assert_allclose(point, (0.0, 0.0, 1.0, 1.0), atol=1e-15)
    np.testing.assert_allclose(tft.rotation_matrix(angle, direction, point), matrix, atol=1e-15)


# -- hand-checked values ---------------------------------------------------------------------

HAND = [
    ('identity', tft.quaternion_from_euler(0, 0, 0), (0, 0, 0, 1)),
    ('90 deg about x', tft.quaternion_from_euler(PI / 2, 0, 0), (S, 0, 0, S)),
    ('90 deg about y', tft.quaternion_from_euler(0, PI / 2, 0), (0, S, 0, S)),
    ('90 deg about z', tft.quaternion_from_euler(0, 0, PI / 2), (0, 0, S, S)),
    ('about x, axis', tft.quaternion_about_axis(PI / 2, [2, 0, 0]), (S, 0, 0, S)),
    ('about y, rotating', tft.quaternion_from_euler(0, PI / 2, 0, 'rzyx'), (0, S, 0, S)),
    ('270 deg: w < 0', tft.quaternion_about_axis(1.5 * PI, [0, 0, 1]), (0, 0, S, -S)),
    ('Euler of identity', tft.euler_from_quaternion([0, 0, 0, 1]), (0, 0, 0)),
    ('Euler of 90 about z', tft.euler_from_quaternion([0, 0, S, S]), (0, 0, PI / 2)),
    ('szyz of 90 about z', tft.euler_from_quaternion([0, 0, S, S], 'szyz'), (PI / 2, 0, 0)),
    ('szyz of 90 about y', tft.euler_from_quaternion([0, S, 0, S], 'szyz'), (PI, -PI / 2, PI)),
    ('szyz of -90 about y', tft.euler_from_quaternion([0, -S, 0, S], 'szyz'), (0, -PI / 2, 0)),
    ('sxyz at pitch 90', tft.euler_from_quaternion([0, S, 0, S]), (0, PI / 2, 0)),
    ('rzyx at pitch 90: first 0', tft.euler_from_quaternion(
        tft.quaternion_from_euler(0.5, PI / 2, 0, 'rzyx'), 'rzyx'), (0, PI / 2, -0.5)),
    ('sxyz at pitch 90: third 0', tft.euler_from_quaternion(
        tft.quaternion_from_euler(0, PI / 2, 0.5)), (-0.5, PI / 2, 0)),
    ('half turn about x', tft.quaternion_from_matrix(np.diag([1.0, -1, -1])), (1, 0, 0, 0)),
    ('half turn about x+y', tft.quaternion_from_matrix(
        [[0, 1, 0], [1, 0, 0], [0, 0, -1]]), (S, S, 0, 0)),
    ('product: z90 after x90', tft.quaternion_multiply([0, 0, S, S], [S, 0, 0, S]),
     (0.5, 0.5, 0.5, 0.5)),
    ('slerp halfway to z90', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 0.5),
     (0, 0, math.sin(PI / 8), math.cos(PI / 8))),
    # spin 1: a turn more of the rotation, 45 + 180 deg halfway
    ('slerp spin 1', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 0.5, 1),
     (0, 0, math.sin(5 * PI / 8), math.cos(5 * PI / 8))),
    ('slerp spin -1', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 0.5, -1),
     (0, 0, math.sin(-3 * PI / 8), math.cos(-3 * PI / 8))),
    # the long way to z90 (given as its opposite): -270 deg, halfway -135 deg
    ('slerp the long way', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, -S, -S], 0.5, 0, False),
     (0, 0, -math.sin(3 * PI / 8), math.cos(3 * PI / 8))),
    ('slerp shortest of the opposite', tft.quaternion_slerp(
        [0, 0, 0, 1], [0, 0, -S, -S], 0.5), (0, 0, math.sin(PI / 8), math.cos(PI / 8))),
    ('slerp fraction -1', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], -1.0),
     (0, 0, -S, S)),
    ('slerp fraction 2', tft.quaternion_slerp([0, 0, 0, 1], [0, 0, S, S], 2.0), (0, 0, 1, 0)),
    ('slerp same rotation', tft.quaternion_slerp([0, 0, 1, 0], [0, 0, -1, 0], 0.3),
     (0, 0, 1, 0)),
    ('slerp non-unit inputs', tft.quaternion_slerp([0, 0, 0, 2], [0, 0, 3, 3], 0.5),
     (0, 0, math.sin(PI / 8), math.cos(PI / 8))),
    ('conjugate', tft.quaternion_conjugate([1, 2, 3, 4]), (-1, -2, -3, 4)),
    ('inverse', tft.quaternion_inverse([0, 0, 0, 2]), (0, 0, 0, 0.5)),
    ('translation', tft.translation_from_matrix(tft.translation_matrix([1, 2, 3])), (1, 2, 3)),
    ('norm', tft.vector_norm([3, 4]), (5,)),
    ('unit', tft.unit_vector([0, 3, 4]), (0, 0.6, 0.8)),
]


@pytest.mark.parametrize('case, got, expected', HAND, ids=[c for c, _, _ in HAND])
def test_hand_checked_values(case: str, got, expected: tuple) -> None:
    np.testing.assert_allclose(np.ravel(got), expected, rtol=0, atol=1e-15)


def test_90_degree_matrices_about_each_axis() -> None:
    for k, (x, y, z) in enumerate(((1, 0, 0), (0, 1, 0), (0, 0, 1))):
        angles = [0.0, 0.0, 0.0]
        angles[k] = PI / 2
        expected = np.identity(4)
        expected[:3, :3] = np.round(Rotation.from_rotvec(np.array((x, y, z)) * PI / 2)
                                    .as_matrix())
        np.testing.assert_allclose(tft.euler_matrix(*angles), expected, atol=3e-16)
        np.testing.assert_allclose(tft.rotation_matrix(PI / 2, (x, y, z)), expected, atol=3e-16)


# -- properties against scipy ----------------------------------------------------------------

@SETTINGS
@given(angles, angles, angles, axes_st)
def test_euler_to_quaternion_and_matrix_match_scipy(ai: float, aj: float, ak: float,
                                                    axes) -> None:
    reference = Rotation.from_euler(scipy_sequence(axes), (ai, aj, ak))
    q = tft.quaternion_from_euler(ai, aj, ak, axes)
    assert same_up_to_sign(q, reference.as_quat())
    matrix = tft.euler_matrix(ai, aj, ak, axes)
    np.testing.assert_allclose(matrix[:3, :3], reference.as_matrix(), atol=1e-14)
    np.testing.assert_array_equal(matrix[3], (0, 0, 0, 1))
    np.testing.assert_array_equal(matrix[:3, 3], 0)
    np.testing.assert_allclose(tft.quaternion_matrix(q), matrix, atol=1e-15)


@SETTINGS
@given(quaternions, scales, axes_st)
def test_euler_from_quaternion_and_matrix_match_scipy(q: tuple, scale: float, axes) -> None:
    q = np.array(q) * scale
    reference = Rotation.from_quat(q)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        expected = tf_branch_of_scipy(axes, reference.as_euler(scipy_sequence(axes)))
    # within 1e-7 rad of lock scipy zeroes its third angle (tf the first of rotating axes):
    # only the rebuilt rotation is compared there
    scipy_locked = bool(caught)
    from_q = tft.euler_from_quaternion(q, axes)
    from_m = tft.euler_from_matrix(reference.as_matrix(), axes)
    assert isinstance(from_q, tuple) and all(isinstance(a, float) for a in from_q)
    for got in (from_q, from_m):
        if not scipy_locked:
            assert_same_angles(got, expected)
        assert rotation_angle(tft.euler_matrix(*got, axes=axes), reference.as_matrix()) \
            <= REBUILD_TOL
        middle = got[1]
        if name_of(axes) in ODD_PROPER:
            assert -PI <= middle <= 0.0
        elif name_of(axes)[1] == name_of(axes)[3]:
            assert 0.0 <= middle <= PI
        else:
            assert -PI / 2 <= middle <= PI / 2
        assert all(-PI <= a <= PI for a in got)


@SETTINGS
@given(quaternions, scales)
def test_quaternion_matrix_and_back_match_scipy(q: tuple, scale: float) -> None:
    q = np.array(q) * scale
    reference = Rotation.from_quat(q)
    matrix = tft.quaternion_matrix(q)
    np.testing.assert_allclose(matrix[:3, :3], reference.as_matrix(), atol=1e-15)
    back = tft.quaternion_from_matrix(matrix)
    assert back[3] >= 0.0
    assert same_up_to_sign(back, reference.as_quat(), tol=1e-15)
    np.testing.assert_allclose(tft.quaternion_from_matrix(matrix[:3, :3]), back, atol=0)


@SETTINGS
@given(quaternions, quaternions, scales)
def test_algebra_matches_scipy(q1: tuple, q0: tuple, scale: float) -> None:
    q1 = np.array(q1) * scale
    q0 = np.array(q0)
    product = tft.quaternion_multiply(q1, q0)
    # the plain Hamilton product of the values given
    np.testing.assert_allclose(np.linalg.norm(product),
                               np.linalg.norm(q1) * np.linalg.norm(q0), rtol=1e-14)
    expected = (Rotation.from_quat(q1) * Rotation.from_quat(q0)).as_quat()
    assert same_up_to_sign(product / np.linalg.norm(product), expected)
    conjugate = tft.quaternion_conjugate(q1)
    assert same_up_to_sign(conjugate / np.linalg.norm(q1), Rotation.from_quat(q1).inv().as_quat())
    inverse = tft.quaternion_inverse(q1)
    np.testing.assert_allclose(tft.quaternion_multiply(q1, inverse), (0, 0, 0, 1), atol=1e-14)
    # to rounding; a subnormal component has fewer digits (atol: a few of its ulps, 5e-324)
    np.testing.assert_allclose(inverse, conjugate / np.dot(q1, q1), rtol=1e-15, atol=1e-321)


@SETTINGS
@given(quaternions, quaternions, st.floats(-1.5, 2.5), st.integers(-2, 2), st.booleans())
# Close quaternions with a spin: the weights of q0 and q1 are ~1e6 and cancel.
@example((1.0, 0.0, 0.0, 0.0), (1.0, 1e-06, 0.0, 0.0), 0.25, 1, False)
def test_slerp_matches_scipy(qa: tuple, qb: tuple, fraction: float, spin: int,
                             shortestpath: bool) -> None:
    q0 = np.array(qa) / np.linalg.norm(qa)
    q1 = np.array(qb) / np.linalg.norm(qb)
    result = tft.quaternion_slerp(qa, qb, fraction, spin, shortestpath)
    assert np.linalg.norm(result) == pytest.approx(1.0, abs=1e-14)
    if abs(abs(np.dot(q0, q1)) - 1.0) < 1e-9 or fraction in (0.0, 1.0):
        return
    target = -q1 if shortestpath and np.dot(q0, q1) < 0 else q1
    relative = Rotation.from_quat(q0).inv() * Rotation.from_quat(target)
    # the quaternion q0* target, with w >= 0 when the path is the shorter one
    step = tft.quaternion_multiply(tft.quaternion_conjugate(q0), target)
    theta = math.atan2(np.linalg.norm(step[:3]), step[3])          # in [0, pi]
    axis = step[:3] / np.linalg.norm(step[:3])
    expected = Rotation.from_quat(q0) * Rotation.from_rotvec(
        axis * 2.0 * fraction * (theta + spin * PI))
    assert rotation_angle(Rotation.from_quat(result).as_matrix(), expected.as_matrix()) < 1e-12
    if spin == 0 and shortestpath:
        scipy_slerp = Slerp([0.0, 1.0], Rotation.concatenate([Rotation.from_quat(q0),
                                                              Rotation.from_quat(q1)]))
        if 0.0 <= fraction <= 1.0:
            assert rotation_angle(Rotation.from_quat(result).as_matrix(),
                                  scipy_slerp(fraction).as_matrix()) < 1e-12
        assert relative.magnitude() <= PI + 1e-12


@SETTINGS
@given(angles, st.tuples(unit_floats, unit_floats, unit_floats).filter(
    lambda v: math.hypot(*v) > 0.1), st.tuples(angles, angles, angles))
def test_axis_rotations_match_scipy(angle: float, axis: tuple, point: tuple) -> None:
    unit = np.array(axis) / np.linalg.norm(axis)
    reference = Rotation.from_rotvec(unit * angle)
    q = tft.quaternion_about_axis(angle, axis)
    assert same_up_to_sign(q, reference.as_quat())
    assert q[3] == pytest.approx(math.cos(angle / 2), abs=1e-15)   # the sign of eq. cos(a/2)
    matrix = tft.rotation_matrix(angle, axis, point)
    expected = RigidTransform.from_translation(point) * RigidTransform.from_rotation(
        reference) * RigidTransform.from_translation(-np.array(point))
    np.testing.assert_allclose(matrix, expected.as_matrix(), atol=1e-13)
    got_angle, direction, got_point = tft.rotation_from_matrix(matrix)
    assert 0.0 <= got_angle <= PI
    assert got_angle == pytest.approx(reference.magnitude(), abs=1e-12)
    np.testing.assert_allclose(tft.rotation_matrix(got_angle, direction, got_point), matrix,
                               atol=1e-12)
    assert got_point[3] == 1.0 and abs(np.dot(got_point[:3], direction)) < 1e-9


@SETTINGS
@given(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0, 1)))
def test_random_rotations_match_scipy(rand: tuple) -> None:
    q = tft.random_quaternion(rand)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)
    np.testing.assert_allclose(tft.random_rotation_matrix(rand)[:3, :3],
                               Rotation.from_quat(q).as_matrix(), atol=1e-15)
    np.random.seed(7)
    first = tft.random_quaternion()
    np.random.seed(7)
    np.testing.assert_array_equal(tft.random_quaternion(np.random.rand(3)), first)


@SETTINGS
@given(quaternions, st.tuples(angles, angles, angles), quaternions,
       st.tuples(angles, angles, angles))
def test_pose_helpers_match_scipy(qa: tuple, ta: tuple, qb: tuple, tb: tuple) -> None:
    a = RigidTransform.from_components(ta, Rotation.from_quat(qa))
    b = RigidTransform.from_components(tb, Rotation.from_quat(qb))
    ma = tft.concatenate_matrices(tft.translation_matrix(ta), tft.quaternion_matrix(qa))
    mb = tft.concatenate_matrices(tft.translation_matrix(tb), tft.quaternion_matrix(qb))
    np.testing.assert_allclose(ma, a.as_matrix(), atol=1e-14)
    np.testing.assert_allclose(tft.concatenate_matrices(ma, mb), (a * b).as_matrix(), atol=1e-13)
    np.testing.assert_allclose(tft.inverse_matrix(ma), a.inv().as_matrix(), atol=1e-13)
    np.testing.assert_allclose(tft.translation_from_matrix(ma), ta, atol=0)
    assert tft.is_same_transform(ma, 2.0 * ma)
    assert not tft.is_same_transform(ma, mb) or np.allclose(ma, mb)
    np.testing.assert_array_equal(tft.identity_matrix(), np.identity(4))
    np.testing.assert_array_equal(tft.concatenate_matrices(), np.identity(4))


def test_vectors_as_tf_transformations() -> None:
    v = np.arange(1.0, 25.0).reshape(2, 3, 4)
    for axis in (None, 0, 1, 2, -1):
        norms = np.sqrt(np.sum(v * v, axis=axis))
        np.testing.assert_allclose(tft.vector_norm(v, axis=axis), np.atleast_1d(norms))
        out = np.empty_like(norms)
        assert tft.vector_norm(v, axis=axis, out=out) is None
        np.testing.assert_allclose(out, norms)
        unit = v / (np.expand_dims(norms, axis) if axis is not None else norms)
        np.testing.assert_allclose(tft.unit_vector(v, axis=axis), unit)
        out = np.empty_like(v)
        assert tft.unit_vector(v, axis=axis, out=out) is None
        np.testing.assert_allclose(out, unit)
    assert tft.vector_norm([]) == 0.0 and list(tft.unit_vector([])) == []
    assert tft.vector_norm([1e300, 1e300]) == pytest.approx(math.sqrt(2) * 1e300)


# -- gimbal lock -----------------------------------------------------------------------------

MARGINS = [0.0, 1e-17, 1e-16, 4e-16, 1e-15, 1e-14, 1e-13, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4]


def singular_middles(axes) -> list:
    """Return the singular values of the middle angle of an axes string, as tf returns it."""
    name = name_of(axes)
    if name[1] != name[3]:
        return [PI / 2, -PI / 2]
    return [0.0, -PI] if name in ODD_PROPER else [0.0, PI]


@pytest.mark.parametrize('axes', AXES_AND_TUPLES, ids=str)
def test_gimbal_lock_sweep_rebuilds_to_1e_14(axes) -> None:
    worst = 0.0
    for singular in singular_middles(axes):
        inward = -math.copysign(1.0, singular) if singular else (
            -1.0 if name_of(axes) in ODD_PROPER else 1.0)
        for margin in MARGINS:
            middle = singular + inward * margin
            for first, third in ((0.3, 0.2), (-2.5, 1.0), (3.0, -3.1), (0.0, 0.7)):
                q = tft.quaternion_from_euler(first, middle, third, axes)
                expected = tft.quaternion_matrix(q)
                for got in (tft.euler_from_quaternion(q, axes),
                            tft.euler_from_matrix(expected, axes)):
                    worst = max(worst, rotation_angle(tft.euler_matrix(*got, axes=axes),
                                                      expected))
    assert worst <= REBUILD_TOL


@pytest.mark.parametrize('axes', AXES, ids=str)
def test_at_exact_lock_the_angle_set_to_0(axes: str) -> None:
    for singular in singular_middles(axes):
        q = tft.quaternion_from_euler(0.4, singular, 0.9, axes)
        for got in (tft.euler_from_quaternion(q, axes),
                    tft.euler_from_matrix(tft.quaternion_matrix(q), axes)):
            zeroed = 2 if axes[0] == 's' else 0
            assert got[zeroed] == 0.0, got
            assert got[1] == pytest.approx(singular, abs=1e-15)
            assert rotation_angle(tft.euler_matrix(*got, axes=axes),
                                  tft.quaternion_matrix(q)) <= REBUILD_TOL


# -- bad input -------------------------------------------------------------------------------

BAD = [
    (tft.euler_from_quaternion, ([0, 0, 0, 0],), 'zero_norm',
     r'quaternion \(x, y, z, w\) of non-zero norm, got \(0, 0, 0, 0\)'),
    (tft.quaternion_matrix, ([0.0, 0.0, 0.0, 0.0],), 'zero_norm', r'no direction'),
    (tft.quaternion_slerp, ([0, 0, 0, 1], [0, 0, 0, 0], 0.5), 'zero_norm', r'non-zero norm'),
    (tft.quaternion_inverse, ([0, 0, 0, 0],), 'zero_norm', r'it has no inverse'),
    (tft.euler_from_quaternion, ([0, 0, math.nan, 1],), 'non_finite',
     r'4 finite numbers \(x, y, z, w\), got \(0, 0, nan, 1\)'),
    (tft.quaternion_matrix, ([math.inf, 0, 0, 1],), 'non_finite', r'got \(inf, 0, 0, 1\)'),
    (tft.quaternion_multiply, ([0, 0, 0, 1], [0, math.nan, 0, 1]), 'non_finite', r'nan'),
    (tft.euler_from_quaternion, ([0, 0, 1],), 'shape', r'\(x, y, z, w\), got 3 values'),
    (tft.quaternion_about_axis, (0.5, [0, 0, 0]), 'zero_norm',
     r'axis of non-zero norm, got \(0, 0, 0\)'),
    (tft.rotation_matrix, (0.5, [0, 0, 0]), 'zero_norm', r'axis of non-zero norm'),
    (tft.unit_vector, ([0, 0, 0],), 'zero_norm', r'vector of non-zero norm'),
    (tft.quaternion_from_matrix, (np.diag([1.0, 1, -1, 1]),), 'determinant',
     r'det -1.*a reflection'),
    (tft.euler_from_matrix, (np.diag([-1.0, -1, -1]),), 'determinant', r'reflection'),
    (tft.euler_from_matrix, (2.0 * np.identity(4),), 'orthonormality',
     r'\|\|R\^T R - I\|\|_F <= 0.1, got .* with error 5.2'),
    (tft.quaternion_from_matrix, ([[1, 0.5, 0], [0, 1, 0], [0, 0, 1]],), 'orthonormality',
     r'error 0.7'),
    (tft.quaternion_from_matrix, (np.zeros((3, 3)),), 'determinant', r'det 0'),
    (tft.euler_from_matrix, (np.identity(5),), 'shape', r'3x3 or 4x4 .* shape \(5, 5\)'),
    (tft.euler_from_matrix, ([[1, 0], [0, 1]],), 'shape', r'3x3 or 4x4 rotation matrix'),
    (tft.euler_from_quaternion, ([0, 0, 0, 1], 'xyz'), 'sequence',
     r"one of the 24 strings 'sxyz'.*; got 'xyz'"),
    (tft.euler_matrix, (0, 0, 0, (0, 0, 0, 2)), 'sequence', r'got \(0, 0, 0, 2\)'),
    (tft.quaternion_from_euler, (0, 0, 0, 'sxyy'), 'sequence', r"got 'sxyy'"),
    (tft.quaternion_from_euler, (0, math.nan, 0), 'non_finite', r'Euler angles'),
    (tft.quaternion_from_euler, (0, '1', 0), 'shape', r'is str, not a real number'),
    (tft.quaternion_from_euler, (True, 0, 0), 'shape', r'is bool, not a real number'),
    (tft.random_quaternion, ([0.5, 0.5, 1.5],), 'shape', r'3 finite numbers in \[0, 1\]'),
    (tft.rotation_from_matrix, (tft.translation_matrix([0, 0, 1])
                                @ tft.rotation_matrix(0.5, [0, 0, 1]),), 'shape',
     r'has 1 along the axis'),
    (tft.rotation_from_matrix, (tft.translation_matrix([1, 0, 0]),), 'shape',
     r'rotation about a point'),
    (tft.rotation_matrix, (0.5, [0, 0, 1], [1, 2, 3, 2]), 'shape', r'homogeneous point'),
    (tft.inverse_matrix, (np.zeros((4, 4)),), 'determinant', r'singular'),
    (tft.inverse_matrix, (np.ones((3, 4)),), 'shape', r'square matrix .* shape \(3, 4\)'),
    (tft.concatenate_matrices, (np.identity(4), [[1, 2], [3, 4]]), 'shape', r'4x4'),
    (tft.is_same_transform, (np.identity(4), np.zeros((4, 4))), 'shape', r'M\[3, 3\] != 0'),
    (tft.translation_from_matrix, (np.full((4, 4), np.nan),), 'non_finite', r'4x4 matrix'),
    (tft.translation_matrix, ([1, 2],), 'shape', r'3 finite numbers \(x, y, z\)'),
    (tft.vector_norm, ([1, 'a'],), 'shape', r'not real numbers'),
    (tft.quaternion_slerp, ([0, 0, 0, 1], [0, 0, 1, 0], math.nan), 'non_finite', r'fraction'),
]


def assert_clear_error(function, args: tuple, reason: str, match: str) -> None:
    """Assert that ``function(*args)`` raises one RotationError, a ValueError, as expected."""
    with pytest.raises(RotationError, match=match) as caught:
        function(*args)
    assert caught.value.reason == reason
    assert isinstance(caught.value, ValueError)


@pytest.mark.parametrize('function, args, reason, match', BAD,
                         ids=[f'{f.__name__}-{r}-{k}' for k, (f, _, r, _) in enumerate(BAD)])
def test_bad_input_raises_a_clear_error(function, args: tuple, reason: str, match: str) -> None:
    assert_clear_error(function, args, reason, match)


def test_rotation_from_matrix_of_a_subnormal_angle() -> None:
    angle, direction, point = tft.rotation_from_matrix(tft.rotation_matrix(2e-311, [0, 0, 1]))
    assert angle == pytest.approx(2e-311, rel=1e-6)
    np.testing.assert_array_equal(point, (0, 0, 0, 1))
    matrix = tft.rotation_matrix(1e-310, [0, 0, 1])
    matrix[0, 3] = 1e-5
    with pytest.raises(RotationError, match=r'too small for a point'):
        tft.rotation_from_matrix(matrix)


def test_a_zero_axis_with_angle_0_is_the_identity() -> None:
    # a rotation by 0 is the identity about any axis, the zero axis too
    np.testing.assert_array_equal(tft.quaternion_about_axis(0.0, [0, 0, 0]), (0, 0, 0, 1))


def test_a_slightly_noisy_matrix_is_projected_to_the_nearest_rotation() -> None:
    matrix = tft.euler_matrix(0.1, 0.2, 0.3) + 1e-4 * np.eye(4)
    assert_same_angles(tft.euler_from_matrix(matrix), (0.1, 0.2, 0.3), tol=1e-3)
    q = tft.quaternion_from_matrix(matrix)
    assert np.linalg.norm(q) == pytest.approx(1.0, abs=1e-15)


# -- input types -----------------------------------------------------------------------------

def test_lists_tuples_ints_float32_and_0d_arrays() -> None:
    expected = tft.quaternion_from_euler(1.0, 2.0, 3.0)
    for args in ((1, 2, 3), (np.float32(1), np.int64(2), 3.0),
                 (np.array(1.0), np.array(2), np.array(3.0, dtype=np.float32))):
        np.testing.assert_allclose(tft.quaternion_from_euler(*args), expected, atol=1e-7)
        np.testing.assert_allclose(tft.euler_matrix(*args, axes='sxyz'),
                                   tft.euler_matrix(1.0, 2.0, 3.0), atol=1e-7)
    matrix = tft.euler_matrix(1.0, 2.0, 3.0)
    angles = tft.euler_from_matrix(matrix)
    for form in (matrix.tolist(), tuple(map(tuple, matrix)), matrix[:3, :3].tolist(),
                 matrix.astype(np.float32), matrix[:3, :3].astype(np.float32)):
        assert_same_angles(tft.euler_from_matrix(form), angles, tol=1e-6)
        assert same_up_to_sign(tft.quaternion_from_matrix(form), expected, tol=1e-6)
    assert tft.euler_from_matrix([[1, 0, 0], [0, 1, 0], [0, 0, 1]]) == (0.0, 0.0, 0.0)
    q = list(expected)
    for form in (q, tuple(q), np.array(q, dtype=np.float32), [0, 0, 0, 1],
                 np.array([0, 0, 0, 1])):
        want = expected if len(form) == 4 and form[3] != 1 else (0, 0, 0, 1)
        np.testing.assert_allclose(tft.quaternion_from_euler(
            *tft.euler_from_quaternion(form)), want, atol=1e-6)
        assert tft.quaternion_matrix(form).shape == (4, 4)
    np.testing.assert_allclose(tft.quaternion_about_axis(np.array(0.5), np.array([0, 0, 1])),
                               tft.quaternion_about_axis(0.5, (0.0, 0.0, 1.0)))
    np.testing.assert_allclose(tft.rotation_matrix(np.float32(0.5), [0, 0, 1], (1, 2, 3)),
                               tft.rotation_matrix(0.5, [0, 0, 1.0], [1.0, 2, 3]), atol=1e-7)
    np.testing.assert_allclose(tft.quaternion_slerp([0, 0, 0, 1], [0, 0, 1, 1],
                                                    np.array(0.5), np.int64(0)),
                               tft.quaternion_slerp([0, 0, 0, 1], [0, 0, 1, 1], 0.5))
    for axes in (np.int64(0), 0, 0, 0), [2, 1, 1, 1], 'SXYZ':
        tft.euler_from_quaternion([0, 0, 0, 1], axes)
    for result in (tft.quaternion_from_euler(1, 2, 3), tft.quaternion_multiply(q, q),
                   tft.quaternion_conjugate(q), tft.quaternion_slerp(q, q, 0.5)):
        assert isinstance(result, np.ndarray) and result.shape == (4,)
        assert result.dtype == np.float64


def test_objects_with_x_y_z_w_are_quaternions() -> None:
    Quaternion = pytest.importorskip('geometry_msgs.msg').Quaternion

    message = Quaternion(x=0.1, y=0.2, z=0.3, w=0.9)
    values = [0.1, 0.2, 0.3, 0.9]
    plain = SimpleNamespace(x=0.1, y=0.2, z=0.3, w=0.9)
    for q in (message, plain):
        assert tft.euler_from_quaternion(q) == tft.euler_from_quaternion(values)
        np.testing.assert_array_equal(tft.quaternion_matrix(q), tft.quaternion_matrix(values))
        np.testing.assert_array_equal(tft.quaternion_multiply(q, q),
                                      tft.quaternion_multiply(values, values))
        np.testing.assert_array_equal(tft.quaternion_inverse(q), tft.quaternion_inverse(values))
        np.testing.assert_array_equal(tft.quaternion_slerp(q, [0, 0, 0, 1], 0.5),
                                      tft.quaternion_slerp(values, [0, 0, 0, 1], 0.5))
    with pytest.raises(RotationError, match=r'zero_norm|non-zero norm'):
        tft.quaternion_matrix(Quaternion(x=0.0, y=0.0, z=0.0, w=0.0))


def test_the_module_imports_no_ros_and_no_transforms3d() -> None:
    code = ('import sys; import rot_convert.transformations; '
            'bad = [m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "geometry_msgs", "transforms3d", "tf_transformations", "scipy")]; '
            'print(bad)')
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == '[]'


def test_the_module_docstring_states_conventions_and_differences() -> None:
    doc = tft.__doc__
    for word in ('x, y, z, w', "'sxyz'", "'rzyx'", 'static', 'rotating', '[-pi, 0]',
                 'from rot_convert.transformations import', 'compose_matrix',
                 'decompose_matrix', 'perspective', 'superimposition_matrix', 'Arcball',
                 'different on purpose', 'RotationError', 'numpy 2'):
        assert word in doc, word
    assert 'Left out' not in doc
    assert set(tft.__all__) >= {
        'quaternion_from_euler', 'euler_from_quaternion', 'euler_matrix', 'euler_from_matrix',
        'quaternion_matrix', 'quaternion_from_matrix', 'quaternion_multiply',
        'quaternion_conjugate', 'quaternion_inverse', 'quaternion_slerp',
        'quaternion_about_axis', 'rotation_matrix', 'rotation_from_matrix',
        'random_quaternion', 'random_rotation_matrix', 'identity_matrix', 'translation_matrix',
        'translation_from_matrix', 'inverse_matrix', 'concatenate_matrices',
        'is_same_transform', 'unit_vector', 'vector_norm'}


# -- fast paths: the same answers and errors as the general checks ---------------------------

def array_forms(matrix: np.ndarray) -> list:
    """Return a float64 matrix as arrays laid out differently: C order, Fortran order, a view."""
    wide = np.zeros((matrix.shape[0], matrix.shape[1] + 2))
    wide[:, 1:-1] = matrix
    readonly = matrix.copy()
    readonly.flags.writeable = False
    return [matrix.copy(), np.asfortranarray(matrix), wide[:, 1:-1], readonly]


def outcome(function, *args):
    """Return what a call gives: its result, or the reason and message of its RotationError."""
    try:
        return function(*args)
    except RotationError as error:
        return (error.reason, str(error).replace('array', ''))


def matrix_with_singular_values(sigma, rand) -> np.ndarray:
    """Return the 4x4 matrix whose 3x3 block is U diag(sigma) V^T for random rotations U, V."""
    u = tft.random_rotation_matrix(rand[:3])[:3, :3]
    v = tft.random_rotation_matrix(rand[3:])[:3, :3]
    matrix = np.identity(4)
    matrix[:3, :3] = u @ np.diag(sigma) @ v.T
    return matrix


# Singular values (1 + t, 1 / (1 + t), 1) give ||R^T R - I||_F of about 2.8 t: on both sides
# of the tolerance 1e-6 under which a matrix is used as given, and of the fast path's bounds.
STRETCHES = [0.0, 1e-12, 1e-9, 5e-8, 1e-7, 3e-7, 3.5e-7, 4e-7, 1e-6, 1e-5, 1e-3, 0.02]


@pytest.mark.parametrize('stretch', STRETCHES)
@pytest.mark.parametrize('seed', [1, 2, 3])
def test_matrix_arrays_give_what_the_general_check_gives(stretch: float, seed: int) -> None:
    rand = np.random.default_rng(seed).random(6)
    for sigma in ((1 + stretch, 1 / (1 + stretch), 1.0), (1 + stretch, 1.0, 1.0),
                  (1.0, 1.0, -1.0 - stretch)):
        matrix = matrix_with_singular_values(sigma, rand)
        for form in array_forms(matrix) + array_forms(matrix[:3, :3].copy()):
            general = form.tolist()     # lists of floats: check_matrix, element by element
            for axes in ('sxyz', 'rzyx', 'szyz', 'rxzx', 'syxz'):
                assert outcome(tft.euler_from_matrix, form, axes) == outcome(
                    tft.euler_from_matrix, general, axes)
            ours = outcome(tft.quaternion_from_matrix, form)
            expected = outcome(tft.quaternion_from_matrix, general)
            if isinstance(expected, tuple):
                assert ours == expected
            else:
                np.testing.assert_array_equal(ours, expected)


@pytest.mark.parametrize('bad', [np.nan, np.inf, -np.inf, 1e200])
def test_a_matrix_array_with_nan_inf_or_huge_values_is_refused(bad: float) -> None:
    matrix = tft.euler_matrix(0.1, 0.2, 0.3)
    for row, column in ((0, 0), (1, 2), (2, 1)):
        for form in array_forms(matrix):
            form = form.copy()
            form[row, column] = bad
            reason = 'non_finite' if bad != 1e200 else 'orthonormality'
            for function in (tft.euler_from_matrix, tft.quaternion_from_matrix):
                with pytest.raises(RotationError) as caught:
                    function(form)
                assert caught.value.reason in (reason, 'determinant')
                assert caught.value.reason == outcome(function, form.tolist())[0]


def affine_cases(seed: int) -> list:
    """Return 4x4 affine matrices: rigid, scaled, sheared, nearly singular, far off in size."""
    rng = np.random.default_rng(seed)
    rigid = tft.random_rotation_matrix(rng.random(3))
    rigid[:3, 3] = rng.normal(size=3) * 10
    sheared = tft.compose_matrix(scale=rng.random(3) + 0.5, shear=rng.random(3),
                                 angles=rng.random(3), translate=rng.normal(size=3))
    nearly_singular = rigid.copy()
    nearly_singular[2, :3] = rigid[1, :3] + 1e-7 * rigid[2, :3]
    tiny = tft.scale_matrix(1e-60)
    tiny[:3, 3] = (1, 2, 3)
    return [rigid, 1e-3 * rigid + np.diag([0, 0, 0, 1 - 1e-3]),
            1e5 * rigid + np.diag([0, 0, 0, 1 - 1e5]), sheared, nearly_singular, tiny,
            rng.normal(size=(4, 4))]


@pytest.mark.parametrize('seed', [1, 2, 3, 4])
def test_inverse_matrix_of_arrays_is_numpys_inverse(seed: int) -> None:
    for matrix in affine_cases(seed):
        expected = np.linalg.inv(matrix)
        for form in array_forms(matrix):
            inverse = tft.inverse_matrix(form)
            assert inverse.shape == (4, 4) and inverse.dtype == np.float64
            assert inverse.flags.writeable and inverse.flags.owndata
            scale = np.abs(expected).max(axis=0)    # each column to its own size
            np.testing.assert_allclose(inverse / scale, expected / scale, rtol=0,
                                       atol=1e-14 * np.linalg.cond(matrix[:3, :3]))
            if matrix[3].tolist() == [0.0, 0.0, 0.0, 1.0]:
                assert inverse[3].tolist() == [0.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize('row, column, bad', [
    (0, 3, np.nan), (2, 3, np.inf), (1, 1, np.nan), (0, 0, -np.inf), (3, 3, np.nan)])
def test_inverse_matrix_of_an_array_with_nan_or_inf_is_refused(row, column, bad) -> None:
    matrix = tft.random_rotation_matrix([0.1, 0.2, 0.3])
    matrix[row, column] = bad
    for form in array_forms(matrix):
        assert_clear_error(tft.inverse_matrix, (form,), 'non_finite', r'finite numbers')


def test_inverse_matrix_of_a_singular_affine_array_is_refused() -> None:
    matrix = tft.translation_matrix([1, 2, 3])
    matrix[2, :3] = matrix[1, :3]
    assert_clear_error(tft.inverse_matrix, (matrix,), 'determinant', r'singular')
    huge = tft.translation_matrix([1e308, 0, 0]) @ tft.scale_matrix(1e-300)
    # -A^-1 t is beyond the float range: an error, not Inf in the result
    assert_clear_error(tft.inverse_matrix, (huge,), 'determinant', r'beyond the float range')
    assert_clear_error(tft.inverse_matrix, (huge.tolist(),), 'determinant', r'float range')


QUATERNION_ARRAYS = [
    np.array([0.1, -0.2, 0.3, 0.9]), np.array([0.0, -0.0, 0.0, 1.0]),
    np.array([[0.1, 0.2, 0.3, 0.9]] * 2)[:, ::-1][1], np.array([1e300, -1e300, 1e300, 1e300]),
    np.array([np.nan, 0, 0, 1]), np.array([0, np.inf, 0, 1]), np.array([1.0, 2, 3]),
    np.array([1.0, 2, 3, 4, 5]), np.ones((4, 1)), np.ones((2, 2)), np.ones((4, 4)),
    np.array(1.0), np.array([1, 2, 3, 4]), np.array([True, False, False, True]),
    np.array([1, 2, 3, 4], dtype=np.float32), np.array([1j, 0, 0, 1])]


@pytest.mark.parametrize('q', QUATERNION_ARRAYS, ids=range(len(QUATERNION_ARRAYS)))
def test_quaternion_conjugate_of_arrays_is_that_of_their_values(q: np.ndarray) -> None:
    before = q.copy()
    ours = outcome(tft.quaternion_conjugate, q)
    expected = outcome(tft.quaternion_conjugate, q.tolist())
    np.testing.assert_array_equal(q, before)        # the input is not written to
    if isinstance(expected, tuple):
        assert isinstance(ours, tuple) and ours[0] == expected[0]
    else:
        np.testing.assert_array_equal(ours, expected)
        assert ours.dtype == np.float64 and ours.flags.writeable
        np.testing.assert_array_equal(np.signbit(ours), np.signbit(expected))
        ours[0] = 7.0
        np.testing.assert_array_equal(q, before)    # nor shared with the result


# -- the user page ---------------------------------------------------------------------------

PAGE = ROOT / 'docs' / 'transformations.md'


def test_the_page_example_runs_as_written() -> None:
    blocks = re.findall(r'```python\n(.*?)```', PAGE.read_text(), re.S)
    assert blocks, 'docs/transformations.md has no python example'
    for block in blocks:
        result = subprocess.run([sys.executable, '-c', block], cwd=ROOT, capture_output=True,
                                text=True, timeout=60)
        assert result.returncode == 0, result.stderr
        assert 'Traceback' not in result.stdout + result.stderr


def test_the_page_shows_the_one_line_switch_and_every_difference() -> None:
    text = PAGE.read_text()
    assert 'from tf_transformations import' in text
    assert 'from rot_convert.transformations import' in text
    # every function the module docstring names as different on purpose has its row
    for name in ('compose_matrix', 'decompose_matrix', 'shear_matrix', 'projection_matrix',
                 'superimposition_matrix', 'orthogonalization_matrix', 'quaternion_slerp',
                 'rotation_from_matrix', 'Arcball.setconstrain', 'reflection_from_matrix',
                 'scale_from_matrix', 'shear_from_matrix', 'projection_from_matrix'):
        assert f'`{name}' in text, name
