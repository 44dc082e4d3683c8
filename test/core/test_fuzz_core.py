"""
Fuzz every conversion entry point of the scalar and the batch core.

Property: an entry point either returns a correct result or raises
:class:`~rot_convert.core.errors.RotationError` with a reason from ``REASONS``; never another
exception type, and never NaN or Inf in any output. A result is held against an independent
check: the oracles of ``fuzz_strategies`` decide which inputs must convert, and the rotation a
result describes (quaternion, Euler angles, rotation vector, matrix) is rebuilt with
``scipy.spatial.transform.Rotation`` and compared with the input's rotation.

Runs are derandomised (the same examples every time) with bounded ``max_examples``, so the
file takes a few seconds; ``pytest -m long`` or ``ROT_CONVERT_FUZZ_EXAMPLES=N`` runs more.
"""

import math
import os
from typing import Any

from hypothesis import example
from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.core import convert
from rot_convert.core.errors import REASONS
from rot_convert.core.errors import RotationError
from rot_convert.core.report import Level
from scipy.spatial.transform import Rotation
from support.fuzz_strategies import all_finite
from support.fuzz_strategies import canonical_sequence
from support.fuzz_strategies import from_wxyz
from support.fuzz_strategies import gimbal_margin
from support.fuzz_strategies import matrix_inputs
from support.fuzz_strategies import matrix_oracle
from support.fuzz_strategies import nearest_rotation
from support.fuzz_strategies import orthonormality_error
from support.fuzz_strategies import quaternion_inputs
from support.fuzz_strategies import quaternion_oracle
from support.fuzz_strategies import quaternion_wxyz
from support.fuzz_strategies import rotation_distance
from support.fuzz_strategies import SEQUENCES
from support.fuzz_strategies import sequences
from support.fuzz_strategies import unit_rotations
from support.fuzz_strategies import vector_inputs
from support.fuzz_strategies import vector_oracle

EXAMPLES = int(os.environ.get('ROT_CONVERT_FUZZ_EXAMPLES', '300'))
FUZZ = settings(
    max_examples=EXAMPLES, derandomize=True, database=None, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])

SIGNS = ('keep', 'positive_w', 'continuous')
sign_options = st.one_of(
    st.sampled_from(SIGNS), st.sampled_from(SIGNS),
    st.sampled_from(('', 'KEEP', 'positive', 'w', 'continuous ', None)))
previous_options = st.one_of(
    st.none(), unit_rotations().map(quaternion_wxyz), st.just((-1.0, 0.0, 0.0, 0.0)),
    st.just((float('nan'), 0.0, 0.0, 0.0)))


def expect_error(error: RotationError, allowed: set) -> None:
    """Check that a raised error is the documented one, with an allowed reason."""
    assert type(error) is RotationError
    assert isinstance(error, ValueError)
    assert error.reason in REASONS, error.reason
    assert error.reason in allowed, (error.reason, allowed, str(error))
    assert str(error).strip(), 'a RotationError without a message'


def option_reasons(sequence, sign) -> set:
    """Return the reasons that bad options may add to an input's own."""
    reasons = set()
    if canonical_sequence(sequence) is None:
        reasons.add('sequence')
    if sign not in SIGNS:
        reasons.add('option')
    return reasons


