"""
The rotation functions of ``tf_transformations``, on this package's core, numpy only.

A drop-in for the functions of ``tf_transformations`` 1.1 (the ROS 2 port of Christoph
Gohlke's ``transformations.py``) that people use for orientations and poses: switch with one
line, ``from rot_convert import transformations as tf_transformations``. Same names, argument
order and defaults; no ROS import, no transforms3d; numpy 2.

Conventions (those of ``tf_transformations``):

* **Quaternions are x, y, z, w**, Hamilton, as in ROS messages; ``quaternion_multiply(q1, q0)``
  applies ``q0`` first (``R(q1 q0) = R(q1) R(q0)``). Where a quaternion is expected, a
  sequence or array of 4 numbers or any object with ``x, y, z, w`` attributes (a
  ``geometry_msgs/Quaternion``) is accepted. A quaternion that stands for a rotation need not
  be unit: it is normalised (only the algebra, ``quaternion_multiply``,
  ``quaternion_conjugate`` and ``quaternion_inverse``, works on the values as given).
* **Axes**: one of 24 strings ``'sxyz'`` ... ``'rzyz'`` or the encoded tuples
  ``(firstaxis, parity, repetition, frame)`` of :data:`AXES_TUPLES`. ``'s...'`` is static
  (extrinsic, fixed axes), ``'r...'`` is rotating (intrinsic, moving axes): ``'sxyz'`` is the
  core's ``'xyz'`` (REP 103 roll, pitch, yaw; the default) and ``'rzyx'`` its ``'ZYX'``
  (``docs/conventions.md``). Upper case strings are accepted as their lower case.
* **Results** are those of ``tf_transformations`` for every input it accepts, to rounding:
  Euler angles come back as a tuple of 3 floats, the first and third in ``[-pi, pi]``
  (``pi`` and ``-pi`` are one angle and either may come back), the middle in
  ``[-pi/2, pi/2]`` for the 12 sequences of three different axes, in ``[0, pi]`` for six of
  the 12 sequences whose first and last axes are equal and in ``[-pi, 0]`` for the other six,
  the odd-parity ones ``sxzx, syxy, szyz, rxzx, ryxy, rzyz``. Quaternions come back as
  arrays of 4 floats; ``quaternion_from_matrix`` returns ``w >= 0``. Matrices come back as
  4x4 float arrays; a function that takes a matrix takes a 3x3 rotation or a 4x4 transform
  (its translation column and last row are ignored where only the rotation is used).
* **Gimbal lock**: the angles rebuild the rotation to rounding at every distance from lock.
  Only where the first/third split is undetermined in floating point (the middle angle
  within 8.9e-16 rad of its singular value) one of them is set to 0, as
  ``tf_transformations`` does: the third angle for static axes, the first for rotating axes.

What is better than ``tf_transformations``: lists, tuples, ints, float32 and 0-d arrays are
accepted everywhere; the Euler angles are exact near gimbal lock; and bad input raises
:class:`~rot_convert.core.errors.RotationError` (a ``ValueError``) that names what was
expected and what was received, where the original returns an identity, NaN or a wrong
quaternion: a zero, NaN or infinite quaternion, a zero axis or direction, a matrix that is
not a rotation (a reflection, a scaled matrix, one far from orthonormal), an unknown axes
string, random numbers outside ``[0, 1]``.

Left out (not rotation or pose helpers): ``projection_matrix``, ``shear_matrix``,
``scale_matrix``, ``reflection_matrix`` and their ``*_from_matrix``, ``clip_matrix``,
``decompose_matrix``, ``compose_matrix``, ``orthogonalization_matrix``,
``superimposition_matrix``, ``random_vector`` and ``Arcball`` with its ``arcball_*``
functions.
"""

from math import atan2, cos, hypot, inf, pi, sin, sqrt, tan

import numpy

from rot_convert.core import axis_angle
from rot_convert.core import euler
from rot_convert.core import quaternion as quat
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import check_matrix
from rot_convert.core.validation import describe
from rot_convert.core.validation import length_error
from rot_convert.core.validation import reals

