"""
The ``lifecycle`` command: drive a managed node's transitions, as ``ros2 lifecycle`` does.

``ros2 lifecycle`` comes with a full ROS 2 install; the PyPI wheels have no ``ros2``. This
command calls the same lifecycle services (``lifecycle_msgs``) of any managed node, with the
same verbs and words:

* ``lifecycle get NODE``: its state, ``unconfigured [1]``;
* ``lifecycle set NODE TRANSITION``: a transition by label (``configure``) or id;
  ``Transitioning successful``, or ``Transitioning failed`` and exit status 1;
* ``lifecycle list NODE``: the transitions available from its state.

Every wait is bounded (``--timeout``, 10 s): a node that does not answer ends the command
with one line and exit status 1; bad arguments with one line and exit status 2.
"""

import argparse
import os
import sys
from typing import Any, List, Optional, Sequence, Tuple

#: Seconds to wait for the node's service, and again for its reply, by default.
DEFAULT_TIMEOUT = 10.0

USAGE = """\
usage: lifecycle [-h] [--timeout SECONDS] {get,set,list} NODE [TRANSITION] [--ros-args ...]

Drive the lifecycle of a managed node (the converter with -p autostart:=false, or any
other) through its lifecycle services, as `ros2 lifecycle` of a full ROS 2 install does:

  get NODE              print its state, e.g. `unconfigured [1]`
  set NODE TRANSITION   configure, activate, deactivate, cleanup or shutdown (a label or
                        its id); prints `Transitioning successful`, or `Transitioning
                        failed` and exits with status 1
  list NODE             print the transitions available from its state

options:
  -h, --help            show this help and exit
  --timeout SECONDS     wait at most this long for the node, and again for its reply
                        (default 10); exit status 1 when it does not answer

examples:
  lifecycle set /rot_convert configure
  lifecycle set /rot_convert activate
  lifecycle get /rot_convert"""


class CommandError(Exception):
    """Raise for arguments the command cannot run with (exit status 2)."""


def parse(argv: Sequence[str]) -> Tuple[argparse.Namespace, List[str]]:
    """Return the command's arguments and the ROS arguments (from ``--ros-args`` on)."""
    argv = list(argv)
    ros_args: List[str] = []
    if '--ros-args' in argv:
        at = argv.index('--ros-args')
        argv, ros_args = argv[:at], argv[at:]
    parser = argparse.ArgumentParser(prog='lifecycle', add_help=False)
    parser.add_argument('verb', choices=('get', 'set', 'list'))
    parser.add_argument('node')
    parser.add_argument('transition', nargs='?')
    parser.add_argument('--timeout', type=float, default=DEFAULT_TIMEOUT)
    parser.error = _refuse      # type: ignore[method-assign]
    args = parser.parse_args(argv)
    if args.verb == 'set' and args.transition is None:
        raise CommandError('set needs a TRANSITION, e.g. configure')
    if args.verb != 'set' and args.transition is not None:
        raise CommandError(f'{args.verb} takes no TRANSITION')
    if not args.timeout > 0.0:
        raise CommandError(f'--timeout: expected a positive number of seconds, got '
                           f'{args.timeout}')
    return args, ros_args


def _refuse(message: str) -> None:
    raise CommandError(message)


def node_name(name: str) -> str:
    """Return the fully qualified name of the node ``name`` (``rot_convert``: ``/rot_convert``)."""
    return name if name.startswith('/') else '/' + name


def find_transition(wanted: str, available: Sequence[Any]) -> Optional[Any]:
    """Return the available transition (TransitionDescription) ``wanted`` names, or None."""
    for description in available:
        transition = description.transition
        if wanted == transition.label or wanted == str(transition.id):
            return transition
    return None


def transition_lines(available: Sequence[Any]) -> List[str]:
    """Return the lines ``ros2 lifecycle list`` prints for these transitions."""
    lines = []
    for description in available:
        lines.append(f'- {description.transition.label} [{description.transition.id}]')
        lines.append(f'\tStart: {description.start_state.label}')
        lines.append(f'\tGoal: {description.goal_state.label}')
    return lines


class StderrHeld:
    """
    Hold what is written to file descriptor 2 in a block; write it out after, unless dropped.

    rcl logs a line of its own when it refuses ``--ros-args``, before any logging is set up;
    the command's one line says the same, so that line is dropped, and anything else written
    during a successful start is given back as it was.
    """

    def __enter__(self) -> 'StderrHeld':
        import tempfile
        sys.stderr.flush()
        self._file = tempfile.TemporaryFile()
        self._saved = os.dup(2)
        os.dup2(self._file.fileno(), 2)
        self._keep = True
        return self

    def drop(self) -> None:
        """Throw away what was held."""
        self._keep = False

    def __exit__(self, *exc: Any) -> None:
        os.dup2(self._saved, 2)
        os.close(self._saved)
        if self._keep:
            self._file.seek(0)
            held = self._file.read()
            if held:
                sys.stderr.flush()
                os.write(2, held)
        self._file.close()


