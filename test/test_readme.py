"""
Run every command line of the README's ``bash`` blocks as written, or check it if it can't run.

* ``make run``: run for a few seconds, then Ctrl-C; it must show conversions and end with 0.
* ``make test`` and the other long ``make`` targets named in the README: ``make -n`` must
  accept them (running ``make test`` inside the tests would recurse).
* The colcon workspace block: ``colcon build`` in a fresh workspace holding this repository,
  ``source install/setup.bash``, and the ``ros2 run`` line, which runs the installed file
  with the same arguments (the ``ros2`` command is not on PyPI; ``ros2 run`` executes that
  file). The node must convert the input type the line asks for, on the topic it remaps.
* Every other ``ros2 run`` line runs the installed file with the same arguments for a few
  seconds: the node must start converting and end cleanly on Ctrl-C.
* Every other line runs as written from the repository root with a bounded time.

The command lines of the pages in ``docs/`` are held the same way: a ``make`` target must
exist (``make -n``), a pytest line must select tests (the same line with ``--collect-only``),
and any other line runs as written.
"""

import os
from pathlib import Path
import re
import shlex
import signal
import subprocess
import time
from typing import List

import pytest
from support.ros import ROOT
from support.ros import ros_env
from support.ros import wait_for

README = ROOT / 'README.md'

#: Make targets too long to run inside the tests; ``make -n`` checks that they exist.
DRY_RUN_TARGETS = ('test', 'test-long', 'bench', 'bench-node', 'bench-bag')


def bash_lines(text: str) -> List[str]:
    """Return the command lines of the ``bash`` blocks: continuations joined, no comments."""
    lines: List[str] = []
    for block in re.findall(r'```bash\n(.*?)```', text, flags=re.S):
        block = block.replace('\\\n', ' ')
        for line in block.splitlines():
            line = re.sub(r'\s+#.*$', '', line).strip()
            if line and not line.startswith('#'):
                lines.append(' '.join(line.split()))
    return lines


def inline_make_targets(text: str) -> List[str]:
    """Return every target of a ``make X`` written in backticks in the README."""
    return sorted(set(re.findall(r'`(?:[A-Z_]+=\S+ )?make ([a-z-]+)`', text)))


LINES = bash_lines(README.read_text())
#: (page, line) for every command line of the pages in docs/.
DOC_LINES = [(page.name, line) for page in sorted((ROOT / 'docs').glob('*.md'))
             for line in bash_lines(page.read_text())]
#: The Security section's lines: sros2 (not on PyPI) makes the keystore; the node under it.
SECURITY = [line for line in LINES if 'ROS_SECURITY' in line or 'security' in line.split()[:2]
            or '--enclave' in line]
ROS2_RUN = [line for line in LINES if line.startswith('ros2 run ') and line not in SECURITY]
OTHER = [line for line in LINES if line not in SECURITY
         and not line.startswith(('make ', 'colcon ', 'source ', 'ros2 '))]


def test_the_readme_has_the_lines_this_test_knows() -> None:
    assert LINES[:2] == ['make run', 'make test']
    assert ROS2_RUN, 'the README has no ros2 run line'
    assert all(line.startswith(('make ', 'colcon ', 'source ', 'ros2 run ', '.venv/bin/'))
               for line in LINES if line not in SECURITY), LINES
    assert [line.split()[:2] for line in SECURITY[:2]] == [['ros2', 'security']] * 2
    assert SECURITY[2].startswith('export ') and SECURITY[3].startswith('ros2 run ')


@pytest.mark.parametrize('target', sorted(set(
    DRY_RUN_TARGETS + tuple(inline_make_targets(README.read_text())))))
def test_make_targets_exist(target: str) -> None:
    result = subprocess.run(['make', '-n', target], cwd=ROOT, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr


def test_make_run_shows_conversions_and_stops_on_ctrl_c(ros_domain: int, tmp_path: Path
                                                        ) -> None:
    log = tmp_path / 'make-run.txt'
    env = ros_env(ros_domain, extra={'RUN_DOMAIN': str(ros_domain)})
    with open(log, 'wb') as out:
        process = subprocess.Popen(['make', 'run'], cwd=ROOT, env=env, stdout=out,
                                   stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)
        try:
            # A conversion line of monitor: the source publishes and every process is up.
            assert wait_for(lambda: re.search(r'^t=\S+ s  euler xyz .* angle ', log.read_text(
                errors='replace'), flags=re.M) is not None, 90.0), log.read_text(errors='replace')
            os.killpg(process.pid, signal.SIGINT)      # Ctrl-C reaches make and the demo
            # make itself ends by the signal, as it does for any target on Ctrl-C; the demo
            # must have stopped its processes cleanly.
            assert process.wait(timeout=20) in (0, -signal.SIGINT), log.read_text(
                errors='replace')
        finally:
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait(timeout=10)
    text = log.read_text(errors='replace')
    assert 'Traceback' not in text and 'run_demo: stopped' in text, text
    assert max(len(line) for line in text.splitlines() if line.startswith('t=')) <= 100


@pytest.mark.parametrize('after', ['run_demo: t = ', 'converting', 'monitor: '])
def test_make_run_stopped_while_it_starts_is_quiet(ros_domain: int, after: str) -> None:
    # Ctrl-C as soon as the demo printed `after`: while the converter, monitor or source is
    # still starting. Each child must end without a traceback and the demo with 0.
    env = ros_env(ros_domain)
    process = subprocess.Popen(
        [str(ROOT / '.venv' / 'bin' / 'python'), '-m', 'rot_convert.demo.run'], cwd=ROOT,
        env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
        text=True, start_new_session=True)
    lines: List[str] = []
    try:
        for line in process.stdout:
            lines.append(line)
            if after in line:
                os.killpg(process.pid, signal.SIGINT)
                break
        lines.extend(process.stdout)
        assert process.wait(timeout=30) == 0, ''.join(lines)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=10)
    text = ''.join(lines)
    assert after in text and 'Traceback' not in text, text
    assert text.rstrip().endswith('run_demo: stopped'), text


