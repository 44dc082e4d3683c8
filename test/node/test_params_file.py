"""
The shipped params files: every parameter with its default, and they apply under any name.

config/params.yaml lists every parameter of the node with its default. ``inputs`` is the
exception: its default, no names, is the single input the file configures, and the file shows
it in a comment. Every shipped file is keyed ``/**`` so that a renamed or namespaced node
(``-r __node:=imu_conv``) still reads it.
"""

from pathlib import Path
from typing import Any

import pytest
from rot_convert.node.params import PARAMETERS
from support.ros import params_file
import yaml

PARAMS_FILE = Path(__file__).resolve().parents[2] / 'config' / 'params.yaml'
SHIPPED = sorted(PARAMS_FILE.parent.glob('*.yaml'))


def test_params_file_has_every_parameter_with_its_default() -> None:
    data = yaml.safe_load(PARAMS_FILE.read_text())
    values = data['/**']['ros__parameters']
    assert set(values) == set(PARAMETERS) - {'inputs'}
    assert '# inputs: [' in PARAMS_FILE.read_text()
    for name, (default, *_) in PARAMETERS.items():
        if name == 'inputs':
            continue
        assert values[name] == default, name
        assert type(values[name]) is type(default), name


@pytest.mark.parametrize('path', SHIPPED, ids=[p.name for p in SHIPPED])
def test_shipped_files_apply_to_any_node_name(path: Path) -> None:
    text = path.read_text()
    assert list(yaml.safe_load(text)) == ['/**'], path.name
    # The file says how to key it by name instead.
    assert '`/**:` applies to any node name' in text, path.name


def test_the_multi_input_example_applies_to_a_renamed_node(ros_processes: Any) -> None:
    # The installed file, as a user passes it, with the node renamed and namespaced.
    example = params_file().parent / 'multi_input.yaml'
    node = ros_processes.start('converter', '--ros-args', '--params-file', str(example),
                               '-r', '__node:=imu_conv', '-r', '__ns:=/robot1')
    assert node.wait_for_output('DDS security', 30.0), node.output()
    log = node.output()
    for kind in ('converting imu (Imu) on /robot1/front_imu',
                 'converting odometry (Odometry) on /robot1/odom',
                 'converting pose_array (PoseArray) on /robot1/objects'):
        assert kind in log, log
    assert 'converting quaternion' not in log and 'Traceback' not in log, log
