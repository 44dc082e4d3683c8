"""
``tf_transformations`` on this package's core, numpy only: every one of its public names.

A drop-in for ``tf_transformations`` 1.1 (the ROS 2 port of Christoph Gohlke's
``transformations.py``): switch with one line, ``from tf_transformations import ...`` becoming
``from rot_convert.transformations import ...`` (or ``from rot_convert import transformations
as tf_transformations``). Same names, argument order and defaults, its module constants and
its axes tables ``_AXES2TUPLE`` and ``_TUPLE2AXES``; no ROS import, no transforms3d; numpy 2.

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
string, random numbers outside ``[0, 1]``, a matrix with NaN or Inf, or whose inverse is
beyond the float range, given to ``inverse_matrix``.

Affine and projective transforms (``reflection_matrix``, ``scale_matrix``, ``shear_matrix``,
``projection_matrix``, ``clip_matrix``, ``compose_matrix``, ``orthogonalization_matrix``,
``superimposition_matrix`` and their inverses) follow ``tf_transformations``' definitions:
4x4 matrices acting on column vectors (x, y, z, 1), ``compose_matrix`` building
``T R Z S`` (translation, rotation by static x, y, z Euler angles, scale, then the upper
unit-triangular shear of x-y, x-z and y-z factors) as transforms3d does. Where
``tf_transformations`` is different on purpose:

* ``compose_matrix`` applies ``perspective`` (the last row becomes ``perspective (T R Z S)``;
  ``tf_transformations`` ignores it) and ``decompose_matrix`` returns it where the last row
  is not (0, 0, 0, 1), where ``tf_transformations`` returns None; with no perspective both
  agree.
* The ``*_from_matrix`` functions return one canonical answer where many rebuild the matrix:
  a normal or direction with its largest component positive (with ``shear_from_matrix`` an
  angle in ``[0, pi/2)``), the point of the plane nearest the origin; an orthogonal
  projection has ``direction`` None; the identity is a shear by 0 and a uniform scaling by
  1. ``tf_transformations`` returns an eigenvector of ``numpy.linalg.eig``'s choosing.
* :class:`~rot_convert.core.errors.RotationError` (a ``ValueError``) where
  ``tf_transformations`` returns NaN, a matrix of another kind or parameters that rebuild
  something else: a zero normal or direction; a shear direction not perpendicular to the
  normal (within 1e-6); a projection direction parallel to the plane, or a perspective point
  on it; a ``*_from_matrix`` of a matrix that is not of that kind (rebuilt to within 1e-6 of
  its largest entry); ``decompose_matrix`` of a singular matrix; ``superimposition_matrix``
  of fewer than 3 points or of points on one line (the rotation about the line is
  undetermined); ``orthogonalization_matrix`` of a length <= 0 or angles of no cell; an
  invalid frustum in ``clip_matrix`` (a ``ValueError`` there too).
* Lists and tuples are accepted everywhere: on numpy 2, ``tf_transformations``'
  ``projection_matrix``, ``projection_from_matrix``, ``superimposition_matrix`` and
  ``arcball_nearest_axis`` raise for them (``numpy.array(..., copy=False)``), which fails two
  of its own tests.
* :class:`Arcball` also starts from a 3x3 matrix or an ``x, y, z, w`` object, and
  ``setconstrain`` takes any true value (``tf_transformations``: only ``True``).
"""

from math import atan2, cos, hypot, inf, isfinite, pi, sin, sqrt, tan
from struct import Struct

import numpy

from rot_convert.core import axis_angle
from rot_convert.core import euler
from rot_convert.core import quaternion as quat
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import check_matrix
from rot_convert.core.matrix import determinant
from rot_convert.core.matrix import nearest_rotation
from rot_convert.core.validation import describe
from rot_convert.core.validation import length_error
from rot_convert.core.validation import reals

__all__ = [
    'Arcball', 'AXES_TUPLES', 'ROTATION_IDENTITY', 'SHEAR_IDENTITY', 'TRANSLATION_IDENTITY',
    'ZOOM_IDENTITY', 'arcball_constrain_to_axis', 'arcball_map_to_sphere',
    'arcball_nearest_axis', 'clip_matrix', 'compose_matrix', 'concatenate_matrices',
    'decompose_matrix', 'euler_from_matrix', 'euler_from_quaternion', 'euler_matrix',
    'identity_matrix', 'inverse_matrix', 'is_same_transform', 'orthogonalization_matrix',
    'projection_from_matrix', 'projection_matrix', 'quaternion_about_axis',
    'quaternion_conjugate', 'quaternion_from_euler', 'quaternion_from_matrix',
    'quaternion_inverse', 'quaternion_matrix', 'quaternion_multiply', 'quaternion_slerp',
    'random_quaternion', 'random_rotation_matrix', 'random_vector', 'reflection_from_matrix',
    'reflection_matrix', 'rotation_from_matrix', 'rotation_matrix', 'scale_from_matrix',
    'scale_matrix', 'shear_from_matrix', 'shear_matrix', 'superimposition_matrix',
    'translation_from_matrix', 'translation_matrix', 'unit_vector', 'vector_norm',
]

#: The 24 axes strings and their encoded tuples (firstaxis, parity, repetition, frame), as
#: ``tf_transformations`` defines them, under its name ``_AXES2TUPLE`` too.
_AXES2TUPLE = AXES_TUPLES = {
    'sxyz': (0, 0, 0, 0), 'sxyx': (0, 0, 1, 0), 'sxzy': (0, 1, 0, 0),
    'sxzx': (0, 1, 1, 0), 'syzx': (1, 0, 0, 0), 'syzy': (1, 0, 1, 0),
    'syxz': (1, 1, 0, 0), 'syxy': (1, 1, 1, 0), 'szxy': (2, 0, 0, 0),
    'szxz': (2, 0, 1, 0), 'szyx': (2, 1, 0, 0), 'szyz': (2, 1, 1, 0),
    'rzyx': (0, 0, 0, 1), 'rxyx': (0, 0, 1, 1), 'ryzx': (0, 1, 0, 1),
    'rxzx': (0, 1, 1, 1), 'rxzy': (1, 0, 0, 1), 'ryzy': (1, 0, 1, 1),
    'rzxy': (1, 1, 0, 1), 'ryxy': (1, 1, 1, 1), 'ryxz': (2, 0, 0, 1),
    'rzxz': (2, 0, 1, 1), 'rxyz': (2, 1, 0, 1), 'rzyz': (2, 1, 1, 1)}
#: The axes string of each encoded tuple.
_TUPLE2AXES = {code: name for name, code in _AXES2TUPLE.items()}
#: ``tf_transformations``' table of the axis after each (for its encoded tuples).
_NEXT_AXIS = [1, 2, 0, 1]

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
#: The core's plan of each sequence ``_plan`` gives, for :func:`euler_from_matrix`.
_MATRIX_PLANS = {plan[0]: euler.sequence_plan(plan[0]) for plan in _PLANS.values()}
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
    if q.__class__ is numpy.ndarray and q.shape == (4,) and q.dtype == numpy.float64:
        values = q.tolist()
        total = values[0] + values[1] + values[2] + values[3]
        if total - total == 0.0:    # NaN for any NaN or infinity
            return values
    values = _xyzw_values(q)
    return _fast_floats(values, 4) or reals(values, 4, _XYZW_FORM)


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


def _all_finite(array: numpy.ndarray) -> bool:
    """Tell whether a float array holds no NaN or infinity (small ones summed in Python)."""
    if array.size <= 16:
        total = sum(array.ravel().tolist())
        if total - total == 0.0:    # NaN for any NaN or infinity, or a sum beyond the range
            return True
    return bool(numpy.isfinite(array).all())


