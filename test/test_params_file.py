"""
The shipped config/params.yaml lists every parameter of the node with its default.

``inputs`` is the exception: its default, no names, is the single input the file
configures, and the file shows it in a comment.
"""

from pathlib import Path

from rot_convert.node.params import PARAMETERS
import yaml

PARAMS_FILE = Path(__file__).resolve().parents[1] / 'config' / 'params.yaml'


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
