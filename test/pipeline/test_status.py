"""
Test :mod:`rot_convert.pipeline.status`: what a singularity or rejection status says.

The statuses are built from the core's own reports and errors (no hand-made report), so
they say what the core found: the level, the text a user reads on ``~/singularity`` and
in a bag's recording, and the key/values a tool reads back (figures as ``repr`` strings
that round-trip). Quaternions in texts are written x, y, z, w, as ROS messages give them.
"""

import math
from typing import Any, Callable, Dict, List

from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import convert_matrix
from rot_convert.core import convert_quaternion
from rot_convert.core import RotationError
from rot_convert.core.batch.convert import convert_quaternions
from rot_convert.core.report import Level
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.status import element_statuses
from rot_convert.pipeline.status import rejection_fields
from rot_convert.pipeline.status import singularity_fields

S = math.sqrt(0.5)

#: The keys of a singularity status, in the order a tool reads them.
SINGULARITY_KEYS = [
    'input_type', 'sequence', 'gimbal_margin_rad', 'near_gimbal_lock', 'at_gimbal_lock',
    'axis_angle_margin_zero_rad', 'axis_angle_margin_pi_rad', 'near_zero', 'near_pi',
    'norm_error', 'normalised', 'orthonormality_error', 'determinant', 'projected']

#: Key -> the report's field it carries.
FIELD_OF = {'gimbal_margin_rad': 'gimbal_margin',
            'axis_angle_margin_zero_rad': 'axis_angle_margin_zero',
            'axis_angle_margin_pi_rad': 'axis_angle_margin_pi'}

#: Conversions the core reports as not OK: (what, how to convert, words the text has).
NOT_OK: List[Any] = [
    ('gimbal lock', lambda: convert_quaternion((S, 0.0, S, 0.0)), ['gimbal lock of xyz']),
    ('near gimbal lock', lambda: convert_quaternion(
        (math.cos(0.78), 0.0, math.sin(0.78), 0.0)), ['near gimbal lock']),
    ('normalised', lambda: convert_quaternion((0.9, 0.1, 0.2, 0.3)),
     ['quaternion normalised']),
    ('near pi', lambda: convert_quaternion((0.001, 1.0, 0.0, 0.0)), ['near angle pi']),
    ('projected', lambda: convert_matrix(((1.0, 1e-3, 0.0), (0.0, 1.0, 0.0),
                                          (0.0, 0.0, 1.0))), ['projected']),
    ('normalised and at gimbal lock', lambda: convert_quaternion((0.71, 0.0, 0.71, 0.0)),
     ['gimbal lock', 'normalised']),
]


def values(fields: Any) -> Dict[str, str]:
    """Return the key/values of a status as a dict."""
    return dict(fields.values)


@pytest.mark.parametrize('what, conversion, words', NOT_OK, ids=[c[0] for c in NOT_OK])
def test_a_singularity_status_says_what_the_report_says(
        what: str, conversion: Callable[[], Any], words: List[str]) -> None:
    report = conversion().report
    assert report.level != Level.OK, what
    fields = singularity_fields(report, 'quaternion')
    assert fields.level == report.level
    assert fields.message == '; '.join(report.messages)
    for word in words:
        assert word in fields.message, fields.message
    assert [k for k, _ in fields.values] == SINGULARITY_KEYS
    found = values(fields)
    assert found['input_type'] == 'quaternion'
    assert found['sequence'] == report.sequence
    for key in SINGULARITY_KEYS[2:]:
        field = getattr(report, FIELD_OF.get(key, key))
        if isinstance(field, bool):
            assert found[key] == str(field), key
        else:
            assert float(found[key]) == field, key     # repr round-trips exactly
    assert all(isinstance(v, str) for _, v in fields.values)


def test_two_findings_are_joined_and_a_report_without_words_names_its_level() -> None:
    report = convert_quaternion((0.71, 0.0, 0.71, 0.0)).report
    assert len(report.messages) == 2
    assert singularity_fields(report, 'imu').message == '; '.join(report.messages)
    silent = report._replace(messages=())
    assert singularity_fields(silent, 'imu').message == 'warn'
    assert singularity_fields(silent._replace(level=Level.ERROR), 'imu').message == 'error'