__all__ = [
    'AXES_TUPLES', 'concatenate_matrices', 'euler_from_matrix', 'euler_from_quaternion',
    'euler_matrix', 'identity_matrix', 'inverse_matrix', 'is_same_transform',
    'quaternion_about_axis', 'quaternion_conjugate', 'quaternion_from_euler',
    'quaternion_from_matrix', 'quaternion_inverse', 'quaternion_matrix', 'quaternion_multiply',
    'quaternion_slerp', 'random_quaternion', 'random_rotation_matrix', 'rotation_from_matrix',
    'rotation_matrix', 'translation_from_matrix', 'translation_matrix', 'unit_vector',
    'vector_norm',
]

#: The 24 axes strings and their encoded tuples (firstaxis, parity, repetition, frame), as
#: ``tf_transformations`` defines them.
AXES_TUPLES = {
    'sxyz': (0, 0, 0, 0), 'sxyx': (0, 0, 1, 0), 'sxzy': (0, 1, 0, 0),
    'sxzx': (0, 1, 1, 0), 'syzx': (1, 0, 0, 0), 'syzy': (1, 0, 1, 0),
    'syxz': (1, 1, 0, 0), 'syxy': (1, 1, 1, 0), 'szxy': (2, 0, 0, 0),
    'szxz': (2, 0, 1, 0), 'szyx': (2, 1, 0, 0), 'szyz': (2, 1, 1, 0),
    'rzyx': (0, 0, 0, 1), 'rxyx': (0, 0, 1, 1), 'ryzx': (0, 1, 0, 1),
    'rxzx': (0, 1, 1, 1), 'rxzy': (1, 0, 0, 1), 'ryzy': (1, 0, 1, 1),
    'rzxy': (1, 1, 0, 1), 'ryxy': (1, 1, 1, 1), 'ryxz': (2, 0, 0, 1),
    'rzxz': (2, 0, 1, 1), 'rxyz': (2, 1, 0, 1), 'rzyz': (2, 1, 1, 1)}

#: ``tf_transformations``' epsilon: 4 ulp of 1.
_EPS = 4.0 * 2.0 ** -52
_TAU = 2.0 * pi
_IDENTITY_XYZW = (0.0, 0.0, 0.0, 1.0)
_XYZW_FORM = 'a quaternion of 4 finite numbers (x, y, z, w)'
_ODD_PROPER = ('xzx', 'yxy', 'zyz')


def _plan(name: str) -> tuple:
    """
    Return ``(core sequence, reversed, odd proper)`` of a ``tf_transformations`` axes string.

    Every axes string is run as one of the core's 12 extrinsic sequences: ``'sabc'`` is
    ``'abc'``; ``'rabc'`` with angles (t1, t2, t3) is the same rotation as ``'scba'`` with
    (t3, t2, t1), so the first angle of a rotating sequence is the one set to 0 at lock, as
    in ``tf_transformations``. The odd-parity proper sequences take the other branch of the
    middle angle, ``[-pi, 0]``.
    """
    sequence = name[1:] if name[0] == 's' else name[:0:-1]
    return sequence, name[0] == 'r', sequence in _ODD_PROPER


_PLANS = {name: _plan(name) for name in AXES_TUPLES}
_PLANS.update({code: _PLANS[name] for name, code in AXES_TUPLES.items()})
_AXES_FORM = (
    'expected axes: one of the 24 strings ' + ', '.join(map(repr, AXES_TUPLES))
    + ' or an encoded tuple (firstaxis, parity, repetition, frame) of them')


def _axes(axes) -> tuple:
    """Return the plan of an axes string or tuple, or raise RotationError 'sequence'."""
    try:
        return _PLANS[axes]
    except KeyError:
        pass
    except TypeError:           # unhashable: a list of 4 ints is taken as the tuple
        try:
            return _PLANS[tuple(axes)]
        except (KeyError, TypeError):
            pass
    if isinstance(axes, str) and axes.lower() in _PLANS:
        return _PLANS[axes.lower()]
    raise RotationError(f'{_AXES_FORM}; got {axes!r}', 'sequence')


# -- values at the boundary ------------------------------------------------------------------

