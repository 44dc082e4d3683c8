"""
Convert one orientation, given in any representation, into all the others.

These are the functions the node and the ``rot-convert`` command call per orientation. Each
validates its input (raising :class:`~rot_convert.core.errors.RotationError` for what cannot
be trusted), repairs what is within tolerance (normalises a quaternion, projects a matrix to
the nearest rotation), and returns a :class:`Conversion` with every representation and the
:class:`~rot_convert.core.report.SingularityReport` of the conversion.

Conventions (see ``docs/conventions.md``): quaternions are Hamilton, scalar first
(w, x, y, z); Euler angles are in radians in ``sequence`` (lower case extrinsic, upper case
intrinsic, default ``xyz`` = REP 103 roll, pitch, yaw); the rotation vector is theta * axis
with theta in [0, pi]. Quaternion sign by ``sign``: ``keep``, ``positive_w`` or
``continuous`` (same hemisphere as ``previous``).

Frames: with ``frames``, a :class:`~rot_convert.core.frames.FrameCorrection`, the input is
taken as given in its world and body frames and every output (and the report's margins) is
of the orientation in ENU and the output body frame, ``R_out = W R_in B``; the sign policy
applies to that orientation. ``None`` or an identity correction changes nothing.
"""

from typing import NamedTuple, Optional, Sequence

from rot_convert.core.axis_angle import axis_angle_from_quaternion
from rot_convert.core.axis_angle import check_rotation_vector
from rot_convert.core.axis_angle import quaternion_from_rotation_vector
from rot_convert.core.euler import check_euler
from rot_convert.core.euler import euler_from_matrix_with_margin
from rot_convert.core.euler import euler_from_quaternion_with_margin
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import quaternion_from_euler
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import output_quaternion_from_input
from rot_convert.core.matrix import check_matrix
from rot_convert.core.quaternion import apply_sign_policy
from rot_convert.core.quaternion import check_quaternion
from rot_convert.core.quaternion import matrix_from_quaternion
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.quaternion import quaternion_from_matrix
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import make_report
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds


class Conversion(NamedTuple):
    """Every representation of one rotation, and the report of how it was obtained."""

    quaternion: Quaternion
    euler: tuple
    sequence: str
    axis: tuple
    angle: float
    rotation_vector: tuple
    report: SingularityReport

    @property
    def matrix(self) -> tuple:
        """Return the rotation matrix, rows first, computed from the quaternion."""
        return matrix_from_quaternion(self.quaternion)


_new = tuple.__new__  # builds a Conversion without its Python-level __new__


def _finish(
    q: Quaternion,
    sequence: str,
    sign: str,
    previous: Optional[Quaternion],
    thresholds: Thresholds,
    euler: Optional[tuple] = None,
    norm_error: float = 0.0,
    orthonormality_error: float = 0.0,
    determinant: float = 1.0,
    frames: Optional[FrameCorrection] = None,
) -> Conversion:
    """
    Correct the frames, apply the sign policy, derive the outputs and build the report.

    ``euler`` (Euler angles computed from the input matrix) is used only when no frame
    correction changes the rotation.
    """
    name = parse_sequence(sequence).name
    if frames is not None and not frames.is_identity:
        q = output_quaternion_from_input(frames, q)
        euler = None
    if sign != 'keep' or q.__class__ is not Quaternion:    # 'keep' of a Quaternion is q
        q = apply_sign_policy(q, sign, previous)
    if euler is None:
        euler = euler_from_quaternion_with_margin(q, name)
    angles, margin, locked = euler
    axis, angle = axis_angle_from_quaternion(q)
    report = make_report(
        name, margin, locked, angle, thresholds, norm_error, orthonormality_error, determinant)
    return _new(Conversion, (
        q, angles, name, axis, angle, (axis[0] * angle, axis[1] * angle, axis[2] * angle),
        report))


def convert_quaternion(
    q: Sequence[float],
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[Quaternion] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    frames: Optional[FrameCorrection] = None,
) -> Conversion:
    """
    Convert a quaternion given as (w, x, y, z).

    A quaternion whose norm is off by more than ``thresholds.norm_tolerance`` is normalised
    and the report says so; one off by more than ``thresholds.max_norm_error`` is rejected.
    """
    unit, norm_error = check_quaternion(q, thresholds.norm_tolerance, thresholds.max_norm_error)
    return _finish(unit, sequence, sign, previous, thresholds, norm_error=norm_error,
                   frames=frames)


def convert_euler(
    angles: Sequence[float],
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[Quaternion] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    frames: Optional[FrameCorrection] = None,
) -> Conversion:
    """
    Convert three Euler angles in radians, first to third, in ``sequence``.

    The Euler output is recomputed from the rotation, so it is in the documented ranges
    (and at gimbal lock follows the lock rule) whatever angles came in.
    """
    angles = check_euler(angles)
    q = quaternion_from_euler(angles, sequence)
    return _finish(q, sequence, sign, previous, thresholds, frames=frames)


def convert_rotation_vector(
    rotation_vector: Sequence[float],
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[Quaternion] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    frames: Optional[FrameCorrection] = None,
) -> Conversion:
    """Convert a rotation vector theta * axis (radians), of any length."""
    rotation_vector = check_rotation_vector(rotation_vector)
    q = quaternion_from_rotation_vector(rotation_vector)
    return _finish(q, sequence, sign, previous, thresholds, frames=frames)


def convert_matrix(
    matrix: Sequence[Sequence[float]],
    *,
    sequence: str = 'xyz',
    sign: str = 'keep',
    previous: Optional[Quaternion] = None,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    frames: Optional[FrameCorrection] = None,
) -> Conversion:
    """
    Convert a 3x3 rotation matrix given as three rows.

    A matrix whose orthonormality error ||R^T R - I||_F exceeds
    ``thresholds.orthonormality_tolerance`` is projected to the nearest rotation and the
    report says so; det R <= 0 or an error above ``thresholds.max_orthonormality_error`` is
    rejected. The Euler angles come from the matrix directly.
    """
    rotation, error, det = check_matrix(
        matrix, thresholds.orthonormality_tolerance, thresholds.max_orthonormality_error)
    euler = None
    if frames is None or frames.is_identity:
        euler = euler_from_matrix_with_margin(rotation, parse_sequence(sequence).name)
    return _finish(
        quaternion_from_matrix(rotation), sequence, sign, previous, thresholds, euler=euler,
        orthonormality_error=error, determinant=det, frames=frames)


#: The converter for each input kind, by the name the CLI and the node use.
CONVERTERS = {
    'quaternion': convert_quaternion,
    'euler': convert_euler,
    'axis_angle': convert_rotation_vector,
    'matrix': convert_matrix,
}
