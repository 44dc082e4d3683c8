"""
Euler and fixed angles in all 24 sequences, to and from quaternions and rotation matrices.

Conventions (all of them in ``docs/conventions.md``; lecture = "Lecture 2: Rigid Body Rotation",
section 2.4). They are exactly those of ``scipy.spatial.transform.Rotation.from_euler`` and
``as_euler``, except at and near gimbal lock (see below).

Sequences
    A sequence is three axis letters, no letter twice in a row: 12 Tait-Bryan sequences (three
    different axes, e.g. ``'xyz'``) and 12 proper Euler sequences (first axis = third axis,
    e.g. ``'zyz'``). All lower case = **extrinsic** (fixed axes, the lecture's "fixed angles");
    all upper case = **intrinsic** (moving axes, the lecture's "Euler angles"). That makes 24
    names (:data:`SEQUENCES`) plus the alias ``'rpy'`` = ``'xyz'`` (:data:`SEQUENCE_ALIASES`).
    Mixed case, repeated neighbours, other letters, other lengths and non-strings raise
    :class:`~rot_convert.core.errors.RotationError` with reason ``'sequence'``.

Angles and matrices
    Angles ``(t1, t2, t3)`` are radians, in the order the axes are written. Rotations are
    active (``v' = R v``) about right-handed axes; ``R_x(t)`` is the lecture's ``R_1``.

    * extrinsic ``'abc'``: ``R = R_c(t3) R_b(t2) R_a(t1)``: rotate about the fixed ``a`` first,
      so the matrices multiply in the order of rotation, right to left (lecture Remark 2.5);
    * intrinsic ``'ABC'``: ``R = R_A(t1) R_B(t2) R_C(t3)``: rotate about ``A``, then about the
      moved ``B``, then about the twice moved ``C`` (matrices in reverse order of rotation).

    So ``'abc'`` with ``(t1, t2, t3)`` is the same rotation as ``'CBA'`` with ``(t3, t2, t1)``
    (lecture Remark 2.4). The default ``'xyz'`` with ``(roll, pitch, yaw)`` is REP 103
    roll-pitch-yaw, ``R = R_z(yaw) R_y(pitch) R_x(roll)``: lecture eq. 2.9, which equals the
    Z-Y-X Euler angles ``'ZYX'`` with ``(yaw, pitch, roll)`` of eq. 2.10. Quaternions are
    Hamilton, scalar first, ``q = q_c(t3) (x) q_b(t2) (x) q_a(t1)`` for ``'abc'`` with
    ``q_a(t) = (cos(t/2), sin(t/2) e_a)``.

Output ranges (any finite input angles are accepted)
    First and third angle in ``(-pi, pi]`` (``-pi`` is returned as ``+pi``; scipy may return
    either); middle angle in ``[-pi/2, pi/2]`` (Tait-Bryan) or ``[0, pi]`` (proper Euler).
    Within these ranges the angles of a rotation are unique except at gimbal lock.

Gimbal lock
    ``gimbal_margin`` = ``pi/2 - |t2|`` (Tait-Bryan) or ``min(t2, pi - t2)`` (proper). At
    margin 0 the first and third axes coincide and only one combination of ``t1`` and ``t3``
    is defined. The **lock rule** is applied only when ``gimbal_margin <=``
    :data:`~rot_convert.core.report.GIMBAL_LOCK_EPS` (4 ulp of 1, about 8.9e-16 rad), where
    the split is undetermined in floating point: then the **third angle is 0** and the first
    carries the combined angle, i.e. ``R = R_b(t2) R_a(t1)`` (extrinsic) or
    ``R = R_A(t1) R_B(t2)`` (intrinsic). In terms of angles that built the rotation, the first
    output angle is (wrapped to ``(-pi, pi]``), with ``p = +1`` for a cyclic axis order
    ``xyz, yzx, zxy`` and ``p = -1`` otherwise (for Tait-Bryan sequences, as written):

    ==========================  ==================  ==================
    sequence                    t2 at lock          first angle
    ==========================  ==================  ==================
    proper, both kinds          0                   ``t1 + t3``
    proper, both kinds          pi                  ``t1 - t3``
    Tait-Bryan extrinsic        +pi/2               ``t1 - p t3``
    Tait-Bryan extrinsic        -pi/2               ``t1 + p t3``
    Tait-Bryan intrinsic        +pi/2               ``t1 + p t3``
    Tait-Bryan intrinsic        -pi/2               ``t1 - p t3``
    ==========================  ==================  ==================

    (for ``'xyz'``: roll ``= roll - yaw`` at pitch ``+pi/2``; for ``'ZYX'``: yaw ``= yaw - roll``.)
    The quaternion and the matrix paths apply the same rule with the same signs, so at lock
    they return the same angles. Everywhere else, however close to lock, the angles are the
    exact split (to rounding) and rebuild the input rotation to about 1e-15 rad: scipy instead
    zeroes the third angle whenever the middle angle is within 1e-7 rad of its singular value,
    which changes the rotation by up to about 1e-7 rad; we do not.

Algorithms
    * quaternion to Euler (:func:`euler_from_quaternion`): the direct method of Bernardes and
      Viollet, "Quaternion to Euler angles conversion: A direct, general and computationally
      efficient method", PLoS ONE 17(11) e0276302 (2022), with the author's corrected
      equations: permute the quaternion to ``(a, b, c, d)`` (for Tait-Bryan sequences through
      the 45 degree change of basis that makes them proper), middle angle
      ``2 atan2(hypot(c, d), hypot(a, b))``, half sum ``atan2(b, a)`` and half difference
      ``atan2(d, c)`` of the first and third angle. No acos, no normalisation needed (every
      step is scale invariant), five libm calls.
    * matrix to Euler (:func:`euler_from_matrix`): the matrix is relabelled by a signed axis
      permutation to the canonical ``'xyz'`` or ``'xyx'`` case (Shoemake-style), the middle
      angle is an atan2 of a hypot (never asin/acos of a value that may be out of range), the
      first and third angles are atan2 of their row and column. Near lock those entries are of
      the size of the margin, so each angle alone is only known to ``eps / margin``; the
      combined angle, however, is an atan2 of two O(1) entries of the 2x2 block (e.g. for
      ``'xyz'`` at pitch ``+pi/2``, ``r23 - r12 = (1 + sin pitch) sin(yaw - roll)``), which
      is always well conditioned. The result keeps the split of the small entries and takes
      the combination from the well-conditioned entries, so the rebuilt rotation is accurate
      at every margin, as in the quaternion path.
    * Euler to quaternion (:func:`quaternion_from_euler`): the product of the three elementary
      half-angle quaternions, written out.

Inputs are not validated by the conversion functions (they run once per ROS message), except
that Euler angles must be three finite real numbers: callers check quaternions with
:func:`~rot_convert.core.quaternion.check_quaternion`, matrices with
:func:`~rot_convert.core.matrix.check_matrix` and Euler angles with :func:`check_euler`. The
quaternion need not be exactly unit: the result depends only on its direction.
"""

