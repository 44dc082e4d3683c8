"""
Unit quaternions: validation, algebra, and conversion to and from rotation matrices.

Conventions (all of them in ``docs/conventions.md``; lecture = "Lecture 2: Rigid Body Rotation"):

* Hamilton quaternions, ``i*i = j*j = k*k = i*j*k = -1`` and ``i*j = k`` (lecture §2.5,
  eq. 2.11). Scalar first inside the core: :class:`Quaternion` is ``(w, x, y, z)`` with
  ``w = q0`` and ``(x, y, z) = (q1, q2, q3)``. The ROS order ``x, y, z, w`` exists only at
  message boundaries, never here.
* Rotation by angle theta about the unit axis n is ``q = (cos(theta/2), n sin(theta/2))``
  (eq. 2.17); ``q`` and ``-q`` are the same rotation.
* Active rotation: ``v' = R(q) v = q (x) (0, v) (x) q*`` (eq. 2.16), with ``R(q)`` of eq. 2.19.
* The product composes like matrices: ``R(q (x) p) = R(q) R(p)``.

Where the lecture has typos, we follow its own ``i*j = k`` and eq. 2.19:

* Eq. 2.12 (and the summary in §2.5.3) writes the vector part of ``Q (x) P`` as
  ``q0 p + p0 q + p x q``. With ``i*j = k`` the cross term is ``q x p``; the lecture's ``p x q``
  is the opposite (JPL-like) product and would not give ``R(q (x) p) = R(q) R(p)`` with
  eq. 2.19. We use ``q x p``, the standard Hamilton product.
* Eq. 2.13 writes ``q0 1`` with "1 a 3x1 vector of ones"; the block must be ``q0 I`` (the 3x3
  identity), otherwise the matrix is not even 4x4.
* The signs of the skew blocks in eq. 2.13 belong to the ``p x q`` product. For the Hamilton
  product they swap: ``Q+(q) = [[q0, -q^T], [q, q0 I + hat(q)]]`` (left compound,
  :func:`left_compound_matrix`) and ``Q(+)(p) = [[p0, -p^T], [p, p0 I - hat(p)]]`` (right
  compound, :func:`right_compound_matrix`), so that ``q (x) p = Q+(q) p = Q(+)(p) q``
  (eqs. 2.14, 2.15) and eq. 2.16 reads ``v' = Q+(q) Q(+)(q*) (0, v)`` unchanged.

Matrix to quaternion (:func:`quaternion_from_matrix`) is Shepperd's method as in Markley
(2008): the largest of ``q0^2 .. q3^2`` of eq. 2.23 (found by comparing the trace with the three
diagonal entries) picks which of the lecture's Solutions 1-4 to use; the chosen component
is at least 1/2, so nothing is divided by a small number, and the result is normalised. It
returns ``w >= 0``.

Validation (:func:`check_quaternion`) raises :class:`~rot_convert.core.errors.RotationError`
with reason ``'shape'`` (not 4 real numbers: wrong length, not a sequence, ``None``, strings,
bools, complex), ``'non_finite'`` (NaN or +-Inf), ``'zero_norm'`` (norm below
:data:`ZERO_NORM`, 1e-12: no direction to normalise to) or ``'norm_error'``
(``| ||q|| - 1 | > max_norm_error``). The functions after it assume a unit quaternion and do
not check again: they run once per ROS message.
"""

from math import hypot, sqrt
from typing import NamedTuple

from rot_convert.core.errors import RotationError
from rot_convert.core.validation import describe
from rot_convert.core.validation import length_error
from rot_convert.core.validation import reals


class Quaternion(NamedTuple):
    """Hamilton quaternion ``w + x i + y j + z k``, scalar first."""

    w: float
    x: float
    y: float
    z: float


#: The identity rotation (1, 0, 0, 0).
IDENTITY_QUATERNION = Quaternion(1.0, 0.0, 0.0, 0.0)

#: The sign policies of :func:`apply_sign_policy`.
SIGN_POLICIES = ('keep', 'positive_w', 'continuous')

#: Norm below which a quaternion is rejected as ``'zero_norm'``: no direction is left.
ZERO_NORM = 1e-12

