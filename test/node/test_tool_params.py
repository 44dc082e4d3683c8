"""
The parameters of ``monitor`` and ``demo_source``: one table each, checked as the converter's.

Without DDS: each table's bad values are refused in one line naming the parameter, what it
got and what it takes; integers are numbers for the floating-point parameters; every
default passes its own check; ``--help`` lists every parameter. As processes: the installed
executables end a bad ``-p`` with that line on stderr and exit status 2, never a traceback,
and start with an integer for a floating-point parameter.
"""

from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
import re
import signal
from typing import Any, List, Optional

import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.demo import monitor
from rot_convert.demo import source
from rot_convert.node.converter import ConverterNode
from rot_convert.node.parameters import check_value
from rot_convert.node.parameters import coerce_parameter
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.params import PARAMETERS as CONVERTER
from std_msgs.msg import Header
from support.ros import ProcessLauncher
from support.ros import run_executable
import yaml

#: (executable, parameter, bad value as typed, the words its error must contain).
BAD = [
    ('monitor', 'lines_per_second', '0.0', 'a number from 0.1 to 1000'),
    ('monitor', 'lines_per_second', 'abc', 'a number from 0.1 to 1000'),
    ('monitor', 'lines_per_second', '.inf', 'a number from 0.1 to 1000'),
    ('monitor', 'time_origin', '-5', 'a number from 0 to 1e+12'),
    ('monitor', 'time_origin', '.nan', 'a number from 0 to 1e+12'),
    ('monitor', 'time_origin', 'now', 'a number from 0 to 1e+12'),
    ('monitor', 'input', '1abc', 'an input name of letters, digits and _ starting with'),
    ('monitor', 'input', 'bad name', 'an input name of letters, digits and _'),
    ('monitor', 'input', '[a, b]', 'an input name'),
    ('monitor', 'converter', '/a//b', 'a node name such as /rot_convert'),
    ('monitor', 'converter', '/robot 1/conv', 'a node name such as /rot_convert'),
    ('monitor', 'converter', '5', 'a node name'),
    ('demo_source', 'rate', '0', 'a number from 0.1 to 1000'),
    ('demo_source', 'rate', 'fast', 'a number from 0.1 to 1000'),
    ('demo_source', 'input_type', 'bogus', 'one of quaternion, imu, pose'),
    ('demo_source', 'input_type', 'tf', 'one of quaternion, imu, pose'),
    ('demo_source', 'euler_sequence', 'xyy', '24 Euler sequences'),
    ('demo_source', 'angle_unit', 'degrees', 'one of rad, deg'),
    ('demo_source', 'cycle_period', '0.0', 'a number from 0.1 to 3600'),
    ('demo_source', 'bad_input_every', '-1', 'a whole number from 0 to 1000000'),
    ('demo_source', 'bad_input_every', '2.5', 'a whole number from 0 to 1000000'),
    ('demo_source', 'frame_id', '5', 'a string'),
    ('demo_source', 'qos', 'fast', 'one of sensor_data, reliable, system_default'),
    ('demo_source', 'poses', '0', 'a whole number from 1 to 100000'),
]

MODULES = {'monitor': monitor, 'demo_source': source}


def test_every_parameter_has_a_bad_value() -> None:
    for name, module in MODULES.items():
        assert {case[1] for case in BAD if case[0] == name} == set(module.PARAMETERS), name


@pytest.mark.parametrize('program,name,text,expected', BAD)
def test_a_bad_value_is_one_line_naming_it(program: str, name: str, text: str,
                                           expected: str) -> None:
    check = MODULES[program].check_command_line
    with pytest.raises(ConfigurationError, match=re.escape(expected)) as info:
        check([program, '--ros-args', '-p', f'{name}:={text}'])
    message = str(info.value)
    assert message.startswith(f'{name}: got ') and '\n' not in message
    assert f'(-p {name}:={text})' in message


@pytest.mark.parametrize('program,name,text,expected', BAD[::3])
def test_a_bad_value_from_a_params_file(tmp_path: Path, program: str, name: str, text: str,
                                        expected: str) -> None:
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': {name: yaml.safe_load(text)}}}))
    with pytest.raises(ConfigurationError, match=re.escape(expected)) as info:
        MODULES[program].check_command_line([program, '--ros-args', '--params-file', str(path)])
    assert f'--params-file {path}' in str(info.value)


@pytest.mark.parametrize('table', [CONVERTER, monitor.PARAMETERS, source.PARAMETERS],
                         ids=['converter', 'monitor', 'demo_source'])
def test_every_default_passes_its_own_check(table: Any) -> None:
    for name, row in table.items():
        assert check_value(table, name, row.default) == row.default, name


@pytest.mark.parametrize('program,name', [
    ('monitor', 'lines_per_second'), ('monitor', 'time_origin'), ('demo_source', 'rate'),
    ('demo_source', 'cycle_period')])
def test_an_integer_is_a_number(program: str, name: str) -> None:
    table = MODULES[program].PARAMETERS
    value = check_value(table, name, 10)
    assert value == 10.0 and isinstance(value, float)
    assert MODULES[program].check_command_line([program, '--ros-args', '-p', f'{name}:=10']) == []


@pytest.mark.parametrize('value', ['', '*', 'odom', 'front_left_imu', '/odom'])
def test_monitor_input_takes_every_input_or_a_name(value: str) -> None:
    assert check_value(monitor.PARAMETERS, 'input', value) == value


@pytest.mark.parametrize('value', ['/rot_convert', 'rot_convert', '/robot1/imu_conv',
                                   '/_a/b_2/'])
def test_monitor_converter_takes_a_node_name(value: str) -> None:
    assert check_value(monitor.PARAMETERS, 'converter', value) == value