from math import atan2, cos, hypot, pi, remainder, sin

from rot_convert.core.euler_sequence import _MATRIX_MAPS
from rot_convert.core.euler_sequence import _PLANS
from rot_convert.core.euler_sequence import EulerSequence
from rot_convert.core.euler_sequence import parse_sequence
from rot_convert.core.euler_sequence import SEQUENCE_ALIASES
from rot_convert.core.euler_sequence import sequence_plan
from rot_convert.core.euler_sequence import SEQUENCES
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.report import GIMBAL_LOCK_EPS
from rot_convert.core.validation import reals

__all__ = [
    'SEQUENCES', 'SEQUENCE_ALIASES', 'EulerSequence', 'parse_sequence',
    'quaternion_from_euler', 'matrix_from_euler', 'euler_from_quaternion', 'euler_from_matrix',
    'euler_from_quaternion_with_margin', 'euler_from_matrix_with_margin', 'check_euler',
    'sequence_plan', 'unwrap_euler',
]

#: pi, a full turn and a quarter turn, shared with the batch path.
PI = pi
TAU = 2.0 * pi
HALF_PI = 0.5 * pi
_EPS = GIMBAL_LOCK_EPS

_ANGLES_FORM = 'Euler angles: 3 finite numbers (t1, t2, t3) in radians'