def check_conversion(c, ref: Rotation, tol: float, sequence: str, sign: str,
                     previous) -> None:
    """Hold a :class:`Conversion` to the reference rotation, the ranges and the policies."""
    report = c.report
    report_numbers = [v for v in report.as_dict().values()
                      if isinstance(v, float) and not isinstance(v, bool)]
    assert all_finite(c.quaternion, c.euler, c.axis, c.angle, c.rotation_vector, c.matrix,
                      report_numbers), c
    # Quaternion: unit, the input rotation, the sign policy.
    q = tuple(float(v) for v in c.quaternion)
    assert abs(math.hypot(*q) - 1.0) <= 4 * 2.0 ** -52
    assert rotation_distance(from_wxyz(q), ref) <= tol
    if sign == 'positive_w':
        w, x, y, z = q
        assert w > 0.0 or (w == 0.0 and next(v for v in (x, y, z) if v != 0.0) > 0.0), q
    elif sign == 'continuous' and previous is not None and not math.isnan(previous[0]):
        assert sum(a * b for a, b in zip(q, previous)) >= 0.0, (q, previous)
    # Euler angles: canonical sequence, documented ranges, they rebuild the rotation.
    name = canonical_sequence(sequence)
    assert c.sequence == name
    a, b, g = c.euler
    assert -math.pi < a <= math.pi and -math.pi < g <= math.pi, c.euler
    if name[0].lower() == name[2].lower():
        assert 0.0 <= b <= math.pi, c.euler
    else:
        assert -math.pi / 2 <= b <= math.pi / 2, c.euler
    assert rotation_distance(Rotation.from_euler(name, [a, b, g]), ref) <= tol, c.euler
    assert abs(report.gimbal_margin - gimbal_margin(name, b)) <= 1e-12
    if report.at_gimbal_lock:
        assert g == 0.0, c.euler
        assert report.near_gimbal_lock and report.level >= Level.WARN
    # Axis-angle and rotation vector.
    axis, angle = c.axis, c.angle
    assert 0.0 <= angle <= math.pi
    assert abs(math.hypot(*axis) - 1.0) <= 4 * 2.0 ** -52, axis
    if angle == 0.0:
        assert tuple(axis) == (1.0, 0.0, 0.0)
    assert np.allclose(c.rotation_vector, np.array(axis) * angle, rtol=1e-15, atol=1e-300)
    assert rotation_distance(Rotation.from_rotvec(c.rotation_vector), ref) <= tol
    assert report.axis_angle_margin_zero == pytest.approx(angle, rel=1e-15, abs=0)
    assert report.axis_angle_margin_pi == pytest.approx(math.pi - angle, rel=1e-12, abs=1e-15)
    # Matrix.
    m = np.array(c.matrix, dtype=float)
    assert orthonormality_error(m) <= 1e-14
    assert rotation_distance(Rotation.from_matrix(m, assume_valid=True), ref) <= tol
    assert report.level in (Level.OK, Level.WARN), report
    assert all(isinstance(text, str) and text for text in report.messages)


# -- the four convert_* entry points -------------------------------------------------------

@FUZZ
@given(quaternion_inputs(), sequences, sign_options, previous_options)
def test_convert_quaternion(q, sequence, sign, previous) -> None:
    allowed, floats = quaternion_oracle(q)
    allowed = allowed | option_reasons(sequence, sign)
    try:
        c = convert.convert_quaternion(q, sequence=sequence, sign=sign, previous=previous)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed or None in allowed, f'{q!r} converted, expected {allowed}'
    ref = from_wxyz(floats)
    check_conversion(c, ref, 1e-14 * 8, sequence, sign, previous)
    n = math.hypot(*floats)
    assert c.report.norm_error == pytest.approx(abs(n - 1.0), rel=1e-9, abs=4e-16)
    if abs(n - 1.0) > 2e-6:
        assert c.report.normalised and c.report.level == Level.WARN
    elif abs(n - 1.0) < 5e-7:
        assert not c.report.normalised


@FUZZ
@given(vector_inputs(singular_middle=True), sequences, sign_options)
def test_convert_euler(angles, sequence, sign) -> None:
    allowed, floats = vector_oracle(angles)
    allowed = allowed | option_reasons(sequence, sign)
    try:
        c = convert.convert_euler(angles, sequence=sequence, sign=sign)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed, f'{angles!r} in {sequence!r} converted, expected {allowed}'
    ref = Rotation.from_euler(canonical_sequence(sequence), floats)
    # The rotation of a huge angle is only defined up to the rounding of that angle.
    tol = 1e-13 + 1e-15 * max(abs(v) for v in floats)
    check_conversion(c, ref, tol, sequence, sign, None)


