"""
The ``demo_source`` node: a synthetic tumbling body, published as any ``input_type``.

Each cycle of ``cycle_period`` seconds has two halves:

* a tumble in Euler angles of ``euler_sequence`` whose middle angle reaches its singular
  values exactly (+-pi/2 for Tait-Bryan sequences, 0 and pi for proper Euler ones), so the
  converter goes through gimbal lock of that sequence twice;
* a rotation of angle theta = pi sin(pi u) about a slowly turning axis, which starts at
  rest (theta = 0) and reaches theta = pi exactly half way.

Every ``bad_input_every`` messages (0: never) one deliberately bad message is sent (NaN
values, or a matrix of the wrong length) to show how the converter rejects input.
The topic is the relative ``input``, so it connects to the converter's ``input``; remapped
(``-r input:=/imu/data``) it feeds any topic, in any ``input_type`` the converter takes:
``pose_array`` messages carry ``poses`` orientations, the tumble turned about z by a
different angle for each pose.
"""

import math
import sys
from typing import Any, List, Optional, Sequence

from geometry_msgs.msg import Pose
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import PoseWithCovarianceStamped
from geometry_msgs.msg import Quaternion as QuaternionMsg
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import TransformStamped
from geometry_msgs.msg import Vector3
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.core.axis_angle import rotation_vector_from_quaternion
from rot_convert.core.euler import euler_from_quaternion
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import quaternion_from_euler
from rot_convert.core.quaternion import matrix_from_quaternion
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.quaternion import quaternion_multiply
from rot_convert.core.stream import ANGLE_UNITS
from rot_convert.core.stream import euler_in_unit
from rot_convert.node.command_line import check_arguments
from rot_convert.node.parameters import choice
from rot_convert.node.parameters import declare_checked
from rot_convert.node.parameters import help_rows
from rot_convert.node.parameters import number
from rot_convert.node.parameters import QOS_NAMES
from rot_convert.node.parameters import text
from rot_convert.node.parameters import whole
from rot_convert.node.params import PARAMETERS as CONVERTER_PARAMETERS
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import qos_profile
from rot_convert.node.runtime import run
from rot_convert.node.runtime import wants_help
from sensor_msgs.msg import Imu
from sensor_msgs.msg import MagneticField
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout


def tumbling_quaternion(k: int, samples: int, sequence: str) -> Quaternion:
    """
    Return the orientation of sample ``k`` of a cycle of ``samples`` (a multiple of 8).

    The first half sweeps the Euler angles of ``sequence`` through gimbal lock, the second
    half rotates through theta = pi.
    """
    half = samples // 2
    k %= samples
    u = (k % half) / half
    if k < half:
        proper = parse_sequence(sequence).proper
        if proper:
            middle = math.pi / 2.0 * (1.0 - math.cos(2.0 * math.pi * u))  # 0 .. pi .. 0
        else:
            middle = math.pi / 2.0 * math.sin(2.0 * math.pi * u)    # 0, pi/2, 0, -pi/2
        first = 0.8 * math.sin(2.0 * math.pi * u)
        third = 2.0 * math.pi * u - math.pi
        return quaternion_from_euler((first, middle, third), sequence)
    theta = math.pi * math.sin(math.pi * u)
    a = 2.0 * math.pi * u
    axis = (math.cos(a), math.sin(a), 0.5)
    n = math.sqrt(axis[0] ** 2 + axis[1] ** 2 + axis[2] ** 2)
    s = math.sin(theta / 2.0) / n
    return Quaternion(math.cos(theta / 2.0), axis[0] * s, axis[1] * s, axis[2] * s)


def _vector3_stamped(header: Header, v: Sequence[float]) -> Vector3Stamped:
    return Vector3Stamped(header=header, vector=Vector3(x=v[0], y=v[1], z=v[2]))