def _plain(value):
    """
    Return a numpy scalar or 0-d array as the Python number it holds; other values as they are.

    The core's validation then judges the number (a bool or a complex is still refused), and
    takes its fast path for a float.
    """
    if value.__class__ is float:
        return value
    if isinstance(value, numpy.generic) or (
            value.__class__ is numpy.ndarray and value.ndim == 0):
        return value.item()
    return value


def _values(value):
    """Return the elements of a 1-d array as Python numbers, other sequences as they are."""
    if value.__class__ is numpy.ndarray and value.ndim == 1:
        return value.tolist()
    return value


def _xyzw_values(q):
    """Return the 4 components of a quaternion: a sequence, an array or an x, y, z, w object."""
    if q.__class__ is numpy.ndarray:
        return q.tolist()
    if q.__class__ is list or q.__class__ is tuple:
        return q
    try:
        return (q.x, q.y, q.z, q.w)
    except AttributeError:
        return q


def _zero_norm_error(values, n: float, why: str) -> RotationError:
    """Return the 'zero_norm' error of a quaternion written x, y, z, w."""
    return RotationError(
        f'expected a quaternion (x, y, z, w) of non-zero norm, got {describe(values)} of norm '
        f'{n:.3g}: {why}', 'zero_norm')


def _raw_xyzw(q) -> tuple:
    """Return a quaternion's 4 finite floats (x, y, z, w) as given, of any norm."""
    return reals(_xyzw_values(q), 4, _XYZW_FORM)


def _rotation_quaternion(q) -> quat.Quaternion:
    """
    Return the unit core quaternion (w, x, y, z) of a quaternion given x, y, z, w.

    Any finite non-zero norm is accepted and normalised, as ``tf_transformations`` does;
    errors are worded in x, y, z, w, the order the caller wrote.
    """
    values = _xyzw_values(q)
    try:
        x, y, z, w = values
    except (TypeError, ValueError):
        raise length_error(q, _XYZW_FORM, 4) from None
    try:
        return quat.check_quaternion((w, x, y, z), max_norm_error=inf)[0]
    except RotationError:
        x, y, z, w = reals(values, 4, _XYZW_FORM)
    raise _zero_norm_error(values, hypot(x, y, z, w),
                           f'below {quat.ZERO_NORM:g}, it has no direction to normalise to')


def _xyzw_array(q) -> numpy.ndarray:
    """Return a core quaternion (w, x, y, z) as the array (x, y, z, w)."""
    return numpy.array(quat.xyzw_from_quaternion(q))


def _finite_array(value, form: str) -> numpy.ndarray:
    """Return a float64 copy of an array of finite real numbers, or raise RotationError."""
    try:
        array = numpy.asarray(value)
    except (TypeError, ValueError):
        raise RotationError(f'expected {form}, got {describe(value)}', 'shape') from None
    if array.dtype.kind not in 'iuf':
        raise RotationError(
            f'expected {form}, got {describe(value)} of {array.dtype} values, not real numbers',
            'shape')
    array = array.astype(numpy.float64)
    if not numpy.isfinite(array).all():
        raise RotationError(f'expected {form}, got {describe(value)}', 'non_finite')
    return array


def _matrix_parts(matrix) -> tuple:
    """
    Return the 3x3 block of a 3x3 or 4x4 matrix and its translation column (None for 3x3).

    The elements are not checked here: ``check_matrix`` checks the block, callers that use the
    column check it.
    """
    if matrix.__class__ is numpy.ndarray:
        shape = matrix.shape
        if shape == (4, 4):
            return matrix[:3, :3].tolist(), matrix[:3, 3].tolist()
        if shape == (3, 3):
            return matrix.tolist(), None
        raise RotationError(
            f'expected a 3x3 or 4x4 rotation matrix, got an array of shape {shape}', 'shape')
    try:
        rows = tuple(matrix)
    except TypeError:
        rows = ()
    if len(rows) == 3:
        return matrix, None
    if len(rows) == 4:
        try:
            rows = [tuple(row) for row in rows]
        except TypeError:
            rows = ()
        if rows and all(len(row) == 4 for row in rows):
            return [row[:3] for row in rows[:3]], [row[3] for row in rows[:3]]
    raise RotationError(
        f'expected a 3x3 or 4x4 rotation matrix, got {describe(matrix)}', 'shape')