def _finite_array(value, form: str) -> numpy.ndarray:
    """
    Return an array of finite real numbers as float64, or raise RotationError.

    A float64 array comes back as it is (callers do not write to it), others as a copy.
    """
    try:
        array = numpy.asarray(value)
    except (TypeError, ValueError):
        raise RotationError(f'expected {form}, got {describe(value)}', 'shape') from None
    if array.dtype.kind not in 'iuf':
        raise RotationError(
            f'expected {form}, got {describe(value)} of {array.dtype} values, not real numbers',
            'shape')
    if array.dtype != numpy.float64:
        array = array.astype(numpy.float64)
    if not _all_finite(array):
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
            r0, r1, r2, _ = matrix.tolist()
            return (r0[:3], r1[:3], r2[:3]), [r0[3], r1[3], r2[3]]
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


#: The 3x3 block of a C-ordered float64 array of shape 4x4 or 3x3, read from its buffer.
_BLOCK_READERS = {(4, 4): Struct('3d8x3d8x3d').unpack_from, (3, 3): Struct('9d').unpack_from}
_FLOAT64 = numpy.dtype(numpy.float64)


def _rotation(matrix) -> tuple:
    """
    Return the checked 3x3 rotation of a 3x3 or 4x4 matrix (projected if slightly off).

    A float64 array whose block has ``||R||_F^2 = 3 + s`` and ``det R = 1 + d`` with ``|s|``,
    ``|d| <= 1e-14`` is a rotation as :func:`check_matrix` would return it, and is returned
    at once: the squared singular values ``x_k`` of ``R`` have mean ``1 + s / 3`` and
    geometric mean ``(1 + d)^(2/3)``, so by the Cartwright-Field inequality
    (``sum (x_k - mean)^2 <= 6 max(x) (AM - GM)``) ``||R^T R - I||_F^2 = sum (x_k - 1)^2 <=
    6 |s| + 18 |d| + s^2 / 3 < 4e-13`` with rounding: below ``check_matrix``'s tolerance
    (1e-6) squared. NaN and Inf fail the comparisons; all else goes to ``check_matrix``.
    """
    if matrix.__class__ is numpy.ndarray and matrix.dtype is _FLOAT64:
        try:
            read = _BLOCK_READERS[matrix.shape]
            a, b, c, d, e, f, g, h, i = block = read(matrix)
        except (KeyError, ValueError, BufferError):     # another shape; not C-contiguous
            pass
        else:
            norm = hypot(*block)
            # det R by cofactors, as core.matrix.determinant (inline: this is the hot path)
            det = a * (e * i - f * h) + b * (f * g - d * i) + c * (d * h - e * g)
            if -1e-14 <= norm * norm - 3.0 <= 1e-14 and -1e-14 <= det - 1.0 <= 1e-14:
                return ((a, b, c), (d, e, f), (g, h, i))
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
    if not (ai.__class__ is float and aj.__class__ is float and ak.__class__ is float):
        ai, aj, ak = _plain(ai), _plain(aj), _plain(ak)
    w, x, y, z = euler.quaternion_from_euler((ak, aj, ai) if reverse else (ai, aj, ak),
                                             sequence)
    return numpy.array((x, y, z, w))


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
    try:                        # _axes inline: in a call this short a function call shows
        sequence, reverse, odd_proper = plan = _PLANS[axes]
    except (KeyError, TypeError):
        sequence, reverse, odd_proper = plan = _axes(axes)
    # The core's step under euler.euler_from_matrix_with_margin, given the core plan looked up
    # here once: the public function's lookup and repacking are a sizeable part of this call.
    t1, t2, t3, _, locked = euler._from_matrix(_rotation(matrix), _MATRIX_PLANS[sequence])
    if odd_proper:
        return _tf_branch((t1, t2, t3), locked, plan)
    return (t3, t2, t1) if reverse else (t1, t2, t3)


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
    if quaternion.__class__ is numpy.ndarray and quaternion.dtype is _FLOAT64:
        # the shape is checked by the unpacking (ValueError) and the sum (TypeError for rows)
        try:
            x, y, z, w = quaternion.tolist()
            total = x + y + z + w
            finite = total - total == 0.0   # NaN for any NaN or infinity
        except (TypeError, ValueError):
            finite = False
        if finite:
            conjugate = quaternion.copy()   # faster than numpy.array() of 4 floats
            conjugate[0] = -x
            conjugate[1] = -y
            conjugate[2] = -z
            return conjugate
    x, y, z, w = _raw_xyzw(quaternion)
    return numpy.array((-x, -y, -z, w))


def quaternion_inverse(quaternion) -> numpy.ndarray:
    """
    Return the inverse ``q* / ||q||^2`` of a quaternion (x, y, z, w), of any non-zero norm.

    :raises RotationError: a quaternion that is not 4 finite numbers, or zero.
    """
    x, y, z, w = values = _raw_xyzw(quaternion)
    if not (x or y or z or w):
        raise _zero_norm_error(values, 0.0, 'it has no inverse')
    # the core's quaternion_inverse, q* / n / n: n^2 may underflow or overflow where n does not
    n = hypot(x, y, z, w)
    return numpy.array((-x / n / n, -y / n / n, -z / n / n, w / n / n))


def _fraction(value, name: str) -> float:
    """Return a finite real number argument as a float, or raise RotationError."""
    if value.__class__ is float and isfinite(value):
        return value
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
    a0, a1, a2, a3 = q0
    b0, b1, b2, b3 = q1
    if shortestpath and d < 0.0:
        b0, b1, b2, b3 = -b0, -b1, -b2, -b3
    difference = hypot(a0 - b0, a1 - b1, a2 - b2, a3 - b3)
    total = hypot(a0 + b0, a1 + b1, a2 + b2, a3 + b3)
    theta = 2.0 * atan2(difference, total)
    # The great circle q0 cos(phi) + u sin(phi), u the unit vector in the plane of q0 and q1
    # perpendicular to q0 (q1 is reached at phi = theta), walked to
    # phi = fraction (theta + spin pi); for spin 0 this is the usual slerp. u is built from
    # q1 - q0 + (1 - d) q0 with 1 - d = 2 sin^2(theta / 2), which keeps its accuracy for
    # close quaternions, and made perpendicular to q0 once more, so that the result is a
    # unit quaternion to rounding even where the weights of q0 and q1 would be large.
    one_minus_d = 2.0 * sin(0.5 * theta) ** 2
    w0 = b0 - a0 + one_minus_d * a0
    w1 = b1 - a1 + one_minus_d * a1
    w2 = b2 - a2 + one_minus_d * a2
    w3 = b3 - a3 + one_minus_d * a3
    for _ in range(2):
        along = a0 * w0 + a1 * w1 + a2 * w2 + a3 * w3
        w0, w1, w2, w3 = w0 - along * a0, w1 - along * a1, w2 - along * a2, w3 - along * a3
        norm = hypot(w0, w1, w2, w3)
        w0, w1, w2, w3 = w0 / norm, w1 / norm, w2 / norm, w3 / norm
    phi = fraction * (theta + spin * pi)
    c, s = cos(phi), sin(phi)
    # the core's order is w, x, y, z
    return numpy.array((c * a1 + s * w1, c * a2 + s * w2, c * a3 + s * w3, c * a0 + s * w0))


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
    if point is None:
        return _matrix4(rotation)
    p = _point(point)
    return numpy.array(_rows(rotation, [p[i] - _dot(rotation[i], p) for i in range(3)]))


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
    values = _values(rand)
    u0, u1, u2 = _fast_floats(values, 3) or reals(values, 3, form)
    if not (0.0 <= u0 <= 1.0 and 0.0 <= u1 <= 1.0 and 0.0 <= u2 <= 1.0):
        raise RotationError(f'expected {form}, got {describe(rand)}', 'shape')
    r1 = sqrt(1.0 - u0)
    r2 = sqrt(u0)
    t1 = _TAU * u1
    t2 = _TAU * u2
    return numpy.array((sin(t1) * r1, cos(t1) * r1, sin(t2) * r2, cos(t2) * r2))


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


_MATRIX4_READER = Struct('16d').unpack_from