def check_euler(angles) -> tuple:
    """
    Validate Euler angles and return them as a tuple of 3 floats.

    :raises RotationError: reason ``'shape'`` unless a sequence of 3 real numbers,
        ``'non_finite'`` for NaN or infinite angles.
    """
    return reals(angles, 3, _ANGLES_FORM)


def _angles(angles) -> tuple:
    """Unpack 3 finite float angles fast; anything else goes through :func:`check_euler`."""
    try:
        t1, t2, t3 = angles
        # x - x is 0.0 for a finite x and NaN for NaN or +-inf, without overflow. Only
        # floats take this path: a bool would pass the test too.
        if (t1.__class__ is t2.__class__ is t3.__class__ is float
                and (t1 - t1) + (t2 - t2) + (t3 - t3) == 0.0):
            return t1, t2, t3
    except (TypeError, ValueError):
        pass
    return check_euler(angles)


def _wrap(angle: float) -> float:
    """Map an angle in [-2 pi, 2 pi] to (-pi, pi] exactly (Sterbenz: no rounding)."""
    if angle > PI:
        return angle - TAU
    if angle <= -PI:
        return angle + TAU
    return angle


def _canonical(angles, sequence: str) -> tuple:
    """Return the plan of ``sequence`` and its angles in the order of the fixed-axis rotations."""
    plan = sequence_plan(sequence)
    t1, t2, t3 = _angles(angles)
    return plan, ((t1, t2, t3) if plan[6] else (t3, t2, t1))


def quaternion_from_euler(angles, sequence: str = 'xyz') -> Quaternion:
    """
    Return the unit quaternion of Euler angles in a sequence.

    :param angles: ``(t1, t2, t3)`` in radians, any finite size, in the order of ``sequence``.
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: ``'sequence'``, or ``'shape'`` / ``'non_finite'`` for the angles.
    """
    (seq, i, j, k, p, proper, extrinsic), (a, b, c) = _canonical(angles, sequence)
    ha = 0.5 * a
    hb = 0.5 * b
    hc = 0.5 * c
    ca = cos(ha)
    sa = sin(ha)
    cb = cos(hb)
    sb = sin(hb)
    cc = cos(hc)
    sc = sin(hc)
    v = [0.0, 0.0, 0.0]
    if proper:
        # q_x(c) (x) q_y(b) (x) q_x(a) in the canonical frame.
        w = cb * (cc * ca - sc * sa)
        v[i] = cb * (cc * sa + sc * ca)
        v[j] = sb * (cc * ca + sc * sa)
        v[k] = p * sb * (sc * ca - cc * sa)
    else:
        # q_z(p c) (x) q_y(b) (x) q_x(a) in the canonical frame.
        sc = p * sc
        ccb = cc * cb
        scb = sc * cb
        csb = cc * sb
        ssb = sc * sb
        w = ccb * ca + ssb * sa
        v[i] = ccb * sa - ssb * ca
        v[j] = csb * ca + scb * sa
        v[k] = p * (scb * ca - csb * sa)
    return Quaternion(w, v[0], v[1], v[2])


def matrix_from_euler(angles, sequence: str = 'xyz') -> tuple:
    """
    Return the rotation matrix (3 row tuples) of Euler angles in a sequence.

    For ``'xyz'`` and ``(roll, pitch, yaw)`` this is lecture eq. 2.9.

    :param angles: ``(t1, t2, t3)`` in radians, any finite size, in the order of ``sequence``.
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: ``'sequence'``, or ``'shape'`` / ``'non_finite'`` for the angles.
    """
    (seq, i, j, k, p, proper, extrinsic), (a, b, c) = _canonical(angles, sequence)
    ca = cos(a)
    sa = sin(a)
    cb = cos(b)
    sb = sin(b)
    cc = cos(c)
    sc = sin(c)
    if proper:
        # R_x(c) R_y(b) R_x(a)
        m = ((cb, sb * sa, sb * ca),
             (sc * sb, cc * ca - sc * cb * sa, -cc * sa - sc * cb * ca),
             (-cc * sb, sc * ca + cc * cb * sa, cc * cb * ca - sc * sa))
    else:
        # R_z(p c) R_y(b) R_x(a): lecture eq. 2.9 with alpha = p c, beta = b, gamma = a
        sc = p * sc
        m = ((cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa),
             (sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa),
             (-sb, cb * sa, cb * ca))
    # Back from the canonical frame (e_i, e_j, p e_k): R[ax m][ax n] = s_m s_n M[m][n].
    (s0, s1, s2, s3, s4, s5, s6, s7, s8), (g0, g1, g2, g3, g4, g5, g6, g7, g8) = \
        _MATRIX_MAPS[seq.name]
    f = m[0] + m[1] + m[2]
    return ((g0 * f[s0], g1 * f[s1], g2 * f[s2]),
            (g3 * f[s3], g4 * f[s4], g5 * f[s5]),
            (g6 * f[s6], g7 * f[s7], g8 * f[s8]))