@FUZZ
@given(vector_inputs(), sequences, sign_options)
def test_convert_rotation_vector(rv, sequence, sign) -> None:
    allowed, floats = vector_oracle(rv, rotation_vector=True)
    allowed = allowed | option_reasons(sequence, sign)
    try:
        c = convert.convert_rotation_vector(rv, sequence=sequence, sign=sign)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed or None in allowed, f'{rv!r} converted, expected {allowed}'
    theta = math.hypot(*floats)
    if theta < 1e15:
        ref = Rotation.from_rotvec(floats)
        check_conversion(c, ref, 1e-13 + 4e-16 * theta, sequence, sign, None)
        if theta <= math.pi * (1 - 1e-12):
            # Below pi the rotation vector comes back as given, tiny ones to full precision.
            assert np.allclose(c.rotation_vector, floats, rtol=1e-13, atol=1e-300), (
                c.rotation_vector, floats)
    else:
        # At such lengths only the axis of the rotation is defined: check that.
        check_conversion(c, from_wxyz(c.quaternion), 1e-12, sequence, sign, None)
        direction = np.array(floats) / max(abs(v) for v in floats)
        direction /= np.linalg.norm(direction)
        assert np.linalg.norm(np.cross(direction, c.axis)) <= 1e-12 or c.angle == 0.0


@FUZZ
@given(matrix_inputs(), sequences, sign_options)
def test_convert_matrix(m, sequence, sign) -> None:
    allowed, floats = matrix_oracle(m)
    allowed = allowed | option_reasons(sequence, sign)
    try:
        c = convert.convert_matrix(m, sequence=sequence, sign=sign)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed or None in allowed, f'{m!r} converted, expected {allowed}'
    err = orthonormality_error(floats)
    # Within the tolerance a matrix is used as given (no projection): it is then off the
    # nearest rotation by about its own error.
    tol = 1e-13 + 4 * err if err <= 2e-6 else 1e-11
    check_conversion(c, nearest_rotation(floats), tol, sequence, sign, None)
    report = c.report
    assert report.orthonormality_error == pytest.approx(err, rel=1e-6, abs=1e-15)
    assert report.determinant == pytest.approx(np.linalg.det(floats), rel=1e-9, abs=1e-15)
    if err > 2e-6:
        assert report.projected and report.level == Level.WARN
    elif err < 5e-7:
        assert not report.projected


# -- the validators and the per-representation functions ----------------------------------

@FUZZ
@given(quaternion_inputs(), st.sampled_from((0.1, 1e-3, 0.5)))
def test_check_quaternion(q, max_norm_error) -> None:
    from rot_convert.core.quaternion import check_quaternion
    allowed, floats = quaternion_oracle(q, max_norm_error)
    try:
        unit, err = check_quaternion(q, 1e-6, max_norm_error)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed or None in allowed, f'{q!r} accepted, expected {allowed}'
    assert all_finite(unit, err)
    assert abs(math.hypot(*unit) - 1.0) <= 4 * 2.0 ** -52
    assert rotation_distance(from_wxyz(unit), from_wxyz(floats)) <= 1e-15 * 4


@FUZZ
@given(matrix_inputs())
def test_check_matrix(m) -> None:
    from rot_convert.core.matrix import check_matrix
    allowed, floats = matrix_oracle(m)
    try:
        rotation, err, det = check_matrix(m, 1e-6, 0.1)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert not allowed or None in allowed, f'{m!r} accepted, expected {allowed}'
    assert all_finite(rotation, err, det)
    r = np.array(rotation, dtype=float)
    input_err = orthonormality_error(floats)
    assert orthonormality_error(r) <= (1e-14 if input_err > 2e-6 else 4 * input_err + 1e-14)
    assert np.linalg.det(r) > 0.0


