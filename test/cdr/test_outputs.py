"""
Test the outputs table (rot_convert.cdr.outputs) and what reads it, without DDS.

The table is the one list of outputs: the ``outputs`` parameter's values, the topics each
input type publishes and their order, the bag's output topics and the pipeline's
publications all come from it. The status names are built and parsed by one pair of
functions (rot_convert.pipeline.names).
"""

from types import SimpleNamespace

import pytest
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.cdr.outputs import DEFAULT_OUTPUTS
from rot_convert.cdr.outputs import default_outputs
from rot_convert.cdr.outputs import OUTPUT_NAMES
from rot_convert.cdr.outputs import OUTPUTS
from rot_convert.cdr.outputs import outputs_of
from rot_convert.cdr.outputs import refused_output
from rot_convert.cdr.outputs import selected
from rot_convert.cdr.outputs import unpublished_outputs
from rot_convert.cdr.outputs import WHOLE_OUTPUTS
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.cdr.write import header_bytes
from rot_convert.cdr.write import stamped_prefix
from rot_convert.cli.bag import topics as bag_topics
from rot_convert.core.frames import frame_correction
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Level
from rot_convert.core.report import LEVEL_NAMES
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline.names import parse_status_name
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.names import StatusName
from rot_convert.pipeline.single import SinglePipeline
from rot_convert.pipeline.single import WRITERS
from rot_convert.pipeline.whole import UNCERTAINTY


def test_the_outputs_parameter_takes_the_table_names_in_publishing_order() -> None:
    from rot_convert.node.params import PARAMETERS
    assert OUTPUT_NAMES == ('quaternion', 'euler', 'axis_angle', 'matrix', 'euler_covariance',
                            'euler_stddev', 'euler_rate', 'imu', 'odometry', 'pose',
                            'pose_with_covariance', 'transform', 'magnetic_field')
    assert set(DEFAULT_OUTPUTS) <= set(OUTPUT_NAMES)
    assert tuple(PARAMETERS['outputs'][0]) == DEFAULT_OUTPUTS
    assert len({o.topic for o in OUTPUTS}) == len(OUTPUTS)


@pytest.mark.parametrize('input_type, topics', [
    ('quaternion', ['quaternion', 'euler', 'axis_angle', 'matrix', 'singularity']),
    ('imu', ['quaternion', 'euler', 'axis_angle', 'matrix', 'euler_covariance', 'euler_stddev',
             'euler_rate', 'imu', 'singularity']),
    ('matrix', ['quaternion', 'euler', 'axis_angle', 'matrix', 'singularity']),
    ('pose_array', ['quaternions', 'euler_array', 'axis_angle_array', 'singularity']),
    ('tf', ['quaternion', 'euler', 'axis_angle', 'matrix', 'singularity']),
    ('odometry', ['quaternion', 'euler', 'axis_angle', 'matrix', 'euler_covariance',
                  'euler_stddev', 'euler_rate', 'odometry', 'singularity']),
    ('pose_with_covariance', ['quaternion', 'euler', 'axis_angle', 'matrix',
                              'euler_covariance', 'euler_stddev', 'pose_with_covariance',
                              'singularity']),
    ('pose', ['quaternion', 'euler', 'axis_angle', 'matrix', 'pose', 'singularity']),
    ('transform', ['quaternion', 'euler', 'axis_angle', 'matrix', 'transform', 'singularity']),
    ('magnetic_field', ['magnetic_field', 'singularity']),
])
def test_each_input_type_gives_its_outputs_singularity_last(
        input_type: str, topics: list) -> None:
    assert [o.topic for o in outputs_of(input_type)] == topics


def test_outputs_select_their_topics_and_singularity_always() -> None:
    assert [o.topic for o in selected('pose_array', ['euler', 'matrix'])] == [
        'euler_array', 'singularity']
    assert [o.topic for o in selected('quaternion', ['imu'])] == ['singularity']
    assert [o.topic for o in selected('imu', ['imu', 'quaternion'])] == [
        'quaternion', 'imu', 'singularity']


def test_every_output_has_a_message_type_and_a_writer() -> None:
    for output in OUTPUTS:
        assert output.msg_type.__name__ == output.type_name.rsplit('/', 1)[1]
    single = {o.topic for name in NODE_INPUT_TYPES if INPUTS[name].carries == 'single'
              for o in outputs_of(name)}
    # The whole messages and the Euler uncertainty are written from the whole message.
    assert single - set(WRITERS) == ({'singularity'} | set(UNCERTAINTY)
                                     | set(WHOLE_OUTPUTS) - {'magnetic_field'})
    assert set(WHOLE_OUTPUTS) == set(LAYOUTS)


