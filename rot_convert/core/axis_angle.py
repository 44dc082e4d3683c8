"""
Axis-angle and rotation vectors (exponential coordinates), to and from quaternions and matrices.

Conventions (lecture = "Lecture 2: Rigid Body Rotation", §2.3.2 and §2.5.4):

* Axis-angle: ``(axis, angle)`` with ``axis`` a tuple of 3 unit floats and ``angle`` in
  ``[0, pi]`` radians, an active rotation by ``angle`` about ``axis`` (right-hand rule),
  ``R = exp(hat(axis) angle)`` (eq. 2.2).
* Rotation vector: ``angle * axis``, a tuple of 3 floats of norm in ``[0, pi]``; inputs of any
  norm are accepted (norm ``2 pi`` is the identity again).
* At ``angle = 0`` the axis is undefined; we return ``axis = (1.0, 0.0, 0.0)`` and the rotation
  vector ``(0, 0, 0)``, which is continuous there: tiny rotations keep full relative precision
  (a 1e-9 rad rotation vector to about 1e-16 relative).
* At ``angle = pi`` the rotations about ``axis`` and ``-axis`` coincide. The axis returned is
  the direction of the quaternion's vector part once ``w >= 0``; at exactly ``w = 0`` its sign
  is whatever the input had (apply the ``'positive_w'`` sign policy first for a canonical one).

Formulas:

* Quaternion to angle: ``theta = 2 atan2(||v||, |w|)`` after flipping ``q`` to ``w >= 0``,
  never eq. 2.18's ``2 arccos(q0)``, which returns 0 for rotations below about 2e-8 rad and
  loses half the digits everywhere near 0. The axis is ``v / ||v||``, not eq. 2.18's
  ``q / sin(theta/2)``.
* Quaternion to rotation vector: ``v * theta / ||v||``; for ``||v|| < 1e-3 |w|`` the series
  ``theta / ||v|| = (2 / |w|) (1 - s/3 + s^2/5 - s^3/7)``, ``s = ||v||^2 / w^2`` (the Taylor
  series of atan), so no square root, no 0/0 and no loss below 1e-3 rad.
* Rotation vector to quaternion: eq. 2.17, ``(cos(t/2), r sin(t/2) / t)``, ``t = ||r||``; below
  ``t = 1e-3`` the series ``sin(t/2)/t = 1/2 - t^2/48 + t^4/3840 - t^6/645120`` and
  ``cos(t/2) = 1 - t^2/8 + t^4/384 - t^6/46080``.
* Rotation vector to matrix: Rodrigues' formula eq. 2.4 (entries as eq. 2.6),
  ``R = I + A hat(r) + B hat(r)^2`` with ``A = sin(t)/t`` and ``B = (1 - cos t)/t^2``. Below
  ``t = 1e-3`` the series ``A = 1 - t^2/6 + t^4/120 - t^6/5040`` and
  ``B = 1/2 - t^2/24 + t^4/720 - t^6/40320``; above, the unit axis ``u = r / t`` with
  ``sin(t)`` and ``1 - cos(t) = 2 sin^2(t/2)`` (no cancellation; exact for axis-aligned r).
* Matrix to axis-angle or rotation vector: through the quaternion (Shepperd's method,
  :func:`rot_convert.core.quaternion.quaternion_from_matrix`), not eqs. 2.7-2.8: ``arccos`` of
  the trace loses precision near 0 and pi, and ``1 / (2 sin theta)`` is singular at both (the
  representation singularity of the lecture's remark 3 after eq. 2.8), while the quaternion
  path stays accurate to rounding up to exactly pi.

The conversions from quaternions and matrices assume valid input (check it with
:func:`~rot_convert.core.quaternion.check_quaternion`,
:func:`~rot_convert.core.matrix.check_matrix`). Rotation vectors and axis-angle inputs are
checked here (:func:`check_rotation_vector`, as Euler angles are by the conversions from
them): the axis is normalised, and an axis of norm below ``ZERO_NORM`` (1e-12) is rejected as
``'zero_norm'`` unless the angle is 0.
"""

from math import atan2, cos, hypot, sin, sqrt

from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.quaternion import quaternion_from_matrix
from rot_convert.core.quaternion import ZERO_NORM
from rot_convert.core.validation import describe
from rot_convert.core.validation import length_error
from rot_convert.core.validation import real
from rot_convert.core.validation import reals

_new = tuple.__new__  # builds a Quaternion without its Python-level __new__