@FUZZ
@given(vector_inputs())
def test_check_euler_and_rotation_vector(v) -> None:
    from rot_convert.core.axis_angle import check_rotation_vector
    from rot_convert.core.euler import check_euler
    allowed, floats = vector_oracle(v)
    for check in (check_euler, check_rotation_vector):
        try:
            result = check(v)
        except RotationError as error:
            expect_error(error, allowed)
            continue
        assert not allowed, f'{check.__name__}({v!r}) accepted, expected {allowed}'
        assert [float(c) for c in result] == floats


@FUZZ
@given(st.one_of(sequences, st.text(max_size=5), st.sampled_from(
    (None, 0, 3.0, b'xyz', ['x', 'y', 'z'], ('x', 'y', 'z'), 'XYZ'.lower(), 'zyx'.upper()))))
def test_parse_sequence(sequence) -> None:
    from rot_convert.core.euler import parse_sequence
    name = canonical_sequence(sequence) if isinstance(sequence, str) else None
    try:
        parsed = parse_sequence(sequence)
    except RotationError as error:
        expect_error(error, {'sequence'})
        assert name is None, f'{sequence!r} rejected'
        assert 'xyz' in str(error) and 'ZYX' in str(error), 'the message lists valid forms'
        return
    assert name is not None, f'{sequence!r} accepted as {parsed!r}'
    assert parsed.name == name


@FUZZ
@given(unit_rotations(), st.sampled_from(SEQUENCES), st.booleans())
def test_direct_functions_on_valid_edge_rotations(rotation, sequence, negate) -> None:
    """Feed unit quaternions and exact matrices at every singularity to each direct function."""
    from rot_convert.core import axis_angle
    from rot_convert.core import euler
    from rot_convert.core import quaternion
    q = quaternion_wxyz(rotation)
    if negate:
        q = tuple(-c for c in q)
    m = rotation.as_matrix()
    mt = tuple(tuple(float(v) for v in row) for row in m)
    outputs = {
        'euler_from_quaternion': euler.euler_from_quaternion(q, sequence),
        'euler_from_matrix': euler.euler_from_matrix(mt, sequence),
        'axis_angle_from_quaternion': axis_angle.axis_angle_from_quaternion(q),
        'axis_angle_from_matrix': axis_angle.axis_angle_from_matrix(mt),
        'rotation_vector_from_quaternion': axis_angle.rotation_vector_from_quaternion(q),
        'rotation_vector_from_matrix': axis_angle.rotation_vector_from_matrix(mt),
        'matrix_from_quaternion': quaternion.matrix_from_quaternion(q),
        'quaternion_from_matrix': quaternion.quaternion_from_matrix(mt),
    }
    for name, value in outputs.items():
        assert all_finite(value), (name, value)
    rebuilt = {
        'euler_from_quaternion': Rotation.from_euler(sequence, outputs['euler_from_quaternion']),
        'euler_from_matrix': Rotation.from_euler(sequence, outputs['euler_from_matrix']),
        'axis_angle_from_quaternion': Rotation.from_rotvec(
            np.array(outputs['axis_angle_from_quaternion'][0])
            * outputs['axis_angle_from_quaternion'][1]),
        'axis_angle_from_matrix': Rotation.from_rotvec(
            np.array(outputs['axis_angle_from_matrix'][0])
            * outputs['axis_angle_from_matrix'][1]),
        'rotation_vector_from_quaternion': Rotation.from_rotvec(
            outputs['rotation_vector_from_quaternion']),
        'rotation_vector_from_matrix': Rotation.from_rotvec(
            outputs['rotation_vector_from_matrix']),
        'matrix_from_quaternion': Rotation.from_matrix(outputs['matrix_from_quaternion']),
        'quaternion_from_matrix': from_wxyz(outputs['quaternion_from_matrix']),
    }
    for name, r in rebuilt.items():
        assert rotation_distance(r, rotation) <= 1e-13, (name, outputs[name])
    # And back: every representation to a quaternion and a matrix.
    rv = outputs['rotation_vector_from_quaternion']
    axis, angle = outputs['axis_angle_from_quaternion']
    angles = outputs['euler_from_quaternion']
    back = {
        'quaternion_from_rotation_vector': from_wxyz(
            axis_angle.quaternion_from_rotation_vector(rv)),
        'matrix_from_rotation_vector': Rotation.from_matrix(
            axis_angle.matrix_from_rotation_vector(rv)),
        'quaternion_from_axis_angle': from_wxyz(axis_angle.quaternion_from_axis_angle(
            axis, angle)),
        'matrix_from_axis_angle': Rotation.from_matrix(
            axis_angle.matrix_from_axis_angle(axis, angle)),
        'quaternion_from_euler': from_wxyz(euler.quaternion_from_euler(angles, sequence)),
        'matrix_from_euler': Rotation.from_matrix(euler.matrix_from_euler(angles, sequence)),
    }
    for name, r in back.items():
        assert all_finite(r.as_quat()), name
        assert rotation_distance(r, rotation) <= 1e-13, name


