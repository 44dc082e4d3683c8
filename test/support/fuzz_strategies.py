"""
Hypothesis strategies and independent oracles shared by the fuzz tests.

The strategies generate every kind of bad and edge input for the rotation entry points:
NaN, +-Inf, subnormals, +-1e308, zero, near-zero, huge, exact singularities of all 24 Euler
sequences, theta = 0 and theta = pi, matrices with det -1, a zero row or rounding noise,
wrong lengths and shapes, and things that are not numbers at all.

The oracles classify an input without calling ``rot_convert``: they say which
:class:`~rot_convert.core.errors.RotationError` reasons may be raised for it (an empty set
means it must convert), and they build the reference rotation with
``scipy.spatial.transform.Rotation`` and numpy, so that a returned result can be checked by
rebuilding the rotation it describes.
"""

from decimal import Decimal
from fractions import Fraction
import itertools
import math
from numbers import Real
from typing import Optional

from hypothesis import strategies as st
import numpy as np
from scipy.spatial.transform import Rotation

NAN = float('nan')
INF = float('inf')
EPS = 2.0 ** -52

# The 24 sequences, written out here rather than taken from rot_convert.
_AXES = 'xyz'
TAIT_BRYAN = tuple(''.join(p) for p in itertools.permutations(_AXES))
PROPER = tuple(a + b + a for a in _AXES for b in _AXES if a != b)
EXTRINSIC = TAIT_BRYAN + PROPER
SEQUENCES = EXTRINSIC + tuple(s.upper() for s in EXTRINSIC)
assert len(set(SEQUENCES)) == 24

#: Sequence names that are not valid (mixed case, repeated axes, wrong letters, ...).
BAD_SEQUENCES = (
    '', 'x', 'xy', 'xyzx', 'xxy', 'xYz', 'Xyz', 'abc', 'XXY', 'xyz ', ' xyz', 'RPY', 'rpy2',
    'sxyz', 'rzyx', 'x y', 'xyz\x00', '\u0445yz', 'ZZZ', 'zzz', 'xzx\n', 'yaw',
)

#: Finite floats at the edges of the double range and of the rotation formulas.
EDGE_FLOATS = (
    0.0, -0.0, 5e-324, -5e-324, 1e-310, -1e-310, 2.2250738585072014e-308, 1e-300, -1e-300,
    1e-200, 1e-160, 1e-100, 1e-20, 1e-16, EPS, 1e-12, -1e-12, 1e-9, 1e-6, 1e-3, 0.5, -0.5,
    math.sqrt(0.5), 1.0, -1.0, 1.0 + EPS, 1.0 - EPS / 2, 2.0, 16384.0, -16384.0, 1e6, 1e16,
    1e100, 1e300, 1e308, -1e308, 1.7976931348623157e308, -1.7976931348623157e308,
    math.pi, -math.pi, math.pi / 2, -math.pi / 2, 2 * math.pi, math.nextafter(math.pi, 0.0),
    math.nextafter(math.pi / 2, 4.0),
)
NON_FINITE = (NAN, -NAN, INF, -INF)


class Opaque:
    """An object that is neither a number nor a sequence."""

    def __repr__(self) -> str:
        """Return a fixed text, so that error messages stay short."""
        return '<opaque>'


#: Elements that are not real numbers: each must give a 'shape' error.
NOT_NUMBERS = (
    '1.0', 'nan', '', None, True, False, 1j, complex(NAN, 0.0), b'1', [1.0], (0.5,), {},
    {'w': 1.0}, set(), Decimal('1.0'), Opaque(), 10 ** 400, -(10 ** 400),
)

#: Numbers of other real types than float, which the scalar core accepts.
OTHER_REALS = (
    1, 0, -1, Fraction(1, 2), Fraction(-3, 5), np.float64(0.25), np.float32(-0.5),
    np.int64(1), np.float32('nan'), np.float64('inf'), np.float16(0.5),
)


def is_real(value) -> bool:
    """Tell whether the scalar core must take ``value`` as a number (numbers.Real, no bool)."""
    if isinstance(value, bool) or not isinstance(value, Real):
        return False
    try:
        float(value)
    except (TypeError, ValueError, OverflowError):
        return False
    return True


