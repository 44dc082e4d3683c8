"""Run the ROS linters with the settings ament_flake8 and ament_pep257 apply."""

from pathlib import Path

from ament_flake8.main import main_with_errors as flake8_main
from ament_pep257.main import main as pep257_main
import pytest

ROOT = Path(__file__).resolve().parents[1]
PATHS = [str(ROOT / name) for name in ('rot_convert', 'test', 'bench', 'setup.py')
         if (ROOT / name).exists()]


@pytest.mark.linter
def test_flake8() -> None:
    rc, errors = flake8_main(argv=PATHS)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)


@pytest.mark.linter
def test_pep257() -> None:
    rc = pep257_main(argv=PATHS)
    assert rc == 0, 'Found code style errors / warnings'