def _matrix(rows: Sequence[Sequence[float]]) -> Float64MultiArray:
    """Return three rows as the converter's matrix input: 9 values, row-major, layout 3x3."""
    return Float64MultiArray(
        layout=MultiArrayLayout(dim=[MultiArrayDimension(label='rows', size=3, stride=9),
                                     MultiArrayDimension(label='cols', size=3, stride=3)]),
        data=[float(v) for row in rows for v in row])


def make_message(input_type: str, header: Header, q: Quaternion, sequence: str,
                 angle_unit: str, bad: bool = False, poses: int = 3) -> Any:
    """
    Return ``q`` as a message of ``input_type``; ``bad`` makes it one to be rejected.

    A ``pose_array`` has ``poses`` orientations: ``q`` turned about z by 360/poses degrees
    more for each pose (``bad``: its last pose is NaN).
    """
    if input_type == 'pose_array':
        msg = PoseArray(header=header)
        for k in range(poses):
            half = math.pi * k / poses
            turned = quaternion_multiply((math.cos(half), 0.0, 0.0, math.sin(half)), q)
            if bad and k == poses - 1:
                turned = Quaternion(math.nan, 0.0, 0.0, 1.0)
            pose = Pose()
            pose.orientation = QuaternionMsg(x=turned[1], y=turned[2], z=turned[3],
                                             w=turned[0])
            pose.position.x = float(k)
            msg.poses.append(pose)
        return msg
    if bad:
        q = Quaternion(math.nan, 0.0, 0.0, 1.0)
    orientation = QuaternionMsg(x=q[1], y=q[2], z=q[3], w=q[0])
    if input_type == 'quaternion':
        return QuaternionStamped(header=header, quaternion=orientation)
    if input_type == 'imu':
        msg = Imu(header=header, orientation=orientation)
        return msg
    if input_type == 'pose':
        msg = PoseStamped(header=header)
        msg.pose.orientation = orientation
        return msg
    if input_type in ('pose_with_covariance', 'odometry'):
        msg = PoseWithCovarianceStamped(header=header) if input_type != 'odometry' else (
            Odometry(header=header, child_frame_id='demo_body'))
        msg.pose.pose.orientation = orientation
        return msg
    if input_type == 'transform':
        msg = TransformStamped(header=header, child_frame_id='demo_body')
        msg.transform.rotation = orientation
        return msg
    if input_type == 'euler':
        if bad:
            return _vector3_stamped(header, (math.nan, 0.0, 0.0))
        return _vector3_stamped(
            header, euler_in_unit(euler_from_quaternion(q, sequence), angle_unit))
    if input_type == 'axis_angle':
        if bad:
            return _vector3_stamped(header, (math.nan, 0.0, 0.0))
        return _vector3_stamped(header, rotation_vector_from_quaternion(q))
    if input_type == 'matrix':
        if bad:
            return Float64MultiArray(data=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0])
        return _matrix(matrix_from_quaternion(q))
    if input_type == 'magnetic_field':
        # The Earth's field in ENU (T; about 50 uT, pointing north and down) in the body.
        r = matrix_from_quaternion(q)
        world = (0.0, 2.2e-5, -4.2e-5)
        field = [sum(r[i][k] * world[i] for i in range(3)) for k in range(3)]
        if bad:
            field[0] = math.nan
        msg = MagneticField(header=header)
        msg.magnetic_field.x, msg.magnetic_field.y, msg.magnetic_field.z = field
        return msg
    raise ValueError(f'unknown input_type {input_type!r}; expected one of '
                     f'{NODE_INPUT_TYPES}')


