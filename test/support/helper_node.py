"""
The start every helper process of the tests shares: signals, rclpy, one node, a QoS profile.

The publishers and sinks that the process-level tests start end by themselves on SIGINT or
SIGTERM and print their results first, so rclpy's own signal handlers are not installed.
The helper scripts of this directory import it as a sibling module (``from helper_node
import ...``) inside their ``main``: some of them are also imported by the tests as
``support.*`` modules, where ``helper_node`` is not a top-level name.
"""

import signal
from typing import Any, List, Tuple


def start_node(name: str) -> Tuple[Any, List[bool]]:
    """
    Initialise rclpy without its signal handlers and return ``(node, stop)``.

    SIGINT and SIGTERM append to ``stop``: a helper loops while it is empty.
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions

    stop: List[bool] = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(True))
    signal.signal(signal.SIGINT, lambda *_: stop.append(True))
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    return rclpy.create_node(name), stop


def qos(depth: int, reliable: bool = True, keep_all: bool = False) -> Any:
    """Return a volatile QoS profile of ``depth``: reliable or best effort, keep-last or all."""
    from rclpy.qos import HistoryPolicy
    from rclpy.qos import QoSProfile
    from rclpy.qos import ReliabilityPolicy

    return QoSProfile(
        depth=depth, history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT)