def _affine_inverse(matrix):
    """
    Return the inverse of an affine 4x4 float64 array by cofactors, or None.

    An affine matrix ``[A t; 0 1]`` has the inverse ``[A^-1, -A^-1 t; 0 1]``, and ``A^-1`` is
    the transposed cofactor matrix of ``A`` over ``det A``. This is only used where that is
    as accurate as LAPACK's LU: where ``|det A|`` is at least half the product of the norms of
    the rows of ``A`` (its rows scaled to unit norm then have a condition number below 11),
    with the products far from overflow and underflow. None for anything else (another last
    row, NaN, Inf, a near-singular or badly scaled ``A``, an array not C-ordered).
    """
    try:
        a, b, c, x, d, e, f, y, g, h, i, z, p, q, r, s = _MATRIX4_READER(matrix)
    except (ValueError, BufferError):   # not C-contiguous
        return None
    c11 = e * i - f * h
    c12 = f * g - d * i
    c13 = d * h - e * g
    det = a * c11 + b * c12 + c * c13
    scale = hypot(a, b, c) * hypot(d, e, f) * hypot(g, h, i)
    if not (p == 0.0 and q == 0.0 and r == 0.0 and s == 1.0
            and 1e-150 < scale < 1e150 and abs(det) >= 0.5 * scale):
        return None
    rows = (
        [c11 / det, (c * h - b * i) / det, (b * f - c * e) / det],
        [c12 / det, (a * i - c * g) / det, (c * d - a * f) / det],
        [c13 / det, (b * g - a * h) / det, (a * e - b * d) / det],
    )
    for row in rows:
        row.append(-(row[0] * x + row[1] * y + row[2] * z))
    total = sum(rows[0]) + sum(rows[1]) + sum(rows[2])
    if total - total != 0.0:    # NaN or Inf: a NaN in t, or -A^-1 t beyond the float range
        return None
    return numpy.array((*rows, [0.0, 0.0, 0.0, 1.0]))


def inverse_matrix(matrix) -> numpy.ndarray:
    """
    Return the inverse of a square matrix (of any size, as in ``tf_transformations``).

    :raises RotationError: not a square matrix of finite numbers (``'shape'``,
        ``'non_finite'``), a singular one, or one whose inverse is beyond the float range
        (``'determinant'``).
    """
    if (matrix.__class__ is numpy.ndarray and matrix.dtype is _FLOAT64
            and matrix.shape == (4, 4)):
        inverse = _affine_inverse(matrix)
        if inverse is not None:
            return inverse
    form = 'a square matrix of finite numbers'
    array = _finite_array(matrix, form)
    if array.ndim != 2 or array.shape[0] != array.shape[1]:
        raise RotationError(
            f'expected {form}, got {describe(matrix)} of shape {array.shape}', 'shape')
    try:
        inverse = numpy.linalg.inv(array)
    except numpy.linalg.LinAlgError:
        inverse = None
    if inverse is None or not _all_finite(inverse):
        why = 'it is singular' if inverse is None else 'its inverse is beyond the float range'
        raise RotationError(
            f'expected an invertible matrix, got {describe(matrix)}: {why}', 'determinant')
    return inverse


def concatenate_matrices(*matrices) -> numpy.ndarray:
    """
    Return the product of 4x4 matrices, left to right (the identity for none).

    :raises RotationError: an argument that is not a 4x4 matrix of finite numbers.
    """
    try:
        result = None
        for matrix in matrices:
            if not (matrix.dtype == numpy.float64 and matrix.shape == (4, 4)):
                raise TypeError
            # the identity times the first matrix is that matrix: start from a copy of it
            result = matrix.copy() if result is None else numpy.dot(result, matrix)
        if result is None:
            return numpy.identity(4)
        # a NaN or an infinity in a factor leaves one in every column of its rows' products
        if _all_finite(result):
            return result
    except (AttributeError, TypeError):     # not all float64 4x4 arrays: checked below
        pass
    result = numpy.identity(4)
    for matrix in matrices:
        result = result @ _matrix4x4(matrix)
    return result


def is_same_transform(matrix0, matrix1) -> bool:
    """
    Return True if two 4x4 homogeneous matrices are the same transformation.

    Each is divided by its ``[3, 3]`` entry, then compared as ``numpy.allclose`` compares
    (``|a - b| <= 1e-8 + 1e-5 |b|`` for every entry).

    :raises RotationError: not a 4x4 matrix of finite numbers, or a ``[3, 3]`` entry of 0.
    """
    scaled = []
    for matrix in (matrix0, matrix1):
        rows = _rows4(matrix)
        last = rows[3][3]
        if last == 0.0:
            raise RotationError(
                f'expected a homogeneous 4x4 matrix with M[3, 3] != 0, got {describe(matrix)}',
                'shape')
        scaled.append([v / last for row in rows for v in row])
    return all(abs(a - b) <= 1e-8 + 1e-5 * abs(b) for a, b in zip(*scaled))


def vector_norm(data, axis=None, out=None):
    """
    Return the Euclidean norm of an array along ``axis`` (all of a 1-d array: a float).

    As in ``tf_transformations``: with ``out`` the norms are written there and None is
    returned; otherwise an array of at least one dimension, or a float for a 1-d ``data``.

    :raises RotationError: ``data`` that is not an array of finite numbers.
    """
    if (out is None and data.__class__ is numpy.ndarray and data.ndim == 1 and data.size <= 16
            and data.dtype == numpy.float64):
        norm = hypot(*data.tolist())
        if isfinite(norm):
            return norm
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
    if (out is None and axis is None and data.__class__ is numpy.ndarray and data.ndim == 1
            and 0 < data.size <= 16 and data.dtype == numpy.float64):
        values = data.tolist()
        norm = hypot(*values)
        if norm > 0.0 and isfinite(norm):
            return numpy.array([v / norm for v in values])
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
    result = array / length if array.size else array.copy()
    if out is None:
        return result
    out[...] = result
    return None


def random_vector(size) -> numpy.ndarray:
    """
    Return an array of random floats in ``[0, 1)`` of shape ``size``.

    Drawn from ``numpy.random.random``, so that ``numpy.random.seed`` repeats it, as for
    ``tf_transformations``.
    """
    return numpy.random.random(size)


# -- affine and projective 4x4 transforms ------------------------------------------------------
#
# Matrices act on column vectors (x, y, z, 1), as everywhere in this module. Each *_from_matrix
# finds the parameters from the matrix's algebra (the rank-one part I - A, the perspective row)
# and rebuilds the matrix from them: a matrix that is not of the kind asked for raises
# RotationError instead of returning parameters that rebuild something else. The arithmetic
# is on Python floats (rows of lists), numpy arrays only at the boundary: for 3-vectors and
# 4x4 matrices this is several times faster than numpy's per-call overhead.

#: How far (relative to the largest entry) a matrix may be from the one rebuilt from the
#: parameters found, or a vector from orthogonal or parallel, to count as of the kind asked.
_FIT = 1e-6
_VECTOR_FORM = '3 finite numbers (x, y, z)'
_LAST_ROW = (0.0, 0.0, 0.0, 1.0)
_ZEROS4 = numpy.zeros((4, 4))


#: The element types that :func:`_fast_floats` takes without the core's full validation.
_FAST_CLASSES = frozenset((float, int, numpy.float64))


def _fast_floats(values, count: int):
    """
    Return a list or tuple of ``count`` finite floats or ints as a tuple of floats, else None.

    The fast path of the checks: anything else (bools, strings, other sequences, NaN, or sums
    beyond the float range) goes to the core's validation, which names the problem.
    """
    if ((values.__class__ is list or values.__class__ is tuple) and len(values) == count
            and _FAST_CLASSES.issuperset(map(type, values))):
        values = tuple(map(float, values))
        total = sum(values)
        if total - total == 0.0:    # NaN for any NaN or infinity
            return values
    return None


def _vector(value, name: str) -> tuple:
    """Return a vector argument as 3 floats, or raise RotationError naming the argument."""
    values = _values(value)
    return _fast_floats(values, 3) or reals(values, 3, f'{name}: {_VECTOR_FORM}')


def _unit(value, name: str) -> tuple:
    """Return a direction argument as a unit 3-vector; a zero one raises 'zero_norm'."""
    x, y, z = _vector(value, name)
    norm = hypot(x, y, z)
    if not norm > 0.0:
        raise RotationError(
            f'expected {name} of non-zero norm, got {describe(value)}: it has no direction',
            'zero_norm')
    return x / norm, y / norm, z / norm


