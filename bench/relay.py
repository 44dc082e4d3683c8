"""
Relay the benchmark input: the ceilings that the converter is measured against.

``--mode plain``: republish each input message unchanged on ``~/out`` (one output a message).
``--mode equal``: publish as many messages per input as the converter does with the same
``--outputs`` (same topic names and message types: QuaternionStamped on ``~/quaternion``,
Vector3Stamped on ``~/euler`` and ``~/axis_angle``, Float64MultiArray on ``~/matrix``), with
the input header and numbers copied, not converted. A natural rclpy implementation: a fresh
message per output, the default SingleThreadedExecutor (``--executor events`` for the
EventsExecutor), reliable QoS depth 100.
``--mode raw3``: the limit of any Python node that publishes three messages per input: a raw
subscription (bytes, no message object), and three ``publish(bytes)`` of outputs built from
the input bytes with trivial arithmetic: the input's header copied, its quaternion negated
(``~/quaternion``), its x, y, z and w, x, y (``~/euler``, ``~/axis_angle``, Vector3Stamped).
Meant for the EventsExecutor (``--executor events``, spun with ``spin_once`` in a loop).
``--mode raw6``: ``raw3`` and three more outputs of the sizes of the Euler uncertainty
outputs, numbers copied from the input: ``~/euler_covariance`` (Float64MultiArray, 3x3 with
its dims), ``~/euler_stddev`` and ``~/euler_rate`` (Vector3Stamped). With ``--input-type imu``
(either raw mode) the input is an Imu, whose orientation follows its header as a
QuaternionStamped's does: the limit of a Python node with three or six outputs per Imu.
"""

import argparse
import struct
from typing import Callable, List

import common
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import rclpy
from rclpy.serialization import serialize_message
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension


def _plain(node: object, input_type: type) -> Callable:
    """Return the callback of the plain relay."""
    publisher = node.create_publisher(input_type, '~/out', common.reliable_qos())
    return publisher.publish


def _equal(node: object, matrix_input: bool, outputs: List[str]) -> Callable:
    """Return the callback of the equal-output relay."""
    qos = common.reliable_qos()
    publishers = {
        'quaternion': (QuaternionStamped, '~/quaternion'),
        'euler': (Vector3Stamped, '~/euler'),
        'axis_angle': (Vector3Stamped, '~/axis_angle'),
        'matrix': (Float64MultiArray, '~/matrix'),
    }
    made = {name: node.create_publisher(publishers[name][0], publishers[name][1], qos)
            for name in outputs}
    pub_q = made.get('quaternion')
    pub_e = made.get('euler')
    pub_a = made.get('axis_angle')
    pub_m = made.get('matrix')
    clock = node.get_clock()

    def callback(msg: object) -> None:
        if matrix_input:
            header = QuaternionStamped().header
            header.stamp = clock.now().to_msg()
            values = msg.data
            x, y, z, w = values[0], values[1], values[2], values[3]
        else:
            header = msg.header
            q = msg.quaternion
            x, y, z, w = q.x, q.y, q.z, q.w
            values = (x, y, z, w, x, y, z, w, w)
        if pub_q is not None:
            out = QuaternionStamped(header=header)
            out.quaternion.x, out.quaternion.y, out.quaternion.z, out.quaternion.w = x, y, z, w
            pub_q.publish(out)
        for pub in (pub_e, pub_a):
            if pub is not None:
                vec = Vector3Stamped(header=header)
                vec.vector.x, vec.vector.y, vec.vector.z = x, y, z
                pub.publish(vec)
        if pub_m is not None:
            pub_m.publish(Float64MultiArray(data=list(values)))
    return callback


def _raw3(node: object) -> Callable:
    """Return the callback of the raw three-output relay (input: serialized bytes)."""
    qos = common.reliable_qos()
    return raw3_callback(node.create_publisher(QuaternionStamped, '~/quaternion', qos),
                         node.create_publisher(Vector3Stamped, '~/euler', qos),
                         node.create_publisher(Vector3Stamped, '~/axis_angle', qos))