@FUZZ
@given(vector_inputs())
def test_rotation_vector_functions_on_any_finite_vector(rv) -> None:
    """Rotation vectors of any finite length, tiny, subnormal or huge, give finite rotations."""
    from rot_convert.core import axis_angle
    allowed, floats = vector_oracle(rv, rotation_vector=True)
    if allowed and None not in allowed:
        return
    try:
        q = axis_angle.quaternion_from_rotation_vector(floats)
        m = axis_angle.matrix_from_rotation_vector(floats)
    except RotationError as error:
        expect_error(error, allowed)
        return
    assert all_finite(q, m), (floats, q, m)
    theta = math.hypot(*floats)
    if theta < 1e15:
        ref = Rotation.from_rotvec(floats)
        assert rotation_distance(from_wxyz(q), ref) <= 1e-13 + 4e-16 * theta
        assert rotation_distance(Rotation.from_matrix(m), ref) <= 1e-13 + 4e-16 * theta


# -- the batch path -------------------------------------------------------------------------

def _float_rows(strategy, count: int):
    """Keep the draws of ``strategy`` that are ``count`` floats (NaN and Inf included)."""
    def floats(value):
        if isinstance(value, (str, bytes)) or not hasattr(value, '__len__'):
            return None
        try:
            items = list(value)
        except TypeError:
            return None
        if len(items) != count or not all(type(v) is float for v in items):
            return None
        return [float(v) for v in items]

    return strategy.map(floats).filter(lambda v: v is not None)


def _matrix_rows(value):
    """Return a drawn matrix input as 3 rows of 3 floats, or None."""
    try:
        rows = [list(row) for row in value]
    except TypeError:
        return None
    if len(rows) != 3 or any(len(row) != 3 for row in rows):
        return None
    if not all(type(v) is float for row in rows for v in row):
        return None
    return [[float(v) for v in row] for row in rows]


BATCH_KINDS = {
    # kind: (scalar converter, batch converter name, strategy of one row)
    'quaternion': (convert.convert_quaternion, 'convert_quaternions',
                   _float_rows(quaternion_inputs(), 4)),
    'euler': (convert.convert_euler, 'convert_eulers',
              _float_rows(vector_inputs(singular_middle=True), 3)),
    'axis_angle': (convert.convert_rotation_vector, 'convert_rotation_vectors',
                   _float_rows(vector_inputs(), 3)),
    'matrix': (convert.convert_matrix, 'convert_matrices',
               matrix_inputs().map(_matrix_rows).filter(lambda v: v is not None)),
}