def _dot(a, b) -> float:
    """Return the dot product of two 3-vectors."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def _cross(a, b) -> tuple:
    """Return the cross product of two 3-vectors."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def _rows(block, column) -> list:
    """Return the 4 rows of the affine matrix of a 3x3 block (3 rows) and a column of 3."""
    return [[*block[0], column[0]], [*block[1], column[1]], [*block[2], column[2]],
            list(_LAST_ROW)]


def _identity_minus(scale: float, u, v) -> list:
    """Return the 3x3 block ``I - scale u v^T`` as 3 row lists."""
    return [[(1.0 if i == j else 0.0) - scale * u[i] * v[j] for j in range(3)]
            for i in range(3)]


def _rows4(matrix) -> list:
    """Return a 4x4 matrix of finite numbers as 4 row lists of floats, or raise RotationError."""
    if matrix.__class__ is numpy.ndarray and matrix.shape == (4, 4):
        rows = matrix.tolist()
        if all(map(isfinite, rows[0] + rows[1] + rows[2] + rows[3])):
            if all(v.__class__ is float for v in rows[0] + rows[1] + rows[2] + rows[3]):
                return rows
    return _matrix4x4(matrix).tolist()


def _block(rows, shift: float = 0.0, sign: float = 1.0) -> list:
    """Return ``sign A + shift I`` of the 3x3 block ``A`` of 4x4 rows."""
    return [[sign * rows[i][j] + (shift if i == j else 0.0) for j in range(3)]
            for i in range(3)]


def _not_of_kind(matrix, kind: str, why: str) -> RotationError:
    """Return the 'shape' error of a 4x4 matrix that is not a matrix of ``kind``."""
    return RotationError(f'expected {kind}, got {describe(matrix)}: {why}', 'shape')


def _check_rebuilt(matrix, given: list, rebuilt: list, kind: str) -> None:
    """Raise the 'shape' error unless the rows ``rebuilt`` are ``given`` within ``_FIT``."""
    error = 0.0
    size = 1.0
    for row, other in zip(given, rebuilt):
        for a, b in zip(row, other):
            error = max(error, abs(a - b))
            size = max(size, abs(a))
    if not error <= _FIT * size:
        raise _not_of_kind(matrix, kind, f'it is not one (off by {error:.3g})')


def _rank_one(block) -> tuple:
    """
    Return ``(column, row)`` with ``block = column row^T`` for a 3x3 block of rank one.

    Both are read through the largest entry; the column is unit with its largest component
    positive. None for a block of zeros.
    """
    best, bi, bj = 0.0, 0, 0
    for i in range(3):
        for j in range(3):
            size = abs(block[i][j])
            if size > best:
                best, bi, bj = size, i, j
    if best == 0.0:
        return None
    column = (block[0][bj], block[1][bj], block[2][bj])
    norm = hypot(*column)
    if column[bi] < 0.0:    # the largest component of the column is at the largest entry
        norm = -norm
    column = (column[0] / norm, column[1] / norm, column[2] / norm)
    row = block[bi]
    along = column[bi]
    return column, (row[0] / along, row[1] / along, row[2] / along)


def _vector_array(v) -> numpy.ndarray:
    """Return a 3-vector as a float64 array."""
    return numpy.array(v, dtype=numpy.float64)


def _reflection_rows(p, n) -> list:
    """Return the rows of the mirror at the plane through ``p`` with unit normal ``n``."""
    offset = 2.0 * _dot(p, n)
    return _rows(_identity_minus(2.0, n, n), [offset * c for c in n])


def reflection_matrix(point, normal) -> numpy.ndarray:
    """
    Return the 4x4 matrix of the mirror at the plane through ``point`` with ``normal``.

    ``I - 2 n n^T`` with ``n`` the unit normal, and the translation ``2 (point . n) n``.
    ``point`` is (x, y, z) or (x, y, z, 1).

    :raises RotationError: a normal that is not 3 finite numbers or is zero, a bad point.
    """
    return numpy.array(_reflection_rows(_point(point), _unit(normal, 'normal')))


def reflection_from_matrix(matrix) -> tuple:
    """
    Return ``(point, normal)`` of a reflection matrix: the arguments of :func:`reflection_matrix`.

    ``normal`` is the unit normal with its largest component positive (``tf_transformations``
    takes either sign), ``point`` (x, y, z) the point of the plane nearest the origin (any
    point of the plane is a valid answer).

    :raises RotationError: anything but a 4x4 matrix of finite numbers, or one that is no
        mirror at a plane (``'shape'``).
    """
    given = _rows4(matrix)
    parts = _rank_one(_block(given, 1.0, -1.0))
    if parts is None:
        raise _not_of_kind(matrix, 'a reflection matrix', 'it mirrors nothing')
    n = parts[0]
    offset = 0.5 * (given[0][3] * n[0] + given[1][3] * n[1] + given[2][3] * n[2])
    point = (offset * n[0], offset * n[1], offset * n[2])
    _check_rebuilt(matrix, given, _reflection_rows(point, n), 'a reflection matrix')
    return _vector_array(point), _vector_array(n)


def _scale_rows(factor: float, o, d) -> list:
    """Return the rows of a scaling by ``factor`` about ``o``, along unit ``d`` (or None)."""
    if d is None:
        return [[factor, 0.0, 0.0, (1.0 - factor) * o[0]],
                [0.0, factor, 0.0, (1.0 - factor) * o[1]],
                [0.0, 0.0, factor, (1.0 - factor) * o[2]], list(_LAST_ROW)]
    offset = (1.0 - factor) * _dot(o, d)
    return _rows(_identity_minus(1.0 - factor, d, d), [offset * c for c in d])


def scale_matrix(factor, origin=None, direction=None) -> numpy.ndarray:
    """
    Return the 4x4 matrix of a scaling by ``factor`` about ``origin``, along ``direction``.

    Without ``direction`` the scaling is uniform, ``factor I``; with it only along that
    direction, ``I - (1 - factor) d d^T`` with ``d`` the unit direction. ``origin`` (default
    the origin) is the fixed point, (x, y, z) or (x, y, z, 1). A factor of -1 is the point
    reflection.

    :raises RotationError: a factor that is not a finite number, a bad origin, a direction
        that is not 3 finite numbers or is zero.
    """
    factor = _fraction(factor, 'factor')
    o = (0.0, 0.0, 0.0) if origin is None else _point(origin)
    d = None if direction is None else _unit(direction, 'direction')
    return numpy.array(_scale_rows(factor, o, d))


def scale_from_matrix(matrix) -> tuple:
    """
    Return ``(factor, origin, direction)`` of a scaling matrix: :func:`scale_matrix`'s arguments.

    ``direction`` is None for a uniform scaling, else the unit direction with its largest
    component positive. ``origin`` (x, y, z) is the fixed point nearest the origin (for a
    directional scaling any point of a plane is fixed); (0, 0, 0) for the identity.

    :raises RotationError: anything but a 4x4 matrix of finite numbers, or one that is not a
        uniform or directional scaling (``'shape'``).
    """
    kind = 'a scaling matrix'
    given = _rows4(matrix)
    t = (given[0][3], given[1][3], given[2][3])
    trace = given[0][0] + given[1][1] + given[2][2]
    uniform = trace / 3.0
    spread = max(abs(given[i][j] - (uniform if i == j else 0.0))
                 for i in range(3) for j in range(3))
    if spread <= _FIT * max(1.0, abs(uniform)):
        factor, direction = uniform, None
        origin = (0.0, 0.0, 0.0) if factor == 1.0 else tuple(c / (1.0 - factor) for c in t)
    else:
        factor = trace - 2.0
        direction = _rank_one(_block(given, 1.0, -1.0))[0]
        offset = _dot(t, direction) / (1.0 - factor)
        origin = tuple(offset * c for c in direction)
    if not all(map(isfinite, origin)):
        raise _not_of_kind(matrix, kind, 'its fixed point is too far to be represented')
    _check_rebuilt(matrix, given, _scale_rows(factor, origin, direction), kind)
    return factor, _vector_array(origin), None if direction is None else _vector_array(direction)


