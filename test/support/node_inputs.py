"""
Inputs of every ``input_type`` as message objects, and what the node tests read off outputs.

:func:`make_input` builds the message of a rotation for an input type with the core's
conversion of it; :func:`stamp`, :func:`vec` and :func:`quat_wxyz` are the small readers the
in-process and process tests share.
"""

from builtin_interfaces.msg import Time
from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import PoseWithCovarianceStamped
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import TransformStamped
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rot_convert.core.convert import convert_euler
from rot_convert.core.convert import convert_matrix
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.convert import convert_rotation_vector
from scipy.spatial.transform import Rotation
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from support import typed as messages


def stamp(i: int) -> Time:
    """Return the header stamp of the i-th test message."""
    return Time(sec=1000 + i, nanosec=i * 1000)


def make_input(input_type: str, rotation: Rotation, header: Header) -> tuple:
    """Return (message, core conversion expected) for ``rotation`` as ``input_type``."""
    x, y, z, w = (float(c) for c in rotation.as_quat())
    q = messages.quaternion_to_msg((w, x, y, z))
    expected = None
    if input_type == 'quaternion':
        msg = QuaternionStamped(header=header, quaternion=q)
    elif input_type == 'imu':
        msg = Imu(header=header, orientation=q)
    elif input_type == 'pose':
        msg = PoseStamped(header=header)
        msg.pose.orientation = q
    elif input_type == 'pose_with_covariance':
        msg = PoseWithCovarianceStamped(header=header)
        msg.pose.pose.orientation = q
    elif input_type == 'odometry':
        msg = Odometry(header=header)
        msg.pose.pose.orientation = q
    elif input_type == 'transform':
        msg = TransformStamped(header=header)
        msg.transform.rotation = q
    elif input_type == 'euler':
        angles = tuple(float(a) for a in rotation.as_euler('xyz'))
        msg = messages.vector3_stamped(header, angles)
        expected = convert_euler(angles)
    elif input_type == 'axis_angle':
        rv = tuple(float(a) for a in rotation.as_rotvec())
        msg = messages.vector3_stamped(header, rv)
        expected = convert_rotation_vector(rv)
    else:
        R = rotation.as_matrix()
        msg = Float64MultiArray(data=[float(v) for v in R.reshape(-1)])
        expected = convert_matrix(tuple(tuple(float(v) for v in row) for row in R))
    if expected is None:
        expected = convert_quaternion((w, x, y, z))
    return msg, expected


def vec(msg: Vector3Stamped) -> tuple:
    """Return the vector of a Vector3Stamped as a tuple."""
    return (msg.vector.x, msg.vector.y, msg.vector.z)


def quat_wxyz(msg: QuaternionStamped) -> tuple:
    """Return the quaternion of a QuaternionStamped as (w, x, y, z)."""
    q = msg.quaternion
    return (q.w, q.x, q.y, q.z)