def _from_quaternion(q, plan: tuple) -> tuple:
    """Return (t1, t2, t3, gimbal_margin, at_gimbal_lock): Bernardes & Viollet 2022."""
    seq, i, j, k, p, proper, extrinsic = plan
    w, x, y, z = q
    v = (x, y, z)
    if proper:
        a = w
        b = v[i]
        c = v[j]
        d = p * v[k]
    else:
        vi = v[i]
        vj = v[j]
        vk = p * v[k]
        a = w - vj
        b = vi + vk
        c = vj + w
        d = vk - vi
    half_sum = atan2(b, a)
    half_diff = atan2(d, c)
    middle = 2.0 * atan2(hypot(c, d), hypot(a, b))
    low = middle < HALF_PI
    if proper:
        margin = middle if low else PI - middle
    else:
        middle -= HALF_PI
        margin = HALF_PI - abs(middle)
    if margin > _EPS:
        first = _wrap(half_sum - half_diff)
        third = half_sum + half_diff
        locked = False
    elif extrinsic:
        # Third angle 0; the first carries a + c (low) or a - c (high).
        first = _wrap(2.0 * half_sum if low else -2.0 * half_diff)
        third = 0.0
        locked = True
    else:
        # Fixed-order first angle 0 (it is the output's third); the other carries a + c or c - a.
        first = 0.0
        third = 2.0 * half_sum if low else 2.0 * half_diff
        locked = True
    if not proper:
        third = p * third
    third = _wrap(third)
    if extrinsic:
        return first, middle, third, margin, locked
    return third, middle, first, margin, locked


def _from_matrix(R, plan: tuple) -> tuple:
    """Return (t1, t2, t3, gimbal_margin, at_gimbal_lock) from a rotation matrix."""
    seq, i, j, k, p, proper, extrinsic = plan
    ri = R[i]
    rj = R[j]
    rk = R[k]
    # The matrix in the canonical frame (e_i, e_j, p e_k): M[m][n] = s_m s_n R[ax m][ax n].
    m11 = ri[i]
    m12 = ri[j]
    m13 = p * ri[k]
    m21 = rj[i]
    m22 = rj[j]
    m23 = p * rj[k]
    m31 = p * rk[i]
    m32 = p * rk[j]
    m33 = rk[k]
    if proper:
        # M = R_x(c) R_y(b) R_x(a): row 1 = (cb, sb sa, sb ca), column 1 = (cb, sc sb, -cc sb).
        middle = atan2(hypot(m12, m13), m11)
        a0 = atan2(m12, m13)
        c0 = atan2(m21, -m31)
        low = middle <= HALF_PI
        if low:
            margin = middle
            # m32 - m23 = (1 + cb) sin(a + c), m22 + m33 = (1 + cb) cos(a + c)
            combined = atan2(m32 - m23, m22 + m33)
        else:
            margin = PI - middle
            # m32 + m23 = (1 - cb) sin(c - a), m22 - m33 = (1 - cb) cos(c - a)
            combined = atan2(m32 + m23, m22 - m33)
    else:
        # M = R_z(c) R_y(b) R_x(a) (lecture eq. 2.9, c = p t_k): m31 = -sb,
        # row 3 = (-sb, cb sa, cb ca), column 1 = (cc cb, sc cb, -sb).
        middle = atan2(-m31, hypot(m11, m21))
        a0 = atan2(m32, m33)
        c0 = atan2(m21, m11)
        low = middle < 0.0
        margin = HALF_PI - abs(middle)
        if low:
            # -(m23 + m12) = (1 - sb) sin(a + c), m22 - m13 = (1 - sb) cos(a + c)
            combined = atan2(-(m23 + m12), m22 - m13)
        else:
            # m23 - m12 = (1 + sb) sin(c - a), m22 + m13 = (1 + sb) cos(c - a)
            combined = atan2(m23 - m12, m22 + m13)
    if margin > _EPS:
        # a0 and c0 come from entries of size ~ sin(margin): keep their well-determined
        # split, take the combination from the O(1) entries. Far from lock delta ~ eps.
        if low:
            delta = 0.5 * remainder(combined - (a0 + c0), TAU)
            first = a0 + delta
        else:
            delta = 0.5 * remainder(combined - (c0 - a0), TAU)
            first = a0 - delta
        third = c0 + delta
        locked = False
    elif extrinsic:
        first = combined if low else -combined
        third = 0.0
        locked = True
    else:
        first = 0.0
        third = combined
        locked = True
    if not proper:
        third = p * third
    first = _wrap(first)
    third = _wrap(third)
    if extrinsic:
        return first, middle, third, margin, locked
    return third, middle, first, margin, locked


