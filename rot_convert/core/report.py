"""
The singularity report that every conversion returns.

A :class:`SingularityReport` is a small immutable value. It carries

* ``gimbal_margin``: radians between the middle Euler angle and its singular value
  (pi/2 - |beta| for Tait-Bryan sequences, min(beta, pi - beta) for proper Euler ones);
* ``at_gimbal_lock``: the split between first and third angle is undetermined in floating
  point, so the third angle was set to 0 and the first carries the combined angle;
* ``axis_angle_margin_zero`` and ``axis_angle_margin_pi``: the rotation angle theta and
  pi - theta (the axis is undefined at 0 and its sign ambiguous at pi);
* ``norm_error``: | ||q|| - 1 | of an input quaternion (0 for other inputs);
* ``orthonormality_error`` and ``determinant``: ||R^T R - I||_F and det R of an input
  matrix (0 and 1 for other inputs);
* ``normalised`` and ``projected``: whether the input was repaired;
* ``level``: :class:`Level` OK, WARN or ERROR, from the :class:`Thresholds` passed.

Levels: near or at gimbal lock, near theta = pi, a normalised quaternion or a projected
matrix are WARN. Near theta = 0 the rotation vector is still well defined, so the report
says so in ``messages`` but stays OK. ERROR is for input that was rejected; the core raises
:class:`~rot_convert.core.errors.RotationError` for it, and the node and the command line
turn that into an ERROR report of their own.
"""

from dataclasses import dataclass
from enum import IntEnum
import math
from typing import NamedTuple

#: The margin at or below which the first/third split is undetermined in floating point.
GIMBAL_LOCK_EPS = 4.0 * 2.0 ** -52


class Level(IntEnum):
    """Report level, numerically equal to diagnostic_msgs/DiagnosticStatus levels."""

    OK = 0
    WARN = 1
    ERROR = 2


#: The name of each level, by number; 3 is DiagnosticStatus STALE (``/diagnostics`` only).
LEVEL_NAMES = ('OK', 'WARN', 'ERROR', 'STALE')

#: The default of both warning margins, in degrees (the node's ``*_warn_margin_deg``).
WARN_MARGIN_DEG = 1.0


@dataclass(frozen=True, slots=True)
class Thresholds:
    """
    Limits that decide when a conversion warns or rejects its input.

    Margins are in radians. Defaults: 1 degree for both margins, 1e-6 norm and
    orthonormality tolerance (repair and WARN above it), 0.1 maximum error (reject above).
    """

    gimbal_warn_margin: float = math.radians(WARN_MARGIN_DEG)
    axis_angle_warn_margin: float = math.radians(WARN_MARGIN_DEG)
    norm_tolerance: float = 1e-6
    max_norm_error: float = 0.1
    orthonormality_tolerance: float = 1e-6
    max_orthonormality_error: float = 0.1


DEFAULT_THRESHOLDS = Thresholds()

# Per-conversion fast paths: build the named tuple without its Python-level __new__.
_new = tuple.__new__
_OK = Level.OK
_WARN = Level.WARN


class SingularityReport(NamedTuple):
    """How close a conversion came to a singularity, and what was repaired (immutable)."""

    level: Level
    messages: tuple
    sequence: str
    gimbal_margin: float
    at_gimbal_lock: bool
    near_gimbal_lock: bool
    axis_angle_margin_zero: float
    axis_angle_margin_pi: float
    near_zero: bool
    near_pi: bool
    norm_error: float = 0.0
    normalised: bool = False
    orthonormality_error: float = 0.0
    determinant: float = 1.0
    projected: bool = False

    def as_dict(self) -> dict:
        """Return the report as plain JSON-ready values."""
        return {
            'level': self.level.name,
            'messages': list(self.messages),
            'sequence': self.sequence,
            'gimbal_margin': self.gimbal_margin,
            'at_gimbal_lock': self.at_gimbal_lock,
            'near_gimbal_lock': self.near_gimbal_lock,
            'axis_angle_margin_zero': self.axis_angle_margin_zero,
            'axis_angle_margin_pi': self.axis_angle_margin_pi,
            'near_zero': self.near_zero,
            'near_pi': self.near_pi,
            'norm_error': self.norm_error,
            'normalised': self.normalised,
            'orthonormality_error': self.orthonormality_error,
            'determinant': self.determinant,
            'projected': self.projected,
        }


