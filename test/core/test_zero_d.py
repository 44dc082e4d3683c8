"""
Hold every public entry point of the core to one rule for 0-d numpy arrays.

``np.squeeze`` and ``a[..., 0]`` return 0-d arrays; one of integer or floating dtype is a
number wherever the core takes one, and gives the result of the same float. A 0-d array of
bool, complex, str or object dtype is not: each entry point that validates its input
(:mod:`rot_convert.core.validation`, the one rule) raises ``RotationError('shape')``. The
entry points that document that they take checked input (the algebra after a ``check_*``)
are held to the first half only. The table below must name every public callable of
``rot_convert.core`` and ``rot_convert.core.batch``, so that a new one is classified here.
"""

import numpy as np
import pytest
from rot_convert import core
from rot_convert.core import batch
from rot_convert.core import stream
from rot_convert.core.errors import RotationError
from rot_convert.core.frames import frame_correction

I3 = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
Q1 = (1.0, 0.0, 0.0, 0.0)


def _matrix(x) -> tuple:
    """Return the identity with ``x`` (a 1) as its first entry."""
    return ((x, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))


def _stream(kind: str, value):
    return stream.OrientationStream(kind).convert(value).quaternion


#: Entry points that validate the numbers they take: name -> call with ``x`` (a 1) in it.
VALIDATING = {
    'check_quaternion': lambda x: core.check_quaternion((x, 0.0, 0.0, 0.0)),
    'check_euler': lambda x: core.check_euler((x, 0.0, 0.0)),
    'check_rotation_vector': lambda x: core.check_rotation_vector((0.0, x, 0.0)),
    'check_matrix': lambda x: core.check_matrix(_matrix(x)),
    'quaternion_from_euler': lambda x: core.quaternion_from_euler((x, 0.0, 0.0), 'ZYX'),
    'matrix_from_euler': lambda x: core.matrix_from_euler((0.0, x, 0.0)),
    'unwrap_euler': lambda x: core.unwrap_euler((x, 0.0, 0.0), (0.0, 0.0, 0.0)),
    'unwrap_euler previous': lambda x: core.unwrap_euler((0.0, 0.0, 0.0), (x, 0.0, 0.0)),
    'quaternion_from_rotation_vector': lambda x: core.quaternion_from_rotation_vector(
        (x, 0.0, 0.0)),
    'matrix_from_rotation_vector': lambda x: core.matrix_from_rotation_vector((0.0, 0.0, x)),
    'quaternion_from_axis_angle': lambda x: core.quaternion_from_axis_angle((0.0, x, 0.0), 1.0),
    'quaternion_from_axis_angle angle': lambda x: core.quaternion_from_axis_angle(
        (0.0, 1.0, 0.0), x),
    'matrix_from_axis_angle': lambda x: core.matrix_from_axis_angle((x, 0.0, 0.0), 0.5),
    'apply_sign_policy previous': lambda x: core.apply_sign_policy(
        (0.0, -1.0, 0.0, 0.0), 'continuous', (0.0, x, 0.0, 0.0)),
    'convert_quaternion': lambda x: core.convert_quaternion((0.0, 0.0, x, 0.0)).quaternion,
    'convert_euler': lambda x: core.convert_euler((0.0, 0.0, x)).quaternion,
    'convert_rotation_vector': lambda x: core.convert_rotation_vector((x, 0.0, 0.0)).quaternion,
    'convert_matrix': lambda x: core.convert_matrix(_matrix(x)).quaternion,
    'OrientationStream.convert': lambda x: _stream('euler', (x, 0.0, 0.0)),
    'batch.convert_quaternions': lambda x: batch.convert_quaternions(
        [(x, 0.0, 0.0, 0.0)]).quaternion.tolist(),
    'batch.convert_eulers': lambda x: batch.convert_eulers([(0.0, x, 0.0)]).quaternion.tolist(),
    'batch.convert_rotation_vectors': lambda x: batch.convert_rotation_vectors(
        [[0.0, 0.0, x]]).quaternion.tolist(),
    'batch.convert_matrices': lambda x: batch.convert_matrices(
        [_matrix(x)]).quaternion.tolist(),
    'batch.apply_sign_policy previous': lambda x: batch.apply_sign_policy(
        [(0.0, -1.0, 0.0, 0.0)], 'continuous', [(0.0, x, 0.0, 0.0)]).tolist(),
    'batch.output_quaternions_from_input': lambda x: batch.output_quaternions_from_input(
        frame_correction('ned', 'frd'), [(x, 0.0, 0.0, 0.0)]).tolist(),
    'batch.output_positions_from_input': lambda x: batch.output_positions_from_input(
        frame_correction('ned', 'frd'), [(x, 0.0, 0.0)]).tolist(),
    'OrientationStream.convert_array': lambda x: stream.OrientationStream(
        'quaternion').convert_array([(x, 0.0, 0.0, 0.0)]).quaternion.tolist(),
    'check_rotation_covariance': lambda x: core.check_rotation_covariance(
        (x, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)),
    'check_angular_velocity': lambda x: core.check_angular_velocity((0.0, x, 0.0)),
    'covariance_state': lambda x: [core.covariance_state((x,) + (0.0,) * 8) == 'usable'],
    'euler_jacobian': lambda x: core.euler_jacobian((0.0, x, 0.0, 0.0)).values,
    'euler_covariance_from_rotation_covariance': lambda x: (
        core.euler_covariance_from_rotation_covariance(
            (0.0, 0.0, x, 0.0), (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)).values),
    'euler_covariance_from_rotation_covariance covariance': lambda x: (
        core.euler_covariance_from_rotation_covariance(
            Q1, (1.0, 0.0, 0.0, 0.0, x, 0.0, 0.0, 0.0, 1.0)).values),
    'euler_rates_from_angular_velocity': lambda x: core.euler_rates_from_angular_velocity(
        (x, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0)).values,
    'euler_rates_from_angular_velocity omega': lambda x: (
        core.euler_rates_from_angular_velocity(Q1, (0.0, 0.0, x)).values),
    'batch.euler_jacobians': lambda x: batch.euler_jacobians([(0.0, x, 0.0, 0.0)]).values,
    'batch.euler_covariances_from_rotation_covariances': lambda x: (
        batch.euler_covariances_from_rotation_covariances(
            [(0.0, 0.0, x, 0.0)], [(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)]).values),
    'batch.euler_rates_from_angular_velocities': lambda x: (
        batch.euler_rates_from_angular_velocities([Q1], [(0.0, 0.0, x)]).values),
}

