"""
Axis-angle, rotation vectors (N, 3): the batch counterpart of :mod:`rot_convert.core.axis_angle`.

The maps between quaternions, matrices and axis / angle or rotation vectors, with the scalar
path's series for small angles and its care with subnormal and overflowing norms.
"""


import numpy as np

from rot_convert.core import axis_angle as _axis_angle
from rot_convert.core.axis_angle import SCALE_UP
from rot_convert.core.axis_angle import SMALL_SQUARE
from rot_convert.core.axis_angle import TINY_NORM
from rot_convert.core.axis_angle import TINY_SQUARE
from rot_convert.core.batch.quaternion import _quaternion_from_matrix
from rot_convert.core.batch.shared import _components
from rot_convert.core.batch.shared import _quiet
from rot_convert.core.batch.shared import _raise_row
from rot_convert.core.batch.shared import _scalar_error
from rot_convert.core.batch.shared import _stack


def _vector_norm(x: np.ndarray, y: np.ndarray, z: np.ndarray, square: np.ndarray) -> tuple:
    """
    Return (norm, slow) of 3-vectors from their squared norms, as the scalar path does.

    sqrt of the sum of squares where it lies in (1e-290, inf), hypot elsewhere (the rows in
    ``slow``), so that no digit is lost to under- or overflow.
    """
    norm = np.sqrt(square)
    slow = ~(square > TINY_SQUARE) | (square == np.inf)
    if slow.any():
        norm[slow] = np.hypot(np.hypot(x[slow], y[slow]), z[slow])
    return norm, slow


