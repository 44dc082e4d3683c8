"""
What every executable of the package shares at run time: QoS profiles and how to spin.

* :func:`qos_profile`: the QoS profiles named by the ``*_qos`` parameters;
* :func:`spin`: spin a node in the executor its ``executor`` parameter names (the
  converter's default is :class:`rot_convert.node.executor.WaitSetExecutor`);
* :func:`spin_node`: initialise rclpy, spin until SIGINT or SIGTERM, clean up, exit 0;
  it ends with one line on stderr and exit status 2 when rcl refuses the ROS arguments or
  DDS security was requested and the middleware cannot provide it
  (:mod:`rot_convert.node.security`);
* :func:`wants_help`, :func:`print_help`: ``--help`` outside ``--ros-args``.

The default executor, :class:`rot_convert.node.executor.WaitSetExecutor`, calls internals of
rclpy; on an rclpy it was not verified on, :func:`check_rclpy` says so in one WARN line and
the node spins in rclpy's SingleThreadedExecutor instead.
"""

import os
from pathlib import Path
import re
import signal
import sys
import time
from typing import Any, Callable, List, Optional, Sequence, Tuple
import warnings

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import HistoryPolicy
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rot_convert.node.command_line import split_ros_arguments
from rot_convert.node.executor import INTERNALS
from rot_convert.node.executor import RAW_PUBLISH
from rot_convert.node.executor import rcl_error
from rot_convert.node.executor import unverified
from rot_convert.node.executor import WaitSetExecutor
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.parameters import QOS_NAMES
from rot_convert.node.security import exit_if_security_unavailable

#: What rcl failures raise (rclpy's RCLError; see :func:`rot_convert.node.executor.rcl_error`).
RCLError = rcl_error()


def qos_profile(name: str, depth: int) -> QoSProfile:
    """
    Return the QoS profile called ``name`` with a keep-last history of ``depth``.

    ``sensor_data`` is best effort and volatile: it receives from reliable and best-effort
    publishers alike. ``reliable`` is reliable and volatile: as a publisher it serves
    reliable and best-effort subscribers alike. ``system_default`` leaves reliability and
    durability to the middleware.
    """
    if name == 'sensor_data':
        profile = QoSProfile(
            history=qos_profile_sensor_data.history, depth=depth,
            reliability=qos_profile_sensor_data.reliability,
            durability=qos_profile_sensor_data.durability)
    elif name == 'reliable':
        profile = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    elif name == 'system_default':
        profile = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=depth,
            reliability=ReliabilityPolicy.SYSTEM_DEFAULT)
    else:
        raise ConfigurationError(f'unknown QoS {name!r}; expected one of {QOS_NAMES}')
    return profile


def check_rclpy(node: Node, kind: str, raw_publish: bool = False) -> Tuple[str, bool]:
    """
    Return the executor to spin ``node`` in and whether it may publish bytes with the handle.

    ``kind`` is the executor asked for; ``raw_publish`` whether the node would publish
    serialized messages straight to the publisher's handle (``publish_raw``). Both rely on
    internals of rclpy (:func:`rot_convert.node.executor.unverified`); where this rclpy may not
    have them as verified, ``wait_set`` becomes ``single`` and the node is to publish with
    ``Publisher.publish``, and one WARN line in the node's log says so.
    """
    executor_reason = unverified(INTERNALS) if kind == 'wait_set' else None
    raw_reason = unverified(RAW_PUBLISH) if raw_publish else None
    fallbacks = []
    if executor_reason is not None:
        kind = 'single'
        fallbacks.append('spinning in executor single (rclpy SingleThreadedExecutor)')
    if raw_reason is not None:
        raw_publish = False
        fallbacks.append('publishing through Publisher.publish')
    if fallbacks:
        reasons = dict.fromkeys(r for r in (executor_reason, raw_reason) if r is not None)
        node.get_logger().warning(
            f'{"; ".join(reasons)}: {" and ".join(fallbacks)} instead')
    return kind, raw_publish


#: Seconds the cleanup after a SIGINT waits for rclpy's signal thread to shut the context
#: down, at most.
SIGNAL_SHUTDOWN_WAIT = 2.0


