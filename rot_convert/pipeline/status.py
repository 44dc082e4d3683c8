"""
What a singularity or rejection status says: its level, message and key/values, ROS-free.

The ``converter`` node wraps these in diagnostic_msgs/DiagnosticStatus on ``~/singularity``
(see :mod:`rot_convert.node.messages`), and the conversion of a recorded bag writes the same
statuses, so a live topic and its recording report the same words and figures.
"""

from typing import Any, List, NamedTuple, Optional, Tuple

from rot_convert.cdr.inputs import frame_ids
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.core.convention import in_ros_order
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import describe_correction
from rot_convert.core.frames import FrameCorrection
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

    The message joins the report's messages; the values carry the report's figures as
    ``repr`` strings that round-trip, angles in radians (keys ending in ``_rad``).
    """
    return StatusFields(report.level, '; '.join(report.messages) or report.level.name.lower(), [
        ('input_type', input_type),
        ('sequence', report.sequence),
        ('gimbal_margin_rad', repr(report.gimbal_margin)),
        ('near_gimbal_lock', str(report.near_gimbal_lock)),
        ('at_gimbal_lock', str(report.at_gimbal_lock)),
        ('axis_angle_margin_zero_rad', repr(report.axis_angle_margin_zero)),
        ('axis_angle_margin_pi_rad', repr(report.axis_angle_margin_pi)),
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


class ElementStatus(NamedTuple):
    """What one element of an array conversion reports, when it reports anything."""

    index: int
    fields: Optional[StatusFields]    # None: its report is OK (it notes an angle near 0)
    message: str                      # the report's messages, or the rejection text


def element_statuses(
    conversion: Any, input_type: str, counters: Any = None, inputs_wxyz: Any = None,
) -> List[ElementStatus]:
    """
    Return what each element of a batch conversion reports, in index order.

    Only the elements whose level is not OK or whose angle is near 0 cost Python work. With
    ``counters`` (anything with ``reject(reason)``, ``record(report)`` and ``converted``),
    every element is counted: rejected by reason, or converted with its report's figures.
    With the (N, 4) ``inputs_wxyz``, a rejected quaternion is written x, y, z, w.
    """
    import numpy as np
    valid = conversion.valid
    noted = (conversion.level != int(Level.OK)) | (
        valid & (conversion.angle < conversion.thresholds.axis_angle_warn_margin))
    found = []
    for index in np.flatnonzero(noted).tolist():
        if not valid[index]:
            error = RotationError(str(conversion.errors[index]), str(conversion.reasons[index]))
            if inputs_wxyz is not None:
                error = in_ros_order(error, inputs_wxyz[index])
            if counters is not None:
                counters.reject(error.reason)
            fields = rejection_fields(error, input_type)
            found.append(ElementStatus(index, fields, fields.message))
            continue
        report = conversion.report(index)
        if counters is not None:
            counters.record(report)
        fields = singularity_fields(report, input_type) if report.level != Level.OK else None
        found.append(ElementStatus(index, fields, '; '.join(report.messages)))
    if counters is not None:
        counters.converted += int(np.count_nonzero(valid & ~noted))
    return found


def describe_frames(correction: FrameCorrection, input_type: Optional[str] = None,
                    output_frame_id: str = '', output_world_frame_id: str = '') -> str:
    """
    Say in words what the frame step does to an input's outputs, and which ids they carry.

    The correction (:func:`rot_convert.core.frames.describe_correction`), then the frame ids
    that replace the input's, where REP 105 puts them for ``input_type``
    (:func:`rot_convert.cdr.inputs.frame_ids`): ``input NED/FRD, mounting rpy (0, 0, 0) deg ->
    output ENU/FLU; header frame_id odom, child_frame_id base_link``. With no ``input_type``
    (a bag of several types) the ids are named by frame: ``world frame_id odom, body
    frame_id base_link``. Nothing is added for ids that are the input's.
    """
    if input_type is None:
        ids = ([f'world frame_id {output_world_frame_id}'] if output_world_frame_id else []) + (
            [f'body frame_id {output_frame_id}'] if output_frame_id else [])
    else:
        header_id, child_id = frame_ids(input_type, output_frame_id, output_world_frame_id)
        layout = LAYOUTS.get('transform' if input_type == 'tf' else input_type)
        ids = [f'header frame_id {header_id}'] if header_id else []
        if child_id and layout is not None and layout.child_frame:
            ids.append(f'child_frame_id {child_id}')
    words = describe_correction(correction)
    return f'{words}; {", ".join(ids)}' if ids else words
