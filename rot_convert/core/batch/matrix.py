"""
Rotation matrix arrays (N, 3, 3): the batch counterpart of :mod:`rot_convert.core.matrix`.

Their check (finite, det > 0, orthonormality error), determinant, orthonormality error and
the projection of a slightly non-orthonormal matrix to the nearest rotation.
"""


import numpy as np

from rot_convert.core import matrix as _matrix
from rot_convert.core.batch.shared import _as_rows
from rot_convert.core.batch.shared import _check_option
from rot_convert.core.batch.shared import _CODE
from rot_convert.core.batch.shared import _entries
from rot_convert.core.batch.shared import _first_bad
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.batch.shared import _raise_row
from rot_convert.core.batch.shared import _REASON_CODES
from rot_convert.core.batch.shared import _scalar_error
from rot_convert.core.batch.shared import ON_ERROR
from rot_convert.core.errors import RotationError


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
