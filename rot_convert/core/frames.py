"""
Frame conventions: the world and body axes an orientation is given in, and a mounting rotation.

A driver states its orientation ``R_in``, the attitude of its body frame in its world frame,
in the axes it was built for. ROS (REP 103) wants ENU world axes and a forward-left-up body.
This module turns the first into the second, once per message, from three settings:

* the input world frame, one of :data:`WORLD_FRAMES`: ``enu`` (x east, y north, z up),
  ``ned`` (x north, y east, z down) or ``nwu`` (x north, y west, z up);
* the input body frame, one of :data:`BODY_FRAMES`: ``flu`` (x forward, y left, z up) or
  ``frd`` (x forward, y right, z down);
* the mounting: roll, pitch, yaw in degrees (REP 103: extrinsic x, y, z) of the sensor's
  body frame, once the body frame is made FLU, relative to the output body frame. These
  are the angles a ``static_transform_publisher`` from the output frame (``base_link``) to
  the sensor frame (``imu_link``) states.

:func:`frame_correction` builds a :class:`FrameCorrection` from them once. It holds

* ``W``, the rotation that takes input world coordinates to ENU coordinates, and
* ``B``, the rotation that takes output-body coordinates to input-body coordinates:
  ``B = F^T M^T`` with ``F`` the FRD -> FLU flip (a half turn about x, or the identity)
  and ``M`` the mounting,

so that the orientation of the output body in ENU is ``R_out = W R_in B`` (quaternions
``q_out = q_W (x) q_in (x) q_B``, Hamilton, w, x, y, z, computed as one 4x4 product
``Q+(q_W) Q(+)(q_B) q_in``). :func:`describe_correction` says it in words for a log line.
Vectors measured in the input body frame (angular velocity, linear acceleration, the
linear and angular twist of an Odometry, which is given in its ``child_frame_id``, and the
magnetic field) are taken into the output body frame by ``A = B^T = M F``; their 3x3
covariances become ``A S A^T``, as tf2_sensor_msgs' Imu ``doTransform`` does, and so does
``orientation_covariance`` (it rotates as the body rates do). A 3x3 covariance whose first
element is -1 (REP 145: "not present") is returned untouched.

Positions and translations are in the world frame (the header's ``frame_id``: a pose's
position, an Odometry's ``pose.pose.position``, a Transform's ``translation``, each position
of a PoseArray): ``p_out = W p_in``. The 6x6 covariances of geometry_msgs are row-major,
position (or linear) first, then the rotation about the fixed x, y, z axes:

* a pose covariance is in the header's world frame: ``T S T^T`` with
  ``T = blockdiag(W, W)``;
* a twist covariance (Odometry's) is in the body frame: ``T S T^T`` with
  ``T = blockdiag(A, A)``.

Each of the four 3x3 blocks ``S_ij`` becomes ``R S_ij R^T``, so a symmetric covariance stays
symmetric and positive semi-definite to rounding, and one that is all zeros (ROS's
"unknown") stays all zeros. geometry_msgs has no "not present" flag: a -1 in a 6x6
covariance is a number and is rotated as one. An asymmetric covariance is rotated as given,
not repaired. No result holds a negative zero (0.0 is added: ``-0.0 + 0.0`` is ``0.0``).

The lever arm of a sensor mounted away from the output body frame's origin is not applied:
vectors and covariances are rotated, never moved. An accelerometer off the centre of a
turning vehicle measures a centripetal term that stays in its reading, its twist is that of
the sensor's point, and a position stays that of the input body's origin, not of the output
body's.

Quarter turns are exact: a mounting angle that is a multiple of 90 degrees gives a sine and
cosine of exactly 0 and +-1, so a mounting of ``(0, 0, 360)`` is the identity and a
mounting of ``(180, 0, 0)`` flips signs without rounding.

When ``W`` and ``B`` are both the identity (the defaults), :attr:`FrameCorrection.is_identity`
is True and every function here returns its input object itself: the default path does no
arithmetic. When only ``B`` is the identity, body vectors and their covariances are
returned as given; when only ``W`` is, positions and pose covariances are. Where ``W`` or
``A`` is a signed permutation (NED, NWU, FRD, quarter-turn mountings) a covariance is
rotated by reordering its elements and changing signs: exact, with no rounding (and no
``0 * inf``).

The per-message functions do not validate their input (the caller has: they run once per
message); :func:`frame_correction` and the ``check_*`` functions validate the settings and
raise :class:`~rot_convert.core.errors.RotationError` naming what was expected and got.
The numpy forms for N quaternions and N positions are
:func:`rot_convert.core.batch.output_quaternions_from_input` and
:func:`~rot_convert.core.batch.output_positions_from_input`.
"""