def _rotation(matrix) -> tuple:
    """Return the checked 3x3 rotation of a 3x3 or 4x4 matrix (projected if slightly off)."""
    return check_matrix(_matrix_parts(matrix)[0])[0]


def _matrix4(rotation) -> numpy.ndarray:
    """Return the 4x4 homogeneous matrix of a 3x3 rotation (3 row tuples)."""
    r0, r1, r2 = rotation
    return numpy.array((r0 + (0.0,), r1 + (0.0,), r2 + (0.0,), (0.0, 0.0, 0.0, 1.0)))


def _tf_branch(angles: tuple, locked: bool, plan: tuple) -> tuple:
    """
    Return the core's angles of an extrinsic sequence as ``tf_transformations`` returns them.

    For the odd-parity proper sequences the middle angle is moved to ``[-pi, 0]``:
    ``(t1, t2, t3)`` and ``(t1 + pi, -t2, t3 + pi)`` are the same rotation; at lock the third
    angle stays 0 (``R_j(pi) = R_j(-pi)``). For a rotating sequence the angles are reversed.
    """
    t1, t2, t3 = angles
    _, reverse, odd_proper = plan
    if odd_proper:
        if not locked:
            t1 = t1 - pi if t1 > 0.0 else t1 + pi
            t3 = t3 - pi if t3 > 0.0 else t3 + pi
        t2 = -t2
    return (t3, t2, t1) if reverse else (t1, t2, t3)


# -- Euler angles ----------------------------------------------------------------------------

def quaternion_from_euler(ai, aj, ak, axes='sxyz') -> numpy.ndarray:
    """
    Return the quaternion (x, y, z, w) of Euler angles ``ai, aj, ak`` (radians) about ``axes``.

    :raises RotationError: an unknown ``axes`` (``'sequence'``), an angle that is not a
        finite real number (``'shape'``, ``'non_finite'``).
    """
    sequence, reverse, _ = _axes(axes)
    angles = (_plain(ak), _plain(aj), _plain(ai)) if reverse else (
        _plain(ai), _plain(aj), _plain(ak))
    return _xyzw_array(euler.quaternion_from_euler(angles, sequence))


def euler_matrix(ai, aj, ak, axes='sxyz') -> numpy.ndarray:
    """
    Return the 4x4 rotation matrix of Euler angles ``ai, aj, ak`` (radians) about ``axes``.

    :raises RotationError: as :func:`quaternion_from_euler`.
    """
    sequence, reverse, _ = _axes(axes)
    angles = (_plain(ak), _plain(aj), _plain(ai)) if reverse else (
        _plain(ai), _plain(aj), _plain(ak))
    return _matrix4(euler.matrix_from_euler(angles, sequence))


def euler_from_quaternion(quaternion, axes='sxyz') -> tuple:
    """
    Return the Euler angles ``(ai, aj, ak)`` about ``axes`` of a quaternion (x, y, z, w).

    The quaternion is normalised; the angles are exact at every distance from gimbal lock.

    :raises RotationError: an unknown ``axes``; a quaternion that is not 4 finite numbers or
        has zero norm.
    """
    plan = _axes(axes)
    angles, _, locked = euler.euler_from_quaternion_with_margin(
        _rotation_quaternion(quaternion), plan[0])
    return _tf_branch(angles, locked, plan)


def euler_from_matrix(matrix, axes='sxyz') -> tuple:
    """
    Return the Euler angles ``(ai, aj, ak)`` about ``axes`` of a 3x3 or 4x4 rotation matrix.

    A matrix within 1e-6 of orthonormal (``||R^T R - I||_F``) is used as it is; up to 0.1 it
    is replaced by the nearest rotation first.

    :raises RotationError: an unknown ``axes``; a matrix of another shape, with NaN or Inf,
        ``det <= 0`` (a reflection) or farther than 0.1 from orthonormal (a scaled matrix).
    """
    plan = _axes(axes)
    angles, _, locked = euler.euler_from_matrix_with_margin(_rotation(matrix), plan[0])
    return _tf_branch(angles, locked, plan)