def _degrees_between(a, b) -> float:
    """Return the angle in degrees between two unit 3-vectors."""
    return atan2(hypot(*_cross(a, b)), _dot(a, b)) * 180.0 / pi


def _shear_rows(angle: float, d, p, n) -> list:
    """Return the rows of a shear by ``angle`` along unit ``d`` on the plane ``p``, unit ``n``."""
    slope = tan(angle)
    offset = -slope * _dot(p, n)
    return _rows(_identity_minus(-slope, d, n), [offset * c for c in d])


def shear_matrix(angle, direction, point, normal) -> numpy.ndarray:
    """
    Return the 4x4 matrix of a shear by ``angle`` along ``direction`` on a plane.

    The plane goes through ``point`` with ``normal``, which must be perpendicular to
    ``direction``: a point at distance ``h`` from the plane moves by ``tan(angle) h`` along
    the unit direction, ``I + tan(angle) d n^T``. The determinant is 1.

    :raises RotationError: an angle that is not a finite number, a direction or normal that is
        not 3 finite numbers, is zero, or the two not perpendicular (within 1e-6), a bad point.
    """
    angle = _fraction(angle, 'angle')
    d = _unit(direction, 'direction')
    n = _unit(normal, 'normal')
    if abs(_dot(d, n)) > _FIT:
        raise RotationError(
            f'expected a direction perpendicular to the normal, got direction '
            f'{describe(direction)} and normal {describe(normal)} at '
            f'{_degrees_between(d, n):.6g} degrees', 'shape')
    return numpy.array(_shear_rows(angle, d, _point(point), n))


def shear_from_matrix(matrix) -> tuple:
    """
    Return ``(angle, direction, point, normal)`` of a shear matrix (see :func:`shear_matrix`).

    ``angle`` is in ``[0, pi/2)``; ``direction`` is the unit direction with its largest
    component positive and ``normal`` the unit normal of that sign; ``point`` (x, y, z) the
    point of the plane nearest the origin. The identity is a shear by 0 (direction (1, 0, 0),
    normal (0, 0, 1)).

    :raises RotationError: anything but a 4x4 matrix of finite numbers, or one that is not a
        shear (``'shape'``).
    """
    kind = 'a shear matrix'
    given = _rows4(matrix)
    parts = _rank_one(_block(given, -1.0))
    if parts is None:
        angle, d, n, point = 0.0, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
    else:
        d, row = parts
        slope = hypot(*row)
        n = (row[0] / slope, row[1] / slope, row[2] / slope)
        if abs(_dot(d, n)) > _FIT:
            raise _not_of_kind(matrix, kind, 'its direction is not in its plane')
        angle = atan2(slope, 1.0)
        offset = -(given[0][3] * d[0] + given[1][3] * d[1] + given[2][3] * d[2]) / slope
        point = (offset * n[0], offset * n[1], offset * n[2])
    _check_rebuilt(matrix, given, _shear_rows(angle, d, point, n), kind)
    return angle, _vector_array(d), _vector_array(point), _vector_array(n)


def _projection_rows(p, n, d, e, pseudo: bool) -> list:
    """Return the rows of :func:`projection_matrix` for checked floats (unit ``n``, ``d``)."""
    height = _dot(p, n)
    if e is not None:
        depth = _dot(e, n) - height
        block = [[(depth if i == j else 0.0) - e[i] * n[j] for j in range(3)] for i in range(3)]
        if pseudo:
            block = [[block[i][j] - n[i] * n[j] for j in range(3)] for i in range(3)]
            column = [height * (a + b) for a, b in zip(e, n)]
        else:
            column = [height * a for a in e]
        rows = _rows(block, column)
        rows[3] = [-n[0], -n[1], -n[2], _dot(e, n)]
        return rows
    if d is not None:
        across = _dot(d, n)
        return _rows(_identity_minus(1.0 / across, d, n), [height / across * c for c in d])
    return _rows(_identity_minus(1.0, n, n), [height * c for c in n])


def projection_matrix(point, normal, direction=None, perspective=None,
                      pseudo=False) -> numpy.ndarray:
    """
    Return the 4x4 matrix of a projection onto the plane through ``point`` with ``normal``.

    With neither ``direction`` nor ``perspective`` the projection is orthogonal; with
    ``direction`` parallel along it; with ``perspective`` (the eye point) central, from that
    point. With ``pseudo`` a perspective projection keeps the relative depth, so that the
    perspective matrix is the orthogonal one times the pseudo-perspective one. ``point`` and
    ``perspective`` are (x, y, z) or (x, y, z, 1); ``normal`` and ``direction`` (x, y, z), of
    any non-zero norm.

    :raises RotationError: a vector or point that is not 3 finite numbers, a zero normal or
        direction, a direction parallel to the plane, an eye point on the plane.
    """
    p = _point(point)
    n = _unit(normal, 'normal')
    d = e = None
    if perspective is not None:
        e = _point(perspective)
        depth = _dot(e, n) - _dot(p, n)
        if abs(depth) <= _FIT * max(1.0, hypot(*e), abs(_dot(p, n))):
            raise RotationError(
                f'expected a perspective point off the plane, got {describe(perspective)} '
                f'at distance {depth:.3g} from the plane through {describe(point)} with '
                f'normal {describe(normal)}', 'shape')
    elif direction is not None:
        d = _unit(direction, 'direction')
        if abs(_dot(d, n)) <= _FIT:
            raise RotationError(
                f'expected a direction not parallel to the plane, got {describe(direction)} '
                f'with the normal {describe(normal)}', 'shape')
    return numpy.array(_projection_rows(p, n, d, e, bool(pseudo)))


def _scaled_rows(rows, factor: float) -> list:
    """Return 4x4 rows divided by ``factor``."""
    return [[v / factor for v in row] for row in rows]


def projection_from_matrix(matrix, pseudo=False) -> tuple:
    """
    Return ``(point, normal, direction, perspective, pseudo)`` of a projection matrix.

    These are the arguments of :func:`projection_matrix` that rebuild it (up to the factor of
    a homogeneous matrix): ``point`` the point (x, y, z, 1) of the plane nearest the origin,
    ``normal`` unit; ``direction`` None for an orthogonal projection, else unit with a positive
    dot product with ``normal``; ``perspective`` the eye point (x, y, z) or None. Whether the
    perspective projection is a pseudo one cannot be read from the matrix: say it with
    ``pseudo``, as in ``tf_transformations``.

    :raises RotationError: anything but a 4x4 matrix of finite numbers, or one that is not a
        projection of the kind asked for (``'shape'``).
    """
    given = _rows4(matrix)
    last = given[3]
    pseudo = bool(pseudo)
    kind = 'a pseudo-perspective projection matrix' if pseudo else 'a projection matrix'
    size = hypot(last[0], last[1], last[2])
    largest = max(abs(v) for row in given[:3] for v in row)
    if size <= _FIT * max(1.0, largest) and not pseudo:
        if last[3] == 0.0:
            raise _not_of_kind(matrix, kind, 'M[3, 3] is 0 and M[3, :3] too')
        scaled = _scaled_rows(given, last[3])
        parts = _rank_one(_block(scaled, 1.0, -1.0))
        if parts is None:
            raise _not_of_kind(matrix, kind, 'it projects nothing')
        d, row = parts
        n = _canonical(_normalised(row))
        across = _dot(d, n)
        if across < 0.0:
            d, across = (-d[0], -d[1], -d[2]), -across
        if across == 0.0:
            raise _not_of_kind(matrix, kind, 'its direction is in its plane')
        height = (scaled[0][3] * d[0] + scaled[1][3] * d[1] + scaled[2][3] * d[2]) * across
        point = (height * n[0], height * n[1], height * n[2])
        direction = d if max(abs(a - b) for a, b in zip(d, n)) > 1e-9 else None
        _check_rebuilt(matrix, scaled, _projection_rows(point, n, direction, None, False), kind)
        return (numpy.array((*point, 1.0)), _vector_array(n),
                None if direction is None else _vector_array(direction), None, False)
    if size == 0.0:
        raise _not_of_kind(matrix, kind, 'its last row has no perspective part')
    scaled = _scaled_rows(given, size)
    n = (-scaled[3][0], -scaled[3][1], -scaled[3][2])
    eye_height = scaled[3][3]
    shift = 1.0 if pseudo else 0.0
    # block = depth I - e n^T (- n n^T): block n = depth n - e (- n), trace = 3 depth - e.n (- 1)
    depth = (scaled[0][0] + scaled[1][1] + scaled[2][2] + eye_height + shift) / 3.0
    e = tuple((depth - shift) * n[i] - _dot(scaled[i], n) for i in range(3))
    height = eye_height - depth
    point = (height * n[0], height * n[1], height * n[2])
    if abs(_dot(e, n) - height) <= _FIT * max(1.0, hypot(*e), abs(height)):
        raise _not_of_kind(matrix, kind, 'its eye point is on its plane')
    _check_rebuilt(matrix, scaled, _projection_rows(point, n, None, e, pseudo), kind)
    return numpy.array((*point, 1.0)), _vector_array(n), None, _vector_array(e), pseudo


