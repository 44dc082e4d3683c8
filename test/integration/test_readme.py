"""
Run every command line of the README and of docs/*.md through bash, exactly as written.

Each ``bash`` block's lines are given to ``bash -c`` as they are written (a line continued
with a backslash stays one line, its quotes and trailing comments untouched), after the set-up
the README gives (``source .venv/bin/activate && source install/setup.bash``), in a shell
without the venv on ``PATH`` and without ``PYTHONPATH``: what a user pastes into a fresh
terminal. So a quoting mistake or a command that the set-up does not put on ``PATH`` fails
here as it fails for the user.

The ``ros2`` command is not on PyPI. The shell gets a ``ros2`` function that does what
``ros2 run PACKAGE EXECUTABLE ARGS...`` does: it finds the package's prefix in
``AMENT_PREFIX_PATH`` (the ament index) and runs ``<prefix>/lib/PACKAGE/EXECUTABLE`` with the
arguments as bash parsed them. ``ros2 lifecycle VERB ARGS...`` runs the package's own
``lifecycle`` command, which takes the same verbs and prints the same words (it calls the
same lifecycle services); any other ``ros2`` verb fails.

* ``make run``: run for a while, then Ctrl-C; it must show conversions and end cleanly.
  Other ``make`` targets: ``make -n`` must accept them (``make test`` inside the tests would
  recurse).
* A line that starts a node (``converter``, ``demo_source``, ``monitor``, by ``ros2 run`` or
  by its installed file): the node lines of one block are started together, as a user
  starts each in a terminal of its own, on one ROS domain; once each is up, Ctrl-C. Each must
  end with status 0 and no traceback; a converter must have started converting.
* A block that drives a managed converter (``lifecycle set`` lines): its converter lines are
  started as above and come up unconfigured; then its other lines run in order, each to
  status 0 with ``Transitioning successful``; the converter must then convert, and end on
  Ctrl-C with status 0.
* The colcon block (``colcon build`` in a fresh workspace holding this repository, then its
  ``source`` and ``ros2 run`` lines) runs as one script; the converter must convert the input
  type the line asks for on the topic it remaps.
* The Security block needs sros2 and a middleware with DDS security: the test makes the
  keystore's directories as sros2 would, then runs the block's other lines as written; the
  node must end as the docs say, in one line and exit status 2.
* A pytest line must select tests (the same line with ``--collect-only``).
* Every other line runs to its end with a bounded time: status 0, or 1 for ``rot-convert
  bag`` on the example bag, whose rejected messages make it 1.
"""

import os
from pathlib import Path
import re
import signal
import subprocess
from typing import Dict, List, Tuple

import pytest
from support.ros import ROOT
from support.ros import ros_env
from support.ros import RosProcess
from support.ros import wait_for

README = ROOT / 'README.md'
#: The pages whose command lines are held: the README first, then docs/.
PAGES = [README] + sorted((ROOT / 'docs').glob('*.md'))

#: Make targets too long to run inside the tests; ``make -n`` checks that they exist.
DRY_RUN_TARGETS = ('test', 'test-long', 'bench', 'bench-node', 'bench-bag')

#: What ``ros2 run`` does, as a shell function: find the package in the ament index, run
#: ``lib/<package>/<executable>`` of its prefix with the arguments.
ROS2_RUN = r"""
ros2() {
  if [ "$1" = lifecycle ]; then
    shift; ros2 run rot_convert lifecycle "$@"; return
  fi
  if [ "$1" != run ] || [ $# -lt 3 ]; then
    echo "ros2 $1: only 'ros2 run' and 'ros2 lifecycle' are known to this test" >&2
    return 127
  fi
  local package=$2 name=$3 prefix
  shift 3
  local IFS=:
  for prefix in $AMENT_PREFIX_PATH; do
    if [ -e "$prefix/share/ament_index/resource_index/packages/$package" ]; then
      "$prefix/lib/$package/$name" "$@"
      return
    fi
  done
  echo "Package '$package' not found" >&2; return 1
}
"""

