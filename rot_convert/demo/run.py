"""
Run the demo that ``make run`` starts: converter, demo_source and monitor, until Ctrl-C.

Each executable runs from the colcon install space (``install/rot_convert/lib/rot_convert``)
in its own process, talking over real DDS, the converter with the installed
``config/params.yaml``. They start one after the other, each once the one before has
printed its first line: converter, monitor, then demo_source, so that the source publishes
to a converter that is there and the start-up lines always come in that order. On Ctrl-C
(SIGINT) or SIGTERM every child gets SIGTERM and ``STOP_TIMEOUT`` seconds to exit before
SIGKILL; the demo then exits 0. SIGTERM, not SIGINT, because it ends a child quietly at any
moment: a running node shuts down as on Ctrl-C, and one that is still starting (Python's
own start-up included) ends at once, where SIGINT would print a ``KeyboardInterrupt``
traceback. If a child dies on its own, the others are stopped and the demo exits 1.

Everything the children print goes through this process, so that the terminal shows lines
of at most 100 columns, each event once, with times in seconds since the demo started:

* ``monitor`` gets that start as its ``time_origin``, so its ``t=+12.350 s`` times and those
  of the log lines count from the same instant;
* the children log without a time stamp (``RCUTILS_CONSOLE_OUTPUT_FORMAT``); each log line
  is printed with the time it arrived here and wrapped to 100 columns;
* the converter's ``input rejected ...`` log lines are not shown: the same rejection comes
  on ``~/singularity``, and monitor prints it from there; nor is its ``DDS security ...``
  INFO line: monitor prints the security with the converter's other settings, once and
  again when they change.

Usage: ``python -m rot_convert.demo.run [--install-base install] [--input-type quaternion]
[--rate 20] [--bad-input-every 97]``.
"""

import argparse
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import threading
import time
from typing import Callable, IO, List, Optional

from rot_convert.cli.display import fit
from rot_convert.cli.display import relative_time

#: Seconds a child gets to exit after SIGTERM, before SIGKILL.
STOP_TIMEOUT = 5.0

#: Seconds a child gets to print its first line before the next one starts anyway.
START_TIMEOUT = 10.0

#: How the children log: no time stamp (this process adds the time since the start).
LOG_FORMAT = '[{severity}] [{name}]: {message}'

#: A log line of a child in :data:`LOG_FORMAT`.
LOG_LINE = re.compile(r'^\[(DEBUG|INFO|WARN|ERROR|FATAL)\] \[([^\]]*)\]: (.*)$')

#: The converter's node name in the demo.
CONVERTER = 'rot_convert'

#: Log messages of the converter that monitor prints from ``~/singularity`` already.
SHOWN_BY_MONITOR = re.compile(r'input rejected', re.IGNORECASE)

#: INFO log messages of the converter that monitor prints from ``/diagnostics``.
SETTING_SHOWN_BY_MONITOR = re.compile(r'^DDS security ')


class _Stop(Exception):
    """Raised by the signal handler to leave the wait loop."""


def _on_signal(signum: int, frame: object) -> None:
    raise _Stop()


def commands(install_base: Path, input_type: str, rate: float, bad_every: int,
             time_origin: float = 0.0) -> List[list]:
    """Return the three command lines in the order they start: converter, monitor, source."""
    lib = install_base / 'rot_convert' / 'lib' / 'rot_convert'
    params = install_base / 'rot_convert' / 'share' / 'rot_convert' / 'config' / 'params.yaml'
    return [
        [str(lib / 'converter'), '--ros-args', '--params-file', str(params),
         '-p', f'input_type:={input_type}'],
        [str(lib / 'monitor'), '--ros-args', '-p', f'time_origin:={time_origin!r}'],
        [str(lib / 'demo_source'), '--ros-args', '-p', f'input_type:={input_type}',
         '-p', f'rate:={rate}', '-p', f'bad_input_every:={bad_every}'],
    ]


def format_output(line: str, elapsed: float) -> List[str]:
    """
    Return the terminal lines for one line a child printed, ``elapsed`` s after the start.

    A log line gets the time and is wrapped to 100 columns; a converter log line that
    monitor shows (see the module docstring) gives no line; anything else (monitor's lines,
    a traceback) is only wrapped.
    """
    line = line.rstrip('\n')
    match = LOG_LINE.match(line)
    if match is None:
        return fit(line)
    severity, name, message = match.groups()
    if name == CONVERTER and (SHOWN_BY_MONITOR.search(message) or (
            severity == 'INFO' and SETTING_SHOWN_BY_MONITOR.match(message))):
        return []
    prefix = f'{relative_time(elapsed)}  {severity:<5}  '
    return fit(f'{prefix}{name}: {message}', indent=len(prefix))