def _canonical(v) -> tuple:
    """Return the vector or its opposite, whichever has its largest component positive."""
    largest = max(v, key=abs)
    return tuple(-c for c in v) if largest < 0.0 else tuple(v)


def _normalised(v) -> tuple:
    """Return a non-zero 3-vector divided by its norm."""
    norm = hypot(*v)
    return tuple(c / norm for c in v)


def clip_matrix(left, right, bottom, top, near, far, perspective=False) -> numpy.ndarray:
    """
    Return the 4x4 matrix from the frustum to normalised device coordinates in ``[-1, 1]``.

    The frustum's bounds are along x (``left``, ``right``), y (``bottom``, ``top``) and z
    (``near``, ``far``). Without ``perspective`` it is a box; with it a truncated pyramid with
    the eye at the origin, the near plane at z = ``near`` > 0, whose results are to be divided
    by their w coordinate.

    :raises RotationError: a bound that is not a finite number, ``left >= right``,
        ``bottom >= top``, ``near >= far``, or ``near`` not above 4 ulp for a perspective.
    """
    bounds = (left, right, bottom, top, near, far)
    form = 'frustum bounds: 6 finite numbers'
    if _FAST_CLASSES.issuperset(map(type, bounds)):
        left, right, bottom, top, near, far = map(float, bounds)
    else:
        left, right, bottom, top, near, far = reals([_plain(v) for v in bounds], 6, form)
    width, height, length = right - left, top - bottom, far - near
    # NaN fails the comparisons; an infinity makes a width infinite or NaN
    if not (width > 0.0 and height > 0.0 and length > 0.0
            and (width + height + length) * 0.0 == 0.0):
        reals([_plain(v) for v in bounds], 6, form)
        raise RotationError(
            'expected a frustum with left < right, bottom < top, near < far, got '
            + ', '.join(f'{name} {float(value)!r}' for name, value in zip(
                ('left', 'right', 'bottom', 'top', 'near', 'far'), bounds)), 'shape')
    if perspective:
        if near <= _EPS:
            raise RotationError(
                f'expected a perspective frustum with near > 0, got near {float(near)!r}',
                'shape')
    # a copy of zeros with its 7 entries set: faster than building from rows
    matrix = _ZEROS4.copy()
    if perspective:
        twice = 2.0 * near
        matrix[0, 0] = -twice / width
        matrix[0, 2] = (right + left) / width
        matrix[1, 1] = -twice / height
        matrix[1, 2] = (top + bottom) / height
        matrix[2, 2] = (far + near) / -length
        matrix[2, 3] = twice * far / length
        matrix[3, 2] = -1.0
    else:
        matrix[0, 0] = 2.0 / width
        matrix[0, 3] = (right + left) / -width
        matrix[1, 1] = 2.0 / height
        matrix[1, 3] = (top + bottom) / -height
        matrix[2, 2] = 2.0 / length
        matrix[2, 3] = (far + near) / -length
        matrix[3, 3] = 1.0
    return matrix


# -- composition of affine transforms -----------------------------------------------------------

#: The parts of an identity transform, as ``tf_transformations`` names them.
TRANSLATION_IDENTITY = [0.0, 0.0, 0.0]
ROTATION_IDENTITY = numpy.identity(3, dtype=numpy.float64)
ZOOM_IDENTITY = [1.0, 1.0, 1.0]
SHEAR_IDENTITY = TRANSLATION_IDENTITY


def _orthogonal_triangular(columns) -> tuple:
    """
    Return ``(Q columns, U)``, ``A = Q U`` with ``U`` upper triangular, ``U[i][i] >= 0``.

    Gram-Schmidt on the columns of ``A``, each orthogonalised twice so that ``Q`` is orthonormal
    to rounding. None where a column lies in the span of the ones before (``A`` singular, to
    1e-12 of its largest column).
    """
    largest = max(hypot(*c) for c in columns)
    q = []
    u = [[0.0] * 3 for _ in range(3)]
    for k, column in enumerate(columns):
        v = list(column)
        for _ in range(2):
            for i, b in enumerate(q):
                r = _dot(b, v)
                u[i][k] += r
                v = [v[0] - r * b[0], v[1] - r * b[1], v[2] - r * b[2]]
        norm = hypot(*v)
        if not norm > 1e-12 * largest:
            return None
        u[k][k] = norm
        q.append((v[0] / norm, v[1] / norm, v[2] / norm))
    return q, u


def _inverse_affine(rows) -> list:
    """Return the rows of the inverse of an affine 4x4 matrix with an invertible 3x3 block."""
    inverse = numpy.linalg.inv(numpy.array([rows[0], rows[1], rows[2], list(_LAST_ROW)]))
    return inverse.tolist()


def decompose_matrix(matrix) -> tuple:
    """
    Return ``(scale, shear, angles, translate, perspective)`` of a 4x4 transformation matrix.

    The inverse of :func:`compose_matrix`, with its conventions: the top three rows are
    ``T R Z S`` (translation, rotation, scale, shear), ``angles`` the static x, y, z Euler
    angles of ``R``; where ``det < 0`` the first scale factor is negative. ``perspective`` is
    None where the last row is (0, 0, 0, 1), as in ``tf_transformations``; otherwise the row
    ``p`` with ``last row = p (T R Z S)`` (``tf_transformations`` ignores the last row and
    returns None). The matrix is taken as given, not divided by ``M[3, 3]``.

    :raises RotationError: anything but a 4x4 matrix of finite numbers, or one whose 3x3 block
        is singular (``'determinant'``: no rotation, scale and shear).
    """
    rows = _rows4(matrix)
    columns = [(rows[0][k], rows[1][k], rows[2][k]) for k in range(3)]
    parts = _orthogonal_triangular(columns)
    if parts is None:
        raise RotationError(
            f'expected a transformation matrix with an invertible 3x3 block, got '
            f'{describe(matrix)}: it is singular', 'determinant')
    q, u = parts
    scale = [u[0][0], u[1][1], u[2][2]]
    shear = (u[0][1] / u[0][0], u[0][2] / u[0][0], u[1][2] / u[1][1])
    if _dot(q[0], _cross(q[1], q[2])) < 0.0:
        scale[0] = -scale[0]
        q[0] = (-q[0][0], -q[0][1], -q[0][2])
    angles = euler_from_matrix(tuple(zip(*q)))
    last = rows[3]
    perspective = None
    if last != [0.0, 0.0, 0.0, 1.0]:
        inverse = _inverse_affine(rows)
        perspective = numpy.array([sum(last[i] * inverse[i][k] for i in range(4))
                                   for k in range(4)])
    return (_vector_array(scale), _vector_array(shear), angles,
            _vector_array((rows[0][3], rows[1][3], rows[2][3])), perspective)


