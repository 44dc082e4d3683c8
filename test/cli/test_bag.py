"""
Test ``rot-convert bag`` on bags made here with rosbags: values, topics, counts, errors.

Every output is held to an independent conversion of the same messages (rosbags'
deserializer, :class:`OrientationStream`, rosbags' serializer: the bytes must be equal), and
the values to scipy. The CDR writers are also held to rclpy's ``serialize_message``.
"""

import csv
import json
import math
import os
from pathlib import Path
import subprocess
import sys
from typing import Any, Dict, List, Tuple

import numpy as np
import pytest
from rot_convert import cdr
from rot_convert.cdr import MESSAGE_TYPES
from rot_convert.cli.bag import command
from rot_convert.core.convention import in_ros_order
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.report import Level
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline.status import rejection_fields
from rot_convert.pipeline.status import singularity_fields
from scipy.spatial.transform import Rotation
from support.bag import deserialize
from support.bag import header
from support.bag import imu
from support.bag import read_bag
from support.bag import run_bag
from support.bag import sample_messages
from support.bag import T
from support.bag import TYPESTORE
from support.bag import write_bag

ROOT = Path(__file__).resolve().parents[2]
ALL_NAMED = ['/rpy:euler', '/rv:axis_angle', '/R:matrix', '/quat', '/imu', '/pose',
             '/pose_cov', '/odom', '/transform', '/tf', '/markers', '/empty']
STATUS_NAME = '/rot_convert: singularity'


@pytest.fixture(scope='module')
def samples() -> Dict[str, Tuple[str, List[Any]]]:
    return sample_messages()


@pytest.fixture(scope='module', params=['mcap', 'sqlite3'])
def converted(request: Any, tmp_path_factory: Any, samples: Any) -> Dict[str, Any]:
    """Write the sample bag in one storage, convert it with every topic named."""
    tmp = tmp_path_factory.mktemp(request.param)
    bag = write_bag(tmp / 'in', samples, request.param)
    args = [bag, tmp / 'out', '--storage', request.param, '--json', '--csv', tmp / 'csv']
    for topic in ALL_NAMED:
        args += ['--topic', topic]
    status, out, err = run_bag(*args)
    return {'status': status, 'summary': json.loads(out), 'stderr': err,
            'input': read_bag(bag), 'output': read_bag(tmp / 'out'), 'tmp': tmp}


# --- the independent reference ----------------------------------------------------------------

def core_value(input_type: str, msg: Any) -> Any:
    """Return the core input of a deserialized message, as the node's adapters read it."""
    if input_type in ('euler', 'axis_angle'):
        return (msg.vector.x, msg.vector.y, msg.vector.z)
    if input_type == 'matrix':
        d = [float(v) for v in msg.data]
        offset = msg.layout.data_offset
        if len(d) - offset != 9:
            raise RotationError(
                f'expected a 3x3 matrix as 9 row-major values, got {max(len(d) - offset, 0)} '
                'values', 'shape')
        d = d[offset:]
        return (tuple(d[0:3]), tuple(d[3:6]), tuple(d[6:9]))
    o = {'quaternion': lambda m: m.quaternion, 'imu': lambda m: m.orientation,
         'pose': lambda m: m.pose.orientation,
         'pose_with_covariance': lambda m: m.pose.pose.orientation,
         'odometry': lambda m: m.pose.pose.orientation,
         'transform': lambda m: m.transform.rotation}[input_type](msg)
    return (o.w, o.x, o.y, o.z)


def status_msg(fields: Any, hardware_id: str, index: Any = None) -> Any:
    values = ([('index', str(index))] if index is not None else []) + list(fields.values)
    return T['diagnostic_msgs/msg/DiagnosticStatus'](
        level=int(fields.level), name=STATUS_NAME, message=fields.message,
        hardware_id=hardware_id,
        values=[T['diagnostic_msgs/msg/KeyValue'](key=k, value=v) for k, v in values])


def serialize(msg: Any, msgtype: str) -> bytes:
    return bytes(TYPESTORE.serialize_cdr(msg, msgtype))


