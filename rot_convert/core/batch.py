"""
The numpy backend of the conversions: N rotations at once, with the semantics of the scalar path.

Public API: the four converters :func:`convert_quaternions`, :func:`convert_eulers`,
:func:`convert_rotation_vectors` and :func:`convert_matrices`, the batch counterparts of
:mod:`rot_convert.core.convert`'s and keyed alike in :data:`CONVERTERS` (their ``frames``
too: a :class:`~rot_convert.core.frames.FrameCorrection` applied to every row); their result
:class:`BatchConversion`; :func:`apply_sign_policy`; and :func:`output_quaternions_from_input`,
the frame correction of :mod:`rot_convert.core.frames` on N quaternions. Everything else
here (the maps between representations, checks and projections on arrays) is private: each
has the conventions and results of its scalar counterpart in :mod:`rot_convert.core.quaternion`,
:mod:`~rot_convert.core.matrix`, :mod:`~rot_convert.core.axis_angle` and
:mod:`~rot_convert.core.euler`. Arrays are

* quaternions ``(N, 4)`` in w, x, y, z order (Hamilton, scalar first);
* rotation matrices ``(N, 3, 3)``;
* rotation vectors and Euler angles ``(N, 3)`` in radians.

No function loops in Python over the N rows; the only per-row Python work is formatting the
message of a rejected row (see below), so its cost grows with the number of rejected rows only.

Errors. The ``convert_*`` functions take ``on_error``:

* ``'raise'`` (default): the first bad row raises
  :class:`~rot_convert.core.errors.RotationError` whose message starts with ``row <i>:`` and
  goes on with the scalar path's message for that row (expected form, values got), and whose
  ``reason`` is the scalar path's reason code;
* ``'mask'``: nothing is raised for bad rows; the result carries a boolean ``valid`` mask and
  per-row reason codes. Every output array of an invalid row is NaN (its ``level`` is
  ``Level.ERROR`` and its ``at_gimbal_lock`` False).

A wrong array shape, an unknown sequence or an unknown sign policy concern the whole call and
always raise.

Sign. ``sign`` and ``previous`` of the converters mean what they mean for one rotation,
element by element: with ``'continuous'``, ``previous`` is the (N, 4) ``quaternion`` array of
the previous call's result (the same N bodies, one call later), and row i is put in the
hemisphere of ``previous[i]`` exactly as the scalar
:func:`~rot_convert.core.quaternion.apply_sign_policy` puts one quaternion in the hemisphere
of one previous quaternion. Rows of one call are never chained to each other. A ``previous``
of another shape (or None) keeps every row.

Agreement with the scalar path. The formulas and their order of operations are the scalar
modules'; the results agree to about 1e-15 (test/test_batch.py holds them to it), and are
often bit-identical. The differences: a norm here is the sqrt of the sum of squares (hypot
only where that under- or overflows) where the scalar path sometimes calls math.hypot (1 ulp
apart), and a matrix beyond the orthonormality tolerance is projected by SVD here and by
Newton iteration there (both the polar factor, to ~1e-15). The gimbal-lock decisions are the
same except, in principle, for a margin within an ulp of GIMBAL_LOCK_EPS.
:meth:`BatchConversion.report` builds row i's report with the same
:func:`~rot_convert.core.report.make_report` call as the scalar conversion.
"""

from dataclasses import dataclass
import functools
from typing import Optional

import numpy as np

from rot_convert.core import axis_angle as _axis_angle
from rot_convert.core import euler as _euler
from rot_convert.core import frames as _frames
from rot_convert.core import matrix as _matrix
from rot_convert.core import quaternion as _quaternion
from rot_convert.core.axis_angle import SCALE_UP
from rot_convert.core.axis_angle import SMALL_SQUARE
from rot_convert.core.axis_angle import TINY_NORM
from rot_convert.core.axis_angle import TINY_SQUARE
from rot_convert.core.errors import REASONS
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import HALF_PI
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import PI
from rot_convert.core.euler import sequence_plan
from rot_convert.core.euler import TAU
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.quaternion import ZERO_NORM
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import GIMBAL_LOCK_EPS
from rot_convert.core.report import Level
from rot_convert.core.report import make_report
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds
from rot_convert.core.report import warn_rules
from rot_convert.core.validation import describe
from rot_convert.core.validation import is_real
from rot_convert.core.validation import is_real_type
from rot_convert.core.validation import type_name

ON_ERROR = ('raise', 'mask')

_ZERO_NORM2 = ZERO_NORM * ZERO_NORM
#: Reason codes by index; index 0 means valid.
_REASON_CODES = np.array((None,) + REASONS, dtype=object)
_CODE = {reason: index + 1 for index, reason in enumerate(REASONS)}


# --------------------------------------------------------------------------- helpers

def _quiet(function):
    """Run a function with numpy's floating-point warnings off (those rows are handled)."""
    @functools.wraps(function)
    def wrapper(*args, **kwargs):
        with np.errstate(invalid='ignore', divide='ignore', over='ignore'):
            return function(*args, **kwargs)
    return wrapper


def _as_rows(values, tail: tuple, what: str) -> np.ndarray:
    """
    Return ``values`` as a float64 array of shape (N,) + tail, or raise 'shape'.

    The elements accepted are the scalar path's (:mod:`rot_convert.core.validation`): a
    numpy array of integer or floating dtype, or (nested sequences, object arrays) elements
    that are real numbers and not bools. A bool, a string (numeric or not), None, a complex
    number or a sequence where a number belongs makes the whole call a 'shape' error, as a
    wrong shape does.
    """
    form = f'an array of shape (N, {", ".join(map(str, tail))}) of {what}'
    array = _as_reals(values, form)
    if array.ndim != 1 + len(tail) or array.shape[1:] != tail:
        raise RotationError(f'expected {form}, got shape {array.shape}', 'shape')
    return array


def _as_reals(values, form: str) -> np.ndarray:
    """Return ``values`` as a float64 array of any shape, or raise 'shape' (see _as_rows)."""
    if isinstance(values, np.ndarray) and values.dtype.kind in 'fiu':
        return np.asarray(values, dtype=np.float64)
    if isinstance(values, np.ndarray) and values.dtype.kind != 'O':
        raise RotationError(
            f'expected {form}, got values that are not numbers: an array of dtype '
            f'{values.dtype}', 'shape')
    return _real_array(values, form)


