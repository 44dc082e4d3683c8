"""
Hold ``rot-convert bag`` to the live ``converter`` node: same messages, same settings, same values.

The messages of a bag made here are published, in order, to the installed ``converter``
executable over DDS (reliable QoS, loopback, a locked domain); its outputs are collected and
compared with the bag's outputs field by field, every float bit for bit. The link is warmed
up by repeating the first message, which leaves the node's stream state (continuous sign,
unwrap) exactly as one copy of it would.
"""

from pathlib import Path
import struct
from typing import Any, List

import pytest
from support.bag import HARD_XYZW
from support.bag import header
from support.bag import imu
from support.bag import multiarray
from support.bag import pose
from support.bag import random_xyzw
from support.bag import read_bag
from support.bag import rotation_matrix
from support.bag import run_bag
from support.bag import T
from support.bag import transform
from support.bag import TYPESTORE
from support.bag import write_bag
from support.ros import Harness
from support.ros import params_file
from support.ros import ProcessLauncher
from rot_convert.cdr.inputs import INPUTS  # noqa: I100 (the package, after the test support)
from rot_convert.cdr.whole import LAYOUTS

rclpy_serialization = pytest.importorskip('rclpy.serialization')

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402, I100
from geometry_msgs.msg import PoseArray  # noqa: E402
from geometry_msgs.msg import QuaternionStamped  # noqa: E402
from geometry_msgs.msg import TransformStamped  # noqa: E402
from geometry_msgs.msg import Vector3Stamped  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
from rclpy.qos import QoSProfile  # noqa: E402
from rclpy.qos import ReliabilityPolicy  # noqa: E402
from sensor_msgs.msg import Imu  # noqa: E402
from std_msgs.msg import Float64MultiArray  # noqa: E402

START_TIMEOUT = 20.0
QOS_DEPTH = 1000

SCALAR_OUTPUTS = {'quaternion': QuaternionStamped, 'euler': Vector3Stamped,
                  'axis_angle': Vector3Stamped, 'singularity': DiagnosticArray}
ARRAY_OUTPUTS = {'quaternions': PoseArray, 'euler_array': Float64MultiArray,
                 'axis_angle_array': Float64MultiArray, 'singularity': DiagnosticArray}


def imu_messages() -> List[Any]:
    qs = random_xyzw(25, seed=5)
    return [imu(k, q, no_orientation=k % 9 == 4) for k, q in enumerate(qs)]


def pose_array_messages() -> List[Any]:
    qs = random_xyzw(30, seed=9)
    return [T['geometry_msgs/msg/PoseArray'](header=header(k, 'map'), poses=[
        pose(qs[(3 * k + i) % len(qs)], i) for i in range(4 if k % 5 else 3)])
        for k in range(12)]


def matrix_messages() -> List[Any]:
    qs = random_xyzw(15, seed=3)[:15] + HARD_XYZW[:5]
    return ([multiarray(rotation_matrix(q)) for q in qs]
            + [multiarray([7.0] + rotation_matrix(qs[1]), offset=1), multiarray([1.0, 2.0]),
               multiarray([1.00001, 0, 0, 0, 1.0, 0, 0, 0, 1.0])])


def transform_messages() -> List[Any]:
    return [transform(k, 'odom', 'base_link', q)
            for k, q in enumerate(random_xyzw(20, seed=4))]


#: A NED/FRD input mounted rolled 5 degrees and turned 90, in the bag's and the node's words.
FRAME_ARGS = ['--input-world-frame', 'ned', '--input-body-frame', 'frd',
              '--mounting-rpy-deg', '5', '0', '90', '--output-frame-id', 'base_link',
              '--output-world-frame-id', 'odom']
FRAME_PARAMETERS = ['input_world_frame:=ned', 'input_body_frame:=frd',
                    'mounting_rpy_deg:=[5.0, 0.0, 90.0]', 'output_frame_id:=base_link',
                    'output_world_frame_id:=odom']


#: The outputs of the Euler uncertainty cases.
UNCERTAIN = ('quaternion', 'euler', 'euler_covariance', 'euler_stddev', 'euler_rate')