def expected_scalar(input_type: str, messages: List[Tuple[int, Any]], options: StreamOptions,
                    ) -> Dict[str, List[Tuple[int, bytes]]]:
    """Convert (log time, message) pairs as the node does; return the output bytes by suffix."""
    stream = OrientationStream({'euler': 'euler', 'axis_angle': 'axis_angle',
                                'matrix': 'matrix'}.get(input_type, 'quaternion'))
    out: Dict[str, List[Tuple[int, bytes]]] = {
        'quaternion': [], 'euler': [], 'axis_angle': [], 'singularity': []}
    status_type = input_type
    for t, msg in messages:
        if input_type == 'imu' and msg.orientation_covariance[0] == -1.0:
            continue
        if input_type == 'matrix':
            head = T['std_msgs/msg/Header'](stamp=T['builtin_interfaces/msg/Time'](
                sec=t // 10 ** 9, nanosec=t % 10 ** 9), frame_id='')
        else:
            head = msg.header
        value = None
        try:
            value = core_value(input_type, msg)
            conversion = stream.convert(value, options)
        except RotationError as error:
            if stream.kind == 'quaternion':     # the texts give quaternions x, y, z, w
                error = in_ros_order(error, value)
            out['singularity'].append((t, serialize(T['diagnostic_msgs/msg/DiagnosticArray'](
                header=head, status=[status_msg(rejection_fields(error, status_type),
                                                head.frame_id)]),
                'diagnostic_msgs/msg/DiagnosticArray')))
            continue
        # The node never writes a negative zero: x + 0.0 is x but for -0.0.
        w, x, y, z = (c + 0.0 for c in conversion.quaternion)
        out['quaternion'].append((t, serialize(T['geometry_msgs/msg/QuaternionStamped'](
            header=head, quaternion=T['geometry_msgs/msg/Quaternion'](x=x, y=y, z=z, w=w)),
            'geometry_msgs/msg/QuaternionStamped')))
        for suffix, v in (('euler', euler_in_unit(conversion.euler, options.angle_unit)),
                          ('axis_angle', conversion.rotation_vector)):
            v = [c + 0.0 for c in v]
            out[suffix].append((t, serialize(T['geometry_msgs/msg/Vector3Stamped'](
                header=head, vector=T['geometry_msgs/msg/Vector3'](x=v[0], y=v[1], z=v[2])),
                'geometry_msgs/msg/Vector3Stamped')))
        if conversion.report.level != Level.OK:
            out['singularity'].append((t, serialize(T['diagnostic_msgs/msg/DiagnosticArray'](
                header=head, status=[status_msg(
                    singularity_fields(conversion.report, status_type), head.frame_id)]),
                'diagnostic_msgs/msg/DiagnosticArray')))
    return out


def deserialized(bag: Dict[str, Any], topic: str) -> List[Tuple[int, Any]]:
    msgtype, entries = bag[topic]
    return [(t, deserialize(data, msgtype)) for t, data in entries]


# --- end to end ---------------------------------------------------------------------------------

SCALAR = {'/quat': 'quaternion', '/imu': 'imu', '/pose': 'pose',
          '/pose_cov': 'pose_with_covariance', '/odom': 'odometry', '/transform': 'transform',
          '/rpy': 'euler', '/rv': 'axis_angle', '/R': 'matrix', '/empty': 'imu'}


@pytest.mark.parametrize('topic', list(SCALAR))
def test_scalar_outputs_equal_the_node_conversion_byte_for_byte(converted: Any,
                                                                topic: str) -> None:
    expected = expected_scalar(SCALAR[topic], deserialized(converted['input'], topic),
                               StreamOptions())
    for suffix, entries in expected.items():
        msgtype, got = converted['output'][f'{topic}/{suffix}']
        assert msgtype == {'quaternion': 'geometry_msgs/msg/QuaternionStamped',
                           'singularity': 'diagnostic_msgs/msg/DiagnosticArray'}.get(
                               suffix, 'geometry_msgs/msg/Vector3Stamped')
        assert got == entries, f'{topic}/{suffix}'


def test_tf_every_child_frame_converted_with_its_transform_header(converted: Any) -> None:
    per_child: Dict[str, List[Tuple[int, Any]]] = {}
    for t, msg in deserialized(converted['input'], '/tf'):
        for transform in msg.transforms:
            per_child.setdefault(transform.child_frame_id, []).append((t, transform))
    assert set(per_child) == {'base_link', 'camera', 'arm/link_1'}
    for child, messages in per_child.items():
        expected = expected_scalar('transform', messages, StreamOptions())
        for suffix, entries in expected.items():
            assert converted['output'][f'/tf/{child}/{suffix}'][1] == entries, (child, suffix)
    frames = converted['summary']['topics']['/tf']['frames']
    assert frames['camera']['messages'] == len(per_child['camera'])


def test_pose_array_outputs_as_the_node_batch_path(converted: Any) -> None:
    stream = OrientationStream('quaternion')
    outputs = {suffix: converted['output'][f'/markers/{suffix}'][1]
               for suffix in ('quaternions', 'euler_array', 'axis_angle_array', 'singularity')}
    statuses = iter(outputs['singularity'])
    for k, (t, msg) in enumerate(deserialized(converted['input'], '/markers')):
        q = np.array([[p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z]
                      for p in msg.poses], dtype=float).reshape(-1, 4)
        conversion = stream.convert_array(q, StreamOptions())
        valid = conversion.valid
        got = deserialize(outputs['quaternions'][k][1], 'geometry_msgs/msg/PoseArray')
        assert outputs['quaternions'][k][0] == t
        assert got.header == msg.header
        for i, p in enumerate(got.poses):
            assert p.position == msg.poses[i].position
            o = p.orientation
            if valid[i]:
                w, x, y, z = conversion.quaternion[i]
                assert (o.x, o.y, o.z, o.w) == (x, y, z, w)
            else:
                assert (o.x, o.y, o.z, o.w) == (0.0, 0.0, 0.0, 0.0)
        for suffix, values in (('euler_array', conversion.euler),
                               ('axis_angle_array', conversion.rotation_vector)):
            array = deserialize(outputs[suffix][k][1], 'std_msgs/msg/Float64MultiArray')
            assert [(d.label, d.size, d.stride) for d in array.layout.dim] == [
                ('rows', len(q), 3 * len(q)), ('cols', 3, 3)]
            expected = np.where(valid[:, None], values, 0.0)
            assert np.array_equal(array.data.reshape(-1, 3), expected)
            assert not np.isnan(array.data).any()
        found = []
        for i in range(len(q)):
            if not valid[i]:
                found.append(status_msg(rejection_fields(in_ros_order(RotationError(
                    conversion.errors[i], conversion.reasons[i]), q[i]), 'pose_array'),
                    f'{msg.header.frame_id}[{i}]', i))
            elif conversion.report(i).level != Level.OK:
                found.append(status_msg(singularity_fields(conversion.report(i), 'pose_array'),
                                        f'{msg.header.frame_id}[{i}]', i))
        if found:
            t_status, data = next(statuses)
            assert t_status == t
            assert data == serialize(T['diagnostic_msgs/msg/DiagnosticArray'](
                header=msg.header, status=found), 'diagnostic_msgs/msg/DiagnosticArray')
    assert next(statuses, None) is None


def test_values_agree_with_scipy(converted: Any) -> None:
    out = converted['output']
    for t, msg in deserialized(converted['input'], '/quat')[:20]:
        o = msg.quaternion
        rotation = Rotation.from_quat([o.x, o.y, o.z, o.w])
        index = [e[0] for e in out['/quat/euler'][1]].index(t)
        euler = deserialize(out['/quat/euler'][1][index][1], 'geometry_msgs/msg/Vector3Stamped')
        rv = deserialize(out['/quat/axis_angle'][1][index][1],
                         'geometry_msgs/msg/Vector3Stamped')
        q = deserialize(out['/quat/quaternion'][1][index][1],
                        'geometry_msgs/msg/QuaternionStamped').quaternion
        got = Rotation.from_euler('xyz', [euler.vector.x, euler.vector.y, euler.vector.z])
        assert (got * rotation.inv()).magnitude() < 1e-12
        assert np.allclose([rv.vector.x, rv.vector.y, rv.vector.z], rotation.as_rotvec(),
                           atol=1e-12) or rotation.magnitude() > math.pi - 1e-6
        assert abs(abs(np.dot([q.x, q.y, q.z, q.w], rotation.as_quat())) - 1.0) < 1e-12


def test_every_input_topic_copied_unchanged_and_counts_add_up(converted: Any) -> None:
    inp, out = converted['input'], converted['output']
    for topic, (msgtype, entries) in inp.items():
        assert out[topic] == (msgtype, entries)
    summary = converted['summary']
    assert summary['messages'] == sum(len(e) for _, e in inp.values())
    assert summary['written'] == sum(len(e) for t, (_, e) in out.items() if t not in inp)
    assert out['/empty/quaternion'][1] == [] and summary['topics']['/empty']['messages'] == 0
    imu = summary['topics']['/imu']
    assert imu['skipped'] == sum(1 for _, m in deserialized(inp, '/imu')
                                 if m.orientation_covariance[0] == -1.0)
    assert imu['rejected'] == {'non_finite': 2, 'zero_norm': 1, 'norm_error': 1}
    assert summary['topics']['/quat']['at_gimbal_lock'] >= 2
    assert summary['topics']['/quat']['near_pi'] >= 2
    assert summary['topics']['/R']['projected'] == 1
    assert summary['topics']['/R']['rejected'] == {'shape': 1, 'determinant': 1}
    for topic, entry in summary['topics'].items():
        for suffix, count in entry.get('outputs', {}).items():
            assert len(out[suffix][1]) == count
    assert converted['status'] == 1 and converted['stderr'] == ''


def test_csv_one_file_per_stream_one_row_per_orientation(converted: Any) -> None:
    directory = converted['tmp'] / 'csv'
    names = sorted(p.name for p in directory.iterdir())
    assert '_imu.csv' in names and '_tf_arm_link_1.csv' in names and '_markers.csv' in names
    lines = (directory / '_quat.csv').read_text().splitlines()
    assert lines[0] == ('log_time_ns,stamp,frame_id,qx,qy,qz,qw,euler_1_x_rad,euler_2_y_rad,'
                        'euler_3_z_rad,rx,ry,rz,level,message')
    assert len(lines) - 1 == len(converted['input']['/quat'][1])
    first = lines[1].split(',')
    t, msg = deserialized(converted['input'], '/quat')[0]
    assert int(first[0]) == t and first[1] == f'{msg.header.stamp.sec}.' \
        f'{msg.header.stamp.nanosec:09d}' and first[2] == 'body'
    euler = deserialize(converted['output']['/quat/euler'][1][0][1],
                        'geometry_msgs/msg/Vector3Stamped').vector
    assert [float(v) for v in first[7:10]] == [euler.x, euler.y, euler.z]
    assert any(',ERROR,"input rejected (non_finite)' in line for line in lines)
    marker_rows = (directory / '_markers.csv').read_text().splitlines()
    assert marker_rows[0].split(',')[3] == 'index'
    assert len(marker_rows) - 1 == sum(len(m.poses) for _, m in deserialized(
        converted['input'], '/markers'))


def test_no_negative_zero_in_the_csv_or_summary_at_a_lock_sample(tmp_path: Path) -> None:
    half = math.sqrt(0.5)
    # Pitch +90 degrees: the lock rule sets the first angle to -0.0, the signed zeros of
    # the input go through to the quaternion and the rotation vector.
    messages = [imu(0, (-0.0, half, -0.0, half)), imu(1, (0.0, half, 0.0, half)),
                imu(2, (0.0, 0.0, 0.6, 0.8))]
    bag = write_bag(tmp_path / 'in', {'/imu': ('sensor_msgs/msg/Imu', messages)})
    for degrees in ((), ('--degrees',)):
        status, out, err = run_bag(bag, tmp_path / 'out', '--csv', tmp_path / 'csv', '--json',
                                   '--force', *degrees)
        assert status == 0, err
        assert '-0.0' not in out and '-0,' not in out
        with open(tmp_path / 'csv' / '_imu.csv', newline='', encoding='utf-8') as table:
            cells = list(csv.reader(table))[1:]
        assert [row[-2] for row in cells] == ['WARN', 'WARN', 'OK']
        assert [row[7] for row in cells[:2]] == ['0.0', '0.0']    # euler_1_x, at lock
        numbers = [cell for row in cells for cell in row[3:13]]
        assert all(not cell.startswith('-0') or float(cell) != 0.0 for cell in numbers)
        assert '-0.0' not in ','.join(numbers)
        status, out, err = run_bag(bag, tmp_path / 'out', '--force', *degrees)
        assert status == 0 and '-0' not in out, out


def test_double_dash_ends_the_bag_options(tmp_path: Path) -> None:
    opts = command.parse_arguments(['--degrees', '--', '--in', '--out'])
    assert (opts.input, opts.output, opts.degrees) == (Path('--in'), Path('--out'), True)
    with pytest.raises(command.BagError, match='expected INPUT and OUTPUT, got 3'):
        command.parse_arguments(['in', '--', '--force', 'out'])


def test_default_topics_skip_ambiguous_types_and_options_apply(tmp_path: Path,
                                                               samples: Any) -> None:
    bag = write_bag(tmp_path / 'in.mcap.d', samples)
    status, out, err = run_bag(bag, tmp_path / 'out', '--json', '--degrees', '--unwrap',
                               '--sequence', 'ZYX', '--quaternion-sign', 'continuous')
    assert status == 1, err
    summary = json.loads(out)
    assert set(summary['topics']) == {'/quat', '/imu', '/pose', '/pose_cov', '/odom',
                                      '/transform', '/tf', '/markers', '/empty'}
    options = StreamOptions(sequence='ZYX', sign='continuous', unwrap=True, angle_unit='deg')
    expected = expected_scalar('quaternion', deserialized(read_bag(bag), '/quat'), options)
    output = read_bag(tmp_path / 'out')
    for suffix, entries in expected.items():
        assert output[f'/quat/{suffix}'][1] == entries
    assert '/rpy/euler' not in output and '/chatter/quaternion' not in output


def test_single_mcap_and_db3_files_are_read(tmp_path: Path, samples: Any) -> None:
    for storage, suffix in (('mcap', '.mcap'), ('sqlite3', '.db3')):
        bag = write_bag(tmp_path / storage, {'/quat': samples['/quat']}, storage)
        status, out, err = run_bag(bag / f'{storage}{suffix}', tmp_path / f'out-{storage}',
                                   '--json')
        assert status == 1, err
        assert json.loads(out)['topics']['/quat']['messages'] == len(samples['/quat'][1])


def test_big_endian_messages_are_converted_like_little_endian(tmp_path: Path,
                                                              samples: Any) -> None:
    msgtype, messages = samples['/imu']
    raw = [bytes(TYPESTORE.serialize_cdr(m, msgtype, little_endian=False)) for m in messages]
    bag = write_bag(tmp_path / 'in', {'/imu': (msgtype, [])}, raw={'/imu': raw})
    assert raw[0][:2] == b'\x00\x00'
    status, out, err = run_bag(bag, tmp_path / 'out', '--json')
    entries = read_bag(bag)['/imu'][1]
    expected = expected_scalar('imu', [(t, deserialize(d, msgtype)) for t, d in entries],
                               StreamOptions())
    output = read_bag(tmp_path / 'out')
    for suffix, want in expected.items():
        assert output[f'/imu/{suffix}'][1] == want


def test_malformed_message_is_counted_and_the_rest_converted(tmp_path: Path,
                                                             samples: Any) -> None:
    msgtype, messages = samples['/imu']
    good = bytes(TYPESTORE.serialize_cdr(messages[0], msgtype))
    bag = write_bag(tmp_path / 'in', {'/imu': (msgtype, messages[:5]),
                                      '/markers': samples['/markers']},
                    raw={'/imu': [good[:30], b'\x00\x01\x00\x00\xff\xff', b'junk'],
                         '/markers': [b'\x00\x01\x00\x00' + b'\x01' * 3]})
    status, out, err = run_bag(bag, tmp_path / 'out', '--json')
    assert status == 1, err
    summary = json.loads(out)['topics']
    assert summary['/imu']['rejected'] == {'malformed': 3}
    assert summary['/imu']['converted'] + summary['/imu']['skipped'] == 5
    assert summary['/imu']['messages'] == 8
    assert summary['/markers']['rejected']['malformed'] == 1
    output = read_bag(tmp_path / 'out')
    assert len(output['/imu'][1]) == 8
    status_msgs = [deserialize(d, 'diagnostic_msgs/msg/DiagnosticArray')
                   for _, d in output['/imu/singularity'][1]]
    malformed = [s for s in status_msgs if 'malformed' in s.status[0].message]
    assert len(malformed) == 3 and malformed[0].status[0].level == 2


# --- the CDR writers and readers ----------------------------------------------------------------

@pytest.mark.parametrize('frame_id', ['', 'a', 'ab', 'abc', 'abcd', 'frame_with_9'])
def test_cdr_writers_equal_rosbags_and_rclpy(frame_id: str) -> None:
    rclpy_serialization = pytest.importorskip('rclpy.serialization')
    from diagnostic_msgs.msg import DiagnosticArray as RclDiagnosticArray
    from geometry_msgs.msg import QuaternionStamped as RclQuaternionStamped
    from geometry_msgs.msg import Vector3Stamped as RclVector3Stamped
    from std_msgs.msg import Float64MultiArray as RclFloat64MultiArray

    head = header(3, frame_id)
    head_bytes = cdr.header_bytes(head.stamp.sec, head.stamp.nanosec, frame_id)
    prefix = cdr.stamped_prefix(head_bytes)
    q = (0.5, -0.5, 0.25, math.sqrt(0.375))     # w, x, y, z
    mine = cdr.quaternion_stamped(prefix, (q[1], q[2], q[3], q[0]))
    msg = T['geometry_msgs/msg/QuaternionStamped'](
        header=head, quaternion=T['geometry_msgs/msg/Quaternion'](x=q[1], y=q[2], z=q[3], w=q[0]))
    assert mine == serialize(msg, 'geometry_msgs/msg/QuaternionStamped')
    # rclpy leaves its padding bytes uninitialised, so it is held to what it reads back.
    got = rclpy_serialization.deserialize_message(mine, RclQuaternionStamped)
    assert (got.header.frame_id, got.header.stamp.sec, got.header.stamp.nanosec) == (
        frame_id, head.stamp.sec, head.stamp.nanosec)
    assert (got.quaternion.w, got.quaternion.x, got.quaternion.y, got.quaternion.z) == q
    v = cdr.vector3_stamped(prefix, (1.5, -2.0, 1e-300))
    assert v == serialize(T['geometry_msgs/msg/Vector3Stamped'](
        header=head, vector=T['geometry_msgs/msg/Vector3'](x=1.5, y=-2.0, z=1e-300)),
        'geometry_msgs/msg/Vector3Stamped')
    got = rclpy_serialization.deserialize_message(v, RclVector3Stamped)
    assert (got.vector.x, got.vector.y, got.vector.z) == (1.5, -2.0, 1e-300)
    assert got.header.frame_id == frame_id
    statuses = [cdr.Status(1, 'rot_convert: singularity', 'near ' + 'x' * len(frame_id),
                           frame_id, [('a', ''), ('key' * len(frame_id), 'value')]),
                cdr.Status(2, 'n', '', b'hw[3]', [])]
    diag = cdr.diagnostic_array(head_bytes, statuses)
    assert diag == serialize(T['diagnostic_msgs/msg/DiagnosticArray'](header=head, status=[
        T['diagnostic_msgs/msg/DiagnosticStatus'](
            level=s.level, name=s.name, message=s.message,
            hardware_id=s.hardware_id if isinstance(s.hardware_id, str)
            else s.hardware_id.decode(),
            values=[T['diagnostic_msgs/msg/KeyValue'](key=k, value=val) for k, val in s.values])
        for s in statuses]), 'diagnostic_msgs/msg/DiagnosticArray')
    got = rclpy_serialization.deserialize_message(diag, RclDiagnosticArray)
    assert got.header.frame_id == frame_id
    assert [(ord(g.level), g.name, g.message, g.hardware_id,
             [(kv.key, kv.value) for kv in g.values]) for g in got.status] == [
        (s.level, s.name, s.message,
         s.hardware_id if isinstance(s.hardware_id, str) else s.hardware_id.decode(),
         list(s.values)) for s in statuses]
    for rows in (0, 1, 3):
        values = np.arange(3 * rows, dtype=float).reshape(rows, 3) - 1.5
        array = cdr.multiarray_n_by_3(values)
        got = rclpy_serialization.deserialize_message(array, RclFloat64MultiArray)
        assert list(got.data) == list(values.ravel())
        assert [(d.label, d.size, d.stride) for d in got.layout.dim] == [
            ('rows', rows, 3 * rows), ('cols', 3, 3)]
        assert array == serialize(deserialize(array, 'std_msgs/msg/Float64MultiArray'),
                                  'std_msgs/msg/Float64MultiArray')
        decoded = deserialize(array, 'std_msgs/msg/Float64MultiArray')
        assert np.array_equal(decoded.data, values.ravel())


def test_cdr_readers_read_what_rosbags_writes(samples: Any) -> None:
    for topic, input_type in SCALAR.items():
        msgtype, messages = samples[topic]
        for msg in messages:
            data = serialize(msg, msgtype)
            if input_type == 'matrix':
                try:
                    reading = cdr.read_float64_multiarray(data)
                except RotationError as error:
                    assert error.reason == 'shape'
                    assert len(msg.data) - msg.layout.data_offset != 9
                    continue
                assert list(reading.values) == list(msg.data)[msg.layout.data_offset:]
                continue
            reading = cdr.READERS[input_type](data)
            assert cdr.stamp_of(reading.header)[0] == msg.header.stamp.sec
            assert reading.frame_id == msg.header.frame_id
            value = reading.values
            if cdr.INPUTS[input_type].kind == 'quaternion':
                value = quaternion_from_xyzw(value)
            want = core_value(input_type, msg)
            assert np.array_equal(value, want, equal_nan=True)
    for msg in samples['/tf'][1]:
        read = cdr.read_tf_message(serialize(msg, 'tf2_msgs/msg/TFMessage'))
        assert [c.decode() for _, c, _ in read] == [t.child_frame_id for t in msg.transforms]
    for msg in samples['/markers'][1]:
        view = cdr.read_pose_array(serialize(msg, 'geometry_msgs/msg/PoseArray'))
        assert view.poses.shape == (len(msg.poses), 7)


@pytest.mark.parametrize('cut', [0, 3, 4, 10, 17, 20, 40])
def test_cdr_readers_raise_malformed_on_short_bytes(samples: Any, cut: int) -> None:
    for topic, reader in (('/quat', cdr.read_quaternion_stamped), ('/imu', cdr.read_imu),
                          ('/odom', cdr.read_odometry), ('/R', cdr.read_float64_multiarray),
                          ('/markers', cdr.read_pose_array),
                          ('/tf', cdr.read_tf_message)):
        msgtype, messages = samples[topic]
        data = serialize(messages[-1 if topic == '/markers' else 1], msgtype)
        with pytest.raises(cdr.MalformedMessage):
            reader(data[:cut])


# --- errors --------------------------------------------------------------------------------

def assert_one_line_error(status: int, err: str, *words: str) -> None:
    assert status == 2, err
    assert err.startswith('rot-convert: error: ') and err.count('\n') == 1, err
    assert 'Traceback' not in err
    for word in words:
        assert word in err


@pytest.fixture
def small_bag(tmp_path: Path, samples: Any) -> Path:
    return write_bag(tmp_path / 'in', {k: samples[k] for k in ('/quat', '/rpy', '/chatter')})


def test_named_topic_missing_or_not_convertible(small_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / 'out'
    assert_one_line_error(*run_bag(small_bag, out, '--topic', '/nope')[::2], '/nope')
    assert_one_line_error(*run_bag(small_bag, out, '--topic', '/chatter')[::2], 'String')
    assert_one_line_error(*run_bag(small_bag, out, '--topic', '/rpy')[::2], '/rpy:euler')
    assert_one_line_error(*run_bag(small_bag, out, '--topic', '/rpy:imu')[::2], 'Vector3')
    assert_one_line_error(*run_bag(small_bag, out, '--topic', '/rpy:bogus')[::2], 'bogus')
    assert_one_line_error(*run_bag(small_bag, out, '--storage', 'rosbag1')[::2])
    assert_one_line_error(*run_bag(small_bag)[::2], 'INPUT and OUTPUT')
    assert not out.exists()


def test_existing_output_refused_unless_force(small_bag: Path, tmp_path: Path) -> None:
    out = tmp_path / 'out'
    out.mkdir()
    (out / 'keep.txt').write_text('mine')
    assert_one_line_error(*run_bag(small_bag, out)[::2], '--force')
    assert (out / 'keep.txt').read_text() == 'mine'
    status, _, err = run_bag(small_bag, out, '--force')
    assert status == 1 and err == '', err
    assert not (out / 'keep.txt').exists() and (out / 'metadata.yaml').exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith('.')] == []


def test_interrupted_run_leaves_no_bag_under_the_final_name(
        small_bag: Path, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def interrupt(self: Any, progress: Any) -> int:
        raise KeyboardInterrupt
    monkeypatch.setattr(command.BagRun, 'run', interrupt)
    status, _, err = run_bag(small_bag, tmp_path / 'out')
    assert status == 130 and 'interrupted' in err
    assert not (tmp_path / 'out').exists()
    assert [p.name for p in tmp_path.iterdir() if p.name.startswith('.')] == []


def test_no_convertible_topic_and_not_a_bag(tmp_path: Path, samples: Any) -> None:
    bag = write_bag(tmp_path / 'chat', {'/chatter': samples['/chatter']})
    assert_one_line_error(*run_bag(bag, tmp_path / 'out')[::2], 'no topic of a type')
    (tmp_path / 'plain').mkdir()
    assert_one_line_error(*run_bag(tmp_path / 'plain', tmp_path / 'o')[::2], 'metadata.yaml')
    (tmp_path / 'x.txt').write_text('hello')
    assert_one_line_error(*run_bag(tmp_path / 'x.txt', tmp_path / 'o')[::2], 'x.txt')
    assert_one_line_error(*run_bag(tmp_path / 'missing', tmp_path / 'o')[::2], 'missing')
    (tmp_path / 'fake.mcap').write_bytes(b'not an mcap file at all' * 10)
    assert_one_line_error(*run_bag(tmp_path / 'fake.mcap', tmp_path / 'o')[::2], 'fake.mcap')
    (tmp_path / 'fake.db3').write_bytes(b'SQLite format 3\0' + b'\xff' * 200)
    assert_one_line_error(*run_bag(tmp_path / 'fake.db3', tmp_path / 'o')[::2], 'fake.db3')
    meta = bag / 'metadata.yaml'
    meta.write_text(meta.read_text().replace('storage_identifier: mcap',
                                             'storage_identifier: fancy'))
    assert_one_line_error(*run_bag(bag, tmp_path / 'o')[::2], 'fancy')
    assert not (tmp_path / 'o').exists()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_truncated_and_flipped_bags_never_trace_back(tmp_path: Path, samples: Any,
                                                     storage: str) -> None:
    bag = write_bag(tmp_path / 'good', {k: samples[k] for k in ('/quat', '/imu', '/tf')},
                    storage)
    data_file = next(p for p in bag.iterdir() if p.suffix in ('.mcap', '.db3'))
    original = data_file.read_bytes()
    rng = np.random.default_rng(11)
    cases = [original[:n] for n in (0, 8, len(original) // 3, len(original) // 2,
                                    len(original) - 9)]
    for _ in range(12):
        damaged = bytearray(original)
        for at in rng.integers(0, len(original), size=int(rng.integers(1, 40))):
            damaged[at] ^= 0xFF
        cases.append(bytes(damaged))
    twos = 0
    for k, case in enumerate(cases):
        data_file.write_bytes(case)
        out = tmp_path / f'out{k}'
        status, _, err = run_bag(bag, out)
        assert status in (0, 1, 2) and 'Traceback' not in err, err
        if status == 2:
            twos += 1
            assert_one_line_error(status, err, str(bag))
            assert not out.exists()
    assert twos >= 5


def test_truncated_bag_in_a_subprocess_one_line(tmp_path: Path, samples: Any) -> None:
    bag = write_bag(tmp_path / 'good', {'/quat': samples['/quat']})
    data_file = bag / 'good.mcap'
    data_file.write_bytes(data_file.read_bytes()[:200])
    result = subprocess.run([sys.executable, '-m', 'rot_convert', 'bag', str(bag),
                             str(tmp_path / 'out')], capture_output=True, text=True,
                            cwd=ROOT, timeout=60)
    assert_one_line_error(result.returncode, result.stderr, 'good')


# --- no ROS -------------------------------------------------------------------------------------

BLOCK_ROS = """
import importlib.abc, sys
BLOCKED = ('rclpy', 'rosidl', 'rcl_interfaces', 'geometry_msgs', 'sensor_msgs', 'std_msgs',
           'nav_msgs', 'diagnostic_msgs', 'tf2_msgs')
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ImportError('blocked by the test: ' + name)
sys.meta_path.insert(0, Block())
sys.argv = ['rot-convert'] + sys.argv[1:]
from rot_convert.cli.command import main
try:
    main()
finally:
    assert not [m for m in sys.modules if m.split('.')[0] in BLOCKED]
"""


def test_runs_with_rclpy_unimportable(tmp_path: Path, samples: Any) -> None:
    bag = write_bag(tmp_path / 'in', {k: samples[k] for k in ('/imu', '/markers', '/tf')})
    result = subprocess.run(
        [sys.executable, '-c', BLOCK_ROS, 'bag', str(bag), str(tmp_path / 'out'), '--json',
         '--plot', str(tmp_path / 'plots')],
        capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert result.returncode == 1, result.stderr
    assert json.loads(result.stdout)['topics']['/imu']['messages'] == len(samples['/imu'][1])


def test_node_and_plain_cli_do_not_import_rosbags_or_matplotlib() -> None:
    code = ('import sys, rot_convert.cli.command, rot_convert.pipeline.status\n'
            'import rot_convert.core.stream\n'
            'try:\n    import rot_convert.node.converter\nexcept ImportError:\n    pass\n'
            'print([m for m in sys.modules if m.split(".")[0] in ("rosbags", "matplotlib")])')
    result = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                            cwd=ROOT, timeout=60)
    assert result.stdout.strip() == '[]', result.stderr


def test_progress_bar_only_on_a_terminal(small_bag: Path, tmp_path: Path) -> None:
    status, out, err = run_bag(small_bag, tmp_path / 'quiet')
    assert status == 1 and err == ''
    import pty
    leader, follower = pty.openpty()
    try:
        result = subprocess.run([sys.executable, '-m', 'rot_convert', 'bag', str(small_bag),
                                 str(tmp_path / 'loud')], stdout=subprocess.PIPE,
                                stderr=follower, cwd=ROOT, timeout=60)
        os.close(follower)
        follower = -1
        shown = b''
        while True:
            try:
                chunk = os.read(leader, 4096)
            except OSError:
                break
            if not chunk:
                break
            shown += chunk
    finally:
        if follower >= 0:
            os.close(follower)
        os.close(leader)
    assert result.returncode == 1
    assert b'messages' in shown and b'msg/s' in shown and b'left' in shown


def test_input_types_table_matches_the_node() -> None:
    messages = pytest.importorskip('rot_convert.node.messages')
    for input_type in cdr.NODE_INPUT_TYPES:
        spec = cdr.INPUTS[input_type]
        assert MESSAGE_TYPES[input_type] == messages.ros_type_name(spec.msg_type)


def test_lean_writer_writes_the_bytes_rosbags_writes(tmp_path: Path, samples: Any) -> None:
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer
    from rot_convert.cli.bag.writer import BagWriter

    entries = [(k * 1000 + 7 * (k % 3), serialize(m, 'sensor_msgs/msg/Imu'))
               for k, m in enumerate(samples['/imu'][1] * 200)]
    files = []
    for name, writer_type in (('plain', Writer), ('lean', BagWriter)):
        writer = writer_type(tmp_path / name / 'bag', version=8,
                             storage_plugin=StoragePlugin.MCAP)
        writer.open()
        connections = [writer.add_connection(topic, 'sensor_msgs/msg/Imu', typestore=TYPESTORE)
                       for topic in ('/a', '/b')]
        for k, (t, data) in enumerate(entries):
            writer.write(connections[k % 2], t, data)
        writer.close()
        files.append(((tmp_path / name / 'bag' / 'bag.mcap').read_bytes(),
                      (tmp_path / name / 'bag' / 'metadata.yaml').read_text()))
    assert files[0] == files[1]


def test_make_bag_prints_what_it_wrote(tmp_path: Path) -> None:
    result = subprocess.run(
        [sys.executable, str(ROOT / 'bench' / 'make_bag.py'), str(tmp_path / 'tumble'),
         '--count', '200'], capture_output=True, text=True, timeout=120, cwd=ROOT)
    assert result.returncode == 0, result.stderr
    written = {topic: len(entries) for topic, (_, entries) in
               read_bag(tmp_path / 'tumble').items()}
    counts = ', '.join(f'{topic} {n}' for topic, n in written.items())
    assert result.stdout == (f'{tmp_path / "tumble"}: {sum(written.values())} messages on '
                             f'{len(written)} topics (mcap): {counts}\n')
    assert written['/imu'] == 200 and sum(written.values()) == 200 + 3 * 20 + 2 * 2


def magnetic_field(k: int, xyz: Tuple[float, float, float]) -> Any:
    """Return a sensor_msgs/msg/MagneticField."""
    return T['sensor_msgs/msg/MagneticField'](
        header=header(k, 'mag_link'), magnetic_field=T['geometry_msgs/msg/Vector3'](
            x=xyz[0], y=xyz[1], z=xyz[2]),
        magnetic_field_covariance=np.diag([1.0, 2.0, 3.0]).ravel())


def test_a_magnetometer_is_converted_with_frame_options_only(tmp_path: Path) -> None:
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import MagneticField
    bag = write_bag(tmp_path / 'in', {
        '/mag': ('sensor_msgs/msg/MagneticField', [magnetic_field(k, (1.0, 2.0, 3.0 + k))
                                                   for k in range(3)]),
        '/imu': ('sensor_msgs/msg/Imu', [imu(k, (0.0, 0.0, 0.0, 1.0)) for k in range(3)])})
    status, _, err = run_bag(bag, tmp_path / 'plain')
    assert status == 0, err
    out = read_bag(tmp_path / 'plain')
    assert '/imu/quaternion' in out and not [t for t in out if t.startswith('/mag/')]
    status, stdout, err = run_bag(bag, tmp_path / 'framed', '--input-body-frame', 'frd',
                                  '--output-frame-id', 'base_link',
                                  '--output-world-frame-id', 'odom', '--csv', tmp_path / 'csv')
    assert status == 0, err
    out = read_bag(tmp_path / 'framed')
    assert sorted(t for t in out if t.startswith('/mag/')) == [
        '/mag/magnetic_field', '/mag/singularity']
    fields = [deserialize_message(data, MagneticField)
              for _, data in out['/mag/magnetic_field'][1]]
    assert [(m.magnetic_field.x, m.magnetic_field.y, m.magnetic_field.z) for m in fields] == [
        (1.0, -2.0, -3.0 - k) for k in range(3)]
    assert {m.header.frame_id for m in fields} == {'base_link'}
    assert 'world frame_id odom, body frame_id base_link' in stdout
    assert '/imu/imu' in out
    assert sorted(p.name for p in (tmp_path / 'csv').iterdir()) == ['_imu.csv']


def test_the_euler_uncertainty_outputs_are_written_and_tabulated(tmp_path: Path) -> None:
    from rclpy.serialization import deserialize_message
    from geometry_msgs.msg import Vector3Stamped
    qs = [tuple(q) for q in Rotation.random(5, random_state=3).as_quat()]
    bag = write_bag(tmp_path / 'in', {'/imu': ('sensor_msgs/msg/Imu',
                                               [imu(k, q) for k, q in enumerate(qs)])})
    status, _, err = run_bag(bag, tmp_path / 'out', '--degrees', '--outputs',
                             'euler,euler_stddev,euler_rate', '--csv', tmp_path / 'csv')
    assert status == 0, err
    out = read_bag(tmp_path / 'out')
    assert sorted(t for t in out if t.startswith('/imu/')) == [
        '/imu/euler', '/imu/euler_rate', '/imu/euler_stddev', '/imu/singularity']
    with open(tmp_path / 'csv' / '_imu.csv', newline='') as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 5
    for name, suffix in (('euler_stddev', 'stddev_deg'), ('euler_rate', 'rate_deg_s')):
        published = [deserialize_message(data, Vector3Stamped) for _, data in
                     out[f'/imu/{name}'][1]]
        assert len(published) == 5
        for row, msg in zip(rows, published):
            got = [float(row[f'euler_{k}_{axis}_{suffix}'])
                   for k, axis in ((1, 'x'), (2, 'y'), (3, 'z'))]
            assert got == [msg.vector.x, msg.vector.y, msg.vector.z], name
    status, _, err = run_bag(bag, tmp_path / 'bad', '--outputs', 'euler,sigma')
    assert status == 2 and 'sigma' in err and len(err.strip().splitlines()) == 1
