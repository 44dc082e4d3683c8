"""The shipped config/params.yaml lists every parameter of the node with its default."""

from pathlib import Path

from rot_convert.node.params import PARAMETERS
import yaml

PARAMS_FILE = Path(__file__).resolve().parents[1] / 'config' / 'params.yaml'


def test_params_file_has_every_parameter_with_its_default() -> None:
    data = yaml.safe_load(PARAMS_FILE.read_text())
    values = data['/**']['ros__parameters']
    assert set(values) == set(PARAMETERS)
    for name, (default, _) in PARAMETERS.items():
        assert values[name] == default, name
        assert type(values[name]) is type(default), name