#: Entry points documented to take checked input (or no number): name -> call, or None.
CHECKED_INPUT = {
    'quaternion_multiply': lambda x: core.quaternion_multiply((x, 0.0, 0.0, 0.0), Q1),
    'quaternion_conjugate': lambda x: core.quaternion_conjugate((x, 0.0, 0.0, 0.0)),
    'quaternion_norm': lambda x: core.quaternion_norm((x, 0.0, 0.0, 0.0)),
    'quaternion_inverse': lambda x: core.quaternion_inverse((x, 0.0, 0.0, 0.0)),
    'left_compound_matrix': lambda x: core.left_compound_matrix((x, 0.0, 0.0, 0.0)),
    'right_compound_matrix': lambda x: core.right_compound_matrix((x, 0.0, 0.0, 0.0)),
    'rotate_vector': lambda x: core.rotate_vector(Q1, (x, 0.0, 0.0)),
    'matrix_from_quaternion': lambda x: core.matrix_from_quaternion((x, 0.0, 0.0, 0.0)),
    'quaternion_from_matrix': lambda x: core.quaternion_from_matrix(_matrix(x)),
    'euler_from_quaternion': lambda x: core.euler_from_quaternion((x, 0.0, 0.0, 0.0)),
    'euler_from_quaternion_with_margin': lambda x: core.euler_from_quaternion_with_margin(
        (x, 0.0, 0.0, 0.0)),
    'euler_from_matrix': lambda x: core.euler_from_matrix(_matrix(x)),
    'euler_from_matrix_with_margin': lambda x: core.euler_from_matrix_with_margin(_matrix(x)),
    'axis_angle_from_quaternion': lambda x: core.axis_angle_from_quaternion((x, 0.0, 0.0, 0.0)),
    'rotation_vector_from_quaternion': lambda x: core.rotation_vector_from_quaternion(
        (x, 0.0, 0.0, 0.0)),
    'axis_angle_from_matrix': lambda x: core.axis_angle_from_matrix(_matrix(x)),
    'rotation_vector_from_matrix': lambda x: core.rotation_vector_from_matrix(_matrix(x)),
    'hat': lambda x: core.hat((x, 0.0, 0.0)),
    'vee': lambda x: core.vee(((0.0, -1.0, 0.0), (x, 0.0, 0.0), (0.0, 0.0, 0.0))),
    'determinant': lambda x: core.determinant(_matrix(x)),
    'orthonormality_error': lambda x: core.orthonormality_error(_matrix(x)),
    'nearest_rotation': lambda x: core.nearest_rotation(_matrix(x)),
    'matrix_from_row_major': lambda x: core.matrix_from_row_major(
        [x, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]),
    'Thresholds': lambda x: core.Thresholds(norm_tolerance=x).norm_tolerance,
    # No number taken: names, results and the error type.
    'parse_sequence': None, 'Conversion': None, 'Level': None, 'Quaternion': None,
    'RotationError': None, 'SingularityReport': None, 'BatchConversion': None,
    'EulerResult': None, 'euler_stddev_from_euler_covariance': None,
    'batch.BatchEulerResult': None, 'batch.euler_stddevs_from_euler_covariances': None,
}