#: The executables that run until Ctrl-C, and what each prints once it is up.
NODES = {'converter': 'converting', 'demo_source': 'publishing', 'monitor': 'monitor: '}
NODE_LINE = re.compile(r'^(?:ros2 run rot_convert |install/rot_convert/lib/rot_convert/)'
                       r'(converter|demo_source|monitor)\b')


def blocks(text: str) -> List[List[str]]:
    """Return each ``bash`` block's command lines as written; continued lines stay one."""
    result: List[List[str]] = []
    for block in re.findall(r'```bash\n(.*?)```', text, flags=re.S):
        lines: List[str] = []
        pending = ''
        for raw in block.splitlines():
            pending += raw
            if raw.endswith('\\'):
                pending += '\n'
                continue
            if pending.strip() and not pending.lstrip().startswith('#'):
                lines.append(pending)
            pending = ''
        result.append(lines)
    return result


def words(line: str) -> str:
    """Return ``line`` without continuations and comments, spaces collapsed (for matching)."""
    return ' '.join(re.sub(r'\s+#.*$', '', line.replace('\\\n', ' ')).split())


BLOCKS: List[Tuple[str, List[str]]] = [
    (page.relative_to(ROOT).as_posix(), lines) for page in PAGES
    for lines in blocks(page.read_text()) if lines]
README_LINES = [line for page, lines in BLOCKS if page == 'README.md' for line in lines]
#: The README's set-up: the line that activates the venv and sources the workspace.
SETUP = next((words(line) for line in README_LINES
              if words(line).startswith('source .venv/bin/activate')), '')


def kind(block: List[str]) -> str:
    """Tell how a block is run: colcon, security, lifecycle, nodes or lines (make lines too)."""
    text = ' '.join(words(line) for line in block)
    if 'colcon build' in text:
        return 'colcon'
    if 'ros2 security' in text or 'ROS_SECURITY' in text:
        return 'security'
    if 'lifecycle set ' in text:
        return 'lifecycle'
    if any(NODE_LINE.match(words(line)) and ' --help' not in words(line) for line in block):
        return 'nodes'
    return 'lines'


def of_kind(name: str) -> List[Tuple[str, List[str]]]:
    """Return the (page, block) pairs of one kind, for parametrize."""
    return [(page, block) for page, block in BLOCKS if kind(block) == name]


def block_ids(items: List[Tuple[str, List[str]]]) -> List[str]:
    """Return short test ids: the page and the start of each block's first line."""
    return [f'{page}:{words(block[0])[:60]}' for page, block in items]


def user_env(domain: int, home: Path, extra: Dict[str, str] = None) -> Dict[str, str]:
    """
    Return a fresh terminal's environment on ``domain``: nothing of the venv or workspace.

    ``PATH`` loses the venv's and every install space's ``bin``; ``PYTHONPATH`` and
    ``AMENT_PREFIX_PATH`` are unset, so the README's set-up must provide them.
    """
    env = {k: v for k, v in os.environ.items()
           if k not in ('PYTHONPATH', 'AMENT_PREFIX_PATH', 'COLCON_PREFIX_PATH', 'VIRTUAL_ENV',
                        'ROS_STATIC_PEERS', 'PYTHONHOME')}
    env['PATH'] = os.pathsep.join(
        p for p in os.environ.get('PATH', '').split(os.pathsep)
        if p and not p.endswith(('/.venv/bin', '/install/rot_convert/bin'))
        and not Path(p, 'activate').exists())
    env.update({'ROS_DOMAIN_ID': str(domain), 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                'PYTHONUNBUFFERED': '1', 'RCUTILS_LOGGING_BUFFERED_STREAM': '0',
                'HOME': str(home)})
    env.update(extra or {})
    return env


def script(line: str, cwd: Path = ROOT) -> str:
    """Return the bash script of one line: the README's set-up, ``ros2 run``, the line."""
    return f'cd {cwd}\n{SETUP}\n{ROS2_RUN}\n{line}\n'


