"""
Euler angles' uncertainty and rates: the Jacobian of the angles, J Sigma J^T, E^-1 omega.

A small rotation ``delta`` (radians, a rotation vector) changes the Euler angles of an
orientation ``R0`` by ``J delta`` to first order, in any of the 24 sequences of
:mod:`rot_convert.core.euler`. Where ``delta`` acts is the ``side``:

* ``'world'``: ``R = exp([delta]x) R0``, a rotation about the fixed (world) axes. This is how
  geometry_msgs documents the orientation part of a pose covariance ("rotation about the
  fixed axes"): PoseWithCovariance, Odometry.
* ``'body'``: ``R = R0 exp([delta]x)``, a rotation about the body axes: a body angular
  velocity ``omega`` (Imu ``angular_velocity``, Odometry ``twist``) integrates as
  ``delta = omega dt``, and :mod:`rot_convert.core.frames` rotates an Imu's
  ``orientation_covariance`` as it rotates body vectors, so that covariance is body side.

``J = d(angles)/d(delta)`` is the inverse of the matrix ``E`` whose columns are the three
rotation axes of the sequence at the orientation, in world or body coordinates, so that

* the covariance of the angles is ``Sigma_euler = J Sigma J^T``
  (:func:`euler_covariance_from_rotation_covariance`), and
* the Euler rates are ``J omega`` (:func:`euler_rates_from_angular_velocity`; with the body
  angular velocity, the side is ``'body'``).

J is derived in closed form, not by differences: the sequence is taken to its canonical case
``'xyz'`` or ``'xyx'`` by the signed axis permutation of
:func:`rot_convert.core.euler.sequence_plan` (the frame ``(e_i, e_j, p e_k)``; an intrinsic
sequence is its reversed extrinsic one with the angles reversed), whose rows of ``E^-1`` are

=============  =========================================  =========================================
canonical      world side (rows for a, b, c)              body side (rows for a, b, c)
=============  =========================================  =========================================
``xyz``        ``(cc, sc, 0)/d``                          ``(1, sa t, ca t)``
               ``(-sc, cc, 0)``                           ``(0, ca, -sa)``
               ``(cc t, sc t, 1)``                        ``(0, sa, ca)/d``
``xyx``        ``(0, sc, -cc)/d``                         ``(1, -sa u, -ca u)``
               ``(0, cc, sc)``                            ``(0, ca, -sa)``
               ``(1, -sc u, cc u)``                       ``(0, sa, ca)/d``
=============  =========================================  =========================================

for ``R = R_z(c) R_y(b) R_x(a)`` (``xyz``) or ``R = R_x(c) R_y(b) R_x(a)`` (``xyx``), with
``sa = sin a`` and so on, ``d = cos b`` (Tait-Bryan) or ``sin b`` (proper Euler), computed
as ``sin(gimbal_margin)`` (accurate near lock), ``t = sin b / d`` and ``u = cos b / d``.
In the canonical frame a Tait-Bryan sequence's third angle is ``p`` times its own (so its
row is multiplied by ``p``), and each row's components are put back on x, y, z.
For the xyz rates this is the familiar ``roll' = wx + tan(pitch) (sin(roll) wy +
cos(roll) wz)``, ``pitch' = cos(roll) wy - sin(roll) wz``, ``yaw' = (sin(roll) wy +
cos(roll) wz) / cos(pitch)``.

Near gimbal lock
    The first and third rows grow as ``1 / sin(gimbal_margin)``: at lock they do not exist
    (only the sum or difference of the first and third angle is defined), and near it a
    first-order propagation of any real uncertainty stops meaning anything long before it
    overflows. The **middle row is a unit vector at every margin**, so the middle angle's
    variance and rate stay bounded and defined. Within the margin at which the singularity
    report says "near gimbal lock" (:func:`rot_convert.core.report.warn_rules`: at lock, or
    ``gimbal_margin < thresholds.gimbal_warn_margin``, 1 degree by default) every function
    here returns a result whose ``values`` is **None** and whose ``middle`` holds the middle
    angle's figure, with ``reason`` ``'near_lock'``, the ``sequence`` and the ``margin``. No
    function returns a partial tuple, NaN or an infinity: a caller publishes the whole
    figure or nothing (a ROS message has no way to say "undefined" but NaN), and can still
    show the middle angle's. At exact lock the middle row is taken at the split of the lock
    rule (third angle 0), the angles :func:`~rot_convert.core.euler.euler_from_quaternion`
    returns. The middle angle folds at its singular value (pitch never exceeds 90 degrees),
    so when the uncertainty is as large as the margin its distribution is not Gaussian;
    the figure is then a first-order one.

Covariances (REP 145)
    A ROS 3x3 covariance is 9 numbers, row-major. :func:`covariance_state` says whether it is
    ``'not_present'`` (``-1`` in ``[0]``), ``'unknown'`` (all zeros) or ``'usable'``; only a
    usable one is propagated. :func:`check_rotation_covariance` validates it: 9 finite real
    numbers (reason ``'shape'``, ``'non_finite'``), symmetric to 1e-6 of the scale of each
    pair and positive semi-definite to 1e-9 in correlation (reason ``'covariance'``, as for
    a negative variance or a REP 145 flag). Its symmetric part is used.

Result values are in radians (squared for a covariance, per second for rates); the
functions never return NaN or an infinity: a result that would not fit a float raises
:class:`~rot_convert.core.errors.RotationError` with reason ``'non_finite'``. The numpy
versions of every function, on N rows, are in
:mod:`rot_convert.core.batch.euler_uncertainty`.
"""

