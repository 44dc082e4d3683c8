"""
Run the demo that ``make run`` starts: converter, demo_source and monitor, until Ctrl-C.

Each executable runs from the colcon install space (``install/rot_convert/lib/rot_convert``)
in its own process, talking over real DDS, the converter with the installed
``config/params.yaml``. Ctrl-C (SIGINT) or SIGTERM is forwarded to every child, which gets
``STOP_TIMEOUT`` seconds to exit before SIGTERM and then SIGKILL; the demo then exits 0.
If a child dies on its own, the others are stopped and the demo exits 1.

Usage: ``python -m rot_convert.run_demo [--install-base install] [--input-type quaternion]
[--rate 20] [--bad-input-every 97]``.
"""

import argparse
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import List, Optional

#: Seconds a child gets to exit after SIGINT, and again after SIGTERM.
STOP_TIMEOUT = 3.0


class _Stop(Exception):
    """Raised by the signal handler to leave the wait loop."""


def _on_signal(signum: int, frame: object) -> None:
    raise _Stop()


def commands(install_base: Path, input_type: str, rate: float, bad_every: int) -> List[list]:
    """Return the three command lines: converter, demo_source, monitor."""
    lib = install_base / 'rot_convert' / 'lib' / 'rot_convert'
    params = install_base / 'rot_convert' / 'share' / 'rot_convert' / 'config' / 'params.yaml'
    return [
        [str(lib / 'converter'), '--ros-args', '--params-file', str(params),
         '-p', f'input_type:={input_type}'],
        [str(lib / 'demo_source'), '--ros-args', '-p', f'input_type:={input_type}',
         '-p', f'rate:={rate}', '-p', f'bad_input_every:={bad_every}'],
        [str(lib / 'monitor')],
    ]


def stop(children: List[subprocess.Popen], timeout: float = STOP_TIMEOUT) -> None:
    """Stop every child: SIGINT, then SIGTERM, then SIGKILL, each after ``timeout``."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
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
    cmds = commands(options.install_base.resolve(), options.input_type, options.rate,
                    options.bad_input_every)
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
    print(f'run_demo: ROS_DOMAIN_ID={env.get("ROS_DOMAIN_ID", "0")}, discovery '
          f'{env["ROS_AUTOMATIC_DISCOVERY_RANGE"]}; Ctrl-C to stop', flush=True)
    previous = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
    children: List[subprocess.Popen] = []
    status = 0
    try:
        for cmd in cmds:
            # Own session each: Ctrl-C reaches only this process, which forwards it.
            children.append(subprocess.Popen(cmd, env=env, start_new_session=True))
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
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    print('run_demo: stopped', flush=True)
    return status


if __name__ == '__main__':
    sys.exit(main())