_INF = float('inf')
# Shared with the batch path (rot_convert.core.batch):
#: Series below a squared angle (or squared tan(theta/2)) of 1e-6.
SMALL_SQUARE = 1e-6
#: Squared norms below this may have lost digits to underflow (use hypot).
TINY_SQUARE = 1e-290
#: Norms below this are rescaled by SCALE_UP (exact) before dividing by them.
TINY_NORM = 1e-145
SCALE_UP = 2.0 ** 600
_IDENTITY_MATRIX = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_DEFAULT_AXIS = (1.0, 0.0, 0.0)
_ROTVEC_FORM = 'a rotation vector of 3 finite numbers (rx, ry, rz) in radians'
_AXIS_FORM = 'an axis of 3 finite numbers (x, y, z)'


def check_rotation_vector(rv) -> tuple:
    """
    Validate a rotation vector and return it as a tuple of 3 floats.

    :raises RotationError: ``'shape'`` (not 3 real numbers) or ``'non_finite'``.
    """
    try:
        x, y, z = rv
    except (TypeError, ValueError):
        raise length_error(rv, _ROTVEC_FORM, 3) from None
    # x * 0 is 0 for every finite x and NaN for NaN and +-Inf.
    if x.__class__ is y.__class__ is z.__class__ is float and x * 0.0 + y * 0.0 + z * 0.0 == 0.0:
        return (x, y, z)
    return reals(rv, 3, _ROTVEC_FORM)


def _check_axis_angle(axis, angle) -> tuple:
    """Return ``(ux, uy, uz, angle)`` with a unit axis, or raise RotationError."""
    ax, ay, az = reals(axis, 3, _AXIS_FORM)
    theta = real(angle, 'a finite angle in radians', angle)
    n = hypot(ax, ay, az)
    if n < ZERO_NORM:
        if theta == 0.0:
            return 1.0, 0.0, 0.0, 0.0
        raise RotationError(
            f'expected an axis of non-zero norm, got {describe(axis)} of norm {n:.3g} '
            f'(below {ZERO_NORM:g}) for the angle {theta!r}', 'zero_norm')
    return ax / n, ay / n, az / n, theta


def axis_angle_from_quaternion(q) -> tuple:
    """
    Return ``(axis, angle)`` of a quaternion, angle in ``[0, pi]``.

    ``angle = 2 atan2(||v||, |w|)``; ``axis = (1, 0, 0)`` for the identity. ``q`` need not be
    exactly unit (the formula is scale invariant) but must not be zero.
    """
    w, x, y, z = q
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    n2 = x * x + y * y + z * z
    if TINY_SQUARE < n2 < _INF:
        n = sqrt(n2)
    else:
        n = hypot(x, y, z)
        if n == 0.0:
            return _DEFAULT_AXIS, 0.0
        if n < TINY_NORM:
            # A subnormal norm has lost digits: normalise the vector part scaled up exactly
            # by a power of two, so that the axis is unit to rounding whatever its size.
            angle = 2.0 * atan2(n, w)
            x, y, z = x * SCALE_UP, y * SCALE_UP, z * SCALE_UP
            n = hypot(x, y, z)
            return (x / n, y / n, z / n), angle
    return (x / n, y / n, z / n), 2.0 * atan2(n, w)


def rotation_vector_from_quaternion(q) -> tuple:
    """
    Return the rotation vector ``angle * axis`` of a quaternion, norm in ``[0, pi]``.

    Series below ``||v|| = 1e-3 |w|`` (full relative precision for tiny rotations), and the
    ``atan2`` form elsewhere (accurate to rounding up to ``pi``).
    """
    w, x, y, z = q
    aw = -w if w < 0.0 else w
    n2 = x * x + y * y + z * z
    w2 = aw * aw
    if n2 < SMALL_SQUARE * w2:
        s = n2 / w2
        f = (2.0 / aw) * (1.0 - s * (1.0 / 3.0 - s * (1.0 / 5.0 - s * (1.0 / 7.0))))
    else:
        if TINY_SQUARE < n2 < _INF:
            n = sqrt(n2)
        else:
            n = hypot(x, y, z)
            if n == 0.0:
                return (0.0, 0.0, 0.0)
        f = 2.0 * atan2(n, aw) / n
    if w < 0.0:
        f = -f
    return (x * f, y * f, z * f)


def quaternion_from_rotation_vector(rv) -> Quaternion:
    """
    Return the unit quaternion of a rotation vector (eq. 2.17).

    ``w < 0`` for rotation vectors longer than ``pi``; apply a sign policy if that matters.

    :raises RotationError: as :func:`check_rotation_vector`, or ``'non_finite'`` if ``||r||``
        overflows to infinity.
    """
    x, y, z = check_rotation_vector(rv)
    t2 = x * x + y * y + z * z
    if t2 < SMALL_SQUARE:
        s = 0.5 - t2 * (1.0 / 48.0 - t2 * (1.0 / 3840.0 - t2 * (1.0 / 645120.0)))
        w = 1.0 - t2 * (1.0 / 8.0 - t2 * (1.0 / 384.0 - t2 * (1.0 / 46080.0)))
        return _new(Quaternion, (w, x * s, y * s, z * s))
    t = sqrt(t2) if t2 < _INF else _overflowed_norm(rv, x, y, z)
    h = 0.5 * t
    s = sin(h)
    return _new(Quaternion, (cos(h), x / t * s, y / t * s, z / t * s))