from math import cos, sin, sqrt
from typing import NamedTuple, Optional, Union

from rot_convert.core.errors import RotationError
from rot_convert.core.euler import euler_from_quaternion_with_margin
from rot_convert.core.euler import sequence_plan
from rot_convert.core.quaternion import check_quaternion
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Thresholds
from rot_convert.core.report import warn_rules
from rot_convert.core.validation import reals

__all__ = [
    'COVARIANCE_STATES', 'EulerResult', 'NEAR_LOCK', 'NOT_A_COVARIANCE', 'SIDES',
    'check_angular_velocity', 'check_rotation_covariance', 'check_side', 'covariance_state',
    'euler_covariance_from_rotation_covariance', 'euler_jacobian',
    'euler_rates_from_angular_velocity', 'euler_stddev_from_euler_covariance',
]

#: Where a small rotation acts: ``'world'`` (fixed axes, R = exp(delta) R0) or ``'body'``.
SIDES = ('world', 'body')

#: What a ROS covariance says, by :func:`covariance_state` (REP 145).
COVARIANCE_STATES = ('not_present', 'unknown', 'usable')

#: The ``reason`` of a result whose first and third angle's figures are undefined.
NEAR_LOCK = 'near_lock'

#: The RotationError reason of 9 numbers that are no covariance (not symmetric PSD).
NOT_A_COVARIANCE = 'covariance'

#: Symmetry tolerance, relative to sqrt(S_ii S_jj) of each pair.
SYMMETRY_TOLERANCE = 1e-6
#: Positive semi-definiteness tolerance of the correlation matrix.
PSD_TOLERANCE = 1e-9

_COVARIANCE_FORM = (
    'a rotation covariance: 9 finite numbers, a 3x3 matrix row-major (rad^2), symmetric '
    'positive semi-definite')
_OMEGA_FORM = 'an angular velocity: 3 finite numbers (x, y, z) in rad/s'
_new = tuple.__new__


class EulerResult(NamedTuple):
    """
    One figure of the Euler angles: their Jacobian, covariance, standard deviations or rates.

    ``values``: the whole figure (3 row tuples for a Jacobian, 9 numbers row-major for a
    covariance, 3 numbers for standard deviations and rates, in the order of the sequence's
    angles), or None near gimbal lock. ``middle``: the middle angle's part of it (its row,
    variance, standard deviation or rate), defined at every margin. ``reason``: ``''`` when
    ``values`` is given, :data:`NEAR_LOCK` when it is not. ``sequence``: the canonical
    sequence name; ``margin``: the gimbal margin in radians.
    """

    values: Optional[tuple]
    middle: Union[float, tuple]
    sequence: str
    margin: float
    reason: str

    @property
    def defined(self) -> bool:
        """Return True when the whole figure is given (not near gimbal lock)."""
        return self.values is not None


