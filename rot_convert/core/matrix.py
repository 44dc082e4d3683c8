"""
Rotation matrices: validation, projection to SO(3), skew matrices and small 3x3 algebra.

Conventions (lecture = "Lecture 2: Rigid Body Rotation"):

* A matrix is a tuple of 3 row tuples ``((r11, r12, r13), (r21, r22, r23), (r31, r32, r33))``;
  inputs may be any 3x3 nested sequence of real numbers (lists, tuples, numpy arrays).
* Its columns are the body axes in the world frame (eq. 2.1) and it acts actively on column
  vectors, ``v' = R v``; ``SO(3) = {R : R R^T = I, det R = +1}`` (§2.3).
* :func:`hat` is the cross-product matrix of the appendix, ``hat(a) b = a x b``, whose basis
  is ``e1, e2, e3`` of §2.3.1; :func:`vee` is its inverse on so(3).
* Orthonormality error: ``||R^T R - I||_F`` (Frobenius; the same as ``||R R^T - I||_F``).

:func:`check_matrix` rejects, with :class:`~rot_convert.core.errors.RotationError`, anything
that is not 3 rows of 3 real numbers (``'shape'``, the message says what it got), NaN or Inf
(``'non_finite'``), ``det R <= 0`` (``'determinant'``: a reflection or a singular matrix has
no nearest rotation worth trusting) and an orthonormality error above the maximum
(``'orthonormality'``). Between the tolerance and the maximum it projects the input to the
nearest rotation in the Frobenius norm, the orthogonal polar factor ``U V^T`` of the SVD
``R = U S V^T``. :func:`nearest_rotation` computes that factor in pure Python by the scaled
Newton iteration ``X <- (z X + X^-T / z) / 2`` (Higham 1986; ``z = |det X|^(-1/3)`` while far
from convergence), which converges quadratically for every non-singular ``X``.
"""

from math import sqrt

from rot_convert.core.errors import RotationError
from rot_convert.core.validation import describe
from rot_convert.core.validation import floats
from rot_convert.core.validation import is_real
from rot_convert.core.validation import NOT_SEQUENCES
from rot_convert.core.validation import type_name

_MATRIX_FORM = 'a 3x3 rotation matrix (3 rows of 3 finite numbers)'
_MAX_NEWTON = 100
_NEWTON_STOP2 = 1e-20      # squared Frobenius step; the next iterate is then exact to rounding
_NEWTON_UNSCALED2 = 1e-6   # squared step below which the determinant scaling is dropped


def hat(v) -> tuple:
    """Return the skew-symmetric cross-product matrix of ``v``: it maps ``b`` to ``v x b``."""
    x, y, z = v
    return (
        (0.0, -z, y),
        (z, 0.0, -x),
        (-y, x, 0.0),
    )


def vee(S) -> tuple:
    """
    Return the vector ``v`` of the skew-symmetric part of ``S``, the inverse of :func:`hat`.

    Uses ``(S - S^T) / 2``, so ``vee(hat(v)) == v`` exactly and a symmetric error is ignored.
    """
    (_, s12, s13), (s21, _, s23), (s31, s32, _) = S
    return (0.5 * (s32 - s23), 0.5 * (s13 - s31), 0.5 * (s21 - s12))


def determinant(R) -> float:
    """Return ``det R`` by cofactor expansion along the first row."""
    (a, b, c), (d, e, f), (g, h, i) = R
    return a * (e * i - f * h) + b * (f * g - d * i) + c * (d * h - e * g)


def orthonormality_error(R) -> float:
    """Return ``||R^T R - I||_F``, zero exactly for an orthogonal matrix."""
    (a, b, c), (d, e, f), (g, h, i) = R
    m11 = a * a + d * d + g * g - 1.0
    m22 = b * b + e * e + h * h - 1.0
    m33 = c * c + f * f + i * i - 1.0
    m12 = a * b + d * e + g * h
    m13 = a * c + d * f + g * i
    m23 = b * c + e * f + h * i
    return sqrt(m11 * m11 + m22 * m22 + m33 * m33 + 2.0 * (m12 * m12 + m13 * m13 + m23 * m23))


