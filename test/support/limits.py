"""
Helpers of the limit tests (``test/integration/test_limits.py``).

They serve the input-limit, loss, overload and security tests.

* serialized messages built straight from numpy (:func:`pose_array_cdr`,
  :func:`multiarray_cdr`), so a test can publish a 10⁶-pose PoseArray without building
  10⁶ Pose objects;
* :func:`memory_kib`: the resident and peak resident set size of a process;
* :func:`typed_message`: a message of every input type carrying the
  rotation of :func:`support.reliability_publisher.quaternion_of` ``(index)``, with the
  index in ``header.frame_id`` where the type has a header.
"""

import math
import struct
from typing import Any, Dict

import numpy as np

#: Little-endian plain CDR (XCDR1) encapsulation header.
CDR_LE = b'\x00\x01\x00\x00'


def _cdr_string(text: str) -> bytes:
    raw = text.encode() + b'\x00'
    return struct.pack('<I', len(raw)) + raw


def _pad(buffer: bytearray, alignment: int) -> None:
    """Pad ``buffer`` (encapsulation included) so its body length is a multiple."""
    body = len(buffer) - 4
    buffer.extend(b'\x00' * ((-body) % alignment))


def pose_array_cdr(poses: Any, frame_id: str = 'big', sec: int = 1, nanosec: int = 2) -> bytes:
    """Return a serialized PoseArray of the (N, 7) ``poses`` (x, y, z, qx, qy, qz, qw)."""
    poses = np.ascontiguousarray(poses, dtype='<f8')
    buffer = bytearray(CDR_LE)
    buffer += struct.pack('<iI', sec, nanosec) + _cdr_string(frame_id)
    _pad(buffer, 4)
    buffer += struct.pack('<I', poses.shape[0])
    if poses.shape[0]:
        _pad(buffer, 8)
    return bytes(buffer) + poses.tobytes()


def multiarray_cdr(values: Any, data_offset: int = 0) -> bytes:
    """Return a serialized Float64MultiArray of ``values`` with an empty ``dim`` list."""
    values = np.ascontiguousarray(values, dtype='<f8')
    buffer = bytearray(CDR_LE)
    buffer += struct.pack('<III', 0, data_offset, values.size)
    if values.size:
        _pad(buffer, 8)
    return bytes(buffer) + values.tobytes()


def identity_poses(count: int) -> Any:
    """Return (count, 7) poses at the origin with the identity orientation."""
    poses = np.zeros((count, 7))
    poses[:, 6] = 1.0
    return poses


def memory_kib(pid: int) -> Dict[str, int]:
    """Return ``rss`` and ``peak`` (VmRSS, VmHWM) of ``pid`` in KiB."""
    out = {}
    with open(f'/proc/{pid}/status') as status:
        for line in status:
            key, _, value = line.partition(':')
            if key == 'VmRSS':
                out['rss'] = int(value.split()[0])
            elif key == 'VmHWM':
                out['peak'] = int(value.split()[0])
    return out


def _quaternion_of(index: int) -> tuple:
    """Return the (x, y, z, w) rotation of message ``index`` (as the numbered publisher)."""
    from support.reliability_publisher import quaternion_of
    return quaternion_of(index)


#: Poses per PoseArray in the numbered pose_array stream.
POSES_PER_ARRAY = 4


def typed_message(input_type: str, index: int) -> Any:
    """
    Return a message of ``input_type`` holding the rotation of message ``index``.

    Euler angles are xyz in radians; matrix input is row-major. The index is the
    ``header.frame_id`` of every type that has a header.
    """
    from geometry_msgs.msg import PoseStamped
    from geometry_msgs.msg import PoseWithCovarianceStamped
    from geometry_msgs.msg import QuaternionStamped
    from geometry_msgs.msg import TransformStamped
    from geometry_msgs.msg import Vector3Stamped
    from nav_msgs.msg import Odometry
    from sensor_msgs.msg import Imu
    from std_msgs.msg import Float64MultiArray

    x, y, z, w = _quaternion_of(index)
    if input_type == 'pose_array':
        from geometry_msgs.msg import Pose
        from geometry_msgs.msg import PoseArray
        msg = PoseArray(poses=[Pose() for _ in range(POSES_PER_ARRAY)])
        for pose in msg.poses:
            o = pose.orientation
            o.x, o.y, o.z, o.w = x, y, z, w
    elif input_type == 'matrix':
        return Float64MultiArray(data=[v for row in _matrix(x, y, z, w) for v in row])
    classes = {'quaternion': QuaternionStamped, 'imu': Imu, 'pose': PoseStamped,
               'pose_with_covariance': PoseWithCovarianceStamped, 'odometry': Odometry,
               'transform': TransformStamped, 'euler': Vector3Stamped,
               'axis_angle': Vector3Stamped}
    if input_type != 'pose_array':
        msg = classes[input_type]()
    msg.header.frame_id = str(index)
    msg.header.stamp.sec = index // 1000
    msg.header.stamp.nanosec = (index % 1000) * 1_000_000
    if input_type == 'pose_array':
        return msg
    if input_type in ('euler', 'axis_angle'):
        v = _euler_xyz(x, y, z, w) if input_type == 'euler' else _rotation_vector(x, y, z, w)
        msg.vector.x, msg.vector.y, msg.vector.z = v
        return msg
    target = {'quaternion': lambda: msg.quaternion, 'imu': lambda: msg.orientation,
              'pose': lambda: msg.pose.orientation,
              'pose_with_covariance': lambda: msg.pose.pose.orientation,
              'odometry': lambda: msg.pose.pose.orientation,
              'transform': lambda: msg.transform.rotation}[input_type]()
    target.x, target.y, target.z, target.w = x, y, z, w
    return msg


def _matrix(x: float, y: float, z: float, w: float) -> tuple:
    return ((1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)),
            (2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)),
            (2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)))


def _euler_xyz(x: float, y: float, z: float, w: float) -> tuple:
    """Return extrinsic xyz angles (roll, pitch, yaw) of a unit quaternion."""
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return (roll, pitch, yaw)


def _rotation_vector(x: float, y: float, z: float, w: float) -> tuple:
    s = math.sqrt(x * x + y * y + z * z)
    if s == 0.0:
        return (0.0, 0.0, 0.0)
    angle = 2.0 * math.atan2(s, w)
    return (x / s * angle, y / s * angle, z / s * angle)


def converter_args(name: str, topic: str, **params: Any) -> list:
    """Return the --ros-args of a converter called ``name`` reading ``topic``."""
    args = ['--ros-args', '-r', f'__node:={name}', '-r', f'input:={topic}']
    for key, value in params.items():
        args += ['-p', f'{key}:={value}']
    return args