def check_side(side) -> str:
    """
    Return ``side`` if it is one of :data:`SIDES`.

    :raises RotationError: reason ``'option'`` for anything else.
    """
    if side == 'world' or side == 'body':
        return side
    raise RotationError(
        f'expected a side of the small rotation, one of {", ".join(map(repr, SIDES))}, '
        f'got {side!r}', 'option')


def covariance_state(covariance) -> str:
    """
    Say what a ROS 3x3 covariance (9 numbers, row-major) holds, by REP 145.

    ``'not_present'`` when its first element is -1 (the measurement is absent: the other
    elements mean nothing and are not looked at), ``'unknown'`` when all 9 are zero (the
    covariance is unknown), else ``'usable'`` (to be validated by
    :func:`check_rotation_covariance`).

    :raises RotationError: reason ``'shape'`` unless 9 real numbers.
    """
    values = _fast_floats(covariance, 9)
    if values is None:
        values = reals(covariance, 9, _COVARIANCE_FORM, finite=False)
    if values[0] == -1.0:
        return 'not_present'
    if not any(values):
        return 'unknown'
    return 'usable'


def _covariance_error(values: tuple, problem: str) -> RotationError:
    """Return the error of 9 numbers that are no usable covariance."""
    return RotationError(
        f'expected {_COVARIANCE_FORM}, got {values}: {problem}', NOT_A_COVARIANCE)


def check_rotation_covariance(covariance) -> tuple:
    """
    Validate a usable 3x3 rotation covariance and return its symmetric part, 9 floats.

    :param covariance: 9 real numbers, row-major (``Imu.orientation_covariance`` or the
        rotation block of a 6x6 pose covariance).
    :raises RotationError: ``'shape'`` unless 9 real numbers, ``'non_finite'`` for NaN or an
        infinity, ``'covariance'`` (:data:`NOT_A_COVARIANCE`) for a REP 145 "not present" or
        "unknown" covariance, a negative variance, an asymmetric matrix (beyond
        :data:`SYMMETRY_TOLERANCE` of sqrt(S_ii S_jj)) or one that is not positive
        semi-definite (its correlation matrix's determinant or a correlation beyond
        :data:`PSD_TOLERANCE`).
    """
    values = _fast_floats(covariance, 9)
    if values is not None:
        total = sum(values)
    if values is None or total - total != 0.0:
        # Not 9 floats, or NaN or an infinity (or an overflowing sum): the full checks.
        values = reals(covariance, 9, _COVARIANCE_FORM)
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = values
    if s00 == -1.0:
        raise _covariance_error(values, 'REP 145 "not present" (-1 in [0])')
    if s00 < 0.0 or s11 < 0.0 or s22 < 0.0:
        raise _covariance_error(values, 'a variance on the diagonal is negative')
    if not any(values):
        raise _covariance_error(values, 'REP 145 "unknown" (all zeros)')
    if not (s01 or s10 or s02 or s20 or s12 or s21):
        return values      # diagonal: nothing more to check
    # sqrt(S_ii) sqrt(S_jj), not sqrt(S_ii S_jj): no underflow or overflow of the product.
    d0 = sqrt(s00)
    d1 = sqrt(s11)
    d2 = sqrt(s22)
    g01 = d0 * d1
    g02 = d0 * d2
    g12 = d1 * d2
    if (abs(s01 - s10) > SYMMETRY_TOLERANCE * g01 or abs(s02 - s20) > SYMMETRY_TOLERANCE * g02
            or abs(s12 - s21) > SYMMETRY_TOLERANCE * g12):
        raise _covariance_error(values, 'not symmetric')
    a = 0.5 * (s01 + s10)
    b = 0.5 * (s02 + s20)
    c = 0.5 * (s12 + s21)
    limit = 1.0 + PSD_TOLERANCE
    if abs(a) > limit * g01 or abs(b) > limit * g02 or abs(c) > limit * g12:
        raise _covariance_error(values, 'not positive semi-definite (a correlation above 1)')
    if g01 and g02 and g12:
        r01 = a / g01
        r02 = b / g02
        r12 = c / g12
        det = 1.0 + 2.0 * r01 * r02 * r12 - r01 * r01 - r02 * r02 - r12 * r12
        if det < -PSD_TOLERANCE:
            raise _covariance_error(values, 'not positive semi-definite (negative determinant)')
    return (s00, a, b, a, s11, c, b, c, s22)