def matrix_multiply(A, B) -> tuple:
    """Return the 3x3 product ``A B``."""
    (a11, a12, a13), (a21, a22, a23), (a31, a32, a33) = A
    (b11, b12, b13), (b21, b22, b23), (b31, b32, b33) = B
    return (
        (a11 * b11 + a12 * b21 + a13 * b31,
         a11 * b12 + a12 * b22 + a13 * b32,
         a11 * b13 + a12 * b23 + a13 * b33),
        (a21 * b11 + a22 * b21 + a23 * b31,
         a21 * b12 + a22 * b22 + a23 * b32,
         a21 * b13 + a22 * b23 + a23 * b33),
        (a31 * b11 + a32 * b21 + a33 * b31,
         a31 * b12 + a32 * b22 + a33 * b32,
         a31 * b13 + a32 * b23 + a33 * b33),
    )


def matrix_transpose(A) -> tuple:
    """Return ``A^T`` (the inverse of a rotation)."""
    (a, b, c), (d, e, f), (g, h, i) = A
    return ((a, d, g), (b, e, h), (c, f, i))


def nearest_rotation(R) -> tuple:
    """
    Return the rotation nearest to ``R`` in the Frobenius norm (polar decomposition).

    This is ``U V^T`` of the SVD ``R = U S V^T``, computed by the scaled Newton iteration
    ``X <- (z X + X^-T / z) / 2``; ``X^-T`` is the cofactor matrix over ``det X``. The
    result is orthonormal to rounding (about 1e-16).

    :param R: a 3x3 nested sequence of finite numbers.
    :raises RotationError: ``'determinant'`` if ``det R <= 0``: the polar factor is then a
        reflection, not a rotation (or does not exist).
    """
    (a, b, c), (d, e, f), (g, h, i) = R
    a, b, c, d, e, f, g, h, i = (
        float(a), float(b), float(c), float(d), float(e), float(f), float(g), float(h),
        float(i))
    scaled = True
    for _ in range(_MAX_NEWTON):
        c11 = e * i - f * h
        c12 = f * g - d * i
        c13 = d * h - e * g
        c21 = c * h - b * i
        c22 = a * i - c * g
        c23 = b * g - a * h
        c31 = b * f - c * e
        c32 = c * d - a * f
        c33 = a * e - b * d
        det = a * c11 + b * c12 + c * c13
        if not det > 0.0:
            raise RotationError(
                f'expected a matrix with det > 0 to project to a rotation, got '
                f'{describe(R)} with det {det:.3g}', 'determinant')
        if scaled:
            z = det ** (-1.0 / 3.0)
            p = 0.5 * z
            s = 0.5 / (det * z)
        else:
            p = 0.5
            s = 0.5 / det
        na = p * a + s * c11
        nb = p * b + s * c12
        nc = p * c + s * c13
        nd = p * d + s * c21
        ne = p * e + s * c22
        nf = p * f + s * c23
        ng = p * g + s * c31
        nh = p * h + s * c32
        ni = p * i + s * c33
        step2 = ((na - a) ** 2 + (nb - b) ** 2 + (nc - c) ** 2 + (nd - d) ** 2
                 + (ne - e) ** 2 + (nf - f) ** 2 + (ng - g) ** 2 + (nh - h) ** 2
                 + (ni - i) ** 2)
        a, b, c, d, e, f, g, h, i = na, nb, nc, nd, ne, nf, ng, nh, ni
        if step2 <= _NEWTON_STOP2:
            break
        if step2 <= _NEWTON_UNSCALED2:
            scaled = False
    return ((a, b, c), (d, e, f), (g, h, i))


def _matrix_floats(R) -> tuple:
    """Convert any 3x3 nested sequence of reals to 9 floats, or raise a 'shape' error."""
    if R is None:
        raise RotationError(f'expected {_MATRIX_FORM}, got None', 'shape')
    if isinstance(R, NOT_SEQUENCES):
        raise RotationError(f'expected {_MATRIX_FORM}, got {type_name(R)} {describe(R)}', 'shape')
    try:
        rows = tuple(R)
    except TypeError:
        raise RotationError(
            f'expected {_MATRIX_FORM}, got {type_name(R)} {describe(R)}', 'shape') from None
    if len(rows) != 3:
        if len(rows) == 9 and all(map(is_real, rows)):
            got = f'a flat sequence of 9 numbers {describe(R)} (nest it as 3 rows of 3)'
        else:
            got = f'{len(rows)} rows {describe(R)}'
        raise RotationError(f'expected {_MATRIX_FORM}, got {got}', 'shape')
    values = []
    for k, row in enumerate(rows):
        if row is None or isinstance(row, NOT_SEQUENCES):
            items = None
        else:
            try:
                items = tuple(row)
            except TypeError:
                items = None
        if items is None:
            raise RotationError(
                f'expected {_MATRIX_FORM}, got {describe(R)}: row {k} is '
                f'{type_name(row)} {describe(row)}, not a sequence of 3 numbers', 'shape')
        if len(items) != 3:
            raise RotationError(
                f'expected {_MATRIX_FORM}, got {describe(R)}: row {k} has '
                f'{len(items)} values', 'shape')
        values.extend(items)
    return floats(values, _MATRIX_FORM, R)