def _overflowed_norm(rv, x: float, y: float, z: float) -> float:
    """Return the norm of a vector whose squared norm overflowed, or raise 'non_finite'."""
    t = hypot(x, y, z)
    if t == _INF:
        raise RotationError(f'expected {_ROTVEC_FORM}, got {describe(rv)}', 'non_finite')
    return t


def matrix_from_rotation_vector(rv) -> tuple:
    """
    Return the rotation matrix of a rotation vector by Rodrigues' formula (eq. 2.4).

    Below ``t = 1e-3``: ``R = I + A hat(r) + B (r r^T - t^2 I)`` with the series of
    ``A = sin(t)/t`` and ``B = (1 - cos t)/t^2``; above: ``I + sin(t) hat(u) + 2 sin^2(t/2)
    hat(u)^2`` with ``u = r / t``.

    :raises RotationError: as :func:`check_rotation_vector`, or ``'non_finite'`` if ``||r||``
        overflows to infinity.
    """
    x, y, z = check_rotation_vector(rv)
    t2 = x * x + y * y + z * z
    if t2 < SMALL_SQUARE:
        a = 1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 * (1.0 / 5040.0)))
        b = 0.5 - t2 * (1.0 / 24.0 - t2 * (1.0 / 720.0 - t2 * (1.0 / 40320.0)))
    else:
        # Unit axis form, I + sin(t) hat(u) + 2 sin^2(t/2) hat(u)^2: exact for axis-aligned r.
        t = sqrt(t2) if t2 < _INF else _overflowed_norm(rv, x, y, z)
        x /= t
        y /= t
        z /= t
        a = sin(t)
        h = sin(0.5 * t)
        b = 2.0 * h * h
    return _rodrigues(x, y, z, a, b)


def _rodrigues(x: float, y: float, z: float, a: float, b: float) -> tuple:
    """Return ``I + a hat(v) + b hat(v)^2`` for ``v = (x, y, z)`` (lecture eq. 2.4)."""
    bxy = b * x * y
    bxz = b * x * z
    byz = b * y * z
    ax = a * x
    ay = a * y
    az = a * z
    return (
        (1.0 - b * (y * y + z * z), bxy - az, bxz + ay),
        (bxy + az, 1.0 - b * (x * x + z * z), byz - ax),
        (bxz - ay, byz + ax, 1.0 - b * (x * x + y * y)),
    )


def rotation_vector_from_matrix(R) -> tuple:
    """Return the rotation vector of a rotation matrix (through Shepperd's quaternion)."""
    return rotation_vector_from_quaternion(quaternion_from_matrix(R))


def axis_angle_from_matrix(R) -> tuple:
    """Return ``(axis, angle)`` of a rotation matrix (through Shepperd's quaternion)."""
    return axis_angle_from_quaternion(quaternion_from_matrix(R))


def quaternion_from_axis_angle(axis, angle: float) -> Quaternion:
    """
    Return ``(cos(angle/2), axis sin(angle/2))`` (eq. 2.17).

    ``axis`` is normalised; any finite angle is accepted (``w < 0`` beyond ``pi``).

    :raises RotationError: ``'shape'``, ``'non_finite'``, or ``'zero_norm'`` for a zero axis
        with a non-zero angle.
    """
    ux, uy, uz, theta = _check_axis_angle(axis, angle)
    h = 0.5 * theta
    s = sin(h)
    return _new(Quaternion, (cos(h), ux * s, uy * s, uz * s))


def matrix_from_axis_angle(axis, angle: float) -> tuple:
    """
    Return ``I + sin(angle) hat(axis) + (1 - cos(angle)) hat(axis)^2`` (eqs. 2.4, 2.6).

    ``axis`` is normalised; ``1 - cos`` is computed as ``2 sin^2(angle/2)``.

    :raises RotationError: as :func:`quaternion_from_axis_angle`.
    """
    ux, uy, uz, theta = _check_axis_angle(axis, angle)
    if theta == 0.0:
        return _IDENTITY_MATRIX
    h = sin(0.5 * theta)
    return _rodrigues(ux, uy, uz, sin(theta), 2.0 * h * h)


__all__ = [
    'axis_angle_from_matrix', 'axis_angle_from_quaternion', 'check_rotation_vector',
    'matrix_from_axis_angle', 'matrix_from_rotation_vector', 'quaternion_from_axis_angle',
    'quaternion_from_rotation_vector', 'rotation_vector_from_matrix',
    'rotation_vector_from_quaternion',
]