def check_angular_velocity(omega) -> tuple:
    """
    Validate an angular velocity and return it as 3 floats (rad/s).

    :raises RotationError: ``'shape'`` unless 3 real numbers, ``'non_finite'`` for NaN or an
        infinity.
    """
    values = _fast_floats(omega, 3)
    if values is not None:
        x, y, z = values
        if (x - x) + (y - y) + (z - z) == 0.0:
            return values
    return reals(omega, 3, _OMEGA_FORM)


def _fast_floats(values, count: int):
    """Return ``values`` as a tuple if it is ``count`` Python floats, else None (no checks)."""
    if values.__class__ is not tuple:
        if values.__class__ is not list:
            return None
        values = tuple(values)
    if len(values) != count:
        return None
    for value in values:
        if value.__class__ is not float:
            return None
    return values


#: The last :func:`_rows` computed: (its arguments, its rows). A message's covariance and
#: rates on one side are of one orientation object, so the second asks for the same rows.
_last_rows: tuple = ((None, None, None, None), None)


def _rows(q, sequence, side: str, thresholds: Thresholds) -> tuple:
    """
    Return ``(canonical name, margin, first row, middle row, third row)`` of J at ``q``.

    The rows are in world or body coordinates (x, y, z), in the order of the sequence's
    angles; near lock the first and third are None. The rows of the last call are given
    again to a call with the very same quaternion and thresholds objects, sequence and side
    (identity, not equality: ``-0.0`` and ``0.0`` stay apart), as the pipeline makes for
    the covariance and the rates of one message; only a tuple, which cannot change between
    two calls, is taken as the same.
    """
    global _last_rows
    (kq, ks, kside, kt), rows = _last_rows
    if q is kq and thresholds is kt and sequence == ks and side == kside:
        return rows
    if not isinstance(q, tuple):
        return _rows_of(q, sequence, side, thresholds)
    rows = _rows_of(q, sequence, side, thresholds)
    _last_rows = ((q, sequence, side, thresholds), rows)
    return rows


def _rows_of(q, sequence, side: str, thresholds: Thresholds) -> tuple:
    """Compute :func:`_rows`."""
    plan = sequence_plan(sequence)
    check_side(side)
    seq, i, j, k, p, proper, extrinsic = plan
    q = check_quaternion(q, thresholds.norm_tolerance, thresholds.max_norm_error)[0]
    (t1, b, t3), margin, locked = euler_from_quaternion_with_margin(q, seq.name)
    a, c = (t1, t3) if extrinsic else (t3, t1)
    world = side == 'world'
    # The angle the middle row turns with: the fixed-order third (world) or first (body),
    # in the canonical frame (e_i, e_j, p e_k), where a Tait-Bryan third angle is p c.
    if world:
        angle = c if (proper or p > 0) else -c
    else:
        angle = a
    cn = cos(angle)
    sn = sin(angle)
    if world:
        mid = (0.0, cn, sn) if proper else (-sn, cn, 0.0)
    else:
        mid = (0.0, cn, -sn)
    near = warn_rules(margin, locked, 0.0, 0.0, 0.0, thresholds)[0]
    if near:
        first = third = None
    else:
        d = sin(margin)
        if proper:
            u = cos(b) / d
            if world:
                first = (0.0, sn / d, -cn / d)
                third = (1.0, -sn * u, cn * u)
            else:
                first = (1.0, -sn * u, -cn * u)
                third = (0.0, sn / d, cn / d)
        else:
            t = sin(b) / d
            if world:
                first = (cn / d, sn / d, 0.0)
                third = (p * cn * t, p * sn * t, float(p))
            else:
                first = (1.0, sn * t, cn * t)
                third = (0.0, p * sn / d, p * cn / d)
        first = _original(first, i, j, k, p)
        third = _original(third, i, j, k, p)
        if not extrinsic:
            first, third = third, first
    return seq.name, margin, first, _original(mid, i, j, k, p), third