def await_signal_shutdown(context: Any = None, timeout: float = SIGNAL_SHUTDOWN_WAIT) -> None:
    """
    Wait until ``context`` (None: rclpy's default) is shut down, ``timeout`` at most.

    rclpy 7.1.6 handles SIGINT twice: Python raises KeyboardInterrupt in the main thread,
    and rclpy's own signal thread shuts every context down at the same time. A cleanup that
    destroys the node or shuts the context down meanwhile races with that thread: rcl then
    says "rcl_shutdown already called", or the process crashes. So after a
    KeyboardInterrupt the cleanup waits for the shutdown first; it takes microseconds.
    """
    deadline = time.monotonic() + timeout
    while rclpy.ok(context=context) and time.monotonic() < deadline:
        time.sleep(0.001)


def _ignore_signals() -> None:
    """Ignore SIGINT and SIGTERM while the node shuts down (cleanup is bounded)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


#: The finalizers of rclpy objects that fail on an object whose ``__init__`` a signal cut
#: short (an executor built while Ctrl-C arrives on another thread): they read attributes
#: that were never set and print an "Exception ignored" traceback about nothing the user did.
HALF_BUILT_FINALIZERS = ('Executor.__del__', 'SignalHandlerGuardCondition.__del__',
                         'GuardCondition.__del__')


def quiet_half_built(default: Callable[[object], None]) -> Callable[[object], None]:
    """
    Return a ``sys.unraisablehook`` that drops the errors of half-built rclpy objects.

    An AttributeError in one of :data:`HALF_BUILT_FINALIZERS` is dropped; every other
    unraisable exception goes to ``default``, as before.
    """
    def hook(unraisable: object) -> None:
        finalizer = getattr(getattr(unraisable, 'object', None), '__qualname__', '')
        if (isinstance(getattr(unraisable, 'exc_value', None), AttributeError)
                and finalizer in HALF_BUILT_FINALIZERS):
            return
        default(unraisable)
    return hook


def spin(node: Node, kind: str = 'single') -> None:
    """
    Spin ``node`` in the executor ``kind`` names until the context shuts down.

    ``wait_set`` is :class:`rot_convert.node.executor.WaitSetExecutor`, the package's own
    single-threaded loop (``single`` where :func:`check_rclpy` says it cannot be relied
    on); ``single`` is rclpy's SingleThreadedExecutor (what ``rclpy.spin`` runs, here on the
    node's own context). Shutting the context down wakes each of them.
    """
    kind, _ = check_rclpy(node, kind)
    # A signal may have shut the context down while the node was made. An executor built on
    # a shut-down context fails half-way, and rclpy's Executor.__del__ then prints an
    # "Exception ignored" traceback; so check first, with the signals held back until the
    # executor exists (a signal that comes meanwhile is delivered right after).
    held = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
    try:
        if not node.context.ok():
            return
        if kind == 'wait_set':
            executor = WaitSetExecutor(context=node.context)
        else:
            executor = SingleThreadedExecutor(context=node.context)
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, held)
    try:
        executor.add_node(node)
        if kind == 'wait_set':
            executor.spin()     # returns by ExternalShutdownException only
        else:
            while node.context.ok():
                executor.spin_once(timeout_sec=0.5)
    finally:
        executor.shutdown()


def spin_node(make_node: Callable[[], Node], args: Optional[List[str]] = None) -> None:
    """
    Initialise rclpy, spin the node ``make_node`` returns until SIGINT or SIGTERM, clean up.

    rclpy 7.1.6 installs handlers for both signals in ``rclpy.init``: they shut the
    context down, so spin raises ExternalShutdownException (SIGINT may also raise
    KeyboardInterrupt). If the signal lands while spin_once builds its wait set, rclpy
    raises RCLError ("the given context is not valid") instead; with the context shut
    down that is the same clean shutdown. Once spin has returned, further signals are
    ignored so that a second Ctrl-C cannot interrupt the cleanup halfway, and after a
    KeyboardInterrupt the cleanup waits for rclpy's own shutdown of the context
    (:func:`await_signal_shutdown`) before it destroys the node. The node is spun
    in the executor its ``executor_kind`` attribute names (``single`` without one).

    When DDS security was requested and rclpy cannot initialise or create the node for
    it, this prints one line on stderr and exits with status 2
    (:func:`exit_if_security_unavailable`), never a traceback.
    """
    # A signal on another thread is handled in this one at the next bytecode, which may be
    # inside an executor's __init__ (the signal mask below cannot hold it back there): its
    # half-built objects then say nothing at exit.
    sys.unraisablehook = quiet_half_built(sys.unraisablehook)
    try:
        rclpy.init(args=args)
    except RCLError as error:
        exit_if_security_unavailable(error, args)
        # rcl refuses its own arguments here (a remap rule, a -p rule, a log level or a
        # params file it cannot parse): the user's typo, so one line, as for our parameters.
        print(rcl_arguments_error_line(error), file=sys.stderr, flush=True)
        sys.exit(2)
    node = None
    interrupted = False
    try:
        node = _make_node_or_exit(make_node, args)
        spin(node, getattr(node, 'executor_kind', 'single'))
    except KeyboardInterrupt:
        interrupted = True
    except ExternalShutdownException:
        pass
    except RCLError:
        if rclpy.ok():
            raise
    finally:
        _ignore_signals()
        if interrupted:     # rclpy's signal thread is shutting the context down: let it end
            await_signal_shutdown()
        if node is not None:
            node.destroy_node()
        try:
            rclpy.try_shutdown()
        except RCLError:
            if rclpy.ok():
                raise       # not a shutdown that a signal made at the same moment


def run(program: str, make_node: Callable[[List[str]], Any],
        check: Callable[[Sequence[str]], List[str]], args: Optional[List[str]] = None) -> None:
    """
    Check the command line with ``check``, then spin the node ``make_node(warnings)`` returns.

    A bad parameter value (ConfigurationError), on the command line or when the node
    declares its parameters, ends the process with one line on stderr,
    ``rot_convert <program>: invalid parameter <name>: got ...; expected ...``, and exit
    status 2.
    """
    argv = sys.argv if args is None else args
    try:
        warnings = check(argv)
        spin_node(lambda: make_node(warnings), args)
    except ConfigurationError as error:
        print(f'rot_convert {program}: invalid parameter {error}', file=sys.stderr, flush=True)
        sys.exit(2)


def wants_help(argv: List[str]) -> bool:
    """Return True if ``-h`` or ``--help`` is among the arguments outside ``--ros-args``."""
    outside, _ = split_ros_arguments(argv[1:])
    return '-h' in outside or '--help' in outside


def print_help(text: str) -> None:
    """Print a ``--help`` text; a reader that stops early (``| head``) is not an error."""
    try:
        print(text, flush=True)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def rcl_error_text(error: Exception) -> str:
    """
    Return rcl's text of an error on one line, without its source locations.

    ``failed to initialize rcl: Couldn't parse remap rule: '-r x'. Error: ...,
    at /project/src/rcl/arguments.c:380`` keeps its words and loses the rest.
    """
    text = ' '.join(str(error).split()) or type(error).__name__
    return re.sub(r'\s*,? at /\S+:\d+', '', text)


def rcl_arguments_error_line(error: Exception, program: Optional[str] = None) -> str:
    """Return one line for ``rclpy.init`` refusing the ROS arguments, as rcl words it."""
    name = program or Path(sys.argv[0]).name or 'node'
    text = re.sub(r'^failed to initialize rcl: ', '', rcl_error_text(error))
    return f'rot_convert {name}: error: invalid ROS arguments: {text}'


def _make_node_or_exit(make_node: Callable[[], Node], args: Optional[List[str]]) -> Node:
    """
    Call ``make_node``; on a DDS security failure exit 2 with one line on stderr.

    rclpy warns (``Failed to fini rosout publisher``) when node creation fails; those
    warnings are dropped in that case and shown as usual otherwise.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        try:
            node = make_node()
        except RCLError as error:
            exit_if_security_unavailable(error, args)
            raise
    for warning in caught:
        warnings.warn_explicit(warning.message, warning.category, warning.filename,
                               warning.lineno)
    return node