@pytest.mark.parametrize('q, reason', [
    ((0.0, 0.0, 0.0, 0.0), 'zero_norm'), ((2.0, 0.0, 0.0, 0.0), 'norm_error'),
    ((math.nan, 0.0, 0.0, 1.0), 'non_finite')])
def test_a_rejection_status_is_an_error_naming_reason_and_error(q: tuple, reason: str) -> None:
    with pytest.raises(RotationError) as caught:
        convert_quaternion(q)
    error = caught.value
    assert error.reason == reason
    fields = rejection_fields(error, 'pose_stamped')
    assert fields.level == Level.ERROR
    assert fields.message == f'input rejected ({reason}): {error}'
    assert fields.values == [('input_type', 'pose_stamped'), ('reason', reason),
                             ('error', str(error))]


#: One PoseArray's orientations (w, x, y, z): OK, at lock, rejected, OK, zero, normalised.
ROWS = np.array([[1.0, 0.0, 0.0, 0.0], [S, 0.0, S, 0.0], [1.5, 0.25, 0.5, 0.75],
                 [0.5, 0.5, 0.5, 0.5], [0.0, 0.0, 0.0, 0.0], [0.9, 0.1, 0.2, 0.3]])


def test_element_statuses_name_each_element_that_reports_in_index_order() -> None:
    conversion = convert_quaternions(ROWS, on_error='mask')
    found = element_statuses(conversion, 'pose_array', inputs_wxyz=ROWS)
    assert [e.index for e in found] == [0, 1, 2, 4, 5]
    note, lock, norm, zero, normalised = found
    assert note.fields is None and 'near angle 0' in note.message     # OK: a note only
    assert lock.fields.level == Level.WARN and 'gimbal lock' in lock.message
    assert values(lock.fields)['input_type'] == 'pose_array'
    for element, reason in ((norm, 'norm_error'), (zero, 'zero_norm')):
        assert element.fields.level == Level.ERROR
        assert element.message == element.fields.message
        assert element.message.startswith(f'input rejected ({reason}): ')
        assert values(element.fields)['reason'] == reason
    assert normalised.fields.level == Level.WARN
    assert normalised.fields.message == normalised.message


def test_a_rejected_quaternion_of_an_array_is_written_x_y_z_w() -> None:
    conversion = convert_quaternions(ROWS, on_error='mask')
    ros = {e.index: e.message for e in element_statuses(conversion, 'pose_array',
                                                        inputs_wxyz=ROWS)}
    core = {e.index: e.message for e in element_statuses(conversion, 'pose_array')}
    assert '(0.25, 0.5, 0.75, 1.5)' in ros[2] and '(x, y, z, w)' in ros[2], ros[2]
    assert '(1.5, 0.25, 0.5, 0.75)' not in ros[2]
    assert '(1.5, 0.25, 0.5, 0.75)' in core[2]          # the core's own order, w first
    assert ros[1] == core[1]                              # no quaternion in a singularity


def test_element_statuses_count_every_element_once() -> None:
    conversion = convert_quaternions(ROWS, on_error='mask')
    counts = Counts()
    element_statuses(conversion, 'pose_array', counts, ROWS)
    assert counts.converted == 4
    assert counts.rejected_total == 2
    assert counts.rejected['norm_error'] == counts.rejected['zero_norm'] == 1
    assert (counts.at_gimbal_lock, counts.normalised, counts.near_zero) == (1, 1, 1)
    assert counts.worst == Level.ERROR


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-2.0, 2.0)] * 4), min_size=1, max_size=12))
def test_element_statuses_agree_with_the_scalar_core(rows: List[tuple]) -> None:
    wxyz = np.array(rows, dtype=float)
    conversion = convert_quaternions(wxyz, on_error='mask')
    counts = Counts()
    found = {e.index: e for e in element_statuses(conversion, 'pose_array', counts, wxyz)}
    converted = 0
    for index, q in enumerate(rows):
        try:
            report = convert_quaternion(q).report
        except RotationError as error:
            assert found[index].fields.level == Level.ERROR
            assert values(found[index].fields)['reason'] == error.reason
            continue
        converted += 1
        if report.level != Level.OK:
            assert found[index].fields.level == report.level, (index, q)
            assert [k for k, _ in found[index].fields.values] == SINGULARITY_KEYS
        elif index in found:
            assert found[index].fields is None
    assert counts.converted == converted
    assert counts.converted + counts.rejected_total == len(rows)