# -- quaternions and matrices ----------------------------------------------------------------

def quaternion_matrix(quaternion) -> numpy.ndarray:
    """
    Return the 4x4 rotation matrix of a quaternion (x, y, z, w), normalised first.

    :raises RotationError: a quaternion that is not 4 finite numbers or has zero norm.
    """
    return _matrix4(quat.matrix_from_quaternion(_rotation_quaternion(quaternion)))


def quaternion_from_matrix(matrix) -> numpy.ndarray:
    """
    Return the quaternion (x, y, z, w), ``w >= 0``, of a 3x3 or 4x4 rotation matrix.

    At ``w = 0`` (a half turn) the largest of x, y, z is positive.

    :raises RotationError: as :func:`euler_from_matrix`.
    """
    return _xyzw_array(quat.quaternion_from_matrix(_rotation(matrix)))


def quaternion_multiply(quaternion1, quaternion0) -> numpy.ndarray:
    """
    Return the Hamilton product ``quaternion1 quaternion0`` (x, y, z, w): ``quaternion0`` first.

    The values are multiplied as given, of any norm.

    :raises RotationError: a quaternion that is not 4 finite numbers.
    """
    x1, y1, z1, w1 = _raw_xyzw(quaternion1)
    x0, y0, z0, w0 = _raw_xyzw(quaternion0)
    return _xyzw_array(quat.quaternion_multiply((w1, x1, y1, z1), (w0, x0, y0, z0)))


def quaternion_conjugate(quaternion) -> numpy.ndarray:
    """
    Return the conjugate ``(-x, -y, -z, w)`` of a quaternion (x, y, z, w).

    :raises RotationError: a quaternion that is not 4 finite numbers.
    """
    x, y, z, w = _raw_xyzw(quaternion)
    return _xyzw_array(quat.quaternion_conjugate((w, x, y, z)))


def quaternion_inverse(quaternion) -> numpy.ndarray:
    """
    Return the inverse ``q* / ||q||^2`` of a quaternion (x, y, z, w), of any non-zero norm.

    :raises RotationError: a quaternion that is not 4 finite numbers, or zero.
    """
    x, y, z, w = values = _raw_xyzw(quaternion)
    if not (x or y or z or w):
        raise _zero_norm_error(values, 0.0, 'it has no inverse')
    return _xyzw_array(quat.quaternion_inverse((w, x, y, z)))


def _fraction(value, name: str) -> float:
    """Return a finite real number argument as a float, or raise RotationError."""
    return reals((_plain(value),), 1, f'{name}: a finite number')[0]


def quaternion_slerp(quat0, quat1, fraction, spin=0, shortestpath=True) -> numpy.ndarray:
    """
    Return the spherical linear interpolation between two quaternions (x, y, z, w).

    Both are normalised. ``fraction`` 0 gives ``quat0``, 1 gives ``quat1`` (as given, not
    flipped); other values, below 0 and above 1 too, follow the great circle between them.
    With ``shortestpath`` the arc is the shorter of the two between ``quat0`` and ``quat1`` or
    ``-quat1`` (the same rotation), without it the arc to ``quat1`` as given; ``spin`` adds
    that many half turns of the great circle (turns of the rotation) to the arc, and the result
    stays a unit quaternion (``tf_transformations`` divides by ``sin(angle + spin pi)``,
    which gives the same for an even spin and quaternions of other norms for an odd one).
    Where the two are the
    same rotation the arc is undefined and ``quat0`` is returned, as in
    ``tf_transformations``. The arc angle is ``2 atan2(|q0 - q1|, |q0 + q1|)``, accurate for
    close quaternions, where ``acos`` of their dot product is not.

    :raises RotationError: a quaternion that is not 4 finite numbers or has zero norm; a
        ``fraction`` or ``spin`` that is not a finite number.
    """
    q0 = _rotation_quaternion(quat0)
    q1 = _rotation_quaternion(quat1)
    fraction = _fraction(fraction, 'fraction')
    spin = _fraction(spin, 'spin')
    if fraction == 0.0:
        return _xyzw_array(q0)
    if fraction == 1.0:
        return _xyzw_array(q1)
    d = q0[0] * q1[0] + q0[1] * q1[1] + q0[2] * q1[2] + q0[3] * q1[3]
    if abs(abs(d) - 1.0) < _EPS:
        return _xyzw_array(q0)
    if shortestpath and d < 0.0:
        q1 = tuple(-c for c in q1)
    difference = hypot(*(a - b for a, b in zip(q0, q1)))
    total = hypot(*(a + b for a, b in zip(q0, q1)))
    theta = 2.0 * atan2(difference, total)
    # The great circle q0 cos(phi) + u sin(phi), u the unit vector in the plane of q0 and q1
    # perpendicular to q0 (q1 is reached at phi = theta), walked to
    # phi = fraction (theta + spin pi); for spin 0 this is the usual slerp. u is built from
    # q1 - q0 + (1 - d) q0 with 1 - d = 2 sin^2(theta / 2), which keeps its accuracy for
    # close quaternions, and made perpendicular to q0 once more, so that the result is a
    # unit quaternion to rounding even where the weights of q0 and q1 would be large.
    one_minus_d = 2.0 * sin(0.5 * theta) ** 2
    w = [b - a + one_minus_d * a for a, b in zip(q0, q1)]
    for _ in range(2):
        along = sum(a * c for a, c in zip(q0, w))
        w = [c - along * a for a, c in zip(q0, w)]
        norm = hypot(*w)
        w = [c / norm for c in w]
    phi = fraction * (theta + spin * pi)
    c, s = cos(phi), sin(phi)
    return _xyzw_array(tuple(c * a + s * b for a, b in zip(q0, w)))


