"""
Tests of :mod:`rot_convert.core.convention`: the settings line and quaternions in ROS order.

The core's own rejections of quaternions given w, x, y, z are rewritten as a ROS user gave
them, x, y, z, w; the reason code stays, and a message about something else is kept.
"""

import pytest
from rot_convert.core.convention import describe_convention
from rot_convert.core.convention import in_ros_order
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.stream import StreamOptions


@pytest.mark.parametrize('options, expected', [
    (StreamOptions(), 'euler xyz (extrinsic) in rad, quaternion sign keep, unwrap False'),
    (StreamOptions(sequence='ZYX', sign='continuous', unwrap=True, angle_unit='deg'),
     'euler ZYX (intrinsic) in deg, quaternion sign continuous, unwrap True'),
])
def test_describe_convention(options: StreamOptions, expected: str) -> None:
    assert describe_convention(options) == expected


@pytest.mark.parametrize('xyzw, expected, reason', [
    ((0.0, 0.0, 0.0, 1.0e-13), 'expected a quaternion (x, y, z, w) of non-zero norm, got '
     '(0.0, 0.0, 0.0, 1e-13) of norm 1e-13 (below 1e-12)', 'zero_norm'),
    ((float('nan'), 0.0, 0.0, 1.0), 'expected a quaternion of 4 finite numbers (x, y, z, w), '
     'got (nan, 0.0, 0.0, 1.0)', 'non_finite'),
    ((0.0, 0.0, 0.0, 2.0), 'expected a unit quaternion (x, y, z, w) (| ||q|| - 1 | <= 0.1), '
     'got (0.0, 0.0, 0.0, 2.0) of norm 2.0', 'norm_error'),
])
def test_a_rejected_quaternion_is_written_as_given(
        xyzw: tuple, expected: str, reason: str) -> None:
    wxyz = quaternion_from_xyzw(xyzw)
    with pytest.raises(RotationError) as raised:
        convert_quaternion(wxyz)
    error = in_ros_order(raised.value, wxyz)
    assert str(error) != str(raised.value), 'the core wrote it w, x, y, z'
    assert str(error).startswith(expected), str(error)
    assert error.reason == reason


def test_an_error_without_the_quaternion_keeps_its_numbers() -> None:
    error = RotationError('expected a sequence, got 7', 'shape')
    assert str(in_ros_order(error, (1.0, 0.0, 0.0, 0.0))) == 'expected a sequence, got 7'
    assert in_ros_order(error, ('a', 'b')) is error     # not four numbers: as it was