#: The parameters of the node: all read-only but ``bad_input_every``. The Euler sequence and
#: the angle unit take what the converter's take.
PARAMETERS = {
    'rate': number(20.0, 'messages per second', 0.1, 1000.0, read_only=True),
    'input_type': choice(
        'quaternion', 'message type to publish: any input_type of the converter',
        NODE_INPUT_TYPES, read_only=True),
    'euler_sequence': CONVERTER_PARAMETERS['euler_sequence']._replace(
        default='xyz', descriptor=text(
            'xyz', 'Euler sequence whose gimbal lock the tumble goes through (and of euler '
            'output)', read_only=True).descriptor),
    'angle_unit': choice('rad', 'unit of euler output', ANGLE_UNITS, read_only=True),
    'cycle_period': number(12.0, 'seconds per tumble cycle', 0.1, 3600.0, read_only=True),
    'bad_input_every': whole(
        0, 'send one bad message every this many messages (0: never)', 0, 1000000),
    'frame_id': text('odom', 'header.frame_id of the published messages', read_only=True),
    'qos': choice('sensor_data', 'publisher QoS', QOS_NAMES, read_only=True),
    'poses': whole(3, 'orientations in each message of input_type pose_array', 1, 100000,
                   read_only=True),
}


class DemoSource(Node):
    """Publish the tumbling body on ``input`` at ``rate`` Hz."""

    def __init__(self, node_name: str = 'demo_source', *,
                 start_up_warnings: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        declare_checked(self, PARAMETERS, start_up_warnings)
        self._input_type = self.get_parameter('input_type').value
        self._sequence = parse_sequence(self.get_parameter('euler_sequence').value).name
        self._angle_unit = self.get_parameter('angle_unit').value
        self._frame_id = self.get_parameter('frame_id').value
        self._poses = self.get_parameter('poses').value
        rate = self.get_parameter('rate').value
        samples = round(rate * self.get_parameter('cycle_period').value / 8.0) * 8
        self._samples = max(samples, 8)
        self._k = 0
        self._publisher = self.create_publisher(
            INPUTS[self._input_type].msg_type, 'input',
            qos_profile(self.get_parameter('qos').value, 10))
        self._timer = self.create_timer(1.0 / rate, self.on_timer)
        self.get_logger().info(
            f'publishing a tumbling body as {self._input_type} on '
            f'{self._publisher.topic_name} at {rate:g} Hz, {self._samples} samples per cycle, '
            f'through gimbal lock of {self._sequence} and theta = pi')

    def on_timer(self) -> None:
        """Publish the next sample."""
        k = self._k
        self._k += 1
        every = self.get_parameter('bad_input_every').value
        header = Header(stamp=self.get_clock().now().to_msg(), frame_id=self._frame_id)
        q = tumbling_quaternion(k, self._samples, self._sequence)
        bad = every > 0 and k % every == every - 1
        self._publisher.publish(make_message(
            self._input_type, header, q, self._sequence, self._angle_unit, bad, self._poses))


def usage() -> str:
    """Return the ``--help`` text, with every parameter of :data:`PARAMETERS`."""
    return USAGE.format(parameters='\n'.join(help_rows(PARAMETERS)))


USAGE = """\
usage: demo_source [-h] [--ros-args [-p NAME:=VALUE]... [--params-file FILE] [-r input:=TOPIC]]

Publish a synthetic tumbling body on the topic `input`, as the message type of input_type,
for the converter to convert: each cycle goes through gimbal lock of euler_sequence and
through a rotation angle of pi.

Feed any topic with any input type the converter takes: -r input:=TOPIC publishes on TOPIC,
-p input_type:=TYPE as TYPE. A converter with inputs [N, ...] subscribes to the topic N of
each input: -r input:=N feeds input N (with its N.input_type).

parameters (default):
{parameters}

examples:
  demo_source --ros-args -p input_type:=imu -p rate:=50 -r input:=/imu/data
  demo_source --ros-args -p input_type:=pose_array -p poses:=10 -r input:=objects"""


def check_command_line(argv: Sequence[str]) -> List[str]:
    """Check demo_source's command line with its table; return the warnings for its log."""
    return check_arguments(PARAMETERS, argv, 'demo_source')


def main(args: Optional[List[str]] = None) -> None:
    """Run the node until SIGINT or SIGTERM; exit 0 either way, 2 for a bad parameter."""
    if wants_help(sys.argv if args is None else args):
        print_help(usage())
        return
    run('demo_source', lambda warnings: DemoSource(start_up_warnings=warnings),
        check_command_line, args)


if __name__ == '__main__':
    main()
