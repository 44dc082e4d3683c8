"""
Hold the ``tuple.__new__`` fast builders of the core's named tuples to their fields.

:class:`~rot_convert.core.convert.Conversion`,
:class:`~rot_convert.core.report.SingularityReport` and
:class:`~rot_convert.core.quaternion.Quaternion` are built on the per-message path with
``tuple.__new__(cls, values)``, which skips the keyword constructor and so would not notice a
field added to the class. Every builder is reached here through the real code path, and its
result must have one value per field and equal the keyword constructor's.
"""

import math

import pytest
from rot_convert.core import axis_angle
from rot_convert.core import convert
from rot_convert.core import euler
from rot_convert.core import quaternion
from rot_convert.core.convert import Conversion
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.report import make_report
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds

S = math.sqrt(0.5)
NOISY = ((1.0, 1e-4, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def assert_complete(value, cls) -> None:
    """Assert ``value`` is a full ``cls``: one value per field, as the keyword constructor."""
    assert type(value) is cls
    assert len(tuple(value)) == len(cls._fields), (cls.__name__, value)
    assert cls(**{name: getattr(value, name) for name in cls._fields}) == value


CONVERSIONS = {
    'quaternion': lambda: convert.convert_quaternion((1.0, 0.0, 0.0, 0.0)),
    'quaternion, normalised': lambda: convert.convert_quaternion((1.01, 0.0, 0.0, 0.0)),
    'euler at lock': lambda: convert.convert_euler((0.1, math.pi / 2, 0.2)),
    'rotation vector': lambda: convert.convert_rotation_vector((0.1, 0.2, 0.3)),
    'matrix, projected': lambda: convert.convert_matrix(NOISY),
    'continuous': lambda: convert.convert_quaternion(
        (0.0, 1.0, 0.0, 0.0), sign='continuous', previous=(0.0, -1.0, 0.0, 0.0)),
}


@pytest.mark.parametrize('name', sorted(CONVERSIONS))
def test_conversion_builder_fills_every_field(name) -> None:
    conversion = CONVERSIONS[name]()
    assert_complete(conversion, Conversion)
    assert_complete(conversion.report, SingularityReport)
    assert_complete(conversion.quaternion, Quaternion)


REPORTS = {
    'ok (fast path)': lambda: make_report('xyz', 1.0, False, 1.0),
    'near zero': lambda: make_report('xyz', 1.0, False, 1e-9),
    'at lock': lambda: make_report('ZYX', 0.0, True, 1.0),
    'near pi, normalised, projected': lambda: make_report(
        'xyx', 1.0, False, math.pi - 1e-9, Thresholds(), 1e-3, 1e-3, 1.0),
}


@pytest.mark.parametrize('name', sorted(REPORTS))
def test_report_builders_fill_every_field(name) -> None:
    assert_complete(REPORTS[name](), SingularityReport)


QUATERNIONS = {
    'check_quaternion, fast path': lambda: quaternion.check_quaternion((1.0, 0.0, 0.0, 0.0))[0],
    'check_quaternion, slow path': lambda: quaternion.check_quaternion((1, 0, 0, 0))[0],
    'quaternion_multiply': lambda: quaternion.quaternion_multiply((S, S, 0, 0), (S, 0, S, 0)),
    'quaternion_conjugate': lambda: quaternion.quaternion_conjugate((S, S, 0.0, 0.0)),
    'quaternion_inverse': lambda: quaternion.quaternion_inverse((2.0, 0.0, 0.0, 0.0)),
    'quaternion_from_matrix': lambda: quaternion.quaternion_from_matrix(NOISY),
    'apply_sign_policy keep': lambda: quaternion.apply_sign_policy((0.0, 1.0, 0, 0), 'keep'),
    'apply_sign_policy positive_w': lambda: quaternion.apply_sign_policy(
        (-1.0, 0.0, 0.0, 0.0), 'positive_w'),
    'apply_sign_policy continuous': lambda: quaternion.apply_sign_policy(
        (1.0, 0.0, 0.0, 0.0), 'continuous', (-1.0, 0.0, 0.0, 0.0)),
    'quaternion_from_rotation_vector, series': lambda:
        axis_angle.quaternion_from_rotation_vector((1e-4, 0.0, 0.0)),
    'quaternion_from_rotation_vector': lambda:
        axis_angle.quaternion_from_rotation_vector((1.0, 2.0, 0.0)),
    'quaternion_from_axis_angle': lambda:
        axis_angle.quaternion_from_axis_angle((0.0, 0.0, 2.0), 1.0),
    'quaternion_from_euler': lambda: euler.quaternion_from_euler((0.1, 0.2, 0.3), 'zyz'),
}


@pytest.mark.parametrize('name', sorted(QUATERNIONS))
def test_quaternion_builders_fill_every_field(name) -> None:
    assert_complete(QUATERNIONS[name](), Quaternion)


def test_assert_complete_catches_a_short_tuple() -> None:
    """A builder that misses a field is caught (the named tuple's getters would not)."""
    short = tuple.__new__(Quaternion, (1.0, 0.0, 0.0))
    with pytest.raises(AssertionError):
        assert_complete(short, Quaternion)