@st.composite
def batch_cases(draw) -> tuple:
    """Draw a kind, 0 to 24 rows of it (good and bad mixed), the options and a previous."""
    kind = draw(st.sampled_from(sorted(BATCH_KINDS)))
    rows = draw(st.lists(BATCH_KINDS[kind][2], max_size=24))
    sequence = draw(st.sampled_from(SEQUENCES + ('rpy',)))
    sign = draw(st.sampled_from(SIGNS))
    # The (N, 4) output of a previous call, for 'continuous' (NaN rows: rejected there).
    previous = draw(st.one_of(st.none(), st.lists(
        st.one_of(unit_rotations().map(quaternion_wxyz), st.just((float('nan'),) * 4)),
        min_size=len(rows), max_size=len(rows))))
    return kind, rows, sequence, sign, previous


def _at_zero_norm(kind: str, row: Any, batch_reason: str, scalar_reason: str) -> bool:
    """
    Return True for a quaternion whose norm is within 2 ulp of ZERO_NORM.

    The backends compute the norm 1 ulp apart (core/batch/ says so), so at that boundary
    one may say ``zero_norm`` and the other ``norm_error``: both reject the row.
    """
    from rot_convert.core.quaternion import ZERO_NORM
    reasons = {batch_reason, scalar_reason}
    norm = math.sqrt(sum(v * v for v in row))
    return (kind == 'quaternion' and reasons == {'zero_norm', 'norm_error'}
            and abs(norm - ZERO_NORM) <= 2 * math.ulp(ZERO_NORM))


@FUZZ
@given(batch_cases())
@example(('quaternion', [[1.0205697226874797e-15, 0.0, 9.820981737176275e-13,
                          1.883670237009169e-13]], 'xyz', 'keep', None))
def test_batch_rows_agree_with_the_scalar_path(case) -> None:
    from rot_convert.core import batch
    kind, rows, sequence, sign, previous = case
    scalar, name, _ = BATCH_KINDS[kind]
    shape = (len(rows), 3, 3) if kind == 'matrix' else (len(rows), 4 if kind == 'quaternion'
                                                        else 3)
    array = np.array(rows, dtype=float).reshape(shape)
    result = getattr(batch, name)(
        array, sequence=sequence, sign=sign, on_error='mask',
        previous=None if previous is None else np.array(previous, dtype=float).reshape(-1, 4))
    assert len(result) == len(rows)
    for i, row in enumerate(rows):
        try:
            # 'continuous': row i follows row i of the previous call's output.
            c = scalar(row, sequence=sequence, sign=sign,
                       previous=None if previous is None else previous[i])
        except RotationError as error:
            assert not result.valid[i], (i, row, 'valid in batch, rejected by the scalar path')
            assert result.reasons[i] == error.reason or _at_zero_norm(
                kind, row, result.reasons[i], error.reason), (row, result.reasons[i],
                                                              error.reason)
            assert isinstance(result.errors[i], str) and result.errors[i]
            assert result.level[i] == Level.ERROR
            assert np.isnan(result.quaternion[i]).all() and np.isnan(result.euler[i]).all()
            assert np.isnan(result.rotation_vector[i]).all() and np.isnan(result.angle[i])
            with pytest.raises(RotationError):
                result.report(i)
            continue
        assert result.valid[i], (i, row, result.errors[i])
        outputs = (result.quaternion[i], result.euler[i], result.axis[i], result.angle[i],
                   result.rotation_vector[i], result.matrix[i], result.gimbal_margin[i],
                   result.norm_error[i], result.orthonormality_error[i],
                   result.determinant[i])
        assert all_finite(*outputs), (row, outputs)
        ref = from_wxyz(c.quaternion)
        assert rotation_distance(from_wxyz(result.quaternion[i]), ref) <= 1e-13
        assert np.allclose(result.quaternion[i], c.quaternion, atol=1e-13, rtol=0), row
        assert rotation_distance(Rotation.from_euler(result.sequence, result.euler[i]),
                                 Rotation.from_euler(c.sequence, c.euler)) <= 1e-12, (
            row, result.euler[i], c.euler)
        assert rotation_distance(Rotation.from_rotvec(result.rotation_vector[i]),
                                 ref) <= 1e-12
        if c.report.gimbal_margin > 1e-6:
            # Near lock the first and third angles amplify a difference of the inputs by
            # about 1 / margin; a projected matrix differs by ~1e-15 between the two paths
            # (SVD and Newton), so the angles agree to ~1e-15 / margin there.
            tol = 1e-11 if not c.report.projected else max(1e-11, 1e-14 / c.report.gimbal_margin)
            assert np.allclose(result.euler[i], c.euler, atol=tol, rtol=0) or np.allclose(
                np.abs(np.abs(result.euler[i]) - np.abs(c.euler)), 0.0, atol=tol), row
        report = result.report(i)
        assert report.level == c.report.level, (row, report, c.report)
        assert report.at_gimbal_lock == c.report.at_gimbal_lock, row