def _original(row: tuple, i: int, j: int, k: int, p: int) -> tuple:
    """Return a row on canonical coordinates (e_i, e_j, p e_k) as a row on x, y, z."""
    if k == 2:
        return (row[0], row[1], p * row[2]) if i == 0 else (row[1], row[0], p * row[2])
    if k == 1:
        return (row[0], p * row[2], row[1]) if i == 0 else (row[1], p * row[2], row[0])
    return (p * row[2], row[0], row[1]) if i == 1 else (p * row[2], row[1], row[0])


def _finite(values, what: str) -> None:
    """Raise RotationError 'non_finite' if a computed figure overflowed."""
    total = sum(values)
    if total - total == 0.0:
        return          # all finite (an inf or NaN makes the sum inf or NaN)
    for value in values:
        if value - value != 0.0:
            raise RotationError(
                f'{what} overflows a float: the input is too large to propagate', 'non_finite')


def euler_jacobian(q, sequence: str = 'xyz', side: str = 'world',
                   thresholds: Thresholds = DEFAULT_THRESHOLDS) -> EulerResult:
    """
    Return ``J = d(angles)/d(delta)`` at the orientation ``q``: 3 rows, one per angle.

    :param q: quaternion ``(w, x, y, z)``, validated and normalised as
        :func:`~rot_convert.core.quaternion.check_quaternion` does.
    :param sequence: one of :data:`~rot_convert.core.euler.SEQUENCES` or ``'rpy'``.
    :param side: ``'world'`` (``R = exp([delta]x) R0``) or ``'body'`` (``R0 exp([delta]x)``).
    :param thresholds: ``gimbal_warn_margin`` decides "near lock"; the norm limits apply to q.
    :returns: an :class:`EulerResult`; ``values`` the 3 rows (each 3 floats on x, y, z),
        ``middle`` the middle row.
    :raises RotationError: ``'sequence'``, ``'option'`` (side), or the quaternion's reasons.
    """
    name, margin, first, mid, third = _rows(q, sequence, side, thresholds)
    if first is None:
        return _new(EulerResult, (None, mid, name, margin, NEAR_LOCK))
    return _new(EulerResult, ((first, mid, third), mid, name, margin, ''))


def _times(s: tuple, row: tuple) -> tuple:
    """Return ``S row^T`` for a symmetric S given as 9 floats row-major."""
    r0, r1, r2 = row
    return (s[0] * r0 + s[1] * r1 + s[2] * r2,
            s[3] * r0 + s[4] * r1 + s[5] * r2,
            s[6] * r0 + s[7] * r1 + s[8] * r2)