def compose_matrix(scale=None, shear=None, angles=None, translate=None,
                   perspective=None) -> numpy.ndarray:
    """
    Return the 4x4 matrix ``P T R Z S`` of a sequence of transformations.

    ``scale`` (3 factors, ``Z``), ``shear`` (the x-y, x-z and y-z factors of the upper unit
    triangle ``S``), ``angles`` (static x, y, z Euler angles, ``R``), ``translate`` (``T``);
    each None is the identity. ``perspective`` (4 numbers, ``P`` the identity with it as last
    row) is applied: ``tf_transformations`` ignores it; None or (0, 0, 0, 1) give its result.
    The inverse of :func:`decompose_matrix`.

    :raises RotationError: a part that is not 3 (``perspective``: 4) finite numbers.
    """
    z = ZOOM_IDENTITY if scale is None else _vector(scale, 'scale')
    s = SHEAR_IDENTITY if shear is None else _vector(shear, 'shear')
    upper = ((z[0], z[0] * s[0], z[0] * s[1]), (0.0, z[1], z[1] * s[2]), (0.0, 0.0, z[2]))
    if angles is None:
        block = upper
    else:
        r = euler.matrix_from_euler(_vector(angles, 'angles'), 'xyz')
        block = [[r[i][0] * upper[0][j] + r[i][1] * upper[1][j] + r[i][2] * upper[2][j]
                  for j in range(3)] for i in range(3)]
    t = TRANSLATION_IDENTITY if translate is None else _vector(translate, 'translate')
    rows = _rows(block, t)
    if perspective is not None:
        p = _values(perspective)
        p = _fast_floats(p, 4) or reals(p, 4, 'perspective: 4 finite numbers')
        rows[3] = [sum(p[i] * rows[i][k] for i in range(4)) for k in range(4)]
    return numpy.array(rows)


def orthogonalization_matrix(lengths, angles) -> numpy.ndarray:
    """
    Return the 4x4 orthogonalisation matrix of a crystallographic cell.

    ``lengths`` a, b, c and ``angles`` alpha, beta, gamma in degrees. The matrix takes
    fractional cell coordinates to Cartesian ones (its inverse the other way).

    :raises RotationError: not 3 finite numbers each, a length that is not positive, angles
        that make no cell (an angle of 0 or 180 degrees, or the three not those of a
        parallelepiped).
    """
    a, b, c = reals(_values(lengths), 3, 'cell lengths: 3 finite numbers')
    alpha, beta, gamma = (x * pi / 180.0 for x in reals(
        _values(angles), 3, 'cell angles: 3 finite numbers (degrees)'))
    if not (a > 0.0 and b > 0.0 and c > 0.0):
        raise RotationError(
            f'expected cell lengths above 0, got {describe(lengths)}', 'shape')
    sin_a, sin_b = sin(alpha), sin(beta)
    cos_a, cos_b, cos_g = cos(alpha), cos(beta), cos(gamma)
    # the cosine of the reciprocal angle gamma*
    co = (cos_a * cos_b - cos_g) / (sin_a * sin_b) if sin_a * sin_b != 0.0 else inf
    if not abs(co) < 1.0:
        raise RotationError(
            f'expected the angles of a cell, got {describe(angles)} degrees: they make no '
            f'parallelepiped', 'shape')
    return numpy.array(((a * sin_b * sqrt(1.0 - co * co), 0.0, 0.0, 0.0),
                        (-a * sin_b * co, b * sin_a, 0.0, 0.0),
                        (a * cos_b, b * cos_a, c, 0.0),
                        _LAST_ROW))


# -- point-set registration ---------------------------------------------------------------------

_POINTS_FORM = 'a (3, N) or (4, N) array of N >= 3 points of finite numbers (one per column)'


def _point_set(points) -> numpy.ndarray:
    """Return the (3, N) float64 coordinates of a (3, N) or (4, N) set of points."""
    if (points.__class__ is numpy.ndarray and points.dtype == numpy.float64
            and points.ndim == 2):
        array = points
        if not numpy.isfinite(array).all():
            raise RotationError(f'expected {_POINTS_FORM}, got {describe(points)}',
                                'non_finite')
    else:
        array = _finite_array(points, _POINTS_FORM)
    if array.ndim != 2 or array.shape[0] not in (3, 4) or array.shape[1] < 3:
        raise RotationError(
            f'expected {_POINTS_FORM}, got {describe(points)} of shape {array.shape}', 'shape')
    return array[:3]


def _horn_rotation(covariance) -> tuple:
    """
    Return the rotation that best turns one centred point set onto another (Horn 1987).

    ``covariance[a][b]`` is the sum of ``v0_a v1_b``; the unit quaternion (w, x, y, z) is the
    eigenvector of the largest eigenvalue of Horn's symmetric 4x4 matrix ``N``.
    """
    (xx, xy, xz), (yx, yy, yz), (zx, zy, zz) = covariance
    horn = numpy.array((
        (xx + yy + zz, yz - zy, zx - xz, xy - yx),
        (yz - zy, xx - yy - zz, xy + yx, zx + xz),
        (zx - xz, xy + yx, yy - xx - zz, yz + zy),
        (xy - yx, zx + xz, yz + zy, zz - xx - yy)))
    _, vectors = numpy.linalg.eigh(horn)
    return quat.matrix_from_quaternion(quat.check_quaternion(
        tuple(vectors[:, 3].tolist()), max_norm_error=inf)[0])


def _kabsch_rotation(covariance, size: float) -> tuple:
    """
    Return the rotation ``R`` maximising ``trace(R^T H)``, ``H = covariance^T`` (Kabsch).

    For a well-conditioned ``H`` with ``det H > 0`` it is the polar factor of ``H``, the
    core's nearest rotation; otherwise (points in a plane, a reflected set)
    ``U diag(1, 1, sign det(U V^T)) V^T`` of the SVD ``H = U S V^T``, the rotation rather
    than the reflection. ``size`` is ``||H||_F^2``.
    """
    h = tuple(zip(*covariance))
    if determinant(h) > 1e-6 * size * sqrt(size):
        return nearest_rotation(h)
    u, _, vt = numpy.linalg.svd(numpy.array(h))
    if numpy.linalg.det(u @ vt) < 0.0:
        u[:, 2] = -u[:, 2]
    return tuple(map(tuple, (u @ vt).tolist()))


def superimposition_matrix(v0, v1, scaling=False, usesvd=True) -> numpy.ndarray:
    """
    Return the 4x4 matrix that best maps the points ``v0`` onto the points ``v1``.

    ``v0`` and ``v1`` are (3, N) or (4, N) arrays of the same N >= 3 points, one per column
    (a fourth row, homogeneous 1, is ignored). The matrix is a rotation about the centroid and
    the translation between the centroids that minimise the sum of squared distances, with
    ``scaling`` times the uniform factor ``sqrt(sum |v1 - c1|^2 / sum |v0 - c0|^2)``. The
    rotation is Kabsch's from the SVD (``usesvd``) or Horn's from quaternions; both give
    the same matrix.

    :raises RotationError: point sets of another shape, or of different shapes, or with NaN
        or Inf (``'shape'``, ``'non_finite'``); points that do not fix a rotation, all on one
        line or at one point (``'shape'``).
    """
    p0 = _point_set(v0)
    p1 = _point_set(v1)
    if p0.shape != p1.shape:
        raise RotationError(
            f'expected two point sets of the same shape, got {p0.shape[1]} and {p1.shape[1]} '
            f'points', 'shape')
    c0 = p0.mean(axis=1)
    c1 = p1.mean(axis=1)
    d0 = p0 - c0[:, None]
    d1 = p1 - c1[:, None]
    covariance = (d0 @ d1.T).tolist()
    # rank >= 2 (the rotation is fixed) iff the adjugate is not 0: |adj H| ~ s1 s2 vs |H|^2
    size = sum(v * v for row in covariance for v in row)
    minors = sum(v * v for i in range(3) for j in range(3)
                 for v in _cross(covariance[i], covariance[j]))
    if not minors > 1e-20 * size * size:
        raise RotationError(
            f'expected point sets that fix a rotation, got {p0.shape[1]} points: they lie on '
            f'one line or at one point (in v0 or v1)', 'shape')
    rotation = (_kabsch_rotation(covariance, size) if usesvd
                else _horn_rotation(covariance))
    if scaling:
        factor = sqrt(float(numpy.vdot(d1, d1)) / float(numpy.vdot(d0, d0)))
        rotation = [[factor * v for v in row] for row in rotation]
    c0 = c0.tolist()
    c1 = c1.tolist()
    return numpy.array(_rows(rotation, [c1[i] - _dot(rotation[i], c0) for i in range(3)]))


