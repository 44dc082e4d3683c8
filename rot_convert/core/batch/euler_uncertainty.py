"""
The numpy backend of :mod:`rot_convert.core.euler_uncertainty`: N orientations at once.

The same functions on arrays, with the same closed-form rows of ``J = E^-1`` and the same
rules, row by row:

* quaternions ``(N, 4)`` (w, x, y, z), validated and normalised as
  :func:`rot_convert.core.batch.convert_quaternions` does;
* covariances ``(N, 9)`` row-major (rad^2), each row validated as
  :func:`~rot_convert.core.euler_uncertainty.check_rotation_covariance` validates one;
* angular velocities ``(N, 3)`` (rad/s).

The result is a :class:`BatchEulerResult`: ``values`` (N, 3, 3) for a Jacobian, (N, 9) for
a covariance, (N, 3) for standard deviations and rates; ``middle`` the middle angle's part,
(N, 3) for a Jacobian and (N,) otherwise; ``margin`` (N,); ``defined`` (N,) bool. A row near
gimbal lock (``defined`` False: the scalar result's ``values`` is None) holds its middle
angle's part where it belongs in ``values`` (the middle row, the middle variance, the middle
rate) and **0.0 in every other entry**; nothing is NaN or infinite.

Errors: the first bad row raises :class:`~rot_convert.core.errors.RotationError` whose
message starts with ``row <i>:`` and goes on with the scalar function's message for that
row, with its reason (the batch path's ``on_error='raise'``); a wrong array shape, an unknown
sequence or side raise for the whole call.
"""

from dataclasses import dataclass

import numpy as np

from rot_convert.core import euler_uncertainty as _scalar
from rot_convert.core.batch.convert import convert_quaternions
from rot_convert.core.batch.shared import _as_rows
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.batch.shared import _raise_row
from rot_convert.core.batch.shared import _scalar_error
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import sequence_plan
from rot_convert.core.euler_uncertainty import check_side
from rot_convert.core.euler_uncertainty import PSD_TOLERANCE
from rot_convert.core.euler_uncertainty import SYMMETRY_TOLERANCE
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Thresholds
from rot_convert.core.report import warn_rules

__all__ = [
    'BatchEulerResult', 'euler_covariances_from_rotation_covariances', 'euler_jacobians',
    'euler_rates_from_angular_velocities', 'euler_stddevs_from_euler_covariances',
]


@dataclass(frozen=True, slots=True)
class BatchEulerResult:
    """N figures of the Euler angles (see the module docstring for the shapes)."""

    values: np.ndarray
    middle: np.ndarray
    sequence: str
    margin: np.ndarray
    defined: np.ndarray

    def __len__(self) -> int:
        """Return the number of rows."""
        return self.margin.shape[0]


def _raise_first(bad: np.ndarray, check, rows: np.ndarray) -> None:
    """Raise the scalar check's error for the first bad row, prefixed ``row <i>:``."""
    if bad.any():
        index = int(np.argmax(bad))
        error = _scalar_error(check, rows[index])
        _raise_row(index, str(error), error.reason)


def _place(rows: tuple, i: int, j: int, k: int, p: int) -> np.ndarray:
    """Return (N, 3) rows on x, y, z of canonical component columns (e_i, e_j, p e_k)."""
    out = np.empty((rows[0].shape[0], 3))
    out[:, i] = rows[0]
    out[:, j] = rows[1]
    out[:, k] = rows[2] if p > 0 else -rows[2]
    return out