def check_matrix(R, orthonormality_tolerance: float = 1e-6,
                 max_orthonormality_error: float = 0.1) -> tuple:
    """
    Validate a rotation matrix and return it, projected to SO(3) if needed.

    :param R: any 3x3 nested sequence of real numbers.
    :param orthonormality_tolerance: ``||R^T R - I||_F`` up to which ``R`` is returned as is
        (as a tuple of float tuples); above it ``R`` is replaced by :func:`nearest_rotation`.
    :param max_orthonormality_error: the largest accepted ``||R^T R - I||_F``.
    :returns: ``(rotation matrix, ||R^T R - I||_F, det R)``, the last two of the INPUT.
    :raises RotationError: ``'shape'``, ``'non_finite'``, ``'determinant'`` (``det R <= 0``)
        or ``'orthonormality'``.
    """
    try:
        (a, b, c), (d, e, f), (g, h, i) = R
    except (TypeError, ValueError):
        return _check_matrix_slow(R, orthonormality_tolerance, max_orthonormality_error)
    if (a.__class__ is b.__class__ is c.__class__ is d.__class__ is e.__class__
            is f.__class__ is g.__class__ is h.__class__ is i.__class__ is float):
        err = orthonormality_error(R)
        # err <= tolerance also proves every entry finite (NaN or Inf would reach err).
        if err <= orthonormality_tolerance:
            det = a * (e * i - f * h) + b * (f * g - d * i) + c * (d * h - e * g)
            if det > 0.0:
                return ((a, b, c), (d, e, f), (g, h, i)), err, det
    return _check_matrix_slow(R, orthonormality_tolerance, max_orthonormality_error)


def _check_matrix_slow(R, orthonormality_tolerance: float,
                       max_orthonormality_error: float) -> tuple:
    """Check other element types, a bad shape, non-finite, a bad or a noisy matrix."""
    a, b, c, d, e, f, g, h, i = _matrix_floats(R)
    M = ((a, b, c), (d, e, f), (g, h, i))
    det = determinant(M)
    err = orthonormality_error(M)
    if not det > 0.0:
        raise RotationError(
            f'expected {_MATRIX_FORM} with det = +1, got {describe(R)} with det {det:.3g} '
            '(a reflection or a singular matrix, not a rotation)', 'determinant')
    if not err <= max_orthonormality_error:
        raise RotationError(
            f'expected {_MATRIX_FORM} with ||R^T R - I||_F <= {max_orthonormality_error:g}, '
            f'got {describe(R)} with error {err:.3g}', 'orthonormality')
    if err > orthonormality_tolerance:
        M = nearest_rotation(M)
    return M, err, det


def row_major_count_error(count: int) -> RotationError:
    """Return the ``shape`` error of ``count`` values given for a 3x3 matrix."""
    return RotationError(
        f'expected a 3x3 matrix as 9 row-major values, got {max(count, 0)} values', 'shape')


def matrix_from_row_major(values, offset: int = 0) -> tuple:
    """
    Return the 9 values after ``offset`` of a flat row-major array as three rows.

    This is how a matrix arrives in a ROS Float64MultiArray (``layout.data_offset``, then
    the data); the rows are not checked here (:func:`check_matrix` does that).

    :raises RotationError: ``'shape'`` for anything but exactly 9 values after ``offset``.
    """
    count = len(values) - offset
    if count != 9:
        raise row_major_count_error(count)
    d = values[offset:offset + 9]
    return ((d[0], d[1], d[2]), (d[3], d[4], d[5]), (d[6], d[7], d[8]))


__all__ = [
    'check_matrix', 'determinant', 'hat', 'matrix_from_row_major', 'matrix_multiply',
    'matrix_transpose', 'nearest_rotation', 'orthonormality_error', 'row_major_count_error',
    'vee',
]
