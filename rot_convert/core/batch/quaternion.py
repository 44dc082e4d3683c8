"""
Quaternion arrays (N, 4), w, x, y, z: the batch counterpart of :mod:`rot_convert.core.quaternion`.

Their check and normalisation, the maps to and from rotation matrices, and the sign
policies, each with the conventions and results of its scalar counterpart.
"""


import numpy as np

from rot_convert.core import quaternion as _quaternion
from rot_convert.core.batch.shared import _as_reals
from rot_convert.core.batch.shared import _as_rows
from rot_convert.core.batch.shared import _check_option
from rot_convert.core.batch.shared import _CODE
from rot_convert.core.batch.shared import _components
from rot_convert.core.batch.shared import _entries
from rot_convert.core.batch.shared import _first_bad
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.batch.shared import _raise_row
from rot_convert.core.batch.shared import _REASON_CODES
from rot_convert.core.batch.shared import _scalar_error
from rot_convert.core.batch.shared import _stack
from rot_convert.core.batch.shared import ON_ERROR
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.quaternion import ZERO_NORM

_ZERO_NORM2 = ZERO_NORM * ZERO_NORM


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