@pytest.mark.parametrize('input_type, outputs, words', [
    ('imu', ['odometry'], 'outputs: odometry republishes an Odometry input, expected '
     'input_type odometry, got input_type imu'),
    ('pose', ['imu'], 'outputs: imu republishes an Imu input'),
    ('quaternion', ['euler_covariance'], 'outputs: euler_covariance needs an orientation '
     'covariance, expected input_type imu or pose_with_covariance or odometry'),
    ('pose_with_covariance', ['euler_rate'], 'needs an angular velocity, expected input_type '
     'imu or odometry, got input_type pose_with_covariance'),
])
def test_an_output_of_other_input_types_is_refused_in_words(
        input_type: str, outputs: list, words: str) -> None:
    assert words in refused_output(input_type, outputs)


def test_what_an_input_type_gives_is_not_refused() -> None:
    for input_type in NODE_INPUT_TYPES:
        given = [o.selected_by for o in outputs_of(input_type) if o.selected_by]
        assert refused_output(input_type, given) is None, input_type
    # matrix of a PoseArray selects nothing, and is not refused (the array has no form of it).
    assert refused_output('pose_array', ['matrix']) is None
    assert unpublished_outputs('magnetic_field', ['euler', 'magnetic_field']) == ('euler',)
    assert unpublished_outputs('imu', ['euler']) == ()


def test_the_bag_publishes_the_default_outputs_of_the_table() -> None:
    assert bag_topics.output_topics('quaternion', False) == [
        ('quaternion', 'geometry_msgs/msg/QuaternionStamped'),
        ('euler', 'geometry_msgs/msg/Vector3Stamped'),
        ('axis_angle', 'geometry_msgs/msg/Vector3Stamped'),
        ('singularity', 'diagnostic_msgs/msg/DiagnosticArray')]
    assert [t for t, _ in bag_topics.output_topics('imu', True)] == [
        'quaternion', 'euler', 'axis_angle', 'imu', 'singularity']
    assert [t for t, _ in bag_topics.output_topics('quaternion', True)] == [
        'quaternion', 'euler', 'axis_angle', 'singularity']
    assert [t for t, _ in bag_topics.output_topics('odometry', True)] == [
        'quaternion', 'euler', 'axis_angle', 'odometry', 'singularity']
    assert [t for t, _ in bag_topics.output_topics('odometry', False)] == [
        'quaternion', 'euler', 'axis_angle', 'singularity']
    assert [t for t, _ in bag_topics.output_topics('magnetic_field', False)] == [
        'magnetic_field', 'singularity']
    assert [t for t, _ in bag_topics.output_topics('pose_array', False)] == [
        'quaternions', 'euler_array', 'axis_angle_array', 'singularity']
    assert bag_topics.STATUS_NAME == '/rot_convert: singularity'


def imu_message(covariance: float = 0.01) -> bytes:
    """Return a serialized Imu at gimbal lock of xyz (pitch 90 degrees), built by hand."""
    import struct
    half = 0.5 ** 0.5
    cov = (covariance, 0.0, 0.0, 0.0, covariance, 0.0, 0.0, 0.0, covariance)
    values = (0.0, half, 0.0, half) + cov + (0.0, 0.0, 0.1) + cov + (0.0, 0.0, 9.8) + cov
    return stamped_prefix(header_bytes(1, 2, 'imu_link')) + struct.pack('<37d', *values)


def settings(outputs: tuple, frames: tuple = ()) -> SimpleNamespace:
    stream = StreamOptions(frames=frame_correction(*frames) if frames else None)
    return SimpleNamespace(stream=stream, outputs=frozenset(outputs))


def test_a_message_publishes_in_the_table_order_imu_before_singularity() -> None:
    targets = {o.topic: o.topic for o in outputs_of('imu')}
    pipeline = SinglePipeline('imu', targets, 'n: singularity', lambda d: d)
    published = pipeline.process(imu_message(), settings(OUTPUT_NAMES), lambda: b'')
    # At gimbal lock the Euler uncertainty outputs are left out (counted); the rest in order.
    assert [t for t, _ in published] == [o.topic for o in outputs_of('imu')
                                         if o.topic not in UNCERTAINTY]
    assert pipeline.counts.euler_withheld_near_lock == 1
    # Fewer outputs: the same order, the others left out.
    published = pipeline.process(imu_message(), settings(('imu', 'euler')), lambda: b'')
    assert [t for t, _ in published] == ['euler', 'imu', 'singularity']