def whole_messages(input_type: str) -> Any:
    """Return the maker of messages of ``input_type`` with random fields, one not finite."""
    def make() -> List[Any]:
        import numpy as np
        from support.whole_fields import typed_message
        layout = LAYOUTS[input_type]
        rng = np.random.default_rng(len(input_type))
        qs = random_xyzw(16, seed=len(input_type)) + HARD_XYZW[:4]
        out = []
        for k, q in enumerate(qs):
            values = list(rng.normal(size=layout.count))
            for f in layout.fields:
                if f.role == 'orientation':
                    values[f.start:f.end] = q
                elif f.role.endswith('covariance'):
                    n = int(round((f.end - f.start) ** 0.5))
                    a = rng.normal(size=(n, n))
                    values[f.start:f.end] = list((a @ a.T).ravel())
            if k == 7:
                values[-1] = float('nan')           # rejected: non_finite
            msg = typed_message(input_type, tuple(float(v) for v in values), k, 5, 'odom_ned',
                                'base_frd' if layout.child_frame else None)
            out.append(TYPESTORE.deserialize_cdr(
                rclpy_serialization.serialize_message(msg), INPUTS[input_type].type_name))
        return out
    return make


def whole_case(input_type: str) -> tuple:
    """Return the case of a whole message type with frames, in the bag's and node's words."""
    row = INPUTS[input_type]
    outputs = ([] if row.carries == 'vector'
               else [f'outputs:=[quaternion, euler, axis_angle, {input_type}]'])
    return (row.type_name, input_type, row.msg_type, whole_messages(input_type), FRAME_ARGS,
            FRAME_PARAMETERS + outputs)


CASES = {
    # name: (bag topic type, input_type, rclpy type, messages, bag args, node parameters)
    'imu': ('sensor_msgs/msg/Imu', 'imu', Imu, imu_messages,
            ['--degrees', '--unwrap', '--quaternion-sign', 'continuous', '--sequence', 'ZYX'],
            ['angle_unit:=deg', 'unwrap_euler:=true', 'quaternion_sign:=continuous',
             'euler_sequence:=ZYX']),
    'pose_array': ('geometry_msgs/msg/PoseArray', 'pose_array', PoseArray,
                   pose_array_messages, ['--quaternion-sign', 'continuous', '--degrees'],
                   ['quaternion_sign:=continuous', 'angle_unit:=deg']),
    'imu_frames': ('sensor_msgs/msg/Imu', 'imu', Imu, imu_messages, FRAME_ARGS,
                   FRAME_PARAMETERS + ['outputs:=[quaternion, euler, axis_angle, imu]']),
    'pose_array_frames': ('geometry_msgs/msg/PoseArray', 'pose_array', PoseArray,
                          pose_array_messages, FRAME_ARGS, FRAME_PARAMETERS),
    'matrix': ('std_msgs/msg/Float64MultiArray', 'matrix', Float64MultiArray,
               matrix_messages, ['--topic', '/input:matrix'], []),
    'tf': ('tf2_msgs/msg/TFMessage', 'transform', TransformStamped, transform_messages,
           ['--quaternion-sign', 'positive_w', '--sequence', 'zyz'],
           ['quaternion_sign:=positive_w', 'euler_sequence:=zyz']),
    **{f'{name}_frames': whole_case(name) for name in (
        'odometry', 'pose_with_covariance', 'transform', 'magnetic_field')},
    'imu_uncertainty': ('sensor_msgs/msg/Imu', 'imu', Imu, whole_messages('imu'),
                        ['--degrees', '--sequence', 'ZYX', '--outputs', ','.join(UNCERTAIN)],
                        ['angle_unit:=deg', 'euler_sequence:=ZYX',
                         f'outputs:=[{", ".join(UNCERTAIN)}]']),
    'odometry_uncertainty': ('nav_msgs/msg/Odometry', 'odometry', Odometry,
                             whole_messages('odometry'),
                             FRAME_ARGS + ['--outputs', ','.join(UNCERTAIN)],
                             FRAME_PARAMETERS + [f'outputs:=[{", ".join(UNCERTAIN)}]']),
}


def floats_bits(message: Any) -> Any:
    """Return a message's fields as nested tuples, floats as their bytes (-0.0 != 0.0)."""
    if isinstance(message, float):
        return struct.pack('<d', message)
    if isinstance(message, (list, tuple)) or type(message).__name__ in ('array', 'ndarray'):
        return tuple(floats_bits(v) for v in message)
    if hasattr(message, 'get_fields_and_field_types'):
        return tuple((name, floats_bits(getattr(message, name)))
                     for name in message.get_fields_and_field_types())
    return message


def without_stamp(message: Any) -> Any:
    message.header.stamp.sec = 0
    message.header.stamp.nanosec = 0
    return message