from dataclasses import dataclass
from functools import lru_cache
from math import cos, fmod, radians, sin, sqrt
from typing import Callable, Optional

from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import matrix_multiply
from rot_convert.core.matrix import matrix_transpose
from rot_convert.core.quaternion import left_compound_matrix
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.quaternion import quaternion_conjugate
from rot_convert.core.quaternion import quaternion_multiply
from rot_convert.core.quaternion import right_compound_matrix
from rot_convert.core.validation import reals

__all__ = [
    'BODY_FRAMES', 'FrameCorrection', 'IDENTITY_CORRECTION', 'WORLD_FRAMES',
    'check_body_frame', 'check_mounting', 'check_world_frame', 'describe_correction',
    'frame_correction', 'output_covariance_from_input', 'output_pose_covariance_from_input',
    'output_position_from_input', 'output_quaternion_from_input',
    'output_twist_covariance_from_input', 'output_vector_from_input',
    'output_world_covariance_from_input',
]

_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_new = tuple.__new__
_H = sqrt(0.5)

#: World frames by name: their axes in words, the matrix whose columns are the frame's x, y,
#: z axes in ENU coordinates (it takes coordinates in the frame to ENU coordinates) and its
#: quaternion (w, x, y, z).
WORLD_AXES = {
    'enu': ('x east, y north, z up', _IDENTITY, Quaternion(1.0, 0.0, 0.0, 0.0)),
    'ned': ('x north, y east, z down',
            ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, -1.0)), Quaternion(0.0, _H, _H, 0.0)),
    'nwu': ('x north, y west, z up',
            ((0.0, -1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)), Quaternion(_H, 0.0, 0.0, _H)),
}

#: Body frames by name: their axes in words, the matrix whose columns are the frame's x, y,
#: z axes in FLU coordinates and its quaternion.
BODY_AXES = {
    'flu': ('x forward, y left, z up', _IDENTITY, Quaternion(1.0, 0.0, 0.0, 0.0)),
    'frd': ('x forward, y right, z down',
            ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, -1.0)), Quaternion(0.0, 1.0, 0.0, 0.0)),
}

#: The input world frames, the first the default (REP 103).
WORLD_FRAMES = tuple(WORLD_AXES)
#: The input body frames, the first the default (REP 103).
BODY_FRAMES = tuple(BODY_AXES)

_MOUNTING_FORM = 'a mounting rotation: roll, pitch, yaw in degrees, 3 finite numbers'
#: (cos, sin) of the multiples of 45 degrees, exactly 0, +-1 and +-sqrt(1/2).
_EIGHTH_TURNS = ((1.0, 0.0), (_H, _H), (0.0, 1.0), (-_H, _H),
                 (-1.0, 0.0), (-_H, -_H), (0.0, -1.0), (_H, -_H))


@dataclass(frozen=True, slots=True)
class FrameCorrection:
    """
    The rotations that take an orientation from its input frames to ENU and the output body.

    Build it with :func:`frame_correction`. ``world`` and ``body`` are the unit quaternions
    (w, x, y, z) of ``W`` and ``B``; ``quaternion_matrix`` is the 4x4 matrix
    ``Q+(q_W) Q(+)(q_B)`` (rows), so that ``q_W (x) q (x) q_B`` is one matrix-vector product;
    ``vector_matrix`` is ``A = B^T`` (rows), which takes input-body vectors to the output
    body frame, and ``vector_matrix_t`` its transpose. When ``A`` is a signed permutation
    (FRD and quarter-turn mountings: every entry 0 or +-1), ``covariance_plan`` gives each
    of the 9 output covariance elements as ``(input index, sign)``, so that ``A S A^T`` is
    a reordering with sign changes: exact, and an infinite variance stays infinite (no
    ``0 * inf``); otherwise it is None.
    ``world_is_identity`` and ``body_is_identity`` say which of ``W`` and ``B`` is exactly
    the identity; ``is_identity`` both. ``world_matrix`` is ``W`` (rows), which takes
    input-world positions to ENU.
    ``pose_covariance_reordering`` and ``twist_covariance_reordering`` rotate the 36
    elements of a 6x6 covariance under ``blockdiag(W, W)`` and ``blockdiag(A, A)`` by
    reordering them with sign changes when ``W``, resp. ``A``, is a signed permutation (as
    ``covariance_plan``); else they are None. ``world_covariance_plan`` is the plan of
    ``W S W^T`` for a 3x3 ``S``: every world frame's ``W`` is a signed permutation.
    """

    world_frame: str
    body_frame: str
    mounting_rpy_deg: tuple
    world: Quaternion
    body: Quaternion
    quaternion_matrix: tuple
    vector_matrix: tuple
    vector_matrix_t: tuple
    covariance_plan: Optional[tuple]
    world_is_identity: bool
    body_is_identity: bool
    is_identity: bool
    world_matrix: tuple
    pose_covariance_reordering: Optional[Callable]
    twist_covariance_reordering: Optional[Callable]
    world_covariance_plan: tuple