def run_line(line: str, env: Dict[str, str], timeout: float = 300.0
             ) -> subprocess.CompletedProcess:
    """Run one line to its end through ``bash -c``."""
    return subprocess.run(['bash', '-c', script(line)], cwd=ROOT, env=env,
                          stdin=subprocess.DEVNULL, capture_output=True, text=True,
                          timeout=timeout)


# --- what the pages hold ---------------------------------------------------------------------

def test_the_readme_has_the_lines_this_test_knows() -> None:
    assert README_LINES[:2] == ['make run     # converter + demo_source + monitor as separate '
                                'processes over DDS; Ctrl-C ends it',
                                'make test    # the same set-up, then every test and the ROS '
                                'linters']
    assert SETUP == 'source .venv/bin/activate && source install/setup.bash', SETUP
    assert any(words(line).startswith('ros2 run rot_convert converter ')
               for line in README_LINES)
    assert any(words(line).startswith('rot-convert ') for line in README_LINES)
    kinds = {kind(block) for _, block in BLOCKS}
    assert {'colcon', 'security', 'lifecycle', 'nodes', 'lines'} <= kinds, kinds


def test_the_helper_runs_ros2_run_and_nothing_else(tmp_path: Path) -> None:
    # The ros2 function must find the installed file as ros2 run does, and refuse the rest.
    env = user_env(0, tmp_path)
    result = run_line('ros2 run rot_convert rot-convert --json quaternion 0 0 0 1', env, 60)
    assert result.returncode == 0 and '"quaternion": [0.0, 0.0, 0.0, 1.0]' in result.stdout, (
        result.stdout, result.stderr)
    result = run_line('ros2 lifecycle --help', env, 60)
    assert result.returncode == 0 and result.stdout.startswith('usage: lifecycle '), (
        result.stdout, result.stderr)
    result = run_line('ros2 topic list', env, 60)
    assert result.returncode == 127 and 'only' in result.stderr
    # Without the set-up nothing of the package is found.
    bare = subprocess.run(['bash', '-c', 'rot-convert --help'], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=60)
    assert bare.returncode == 127 and 'command not found' in bare.stderr


# --- make ------------------------------------------------------------------------------------

def inline_make_targets(text: str) -> List[str]:
    """Return every target of a ``make X`` written in backticks."""
    return sorted(set(re.findall(r'`(?:[A-Z_]+=\S+ )?make ([a-z-]+)`', text)))


MAKE_LINES = [words(line) for _, block in of_kind('lines') for line in block
              if words(line).startswith('make ')]


@pytest.mark.parametrize('target', sorted(set(
    DRY_RUN_TARGETS + tuple(inline_make_targets(README.read_text()))
    + tuple(line.split()[1] for line in MAKE_LINES if line != 'make run'))))
