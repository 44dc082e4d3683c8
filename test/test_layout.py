"""
Hold the test tree to the package: every module of ``rot_convert/`` has a test file of its own.

A module ``rot_convert/<room>/<name>.py`` is tested in ``test/<room>/test_<name>.py``, or in
the file that :data:`TESTED_IN` names for it: the file of the room's command
(``test_cli.py``, ``test_bag.py``, ``test_monitor.py``), of the backend held to the scalar
path (``test_batch.py``) or of the codec (``test_cdr.py``). A new module without either
fails here, so the tree keeps mirroring the package.
"""

from pathlib import Path
from typing import List

import pytest
from support.ros import ROOT

PACKAGE = ROOT / 'rot_convert'

#: Modules whose tests are in a file named for their room or command, not for the module.
TESTED_IN = {
    '__main__.py': 'test/cli/test_cli.py',
    'cdr/inputs.py': 'test/cdr/test_cdr.py',
    'cdr/read.py': 'test/cdr/test_cdr.py',
    'cdr/whole.py': 'test/cdr/test_cdr_whole.py',
    'cli/bag/command.py': 'test/cli/test_bag.py',
    'cli/bag/options.py': 'test/cli/test_cli_options.py',
    'cli/bag/plot.py': 'test/cli/test_bag_plot.py',
    'cli/bag/sinks.py': 'test/cli/test_bag.py',
    'cli/bag/topics.py': 'test/cli/test_bag.py',
    'cli/bag/writer.py': 'test/cli/test_bag.py',
    'cli/command.py': 'test/cli/test_cli.py',
    'cli/conversion.py': 'test/cli/test_cli.py',
    'cli/display.py': 'test/cli/test_cli.py',
    'cli/options.py': 'test/cli/test_cli_options.py',
    'cli/stdin.py': 'test/cli/test_cli_stream.py',
    'cli/uncertainty.py': 'test/cli/test_cli_uncertainty.py',
    'core/batch/axis_angle.py': 'test/core/test_batch.py',
    'core/batch/convert.py': 'test/core/test_batch.py',
    'core/batch/euler.py': 'test/core/test_batch.py',
    'core/batch/euler_uncertainty.py': 'test/core/test_euler_uncertainty.py',
    'core/batch/frames.py': 'test/core/test_frames.py',
    'core/batch/matrix.py': 'test/core/test_batch.py',
    'core/batch/quaternion.py': 'test/core/test_batch.py',
    'core/batch/shared.py': 'test/core/test_input_parity.py',
    'core/convert.py': 'test/core/test_batch.py',
    'core/errors.py': 'test/core/test_fuzz_core.py',
    'core/euler_sequence.py': 'test/core/test_euler.py',
    'core/report.py': 'test/core/test_batch.py',
    'core/stream.py': 'test/core/test_batch.py',
    'core/validation.py': 'test/core/test_zero_d.py',
    'demo/monitor_format.py': 'test/demo/test_monitor.py',
    'demo/run.py': 'test/demo/test_monitor.py',
    'demo/source.py': 'test/node/test_tool_params.py',
    'node/command_line.py': 'test/node/test_params_file.py',
    'node/converter.py': 'test/node/test_node_inprocess.py',
    'node/diagnostics.py': 'test/node/test_raw_path.py',
    'node/parameters.py': 'test/node/test_tool_params.py',
    'node/qos_events.py': 'test/node/test_node_inprocess.py',
    'node/reencode.py': 'test/cdr/test_cdr.py',
    'node/runtime.py': 'test/integration/test_first_contact.py',
    'node/security.py': 'test/integration/test_first_contact.py',
    'node/settings.py': 'test/node/test_params.py',
    'node/usage.py': 'test/integration/test_first_contact.py',
    'pipeline/pose_array.py': 'test/node/test_pose_array.py',
    'pipeline/single.py': 'test/pipeline/test_pipeline.py',
    'pipeline/whole.py': 'test/pipeline/test_pipeline_whole.py',
}


def modules() -> List[str]:
    """Return every module of the package (not the ``__init__`` files), relative to it."""
    return sorted(str(p.relative_to(PACKAGE)) for p in PACKAGE.rglob('*.py')
                  if p.name != '__init__.py')


def own_test_file(module: str) -> str:
    """Return the test file named for ``module``: ``test/<room>/test_<name>.py``."""
    path = Path(module)
    return str(Path('test') / path.parent / f'test_{path.name}')


@pytest.mark.parametrize('module', modules())
def test_every_module_has_a_test_file(module: str) -> None:
    tested_in = TESTED_IN.get(module, own_test_file(module))
    assert (ROOT / tested_in).is_file(), f'rot_convert/{module}: no {tested_in}'


def test_the_table_names_only_modules_without_a_file_of_their_own() -> None:
    stale = [m for m in TESTED_IN if m not in modules()]
    doubled = [m for m in TESTED_IN if (ROOT / own_test_file(m)).is_file()]
    assert not stale, f'TESTED_IN names modules that do not exist: {stale}'
    assert not doubled, f'these have a test file of their own; drop them from TESTED_IN: {doubled}'