finite_floats = st.one_of(
    st.sampled_from(EDGE_FLOATS),
    st.floats(-2.0, 2.0),
    st.floats(allow_nan=False, allow_infinity=False),
)
any_element = st.one_of(
    finite_floats,
    finite_floats,
    st.sampled_from(NON_FINITE),
    st.sampled_from(NOT_NUMBERS),
    st.sampled_from(OTHER_REALS),
)

#: Things that are not a sequence of numbers at all.
NOT_SEQUENCES = (None, 1.0, 0, NAN, 'wxyz', '1 0 0 0', b'\x00\x00\x00\x00', {'w': 1.0},
                 {1.0, 2.0, 3.0, 4.0}, Opaque())


# -- rotations ---------------------------------------------------------------------------

@st.composite
def unit_rotations(draw) -> Rotation:
    """Draw a rotation: random, at or near a singularity of any sequence, theta = 0 or pi."""
    kind = draw(st.sampled_from(('random', 'lock', 'near_lock', 'pi', 'zero', 'tiny', 'axis')))
    if kind == 'random':
        return Rotation.from_quat(draw(st.lists(st.floats(-1.0, 1.0), min_size=4, max_size=4))
                                  + np.array([0.0, 0.0, 0.0, 1e-3]))
    if kind in ('lock', 'near_lock'):
        seq = draw(st.sampled_from(SEQUENCES))
        middle = (math.pi / 2) * draw(st.sampled_from((1.0, -1.0)))
        if seq[0].lower() == seq[2].lower():
            middle = draw(st.sampled_from((0.0, math.pi)))
        if kind == 'near_lock':
            offset = draw(st.sampled_from((1e-15, 1e-12, 1e-9, 1e-7, 1e-5, 1e-3, 0.017)))
            middle += offset if middle <= 0.0 else -offset
        first = draw(st.floats(-math.pi, math.pi))
        third = draw(st.floats(-math.pi, math.pi))
        return Rotation.from_euler(seq, [first, middle, third])
    if kind in ('pi', 'axis'):
        axis = draw(st.sampled_from((
            (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (-1.0, 0.0, 0.0),
            (1.0, 1.0, 0.0), (1.0, -1.0, 1.0), (0.0, 0.0, -1.0), (3.0, -4.0, 12.0))))
        axis = np.array(axis) / np.linalg.norm(axis)
        if kind == 'pi':
            angle = math.pi - draw(st.sampled_from((0.0, 1e-15, 1e-9, 1e-6, 0.01)))
        else:
            angle = draw(st.sampled_from((math.pi / 2, -math.pi / 2, math.pi / 3, 1.0, 3.0)))
        return Rotation.from_rotvec(axis * angle)
    if kind == 'zero':
        return Rotation.identity()
    angle = draw(st.sampled_from((5e-324, 1e-300, 1e-160, 1e-20, 1e-12, 1e-9, 1e-6)))
    direction = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3)))
    direction = direction + np.array([1e-3, 0.0, 0.0])
    return Rotation.from_rotvec(direction / np.linalg.norm(direction) * angle)


def quaternion_wxyz(rotation: Rotation) -> tuple:
    """Return the quaternion of ``rotation`` as a (w, x, y, z) tuple of floats."""
    x, y, z, w = rotation.as_quat()
    return (float(w), float(x), float(y), float(z))


# -- inputs with their oracles -----------------------------------------------------------