def test_unknown_names_are_warned_not_refused() -> None:
    (warning,) = monitor.check_command_line(['monitor', '--ros-args', '-p', 'lines:=3'])
    assert warning.startswith('lines (-p lines:=3) is not a parameter')


@pytest.mark.parametrize('text,taken', [('ned', 'ned'), ('NED', 'ned'), ('Ned', 'ned'),
                                        ('FRD', 'frd')])
def test_frame_names_in_either_case(text: str, taken: str) -> None:
    name = 'input_world_frame' if taken == 'ned' else 'input_body_frame'
    assert check_value(CONVERTER, name, text) == taken


def test_an_empty_list_at_run_time_is_answered_by_our_check() -> None:
    # `ros2 param set /rot_convert outputs '[]'` sends an empty list typed as booleans.
    empty = Parameter('outputs', Parameter.Type.BOOL_ARRAY, [])
    coerced = coerce_parameter(CONVERTER, empty)
    assert coerced.type_ == Parameter.Type.STRING_ARRAY and coerced.value == []
    with pytest.raises(ConfigurationError, match=r'^outputs: got \[\]; expected a list of'):
        check_value(CONVERTER, 'outputs', coerced.value)
    number = coerce_parameter(CONVERTER, Parameter('diagnostics_period', value=2))
    assert number.type_ == Parameter.Type.DOUBLE and number.value == 2.0
    other = Parameter('euler_sequence', value='ZYX')
    assert coerce_parameter(CONVERTER, other) is other


@pytest.mark.parametrize('program', ['monitor', 'demo_source'])
def test_help_lists_every_parameter_with_what_it_takes(program: str) -> None:
    module = MODULES[program]
    text = module.usage()
    assert re.findall(r'^  (\w+) \(', text, re.MULTILINE) == list(module.PARAMETERS)
    words = ' '.join(text.split())
    for row in module.PARAMETERS.values():
        assert ' '.join(row.expected.split()) in words
    assert max(len(line) for line in text.splitlines()) <= 100


def test_demo_source_help_says_how_to_feed_any_topic_and_type() -> None:
    words = ' '.join(source.usage().split())
    assert '-r input:=TOPIC publishes on TOPIC' in words
    assert '-p input_type:=TYPE' in words
    assert 'pose_array' in words


# --- the installed executables ---------------------------------------------------------------

@pytest.mark.parametrize('program', ['monitor', 'demo_source'])
def test_every_bad_value_ends_the_executable_with_one_line_and_2(ros_domain: int,
                                                                 program: str) -> None:
    cases = [case for case in BAD if case[0] == program]

    def run_case(case: tuple) -> Optional[tuple]:
        _, name, text, expected = case
        result = run_executable(program, ['--ros-args', '-p', f'{name}:={text}'], ros_domain)
        lines = result.stderr.strip().splitlines()
        if (result.returncode == 2 and len(lines) == 1 and 'Traceback' not in result.stderr
                and lines[0].startswith(f'rot_convert {program}: invalid parameter {name}: got ')
                and expected in lines[0]):
            return None
        return (name, text, result.returncode, result.stderr[-400:])

    with ThreadPoolExecutor(max_workers=3) as pool:
        failures = [f for f in pool.map(run_case, cases) if f is not None]
    assert not failures, failures


@pytest.mark.parametrize('program,args,says', [
    ('monitor', ['-p', 'lines_per_second:=10', '-p', 'time_origin:=5'],
     'at most 10 lines a second per kind'),
    ('demo_source', ['-p', 'rate:=50', '-p', 'cycle_period:=4'], 'at 50 Hz, 200 samples'),
    ('demo_source', ['-p', 'input_type:=pose_array', '-p', 'poses:=4', '-r', 'input:=objects'],
     'as pose_array on /objects'),
])
def test_integers_and_every_input_type_start(ros_processes: ProcessLauncher, program: str,
                                             args: List[str], says: str) -> None:
    process = ros_processes.start(program, '--ros-args', *args)
    assert process.wait_for_output(says, 20.0), process.output()
    process.send_signal(signal.SIGINT)
    assert process.wait(10.0) == 0, process.output()
    assert 'Traceback' not in process.output()


@pytest.mark.parametrize('input_type', NODE_INPUT_TYPES)
def test_demo_source_feeds_every_input_type_of_the_converter(ros_context: Any,
                                                             input_type: str) -> None:
    node = ConverterNode(context=ros_context, parameter_overrides=[
        Parameter('input_type', value=input_type)])
    try:
        published = {'pose_array': '/rot_convert/euler_array',
                     'magnetic_field': '/rot_convert/magnetic_field'}
        euler = published.get(input_type, '/rot_convert/euler')    # what the type publishes
        for k, bad in ((5, False), (6, True)):
            msg = source.make_message(input_type, Header(frame_id='odom'),
                                      source.tumbling_quaternion(k, 240, 'xyz'), 'xyz', 'rad',
                                      bad, poses=4)
            topics = [target.topic_name
                      for target, _ in node.handle_bytes(serialize_message(msg))]
            if bad:
                # Rejected (every pose of an array but the bad one is still converted).
                assert '/rot_convert/singularity' in topics, topics
            else:
                assert euler in topics and '/rot_convert/singularity' not in topics, topics
    finally:
        node.destroy_node()


def test_an_empty_list_set_at_run_time_gets_our_reason(ros_context: Any) -> None:
    node = ConverterNode(context=ros_context)
    try:
        (result,) = node.set_parameters([Parameter('outputs', Parameter.Type.BOOL_ARRAY, [])])
        assert not result.successful
        assert result.reason.startswith('outputs: got []; expected a list of quaternion'), (
            result.reason)
        assert node.get_parameter('outputs').value == ['quaternion', 'euler', 'axis_angle']
    finally:
        node.destroy_node()