def warn_rules(
    gimbal_margin,
    at_gimbal_lock,
    margin_pi,
    norm_error,
    orthonormality_error,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> tuple:
    """
    Return ``(near_lock, near_pi, normalised, projected)``: the rules that make a report WARN.

    The one statement of the level rules, for :func:`make_report` (floats and bools) and for
    the batch path's levels (numpy arrays, element-wise; a NaN figure breaks no rule). A
    conversion is WARN if any rule holds and OK otherwise (near theta = 0 alone stays OK);
    ERROR is for rejected input, which the scalar path raises and the batch path masks.

    :param gimbal_margin: radians from the middle angle to its singular value.
    :param at_gimbal_lock: whether the lock rule was applied (bool, or a bool array).
    :param margin_pi: pi - theta.
    :param norm_error: | ||q|| - 1 | of an input quaternion.
    :param orthonormality_error: ||R^T R - I||_F of an input matrix.
    :param thresholds: the limits.
    """
    return (
        at_gimbal_lock | (gimbal_margin < thresholds.gimbal_warn_margin),
        margin_pi < thresholds.axis_angle_warn_margin,
        norm_error > thresholds.norm_tolerance,
        orthonormality_error > thresholds.orthonormality_tolerance,
    )


def make_report(
    sequence: str,
    gimbal_margin: float,
    at_gimbal_lock: bool,
    angle: float,
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
    norm_error: float = 0.0,
    orthonormality_error: float = 0.0,
    determinant: float = 1.0,
) -> SingularityReport:
    """
    Build the report of one conversion from its figures.

    :param sequence: canonical Euler sequence of the Euler output.
    :param gimbal_margin: radians from the middle angle to its singular value.
    :param at_gimbal_lock: whether the lock rule (third angle = 0) was applied.
    :param angle: rotation angle theta in [0, pi].
    :param thresholds: the limits that set the level.
    :param norm_error: | ||q|| - 1 | of an input quaternion.
    :param orthonormality_error: ||R^T R - I||_F of an input matrix.
    :param determinant: det R of an input matrix.
    """
    margin_pi = math.pi - angle
    near_lock, near_pi, normalised, projected = warn_rules(
        gimbal_margin, at_gimbal_lock, margin_pi, norm_error, orthonormality_error, thresholds)
    near_zero = angle < thresholds.axis_angle_warn_margin
    if not (near_lock or near_zero or near_pi or normalised or projected):
        return _new(SingularityReport, (
            _OK, (), sequence, gimbal_margin, False, False, angle, margin_pi,
            False, False, norm_error, False, orthonormality_error, determinant, False))
    messages = []
    if at_gimbal_lock:
        messages.append(
            f'gimbal lock of {sequence}: third angle set to 0, '
            'first angle carries the combined rotation')
    elif near_lock:
        messages.append(
            f'near gimbal lock of {sequence}: middle angle '
            f'{math.degrees(gimbal_margin):.3g} deg from its singular value')
    if near_pi:
        messages.append(
            f'axis sign ambiguous near angle pi ({margin_pi:.3g} rad from pi): '
            'the rotation vector may flip sign between messages')
    if near_zero:
        messages.append(
            f'axis undefined near angle 0 (angle {angle:.3g} rad): '
            'the rotation vector stays well defined')
    if normalised:
        messages.append(f'quaternion normalised (norm error {norm_error:.3g})')
    if projected:
        messages.append(
            'matrix projected to the nearest rotation '
            f'(orthonormality error {orthonormality_error:.3g})')
    level = _WARN if (near_lock or near_pi or normalised or projected) else _OK
    return _new(SingularityReport, (
        level, tuple(messages), sequence, gimbal_margin, at_gimbal_lock, near_lock, angle,
        margin_pi, near_zero, near_pi, norm_error, normalised, orthonormality_error,
        determinant, projected))