# -- the virtual trackball ----------------------------------------------------------------------

def _window_point(point) -> tuple:
    """Return the first 2 numbers of a window point (x, y, ...) as floats."""
    form = 'a window point of 2 finite numbers (x, y)'
    try:
        values = tuple(_values(point))[:2]
    except TypeError:
        raise length_error(point, form, 2) from None
    return _fast_floats(values, 2) or reals(values, 2, form)


def _center_radius(center, radius) -> tuple:
    """Return a trackball's center (2 floats) and radius (a float above 0), checked."""
    values = _values(center)
    center = _fast_floats(values, 2) or reals(values, 2, 'a center of 2 finite numbers')
    radius = _fraction(radius, 'radius')
    if not radius > 0.0:
        raise RotationError(f'expected a radius above 0, got {radius!r}', 'shape')
    return center, radius


def _to_sphere(px: float, py: float, center, radius: float) -> tuple:
    """Return the sphere point of checked window coordinates (see arcball_map_to_sphere)."""
    x = (px - center[0]) / radius
    y = (center[1] - py) / radius
    n = x * x + y * y
    if n > 1.0:
        root = sqrt(n)
        return x / root, y / root, 0.0
    return x, y, sqrt(1.0 - n)


def arcball_map_to_sphere(point, center, radius) -> numpy.ndarray:
    """
    Return the point of the unit sphere under window coordinates ``point``.

    ``center`` and ``radius`` are the trackball's in window coordinates (y down); a point
    outside the ball maps to the sphere's rim.

    :raises RotationError: a point or center that is not 2 finite numbers, a radius that is
        not a finite number above 0.
    """
    values = point.tolist() if point.__class__ is numpy.ndarray else point
    try:
        px, py = values[0], values[1]
        cx, cy = center
    except (TypeError, ValueError, IndexError, KeyError):
        px = py = cx = cy = None
    if _FAST_CLASSES.issuperset((px.__class__, py.__class__, cx.__class__, cy.__class__,
                                 radius.__class__)):
        total = px + py + cx + cy + radius
        if total - total == 0.0 and radius > 0:
            return _vector_array(_to_sphere(px, py, (cx, cy), radius))
    return _vector_array(_to_sphere(*_window_point(point), *_center_radius(center, radius)))


def _constrain(v, a) -> tuple:
    """Return :func:`arcball_constrain_to_axis` of checked 3-vectors."""
    along = _dot(a, v)
    w = (v[0] - along * a[0], v[1] - along * a[1], v[2] - along * a[2])
    n = hypot(*w)
    if n > _EPS:
        if w[2] < 0.0:
            n = -n
        return w[0] / n, w[1] / n, w[2] / n
    if a[2] == 1.0:
        return 1.0, 0.0, 0.0
    return _unit((-a[1], a[0], 0.0), 'an axis off z')


def arcball_constrain_to_axis(point, axis) -> numpy.ndarray:
    """
    Return the unit sphere point nearest ``point`` on the great circle perpendicular to ``axis``.

    ``axis`` is a unit vector. Of the two candidates the one with ``z >= 0`` is taken; where
    ``point`` is along the axis, a fixed point of the circle.

    :raises RotationError: a point or axis that is not 3 finite numbers.
    """
    return _vector_array(_constrain(_vector(point, 'point'), _vector(axis, 'axis')))


def _nearest(v, axes):
    """Return :func:`arcball_nearest_axis` of a checked point; the axes are checked here."""
    nearest = None
    best = -1.0
    for axis in axes:
        closeness = _dot(_constrain(v, _vector(axis, 'axis')), v)
        if closeness > best:
            nearest, best = axis, closeness
    if nearest is None:
        raise RotationError('expected at least one axis to constrain to, got none', 'shape')
    return nearest


def arcball_nearest_axis(point, axes):
    """
    Return the one of ``axes`` whose great circle passes nearest the sphere point ``point``.

    :raises RotationError: a point or an axis that is not 3 finite numbers, no axes.
    """
    return _nearest(_vector(point, 'point'), axes)


class Arcball:
    """
    The virtual trackball: turn a rotation by dragging the mouse over a window (Shoemake).

    ``place`` the ball in window coordinates, then ``down`` where the drag starts and
    ``drag`` to each new cursor position; ``matrix`` is the 4x4 rotation so far, ``next``
    continues the last drag's motion. With ``setaxes`` and ``setconstrain(True)`` a drag turns
    about the given axis whose circle is nearest the point of ``down``.
    """

    def __init__(self, initial=None) -> None:
        """
        Start at ``initial``: a quaternion (x, y, z, w), a 3x3 or 4x4 rotation, or the identity.

        :raises RotationError: anything else, or a quaternion of zero norm.
        """
        self._axis = None
        self._axes = None
        self._radius = 1.0
        self._center = (0.0, 0.0)
        self._vdown = (0.0, 0.0, 1.0)
        self._constrain = False
        if initial is None:
            q = numpy.array(_IDENTITY_XYZW)
        elif numpy.shape(initial) in ((3, 3), (4, 4)):
            q = quaternion_from_matrix(initial)
        else:
            q = _xyzw_array(_rotation_quaternion(initial))
        self._qdown = self._qpre = self._qnow = q

    def place(self, center, radius) -> None:
        """Place the ball at window coordinates ``center`` with ``radius`` (window resized)."""
        self._center, self._radius = _center_radius(center, radius)

    def setaxes(self, *axes) -> None:
        """Set the axes to constrain drags to (none: unconstrained); each is normalised."""
        self._axes = [unit_vector(axis) for axis in axes] if axes else None

    def setconstrain(self, constrain) -> None:
        """Turn the constraint to the nearest axis on or off."""
        self._constrain = bool(constrain)

    def getconstrain(self) -> bool:
        """Return whether drags are constrained to the nearest axis."""
        return self._constrain

    def down(self, point) -> None:
        """Start a drag at window coordinates ``point``; pick the axis if constrained."""
        self._vdown = _to_sphere(*_window_point(point), self._center, self._radius)
        self._qdown = self._qpre = self._qnow
        if self._constrain and self._axes is not None:
            self._axis = _nearest(self._vdown, self._axes)
            self._vdown = _constrain(self._vdown, _vector(self._axis, 'axis'))
        else:
            self._axis = None

    def drag(self, point) -> None:
        """Move the drag to window coordinates ``point``: the rotation from down's point to it."""
        vnow = _to_sphere(*_window_point(point), self._center, self._radius)
        if self._axis is not None:
            vnow = _constrain(vnow, _vector(self._axis, 'axis'))
        self._qpre = self._qnow
        t = _cross(self._vdown, vnow)
        if _dot(t, t) < _EPS:
            self._qnow = self._qdown
        else:
            # the quaternion of twice the angle between the two points, about their normal
            x, y, z, w = self._qdown.tolist()
            self._qnow = _xyzw_array(quat.quaternion_multiply(
                (_dot(self._vdown, vnow), *t), (w, x, y, z)))

    def next(self, acceleration=0.0) -> None:  # noqa: A003 (tf_transformations' name)
        """Continue the rotation in the direction of the last drag."""
        q = quaternion_slerp(self._qpre, self._qnow, 2.0 + _fraction(acceleration,
                                                                     'acceleration'))
        self._qpre, self._qnow = self._qnow, q

    def matrix(self) -> numpy.ndarray:
        """Return the 4x4 rotation matrix of the ball."""
        return quaternion_matrix(self._qnow)