_ZERO_NORM2 = ZERO_NORM * ZERO_NORM
_INF = float('inf')
_new = tuple.__new__
_QUATERNION_FORM = 'a quaternion of 4 finite numbers (w, x, y, z)'
_PREVIOUS_FORM = 'a previous quaternion of 4 numbers (w, x, y, z)'


# -- validation --------------------------------------------------------------------------------

def _norm_checked(q, w: float, x: float, y: float, z: float, n: float,
                  max_norm_error: float) -> tuple:
    """Normalise ``(w, x, y, z)`` of norm ``n`` after the zero and norm-error checks."""
    if not n >= ZERO_NORM:
        raise RotationError(
            f'expected a quaternion of non-zero norm, got {describe(q)} of norm {n:.3g} '
            f'(below {ZERO_NORM:g}): it has no direction to normalise to', 'zero_norm')
    err = abs(n - 1.0)
    if not err <= max_norm_error:
        raise RotationError(
            f'expected a unit quaternion (| ||q|| - 1 | <= {max_norm_error:g}), '
            f'got {describe(q)} of norm {n!r} (error {err:.3g})', 'norm_error')
    return _new(Quaternion, (w / n, x / n, y / n, z / n)), err


def check_quaternion(q, norm_tolerance: float = 1e-6,
                     max_norm_error: float = 0.1) -> tuple:
    """
    Validate a quaternion in w, x, y, z order and return it normalised.

    :param q: any sequence of 4 real numbers (w, x, y, z).
    :param norm_tolerance: the norm error below which the input counts as unit. The result is
        normalised whatever the error (dividing by a norm this close to 1 costs nothing and
        keeps every later formula exact); the caller's report compares the returned error
        with this tolerance to decide whether to say "normalised".
    :param max_norm_error: the largest accepted | ||q|| - 1 |.
    :returns: ``(unit Quaternion, | ||q|| - 1 |)`` of the input.
    :raises RotationError: ``'shape'``, ``'non_finite'``, ``'zero_norm'`` (norm below
        :data:`ZERO_NORM`) or ``'norm_error'``.
    """
    try:
        w, x, y, z = q
    except (TypeError, ValueError):
        raise length_error(q, _QUATERNION_FORM, 4) from None
    if w.__class__ is x.__class__ is y.__class__ is z.__class__ is float:
        n2 = w * w + x * x + y * y + z * z
        if _ZERO_NORM2 <= n2 < _INF:
            n = sqrt(n2)
            err = abs(n - 1.0)
            if err <= max_norm_error:
                return _new(Quaternion, (w / n, x / n, y / n, z / n)), err
    # Slow path: non-float elements, NaN/Inf, overflow or underflow of n2, or an error.
    if iter(q) is q:
        q = (w, x, y, z)   # an iterator, used up by the unpacking: check what it gave
    w, x, y, z = reals(q, 4, _QUATERNION_FORM)
    # The same norm as the fast path (and the batch path) wherever it is representable, so
    # that a quaternion right at max_norm_error is judged alike everywhere.
    n2 = w * w + x * x + y * y + z * z
    n = sqrt(n2) if _ZERO_NORM2 <= n2 < _INF else hypot(w, x, y, z)
    return _norm_checked(q, w, x, y, z, n, max_norm_error)


# -- algebra -----------------------------------------------------------------------------------

def quaternion_multiply(q, p) -> Quaternion:
    """
    Return the Hamilton product ``q (x) p`` (eq. 2.12 with the cross product ``q x p``).

    ``R(q (x) p) = R(q) R(p)``: ``p`` is applied first.
    """
    qw, qx, qy, qz = q
    pw, px, py, pz = p
    return _new(Quaternion, (
        qw * pw - qx * px - qy * py - qz * pz,
        qw * px + qx * pw + qy * pz - qz * py,
        qw * py - qx * pz + qy * pw + qz * px,
        qw * pz + qx * py - qy * px + qz * pw,
    ))


def quaternion_conjugate(q) -> Quaternion:
    """Return ``q* = (w, -x, -y, -z)``, the inverse rotation of a unit quaternion."""
    w, x, y, z = q
    return _new(Quaternion, (w, -x, -y, -z))