def quaternion_about_axis(angle, axis) -> numpy.ndarray:
    """
    Return the quaternion (x, y, z, w) of a rotation by ``angle`` (radians) about ``axis``.

    ``axis`` is normalised; ``w < 0`` for angles beyond pi, as in ``tf_transformations``.

    :raises RotationError: an axis that is not 3 finite numbers, a zero axis with a non-zero
        angle (``'zero_norm'``), an angle that is not a finite number.
    """
    return _xyzw_array(axis_angle.quaternion_from_axis_angle(_values(axis), _plain(angle)))


# -- rotations about a point -------------------------------------------------------------------

_POINT_FORM = 'a point of 3 finite numbers (x, y, z), or 4 (x, y, z, 1)'


def _point(point) -> tuple:
    """Return a point given as (x, y, z) or homogeneous (x, y, z, 1) as 3 floats."""
    values = _values(point)
    try:
        count = len(values)
    except TypeError:
        count = None
    if count != 4:
        return reals(values, 3, _POINT_FORM)
    x, y, z, one = reals(values, 4, _POINT_FORM)
    if one != 1.0:
        raise RotationError(
            f'expected {_POINT_FORM}, got {describe(point)}: a homogeneous point has w = 1',
            'shape')
    return x, y, z


def rotation_matrix(angle, direction, point=None) -> numpy.ndarray:
    """
    Return the 4x4 matrix of a rotation by ``angle`` about ``direction`` through ``point``.

    ``direction`` is normalised; ``point`` (default the origin) is (x, y, z) or (x, y, z, 1).

    :raises RotationError: a direction that is not 3 finite numbers, a zero direction with a
        non-zero angle, an angle that is not a finite number, a bad point.
    """
    rotation = axis_angle.matrix_from_axis_angle(_values(direction), _plain(angle))
    matrix = _matrix4(rotation)
    if point is not None:
        p = numpy.array(_point(point))
        matrix[:3, 3] = p - matrix[:3, :3] @ p
    return matrix