def euler_from_quaternion(q, sequence: str = 'xyz') -> tuple:
    """
    Return the Euler angles ``(t1, t2, t3)`` of a quaternion (Bernardes & Viollet 2022).

    :param q: quaternion ``(w, x, y, z)``, assumed unit (only its direction matters).
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: reason ``'sequence'`` for an unknown sequence.
    """
    try:
        plan = _PLANS[sequence]
    except (KeyError, TypeError):
        plan = sequence_plan(sequence)
    t1, t2, t3, _, _ = _from_quaternion(q, plan)
    return (t1, t2, t3)


def euler_from_quaternion_with_margin(q, sequence: str = 'xyz') -> tuple:
    """
    Return ``(angles, gimbal_margin, at_gimbal_lock)`` of a quaternion.

    :param q: quaternion ``(w, x, y, z)``, assumed unit (only its direction matters).
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: reason ``'sequence'`` for an unknown sequence.
    """
    try:
        plan = _PLANS[sequence]         # the per-message path: no call for the lookup
    except (KeyError, TypeError):
        plan = sequence_plan(sequence)
    t1, t2, t3, margin, locked = _from_quaternion(q, plan)
    return (t1, t2, t3), margin, locked


def euler_from_matrix(R, sequence: str = 'xyz') -> tuple:
    """
    Return the Euler angles ``(t1, t2, t3)`` of a rotation matrix (atan2 based).

    :param R: 3x3 nested sequence, assumed a rotation (validate with ``check_matrix``).
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: reason ``'sequence'`` for an unknown sequence.
    """
    t1, t2, t3, _, _ = _from_matrix(R, sequence_plan(sequence))
    return (t1, t2, t3)


def euler_from_matrix_with_margin(R, sequence: str = 'xyz') -> tuple:
    """
    Return ``(angles, gimbal_margin, at_gimbal_lock)`` of a rotation matrix.

    :param R: 3x3 nested sequence, assumed a rotation (validate with ``check_matrix``).
    :param sequence: one of :data:`SEQUENCES` or ``'rpy'``.
    :raises RotationError: reason ``'sequence'`` for an unknown sequence.
    """
    t1, t2, t3, margin, locked = _from_matrix(R, sequence_plan(sequence))
    return (t1, t2, t3), margin, locked


def unwrap_euler(angles, previous) -> tuple:
    """
    Return each angle plus the multiple of 2 pi that brings it closest to ``previous``.

    The rotation is unchanged (each angle may change by whole turns on its own). Use it to
    publish continuous angles (e.g. yaw past +-pi) instead of the wrapped ranges. At exactly
    half a turn from ``previous`` the number of turns is rounded half to even.

    :raises RotationError: ``'shape'`` / ``'non_finite'`` for either argument.
    """
    angles = check_euler(angles)
    previous = check_euler(previous)
    out = []
    for angle, prev in zip(angles, previous):
        turns = round((prev - angle) / TAU)
        out.append(angle + turns * TAU if turns else angle)
    return tuple(out)
