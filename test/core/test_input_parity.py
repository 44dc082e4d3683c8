"""
Hold the scalar and the batch path to the same accept / reject decision on odd element types.

The rule (``docs/conventions.md``, :mod:`rot_convert.core.validation`): ints, floats, numpy
integer and floating scalars and 0-d arrays of those dtypes are numbers; bools (``numpy.bool_``
too), strings (numeric or not), None, complex numbers, 0-d arrays of other dtypes and sequences
where a number belongs are a ``'shape'`` error, checked before any value. For one row, the
scalar converter and the batch converter on an array of that one row accept it or reject it
with the same reason code.
"""

import math

from hypothesis import given
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import batch
from rot_convert.core import convert
from rot_convert.core import euler
from rot_convert.core.errors import RotationError

KINDS = ('quaternion', 'euler', 'axis_angle', 'matrix')
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, database=None)

#: Rows of plain floats, good and bad, per kind (a matrix as 9 values, row major).
BASES = {
    'quaternion': [(1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0), (0.5, 0.5, 0.5, 0.5),
                   (0.0, 1.0, 1.0, 0.0), (0.0, 0.0, 0.0, 0.0), (math.nan, 0.0, 0.0, 1.0)],
    'euler': [(0.0, 0.0, 0.0), (1.0, -1.0, 2.0), (0.5, 1.5, -3.0), (0.0, math.inf, 0.0)],
    'axis_angle': [(0.0, 0.0, 0.0), (1.0, 0.0, -1.0), (0.5, 2.0, 3.0), (math.nan, 0.0, 0.0)],
    'matrix': [(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
               (0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0),
               (-1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
               (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, math.nan),
               (1.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)],
}


def _integral(value: float) -> bool:
    return math.isfinite(value) and value == int(value)


#: How one element is given: the same value in another type (or a wrong type).
FORMS = {
    'float': lambda v: v,
    'int': lambda v: int(v) if _integral(v) else v,
    'bool': bool,
    'numeric string': repr,
    'np.float32': np.float32,
    'np.float64': np.float64,
    'np.int64': lambda v: np.int64(v) if _integral(v) else v,
    'np.bool_': np.bool_,
    'nested': lambda v: [v],
    'None': lambda v: None,
    'complex': complex,
    '0-d float': np.array,
    '0-d int': lambda v: np.array(int(v)) if _integral(v) else np.array(v),
    '0-d bool': lambda v: np.array(bool(v)),
    '0-d complex': lambda v: np.array(complex(v)),
    '0-d str': lambda v: np.array(repr(v)),
    '0-d object': lambda v: np.array(v, dtype=object),
}
forms = st.sampled_from(sorted(FORMS))
#: Plain floats most of the time, so that rows are accepted too.
element_forms = st.one_of(st.just('float'), st.just('float'), forms)


def nest(kind: str, values: list, container) -> object:
    """Return a row of ``kind`` from its flat values, in tuples or lists."""
    if kind == 'matrix':
        return container(container(values[3 * i:3 * i + 3]) for i in range(3))
    return container(values)


def scalar_outcome(kind: str, row) -> object:
    """Return 'ok' or the reason code of the scalar converter for one row."""
    try:
        convert.CONVERTERS[kind](row)
    except RotationError as error:
        return error.reason
    return 'ok'


def batch_outcome(kind: str, rows) -> object:
    """Return 'ok' or the reason code of the batch converter (raise mode) for the rows."""
    try:
        batch.CONVERTERS[kind](rows)
    except RotationError as error:
        return error.reason
    return 'ok'


@st.composite
def odd_rows(draw) -> tuple:
    """Draw a kind, a row of it with each element in some form, and the container type."""
    kind = draw(st.sampled_from(KINDS))
    base = draw(st.sampled_from(BASES[kind]))
    chosen = [draw(element_forms) for _ in base]
    values = [FORMS[form](value) for form, value in zip(chosen, base)]
    container = draw(st.sampled_from([tuple, list]))
    return kind, nest(kind, values, container), chosen


@SETTINGS
@given(odd_rows())
def test_scalar_and_batch_decide_alike_on_element_types(case) -> None:
    kind, row, chosen = case
    expected = scalar_outcome(kind, row)
    assert batch_outcome(kind, [row]) == expected, (kind, row)
    assert batch_outcome(kind, np.array([row], dtype=object)) == expected, (kind, row)
    wrong = set(chosen) & {'bool', 'numeric string', 'np.bool_', 'nested', 'None', 'complex',
                           '0-d bool', '0-d complex', '0-d str', '0-d object'}
    if wrong:
        assert expected == 'shape', (kind, row)


DTYPES = (np.float64, np.float32, np.int64, np.uint8, np.bool_, np.str_, np.complex128)


@SETTINGS
@given(st.sampled_from(KINDS).flatmap(
    lambda kind: st.tuples(st.just(kind), st.sampled_from(BASES[kind]))),
    st.sampled_from(DTYPES))
def test_scalar_and_batch_decide_alike_on_numpy_dtypes(case, dtype) -> None:
    kind, base = case
    finite = all(math.isfinite(v) for v in base)
    if np.issubdtype(dtype, np.integer) and not (finite and min(base) >= 0 or
                                                 dtype is np.int64 and finite):
        return   # NaN, inf or a negative value has no integer to cast to
    row = np.array(base, dtype=dtype)
    if kind == 'matrix':
        row = row.reshape(3, 3)
    expected = scalar_outcome(kind, row)
    assert batch_outcome(kind, row[np.newaxis]) == expected, (kind, row)
    if dtype in (np.bool_, np.str_, np.complex128):
        assert expected == 'shape'


@pytest.mark.parametrize('angles', [
    (True, 0.0, 0.0), (0.0, False, 0.0), (np.bool_(True), 0.0, 0.0), ('0.5', 0.0, 0.0)])
@pytest.mark.parametrize('function', [euler.quaternion_from_euler, euler.matrix_from_euler])
def test_euler_maps_reject_what_check_euler_rejects(function, angles) -> None:
    with pytest.raises(RotationError) as raised:
        euler.check_euler(angles)
    assert raised.value.reason == 'shape'
    with pytest.raises(RotationError) as raised:
        function(angles, 'xyz')
    assert raised.value.reason == 'shape'


@pytest.mark.parametrize('angles', [(1, 0, 0), (np.int64(1), np.float32(0.5), 0.0)])
def test_euler_maps_accept_ints_and_numpy_reals(angles) -> None:
    floats = tuple(float(a) for a in angles)
    assert euler.quaternion_from_euler(angles, 'ZYX') == euler.quaternion_from_euler(
        floats, 'ZYX')
    assert euler.check_euler(angles) == floats


def test_a_wrong_type_is_shape_before_a_nan_is_non_finite() -> None:
    row = (math.nan, True, 0.0, 0.0)
    assert scalar_outcome('quaternion', row) == 'shape'
    assert batch_outcome('quaternion', [row]) == 'shape'
    matrix = ((math.nan, 0.0, 0.0), (0.0, '1', 0.0), (0.0, 0.0, 1.0))
    assert scalar_outcome('matrix', matrix) == 'shape'
    assert batch_outcome('matrix', [matrix]) == 'shape'
