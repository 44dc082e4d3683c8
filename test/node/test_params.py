"""
The node's parameter checks without a node: every value from ``-p`` or a params file.

Each parameter has at least two bad values; each must be refused with a message that names
the parameter, the value given and what is expected. Integers are numbers for the
floating-point parameters. The command-line reader applies the sources in order and warns
where a params file overrides an earlier ``-p``.
"""

from pathlib import Path
from typing import Any, List

import pytest
from rot_convert.node.command_line import parameter_sources
from rot_convert.node.params import check_value
from rot_convert.node.params import ConfigurationError
from rot_convert.node.params import PARAMETERS
from rot_convert.node.settings import check_command_line
from rot_convert.node.settings import check_start_up
from support.params_cases import BAD_VALUES
import yaml


def test_every_parameter_has_two_bad_values() -> None:
    counts = dict.fromkeys(PARAMETERS, 0)
    for name, _, _ in BAD_VALUES:
        counts[name] += 1
    assert all(n >= 2 for n in counts.values()), counts


def params_file(tmp_path: Path, values: dict, name: str = 'params.yaml') -> str:
    path = tmp_path / name
    path.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    return str(path)


@pytest.mark.parametrize('name,text,expected', BAD_VALUES)
def test_bad_value_from_the_command_line(name: str, text: str, expected: str) -> None:
    with pytest.raises(ConfigurationError, match=expected) as info:
        check_command_line(['converter', '--ros-args', '-p', f'{name}:={text}'])
    message = str(info.value)
    assert message.startswith(f'{name}: got ')
    assert f'-p {name}:={text}' in message
    assert '\n' not in message


@pytest.mark.parametrize('name,text,expected', BAD_VALUES)
def test_bad_value_from_a_params_file(tmp_path: Path, name: str, text: str,
                                      expected: str) -> None:
    path = params_file(tmp_path, {name: yaml.safe_load(text)})
    with pytest.raises(ConfigurationError, match=expected) as info:
        check_command_line(['converter', '--ros-args', '--params-file', path])
    assert f'--params-file {path}' in str(info.value)


@pytest.mark.parametrize('name', [n for n, row in PARAMETERS.items()
                                  if isinstance(row.default, float)])
def test_an_integer_is_a_number(name: str) -> None:
    value = check_value(name, 1)
    assert value == 1.0 and isinstance(value, float)


def test_integers_from_both_sources_are_taken_as_numbers(tmp_path: Path) -> None:
    path = params_file(tmp_path, {'diagnostics_period': 5})
    assert check_command_line(['converter', '--ros-args', '--params-file', path,
                               '-p', 'gimbal_warn_margin_deg:=5']) == []
    assert check_start_up({'diagnostics_period': 5})['diagnostics_period'] == 5.0


def test_a_value_ros_would_drop_is_still_refused(tmp_path: Path) -> None:
    # A -p of another type than the params file's value is dropped by ROS without a word.
    path = params_file(tmp_path, {'input_qos_depth': 10})
    with pytest.raises(ConfigurationError, match='input_qos_depth: got 10.5'):
        check_command_line(['converter', '--ros-args', '--params-file', path,
                            '-p', 'input_qos_depth:=10.5'])


def test_inconsistent_values_are_refused() -> None:
    with pytest.raises(ConfigurationError, match='norm_tolerance .* must not exceed'):
        check_command_line(['converter', '--ros-args', '-p', 'norm_tolerance:=0.5'])


def test_a_later_params_file_overriding_p_is_warned(tmp_path: Path) -> None:
    path = params_file(tmp_path, {'input_type': 'quaternion'})
    warnings = check_command_line(
        ['converter', '--ros-args', '-p', 'input_type:=imu', '--params-file', path])
    assert len(warnings) == 1
    assert 'input_type' in warnings[0] and 'later one wins' in warnings[0]
    # In the documented order (file first, then -p) nothing is overridden.
    assert check_command_line(
        ['converter', '--ros-args', '--params-file', path, '-p', 'input_type:=imu']) == []


def test_unknown_names_are_warned() -> None:
    (warning,) = check_command_line(['converter', '--ros-args', '-p', 'input_typ:=imu'])
    assert 'input_typ' in warning and 'not a parameter' in warning


@pytest.mark.parametrize('args,expected', [
    (['--ros-args', '-p', 'euler_sequence:=ZYX'], [('-p euler_sequence:=ZYX', 'ZYX')]),
    (['--ros-args', '-p', 'rot_convert:euler_sequence:=ZYX'],
     [('-p rot_convert:euler_sequence:=ZYX', 'ZYX')]),
    (['--ros-args', '-p', 'other_node:euler_sequence:=ZYX'], []),
    (['--ros-args', '-r', '__node:=other_node', '-p', 'other_node:euler_sequence:=ZYX'],
     [('-p other_node:euler_sequence:=ZYX', 'ZYX')]),
    (['-p', 'euler_sequence:=ZYX'], []),     # not a ROS argument
])
def test_command_line_sources(args: List[str], expected: List[Any]) -> None:
    sources = parameter_sources(['converter'] + args)
    assert [(s.where, s.value) for s in sources] == expected


def test_params_file_node_keys(tmp_path: Path) -> None:
    path = tmp_path / 'p.yaml'
    path.write_text(yaml.safe_dump({
        '/**': {'ros__parameters': {'euler_sequence': 'xyz'}},
        '/robot1/imu_conv': {'ros__parameters': {'euler_sequence': 'ZYX'}},
        'other': {'ros__parameters': {'euler_sequence': 'zyz'}},
    }))
    args = ['converter', '--ros-args', '-r', '__ns:=/robot1', '-r', '__node:=imu_conv',
            '--params-file', str(path)]
    assert [s.value for s in parameter_sources(args)] == ['xyz', 'ZYX']


@pytest.mark.parametrize('content,expected', [
    ('a: [1, 2', 'not valid YAML'),
    ('- 1\n- 2\n', 'expected node names'),
    ('/**:\n  parameters: {}\n', 'no ros__parameters'),
])
def test_unreadable_params_files(tmp_path: Path, content: str, expected: str) -> None:
    path = tmp_path / 'bad.yaml'
    path.write_text(content)
    with pytest.raises(ConfigurationError, match=expected):
        check_command_line(['converter', '--ros-args', '--params-file', str(path)])


def test_an_empty_outputs_list_is_refused_by_every_path(tmp_path: Path) -> None:
    from rot_convert.node.params import RUNTIME_PARAMETERS
    from rot_convert.node.settings import settings_from_values
    expected = 'outputs: got []'
    for argv in (['-p', 'outputs:=[]'],
                 ['--params-file', params_file(tmp_path, {'outputs': []})]):
        with pytest.raises(ConfigurationError, match=r'one or more\)$') as info:
            check_command_line(['converter', '--ros-args', *argv])
        assert str(info.value).startswith(expected)
    with pytest.raises(ConfigurationError) as info:
        check_start_up({'outputs': []})
    assert str(info.value).startswith(expected)
    # What a parameter change is checked with (``ros2 param set``).
    values = {name: PARAMETERS[name][0] for name in RUNTIME_PARAMETERS}
    with pytest.raises(ConfigurationError) as info:
        settings_from_values(dict(values, outputs=[]))
    assert str(info.value).startswith(expected)
    assert settings_from_values(dict(values, outputs=['matrix'])).outputs == {'matrix'}