@st.composite
def quaternion_inputs(draw) -> object:
    """Draw anything that may be passed where a (w, x, y, z) quaternion is expected."""
    kind = draw(st.sampled_from(
        ('unit', 'unit', 'scaled', 'scaled', 'replaced', 'elements', 'length', 'not_sequence',
         'numpy', 'tiny', 'w_zero')))
    if kind in ('unit', 'scaled', 'replaced', 'numpy'):
        q = list(quaternion_wxyz(draw(unit_rotations())))
        if draw(st.booleans()):
            q = [-c for c in q]
        if kind == 'scaled':
            factor = draw(st.one_of(
                st.sampled_from((1.0 + 1e-7, 1.0 - 1e-7, 1.05, 0.95, 1.0999, 0.9001, 1.1001,
                                 0.8999, 1.2, 0.5, 2.0 ** 14, 2.0 ** -14, 1e-13, 1e-300,
                                 5e-324, 0.0, 1e308, 1e300, -1.0)),
                st.floats(0.8, 1.2)))
            q = [c * factor for c in q]
        elif kind == 'replaced':
            q[draw(st.integers(0, 3))] = draw(any_element)
        elif kind == 'numpy':
            dtype = draw(st.sampled_from((np.float64, np.float32)))
            return np.array(q, dtype=dtype)
        return draw(st.sampled_from((tuple, list)))(q)
    if kind == 'tiny':
        scale = draw(st.sampled_from((5e-324, 1e-310, 1e-300, 1e-160, 1e-13, 1e-12, 1.1e-12)))
        return tuple(c * scale for c in quaternion_wxyz(draw(unit_rotations())))
    if kind == 'w_zero':
        v = draw(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
            lambda v: math.hypot(*v) > 1e-3))
        n = math.hypot(*v)
        return (0.0, v[0] / n, v[1] / n, v[2] / n)
    if kind == 'elements':
        return tuple(draw(st.lists(any_element, min_size=4, max_size=4)))
    if kind == 'length':
        return draw(st.lists(finite_floats, min_size=0, max_size=9).filter(lambda v: len(v) != 4))
    return draw(st.sampled_from(NOT_SEQUENCES))


def _as_floats(value, count: int) -> Optional[list]:
    """Return ``value`` as ``count`` floats, or None where it is not ``count`` real numbers."""
    if value is None or isinstance(value, (str, bytes, dict, set, frozenset, Opaque, Real)):
        return None
    try:
        items = list(value)
    except TypeError:
        return None
    if len(items) != count or not all(is_real(item) for item in items):
        return None
    return [float(item) for item in items]


def _element_reasons(value, count: int) -> set:
    """
    Return the reasons for a value that is not ``count`` finite reals (empty if it is).

    A sequence of the right length with both non-numbers and NaN or Inf in it may be
    reported either way.
    """
    if value is None or isinstance(value, (str, bytes, dict, set, frozenset, Opaque, Real)):
        return {'shape'}
    try:
        items = list(value)
    except TypeError:
        return {'shape'}
    if len(items) != count:
        return {'shape'}
    reals = [float(item) for item in items if is_real(item)]
    reasons = set() if len(reals) == count else {'shape'}
    if not all(math.isfinite(v) for v in reals):
        reasons.add('non_finite')
    return reasons


def quaternion_oracle(value, max_norm_error: float = 0.1) -> tuple:
    """
    Classify a quaternion input.

    :returns: ``(allowed reasons, floats or None)``. An empty set of reasons means the input
        must convert; a set that contains None means both converting and raising one of the
        other reasons are acceptable (a value on a tolerance boundary).
    """
    reasons = _element_reasons(value, 4)
    if reasons:
        return reasons, None
    floats = _as_floats(value, 4)
    n = math.hypot(*floats)
    err = abs(n - 1.0)
    if err > max_norm_error:
        # A near-zero quaternion is off unit norm too: either reason names the problem.
        allowed = {'norm_error', 'zero_norm'} if n < 0.5 else {'norm_error'}
        if err < max_norm_error + 1e-12:
            allowed.add(None)
        return allowed, floats
    if n < 1e-12 * (1 + 1e-9):
        return {'zero_norm'} | ({None} if n > 1e-12 * (1 - 1e-9) else set()), floats
    return ({None, 'norm_error'} if err > max_norm_error - 1e-12 else set()), floats