@pytest.mark.parametrize('case', list(CASES))
def test_bag_outputs_equal_the_live_node(ros_processes: ProcessLauncher, ros_context: Any,
                                         ros_executor: Any, tmp_path: Path, case: str) -> None:
    msgtype, input_type, rcl_type, make, bag_args, node_params = CASES[case]
    messages = make()
    if case == 'tf':
        bag_messages = [T['tf2_msgs/msg/TFMessage'](transforms=[m]) for m in messages]
        wire_type = 'geometry_msgs/msg/TransformStamped'
    else:
        bag_messages, wire_type = messages, msgtype
    bag = write_bag(tmp_path / 'in', {'/input': (msgtype, bag_messages)})
    status, _, err = run_bag(bag, tmp_path / 'out', *bag_args)
    assert status in (0, 1), err
    out = read_bag(tmp_path / 'out')
    prefix = '/input/base_link' if case == 'tf' else '/input'
    outputs = ARRAY_OUTPUTS if input_type == 'pose_array' else SCALAR_OUTPUTS
    if input_type == 'magnetic_field':
        outputs = {'magnetic_field': rcl_type, 'singularity': DiagnosticArray}
    elif case.endswith('_frames') and input_type in LAYOUTS:
        outputs = dict(SCALAR_OUTPUTS, **{input_type: rcl_type})
    elif case.endswith('_uncertainty'):
        outputs = {'quaternion': QuaternionStamped, 'euler': Vector3Stamped,
                   'euler_covariance': Float64MultiArray, 'euler_stddev': Vector3Stamped,
                   'euler_rate': Vector3Stamped, 'singularity': DiagnosticArray}
    from_bag = {suffix: [rclpy_serialization.deserialize_message(data, outputs[suffix])
                         for _, data in out[f'{prefix}/{suffix}'][1]]
                for suffix in outputs}

    args = ['-p', f'input_type:={input_type}', '-p', 'input_qos:=reliable',
            '-p', f'input_qos_depth:={QOS_DEPTH}', '-p', f'output_qos_depth:={QOS_DEPTH}']
    for parameter in node_params:
        args += ['-p', parameter]
    process = ros_processes.start('converter', '--ros-args', '--params-file',
                                  str(params_file()), *args)
    harness = Harness(ros_executor, ros_context, timeout=START_TIMEOUT)
    qos = QoSProfile(depth=QOS_DEPTH, reliability=ReliabilityPolicy.RELIABLE)
    publisher = harness.publisher(rcl_type, '/input', qos)
    received = {suffix: harness.collect(msg_type, f'/rot_convert/{suffix}', qos)
                for suffix, msg_type in outputs.items()}
    harness.wait_matched()
    assert process.wait_for_output(f'converting {input_type} ', 10.0), process.output()
    wire = [rclpy_serialization.deserialize_message(
        bytes(TYPESTORE.serialize_cdr(m, wire_type)), rcl_type) for m in messages]
    first = next(iter(outputs))
    assert harness.repeat_until(lambda: publisher.publish(wire[0]),
                                lambda: len(received[first]) > 0), process.output()
    harness.spin_until(lambda: False, 0.5)
    for collected in received.values():
        collected.clear()
    for message in wire:
        publisher.publish(message)
        harness.spin_until(lambda: False, 0.002)
    assert harness.spin_until(lambda: all(
        len(received[s]) >= len(from_bag[s]) for s in outputs), 15.0), (
        {s: (len(received[s]), len(from_bag[s])) for s in outputs}, process.output())
    harness.spin_until(lambda: False, 0.3)
    for suffix in outputs:
        got, want = received[suffix], from_bag[suffix]
        assert len(got) == len(want), suffix
        if case == 'matrix':        # the node stamps matrix outputs with its clock
            got = [without_stamp(m) for m in got]
            want = [without_stamp(m) for m in want]
        assert [floats_bits(m) for m in got] == [floats_bits(m) for m in want], suffix
    assert any(from_bag['singularity']), 'the case should exercise ~/singularity'
    lengths = {s: len(v) for s, v in from_bag.items()}
    assert min(lengths.values()) > 0, lengths
    if input_type == 'imu' and not case.endswith('_uncertainty'):
        assert len(from_bag['quaternion']) < len(messages)      # skipped and rejected
    if case == 'imu_uncertainty':       # published for most, withheld near lock
        assert 0 < len(from_bag['euler_rate']) < len(from_bag['quaternion'])
    if case.endswith('_frames'):
        first_output = from_bag[{'pose_array': 'quaternions', 'magnetic_field': 'magnetic_field'}
                                .get(input_type, 'euler')][0]
        body_header = INPUTS[input_type].header_frame == 'body'
        assert first_output.header.frame_id == ('base_link' if body_header else 'odom')
    if case in ('odometry_frames', 'transform_frames'):
        assert {m.child_frame_id for m in from_bag[input_type]} == {'base_link'}
    if case == 'imu_frames':      # every converted Imu, and those without orientation
        without = sum(k % 9 == 4 for k in range(len(messages)))
        assert len(from_bag['imu']) == len(from_bag['quaternion']) + without