@_quiet
def _rows(quaternions, sequence, side: str, thresholds: Thresholds) -> tuple:
    """Return (name, margin, near, first, middle, third), rows (N, 3); near lock first/third 0."""
    seq, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    check_side(side)
    conversion = convert_quaternions(quaternions, sequence=seq.name, thresholds=thresholds)
    angles = conversion.euler
    margin = conversion.gimbal_margin
    b = angles[:, 1]
    a, c = (angles[:, 0], angles[:, 2]) if extrinsic else (angles[:, 2], angles[:, 0])
    world = side == 'world'
    if world:
        angle = c if (proper or p > 0) else -c
    else:
        angle = a
    cn = np.cos(angle)
    sn = np.sin(angle)
    zero = np.zeros_like(cn)
    one = np.ones_like(cn)
    if world:
        mid = (zero, cn, sn) if proper else (-sn, cn, zero)
    else:
        mid = (zero, cn, -sn)
    near = warn_rules(margin, conversion.at_gimbal_lock, 0.0, 0.0, 0.0, thresholds)[0]
    # 1/d is set to 0 near lock: the first and third rows' singular terms vanish there and
    # are zeroed below; nothing divides by zero.
    d = np.sin(margin)
    inv = np.where(near, 0.0, 1.0 / np.where(near, 1.0, d))
    if proper:
        u = np.cos(b) * inv
        if world:
            first = (zero, sn * inv, -cn * inv)
            third = (one, -sn * u, cn * u)
        else:
            first = (one, -sn * u, -cn * u)
            third = (zero, sn * inv, cn * inv)
    else:
        t = np.sin(b) * inv
        if world:
            first = (cn * inv, sn * inv, zero)
            third = (p * cn * t, p * sn * t, p * one)
        else:
            first = (one, sn * t, cn * t)
            third = (zero, p * sn * inv, p * cn * inv)
    first = _place(first, i, j, k, p)
    third = _place(third, i, j, k, p)
    if not extrinsic:
        first, third = third, first
    first[near] = 0.0
    third[near] = 0.0
    return seq.name, margin, near, first, _place(mid, i, j, k, p), third


def euler_jacobians(quaternions, sequence: str = 'xyz', side: str = 'world',
                    thresholds: Thresholds = DEFAULT_THRESHOLDS) -> BatchEulerResult:
    """
    Return J at N orientations: ``values`` (N, 3, 3), ``middle`` (N, 3) the middle rows.

    Row by row :func:`rot_convert.core.euler_uncertainty.euler_jacobian`.
    """
    name, margin, near, first, mid, third = _rows(quaternions, sequence, side, thresholds)
    values = np.stack((first, mid, third), axis=1)
    return BatchEulerResult(values, mid, name, margin, ~near)


def _check_covariances(covariances) -> np.ndarray:
    """Return the symmetric parts (N, 9) of validated covariances, or raise for a bad row."""
    s = _as_rows(covariances, (9,), 'rotation covariances, row-major (rad^2)')
    check = _scalar.check_rotation_covariance
    _raise_first(~np.isfinite(s).all(axis=1), check, s)
    with np.errstate(invalid='ignore', over='ignore'):
        diag = s[:, [0, 4, 8]]
        bad = (s[:, 0] == -1.0) | (diag < 0.0).any(axis=1) | ~s.any(axis=1)
        root = np.sqrt(diag)
        scales = root[:, [0, 0, 1]] * root[:, [1, 2, 2]]
        upper = s[:, [1, 2, 5]]
        lower = s[:, [3, 6, 7]]
        bad |= (np.abs(upper - lower) > SYMMETRY_TOLERANCE * scales).any(axis=1)
        sym = 0.5 * (upper + lower)
        bad |= (np.abs(sym) > (1.0 + PSD_TOLERANCE) * scales).any(axis=1)
        full = (scales != 0.0).all(axis=1)
        r = sym / np.where(scales != 0.0, scales, 1.0)
        det = (1.0 + 2.0 * r[:, 0] * r[:, 1] * r[:, 2]
               - r[:, 0] * r[:, 0] - r[:, 1] * r[:, 1] - r[:, 2] * r[:, 2])
        bad |= full & (det < -PSD_TOLERANCE)
    _raise_first(bad, check, s)
    out = s.copy()
    out[:, [1, 2, 5]] = sym
    out[:, [3, 6, 7]] = sym
    return out