def _real_array(values, form: str) -> np.ndarray:
    """Convert nested sequences (or an object array) of real numbers to float64, or raise."""
    try:
        objects = np.array(values, dtype=object)
    except (TypeError, ValueError) as error:
        raise RotationError(
            f'expected {form}, got values that are not numbers ({error})', 'shape') from None
    flat = objects.reshape(-1)
    # One Python call per element (type), then one check per distinct type; elements of
    # another type (a 0-d array is accepted by its dtype) are checked one by one.
    odd = {kind for kind in set(map(type, flat)) if not is_real_type(kind)}
    bad = [item for item in flat if type(item) in odd and not is_real(item)] if odd else ()
    if bad:
        item = bad[0]
        raise RotationError(
            f'expected {form}, got values that are not numbers: element {describe(item)} '
            f'is {type_name(item)}, not a real number', 'shape')
    try:
        return flat.astype(np.float64).reshape(objects.shape)
    except (TypeError, ValueError, OverflowError) as error:
        raise RotationError(
            f'expected {form}, got values that are not numbers ({error})', 'shape') from None


def _check_option(value: str, options: tuple, name: str) -> None:
    """Raise RotationError('option') unless ``value`` is one of ``options``."""
    if value not in options:
        raise RotationError(
            f'expected {name} to be one of {", ".join(map(repr, options))}, got {value!r}',
            'option')


def _norm(a: np.ndarray, b: np.ndarray, c: Optional[np.ndarray] = None) -> np.ndarray:
    """
    Return the Euclidean norm of two or three component arrays, without under/overflow.

    A plain sqrt of the sum of squares (fast) is recomputed with hypot only on the rows where
    the squares under- or overflowed.
    """
    square = a * a
    square += b * b
    if c is not None:
        square += c * c
    norm = np.sqrt(square)
    if square.size and square.min() >= TINY_SQUARE and square.max() < np.inf:
        return norm
    bad = ~(square >= TINY_SQUARE) | (square == np.inf)
    if bad.any():
        if c is None:
            norm[bad] = np.hypot(a[bad], b[bad])
        else:
            norm[bad] = np.hypot(np.hypot(a[bad], b[bad]), c[bad])
    return norm


def _components(quaternions: np.ndarray) -> tuple:
    """Return the w, x, y, z columns of an (N, 4) array."""
    return quaternions[:, 0], quaternions[:, 1], quaternions[:, 2], quaternions[:, 3]


def _stack(columns, shape: tuple) -> np.ndarray:
    """Stack component arrays into a new array of ``shape`` (N, ...) in C order."""
    out = np.empty(shape)
    flat = out.reshape(shape[0], len(columns))   # not -1: that fails for N = 0
    for index, column in enumerate(columns):
        flat[:, index] = column
    return out


def _first_bad(codes: np.ndarray) -> int:
    """Return the index of the first non-zero code."""
    return int(np.argmax(codes != 0))


def _raise_row(index: int, message: str, reason: str) -> None:
    """Raise the RotationError of one bad row."""
    raise RotationError(f'row {index}: {message}', reason)


def _scalar_error(check, row, *args) -> RotationError:
    """Return the RotationError that the scalar check raises for one row."""
    try:
        check(row.tolist(), *args)
    except RotationError as error:
        return error
    raise AssertionError(f'the scalar check accepted a row that the batch check rejected: {row}')


# --------------------------------------------------------------------------- quaternions

@_quiet
def _check_quaternions(
    quaternions,
    norm_tolerance: float = 1e-6,
    max_norm_error: float = 0.1,
    on_error: str = 'raise',
) -> tuple:
    """
    Validate and normalise an (N, 4) array of quaternions (w, x, y, z).

    Each row is checked as :func:`rot_convert.core.quaternion.check_quaternion` checks one:
    finite, non-zero, | ||q|| - 1 | <= ``max_norm_error``; ``norm_tolerance`` is accepted for
    symmetry with the scalar function (rows are always divided by their norm).

    :returns: with ``on_error='raise'`` ``(unit, norm_error)``; with ``on_error='mask'``
        ``(unit, norm_error, valid, reasons)``, where ``valid`` is a bool (N,) array and
        ``reasons`` an object (N,) array of None or a reason code. Invalid rows are NaN in
        ``unit`` and ``norm_error``.
    :raises RotationError: for the first bad row with ``on_error='raise'``.
    """
    _check_option(on_error, ON_ERROR, 'on_error')
    q = _as_rows(quaternions, (4,), 'quaternions (w, x, y, z)')
    unit, norm_error, codes = _validate_quaternions(q, max_norm_error)
    if on_error == 'raise':
        if codes.any():
            index = _first_bad(codes)
            error = _scalar_error(
                _quaternion.check_quaternion, q[index], norm_tolerance, max_norm_error)
            _raise_row(index, str(error), error.reason)
        return unit, norm_error
    return unit, norm_error, codes == 0, _REASON_CODES[codes]


def _validate_quaternions(q: np.ndarray, max_norm_error: float) -> tuple:
    """Return (unit, norm_error, codes) for an (N, 4) float array; bad rows NaN, code > 0."""
    w, x, y, z = _components(q)
    square = w * w
    square += x * x
    square += y * y
    square += z * z
    norm = np.sqrt(square)
    # As the scalar check: sqrt of the sum of squares unless it under- or overflowed.
    slow = ~(square >= _ZERO_NORM2) | (square == np.inf)
    if slow.any():
        norm[slow] = np.hypot(np.hypot(np.hypot(w[slow], x[slow]), y[slow]), z[slow])
    norm_error = np.abs(norm - 1.0)
    ok = norm_error <= max_norm_error
    if slow.any():
        ok &= norm >= ZERO_NORM
    codes = np.zeros(q.shape[0], dtype=np.int8)
    if not ok.all():
        not_ok = ~ok
        codes[not_ok] = _CODE['norm_error']
        codes[not_ok & ~(norm >= ZERO_NORM)] = _CODE['zero_norm']
        codes[~np.isfinite(q).all(axis=1)] = _CODE['non_finite']
        norm[not_ok] = np.nan
        norm_error[not_ok] = np.nan
    unit = q / norm[:, None]
    return unit, norm_error, codes


@_quiet
def _matrix_from_quaternion(quaternions) -> np.ndarray:
    """Return the (N, 3, 3) rotation matrices of unit quaternions (N, 4) (lecture eq. 2.19)."""
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = _components(q)
    xx, yy, zz = x * x, y * y, z * z
    xy, xz, yz = x * y, x * z, y * z
    wx, wy, wz = w * x, w * y, w * z
    return _stack((
        1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy),
        2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx),
        2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy),
    ), (q.shape[0], 3, 3))