def rotation_from_matrix(matrix) -> tuple:
    """
    Return ``(angle, direction, point)`` of a 3x3 rotation or a 4x4 rotation about a point.

    ``angle`` is in ``[0, pi]`` and ``direction`` a unit vector (``tf_transformations`` may
    return ``-angle, -direction``, the same rotation); at angle 0 the direction is (0, 0, 1),
    as there. ``point`` is the homogeneous point (x, y, z, 1) of the axis nearest the origin
    (any point of the axis is a valid answer; the origin for a 3x3 matrix), so that
    ``rotation_matrix(angle, direction, point)`` rebuilds the matrix.

    :raises RotationError: as :func:`euler_from_matrix`; and a 4x4 matrix whose translation
        is no rotation about a point (``'shape'``): one along the axis (a screw motion), or
        any translation with no rotation.
    """
    block, column = _matrix_parts(matrix)
    rotation = check_matrix(block)[0]
    axis, angle = axis_angle.axis_angle_from_matrix(rotation)
    if angle == 0.0:
        axis = (0.0, 0.0, 1.0)
    point = (0.0, 0.0, 0.0)
    if column is not None:
        t = numpy.array(reals(column, 3, 'a translation column of 3 finite numbers'))
        d = numpy.array(axis)
        along = float(t @ d)
        size = float(numpy.abs(t).max())
        if abs(along) > 1e-9 * (1.0 + size) or (angle == 0.0 and size > 1e-9):
            raise RotationError(
                f'expected a 4x4 rotation about a point (translation perpendicular to the '
                f'axis), got {describe(matrix)}: translation {describe(t.tolist())} has '
                f'{along:.3g} along the axis {describe(axis)} of the rotation by {angle!r}',
                'shape')
        if angle != 0.0 and t.any():
            # t = (I - R) p for the point p of the axis nearest the origin (p . d = 0):
            # p = t / 2 + cot(angle / 2) / 2 (d x t), with t made exactly perpendicular to d.
            t = t - along * d
            p = 0.5 * t + (0.5 / tan(0.5 * angle)) * numpy.cross(d, t)
            if not numpy.isfinite(p).all():
                raise RotationError(
                    f'expected a 4x4 rotation about a point, got {describe(matrix)}: the '
                    f'rotation by {angle!r} is too small for a point of the translation '
                    f'{describe(t.tolist())} to be represented', 'shape')
            point = tuple(p.tolist())
    return angle, numpy.array(axis), numpy.array(point + (1.0,))


# -- random rotations ------------------------------------------------------------------------

def random_quaternion(rand=None) -> numpy.ndarray:
    """
    Return a uniformly distributed random unit quaternion (x, y, z, w) (Shoemake's method).

    :param rand: three independent numbers uniform in ``[0, 1]``; by default drawn from
        ``numpy.random.rand(3)`` (so ``numpy.random.seed`` repeats the sequence, as for
        ``tf_transformations``).
    :raises RotationError: ``rand`` that is not 3 finite numbers in ``[0, 1]``.
    """
    form = 'rand: 3 finite numbers in [0, 1]'
    if rand is None:
        rand = numpy.random.rand(3)
    u0, u1, u2 = reals(_values(rand), 3, form)
    if not (0.0 <= u0 <= 1.0 and 0.0 <= u1 <= 1.0 and 0.0 <= u2 <= 1.0):
        raise RotationError(f'expected {form}, got {describe(rand)}', 'shape')
    r1 = sqrt(1.0 - u0)
    r2 = sqrt(u0)
    t1 = _TAU * u1
    t2 = _TAU * u2
    return numpy.array((numpy.sin(t1) * r1, numpy.cos(t1) * r1,
                        numpy.sin(t2) * r2, numpy.cos(t2) * r2))


def random_rotation_matrix(rand=None) -> numpy.ndarray:
    """Return the 4x4 matrix of :func:`random_quaternion` (``rand`` as there)."""
    return quaternion_matrix(random_quaternion(rand))


# -- 4x4 transforms and vectors --------------------------------------------------------------

_MATRIX4_FORM = 'a 4x4 matrix of finite numbers'


def _matrix4x4(matrix) -> numpy.ndarray:
    """Return a float64 copy of a 4x4 matrix of finite numbers, or raise RotationError."""
    array = _finite_array(matrix, _MATRIX4_FORM)
    if array.shape != (4, 4):
        raise RotationError(
            f'expected {_MATRIX4_FORM}, got {describe(matrix)} of shape {array.shape}', 'shape')
    return array


def identity_matrix() -> numpy.ndarray:
    """Return the 4x4 identity matrix."""
    return numpy.identity(4)