def quaternion_norm(q) -> float:
    """Return ``||q|| = sqrt(w^2 + x^2 + y^2 + z^2)`` without overflow or underflow."""
    w, x, y, z = q
    return hypot(w, x, y, z)


def quaternion_inverse(q) -> Quaternion:
    """
    Return ``q^-1 = q* / ||q||^2`` (lecture §2.5.1).

    :raises RotationError: ``'zero_norm'`` for the zero quaternion (any other norm is
        inverted, however small: this is algebra, not input validation).
    """
    w, x, y, z = q
    n = hypot(w, x, y, z)
    if not n > 0.0:
        raise RotationError(
            f'expected a quaternion of non-zero norm, got {describe(q)} of norm {n:.3g}: '
            'it has no inverse', 'zero_norm')
    # q* / n / n rather than q* / n^2: n^2 may underflow or overflow where n does not.
    return _new(Quaternion, (w / n / n, -x / n / n, -y / n / n, -z / n / n))


def left_compound_matrix(q) -> tuple:
    """
    Return ``Q+(q)``, the 4x4 matrix with ``q (x) p = Q+(q) p`` (eqs. 2.13, 2.14).

    ``Q+(q) = [[q0, -q^T], [q, q0 I + hat(q)]]``: the lecture's eq. 2.13 has ``- hat(q)`` here,
    which belongs to its ``p x q`` product, and ``q0 1`` where ``q0 I`` is meant.
    """
    w, x, y, z = q
    return (
        (w, -x, -y, -z),
        (x, w, -z, y),
        (y, z, w, -x),
        (z, -y, x, w),
    )


def right_compound_matrix(q) -> tuple:
    """
    Return ``Q(+)(q)``, the 4x4 matrix with ``p (x) q = Q(+)(q) p`` (eqs. 2.13, 2.15).

    ``Q(+)(q) = [[q0, -q^T], [q, q0 I - hat(q)]]`` (the lecture's sign swapped, see the module
    docstring), so ``q (x) p = Q+(q) p = Q(+)(p) q``.
    """
    w, x, y, z = q
    return (
        (w, -x, -y, -z),
        (x, w, z, -y),
        (y, -z, w, x),
        (z, y, -x, w),
    )


def rotate_vector(q, v) -> tuple:
    """
    Rotate the vector ``v`` actively by the unit quaternion ``q`` (eq. 2.16).

    Computes ``q (x) (0, v) (x) q*`` as ``v + w t + u x t`` with ``u = (x, y, z)`` and
    ``t = 2 u x v``; equal to ``R(q) v`` of eq. 2.19.
    """
    w, x, y, z = q
    vx, vy, vz = v
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return (
        vx + w * tx + (y * tz - z * ty),
        vy + w * ty + (z * tx - x * tz),
        vz + w * tz + (x * ty - y * tx),
    )


# -- matrix conversions --------------------------------------------------------------------------

def matrix_from_quaternion(q) -> tuple:
    """
    Return the rotation matrix ``R(q)`` of a unit quaternion (eq. 2.19).

    ``q`` is assumed unit (use :func:`check_quaternion` first); ``R(q) = R(-q)``.
    """
    w, x, y, z = q
    tx = x + x
    ty = y + y
    tz = z + z
    xx = tx * x
    yy = ty * y
    zz = tz * z
    xy = tx * y
    xz = tx * z
    yz = ty * z
    wx = tx * w
    wy = ty * w
    wz = tz * w
    return (
        (1.0 - (yy + zz), xy - wz, xz + wy),
        (xy + wz, 1.0 - (xx + zz), yz - wx),
        (xz - wy, yz + wx, 1.0 - (xx + yy)),
    )