def _entries(matrices: np.ndarray) -> list:
    """
    Return the 9 entries of (N, 3, 3) matrices, row major, as 9 new contiguous (N,) arrays.

    Separate arrays rather than one (9, N) block: arrays of a few MB reuse the allocator's
    memory from call to call, where a block above its mmap threshold is mapped (and page
    faulted) afresh each time.
    """
    flat = matrices.reshape(matrices.shape[0], 9)
    return [flat[:, index].copy() for index in range(9)]


@_quiet
def _quaternion_from_matrix(matrices) -> np.ndarray:
    """
    Return unit quaternions (N, 4), with w >= 0, of rotation matrices (N, 3, 3).

    Shepperd / Markley as in :func:`rot_convert.core.quaternion.quaternion_from_matrix`: the
    largest of 4 q0^2 .. 4 q3^2 (lecture eq. 2.23), found by comparing the trace with
    r11, r22, r33 (ties prefer w, then x, then y), picks the formula; the result is
    normalised with the sign that makes w >= 0.
    """
    r = np.asarray(matrices, dtype=np.float64)
    return _quaternion_from_entries(_entries(r))


def _quaternion_from_entries(e: list) -> np.ndarray:
    """Return _quaternion_from_matrix of the entries of matrices (overwrites some entries)."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = e
    tr = r11 + r22
    tr += r33
    case_w = (tr >= r11) & (tr >= r22) & (tr >= r33)
    case_x = (r11 >= r22) & (r11 >= r33)
    case_y = r22 >= r33
    # 1 + r11 - r22 - r33 etc., in the scalar path's order of operations.
    big_x = 1.0 + r11
    big_x -= r22
    big_x -= r33
    big_y = 1.0 - r11
    big_y += r22
    big_y -= r33
    big_z = np.subtract(1.0, r11, out=r11)
    big_z -= r22
    big_z += r33
    tr += 1.0
    # The candidates: differences and sums of opposite off-diagonal entries. The entries
    # are private copies (see _entries) when called from this module: reuse them in place.
    d1 = r32 - r23
    s3 = np.add(r23, r32, out=r23)
    d2 = r13 - r31
    s2 = np.add(r13, r31, out=r13)
    d3 = r21 - r12
    s1 = np.add(r12, r21, out=r12)

    def pick(for_w, for_x, for_y, for_z):
        out = np.where(case_y, for_y, for_z)
        np.copyto(out, for_x, where=case_x)
        np.copyto(out, for_w, where=case_w)
        return out

    w = pick(tr, d1, d2, d3)
    x = pick(d1, big_x, s1, s2)
    y = pick(d2, s1, big_y, s3)
    z = pick(d3, s2, s3, big_z)
    norm = w * w
    norm += x * x
    norm += y * y
    norm += z * z
    np.sqrt(norm, out=norm)
    np.negative(norm, out=norm, where=w < 0.0)
    out = np.empty((w.shape[0], 4))
    np.divide(w, norm, out=out[:, 0])
    np.divide(x, norm, out=out[:, 1])
    np.divide(y, norm, out=out[:, 2])
    np.divide(z, norm, out=out[:, 3])
    return out


@_quiet
def apply_sign_policy(quaternions, policy: str, previous=None) -> np.ndarray:
    """
    Return quaternions (N, 4) with their sign chosen by ``policy``, row by row.

    Each row gets the sign that :func:`rot_convert.core.quaternion.apply_sign_policy` gives it:

    * ``'keep'``: as given;
    * ``'positive_w'``: w >= 0; where w == 0 the first non-zero of x, y, z is positive;
    * ``'continuous'``: row i in the hemisphere of row i of ``previous``, the (N, 4) output
      (w, x, y, z) of the previous call: flipped iff dot(row i, previous[i]) < 0, so a dot
      of exactly 0 or NaN keeps the row. With ``previous`` None or of another shape than
      the quaternions (the previous call had another N), every row is kept. Rows are
      never compared with each other.

    :raises RotationError: with reason 'option' for an unknown policy; 'shape' for a
        ``previous`` that is not an array of numbers.
    """
    _check_option(policy, SIGN_POLICIES, 'the sign policy')
    q = np.asarray(quaternions, dtype=np.float64)
    if policy == 'keep':
        return q
    if policy == 'positive_w':
        w, x, y, z = _components(q)
        flip = (w < 0.0) | ((w == 0.0) & (
            (x < 0.0) | ((x == 0.0) & ((y < 0.0) | ((y == 0.0) & (z < 0.0))))))
        zero_w = w == 0.0
        if not (flip.any() or zero_w.any()):
            return q
        out = q.copy()
        out[flip] *= -1.0
        out[zero_w, 0] = 0.0
        return out
    if previous is None:
        return q
    p = _as_reals(previous, 'a previous array of quaternions (N, 4) (w, x, y, z)')
    if p.shape != q.shape:
        return q
    # dot(row i, previous[i]) summed in the scalar path's order.
    w, x, y, z = _components(q)
    pw, px, py, pz = _components(p)
    dot = w * pw
    dot += x * px
    dot += y * py
    dot += z * pz
    flip = dot < 0.0
    if not flip.any():
        return q
    out = q.copy()
    out[flip] *= -1.0
    return out


# --------------------------------------------------------------------------- axis-angle

def _vector_norm(x: np.ndarray, y: np.ndarray, z: np.ndarray, square: np.ndarray) -> tuple:
    """
    Return (norm, slow) of 3-vectors from their squared norms, as the scalar path does.

    sqrt of the sum of squares where it lies in (1e-290, inf), hypot elsewhere (the rows in
    ``slow``), so that no digit is lost to under- or overflow.
    """
    norm = np.sqrt(square)
    slow = ~(square > TINY_SQUARE) | (square == np.inf)
    if slow.any():
        norm[slow] = np.hypot(np.hypot(x[slow], y[slow]), z[slow])
    return norm, slow


def _square3(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Return x^2 + y^2 + z^2 summed left to right."""
    square = x * x
    square += y * y
    square += z * z
    return square


