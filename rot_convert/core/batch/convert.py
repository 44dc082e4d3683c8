"""
The batch conversions: the counterpart of :mod:`rot_convert.core.convert` on N rows.

:class:`BatchConversion` holds every representation of N rotations and their report figures;
``convert_*`` validate, correct the frames, apply the sign policy and derive every output,
keyed by input kind in :data:`CONVERTERS` as the scalar converters are.
"""

from dataclasses import dataclass
from typing import Optional

import numpy as np

from rot_convert.core import axis_angle as _axis_angle
from rot_convert.core import euler as _euler
from rot_convert.core import matrix as _matrix
from rot_convert.core import quaternion as _quaternion
from rot_convert.core.batch.axis_angle import _axis_angle_from_quaternion
from rot_convert.core.batch.axis_angle import _rotation_vector_quaternions
from rot_convert.core.batch.euler import _euler_from_entries
from rot_convert.core.batch.euler import _euler_from_quaternion_with_margin
from rot_convert.core.batch.euler import _quaternion_from_euler
from rot_convert.core.batch.frames import output_quaternions_from_input
from rot_convert.core.batch.matrix import _validate_matrices
from rot_convert.core.batch.quaternion import _matrix_from_quaternion
from rot_convert.core.batch.quaternion import _quaternion_from_entries
from rot_convert.core.batch.quaternion import _validate_quaternions
from rot_convert.core.batch.quaternion import apply_sign_policy
from rot_convert.core.batch.shared import _as_rows
from rot_convert.core.batch.shared import _check_option
from rot_convert.core.batch.shared import _CODE
from rot_convert.core.batch.shared import _first_bad
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.batch.shared import _raise_row
from rot_convert.core.batch.shared import _REASON_CODES
from rot_convert.core.batch.shared import _scalar_error
from rot_convert.core.batch.shared import ON_ERROR
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import PI
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Level
from rot_convert.core.report import make_report
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds
from rot_convert.core.report import warn_rules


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