def test_the_colcon_workspace_lines(ros_domain: int, tmp_path: Path) -> None:
    workspace = tmp_path / 'ws'
    (workspace / 'src').mkdir(parents=True)
    (workspace / 'src' / 'rot_convert').symlink_to(ROOT)
    block = [line for line in LINES if line.startswith(('colcon ', 'source '))]
    run_line = ROS2_RUN[0]
    words = shlex.split(run_line)
    assert words[:4] == ['ros2', 'run', 'rot_convert', 'converter']
    installed = 'install/rot_convert/lib/rot_convert/converter ' + shlex.join(words[4:])
    # The README's lines, in order, with `ros2 run` replaced by the file it runs.
    script = '\n'.join([f'source {ROOT / ".venv/bin/activate"}', 'set -e'] + block + [
        f'exec timeout --preserve-status -s INT 8 {installed}'])
    env = ros_env(ros_domain)
    env.pop('PYTHONPATH', None)     # the workspace's setup.bash must provide it
    started = time.monotonic()
    result = subprocess.run(['bash', '-c', script], cwd=workspace, env=env,
                            capture_output=True, text=True, timeout=300)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-3000:]
    assert 'converting imu (Imu) on /imu/data' in output, output[-3000:]
    assert 'Traceback' not in output and '[WARN]' not in output, output[-3000:]
    assert time.monotonic() - started < 300


@pytest.mark.parametrize('line', OTHER)
def test_other_lines_run_as_written(line: str) -> None:
    result = subprocess.run(['bash', '-c', line], cwd=ROOT, capture_output=True, text=True,
                            timeout=300)
    # rot-convert bag exits 1 when the bag had rejected messages (the example's has).
    assert result.returncode in (0, 1), result.stderr[-2000:]
    assert 'Traceback' not in result.stderr, result.stderr[-2000:]
    if ' bag ' in line:
        assert result.returncode == 1 and 'rejected' in result.stdout


def test_the_security_lines_end_in_one_line_without_security(ros_domain: int,
                                                             tmp_path: Path) -> None:
    # The keystore comes from sros2, which a ROS 2 installation with security has and the
    # PyPI wheels do not; what the README's node line does here is what its Security section
    # says: one line on stderr and exit status 2, since this middleware has no DDS security.
    keystore = tmp_path / 'keystore'
    (keystore / 'enclaves' / 'rot_convert').mkdir(parents=True)
    exports = dict(word.split('=', 1) for word in shlex.split(SECURITY[2])[1:])
    exports['ROS_SECURITY_KEYSTORE'] = str(keystore)
    words = shlex.split(SECURITY[3])
    assert words[:4] == ['ros2', 'run', 'rot_convert', 'converter']
    result = subprocess.run(
        ['install/rot_convert/lib/rot_convert/converter', *words[4:]], cwd=ROOT,
        env=ros_env(ros_domain, extra=exports), capture_output=True, text=True, timeout=60)
    errors = [line for line in result.stderr.splitlines() if 'error' in line]
    assert result.returncode == 2, result.stderr
    assert len(errors) == 1 and 'security' in errors[0], result.stderr
    assert 'Traceback' not in result.stderr


@pytest.mark.parametrize('page,line', DOC_LINES)
def test_docs_command_lines_work(page: str, line: str) -> None:
    if line.startswith('make '):
        command = ['make', '-n', *shlex.split(line)[1:]]
        result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=60)
        assert result.returncode == 0, (page, result.stderr)
        return
    if ' -m pytest ' in f' {line} ':
        # Running the test suite from inside it would recurse: the line must select tests.
        result = subprocess.run(['bash', '-c', line + ' --collect-only -q'], cwd=ROOT,
                                capture_output=True, text=True, timeout=300)
        collected = re.search(r'^(\d+)(?:/\d+)? tests? (?:collected|selected)', result.stdout,
                              re.MULTILINE)
        assert result.returncode == 0 and collected and int(collected.group(1)) > 0, (
            page, line, result.stdout[-2000:], result.stderr[-2000:])
        return
    result = subprocess.run(['bash', '-c', line], cwd=ROOT, capture_output=True, text=True,
                            timeout=300)
    assert result.returncode == 0, (page, line, result.stderr[-2000:])
    assert 'Traceback' not in result.stderr, result.stderr[-2000:]


@pytest.mark.parametrize('line', ROS2_RUN[1:])
def test_other_ros2_run_lines(line: str, ros_domain: int) -> None:
    words = shlex.split(line)
    assert words[:3] == ['ros2', 'run', 'rot_convert']
    command = ['timeout', '--preserve-status', '-s', 'INT', '8',
               str(ROOT / 'install/rot_convert/lib/rot_convert' / words[3]), *words[4:]]
    result = subprocess.run(command, cwd=ROOT, env=ros_env(ros_domain), capture_output=True,
                            text=True, timeout=60)
    output = result.stdout + result.stderr
    assert result.returncode == 0, output[-3000:]
    assert 'converting' in output, output[-3000:]
    assert 'Traceback' not in output and '[WARN]' not in output, output[-3000:]