@st.composite
def matrix_inputs(draw) -> object:
    """Draw anything that may be passed where a 3x3 rotation matrix is expected."""
    kind = draw(st.sampled_from(
        ('exact', 'exact', 'noise', 'noise', 'reflection', 'zero_row', 'scaled', 'replaced',
         'shape', 'numpy', 'not_sequence', 'skew')))
    m = draw(unit_rotations()).as_matrix()
    if kind == 'noise':
        scale = draw(st.sampled_from((1e-17, 1e-16, 1e-14, 1e-10, 1e-7, 5e-7, 2e-6, 1e-4,
                                      1e-3, 0.01, 0.03, 0.1)))
        rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
        m = m + rng.normal(0.0, scale, (3, 3))
    elif kind == 'reflection':
        how = draw(st.sampled_from(('negate', 'swap', 'row')))
        if how == 'negate':
            m = -m
        elif how == 'swap':
            m = m[[1, 0, 2]]
        else:
            m[draw(st.integers(0, 2))] *= -1.0
    elif kind == 'zero_row':
        m[draw(st.integers(0, 2))] = 0.0
    elif kind == 'scaled':
        m = m * draw(st.sampled_from((2.0 ** 14, 1e-300, 0.0, 1e308, 1.05, 0.999999, 1e6)))
    elif kind == 'skew':
        m = m + np.array(draw(st.sampled_from((
            [[0, 1, 0], [0, 0, 0], [0, 0, 0]], [[0, 0, 0], [0, 0, 1e-3], [0, 0, 0]],
            [[1e308, 0, 0], [0, 0, 0], [0, 0, -1e308]]))), dtype=float)
    rows = [[float(v) for v in row] for row in m]
    if kind == 'replaced':
        rows[draw(st.integers(0, 2))][draw(st.integers(0, 2))] = draw(any_element)
    elif kind == 'shape':
        how = draw(st.sampled_from(('flat', 'short_row', 'long_row', 'four_rows', 'two_rows',
                                    'deep', 'empty', 'strings')))
        if how == 'flat':
            return [v for row in rows for v in row]
        if how == 'short_row':
            rows[draw(st.integers(0, 2))].pop()
        elif how == 'long_row':
            rows[draw(st.integers(0, 2))].append(0.0)
        elif how == 'four_rows':
            rows.append([0.0, 0.0, 1.0])
        elif how == 'two_rows':
            rows.pop()
        elif how == 'deep':
            rows[0][0] = [rows[0][0]]
        elif how == 'empty':
            return [[], [], []]
        else:
            return ['1 0 0', '0 1 0', '0 0 1']
    elif kind == 'numpy':
        return np.array(rows)
    elif kind == 'not_sequence':
        return draw(st.sampled_from(NOT_SEQUENCES))
    return draw(st.sampled_from((tuple, list)))(
        draw(st.sampled_from((tuple, list)))(row) for row in rows)


def matrix_floats(value) -> Optional[np.ndarray]:
    """Return ``value`` as a 3x3 float array, or None where it is not 3 rows of 3 reals."""
    if value is None or isinstance(value, (str, bytes, dict, set, frozenset, Opaque, Real)):
        return None
    try:
        rows = list(value)
    except TypeError:
        return None
    if len(rows) != 3:
        return None
    out = []
    for row in rows:
        floats = _as_floats(row, 3)
        if floats is None:
            return None
        out.append(floats)
    return np.array(out)


def orthonormality_error(m: np.ndarray) -> float:
    """Return ||M^T M - I||_F, inf where it overflows or is undefined."""
    with np.errstate(all='ignore'):
        err = float(np.linalg.norm(m.T @ m - np.eye(3)))
    return err if math.isfinite(err) else INF


def matrix_oracle(value, max_error: float = 0.1) -> tuple:
    """
    Classify a matrix input: ``(allowed reasons, 3x3 floats or None)``.

    det <= 0 must give 'determinant' and an orthonormality error above ``max_error``
    'orthonormality'; where both hold either reason is right.
    """
    if value is None or isinstance(value, (str, bytes, dict, set, frozenset, Opaque, Real)):
        return {'shape'}, None
    try:
        rows = list(value)
    except TypeError:
        return {'shape'}, None
    if len(rows) != 3:
        return {'shape'}, None
    reasons = set().union(*(_element_reasons(row, 3) for row in rows))
    if reasons:
        return reasons, None
    m = matrix_floats(value)
    err = orthonormality_error(m)
    with np.errstate(all='ignore'):
        det = float(np.linalg.det(m)) if err < 1e3 else NAN
    allowed = set()
    if err > max_error:
        allowed.add('orthonormality')
        if not det > 0.0:
            allowed.add('determinant')
        if err < max_error + 1e-9:
            allowed.add(None)
    elif det <= 0.0:
        allowed.add('determinant')
    elif err > max_error - 1e-9:
        allowed |= {None, 'orthonormality'}
    return allowed, m


def nearest_rotation(m: np.ndarray) -> Rotation:
    """Return the Frobenius-nearest rotation of a matrix of positive determinant (SVD)."""
    u, _, vt = np.linalg.svd(m)
    return Rotation.from_matrix(u @ vt, assume_valid=True)