def _frame_name(value, frames: tuple, what: str, parameter: str) -> str:
    """Return the canonical (lower case) name of a frame, or raise naming the choices."""
    if isinstance(value, str) and value.lower() in frames:
        return value.lower()
    raise RotationError(
        f'{parameter}: expected {what}, one of {", ".join(map(repr, frames))}, got {value!r}',
        'option')


def check_world_frame(value, parameter: str = 'input_world_frame') -> str:
    """
    Return the canonical name of an input world frame (any letter case is accepted).

    :param parameter: the setting's name, which the error message starts with.
    :raises RotationError: ``'option'`` for anything not in :data:`WORLD_FRAMES`.
    """
    return _frame_name(value, WORLD_FRAMES, 'a world frame', parameter)


def check_body_frame(value, parameter: str = 'input_body_frame') -> str:
    """
    Return the canonical name of an input body frame (any letter case is accepted).

    :param parameter: the setting's name, which the error message starts with.
    :raises RotationError: ``'option'`` for anything not in :data:`BODY_FRAMES`.
    """
    return _frame_name(value, BODY_FRAMES, 'a body frame', parameter)


def check_mounting(value, parameter: str = 'mounting_rpy_deg') -> tuple:
    """
    Return a mounting (roll, pitch, yaw in degrees) as 3 floats.

    :param parameter: the setting's name, which the error message starts with.
    :raises RotationError: ``'shape'`` unless 3 real numbers, ``'non_finite'`` for NaN or
        infinite angles.
    """
    try:
        return reals(value, 3, _MOUNTING_FORM)
    except RotationError as error:
        raise RotationError(f'{parameter}: {error}', error.reason) from None