def _square3(x: np.ndarray, y: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Return x^2 + y^2 + z^2 summed left to right."""
    square = x * x
    square += y * y
    square += z * z
    return square


@_quiet
def _axis_angle_from_quaternion(quaternions) -> tuple:
    """
    Return (axis (N, 3), angle (N,)) of quaternions (N, 4), angle in [0, pi].

    As :func:`rot_convert.core.axis_angle.axis_angle_from_quaternion`: after flipping rows to
    w >= 0, angle = 2 atan2(||v||, w) and axis = v / ||v||; at ||v|| = 0 the axis is
    (1, 0, 0) and the angle 0.
    """
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = _components(q)
    n, _ = _vector_norm(x, y, z, _square3(x, y, z))
    angle = np.arctan2(n, np.abs(w))
    angle *= 2.0
    signed = np.negative(n, where=w < 0.0, out=n.copy())
    axis = np.empty((q.shape[0], 3))
    np.divide(x, signed, out=axis[:, 0])
    np.divide(y, signed, out=axis[:, 1])
    np.divide(z, signed, out=axis[:, 2])
    tiny = (n < TINY_NORM) & (n > 0.0)
    if tiny.any():
        # As the scalar path: a subnormal norm has lost digits, so normalise the vector part
        # scaled up exactly by a power of two.
        v = q[tiny, 1:] * SCALE_UP
        m = np.hypot(np.hypot(v[:, 0], v[:, 1]), v[:, 2])
        m[w[tiny] < 0.0] *= -1.0
        axis[tiny] = v / m[:, None]
    zero = n == 0.0
    if zero.any():
        axis[zero] = (1.0, 0.0, 0.0)
        angle[zero] = 0.0
    return axis, angle


@_quiet
def _rotation_vector_from_quaternion(quaternions) -> np.ndarray:
    """
    Return the rotation vectors theta * axis (N, 3) of quaternions (N, 4).

    As :func:`rot_convert.core.axis_angle.rotation_vector_from_quaternion`: the atan2 form,
    and below ||v|| = 1e-3 |w| the series of atan (full relative precision for tiny angles).
    """
    q = np.asarray(quaternions, dtype=np.float64)
    w, x, y, z = _components(q)
    aw = np.abs(w)
    n2 = _square3(x, y, z)
    w2 = aw * aw
    n, _ = _vector_norm(x, y, z, n2)
    f = np.arctan2(n, aw)
    f *= 2.0
    np.divide(f, n, out=f, where=n != 0.0)
    small = n2 < SMALL_SQUARE * w2
    if small.any():
        s = n2[small] / w2[small]
        f[small] = (2.0 / aw[small]) * (
            1.0 - s * (1.0 / 3.0 - s * (1.0 / 5.0 - s * (1.0 / 7.0))))
    np.negative(f, out=f, where=w < 0.0)
    out = np.empty((q.shape[0], 3))
    np.multiply(x, f, out=out[:, 0])
    np.multiply(y, f, out=out[:, 1])
    np.multiply(z, f, out=out[:, 2])
    return out


def _rotation_vector_norm(x, y, z, t2) -> tuple:
    """Return (t, overflow): ||r|| (hypot where t2 overflowed) and the rows where t is inf."""
    t = np.sqrt(t2)
    big = t2 == np.inf
    if not big.any():
        return t, None
    t[big] = np.hypot(np.hypot(x[big], y[big]), z[big])
    overflow = t == np.inf
    return t, (overflow if overflow.any() else None)


def _raise_overflow(rv: np.ndarray, overflow) -> None:
    """Raise the scalar path's 'non_finite' error for the first row whose norm overflows."""
    if overflow is not None:
        index = int(np.argmax(overflow))
        error = _scalar_error(_axis_angle.quaternion_from_rotation_vector, rv[index])
        _raise_row(index, str(error), error.reason)


def _rotation_vector_quaternions(rv: np.ndarray) -> tuple:
    """Return (quaternions, overflow rows or None) of rotation vectors (N, 3)."""
    x, y, z = rv[:, 0], rv[:, 1], rv[:, 2]
    t2 = _square3(x, y, z)
    t, overflow = _rotation_vector_norm(x, y, z, t2)
    h = 0.5 * t
    out = np.empty((rv.shape[0], 4))
    np.cos(h, out=out[:, 0])
    s = np.sin(h, out=h)
    np.divide(x, t, out=out[:, 1])
    np.divide(y, t, out=out[:, 2])
    np.divide(z, t, out=out[:, 3])
    out[:, 1:] *= s[:, None]
    small = t2 < SMALL_SQUARE
    if small.any():
        u = t2[small]
        s = 0.5 - u * (1.0 / 48.0 - u * (1.0 / 3840.0 - u * (1.0 / 645120.0)))
        out[small, 0] = 1.0 - u * (1.0 / 8.0 - u * (1.0 / 384.0 - u * (1.0 / 46080.0)))
        out[small, 1:] = rv[small] * s[:, None]
    return out, overflow


@_quiet
def _quaternion_from_rotation_vector(rotation_vectors) -> np.ndarray:
    """
    Return quaternions (N, 4) of rotation vectors (N, 3) of any length (eq. 2.17).

    As :func:`rot_convert.core.axis_angle.quaternion_from_rotation_vector`, with its series
    below theta = 1e-3; w < 0 for rotation vectors longer than pi.

    :raises RotationError: ``'non_finite'`` naming the first row whose norm overflows.
    """
    rv = np.asarray(rotation_vectors, dtype=np.float64)
    out, overflow = _rotation_vector_quaternions(rv)
    _raise_overflow(rv, overflow)
    return out


@_quiet
def _matrix_from_rotation_vector(rotation_vectors) -> np.ndarray:
    """
    Return rotation matrices (N, 3, 3) of rotation vectors (N, 3) (Rodrigues, eq. 2.4).

    As :func:`rot_convert.core.axis_angle.matrix_from_rotation_vector`: below t = 1e-3
    R = I + A hat(r) + B (r r^T - t^2 I) with the series of A = sin(t)/t and
    B = (1 - cos t)/t^2; above, I + sin(t) hat(u) + 2 sin^2(t/2) hat(u)^2 with u = r / t.

    :raises RotationError: ``'non_finite'`` naming the first row whose norm overflows.
    """
    rv = np.asarray(rotation_vectors, dtype=np.float64)
    x, y, z = rv[:, 0], rv[:, 1], rv[:, 2]
    t2 = _square3(x, y, z)
    t, overflow = _rotation_vector_norm(x, y, z, t2)
    _raise_overflow(rv, overflow)
    small = t2 < SMALL_SQUARE
    x, y, z = x / t, y / t, z / t
    a = np.sin(t)
    b = np.sin(0.5 * t)
    b *= 2.0 * b
    if small.any():
        u = t2[small]
        a[small] = 1.0 - u * (1.0 / 6.0 - u * (1.0 / 120.0 - u * (1.0 / 5040.0)))
        b[small] = 0.5 - u * (1.0 / 24.0 - u * (1.0 / 720.0 - u * (1.0 / 40320.0)))
        x[small], y[small], z[small] = rv[small, 0], rv[small, 1], rv[small, 2]
    xx, yy, zz = x * x, y * y, z * z
    bx = b * x
    bxy, bxz, byz = bx * y, bx * z, b * y * z
    ax, ay, az = a * x, a * y, a * z
    return _stack((
        1.0 - b * (yy + zz), bxy - az, bxz + ay,
        bxy + az, 1.0 - b * (xx + zz), byz - ax,
        bxz - ay, byz + ax, 1.0 - b * (xx + yy),
    ), (rv.shape[0], 3, 3))


def _rotation_vector_from_matrix(matrices) -> np.ndarray:
    """Return rotation vectors (N, 3) of rotation matrices (N, 3, 3), via the quaternion."""
    return _rotation_vector_from_quaternion(_quaternion_from_matrix(matrices))


def _axis_angle_from_matrix(matrices) -> tuple:
    """Return (axis (N, 3), angle (N,)) of rotation matrices (N, 3, 3), via the quaternion."""
    return _axis_angle_from_quaternion(_quaternion_from_matrix(matrices))