@_quiet
def _axis_angle_from_quaternion(quaternions) -> tuple:
    """
    Return (axis (N, 3), angle (N,)) of quaternions (N, 4), angle in [0, pi].

    As :func:`rot_convert.core.axis_angle.axis_angle_from_quaternion`: after flipping rows to
    w >= 0, angle = 2 atan2(||v||, w) and axis = v / ||v||; at ||v|| = 0 the axis is
    (1, 0, 0) and the angle 0.
    """
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = _components(q)
    n, _ = _vector_norm(x, y, z, _square3(x, y, z))
    angle = np.arctan2(n, np.abs(w))
    angle *= 2.0
    signed = np.negative(n, where=w < 0.0, out=n.copy())
    axis = np.empty((q.shape[0], 3))
    np.divide(x, signed, out=axis[:, 0])
    np.divide(y, signed, out=axis[:, 1])
    np.divide(z, signed, out=axis[:, 2])
    tiny = (n < TINY_NORM) & (n > 0.0)
    if tiny.any():
        # As the scalar path: a subnormal norm has lost digits, so normalise the vector part
        # scaled up exactly by a power of two.
        v = q[tiny, 1:] * SCALE_UP
        m = np.hypot(np.hypot(v[:, 0], v[:, 1]), v[:, 2])
        m[w[tiny] < 0.0] *= -1.0
        axis[tiny] = v / m[:, None]
    zero = n == 0.0
    if zero.any():
        axis[zero] = (1.0, 0.0, 0.0)
        angle[zero] = 0.0
    return axis, angle


@_quiet
def _rotation_vector_from_quaternion(quaternions) -> np.ndarray:
    """
    Return the rotation vectors theta * axis (N, 3) of quaternions (N, 4).

    As :func:`rot_convert.core.axis_angle.rotation_vector_from_quaternion`: the atan2 form,
    and below ||v|| = 1e-3 |w| the series of atan (full relative precision for tiny angles).
    """
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = _components(q)
    aw = np.abs(w)
    n2 = _square3(x, y, z)
    w2 = aw * aw
    n, _ = _vector_norm(x, y, z, n2)
    f = np.arctan2(n, aw)
    f *= 2.0
    np.divide(f, n, out=f, where=n != 0.0)
    small = n2 < SMALL_SQUARE * w2
    if small.any():
        s = n2[small] / w2[small]
        f[small] = (2.0 / aw[small]) * (
            1.0 - s * (1.0 / 3.0 - s * (1.0 / 5.0 - s * (1.0 / 7.0))))
    np.negative(f, out=f, where=w < 0.0)
    out = np.empty((q.shape[0], 3))
    np.multiply(x, f, out=out[:, 0])
    np.multiply(y, f, out=out[:, 1])
    np.multiply(z, f, out=out[:, 2])
    return out


def _rotation_vector_norm(x, y, z, t2) -> tuple:
    """Return (t, overflow): ||r|| (hypot where t2 overflowed) and the rows where t is inf."""
    t = np.sqrt(t2)
    big = t2 == np.inf
    if not big.any():
        return t, None
    t[big] = np.hypot(np.hypot(x[big], y[big]), z[big])
    overflow = t == np.inf
    return t, (overflow if overflow.any() else None)


def _raise_overflow(rv: np.ndarray, overflow) -> None:
    """Raise the scalar path's 'non_finite' error for the first row whose norm overflows."""
    if overflow is not None:
        index = int(np.argmax(overflow))
        error = _scalar_error(_axis_angle.quaternion_from_rotation_vector, rv[index])
        _raise_row(index, str(error), error.reason)


def _rotation_vector_quaternions(rv: np.ndarray) -> tuple:
    """Return (quaternions, overflow rows or None) of rotation vectors (N, 3)."""
    x, y, z = rv[:, 0], rv[:, 1], rv[:, 2]
    t2 = _square3(x, y, z)
    t, overflow = _rotation_vector_norm(x, y, z, t2)
    h = 0.5 * t
    out = np.empty((rv.shape[0], 4))
    np.cos(h, out=out[:, 0])
    s = np.sin(h, out=h)
    np.divide(x, t, out=out[:, 1])
    np.divide(y, t, out=out[:, 2])
    np.divide(z, t, out=out[:, 3])
    out[:, 1:] *= s[:, None]
    small = t2 < SMALL_SQUARE
    if small.any():
        u = t2[small]
        s = 0.5 - u * (1.0 / 48.0 - u * (1.0 / 3840.0 - u * (1.0 / 645120.0)))
        out[small, 0] = 1.0 - u * (1.0 / 8.0 - u * (1.0 / 384.0 - u * (1.0 / 46080.0)))
        out[small, 1:] = rv[small] * s[:, None]
    return out, overflow


@_quiet
def _quaternion_from_rotation_vector(rotation_vectors) -> np.ndarray:
    """
    Return quaternions (N, 4) of rotation vectors (N, 3) of any length (eq. 2.17).

    As :func:`rot_convert.core.axis_angle.quaternion_from_rotation_vector`, with its series
    below theta = 1e-3; w < 0 for rotation vectors longer than pi.

    :raises RotationError: ``'non_finite'`` naming the first row whose norm overflows.
    """
    rv = np.asarray(rotation_vectors, dtype=np.float64)
    out, overflow = _rotation_vector_quaternions(rv)
    _raise_overflow(rv, overflow)
    return out


@_quiet
def _matrix_from_rotation_vector(rotation_vectors) -> np.ndarray:
    """
    Return rotation matrices (N, 3, 3) of rotation vectors (N, 3) (Rodrigues, eq. 2.4).

    As :func:`rot_convert.core.axis_angle.matrix_from_rotation_vector`: below t = 1e-3
    R = I + A hat(r) + B (r r^T - t^2 I) with the series of A = sin(t)/t and
    B = (1 - cos t)/t^2; above, I + sin(t) hat(u) + 2 sin^2(t/2) hat(u)^2 with u = r / t.

    :raises RotationError: ``'non_finite'`` naming the first row whose norm overflows.
    """
    rv = np.asarray(rotation_vectors, dtype=np.float64)
    x, y, z = rv[:, 0], rv[:, 1], rv[:, 2]
    t2 = _square3(x, y, z)
    t, overflow = _rotation_vector_norm(x, y, z, t2)
    _raise_overflow(rv, overflow)
    small = t2 < SMALL_SQUARE
    x, y, z = x / t, y / t, z / t
    a = np.sin(t)
    b = np.sin(0.5 * t)
    b *= 2.0 * b
    if small.any():
        u = t2[small]
        a[small] = 1.0 - u * (1.0 / 6.0 - u * (1.0 / 120.0 - u * (1.0 / 5040.0)))
        b[small] = 0.5 - u * (1.0 / 24.0 - u * (1.0 / 720.0 - u * (1.0 / 40320.0)))
        x[small], y[small], z[small] = rv[small, 0], rv[small, 1], rv[small, 2]
    xx, yy, zz = x * x, y * y, z * z
    bx = b * x
    bxy, bxz, byz = bx * y, bx * z, b * y * z
    ax, ay, az = a * x, a * y, a * z
    return _stack((
        1.0 - b * (yy + zz), bxy - az, bxz + ay,
        bxy + az, 1.0 - b * (xx + zz), byz - ax,
        bxz - ay, byz + ax, 1.0 - b * (xx + yy),
    ), (rv.shape[0], 3, 3))