@FUZZ
@given(batch_cases())
def test_batch_raise_mode_names_the_first_bad_row(case) -> None:
    from rot_convert.core import batch
    kind, rows, sequence, sign, _ = case
    scalar, name, _ = BATCH_KINDS[kind]
    tail = (3, 3) if kind == 'matrix' else ((4,) if kind == 'quaternion' else (3,))
    array = np.array(rows, dtype=float).reshape((len(rows),) + tail)
    first_bad = None
    for i, row in enumerate(rows):
        try:
            scalar(row, sequence=sequence, sign=sign)
        except RotationError as error:
            first_bad = (i, error.reason)
            break
    try:
        result = getattr(batch, name)(array, sequence=sequence, sign=sign)
    except RotationError as error:
        expect_error(error, {first_bad[1]} if first_bad else set())
        assert str(error).startswith(f'row {first_bad[0]}:'), str(error)
        return
    assert first_bad is None, f'row {first_bad} was accepted in raise mode'
    assert result.valid.all()


WRONG_ARRAYS = (
    np.zeros((3, 5)), np.zeros(4), np.zeros((2, 4, 1)), np.zeros(()), np.zeros((0, 3)),
    np.zeros((2, 9)), np.zeros((2, 3, 4)), np.zeros((2, 4, 4)), [[1.0, 0.0], [0.0, 0.0, 1.0]],
    [['a', 'b', 'c', 'd']], 'abcd', None, 1.0, [[1j, 0.0, 0.0, 1.0]], [[{}, 0, 0, 0]],
    np.zeros((1, 1, 1, 4)),
)


BATCH_CONVERTERS = [
    ('convert_quaternions', (4,)), ('convert_eulers', (3,)),
    ('convert_rotation_vectors', (3,)), ('convert_matrices', (3, 3))]


@pytest.mark.parametrize('values', WRONG_ARRAYS, ids=[
    f'{i}-{type(v).__name__}{getattr(v, "shape", "")}' for i, v in enumerate(WRONG_ARRAYS)])
@pytest.mark.parametrize('name, tail', BATCH_CONVERTERS)
def test_batch_wrong_arrays_are_shape_errors(name, tail, values) -> None:
    from rot_convert.core import batch
    if isinstance(values, np.ndarray) and values.shape[1:] == tail:
        return   # a valid (here empty) array of this kind
    for on_error in ('raise', 'mask'):
        with pytest.raises(RotationError) as raised:
            getattr(batch, name)(values, on_error=on_error)
        expect_error(raised.value, {'shape'})