def forward(stream: IO[str], write: Callable[[List[str]], None], start: float,
            spoke: threading.Event) -> None:
    """Copy the lines of a child's ``stream`` to ``write``, formatted, until it ends."""
    for line in stream:
        lines = format_output(line, time.monotonic() - start)
        if lines:
            write(lines)
        spoke.set()
    spoke.set()
    stream.close()


def wait_until(event: threading.Event, children: List[subprocess.Popen],
               timeout: float) -> None:
    """Wait for ``event`` at most ``timeout`` seconds, and no longer once a child exited."""
    deadline = time.monotonic() + timeout
    while not event.wait(0.1):
        if time.monotonic() > deadline or any(c.poll() is not None for c in children):
            return


def stop(children: List[subprocess.Popen], timeout: float = STOP_TIMEOUT) -> None:
    """Stop every child: SIGTERM, then SIGKILL after ``timeout`` (see the module docstring)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        alive = [child for child in children if child.poll() is None]
        if not alive:
            return
        for child in alive:
            try:
                os.killpg(child.pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + timeout
        for child in alive:
            try:
                child.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass


def main(argv: Optional[List[str]] = None) -> int:
    """Start the three processes and wait for Ctrl-C; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--install-base', default='install', type=Path)
    parser.add_argument('--input-type', default='quaternion')
    parser.add_argument('--rate', default=20.0, type=float)
    parser.add_argument('--bad-input-every', default=97, type=int)
    options = parser.parse_args(argv)
    start_wall, start = time.time(), time.monotonic()
    cmds = commands(options.install_base.resolve(), options.input_type, options.rate,
                    options.bad_input_every, start_wall)
    for cmd in cmds:
        if not Path(cmd[0]).exists():
            print(f'run_demo: {cmd[0]} not found; build first (make build)', file=sys.stderr)
            return 1
    env = dict(os.environ)
    # What sourcing install/setup.bash would add: the installed package comes first.
    version = f'python{sys.version_info.major}.{sys.version_info.minor}'
    site = options.install_base.resolve() / 'rot_convert' / 'lib' / version / 'site-packages'
    env['PYTHONPATH'] = os.pathsep.join(
        p for p in (str(site), env.get('PYTHONPATH', '')) if p)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    env.setdefault('PYTHONUNBUFFERED', '1')
    env['RCUTILS_CONSOLE_OUTPUT_FORMAT'] = LOG_FORMAT
    env['RCUTILS_COLORIZED_OUTPUT'] = '0'
    env['RCUTILS_LOGGING_BUFFERED_STREAM'] = '0'
    lock = threading.Lock()

    def write(lines: List[str]) -> None:
        with lock:
            sys.stdout.write(''.join(line + '\n' for line in lines))
            sys.stdout.flush()

    previous: dict = {}
    children: List[subprocess.Popen] = []
    readers: List[threading.Thread] = []
    status = 0
    try:
        # The handlers first: Ctrl-C from the first line printed on is a clean stop.
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, _on_signal)
        write([f'run_demo: ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0")}, discovery '
               f'{env["ROS_AUTOMATIC_DISCOVERY_RANGE"]}; Ctrl-C to stop',
               'run_demo: t = seconds since the start; rejected inputs are shown by monitor'])
        for cmd in cmds:
            # Own session each: Ctrl-C reaches only this process, which forwards it.
            child = subprocess.Popen(
                cmd, env=env, start_new_session=True, stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                errors='replace', bufsize=1)
            children.append(child)
            spoke = threading.Event()
            reader = threading.Thread(
                target=forward, args=(child.stdout, write, start, spoke), daemon=True)
            reader.start()
            readers.append(reader)
            # The next one starts once this one is up (has printed its first line): the
            # start-up lines come in one order, and the source does not publish unheard.
            wait_until(spoke, children, START_TIMEOUT)
        while True:
            for child, cmd in zip(children, cmds):
                if child.poll() is not None:
                    print(f'run_demo: {Path(cmd[0]).name} exited with status '
                          f'{child.returncode}; stopping the others', file=sys.stderr)
                    status = 1
                    raise _Stop()
            time.sleep(0.2)
    except _Stop:
        pass
    finally:
        for sig in previous:
            signal.signal(sig, signal.SIG_IGN)
        stop(children)
        deadline = time.monotonic() + STOP_TIMEOUT
        for reader in readers:
            reader.join(max(0.0, deadline - time.monotonic()))
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    write(['run_demo: stopped'])
    return status


if __name__ == '__main__':
    sys.exit(main())
