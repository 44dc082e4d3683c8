"""
What every executable of the package shares at run time: QoS profiles and how to spin.

* :func:`qos_profile`: the QoS profiles named by the ``*_qos`` parameters;
* :func:`spin`: spin a node in the executor its ``executor`` parameter names;
* :func:`spin_node`: initialise rclpy, spin until SIGINT or SIGTERM, clean up, exit 0.

The EventsExecutor of the rclpy 7.1.6 wheels (:data:`VERIFIED_RCLPY`) needs a workaround:
its ``spin()`` never returns (it busy-loops with the GIL held, runs no callback and ignores
SIGINT), while ``spin_once`` with a timeout delivers messages and timers and ends on SIGINT
and SIGTERM, so :func:`spin` calls that in a loop. On another rclpy version the workaround
is still used, and the node says so once in its log.
"""

from importlib import metadata
import os
import signal
import sys
from typing import Callable, List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.qos import HistoryPolicy
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rot_convert.params import ConfigurationError
from rot_convert.params import QOS_NAMES

RCLError = rclpy_implementation.RCLError

#: The rclpy release whose EventsExecutor behaviour :func:`spin` was verified on.
VERIFIED_RCLPY = '7.1.6'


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


def rclpy_version() -> Optional[str]:
    """Return the installed rclpy release (PyPI wheels or a distribution), or None."""
    for distribution in ('ros-jazzy-rclpy', 'rclpy'):
        try:
            return metadata.version(distribution)
        except metadata.PackageNotFoundError:
            continue
    return None


def _ignore_signals() -> None:
    """Ignore SIGINT and SIGTERM while the node shuts down (cleanup is bounded)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def spin(node: Node, kind: str = 'single') -> None:
    """
    Spin ``node`` in the executor ``kind`` names until the context shuts down.

    ``single`` is rclpy's SingleThreadedExecutor (what ``rclpy.spin`` runs, here on the
    node's own context); ``events`` is rclpy.experimental.EventsExecutor, spun with
    ``spin_once`` in a loop (see the module docstring). Shutting the context down wakes it.
    """
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        version = rclpy_version()
        if version != VERIFIED_RCLPY:
            node.get_logger().info(
                f'rclpy {version}: the EventsExecutor is spun with spin_once in a loop, a '
                f'workaround verified on rclpy {VERIFIED_RCLPY}; set executor:=single if '
                'this node stops delivering messages')
        executor = EventsExecutor(context=node.context)
    else:
        executor = SingleThreadedExecutor(context=node.context)
    try:
        executor.add_node(node)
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
    ignored so that a second Ctrl-C cannot interrupt the cleanup halfway. The node is spun
    in the executor its ``executor_kind`` attribute names (``single`` without one).
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        spin(node, getattr(node, 'executor_kind', 'single'))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if rclpy.ok():
            raise
    finally:
        _ignore_signals()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def wants_help(argv: List[str]) -> bool:
    """Return True if ``-h`` or ``--help`` is among the arguments outside ``--ros-args``."""
    inside = False
    for arg in argv[1:]:
        if arg == '--ros-args':
            inside = True
        elif arg == '--':
            inside = False
        elif not inside and arg in ('-h', '--help'):
            return True
    return False


def print_help(text: str) -> None:
    """Print a ``--help`` text; a reader that stops early (``| head``) is not an error."""
    try:
        print(text, flush=True)
    except BrokenPipeError:
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
