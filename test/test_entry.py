"""The start of every installed executable: :func:`rot_convert.entry.run`, without ROS."""

from pathlib import Path
import sys
from typing import Iterator

import pytest
from rot_convert.entry import run


@pytest.fixture
def modules(tmp_path: Path) -> Iterator[Path]:
    """Put ``tmp_path`` on ``sys.path`` for modules written there; remove them after."""
    sys.path.insert(0, str(tmp_path))
    yield tmp_path
    sys.path.remove(str(tmp_path))
    for name in [n for n in sys.modules if n.startswith('entry_case_')]:
        del sys.modules[name]


@pytest.mark.parametrize('body, expected', [
    ('def main():\n    return 3\n', 3),
    ('def main():\n    return None\n', 0),
    ('raise KeyboardInterrupt\n', 130),        # Ctrl-C while the module imports
])
def test_run_returns_main_s_status_or_the_interrupted_one(
        modules: Path, body: str, expected: int, capsys: pytest.CaptureFixture) -> None:
    name = f'entry_case_{expected}'
    (modules / f'{name}.py').write_text(body)
    assert run(name, interrupted=130, message='tool: error: interrupted') == expected
    assert capsys.readouterr().err == ('tool: error: interrupted\n' if expected == 130 else '')


def test_an_interrupted_node_start_is_silent(
        modules: Path, capsys: pytest.CaptureFixture) -> None:
    (modules / 'entry_case_node.py').write_text('raise KeyboardInterrupt\n')
    assert run('entry_case_node') == 0
    assert capsys.readouterr() == ('', '')


def test_errors_of_the_module_are_not_hidden(modules: Path) -> None:
    (modules / 'entry_case_broken.py').write_text('raise ImportError("no rclpy")\n')
    with pytest.raises(ImportError, match='no rclpy'):
        run('entry_case_broken')
    (modules / 'entry_case_exit.py').write_text('import sys\ndef main():\n    sys.exit(2)\n')
    with pytest.raises(SystemExit):
        run('entry_case_exit')