def raw3_callback(quaternion: object, euler: object, axis_angle: object) -> Callable:
    """Return the raw three-output relay's callback over these three publishers."""
    pub_q, pub_e, pub_a = quaternion.publish, euler.publish, axis_angle.publish
    length_of = struct.Struct('<I').unpack_from
    unpack4 = struct.Struct('<4d').unpack_from
    pack4 = struct.Struct('<4d').pack
    pack3 = struct.Struct('<3d').pack

    def callback(data: bytes) -> None:
        end = 16 + length_of(data, 12)[0]
        at = end + ((4 - end) & 7)      # the doubles are 8-aligned from the body's start
        x, y, z, w = unpack4(data, at)
        prefix = data[:at]
        pub_q(prefix + pack4(-x, -y, -z, -w))
        pub_e(prefix + pack3(x, y, z))
        pub_a(prefix + pack3(w, x, y))
    return callback


def _raw6(node: object) -> Callable:
    """Return the callback of the raw six-output relay (input: serialized bytes)."""
    qos = common.reliable_qos()
    three = _raw3(node)
    pub_c = node.create_publisher(Float64MultiArray, '~/euler_covariance', qos).publish
    pub_s = node.create_publisher(Vector3Stamped, '~/euler_stddev', qos).publish
    pub_r = node.create_publisher(Vector3Stamped, '~/euler_rate', qos).publish
    matrix = Float64MultiArray(data=[0.0] * 9)
    for label, size, stride in (('rows', 3, 9), ('cols', 3, 3)):
        matrix.layout.dim.append(MultiArrayDimension(label=label, size=size, stride=stride))
    matrix_prefix = serialize_message(matrix)[:-72]
    length_of = struct.Struct('<I').unpack_from
    unpack4 = struct.Struct('<4d').unpack_from
    pack9 = struct.Struct('<9d').pack
    pack3 = struct.Struct('<3d').pack

    def callback(data: bytes) -> None:
        three(data)
        end = 16 + length_of(data, 12)[0]
        at = end + ((4 - end) & 7)
        x, y, z, w = unpack4(data, at)
        prefix = data[:at]
        pub_c(matrix_prefix + pack9(x, y, z, w, x, y, z, w, x))
        pub_s(prefix + pack3(y, z, w))
        pub_r(prefix + pack3(z, w, x))
    return callback


def main() -> None:
    """Build the relay and spin it."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--mode', choices=('plain', 'equal', 'raw3', 'raw6'), default='plain')
    parser.add_argument('--input-type', choices=('quaternion', 'matrix', 'imu'),
                        default='quaternion')
    parser.add_argument('--outputs', default='quaternion,euler,axis_angle')
    parser.add_argument('--executor', choices=('single', 'events', 'wait_set'),
                        default='single')
    parser.add_argument('--name', default='bench_relay')
    parser.add_argument('--input-qos', choices=('reliable', 'best_effort'), default='reliable')
    args, _ = parser.parse_known_args()
    rclpy.init()
    node = rclpy.create_node(args.name)
    matrix_input = args.input_type == 'matrix'
    input_types = {'matrix': Float64MultiArray, 'imu': Imu, 'quaternion': QuaternionStamped}
    input_type = input_types[args.input_type]
    raw = args.mode in ('raw3', 'raw6')
    if raw:
        if matrix_input:
            raise SystemExit('the raw modes relay QuaternionStamped or Imu input only')
        callback = _raw3(node) if args.mode == 'raw3' else _raw6(node)
    elif args.input_type == 'imu':
        raise SystemExit('--input-type imu is for the raw modes')
    elif args.mode == 'plain':
        callback = _plain(node, input_type)
    else:
        callback = _equal(node, matrix_input, args.outputs.split(','))
    qos = common.reliable_qos()
    if args.input_qos == 'best_effort':
        from rclpy.qos import ReliabilityPolicy
        qos.reliability = ReliabilityPolicy.BEST_EFFORT
    node.create_subscription(input_type, common.INPUT_TOPIC, callback, qos, raw=raw)
    common.run(node, args.executor)


if __name__ == '__main__':
    main()