def translation_matrix(direction) -> numpy.ndarray:
    """
    Return the 4x4 matrix of a translation by ``direction`` (x, y, z).

    :raises RotationError: ``direction`` that is not 3 finite numbers.
    """
    matrix = numpy.identity(4)
    matrix[:3, 3] = reals(_values(direction), 3, 'a translation of 3 finite numbers (x, y, z)')
    return matrix


def translation_from_matrix(matrix) -> numpy.ndarray:
    """
    Return the translation (x, y, z) of a 4x4 matrix, a copy.

    :raises RotationError: anything but a 4x4 matrix of finite numbers.
    """
    return _matrix4x4(matrix)[:3, 3].copy()


def inverse_matrix(matrix) -> numpy.ndarray:
    """
    Return the inverse of a square matrix (of any size, as in ``tf_transformations``).

    :raises RotationError: not a square matrix of finite numbers (``'shape'``,
        ``'non_finite'``), a singular one (``'determinant'``).
    """
    form = 'a square matrix of finite numbers'
    array = _finite_array(matrix, form)
    if array.ndim != 2 or array.shape[0] != array.shape[1]:
        raise RotationError(
            f'expected {form}, got {describe(matrix)} of shape {array.shape}', 'shape')
    try:
        return numpy.linalg.inv(array)
    except numpy.linalg.LinAlgError:
        raise RotationError(
            f'expected an invertible matrix, got {describe(matrix)}: it is singular',
            'determinant') from None


def concatenate_matrices(*matrices) -> numpy.ndarray:
    """
    Return the product of 4x4 matrices, left to right (the identity for none).

    :raises RotationError: an argument that is not a 4x4 matrix of finite numbers.
    """
    result = numpy.identity(4)
    for matrix in matrices:
        result = result @ _matrix4x4(matrix)
    return result


def is_same_transform(matrix0, matrix1) -> bool:
    """
    Return True if two 4x4 homogeneous matrices are the same transformation.

    Each is divided by its ``[3, 3]`` entry, then compared with ``numpy.allclose``.

    :raises RotationError: not a 4x4 matrix of finite numbers, or a ``[3, 3]`` entry of 0.
    """
    scaled = []
    for matrix in (matrix0, matrix1):
        array = _matrix4x4(matrix)
        if array[3, 3] == 0.0:
            raise RotationError(
                f'expected a homogeneous 4x4 matrix with M[3, 3] != 0, got {describe(matrix)}',
                'shape')
        scaled.append(array / array[3, 3])
    return bool(numpy.allclose(scaled[0], scaled[1]))


def vector_norm(data, axis=None, out=None):
    """
    Return the Euclidean norm of an array along ``axis`` (all of a 1-d array: a float).

    As in ``tf_transformations``: with ``out`` the norms are written there and None is
    returned; otherwise an array of at least one dimension, or a float for a 1-d ``data``.

    :raises RotationError: ``data`` that is not an array of finite numbers.
    """
    data = _finite_array(data, 'an array of finite numbers')
    if out is None:
        if data.ndim == 1:
            return hypot(*data.tolist())
        out = numpy.atleast_1d(numpy.sqrt(numpy.sum(data * data, axis=axis)))
        return out
    numpy.sqrt(numpy.sum(data * data, axis=axis), out=out)
    return None


def unit_vector(data, axis=None, out=None):
    """
    Return an array divided by its Euclidean norm along ``axis`` (all of a 1-d array).

    As in ``tf_transformations``: with ``out`` the result is written there and None is
    returned.

    :raises RotationError: ``data`` that is not an array of finite numbers, or a zero vector
        (``'zero_norm'``: it has no direction).
    """
    array = _finite_array(data, 'an array of finite numbers')
    if array.ndim == 1 and axis is None:
        length = numpy.array(hypot(*array.tolist()))
    else:
        length = numpy.atleast_1d(numpy.sqrt(numpy.sum(array * array, axis)))
        if axis is not None:
            length = numpy.expand_dims(length, axis)
    if array.size and not (length > 0.0).all():
        raise RotationError(
            f'expected a vector of non-zero norm, got {describe(data)}: it has no direction',
            'zero_norm')
    result = array / length if array.size else array
    if out is None:
        return result
    out[...] = result
    return None