def _rotation_vector_from_matrix(matrices) -> np.ndarray:
    """Return rotation vectors (N, 3) of rotation matrices (N, 3, 3), via the quaternion."""
    return _rotation_vector_from_quaternion(_quaternion_from_matrix(matrices))


def _axis_angle_from_matrix(matrices) -> tuple:
    """Return (axis (N, 3), angle (N,)) of rotation matrices (N, 3, 3), via the quaternion."""
    return _axis_angle_from_quaternion(_quaternion_from_matrix(matrices))


# --------------------------------------------------------------------------- matrices

@_quiet
def _check_matrices(
    matrices,
    orthonormality_tolerance: float = 1e-6,
    max_orthonormality_error: float = 0.1,
    on_error: str = 'raise',
) -> tuple:
    """
    Validate (N, 3, 3) matrices and project the slightly non-orthonormal ones.

    Each row is checked as :func:`rot_convert.core.matrix.check_matrix` checks one: finite,
    det > 0, ||R^T R - I||_F <= ``max_orthonormality_error``; rows whose error exceeds
    ``orthonormality_tolerance`` are replaced by their nearest rotation.

    :returns: with ``on_error='raise'`` ``(rotations, orthonormality_error, determinant)``;
        with ``on_error='mask'`` ``(rotations, orthonormality_error, determinant, valid,
        reasons)``. Invalid rows are NaN in the three arrays.
    :raises RotationError: for the first bad row with ``on_error='raise'``.
    """
    _check_option(on_error, ON_ERROR, 'on_error')
    r = _as_rows(matrices, (3, 3), 'rotation matrices')
    rotations, error, det, codes, _ = _validate_matrices(
        r, orthonormality_tolerance, max_orthonormality_error)
    if on_error == 'raise':
        if codes.any():
            index = _first_bad(codes)
            scalar_error = _scalar_error(
                _matrix.check_matrix, r[index], orthonormality_tolerance,
                max_orthonormality_error)
            _raise_row(index, str(scalar_error), scalar_error.reason)
        return rotations, error, det
    return rotations, error, det, codes == 0, _REASON_CODES[codes]


def _orthonormality_error_of(e: list) -> np.ndarray:
    """Return ||R^T R - I||_F from the (9, N) entries, summed as the scalar path sums."""
    a, b, c, d, e_, f, g, h, i = e

    def entry(p, q, s, t, u, v, minus_one):
        out = p * q
        out += s * t
        out += u * v
        if minus_one:
            out -= 1.0
        out *= out
        return out

    total = entry(a, a, d, d, g, g, True)
    total += entry(b, b, e_, e_, h, h, True)
    total += entry(c, c, f, f, i, i, True)
    off = entry(a, b, d, e_, g, h, False)
    off += entry(a, c, d, f, g, i, False)
    off += entry(b, c, e_, f, h, i, False)
    off *= 2.0
    total += off
    return np.sqrt(total, out=total)


def _determinant_of(e: list) -> np.ndarray:
    """Return det R from the (9, N) entries (cofactor expansion along the first row)."""
    a, b, c, d, e_, f, g, h, i = e
    det = e_ * i
    det -= f * h
    det *= a
    minor = f * g
    minor -= d * i
    minor *= b
    det += minor
    np.multiply(d, h, out=minor)
    minor -= e_ * g
    minor *= c
    det += minor
    return det


@_quiet
def _determinant(matrices) -> np.ndarray:
    """Return det R of (N, 3, 3) matrices (cofactor expansion along the first row)."""
    return _determinant_of(_entries(np.asarray(matrices, dtype=np.float64)))


@_quiet
def _orthonormality_error(matrices) -> np.ndarray:
    """Return ||R^T R - I||_F of (N, 3, 3) matrices."""
    return _orthonormality_error_of(_entries(np.asarray(matrices, dtype=np.float64)))


def _validate_matrices(r: np.ndarray, tolerance: float, max_error: float) -> tuple:
    """Return (rotations, error, det, codes, _entries of the rotations) of (N, 3, 3) input."""
    e = _entries(r)
    error = _orthonormality_error_of(e)
    det = _determinant_of(e)
    ok = (det > 0.0) & (error <= max_error)
    codes = np.zeros(r.shape[0], dtype=np.int8)
    all_ok = bool(ok.all())
    if not all_ok:
        not_ok = ~ok
        codes[not_ok] = _CODE['orthonormality']
        codes[not_ok & ~(det > 0.0)] = _CODE['determinant']
        finite = np.isfinite(e[0])
        for entry in e[1:]:
            finite &= np.isfinite(entry)
        codes[~finite] = _CODE['non_finite']
        error[not_ok] = np.nan
        det[not_ok] = np.nan
    project = error > tolerance
    any_project = bool(project.any())
    if any_project or not all_ok:
        rotations = r.copy()
        if any_project:
            projected = _nearest_rotation(r[project]).reshape(-1, 9)
            rotations[project] = projected.reshape(-1, 3, 3)
            for index, entry in enumerate(e):
                entry[project] = projected[:, index]
        if not all_ok:
            rotations[~ok] = np.nan
            for entry in e:
                entry[~ok] = np.nan
    else:
        rotations = r
    return rotations, error, det, codes, e


@_quiet
def _nearest_rotation(matrices) -> np.ndarray:
    """
    Return the nearest rotations (N, 3, 3) to matrices with det > 0 (polar factor U V^T).

    The SVD R = U S V^T gives the orthonormal polar factor U V^T, the rotation nearest to R
    in the Frobenius norm; the scalar path reaches the same factor by Newton iteration.

    :raises RotationError: ``'determinant'`` naming the first row with det <= 0.
    """
    r = np.asarray(matrices, dtype=np.float64)
    det = _determinant_of(_entries(r))
    bad = ~(det > 0.0)
    if bad.any():
        index = int(np.argmax(bad))
        raise RotationError(
            f'row {index}: expected a matrix with det > 0 to project to a rotation, got '
            f'{r[index].tolist()} with det {det[index]:.3g}', 'determinant')
    u, _, vt = np.linalg.svd(r)
    return u @ vt


