"""
What a singularity or rejection status says: its level, message and key/values, ROS-free.

The ``converter`` node wraps these in diagnostic_msgs/DiagnosticStatus on ``~/singularity``
(see :mod:`rot_convert.messages`), and the conversion of a recorded bag writes the same
statuses, so a live topic and its recording report the same words and figures.
"""

from typing import List, NamedTuple, Tuple

from rot_convert.core.errors import RotationError
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport


class StatusFields(NamedTuple):
    """The content of one status: level, message and (key, value) strings."""

    level: Level
    message: str
    values: List[Tuple[str, str]]


def singularity_fields(report: SingularityReport, input_type: str) -> StatusFields:
    """
    Return the status of a conversion whose report is not OK.

    The message joins the report's messages; the values carry the report's figures
    (angles in radians, as ``repr`` strings that round-trip).
    """
    return StatusFields(report.level, '; '.join(report.messages) or report.level.name.lower(), [
        ('input_type', input_type),
        ('sequence', report.sequence),
        ('gimbal_margin', repr(report.gimbal_margin)),
        ('near_gimbal_lock', str(report.near_gimbal_lock)),
        ('at_gimbal_lock', str(report.at_gimbal_lock)),
        ('axis_angle_margin_zero', repr(report.axis_angle_margin_zero)),
        ('axis_angle_margin_pi', repr(report.axis_angle_margin_pi)),
        ('near_zero', str(report.near_zero)),
        ('near_pi', str(report.near_pi)),
        ('norm_error', repr(report.norm_error)),
        ('normalised', str(report.normalised)),
        ('orthonormality_error', repr(report.orthonormality_error)),
        ('determinant', repr(report.determinant)),
        ('projected', str(report.projected)),
    ])


def rejection_fields(error: RotationError, input_type: str) -> StatusFields:
    """Return the ERROR status of an input that was rejected."""
    return StatusFields(Level.ERROR, f'input rejected ({error.reason}): {error}', [
        ('input_type', input_type), ('reason', error.reason), ('error', str(error))])
