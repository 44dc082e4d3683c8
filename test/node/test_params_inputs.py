"""
The parameters of several inputs in one node, without a node.

``inputs`` names the inputs; each needs ``N.input_type`` and may override every conversion
parameter as ``N.<parameter>``, from ``-p`` or a params file written with nested mappings
(as robot_localization users write theirs). A bad entry is one line naming it.
"""

from pathlib import Path

import pytest
from rot_convert.node.params import ConfigurationError
from rot_convert.node.params import input_values
from rot_convert.node.params import per_input_descriptor
from rot_convert.node.params import PER_INPUT_PARAMETERS
from rot_convert.node.settings import check_command_line
from rot_convert.node.settings import check_start_up
from rot_convert.node.settings import settings_from_values
from support.params_cases import BAD_VALUES
import yaml

EXAMPLE = Path(__file__).resolve().parents[2] / 'config' / 'multi_input.yaml'


def argv(*params: str) -> list:
    out = ['converter', '--ros-args']
    for param in params:
        out += ['-p', param]
    return out


def test_the_shipped_example_is_accepted_and_overrides_per_input() -> None:
    assert check_command_line(['converter', '--ros-args', '--params-file', str(EXAMPLE)]) == []
    values = {}
    for name, value in yaml.safe_load(EXAMPLE.read_text())['/**'][
            'ros__parameters'].items():
        if isinstance(value, dict):
            values.update({f'{name}.{k}': v for k, v in value.items()})
        else:
            values[name] = value
    checked = check_start_up(values)
    imu = settings_from_values(input_values(checked, 'front_imu'))
    odom = settings_from_values(input_values(checked, 'odom'))
    objects = settings_from_values(input_values(checked, 'objects'))
    assert not imu.correction.is_identity and imu.output_frame_id == 'base_link'
    assert 'imu' in imu.outputs and 'imu' not in odom.outputs
    assert odom.correction.is_identity and odom.stream.unwrap and not imu.stream.unwrap
    assert objects.stream.sequence == 'ZYX' and odom.stream.sequence == 'xyz'
    assert imu.stream.angle_unit == odom.stream.angle_unit == 'deg'


def test_params_file_plus_inputs_on_the_command_line() -> None:
    extra = ['-p', 'inputs:=[front_imu, odom]']
    warnings = check_command_line(
        ['converter', '--ros-args', '--params-file', str(EXAMPLE)] + extra)
    assert warnings and all(w.startswith('objects.') for w in warnings)


def test_an_input_without_its_type_fails_in_one_line() -> None:
    with pytest.raises(ConfigurationError) as info:
        check_command_line(argv('inputs:=[a, b]', 'a.input_type:=imu'))
    message = str(info.value)
    assert message.startswith('b.input_type: missing') and '\n' not in message


@pytest.mark.parametrize('entry', ['[a, a]', '[front/imu]', '[1st]', '[""]', 'a'])
def test_a_bad_entry_in_inputs_fails_in_one_line(entry: str) -> None:
    with pytest.raises(ConfigurationError) as info:
        check_command_line(argv(f'inputs:={entry}', 'a.input_type:=imu'))
    assert str(info.value).startswith('inputs: got ') and '\n' not in str(info.value)


@pytest.mark.parametrize('name,text,expected',
                         [case for case in BAD_VALUES if case[0] in PER_INPUT_PARAMETERS])
def test_every_bad_value_of_an_override_names_the_input(name: str, text: str,
                                                        expected: str) -> None:
    params = ['inputs:=[front]', f'front.{name}:={text}']
    if name != 'input_type':
        params.append('front.input_type:=quaternion')
    with pytest.raises(ConfigurationError, match=expected) as info:
        check_command_line(argv(*params))
    assert str(info.value).startswith(f'front.{name}: got ')


def test_a_combination_is_checked_per_input() -> None:
    with pytest.raises(ConfigurationError, match='input b: outputs: imu') as info:
        check_command_line(argv('inputs:=[a, b]', 'a.input_type:=imu', 'b.input_type:=pose',
                                'outputs:=[quaternion, imu]', 'a.outputs:=[imu]'))
    assert '\n' not in str(info.value)


def test_an_override_of_an_input_not_listed_is_warned() -> None:
    warnings = check_command_line(argv('inputs:=[a]', 'a.input_type:=imu',
                                       'c.euler_sequence:=ZYX', 'a.output_qos:=reliable'))
    assert any(w.startswith('c.euler_sequence') for w in warnings)
    assert any(w.startswith('a.output_qos') for w in warnings)


def test_without_inputs_an_override_is_no_parameter() -> None:
    warnings = check_command_line(argv('a.euler_sequence:=ZYX'))
    assert warnings and warnings[0].startswith('a.euler_sequence')


def test_each_override_says_what_it_overrides() -> None:
    for name in PER_INPUT_PARAMETERS:
        text = per_input_descriptor('front', name).description
        assert 'front' in text, name
        if name != 'input_type':
            assert f'defaults to the node-wide {name}' in text