def test_the_whole_imu_has_no_negative_zero() -> None:
    """NED/FRD turns zeros of the covariances into -0.0 in the core; none is published."""
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import Imu
    targets = {o.topic: o.topic for o in outputs_of('imu')}
    pipeline = SinglePipeline('imu', targets, 'n: singularity', lambda d: d)
    published = dict(pipeline.process(imu_message(), settings(
        ('imu',), ('ned', 'frd', (0.0, 0.0, 90.0))), lambda: b''))
    msg = deserialize_message(published['imu'], Imu)
    numbers = [*msg.orientation_covariance, *msg.angular_velocity_covariance,
               *msg.linear_acceleration_covariance, msg.angular_velocity.x,
               msg.angular_velocity.y, msg.linear_acceleration.x, msg.linear_acceleration.y]
    assert numbers.count(0.0) >= 18
    assert all(str(v) != '-0.0' for v in numbers), numbers


@pytest.mark.parametrize('node, kind, input_name, name', [
    ('/rot_convert', 'conversion', None, '/rot_convert: conversion'),
    ('/robot1/imu_conv', 'conversion', 'front_imu', '/robot1/imu_conv: front_imu conversion'),
    ('/m', 'summary', None, '/m: summary'),
    ('/m', 'singularity', 'odom', '/m: odom singularity'),
    ('rot_convert', 'conversion', None, 'rot_convert: conversion'),
])
def test_a_status_name_is_built_and_parsed_back(node: str, kind: str, input_name: str,
                                                name: str) -> None:
    assert status_name(node, kind, input_name) == name
    assert parse_status_name(name) == StatusName(node, input_name or '', kind)


@pytest.mark.parametrize('name', [
    'conversion', ': conversion', '/a: b c conversion', '/a: b  conversion', '/a: b other',
    '/a: conversion extra', 'diagnostic_updater: heartbeat'])
def test_other_status_names_are_not_a_converter_s(name: str) -> None:
    assert parse_status_name(name) is None


def test_threshold_defaults_and_level_names_are_defined_once() -> None:
    from rot_convert.node.messages import level_name
    from rot_convert.node.params import PARAMETERS
    import math
    t = DEFAULT_THRESHOLDS
    assert math.radians(PARAMETERS['gimbal_warn_margin_deg'][0]) == t.gimbal_warn_margin
    assert math.radians(PARAMETERS['axis_angle_warn_margin_deg'][0]) == (
        t.axis_angle_warn_margin)
    for name in ('norm_tolerance', 'max_norm_error', 'orthonormality_tolerance',
                 'max_orthonormality_error'):
        assert PARAMETERS[name][0] == getattr(t, name)
    assert [LEVEL_NAMES[level] for level in Level] == [level.name for level in Level]
    assert [level_name(bytes((i,))) for i in range(4)] == list(LEVEL_NAMES)
    assert [level_name(i) for i in range(4)] == list(LEVEL_NAMES)
    assert level_name(b'\x07') == repr(b'\x07')


def test_the_architecture_page_shows_the_outputs_table() -> None:
    from pathlib import Path
    import re
    text = (Path(__file__).resolve().parents[2] / 'docs' / 'architecture.md').read_text()
    rows = re.findall(r'^\| `(\w+)` \| (\S+) \| `?(\w+)`? \|', text, re.MULTILINE)
    assert [(topic, type_name, selected_by) for topic, type_name, selected_by in rows
            if type_name.count('/') == 2] == [
        (o.topic, o.type_name, o.selected_by or 'always') for o in OUTPUTS]


@pytest.mark.parametrize('input_type', NODE_INPUT_TYPES)
def test_the_default_outputs_of_each_input_type_serve_the_node_and_the_bag(input_type) -> None:
    # An input without orientation publishes its own whole message; every other one the
    # three orientation outputs. The node's settings and the bag take the same defaults
    # (the bag adds the whole message when a frame option is given).
    from rot_convert.node.params import PARAMETERS
    from rot_convert.node.settings import settings_from_values
    want = ((input_type,) if INPUTS[input_type].carries == 'vector' else
            ('quaternion', 'euler', 'axis_angle'))
    assert default_outputs(input_type) == want
    assert all(selected(input_type, want))
    values = {name: row.default for name, row in PARAMETERS.items()}
    values['input_type'] = input_type
    assert settings_from_values(values).outputs == frozenset(want)
    assert bag_topics.stream_outputs(input_type, False) == want
    whole = input_type in WHOLE_OUTPUTS and input_type not in want
    assert bag_topics.stream_outputs(input_type, True) == want + ((input_type,) if whole else ())