def ros_args_error(error: RuntimeError) -> str:
    """Return rcl's refusal of the ``--ros-args`` in one line, without its source location."""
    if type(error).__name__ == 'UnknownROSArgsError':
        names = str(error).strip('[]').replace("'", '')
        return f'--ros-args: unknown ROS arguments: {names}'
    from rot_convert.node.runtime import rcl_error_text
    return f'--ros-args: {rcl_error_text(error)}'


class Caller:
    """A short-lived node that calls one node's lifecycle services, every wait bounded."""

    def __init__(self, target: str, timeout: float, ros_args: List[str]) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.node import Node

        with StderrHeld() as held:
            try:
                rclpy.init(args=['lifecycle', *ros_args])
            except RuntimeError as error:   # rcl's RCLError, UnknownROSArgsError: init only
                held.drop()                 # rcl logged its own line: ours says it
                raise CommandError(ros_args_error(error)) from None
        self.target = target
        self.timeout = timeout
        self.node = Node(f'rot_convert_lifecycle_{os.getpid()}')
        self.executor = SingleThreadedExecutor()
        self.executor.add_node(self.node)

    def call(self, srv_type: Any, service: str, request: Any) -> Any:
        """Call ``<target>/<service>``; raise TimeoutError if it is not there or silent."""
        client = self.node.create_client(srv_type, f'{self.target}/{service}')
        if not client.wait_for_service(timeout_sec=self.timeout):
            raise TimeoutError(f'no service {self.target}/{service} in {self.timeout:g} s: '
                               'is the node running, and is it a managed node?')
        future = client.call_async(request)
        self.executor.spin_until_future_complete(future, timeout_sec=self.timeout)
        if not future.done():
            raise TimeoutError(f'no reply from {self.target}/{service} in {self.timeout:g} s')
        return future.result()

    def close(self) -> None:
        import rclpy

        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown()


def run(args: argparse.Namespace, caller: Caller) -> int:
    """Run one verb; print what ``ros2 lifecycle`` prints; return the exit status."""
    from lifecycle_msgs.srv import ChangeState
    from lifecycle_msgs.srv import GetAvailableTransitions
    from lifecycle_msgs.srv import GetState

    if args.verb == 'get':
        state = caller.call(GetState, 'get_state', GetState.Request()).current_state
        print(f'{state.label} [{state.id}]', flush=True)
        return 0
    available = caller.call(GetAvailableTransitions, 'get_available_transitions',
                            GetAvailableTransitions.Request()).available_transitions
    if args.verb == 'list':
        for line in transition_lines(available):
            print(line)
        sys.stdout.flush()
        return 0
    transition = find_transition(args.transition, available)
    if transition is None:
        print('Unknown transition requested, available ones are:', file=sys.stderr)
        for line in transition_lines(available):
            print(line, file=sys.stderr)
        return 1
    request = ChangeState.Request()
    request.transition.id = transition.id
    request.transition.label = transition.label
    if not caller.call(ChangeState, 'change_state', request).success:
        print('Transitioning failed', file=sys.stderr, flush=True)
        return 1
    print('Transitioning successful', flush=True)
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command; return its exit status (0, 1 failed or no reply, 2 bad arguments)."""
    argv = sys.argv[1:] if argv is None else argv
    before_ros = argv[:argv.index('--ros-args')] if '--ros-args' in argv else argv
    if '-h' in before_ros or '--help' in before_ros:
        print(USAGE)
        return 0
    try:
        args, ros_args = parse(argv)
    except CommandError as error:
        print(f'rot_convert lifecycle: error: {error}', file=sys.stderr)
        return 2
    caller = None
    interrupted = False
    try:
        caller = Caller(node_name(args.node), args.timeout, ros_args)
        return run(args, caller)
    except TimeoutError as error:
        print(f'rot_convert lifecycle: {error}', file=sys.stderr)
        return 1
    except CommandError as error:
        print(f'rot_convert lifecycle: error: {error}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        interrupted = True
        return 130
    finally:
        if caller is not None:
            if interrupted:     # rclpy's signal thread shuts the context down meanwhile
                from rot_convert.node.runtime import await_signal_shutdown
                await_signal_shutdown()
            caller.close()


if __name__ == '__main__':
    sys.exit(main())
