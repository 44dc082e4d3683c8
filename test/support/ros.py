"""
Helpers of the tests that talk over DDS or run the installed executables.

* paths of the colcon install space (:data:`INSTALL_BASE`, :func:`executable`,
  :func:`params_file`), the environment of a ROS process (:func:`ros_env`) and an
  executable run to its end (:func:`run_executable`);
* what the tests read off messages: :func:`key` (the header stamp), :func:`diag_values` and
  :func:`conversion_status` (of ``/diagnostics``);
* bounded waits (:func:`wait_for`, :func:`spin_until`, :func:`spin_for`): every wait has a
  timeout;
* :class:`Harness`: a test node with publishers and collecting subscriptions;
* :class:`RosProcess` and :class:`ProcessLauncher`: installed executables in their own
  session, output to files, signals to the process group.

The venv's ``ros_wheels_bootstrapper`` .pth hook re-executes each Python process once
(``os.execve``, same pid) to set LD_LIBRARY_PATH, so the pid that Popen returns is the
node's own pid and a signal sent to it (or to its process group) reaches the node.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence

import pytest

ROOT = Path(__file__).resolve().parents[2]

#: The colcon install space the process tests use (``make test`` builds it first).
INSTALL_BASE = Path(os.environ.get('ROT_CONVERT_INSTALL_BASE', ROOT / 'install'))


def python_site_packages(install_base: Path, package: str = 'rot_convert') -> Path:
    """Return the site-packages directory of ``package`` in a colcon install space."""
    version = f'python{sys.version_info.major}.{sys.version_info.minor}'
    return install_base / package / 'lib' / version / 'site-packages'


def executable(name: str, install_base: Path = INSTALL_BASE) -> Path:
    """Return the path of an installed executable of rot_convert (``ros2 run`` runs it)."""
    return install_base / 'rot_convert' / 'lib' / 'rot_convert' / name


def params_file(install_base: Path = INSTALL_BASE) -> Path:
    """Return the installed ``config/params.yaml``."""
    return install_base / 'rot_convert' / 'share' / 'rot_convert' / 'config' / 'params.yaml'


def ros_env(domain_id: int, install_base: Path = INSTALL_BASE,
            extra: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """
    Return the environment for a ROS process on ``domain_id``, loopback only.

    PYTHONPATH gets the install space's site-packages first, as sourcing
    ``install/setup.bash`` would, so the installed executables import the installed package.
    """
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    paths = [str(python_site_packages(install_base))]
    if env.get('PYTHONPATH'):
        paths.append(env['PYTHONPATH'])
    env['PYTHONPATH'] = os.pathsep.join(paths)
    env.update(extra or {})
    return env


# --- bounded waits -------------------------------------------------------------------------

def run_executable(name: str, args: List[str], domain: int, timeout: float = 20.0,
                   extra_env: Optional[Dict[str, str]] = None) -> subprocess.CompletedProcess:
    """Run an installed executable to its end, stdout and stderr apart."""
    return subprocess.run(
        [str(executable(name)), *args], env=ros_env(domain, extra=extra_env),
        stdin=subprocess.DEVNULL, capture_output=True, text=True, timeout=timeout)


def key(msg: Any) -> tuple:
    """Return the header stamp of a message as (sec, nanosec), to match outputs to inputs."""
    return (msg.header.stamp.sec, msg.header.stamp.nanosec)


def diag_values(status: Any) -> Dict[str, str]:
    """Return the key/values of a DiagnosticStatus as a dict."""
    return {kv.key: kv.value for kv in status.values}


def conversion_status(array: Any, name: str = '/rot_convert: conversion') -> Optional[Any]:
    """Return the status called ``name`` of a DiagnosticArray, or None."""
    for status in array.status:
        if status.name == name:
            return status
    return None


def shm_ports(pid: int) -> Dict[str, int]:
    """
    Return the size in bytes of each Fast DDS shared-memory port a process has mapped.

    Its own ports (it reads them) and those of the participants it sends to: a port made
    for the converter's profile (``config/fastdds.xml``) is larger than a default one.
    """
    sizes = {}
    try:
        maps = Path(f'/proc/{pid}/maps').read_text()
    except OSError:
        return sizes
    for line in maps.splitlines():
        path = Path(line.split()[-1])
        if path.name.startswith('fastrtps_port'):
            try:
                sizes[path.name] = path.stat().st_size
            except OSError:
                pass
    return sizes


def wait_for(predicate: Callable[[], bool], timeout: float, interval: float = 0.02) -> bool:
    """Poll ``predicate`` until it is true or ``timeout`` seconds pass; return its last value."""
    deadline = time.monotonic() + timeout
    while True:
        if predicate():
            return True
        if time.monotonic() >= deadline:
            return False
        time.sleep(interval)


def spin_until(executor: object, predicate: Callable[[], bool], timeout: float) -> bool:
    """Spin ``executor`` until ``predicate`` is true or ``timeout`` seconds pass."""
    deadline = time.monotonic() + timeout
    while not predicate():
        remaining = deadline - time.monotonic()
        if remaining <= 0.0:
            return predicate()
        executor.spin_once(timeout_sec=min(0.05, remaining))
    return True


def spin_for(executor: object, seconds: float) -> None:
    """Spin ``executor`` for ``seconds`` (to let messages that should not come, not come)."""
    spin_until(executor, lambda: False, seconds)


class Harness:
    """
    A test node on an executor: publishers, collecting subscriptions, bounded spinning.

    ``collect`` returns a list that fills as messages arrive; ``wait_matched`` waits until
    every publisher has a subscriber and every collector a publisher.
    """

    def __init__(self, executor: object, context: object, name: str = 'harness',
                 timeout: float = 10.0) -> None:
        from rclpy.node import Node

        self.executor = executor
        self.timeout = timeout
        self.node = Node(name, context=context)
        executor.add_node(self.node)
        self.publishers: List[object] = []
        self.subscriptions: List[object] = []

    def publisher(self, msg_type: type, topic: str, qos: object = None) -> object:
        """Create a publisher that wait_matched waits for; reliable, depth 50 by default."""
        publisher = self.node.create_publisher(msg_type, topic, qos or reliable_qos())
        self.publishers.append(publisher)
        return publisher

    def collect(self, msg_type: type, topic: str, qos: object = None,
                raw: bool = False) -> List[object]:
        """
        Subscribe to ``topic`` (reliable, depth 50 by default); return the message list.

        With ``raw`` the list holds the serialized bytes, to compare payloads exactly.
        """
        received: List[object] = []
        self.subscriptions.append(self.node.create_subscription(
            msg_type, topic, received.append, qos or reliable_qos(), raw=raw))
        return received

    def spin_until(self, predicate: Callable[[], bool], timeout: Optional[float] = None
                   ) -> bool:
        """Spin until ``predicate`` is true or the timeout passes; return the predicate."""
        return spin_until(self.executor, predicate, self.timeout if timeout is None else timeout)

    def repeat_until(self, action: Callable[[], None], predicate: Callable[[], bool],
                     period: float = 0.1, timeout: Optional[float] = None) -> bool:
        """
        Call ``action`` every ``period`` seconds, spinning, until ``predicate`` is true.

        Use it to warm up a link to another process: discovery is asymmetric, so a
        publisher of the other side may not know our subscriber yet when ours already
        knows it, and volatile samples sent before that are lost.
        """
        deadline = time.monotonic() + (self.timeout if timeout is None else timeout)
        while True:
            action()
            if self.spin_until(predicate, min(period, max(0.0, deadline - time.monotonic()))):
                return True
            if time.monotonic() >= deadline:
                return False

    def wait_matched(self, timeout: Optional[float] = None) -> None:
        """Wait until every publisher and collector is matched, or fail the test."""
        assert self.spin_until(lambda: all(
            p.get_subscription_count() > 0 for p in self.publishers) and all(
            s.get_publisher_count() > 0 for s in self.subscriptions), timeout), (
            'discovery timed out')


def reliable_qos(depth: int = 50) -> object:
    """Return a reliable, volatile, keep-last QoS profile."""
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy

    return QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)


# --- processes -----------------------------------------------------------------------------

class RosProcess:
    """An installed executable running in its own session, output captured to a file."""

    def __init__(self, args: List[str], env: Dict[str, str], log_path: Path) -> None:
        self.args = args
        self.log_path = log_path
        self._log = open(log_path, 'wb')
        self.popen = subprocess.Popen(
            args, env=env, stdin=subprocess.DEVNULL, stdout=self._log,
            stderr=subprocess.STDOUT, start_new_session=True)
        self.pid = self.popen.pid

    def output(self) -> str:
        """Return what the process printed so far (stdout and stderr)."""
        self._log.flush()
        return self.log_path.read_text(errors='replace')

    def wait_for_output(self, text: str, timeout: float) -> bool:
        """Wait until ``text`` appears in the output or the process ends."""
        return wait_for(lambda: text in self.output() or self.popen.poll() is not None,
                        timeout) and text in self.output()

    def send_signal(self, sig: int) -> None:
        """Send ``sig`` to the process group (the process and anything it started)."""
        try:
            os.killpg(self.pid, sig)
        except ProcessLookupError:
            pass

    def wait(self, timeout: float) -> Optional[int]:
        """Wait at most ``timeout`` seconds; return the exit status or None if still running."""
        try:
            return self.popen.wait(timeout)
        except subprocess.TimeoutExpired:
            return None

    def stacks(self, timeout: float = 30.0) -> str:
        """
        Return the native stack of every thread of the group's processes, by gdb.

        For the message of a process that did not end when told to: where it hangs.
        """
        found = []
        for entry in Path('/proc').iterdir():
            try:
                if entry.name.isdigit() and os.getpgid(int(entry.name)) == self.pid:
                    found.append(entry.name)
            except OSError:
                continue
        texts = []
        for pid in sorted(found, key=int):
            try:
                traced = subprocess.run(
                    ['gdb', '-p', pid, '-batch', '-ex', 'thread apply all bt'],
                    capture_output=True, text=True, timeout=timeout)
                texts.append(f'--- pid {pid}\n{traced.stdout[-6000:]}')
            except (OSError, subprocess.TimeoutExpired) as error:
                texts.append(f'--- pid {pid}: no stacks ({error})')
        return '\n'.join(texts)

    def group_alive(self) -> bool:
        """Return whether any process of the group is left."""
        try:
            os.killpg(self.pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True

    def kill(self) -> None:
        """SIGKILL the whole group and reap the process (a crash, as a test means one)."""
        self.send_signal(signal.SIGKILL)
        self.wait(5.0)
        self._log.close()

    def stop(self, timeout: float = 5.0) -> None:
        """
        End the whole group as a terminal's Ctrl-C does, SIGKILL after ``timeout``; reap it.

        A participant that Fast DDS closes removes its shared-memory ports; one killed
        leaves them behind, and the next participant given its id in the domain opens them
        as they were (with the old port's capacity, not its own profile's).
        """
        if self.popen.poll() is None or self.group_alive():
            self.send_signal(signal.SIGINT)
            wait_for(lambda: self.popen.poll() is not None and not self.group_alive(), timeout)
        self.kill()


class ProcessLauncher:
    """Start installed executables on one domain; :meth:`cleanup` kills what is left."""

    def __init__(self, domain_id: int, log_dir: Path,
                 install_base: Path = INSTALL_BASE) -> None:
        self.domain_id = domain_id
        self.log_dir = log_dir
        self.install_base = install_base
        self.processes: List[RosProcess] = []

    def start(self, name: str, *args: str, extra_env: Optional[Dict[str, str]] = None,
              install_base: Optional[Path] = None, prefix: Sequence[str] = ()) -> RosProcess:
        """
        Start ``lib/rot_convert/<name>`` with ``args`` (e.g. ``--ros-args ...``).

        ``prefix`` goes before the executable, e.g. ``('nice', '-n', '19')``: a command
        that execs it, so that the pid is still the node's.
        """
        base = install_base or self.install_base
        path = executable(name, base)
        if not path.exists():
            pytest.fail(f'{path} not found: run `make build` (colcon build) first')
        log_path = self.log_dir / f'{name}-{len(self.processes)}.log'
        process = RosProcess([*prefix, str(path), *args], ros_env(self.domain_id, base, extra_env),
                             log_path)
        self.processes.append(process)
        return process

    def cleanup(self) -> List[str]:
        """Stop every process still running; return the names of those that were."""
        left = []
        for process in self.processes:
            if process.popen.poll() is None or process.group_alive():
                left.append(Path(process.args[0]).name)
            process.stop()
        return left