def euler_covariance_from_rotation_covariance(
    q,
    covariance,
    sequence: str = 'xyz',
    side: str = 'world',
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> EulerResult:
    """
    Return the covariance of the Euler angles, ``J Sigma J^T``, of an orientation covariance.

    :param q: quaternion ``(w, x, y, z)``: the orientation the covariance is about.
    :param covariance: ``Sigma``, 9 numbers row-major (rad^2), of the small rotation
        ``delta`` on ``side``: ``'world'`` for geometry_msgs poses (fixed axes), ``'body'``
        for an Imu as this package's frame step treats it.
    :param sequence: one of :data:`~rot_convert.core.euler.SEQUENCES` or ``'rpy'``.
    :param side: ``'world'`` or ``'body'``.
    :param thresholds: ``gimbal_warn_margin`` decides "near lock"; the norm limits apply to q.
    :returns: an :class:`EulerResult`; ``values`` 9 floats row-major (rad^2, exactly
        symmetric), ``middle`` the middle angle's variance.
    :raises RotationError: ``'sequence'``, ``'option'``, the quaternion's reasons, those of
        :func:`check_rotation_covariance`, or ``'non_finite'`` if the result overflows.
    """
    s = check_rotation_covariance(covariance)
    name, margin, first, mid, third = _rows(q, sequence, side, thresholds)
    m0, m1, m2 = mid
    b0, b1, b2 = _times(s, mid)
    vm = m0 * b0 + m1 * b1 + m2 * b2
    if first is None:
        _finite((vm,), 'the Euler covariance')
        return _new(EulerResult, (None, vm, name, margin, NEAR_LOCK))
    f0, f1, f2 = first
    h0, h1, h2 = third
    a0, a1, a2 = _times(s, first)
    c0, c1, c2 = _times(s, third)
    c01 = m0 * a0 + m1 * a1 + m2 * a2
    c02 = h0 * a0 + h1 * a1 + h2 * a2
    c12 = h0 * b0 + h1 * b1 + h2 * b2
    values = (f0 * a0 + f1 * a1 + f2 * a2, c01, c02, c01, vm, c12, c02, c12,
              h0 * c0 + h1 * c1 + h2 * c2)
    _finite(values, 'the Euler covariance')
    return _new(EulerResult, (values, vm, name, margin, ''))


def euler_stddev_from_euler_covariance(result: EulerResult) -> EulerResult:
    """
    Return the standard deviations of the angles: the square roots of the diagonal.

    :param result: what :func:`euler_covariance_from_rotation_covariance` returned.
    :returns: an :class:`EulerResult` with 3 floats (rad) as ``values`` (None near lock, as
        in ``result``) and the middle angle's standard deviation as ``middle``. A variance
        below zero by rounding (a singular covariance) gives 0.
    """
    middle = sqrt(max(result.middle, 0.0))
    values = result.values
    if values is not None:
        values = (sqrt(max(values[0], 0.0)), middle, sqrt(max(values[8], 0.0)))
    return _new(EulerResult, (values, middle, result.sequence, result.margin, result.reason))


def euler_rates_from_angular_velocity(
    q,
    angular_velocity,
    sequence: str = 'xyz',
    side: str = 'body',
    thresholds: Thresholds = DEFAULT_THRESHOLDS,
) -> EulerResult:
    """
    Return the rates of the Euler angles, ``E(angles)^-1 omega``, of an angular velocity.

    :param q: quaternion ``(w, x, y, z)``: the orientation at which the body turns.
    :param angular_velocity: ``omega`` (rad/s): in body axes for ``side='body'`` (Imu
        ``angular_velocity``, Odometry ``twist.twist.angular``), in world axes for
        ``'world'``.
    :param sequence: one of :data:`~rot_convert.core.euler.SEQUENCES` or ``'rpy'``.
    :param side: ``'body'`` (default) or ``'world'``.
    :param thresholds: ``gimbal_warn_margin`` decides "near lock"; the norm limits apply to q.
    :returns: an :class:`EulerResult`; ``values`` the 3 rates (rad/s) in the order of the
        sequence's angles, ``middle`` the middle angle's rate.
    :raises RotationError: ``'sequence'``, ``'option'``, the quaternion's reasons, those of
        :func:`check_angular_velocity`, or ``'non_finite'`` if the result overflows.
    """
    w = check_angular_velocity(angular_velocity)
    name, margin, first, mid, third = _rows(q, sequence, side, thresholds)
    rm = mid[0] * w[0] + mid[1] * w[1] + mid[2] * w[2]
    if first is None:
        _finite((rm,), 'the Euler rates')
        return _new(EulerResult, (None, rm, name, margin, NEAR_LOCK))
    values = (first[0] * w[0] + first[1] * w[1] + first[2] * w[2], rm,
              third[0] * w[0] + third[1] * w[1] + third[2] * w[2])
    _finite(values, 'the Euler rates')
    return _new(EulerResult, (values, rm, name, margin, ''))