@pytest.mark.parametrize('name, tail', BATCH_CONVERTERS)
def test_batch_whole_call_errors(name, tail) -> None:
    from rot_convert.core import batch
    function = getattr(batch, name)
    good = np.zeros((2,) + tail)
    with pytest.raises(RotationError) as raised:
        function(good, sequence='xyzx', on_error='mask')
    expect_error(raised.value, {'sequence'})
    with pytest.raises(RotationError) as raised:
        function(good, sign='sometimes', on_error='mask')
    expect_error(raised.value, {'option'})
    with pytest.raises(RotationError) as raised:
        function(good, on_error='ignore')
    expect_error(raised.value, {'option'})


@pytest.mark.parametrize('name, tail', [
    ('convert_quaternions', (4,)),
    ('convert_eulers', (3,)),
    ('convert_rotation_vectors', (3,)),
    ('convert_matrices', (3, 3))])
def test_batch_empty_input(name, tail) -> None:
    from rot_convert.core import batch
    for on_error in ('raise', 'mask'):
        empty = getattr(batch, name)(np.zeros((0,) + tail), on_error=on_error)
        assert len(empty) == 0 and empty.valid.shape == (0,)


@FUZZ
@given(st.lists(unit_rotations(), min_size=1, max_size=16), st.sampled_from(SEQUENCES))
def test_batch_direct_functions_on_valid_edge_rotations(rotations, sequence) -> None:
    from rot_convert.core import batch
    q = np.array([quaternion_wxyz(r) for r in rotations])
    m = np.array([r.as_matrix() for r in rotations])
    ref = Rotation.from_quat(q, scalar_first=True)
    outputs = {
        'euler_from_quaternion': Rotation.from_euler(
            sequence, batch._euler_from_quaternion(q, sequence)),
        'euler_from_matrix': Rotation.from_euler(sequence, batch._euler_from_matrix(m, sequence)),
        'rotation_vector_from_quaternion': Rotation.from_rotvec(
            batch._rotation_vector_from_quaternion(q)),
        'rotation_vector_from_matrix': Rotation.from_rotvec(
            batch._rotation_vector_from_matrix(m)),
        'matrix_from_quaternion': Rotation.from_matrix(batch._matrix_from_quaternion(q)),
        'quaternion_from_matrix': Rotation.from_quat(
            batch._quaternion_from_matrix(m), scalar_first=True),
        'quaternion_from_euler': Rotation.from_quat(batch._quaternion_from_euler(
            batch._euler_from_quaternion(q, sequence), sequence), scalar_first=True),
        'quaternion_from_rotation_vector': Rotation.from_quat(
            batch._quaternion_from_rotation_vector(batch._rotation_vector_from_quaternion(q)),
            scalar_first=True),
        'matrix_from_rotation_vector': Rotation.from_matrix(batch._matrix_from_rotation_vector(
            batch._rotation_vector_from_quaternion(q))),
    }
    for name, r in outputs.items():
        assert np.isfinite(r.as_quat()).all(), name
        assert float(np.max((r * ref.inv()).magnitude())) <= 1e-13, name


@pytest.mark.parametrize('previous', [
    ('a', 'b', 'c', 'd'), (1.0, 2.0, 3.0), [[1.0], [0.0], [0.0], [0.0]], 'wxyz', 1.0,
    (None, 0.0, 0.0, 1.0), (float('nan'),) * 4, (float('inf'), 0.0, 0.0, 0.0),
    (1j, 0.0, 0.0, 0.0),
])
def test_continuous_sign_with_a_bad_previous(previous) -> None:
    """A bad ``previous`` quaternion is a 'shape' error, or is ignored; never a crash."""
    from rot_convert.core import batch
    for call in (lambda: convert.convert_quaternion(
            (0.0, 0.0, 0.6, 0.8), sign='continuous', previous=previous),
            lambda: batch.convert_quaternions(
                np.array([[0.0, 0.0, 0.6, 0.8]]), sign='continuous', previous=previous)):
        try:
            result = call()
        except RotationError as error:
            expect_error(error, {'shape'})
            continue
        assert all_finite(np.asarray(result.quaternion, dtype=float))
