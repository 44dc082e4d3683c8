"""
Euler angle arrays (N, 3) in radians: the batch counterpart of :mod:`rot_convert.core.euler`.

Quaternions from angles in any of the 24 sequences, and angles with the gimbal margin and
lock flag from quaternions or matrices, by the scalar path's formulas, ranges and lock rule.
"""


import numpy as np

from rot_convert.core.batch.shared import _entries
from rot_convert.core.batch.shared import _norm
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.euler import HALF_PI
from rot_convert.core.euler import PI
from rot_convert.core.euler import sequence_plan
from rot_convert.core.euler import TAU
from rot_convert.core.report import GIMBAL_LOCK_EPS


def _signed(value: np.ndarray, p: int) -> np.ndarray:
    """Return p * value for p = +-1 (exact)."""
    return value if p > 0 else -value


@_quiet
def _quaternion_from_euler(angles, sequence: str = 'xyz') -> np.ndarray:
    """
    Return unit quaternions (N, 4) of Euler angles (N, 3) in radians in ``sequence``.

    Extrinsic 'abc': q = q_c(t3) q_b(t2) q_a(t1); intrinsic 'ABC': q = q_A(t1) q_B(t2) q_C(t3);
    the product written out as in :func:`rot_convert.core.euler.quaternion_from_euler`.
    """
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    e = np.asarray(angles, dtype=np.float64)
    if extrinsic:
        a, b, c = e[:, 0], e[:, 1], e[:, 2]
    else:
        a, b, c = e[:, 2], e[:, 1], e[:, 0]
    ha, hb, hc = 0.5 * a, 0.5 * b, 0.5 * c
    ca, sa = np.cos(ha), np.sin(ha)
    cb, sb = np.cos(hb), np.sin(hb)
    cc, sc = np.cos(hc), np.sin(hc)
    out = np.empty((e.shape[0], 4))
    if proper:
        out[:, 0] = cb * (cc * ca - sc * sa)
        out[:, 1 + i] = cb * (cc * sa + sc * ca)
        out[:, 1 + j] = sb * (cc * ca + sc * sa)
        out[:, 1 + k] = _signed(sb, p) * (sc * ca - cc * sa)
    else:
        sc = _signed(sc, p)
        ccb, scb, csb, ssb = cc * cb, sc * cb, cc * sb, sc * sb
        out[:, 0] = ccb * ca + ssb * sa
        out[:, 1 + i] = ccb * sa - ssb * ca
        out[:, 1 + j] = csb * ca + scb * sa
        out[:, 1 + k] = _signed(scb * ca - csb * sa, p)
    return out


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Map angles in [-2 pi, 2 pi] into (-pi, pi], in place (exact, as euler._wrap)."""
    angle -= TAU * (angle > PI)
    angle += TAU * (angle <= -PI)
    return angle


def _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic) -> tuple:
    """Apply the parity, wrap and order the angles as euler.py does; return the result."""
    if not proper and p < 0:
        np.negative(third, out=third)
    _wrap(third)
    out = np.empty((middle.shape[0], 3))
    if extrinsic:
        out[:, 0], out[:, 2] = first, third
    else:
        out[:, 0], out[:, 2] = third, first
    out[:, 1] = middle
    return out, margin, locked


@_quiet
def _euler_from_quaternion_with_margin(quaternions, sequence: str = 'xyz') -> tuple:
    """
    Return (angles (N, 3), gimbal_margin (N,), at_gimbal_lock (N,)) of quaternions (N, 4).

    Bernardes & Viollet (2022), vectorised, as
    :func:`rot_convert.core.euler.euler_from_quaternion_with_margin`: first and third angles
    in (-pi, pi], middle in [-pi/2, pi/2] (Tait-Bryan) or [0, pi] (proper Euler). Where the
    margin is at most :data:`~rot_convert.core.report.GIMBAL_LOCK_EPS` the third angle is 0
    and the first carries the combined rotation.
    """
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    q = np.asarray(quaternions, dtype=np.float64)
    w = q[:, 0]
    v = (q[:, 1], q[:, 2], q[:, 3])
    if proper:
        a, b, c, d = w, v[i], v[j], _signed(v[k], p)
    else:
        vi, vj, vk = v[i], v[j], _signed(v[k], p)
        a = w - vj
        b = vi + vk
        c = vj + w
        d = vk - vi
    half_sum = np.arctan2(b, a)
    half_diff = np.arctan2(d, c)
    middle = np.arctan2(_norm(c, d), _norm(a, b))
    middle *= 2.0
    low = middle < HALF_PI
    if proper:
        margin = np.where(low, middle, PI - middle)
    else:
        middle -= HALF_PI
        margin = np.abs(middle)
        np.subtract(HALF_PI, margin, out=margin)
    locked = margin <= GIMBAL_LOCK_EPS
    first = half_sum - half_diff
    _wrap(first)
    third = half_sum + half_diff
    if locked.any():
        lock_low = locked & low
        lock_high = locked & ~low
        if extrinsic:
            first[lock_low] = _wrap(2.0 * half_sum[lock_low])
            first[lock_high] = _wrap(-2.0 * half_diff[lock_high])
            third[locked] = 0.0
        else:
            first[locked] = 0.0
            third[lock_low] = 2.0 * half_sum[lock_low]
            third[lock_high] = 2.0 * half_diff[lock_high]
    return _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic)


def _euler_from_quaternion(quaternions, sequence: str = 'xyz') -> np.ndarray:
    """Return Euler angles (N, 3) of quaternions (N, 4) in ``sequence``."""
    return _euler_from_quaternion_with_margin(quaternions, sequence)[0]


def _remainder(x: np.ndarray) -> np.ndarray:
    """Return the IEEE remainder of x in [-3 pi, 3 pi] by 2 pi, in place (exact)."""
    x -= TAU * (x > PI)
    x += TAU * (x < -PI)
    return x


@_quiet
def _euler_from_matrix_with_margin(matrices, sequence: str = 'xyz') -> tuple:
    """
    Return (angles (N, 3), gimbal_margin (N,), at_gimbal_lock (N,)) of matrices (N, 3, 3).

    As :func:`rot_convert.core.euler.euler_from_matrix_with_margin`: the matrix relabelled to
    the canonical 'xyz' / 'xyx' case, atan2 of hypot for the middle angle, the split of the
    first and third angle from their row and column and their combination from the
    well-conditioned 2x2 block, the same lock rule and ranges as the quaternion path.
    """
    return _euler_from_entries(_entries(np.asarray(matrices, dtype=np.float64)), sequence)


def _euler_from_entries(e: list, sequence: str) -> tuple:
    """Return _euler_from_matrix_with_margin of the (9, N) entries of matrices."""
    _, i, j, k, p, proper, extrinsic = sequence_plan(sequence)
    m11, m12, m13 = e[3 * i + i], e[3 * i + j], _signed(e[3 * i + k], p)
    m21, m22, m23 = e[3 * j + i], e[3 * j + j], _signed(e[3 * j + k], p)
    m31, m32, m33 = _signed(e[3 * k + i], p), _signed(e[3 * k + j], p), e[3 * k + k]
    if proper:
        middle = np.arctan2(_norm(m12, m13), m11)
        a0 = np.arctan2(m12, m13)
        c0 = np.arctan2(m21, -m31)
        low = middle <= HALF_PI
        margin = np.where(low, middle, PI - middle)
        combined = np.arctan2(
            np.where(low, m32 - m23, m32 + m23), np.where(low, m22 + m33, m22 - m33))
    else:
        middle = np.arctan2(-m31, _norm(m11, m21))
        a0 = np.arctan2(m32, m33)
        c0 = np.arctan2(m21, m11)
        low = middle < 0.0
        margin = np.abs(middle)
        np.subtract(HALF_PI, margin, out=margin)
        combined = np.arctan2(
            np.where(low, -(m23 + m12), m23 - m12), np.where(low, m22 - m13, m22 + m13))
    locked = margin <= GIMBAL_LOCK_EPS
    # delta = remainder(combined - (a0 +- c0)) / 2; first = a0 +- delta; third = c0 + delta.
    delta = np.where(low, a0 + c0, c0 - a0)
    np.subtract(combined, delta, out=delta)
    _remainder(delta)
    delta *= 0.5
    first = np.where(low, a0 + delta, a0 - delta)
    third = np.add(c0, delta, out=delta)
    if locked.any():
        if extrinsic:
            first[locked] = np.where(low, combined, -combined)[locked]
            third[locked] = 0.0
        else:
            first[locked] = 0.0
            third[locked] = combined[locked]
    _wrap(first)
    return _finish_euler(first, middle, third, margin, locked, p, proper, extrinsic)


def _euler_from_matrix(matrices, sequence: str = 'xyz') -> np.ndarray:
    """Return Euler angles (N, 3) of rotation matrices (N, 3, 3) in ``sequence``."""
    return _euler_from_matrix_with_margin(matrices, sequence)[0]
