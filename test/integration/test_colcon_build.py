"""
Test that ``colcon build`` of the repository into a fresh directory works and runs.

The build uses the colcon of this Python environment (colcon-common-extensions,
colcon-ros and catkin_pkg from PyPI over the pip-installed ROS 2 Jazzy wheels). The installed
``converter`` then starts with the installed params file, and with ``demo_source`` from the
same install space it goes through gimbal lock and theta = pi.
"""

from pathlib import Path
import signal
import subprocess
import sys
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
import pytest
from support.ros import executable
from support.ros import Harness
from support.ros import params_file
from support.ros import ProcessLauncher
from support.ros import python_site_packages
from support.ros import ROOT

BUILD_TIMEOUT = 240.0


@pytest.fixture(scope='module')
def install_base(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Build the repository with colcon into a temporary directory; return its install."""
    base = tmp_path_factory.mktemp('colcon')
    colcon = Path(sys.executable).parent / 'colcon'
    cmd = [str(colcon), '--log-base', str(base / 'log'), 'build', '--base-paths', str(ROOT),
           '--build-base', str(base / 'build'), '--install-base', str(base / 'install'),
           '--event-handlers', 'console_cohesion-', 'console_direct-']
    result = subprocess.run(cmd, cwd=base, stdin=subprocess.DEVNULL, capture_output=True,
                            text=True, timeout=BUILD_TIMEOUT)
    assert result.returncode == 0, result.stdout + result.stderr
    assert 'Summary: 1 package finished' in result.stdout, result.stdout
    return base / 'install'


def test_install_layout(install_base: Path) -> None:
    for name in ('converter', 'demo_source', 'monitor', 'rot-convert'):
        assert executable(name, install_base).is_file(), name
    assert params_file(install_base).is_file()
    share = install_base / 'rot_convert' / 'share'
    assert (share / 'ament_index' / 'resource_index' / 'packages' / 'rot_convert').is_file()
    assert (share / 'rot_convert' / 'package.xml').is_file()
    package = python_site_packages(install_base) / 'rot_convert'
    for module in ('node/converter.py', 'node/messages.py', 'node/diagnostics.py',
                   'core/convert.py', 'cli/bag/command.py', 'demo/run.py'):
        assert (package / module).is_file(), module


def test_installed_converter_and_demo_source(install_base: Path, ros_domain: int,
                                             tmp_path: Path, ros_context: Any,
                                             ros_executor: Any) -> None:
    launcher = ProcessLauncher(ros_domain, tmp_path, install_base)
    try:
        converter = launcher.start(
            'converter', '--ros-args', '--params-file', str(params_file(install_base)))
        source = launcher.start('demo_source', '--ros-args', '-p', 'rate:=50.0',
                                '-p', 'cycle_period:=2.0')
        harness = Harness(ros_executor, ros_context, timeout=20.0)
        euler = harness.collect(Vector3Stamped, '/rot_convert/euler')
        singularity = harness.collect(DiagnosticArray, '/rot_convert/singularity')

        def seen(text: str) -> bool:
            return any(text in s.message for a in singularity for s in a.status)

        assert harness.spin_until(lambda: seen('gimbal lock of xyz') and seen('near angle pi')), (
            converter.output() + source.output())
        assert len(euler) > 10
        assert all(s.level == DiagnosticStatus.WARN for a in singularity for s in a.status)
        for process in (source, converter):
            process.send_signal(signal.SIGINT)
            assert process.wait(2.0) == 0, process.output()
    finally:
        assert launcher.cleanup() == []