@st.composite
def vector_inputs(draw, singular_middle: bool = False) -> object:
    """Draw anything that may be passed where 3 numbers (angles, rotation vector) go."""
    kind = draw(st.sampled_from(
        ('floats', 'floats', 'edges', 'replaced', 'length', 'not_sequence', 'numpy',
         'singular' if singular_middle else 'floats', 'angle')))
    if kind == 'floats':
        return tuple(draw(st.lists(st.floats(-7.0, 7.0), min_size=3, max_size=3)))
    if kind == 'edges':
        return tuple(draw(st.lists(finite_floats, min_size=3, max_size=3)))
    if kind == 'singular':
        middle = draw(st.sampled_from((
            math.pi / 2, -math.pi / 2, 0.0, math.pi, -math.pi, 3 * math.pi / 2,
            math.nextafter(math.pi / 2, 0.0), math.nextafter(math.pi / 2, 4.0),
            math.pi / 2 - 1e-12, math.pi - 1e-15, 1e-300, -5e-324)))
        first = draw(st.one_of(st.floats(-4.0, 4.0), st.sampled_from(EDGE_FLOATS)))
        third = draw(st.one_of(st.floats(-4.0, 4.0), st.sampled_from(EDGE_FLOATS)))
        return (first, middle, third)
    if kind == 'angle':
        axis = draw(st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
            lambda v: math.hypot(*v) > 1e-3))
        n = math.hypot(*axis)
        angle = draw(st.sampled_from((
            0.0, 5e-324, 1e-300, 1e-12, 1e-9, 1e-3, 1.0, math.pi - 1e-9, math.pi,
            math.pi + 1e-9, 2 * math.pi, 2 * math.pi + 1e-12, 4 * math.pi - 1e-9, 100.0,
            1e6, 1e15, 1e300, 1e308)))
        return tuple(c / n * angle for c in axis)
    if kind == 'replaced':
        v = list(draw(st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3)))
        v[draw(st.integers(0, 2))] = draw(any_element)
        return tuple(v)
    if kind == 'length':
        return draw(st.lists(finite_floats, max_size=7).filter(lambda v: len(v) != 3))
    if kind == 'numpy':
        return np.array(draw(st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3)))
    return draw(st.sampled_from(NOT_SEQUENCES))


def vector_oracle(value, rotation_vector: bool = False) -> tuple:
    """
    Classify a 3-number input: ``(allowed reasons, floats or None)``.

    A rotation vector whose length overflows (finite components, infinite norm) may be
    rejected as 'non_finite' (the core does so) or converted.
    """
    reasons = _element_reasons(value, 3)
    if reasons:
        return reasons, None
    floats = _as_floats(value, 3)
    if rotation_vector and not math.isfinite(math.hypot(*floats)):
        return {None, 'non_finite'}, floats
    return set(), floats


sequences = st.one_of(
    st.sampled_from(SEQUENCES), st.sampled_from(SEQUENCES), st.just('rpy'),
    st.sampled_from(BAD_SEQUENCES))


def canonical_sequence(sequence) -> Optional[str]:
    """Return the canonical name of a valid sequence, or None."""
    if sequence == 'rpy':
        return 'xyz'
    return sequence if sequence in SEQUENCES else None


# -- checks of results -------------------------------------------------------------------

def rotation_distance(a: Rotation, b: Rotation) -> float:
    """Return the angle in radians of the rotation between ``a`` and ``b``."""
    return float((a * b.inv()).magnitude())


def from_wxyz(q) -> Rotation:
    """Build a scipy rotation from a (w, x, y, z) quaternion."""
    return Rotation.from_quat([float(c) for c in q], scalar_first=True)


def gimbal_margin(sequence: str, middle: float) -> float:
    """Return the documented gimbal margin of the middle angle of ``sequence``."""
    if sequence[0].lower() == sequence[2].lower():
        return min(middle, math.pi - middle)
    return math.pi / 2 - abs(middle)


def all_finite(*values) -> bool:
    """Tell whether every number in the (nested) values is finite."""
    for value in values:
        if isinstance(value, (bool, np.bool_)):
            continue
        if isinstance(value, (tuple, list, np.ndarray)):
            if not all_finite(*value):
                return False
        elif not math.isfinite(float(value)):
            return False
    return True