def quaternion_from_matrix(R) -> Quaternion:
    """
    Return the unit quaternion, with ``w >= 0``, of a rotation matrix (Shepperd / Markley).

    Of ``4 q0^2 = 1 + tr``, ``4 q1^2 = 1 + 2 r11 - tr``, ``4 q2^2 = 1 + 2 r22 - tr`` and
    ``4 q3^2 = 1 + 2 r33 - tr`` (eq. 2.23) the largest is found by comparing ``tr`` with
    ``r11, r22, r33``; the matching Solution 1-4 of §2.5.5 gives ``4 q_i q`` without any
    division, and the result is normalised. ``R`` is assumed a rotation (see
    :func:`rot_convert.core.matrix.check_matrix`); for a slightly non-orthonormal ``R`` the
    normalisation still returns a unit quaternion.
    """
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R
    tr = r11 + r22 + r33
    if tr >= r11 and tr >= r22 and tr >= r33:
        w = 1.0 + tr
        x = r32 - r23
        y = r13 - r31
        z = r21 - r12
    elif r11 >= r22 and r11 >= r33:
        w = r32 - r23
        x = 1.0 + r11 - r22 - r33
        y = r12 + r21
        z = r13 + r31
    elif r22 >= r33:
        w = r13 - r31
        x = r12 + r21
        y = 1.0 - r11 + r22 - r33
        z = r23 + r32
    else:
        w = r21 - r12
        x = r13 + r31
        y = r23 + r32
        z = 1.0 - r11 - r22 + r33
    n = sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        n = -n
    return _new(Quaternion, (w / n, x / n, y / n, z / n))


# -- sign policies ---------------------------------------------------------------------------

def apply_sign_policy(q, policy: str, previous=None) -> Quaternion:
    """
    Choose between ``q`` and ``-q`` (the same rotation) by ``policy``.

    * ``'keep'``: ``q`` as computed.
    * ``'positive_w'``: ``w >= 0``; if ``w == 0``, the first non-zero of ``x, y, z`` is
      positive (``w`` is then returned as +0.0).
    * ``'continuous'``: the hemisphere of ``previous``, ``dot(q, previous) >= 0`` (a tie or a
      NaN dot keeps ``q``); with ``previous`` None it behaves like ``'keep'``. The batch
      policy (:func:`rot_convert.core.batch.apply_sign_policy`) applies exactly this to each
      row against the same row of the previous call's output.

    :raises RotationError: ``'option'`` for a policy not in :data:`SIGN_POLICIES`;
        ``'shape'`` for a ``previous`` that is not 4 numbers.
    """
    w, x, y, z = q
    if policy == 'keep':
        pass
    elif policy == 'positive_w':
        if w < 0.0:
            w, x, y, z = -w, -x, -y, -z
        elif w == 0.0:
            w = 0.0
            if x < 0.0 or (x == 0.0 and (y < 0.0 or (y == 0.0 and z < 0.0))):
                x, y, z = -x, -y, -z
    elif policy == 'continuous':
        if previous is not None:
            try:
                pw, px, py, pz = previous
            except (TypeError, ValueError):
                raise length_error(previous, _PREVIOUS_FORM, 4) from None
            if not (pw.__class__ is px.__class__ is py.__class__ is pz.__class__ is float):
                pw, px, py, pz = reals(previous, 4, _PREVIOUS_FORM, finite=False)
            if w * pw + x * px + y * py + z * pz < 0.0:
                w, x, y, z = -w, -x, -y, -z
    else:
        raise RotationError(
            f'expected a sign policy, one of {", ".join(map(repr, SIGN_POLICIES))}, '
            f'got {policy!r}', 'option')
    return _new(Quaternion, (w, x, y, z))


# -- component order of ROS messages ---------------------------------------------------------

def quaternion_from_xyzw(xyzw) -> Quaternion:
    """Return the core quaternion (w, x, y, z) of one given in ROS order (x, y, z, w)."""
    x, y, z, w = xyzw
    return _new(Quaternion, (w, x, y, z))


def xyzw_from_quaternion(q) -> tuple:
    """Return a core quaternion (w, x, y, z) in ROS order (x, y, z, w)."""
    return (q[1], q[2], q[3], q[0])


__all__ = [
    'IDENTITY_QUATERNION', 'Quaternion', 'SIGN_POLICIES', 'ZERO_NORM', 'apply_sign_policy',
    'check_quaternion', 'left_compound_matrix', 'matrix_from_quaternion', 'quaternion_conjugate',
    'quaternion_from_matrix', 'quaternion_from_xyzw', 'quaternion_inverse',
    'quaternion_multiply', 'quaternion_norm', 'right_compound_matrix', 'rotate_vector',
    'xyzw_from_quaternion',
]