def _cos_sin_degrees(degrees: float) -> tuple:
    """Return (cos, sin) of an angle in degrees, exact at the multiples of 45 degrees."""
    turn = fmod(degrees, 360.0)     # exact
    if fmod(turn, 45.0) == 0.0:
        return _EIGHTH_TURNS[int(turn // 45.0) % 8]
    angle = radians(turn)
    return cos(angle), sin(angle)


def _mounting_matrix(roll: float, pitch: float, yaw: float) -> tuple:
    """Return ``M = R_z(yaw) R_y(pitch) R_x(roll)`` of angles in degrees (REP 103, xyz)."""
    cr, sr = _cos_sin_degrees(roll)
    cp, sp = _cos_sin_degrees(pitch)
    cy, sy = _cos_sin_degrees(yaw)
    rx = ((1.0, 0.0, 0.0), (0.0, cr, -sr), (0.0, sr, cr))
    ry = ((cp, 0.0, sp), (0.0, 1.0, 0.0), (-sp, 0.0, cp))
    rz = ((cy, -sy, 0.0), (sy, cy, 0.0), (0.0, 0.0, 1.0))
    return matrix_multiply(rz, matrix_multiply(ry, rx))


def _mounting_quaternion(roll: float, pitch: float, yaw: float) -> Quaternion:
    """Return the quaternion of :func:`_mounting_matrix`, from the exact half angles."""
    cr, sr = _cos_sin_degrees(0.5 * roll)
    cp, sp = _cos_sin_degrees(0.5 * pitch)
    cy, sy = _cos_sin_degrees(0.5 * yaw)
    return quaternion_multiply(
        Quaternion(cy, 0.0, 0.0, sy),
        quaternion_multiply(Quaternion(cp, 0.0, sp, 0.0), Quaternion(cr, sr, 0.0, 0.0)))


def _covariance_plan(a: tuple) -> Optional[tuple]:
    """Return the (index, sign) of each element of ``A S A^T`` for a signed permutation A."""
    columns = []
    for row in a:
        nonzero = [column for column, value in enumerate(row) if value != 0.0]
        if len(nonzero) != 1 or abs(row[nonzero[0]]) != 1.0:
            return None
        columns.append(nonzero[0])
    # (A S A^T)[i][j] = A[i][ci] A[j][cj] S[ci][cj]
    return tuple((3 * columns[i] + columns[j], a[i][columns[i]] * a[j][columns[j]])
                 for i in range(3) for j in range(3))


@lru_cache(maxsize=None)
def _block_reordering(plan: Optional[tuple]) -> Optional[Callable]:
    """
    Return the exact rotation of a 6x6 covariance under ``blockdiag(R, R)``, R a signed perm.

    ``plan`` is R's 3x3 plan (:func:`_covariance_plan`), or None for no signed permutation
    (then None). Each 3x3 block ``S_ij`` becomes ``R S_ij R^T``: element (r, c) of a block
    is the same block's element at the 3x3 plan's index, with its sign. The function runs
    once per message, so it is compiled once (as namedtuple builds its class) to one tuple
    of 36 terms ``c + 0.0`` or ``0.0 - c``, none of them -0.0 or ``0 * inf``: faster than
    a loop over the plan. Only integers from the plan enter the compiled text.
    """
    if plan is None:
        return None
    terms = []
    for block_row in (0, 3):
        for row in range(3):
            for block_column in (0, 3):
                for index, sign in plan[3 * row:3 * row + 3]:
                    source = f'c{6 * (block_row + index // 3) + block_column + index % 3}'
                    terms.append(f'{source} + 0.0' if sign > 0 else f'0.0 - {source}')
    names = ', '.join(f'c{k}' for k in range(36))
    namespace = {}
    exec(f'def reordered(covariance):\n    {names} = covariance\n'
         f'    return ({", ".join(terms)})\n', namespace)
    return namespace['reordered']


def frame_correction(input_world_frame: str = 'enu', input_body_frame: str = 'flu',
                     mounting_rpy_deg=(0.0, 0.0, 0.0)) -> FrameCorrection:
    """
    Build the correction of the given input frames and mounting (validated).

    :param input_world_frame: one of :data:`WORLD_FRAMES`, any letter case.
    :param input_body_frame: one of :data:`BODY_FRAMES`, any letter case.
    :param mounting_rpy_deg: roll, pitch, yaw in degrees of the sensor frame (made FLU)
        relative to the output body frame, REP 103 extrinsic x, y, z.
    :raises RotationError: ``'option'`` for an unknown frame, ``'shape'`` or
        ``'non_finite'`` for a mounting that is not 3 finite numbers.
    """
    world_frame = check_world_frame(input_world_frame)
    body_frame = check_body_frame(input_body_frame)
    mounting = check_mounting(mounting_rpy_deg)
    _, w, q_w = WORLD_AXES[world_frame]
    _, f, q_f = BODY_AXES[body_frame]
    # A = M F: input-body coordinates -> FLU sensor coordinates -> output-body coordinates.
    # The matrix (exact for quarter turns) decides what is the identity; the quaternions
    # are built from exact half angles, not from the matrix, to keep sqrt(1/2) exact.
    a = matrix_multiply(_mounting_matrix(*mounting), f)
    q_b = quaternion_conjugate(quaternion_multiply(_mounting_quaternion(*mounting), q_f))
    world_is_identity = w == _IDENTITY
    body_is_identity = a == _IDENTITY
    left = left_compound_matrix(q_w)
    right = right_compound_matrix(q_b)
    product = tuple(tuple(sum(left[i][k] * right[k][j] for k in range(4)) for j in range(4))
                    for i in range(4))
    plan = _covariance_plan(a)
    world_plan = _covariance_plan(w)
    return FrameCorrection(
        world_frame, body_frame, mounting, q_w, q_b, product, a, matrix_transpose(a),
        plan, world_is_identity, body_is_identity,
        world_is_identity and body_is_identity, w,
        _block_reordering(world_plan), _block_reordering(plan), world_plan)


#: The default correction (ENU, FLU, no mounting): the identity.
IDENTITY_CORRECTION = frame_correction()


def output_quaternion_from_input(correction: FrameCorrection, q):
    """
    Return ``q_W (x) q (x) q_B``: the orientation ``q`` (w, x, y, z) in ENU and the output body.

    ``q`` itself when the correction is the identity. The norm of ``q`` is kept. The four
    components may be numpy arrays (the batch path passes the columns of N quaternions).
    """
    if correction.is_identity:
        return q
    (a, b, c, d), (e, f, g, h), (i, j, k, m), (n, o, p, r) = correction.quaternion_matrix
    w, x, y, z = q
    return _new(Quaternion, (a * w + b * x + c * y + d * z,
                             e * w + f * x + g * y + h * z,
                             i * w + j * x + k * y + m * z,
                             n * w + o * x + p * y + r * z))


def output_vector_from_input(correction: FrameCorrection, v):
    """
    Return ``A v``: a vector measured in the input body frame, in the output body frame.

    For angular velocity and linear acceleration (specific force: at rest and level it is
    +9.81 m/s^2 on z in FLU), the linear and angular twist of an Odometry (given in its
    ``child_frame_id``, the body) and the magnetic field. ``v`` itself when ``B`` is the
    identity; no component of the result is -0.0.
    """
    if correction.body_is_identity:
        return v
    return _rotated(correction.vector_matrix, v)


def output_position_from_input(correction: FrameCorrection, p):
    """
    Return ``W p``: a position or translation in the input world frame, in ENU.

    For the position of a pose, an Odometry's ``pose.pose.position``, a Transform's
    ``translation`` and each position of a PoseArray (they are in the header's world
    frame). ``p`` itself when ``W`` is the identity; no component of the result is -0.0.
    The components may be numpy arrays (the batch path passes the columns of N positions).
    """
    if correction.world_is_identity:
        return p
    return _rotated(correction.world_matrix, p)


def _rotated(m: tuple, v):
    """Return ``m v`` of a 3x3 matrix (rows) and a 3-vector, with 0.0 added (no -0.0)."""
    (m11, m12, m13), (m21, m22, m23), (m31, m32, m33) = m
    x, y, z = v
    return (m11 * x + m12 * y + m13 * z + 0.0,
            m21 * x + m22 * y + m23 * z + 0.0,
            m31 * x + m32 * y + m33 * z + 0.0)


def output_covariance_from_input(correction: FrameCorrection, covariance):
    """
    Return ``A S A^T`` of a 3x3 covariance given as 9 numbers, row-major (as in sensor_msgs).

    The same rotation as :func:`output_vector_from_input`, for the covariances of the
    angular velocity, the linear acceleration and the orientation. ``covariance`` itself
    when ``B`` is the identity or when its first element is -1 (REP 145: not present).
    """
    if correction.body_is_identity or covariance[0] == -1.0:
        return covariance
    plan = correction.covariance_plan
    if plan is not None:
        return tuple([sign * covariance[index] for index, sign in plan])
    s = (tuple(covariance[0:3]), tuple(covariance[3:6]), tuple(covariance[6:9]))
    rows = matrix_multiply(matrix_multiply(correction.vector_matrix, s),
                           correction.vector_matrix_t)
    return rows[0] + rows[1] + rows[2]


def output_world_covariance_from_input(correction: FrameCorrection, covariance):
    """
    Return ``W S W^T`` of a 3x3 covariance in the input world frame (9 numbers, row-major).

    For a covariance of the small rotation about the fixed axes (the rotation block of a
    pose covariance, and ``rot-convert --covariance-side world``): the rotation block of
    :func:`output_pose_covariance_from_input`, bit for bit. ``W`` is a signed permutation,
    so the result is a reordering with sign changes: exact, an infinite variance stays
    infinite and no element is -0.0. ``covariance`` itself when ``W`` is the identity; a -1
    in element 0 is moved as any number.
    """
    if correction.world_is_identity:
        return covariance
    return tuple([covariance[index] + 0.0 if sign > 0 else 0.0 - covariance[index]
                  for index, sign in correction.world_covariance_plan])


def output_pose_covariance_from_input(correction: FrameCorrection, covariance):
    """
    Return ``T S T^T``, ``T = blockdiag(W, W)``, of a 6x6 pose covariance (36, row-major).

    geometry_msgs' PoseWithCovariance order: x, y, z, then the rotation about the fixed x,
    y, z axes, in the header's world frame. ``covariance`` itself when ``W`` is the
    identity; else a tuple of 36 floats, none of them -0.0. A -1 in element 0 is rotated
    as any number (geometry_msgs gives it no meaning).
    """
    if correction.world_is_identity:
        return covariance
    return _rotated_6x6(correction.world_matrix, correction.pose_covariance_reordering,
                        covariance)


def output_twist_covariance_from_input(correction: FrameCorrection, covariance):
    """
    Return ``T S T^T``, ``T = blockdiag(A, A)``, of a 6x6 twist covariance (36, row-major).

    geometry_msgs' TwistWithCovariance order: linear x, y, z, then angular x, y, z, in the
    body frame (an Odometry's ``child_frame_id``). ``covariance`` itself when ``B`` is the
    identity; else a tuple of 36 floats, none of them -0.0.
    """
    if correction.body_is_identity:
        return covariance
    return _rotated_6x6(correction.vector_matrix, correction.twist_covariance_reordering,
                        covariance)


def _rotated_6x6(m: tuple, reordering: Optional[Callable], covariance) -> tuple:
    """
    Return ``blockdiag(m, m) S blockdiag(m, m)^T`` of 36 numbers, with 0.0 added (no -0.0).

    By the reordering with sign changes when there is one (m a signed permutation); else
    each 3x3 block ``S_ij`` becomes ``(m S_ij) m^T``, written out: the numbers of two
    :func:`~rot_convert.core.matrix.matrix_multiply` calls a block, in less time.
    """
    if reordering is not None:
        return reordering(covariance)
    (a, b, c), (d, e, f), (g, h, i) = m
    s = tuple(covariance)
    blocks = []
    for k in (0, 3, 18, 21):
        s11, s12, s13 = s[k:k + 3]
        s21, s22, s23 = s[k + 6:k + 9]
        s31, s32, s33 = s[k + 12:k + 15]
        u11, u12, u13 = a * s11 + b * s21 + c * s31, a * s12 + b * s22 + c * s32, \
            a * s13 + b * s23 + c * s33
        u21, u22, u23 = d * s11 + e * s21 + f * s31, d * s12 + e * s22 + f * s32, \
            d * s13 + e * s23 + f * s33
        u31, u32, u33 = g * s11 + h * s21 + i * s31, g * s12 + h * s22 + i * s32, \
            g * s13 + h * s23 + i * s33
        blocks.append((
            (u11 * a + u12 * b + u13 * c + 0.0, u11 * d + u12 * e + u13 * f + 0.0,
             u11 * g + u12 * h + u13 * i + 0.0),
            (u21 * a + u22 * b + u23 * c + 0.0, u21 * d + u22 * e + u23 * f + 0.0,
             u21 * g + u22 * h + u23 * i + 0.0),
            (u31 * a + u32 * b + u33 * c + 0.0, u31 * d + u32 * e + u33 * f + 0.0,
             u31 * g + u32 * h + u33 * i + 0.0)))
    top, top_right, bottom, bottom_right = blocks
    return (top[0] + top_right[0] + top[1] + top_right[1] + top[2] + top_right[2]
            + bottom[0] + bottom_right[0] + bottom[1] + bottom_right[1] + bottom[2]
            + bottom_right[2])


def _angle_text(degrees: float) -> str:
    """Format a mounting angle in degrees the short way (90, -12.5, 0)."""
    return f'{degrees + 0.0:.12g}'


def describe_correction(correction: FrameCorrection, output_frame_id: str = '') -> str:
    """
    Say in words what a correction does, for the start-up log and diagnostics.

    For example ``input NED/FRD, mounting rpy (0, 0, 90) deg -> output ENU/FLU base_link``;
    with an empty ``output_frame_id`` the line ends in ``ENU/FLU`` (the input's frame_id is
    kept).
    """
    mounting = ', '.join(map(_angle_text, correction.mounting_rpy_deg))
    output = f'ENU/FLU {output_frame_id}' if output_frame_id else 'ENU/FLU'
    return (f'input {correction.world_frame.upper()}/{correction.body_frame.upper()}, '
            f'mounting rpy ({mounting}) deg -> output {output}')