def test_make_targets_exist(target: str) -> None:
    result = subprocess.run(['make', '-n', target], cwd=ROOT, capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 0, result.stderr


def test_make_run_shows_conversions_and_stops_on_ctrl_c(ros_domain: int, tmp_path: Path
                                                        ) -> None:
    assert 'make run' in MAKE_LINES
    log = tmp_path / 'make-run.txt'
    env = user_env(ros_domain, tmp_path, {'RUN_DOMAIN': str(ros_domain)})
    with open(log, 'wb') as out:
        process = subprocess.Popen(['bash', '-c', 'make run'], cwd=ROOT, env=env, stdout=out,
                                   stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                   start_new_session=True)
        try:
            # A conversion line of monitor: the source publishes and every process is up.
            assert wait_for(lambda: process.poll() is not None or re.search(
                r'^t=\S+ s  euler xyz .* angle ', log.read_text(errors='replace'),
                flags=re.M) is not None, 90.0) and process.poll() is None, log.read_text(
                    errors='replace')
            os.killpg(process.pid, signal.SIGINT)      # Ctrl-C reaches make and the demo
            # make itself ends by the signal, as it does for any target on Ctrl-C; the demo
            # must have stopped its processes cleanly.
            assert process.wait(timeout=20) in (0, 130, -signal.SIGINT), log.read_text(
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


# --- nodes -----------------------------------------------------------------------------------

def stop_all(processes: List[RosProcess]) -> List[Tuple[int, str]]:
    """Ctrl-C every process group, as a terminal does; return each status and output."""
    for process in processes:
        process.send_signal(signal.SIGINT)
    ended = []
    for process in processes:
        status = process.wait(20.0)
        hung = '' if status is not None else f'\nstill running; stacks:\n{process.stacks()}'
        ended.append((status, process.output() + hung))
    for process in processes:
        process.kill()
    return ended


@pytest.mark.parametrize('page,block', of_kind('nodes'), ids=block_ids(of_kind('nodes')))
def test_node_lines_start_and_stop_on_ctrl_c(page: str, block: List[str], ros_domain: int,
                                             tmp_path: Path) -> None:
    env = user_env(ros_domain, tmp_path)
    before = [line for line in block if not NODE_LINE.match(words(line))]
    for line in before:
        result = run_line(line, env, 60)
        assert result.returncode == 0, (page, line, result.stderr[-2000:])
    lines = [line for line in block if NODE_LINE.match(words(line))]
    processes = [RosProcess(['bash', '-c', script(line)], env, tmp_path / f'line{k}.log')
                 for k, line in enumerate(lines)]
    try:
        for line, process in zip(lines, processes):
            ready = NODES[NODE_LINE.match(words(line)).group(1)]
            assert process.wait_for_output(ready, 40.0), (page, line, process.output())
        wait_for(lambda: False, 2.0)        # a moment of running together
        ended = stop_all(processes)
    finally:
        for process in processes:
            process.kill()
    for line, (status, output) in zip(lines, ended):
        assert status == 0, (page, line, status, output[-3000:])
        assert 'Traceback' not in output and 'error:' not in output, (page, line, output[-3000:])
        if NODE_LINE.match(words(line)).group(1) == 'converter':
            assert '[WARN]' not in output and '[ERROR]' not in output, (page, line, output)


@pytest.mark.parametrize('page,block', of_kind('lifecycle'),
                         ids=block_ids(of_kind('lifecycle')))
def test_lifecycle_lines_drive_the_converter(page: str, block: List[str], ros_domain: int,
                                             tmp_path: Path) -> None:
    env = user_env(ros_domain, tmp_path)
    nodes = [line for line in block if NODE_LINE.match(words(line))]
    assert nodes and all(' autostart:=false' in words(line) for line in nodes), block
    processes = [RosProcess(['bash', '-c', script(line)], env, tmp_path / f'line{k}.log')
                 for k, line in enumerate(nodes)]
    try:
        for line, process in zip(nodes, processes):
            assert process.wait_for_output('lifecycle state unconfigured', 40.0), (
                page, line, process.output())
        for line in block:
            if line in nodes:
                continue
            result = run_line(line, env, 60)
            assert result.returncode == 0, (page, line, result.stdout, result.stderr[-2000:])
            assert result.stdout == 'Transitioning successful\n', (page, line, result.stdout)
        for line, process in zip(nodes, processes):
            assert process.wait_for_output('activated: lifecycle state active', 20.0), (
                page, line, process.output())
        ended = stop_all(processes)
    finally:
        for process in processes:
            process.kill()
    for line, (status, output) in zip(nodes, ended):
        assert status == 0, (page, line, status, output[-3000:])
        assert 'converting' in output and 'Traceback' not in output, (page, line, output)
        assert '[WARN]' not in output and '[ERROR]' not in output, (page, line, output)


def test_the_colcon_workspace_lines(ros_domain: int, tmp_path: Path) -> None:
    ((page, block),) = of_kind('colcon')
    workspace = tmp_path / 'ws'
    (workspace / 'src').mkdir(parents=True)
    (workspace / 'src' / 'rot_convert').symlink_to(ROOT)
    run = [line for line in block if NODE_LINE.match(words(line))]
    assert run and words(run[-1]).startswith('ros2 run rot_convert converter '), block
    # The venv's colcon and rclpy stand in for a ROS 2 installation's setup.bash; then the
    # page's lines, in order, as written.
    lines = '\n'.join(block)
    text = f'cd {workspace}\nsource {ROOT / ".venv/bin/activate"}\nset -e\n{ROS2_RUN}\n{lines}\n'
    process = RosProcess(['bash', '-c', text], user_env(ros_domain, tmp_path),
                         tmp_path / 'colcon.log')
    try:
        assert process.wait_for_output('converting imu (Imu) on /imu/data', 300.0), (
            process.output()[-3000:])
        ((status, output),) = stop_all([process])
    finally:
        process.kill()
    assert status == 0, output[-3000:]
    assert 'Traceback' not in output and '[WARN]' not in output, output[-3000:]


# --- security --------------------------------------------------------------------------------

def test_the_security_lines_end_in_one_line_without_security(ros_domain: int,
                                                             tmp_path: Path) -> None:
    # The keystore comes from sros2, which a ROS 2 installation with security has and the
    # PyPI wheels do not: the test makes its directories as `ros2 security` would, under
    # the HOME of the shell, and runs the other lines as written. What the node line does
    # here is what the docs say: one line on stderr and exit status 2, since this
    # middleware has no DDS security.
    ((page, block),) = of_kind('security')
    keystore = [words(line) for line in block if words(line).startswith('ros2 security ')]
    assert [line.split()[2] for line in keystore] == ['create_keystore', 'create_enclave']
    assert keystore[0].split()[3] == '~/keystore' and keystore[1].split()[3:] == [
        '~/keystore', '/rot_convert']
    (tmp_path / 'keystore' / 'enclaves' / 'rot_convert').mkdir(parents=True)
    rest = '\n'.join(line for line in block if not words(line).startswith('ros2 security '))
    assert 'ros2 run rot_convert converter' in rest and '--enclave /rot_convert' in rest
    result = run_line(rest, user_env(ros_domain, tmp_path), 60)
    errors = [line for line in result.stderr.splitlines() if 'error' in line]
    assert result.returncode == 2, (page, result.stderr)
    assert len(errors) == 1 and 'security' in errors[0], result.stderr
    assert 'Traceback' not in result.stderr


# --- every other line ------------------------------------------------------------------------

#: The blocks of lines that run to their end, without their make lines.
OTHER_BLOCKS = [(page, lines) for page, lines in (
    (page, [line for line in block if not words(line).startswith('make ')])
    for page, block in of_kind('lines')) if lines]


@pytest.mark.parametrize('page,block', OTHER_BLOCKS, ids=block_ids(OTHER_BLOCKS))
def test_other_lines_run_as_written(page: str, block: List[str], tmp_path: Path) -> None:
    # A block's lines run in order, each in a shell of its own: a later line may use what
    # an earlier one wrote (the example bag), as when a user pastes them one by one.
    env = user_env(0, tmp_path)
    for line in block:
        if ' -m pytest ' in f' {words(line)} ':
            # Running the test suite from inside it would recurse: the line must select
            # tests.
            result = run_line(words(line) + ' --collect-only -q', env)
            collected = re.search(r'^(\d+)(?:/\d+)? tests? (?:collected|selected)',
                                  result.stdout, re.MULTILINE)
            assert result.returncode == 0 and collected and int(collected.group(1)) > 0, (
                page, line, result.stdout[-2000:], result.stderr[-2000:])
            continue
        result = run_line(line, env)
        assert 'Traceback' not in result.stderr, (page, line, result.stderr[-2000:])
        if re.search(r'\brot-convert bag ', words(line)):
            # The example bag has rejected messages: status 1, and the summary says so.
            assert result.returncode == 1 and 'rejected' in result.stdout, (
                page, line, result.returncode, result.stderr[-2000:])
        else:
            assert result.returncode == 0, (page, line, result.stderr[-2000:])