def _times(s: np.ndarray, row: np.ndarray) -> tuple:
    """Return the columns of ``S row^T`` per row, S (N, 9) symmetric row-major, rows (N, 3)."""
    r0, r1, r2 = row[:, 0], row[:, 1], row[:, 2]
    return (s[:, 0] * r0 + s[:, 1] * r1 + s[:, 2] * r2,
            s[:, 3] * r0 + s[:, 4] * r1 + s[:, 5] * r2,
            s[:, 6] * r0 + s[:, 7] * r1 + s[:, 8] * r2)


def _dot(row: np.ndarray, columns: tuple) -> np.ndarray:
    """Return the dot products of rows (N, 3) with three (N,) columns."""
    return row[:, 0] * columns[0] + row[:, 1] * columns[1] + row[:, 2] * columns[2]


def _check_result(values: np.ndarray, what: str) -> None:
    """Raise RotationError 'non_finite' for the first row of an (N, m) figure that overflowed."""
    bad = ~np.isfinite(values).all(axis=1)
    if bad.any():
        raise RotationError(
            f'row {int(np.argmax(bad))}: {what} overflows a float: the input is too large to '
            'propagate', 'non_finite')


@_quiet
def euler_covariances_from_rotation_covariances(
    quaternions,
    covariances,
    sequence: str = 'xyz',
    side: str = 'world',
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> BatchEulerResult:
    """
    Return ``J Sigma J^T`` of N orientations and covariances: ``values`` (N, 9) row-major.

    Row by row
    :func:`rot_convert.core.euler_uncertainty.euler_covariance_from_rotation_covariance`;
    ``middle`` (N,) the middle angle's variances.
    """
    s = _check_covariances(covariances)
    name, margin, near, first, mid, third = _rows(quaternions, sequence, side, thresholds)
    if s.shape[0] != first.shape[0]:
        raise RotationError(
            f'expected as many covariances as quaternions, got {s.shape[0]} and '
            f'{first.shape[0]}', 'shape')
    a = _times(s, first)
    b = _times(s, mid)
    vm = _dot(mid, b)
    c01 = _dot(mid, a)
    c02 = _dot(third, a)
    c12 = _dot(third, b)
    values = np.stack((_dot(first, a), c01, c02, c01, vm, c12, c02, c12,
                       _dot(third, _times(s, third))), axis=1)
    _check_result(values, 'the Euler covariance')
    return BatchEulerResult(values, vm, name, margin, ~near)


def euler_stddevs_from_euler_covariances(result: BatchEulerResult) -> BatchEulerResult:
    """
    Return the standard deviations (N, 3): square roots of the diagonals, negatives as 0.

    Row by row :func:`rot_convert.core.euler_uncertainty.euler_stddev_from_euler_covariance`
    of what :func:`euler_covariances_from_rotation_covariances` returned.
    """
    values = np.sqrt(np.maximum(result.values[:, [0, 4, 8]], 0.0))
    return BatchEulerResult(values, values[:, 1].copy(), result.sequence, result.margin,
                            result.defined)


@_quiet
def euler_rates_from_angular_velocities(
    quaternions,
    angular_velocities,
    sequence: str = 'xyz',
    side: str = 'body',
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> BatchEulerResult:
    """
    Return the Euler rates ``J omega`` (N, 3) of N orientations and angular velocities.

    Row by row :func:`rot_convert.core.euler_uncertainty.euler_rates_from_angular_velocity`;
    ``middle`` (N,) the middle angle's rates.
    """
    w = _as_rows(angular_velocities, (3,), 'angular velocities (x, y, z) in rad/s')
    _raise_first(~np.isfinite(w).all(axis=1), _scalar.check_angular_velocity, w)
    name, margin, near, first, mid, third = _rows(quaternions, sequence, side, thresholds)
    if w.shape[0] != first.shape[0]:
        raise RotationError(
            f'expected as many angular velocities as quaternions, got {w.shape[0]} and '
            f'{first.shape[0]}', 'shape')
    values = np.stack((
        np.einsum('ij,ij->i', first, w), np.einsum('ij,ij->i', mid, w),
        np.einsum('ij,ij->i', third, w)), axis=1)
    _check_result(values, 'the Euler rates')
    return BatchEulerResult(values, values[:, 1].copy(), name, margin, ~near)