# --------------------------------------------------------------------------- Euler angles

def _signed(value: np.ndarray, p: int) -> np.ndarray:
    """Return p * value for p = +-1 (exact)."""
    return value if p > 0 else -value


@_quiet
def _quaternion_from_euler(angles, sequence: str = 'xyz') -> np.ndarray:
    """
    Return unit quaternions (N, 4) of Euler angles (N, 3) in radians in ``sequence``.

    Extrinsic 'abc': q = q_c(t3) q_b(t2) q_a(t1); intrinsic 'ABC': q = q_A(t1) q_B(t2) q_C(t3);
    the product written out as in :func:`rot_convert.core.euler.quaternion_from_euler`.
    """
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    e = np.asarray(angles, dtype=np.float64)
    if extrinsic:
        a, b, c = e[:, 0], e[:, 1], e[:, 2]
    else:
        a, b, c = e[:, 2], e[:, 1], e[:, 0]
    ha, hb, hc = 0.5 * a, 0.5 * b, 0.5 * c
    ca, sa = np.cos(ha), np.sin(ha)
    cb, sb = np.cos(hb), np.sin(hb)
    cc, sc = np.cos(hc), np.sin(hc)
    out = np.empty((e.shape[0], 4))
    if proper:
        out[:, 0] = cb * (cc * ca - sc * sa)
        out[:, 1 + i] = cb * (cc * sa + sc * ca)
        out[:, 1 + j] = sb * (cc * ca + sc * sa)
        out[:, 1 + k] = _signed(sb, p) * (sc * ca - cc * sa)
    else:
        sc = _signed(sc, p)
        ccb, scb, csb, ssb = cc * cb, sc * cb, cc * sb, sc * sb
        out[:, 0] = ccb * ca + ssb * sa
        out[:, 1 + i] = ccb * sa - ssb * ca
        out[:, 1 + j] = csb * ca + scb * sa
        out[:, 1 + k] = _signed(scb * ca - csb * sa, p)
    return out


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Map angles in [-2 pi, 2 pi] into (-pi, pi], in place (exact, as euler._wrap)."""
    angle -= TAU * (angle > PI)
    angle += TAU * (angle <= -PI)
    return angle


def _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic) -> tuple:
    """Apply the parity, wrap and order the angles as euler.py does; return the result."""
    if not proper and p < 0:
        np.negative(third, out=third)
    _wrap(third)
    out = np.empty((middle.shape[0], 3))
    if extrinsic:
        out[:, 0], out[:, 2] = first, third
    else:
        out[:, 0], out[:, 2] = third, first
    out[:, 1] = middle
    return out, margin, locked


@_quiet
def _euler_from_quaternion_with_margin(quaternions, sequence: str = 'xyz') -> tuple:
    """
    Return (angles (N, 3), gimbal_margin (N,), at_gimbal_lock (N,)) of quaternions (N, 4).

    Bernardes & Viollet (2022), vectorised, as
    :func:`rot_convert.core.euler.euler_from_quaternion_with_margin`: first and third angles
    in (-pi, pi], middle in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper Euler). Where the
    margin is at most :data:`~rot_convert.core.report.GIMBAL_LOCK_EPS` the third angle is 0
    and the first carries the combined rotation.
    """
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    q = np.asarray(quaternions, dtype=np.float64)
    w = q[:, 0]
    v = (q[:, 1], q[:, 2], q[:, 3])
    if proper:
        a, b, c, d = w, v[i], v[j], _signed(v[k], p)
    else:
        vi, vj, vk = v[i], v[j], _signed(v[k], p)
        a = w - vj
        b = vi + vk
        c = vj + w
        d = vk - vi
    half_sum = np.arctan2(b, a)
    half_diff = np.arctan2(d, c)
    middle = np.arctan2(_norm(c, d), _norm(a, b))
    middle *= 2.0
    low = middle < HALF_PI
    if proper:
        margin = np.where(low, middle, PI - middle)
    else:
        middle -= HALF_PI
        margin = np.abs(middle)
        np.subtract(HALF_PI, margin, out=margin)
    locked = margin <= GIMBAL_LOCK_EPS
    first = half_sum - half_diff
    _wrap(first)
    third = half_sum + half_diff
    if locked.any():
        lock_low = locked & low
        lock_high = locked & ~low
        if extrinsic:
            first[lock_low] = _wrap(2.0 * half_sum[lock_low])
            first[lock_high] = _wrap(-2.0 * half_diff[lock_high])
            third[locked] = 0.0
        else:
            first[locked] = 0.0
            third[lock_low] = 2.0 * half_sum[lock_low]
            third[lock_high] = 2.0 * half_diff[lock_high]
    return _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic)


def _euler_from_quaternion(quaternions, sequence: str = 'xyz') -> np.ndarray:
    """Return Euler angles (N, 3) of quaternions (N, 4) in ``sequence``."""
    return _euler_from_quaternion_with_margin(quaternions, sequence)[0]


def _remainder(x: np.ndarray) -> np.ndarray:
    """Return the IEEE remainder of x in [-3 pi, 3 pi] by 2 pi, in place (exact)."""
    x -= TAU * (x > PI)
    x += TAU * (x < -PI)
    return x


@_quiet
def _euler_from_matrix_with_margin(matrices, sequence: str = 'xyz') -> tuple:
    """
    Return (angles (N, 3), gimbal_margin (N,), at_gimbal_lock (N,)) of matrices (N, 3, 3).

    As :func:`rot_convert.core.euler.euler_from_matrix_with_margin`: the matrix relabelled to
    the canonical 'xyz' / 'xyx' case, atan2 of hypot for the middle angle, the split of the
    first and third angle from their row and column and their combination from the
    well-conditioned 2x2 block, the same lock rule and ranges as the quaternion path.
    """
    return _euler_from_entries(_entries(np.asarray(matrices, dtype=np.float64)), sequence)


def _euler_from_entries(e: list, sequence: str) -> tuple:
    """Return _euler_from_matrix_with_margin of the (9, N) entries of matrices."""
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    m11, m12, m13 = e[3 * i + i], e[3 * i + j], _signed(e[3 * i + k], p)
    m21, m22, m23 = e[3 * j + i], e[3 * j + j], _signed(e[3 * j + k], p)
    m31, m32, m33 = _signed(e[3 * k + i], p), _signed(e[3 * k + j], p), e[3 * k + k]
    if proper:
        middle = np.arctan2(_norm(m12, m13), m11)
        a0 = np.arctan2(m12, m13)
        c0 = np.arctan2(m21, -m31)
        low = middle <= HALF_PI
        margin = np.where(low, middle, PI - middle)
        combined = np.arctan2(
            np.where(low, m32 - m23, m32 + m23), np.where(low, m22 + m33, m22 - m33))
    else:
        middle = np.arctan2(-m31, _norm(m11, m21))
        a0 = np.arctan2(m32, m33)
        c0 = np.arctan2(m21, m11)
        low = middle < 0.0
        margin = np.abs(middle)
        np.subtract(HALF_PI, margin, out=margin)
        combined = np.arctan2(
            np.where(low, -(m23 + m12), m23 - m12), np.where(low, m22 - m13, m22 + m13))
    locked = margin <= GIMBAL_LOCK_EPS
    # delta = remainder(combined - (a0 +- c0)) / 2; first = a0 +- delta; third = c0 + delta.
    delta = np.where(low, a0 + c0, c0 - a0)
    np.subtract(combined, delta, out=delta)
    _remainder(delta)
    delta *= 0.5
    first = np.where(low, a0 + delta, a0 - delta)
    third = np.add(c0, delta, out=delta)
    if locked.any():
        if extrinsic:
            first[locked] = np.where(low, combined, -combined)[locked]
            third[locked] = 0.0
        else:
            first[locked] = 0.0
            third[locked] = combined[locked]
    _wrap(first)
    return _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic)


def _euler_from_matrix(matrices, sequence: str = 'xyz') -> np.ndarray:
    """Return Euler angles (N, 3) of rotation matrices (N, 3, 3) in ``sequence``."""
    return _euler_from_matrix_with_margin(matrices, sequence)[0]


# --------------------------------------------------------------------------- frames

def output_quaternions_from_input(correction: FrameCorrection, quaternions):
    """
    Return ``q_W (x) q (x) q_B`` of every row of (N, 4) quaternions (w, x, y, z).

    Row by row the result of :func:`rot_convert.core.frames.output_quaternion_from_input`,
    bit for bit (that function, on the columns). ``quaternions`` itself when the correction
    is the identity; else a new (N, 4) float64 array.

    :raises RotationError: ``'shape'`` for anything but an (N, 4) array of real numbers.
    """
    if correction.is_identity:
        return quaternions
    columns = _as_rows(quaternions, (4,), 'quaternions (w, x, y, z)').T
    columns = _frames.output_quaternion_from_input(correction, columns)
    return np.stack(columns, axis=1)


# --------------------------------------------------------------------------- conversions

@dataclass(frozen=True, slots=True)
class BatchConversion:
    """
    Every representation of N rotations, and the figures of their reports.

    Arrays are (N, 4) ``quaternion`` (w, x, y, z), (N, 3) ``euler`` in ``sequence``,
    ``axis`` and ``rotation_vector``, and (N,) ``angle``, ``gimbal_margin``,
    ``at_gimbal_lock``, ``norm_error``, ``orthonormality_error``, ``determinant``, ``level``
    (int8 :class:`~rot_convert.core.report.Level` values), ``valid`` (bool), ``reasons`` and
    ``errors`` (object: None, or the reason code / message of a rejected row). Rows that
    were rejected (``on_error='mask'``) are NaN in every float array, False in
    ``at_gimbal_lock`` and ``Level.ERROR`` in ``level``.
    """

    quaternion: np.ndarray
    euler: np.ndarray
    sequence: str
    axis: np.ndarray
    angle: np.ndarray
    rotation_vector: np.ndarray
    gimbal_margin: np.ndarray
    at_gimbal_lock: np.ndarray
    norm_error: np.ndarray
    orthonormality_error: np.ndarray
    determinant: np.ndarray
    level: np.ndarray
    valid: np.ndarray
    reasons: np.ndarray
    errors: np.ndarray
    thresholds: Thresholds = DEFAULT_THRESHOLDS

    def __len__(self) -> int:
        """Return the number of rows."""
        return self.quaternion.shape[0]

    @property
    def matrix(self) -> np.ndarray:
        """Return the (N, 3, 3) rotation matrices, computed from the quaternions."""
        return _matrix_from_quaternion(self.quaternion)

    def report(self, index: int) -> SingularityReport:
        """
        Return the report of row ``index``, identical to the scalar conversion's report.

        :raises RotationError: with the row's message and reason if the row was rejected.
        """
        if not self.valid[index]:
            raise RotationError(self.errors[index], self.reasons[index])
        return make_report(
            self.sequence, float(self.gimbal_margin[index]),
            bool(self.at_gimbal_lock[index]), float(self.angle[index]), self.thresholds,
            float(self.norm_error[index]), float(self.orthonormality_error[index]),
            float(self.determinant[index]))


def _levels(
    margin: np.ndarray,
    locked: np.ndarray,
    angle: np.ndarray,
    norm_error: np.ndarray,
    error: np.ndarray,
    valid: np.ndarray,
    thresholds: Thresholds,
) -> np.ndarray:
    """Return the report levels (int8) by report.warn_rules; rejected rows are ERROR."""
    near_lock, near_pi, normalised, projected = warn_rules(
        margin, locked, PI - angle, norm_error, error, thresholds)
    near_lock |= near_pi
    near_lock |= normalised
    near_lock |= projected
    level = near_lock.astype(np.int8)
    level[~valid] = Level.ERROR
    return level


def _finish(
    q: np.ndarray,
    sequence: str,
    sign: str,
    previous,
    thresholds: Thresholds,
    codes: np.ndarray,
    rejected: callable,
    euler: Optional[tuple] = None,
    norm_error: Optional[np.ndarray] = None,
    error: Optional[np.ndarray] = None,
    det: Optional[np.ndarray] = None,
    frames: Optional[FrameCorrection] = None,
) -> BatchConversion:
    """Correct the frames, apply the sign policy, derive every output, build the figures."""
    n = q.shape[0]
    if frames is not None and not frames.is_identity:
        q = output_quaternions_from_input(frames, q)
        euler = None
    q = apply_sign_policy(q, sign, previous)
    if euler is None:
        euler = _euler_from_quaternion_with_margin(q, sequence)
    angles, margin, locked = euler
    axis, angle = _axis_angle_from_quaternion(q)
    rotation_vector = axis * angle[:, None]
    valid = codes == 0
    all_valid = bool(valid.all())
    if norm_error is None:
        norm_error = np.zeros(n)
    if error is None:
        error = np.zeros(n)
    if det is None:
        det = np.ones(n)
    if not all_valid:
        invalid = ~valid
        for array in (axis, angle, margin, norm_error, error, det):
            array[invalid] = np.nan
        locked[invalid] = False
    level = _levels(margin, locked, angle, norm_error, error, valid, thresholds)
    errors = np.full(n, None, dtype=object)
    if not all_valid:
        for index in np.flatnonzero(~valid):
            errors[index] = rejected(index)
    return BatchConversion(
        q, angles, sequence, axis, angle, rotation_vector, margin, locked, norm_error, error,
        det, level, valid, _REASON_CODES[codes], errors, thresholds)


def _check_mode(sequence: str, sign: str, on_error: str) -> str:
    """Check the options of a conversion and return the canonical sequence name."""
    _check_option(on_error, ON_ERROR, 'on_error')
    _check_option(sign, SIGN_POLICIES, 'the sign policy')
    return parse_sequence(sequence).name


def _rejecter(values: np.ndarray, codes: np.ndarray, on_error: str, check, *args) -> callable:
    """Raise for the first bad row in 'raise' mode; return the message maker of bad rows."""
    def rejected(index: int) -> str:
        return str(_scalar_error(check, values[index], *args))

    if on_error == 'raise' and codes.any():
        index = _first_bad(codes)
        error = _scalar_error(check, values[index], *args)
        _raise_row(index, str(error), error.reason)
    return rejected


@_quiet
def convert_quaternions(
    values,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous=None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    on_error: str = 'raise',
    frames: Optional[FrameCorrection] = None,
) -> BatchConversion:
    """
    Convert quaternions (N, 4) given as (w, x, y, z), row by row like convert_quaternion.

    Rows off unit norm by more than ``thresholds.norm_tolerance`` are normalised (WARN);
    by more than ``thresholds.max_norm_error`` rejected, as are zero and non-finite rows.
    """
    name = _check_mode(sequence, sign, on_error)
    q = _as_rows(values, (4,), 'quaternions (w, x, y, z)')
    unit, norm_error, codes = _validate_quaternions(q, thresholds.max_norm_error)
    rejected = _rejecter(
        q, codes, on_error, _quaternion.check_quaternion, thresholds.norm_tolerance,
        thresholds.max_norm_error)
    return _finish(unit, name, sign, previous, thresholds, codes, rejected,
                   norm_error=norm_error, frames=frames)


def _check_rotation_vector(rv) -> None:
    """Check one rotation vector as convert_rotation_vector does (its norm may overflow)."""
    _axis_angle.quaternion_from_rotation_vector(_axis_angle.check_rotation_vector(rv))


def _non_finite_codes(values: np.ndarray) -> np.ndarray:
    """Return reason codes: 'non_finite' for rows with NaN or inf, else 0."""
    finite = np.isfinite(values).all(axis=tuple(range(1, values.ndim)))
    codes = np.zeros(values.shape[0], dtype=np.int8)
    codes[~finite] = _CODE['non_finite']
    return codes


@_quiet
def convert_eulers(
    values,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous=None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    on_error: str = 'raise',
    frames: Optional[FrameCorrection] = None,
) -> BatchConversion:
    """
    Convert Euler angles (N, 3) in radians in ``sequence``, row by row like convert_euler.

    The Euler output is recomputed from the rotation (documented ranges, lock rule).
    """
    name = _check_mode(sequence, sign, on_error)
    e = _as_rows(values, (3,), f'Euler angles ({name})')
    codes = _non_finite_codes(e)
    rejected = _rejecter(e, codes, on_error, _euler.check_euler)
    q = _quaternion_from_euler(e, name)
    if codes.any():
        q[codes != 0] = np.nan
    return _finish(q, name, sign, previous, thresholds, codes, rejected, frames=frames)


@_quiet
def convert_rotation_vectors(
    values,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous=None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    on_error: str = 'raise',
    frames: Optional[FrameCorrection] = None,
) -> BatchConversion:
    """Convert rotation vectors (N, 3) theta * axis, row by row like convert_rotation_vector."""
    name = _check_mode(sequence, sign, on_error)
    rv = _as_rows(values, (3,), 'rotation vectors')
    codes = _non_finite_codes(rv)
    q, overflow = _rotation_vector_quaternions(rv)
    if overflow is not None:
        codes[overflow] = _CODE['non_finite']
    rejected = _rejecter(rv, codes, on_error, _check_rotation_vector)
    if codes.any():
        q[codes != 0] = np.nan
    return _finish(q, name, sign, previous, thresholds, codes, rejected, frames=frames)


@_quiet
def convert_matrices(
    values,
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous=None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    on_error: str = 'raise',
    frames: Optional[FrameCorrection] = None,
) -> BatchConversion:
    """
    Convert rotation matrices (N, 3, 3), row by row like convert_matrix.

    Rows with orthonormality error above ``thresholds.orthonormality_tolerance`` are projected
    to the nearest rotation (WARN); det <= 0, an error above
    ``thresholds.max_orthonormality_error`` or non-finite entries are rejected.
    """
    name = _check_mode(sequence, sign, on_error)
    r = _as_rows(values, (3, 3), 'rotation matrices')
    _, error, det, codes, entries = _validate_matrices(
        r, thresholds.orthonormality_tolerance, thresholds.max_orthonormality_error)
    rejected = _rejecter(
        r, codes, on_error, _matrix.check_matrix, thresholds.orthonormality_tolerance,
        thresholds.max_orthonormality_error)
    euler = None
    if frames is None or frames.is_identity:
        euler = _euler_from_entries(entries, name)
    return _finish(
        _quaternion_from_entries(entries), name, sign, previous, thresholds, codes, rejected,
        euler=euler, error=error, det=det, frames=frames)


#: The batch converter for each input kind, keyed as :data:`rot_convert.core.convert.CONVERTERS`.
CONVERTERS = {
    'quaternion': convert_quaternions,
    'euler': convert_eulers,
    'axis_angle': convert_rotation_vectors,
    'matrix': convert_matrices,
}

__all__ = [
    'BatchConversion', 'CONVERTERS', 'ON_ERROR', 'SIGN_POLICIES', 'apply_sign_policy',
    'convert_eulers', 'convert_matrices', 'convert_quaternions', 'convert_rotation_vectors',
    'output_quaternions_from_input',
]