ACCEPTED = {'0-d float': np.array(1.0), '0-d float32': np.array(1.0, dtype=np.float32),
            '0-d int': np.array(1)}
REFUSED = {'0-d bool': np.array(True), '0-d complex': np.array(1.0 + 0.0j),
           '0-d str': np.array('1.0'), '0-d object': np.array(1.0, dtype=object)}


def _public_callables() -> set:
    names = {name for name in core.__all__ if callable(getattr(core, name))}
    names |= {f'batch.{name}' for name in batch.__all__ if callable(getattr(batch, name))}
    return names


def _entry(name: str) -> str:
    """Return the public name a table key is about ('check_euler previous' -> 'check_euler')."""
    head = name.split(' ')[0].split('.')
    if head[0] == 'OrientationStream':
        return 'OrientationStream'
    return '.'.join(head[:2]) if head[0] == 'batch' else head[0]


def test_the_tables_name_every_public_callable() -> None:
    named = {_entry(name) for name in (*VALIDATING, *CHECKED_INPUT)}
    named = {f'batch.{n}' if n == 'BatchConversion' else n for n in named}
    missing = _public_callables() - named
    assert not missing, f'classify in test/core/test_zero_d.py: {sorted(missing)}'
    assert 'OrientationStream' in named


def _flat(value) -> list:
    """Return the numbers of a (nested) result as floats."""
    if isinstance(value, (tuple, list)) or isinstance(value, np.ndarray) and value.ndim:
        return [number for item in value for number in _flat(item)]
    if hasattr(value, 'margin'):    # a SingularityReport-like result has no numbers to match
        return []
    return [float(value)]


def _same(got, expected) -> None:
    assert _flat(got) == _flat(expected), (got, expected)


TAKING_NUMBERS = {**VALIDATING, **{k: v for k, v in CHECKED_INPUT.items() if v is not None}}


@pytest.mark.parametrize('form', sorted(ACCEPTED))
@pytest.mark.parametrize('name', sorted(TAKING_NUMBERS))
def test_a_0d_real_array_is_the_number_it_holds(name, form) -> None:
    call = TAKING_NUMBERS[name]
    _same(call(ACCEPTED[form]), call(1.0))


@pytest.mark.parametrize('form', sorted(REFUSED))
@pytest.mark.parametrize('name', sorted(VALIDATING))
def test_a_0d_array_of_another_dtype_is_a_shape_error(name, form) -> None:
    with pytest.raises(RotationError) as raised:
        VALIDATING[name](REFUSED[form])
    assert raised.value.reason == 'shape'
    assert 'not a real number' in str(raised.value) or 'not numbers' in str(raised.value)


@pytest.mark.parametrize('name', sorted(VALIDATING))
def test_bools_stay_refused(name) -> None:
    for value in (True, np.bool_(True)):
        with pytest.raises(RotationError) as raised:
            VALIDATING[name](value)
        assert raised.value.reason == 'shape'


def test_squeezed_values_convert_like_floats() -> None:
    column = np.array([[0.5], [0.0], [0.0]])
    angles = tuple(np.squeeze(column[i]) for i in range(3))
    assert core.quaternion_from_euler(angles) == core.quaternion_from_euler((0.5, 0.0, 0.0))
    rows = np.array([[0.5, 0.0, 0.0], [0.1, 0.2, 0.3]])
    nested = [[rows[i, ..., j] for j in range(3)] for i in range(2)]
    assert np.array_equal(batch.convert_eulers(nested).quaternion,
                          batch.convert_eulers(rows).quaternion)
