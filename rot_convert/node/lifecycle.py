"""
The converter's lifecycle: its state, what a transition may fail with, the read-only lock.

The converter is a managed node (:class:`rclpy.lifecycle.LifecycleNode`); rclpy serves the
standard services (``~/change_state``, ``~/get_state``, ``~/get_available_states``,
``~/get_available_transitions``, ``~/get_transition_graph``) and rcl publishes
``~/transition_event``. rclpy has no lifecycle subscriptions or timers, and the node
publishes serialized bytes past rclpy's lifecycle publishers, so the node gates itself:

* :class:`LifecycleState`: the state the node is in, as the standard labels say it, set by
  the node's transition callbacks from what they return (the node reads it on every
  ``/diagnostics`` update, which never runs during a transition: one thread runs both);
* :class:`ReadOnlyLock`: the read-only parameters, changeable while the node is
  unconfigured (with ``ros2 param set``, each value checked alone; all of them together at
  configure) and read-only again once it is configured. That changes the descriptor rclpy
  keeps (an internal: verified on the rclpy of :mod:`rot_convert.node.executor`); where it
  cannot be relied on they stay read-only, and one WARN line says so;
* :func:`executor_for`: the executor the node spins in, ``single`` with one WARN line where
  the package's own cannot serve something the lifecycle made;
* :func:`guard_change_state`: a request for a transition the current state does not have
  is answered ``success: false`` (rclpy 7.1.6 raises out of the service callback instead,
  which would end the spin);
* :data:`FAILURES`: what a transition, or a message converted while active, is taken to
  fail with (the node then goes through error processing to unconfigured, in one line);
* :data:`ManagedNode`: the node's base class, rclpy's LifecycleNode; where
  ``rclpy.lifecycle`` cannot be imported (an rclpy that moved its C extension), a plain
  Node, :data:`UNMANAGED` says why, and the node configures and activates itself.

rclpy's state machine, the lifecycle services and ``~/transition_event`` exist with
``autostart: false``, the mode for a system that manages its nodes. With ``autostart: true``
the node runs the same transition callbacks on itself, without them, so its graph is that of
a plain node: it configures and activates itself at start-up and again
:data:`RESTART_AFTER` after an error.
"""

from typing import Any, Callable, Iterable, List, Optional

from lifecycle_msgs.srv import ChangeState
from rclpy.node import Node
from rot_convert.node.executor import rcl_error
from rot_convert.node.executor import unsupported
from rot_convert.node.executor import unverified

try:
    from rclpy.lifecycle import LifecycleNode as ManagedNode
    from rclpy.lifecycle import LifecycleNodeMixin
    from rclpy.lifecycle import TransitionCallbackReturn
except ImportError as missing:     # rclpy.lifecycle reaches into rclpy's C extension
    #: Why the node cannot be managed here (None: it is): it then runs as a plain node.
    UNMANAGED: Optional[str] = f'rclpy.lifecycle cannot be imported ({missing})'
    ManagedNode = Node
    LifecycleNodeMixin = None
    SUCCESS: Any = 'success'
    FAILURE: Any = 'failure'
    ERROR: Any = 'error'
else:
    UNMANAGED = None
    SUCCESS = TransitionCallbackReturn.SUCCESS
    FAILURE = TransitionCallbackReturn.FAILURE
    ERROR = TransitionCallbackReturn.ERROR

#: The primary states, by the labels of lifecycle_msgs/msg/State.
UNCONFIGURED = 'unconfigured'
INACTIVE = 'inactive'
ACTIVE = 'active'
FINALIZED = 'finalized'

#: The read-only parameters that stay fixed for the life of the process: ``inputs`` (which
#: parameters the node has), ``executor`` (the loop it spins in) and ``autostart``.
FIXED_FOR_LIFE = ('inputs', 'executor', 'autostart')

#: The errors a transition callback, or converting a message while active, is taken to fail
#: with: rcl's (RCLError, InvalidHandle are RuntimeErrors) and those of a mistake in the code.
FAILURES = (RuntimeError, ValueError, TypeError, LookupError, AttributeError,
            ArithmeticError, OSError)

#: The rclpy internal :class:`ReadOnlyLock` relies on: ``describe_parameter`` returns the
#: descriptor the node keeps, so that changing its ``read_only`` changes what rclpy checks.
DESCRIPTOR_INTERNALS = ('Node.describe_parameter',)

#: Seconds the node keeps spinning once finalized (the shutdown request answered, the
#: transition event sent) before the process exits.
FINALIZED_LINGER = 0.5

#: Seconds after error processing until a node with ``autostart`` configures and activates
#: itself again (nothing else can: it has no lifecycle services).
RESTART_AFTER = 1.0


class LifecycleState:
    """The node's primary state; ``active`` is what its input callbacks read."""

    __slots__ = ('label',)

    def __init__(self) -> None:
        self.label = UNCONFIGURED

    @property
    def active(self) -> bool:
        """Return True in the active state."""
        return self.label == ACTIVE

    @property
    def configured(self) -> bool:
        """Return True in the inactive and the active states (the node has its topics)."""
        return self.label in (INACTIVE, ACTIVE)


class ReadOnlyLock:
    """
    Make read-only parameters changeable while unconfigured, read-only when configured.

    ``names`` returns the parameters concerned (those declared read-only but
    :data:`FIXED_FOR_LIFE`); ``warn`` logs the one WARN line where the lock cannot work.
    """

    def __init__(self, node: Any, names: Callable[[], Iterable[str]],
                 warn: Callable[[str], None]) -> None:
        self._node = node
        self._names = names
        self._warn = warn
        self._reason: Optional[str] = None
        self._checked = False
        self.unlocked: List[str] = []

    def unlock(self) -> None:
        """Let the read-only parameters be set (the node is unconfigured)."""
        if not self._checked:
            self._checked = True
            self._reason = unverified(DESCRIPTOR_INTERNALS)
        if self._reason is None:
            self.unlocked = list(self._names())
            self._set(self.unlocked, False)
            if any(self._node.describe_parameter(n).read_only for n in self.unlocked):
                self._reason = 'rclpy keeps copies of the parameter descriptors'
                self._set(self.unlocked, True)
                self.unlocked = []
        if self._reason is not None and self._warn is not None:
            self._warn(f'{self._reason}: the read-only parameters stay read-only when the '
                       'node is unconfigured; restart it to change them')
            self._warn = None       # said once

    def lock(self) -> None:
        """Make them read-only again (the node is being configured)."""
        self._set(self.unlocked, True)
        self.unlocked = []

    def _set(self, names: Iterable[str], read_only: bool) -> None:
        for name in names:
            self._node.describe_parameter(name).read_only = read_only


def executor_for(node: Any, kind: str) -> str:
    """
    Return the executor to spin the lifecycle node ``node`` in, ``kind`` if it can.

    The package's executor (``wait_set``) serves subscriptions, timers, services and QoS
    events; where the lifecycle made anything else (a client, a guard condition, another
    waitable: :func:`rot_convert.node.executor.unsupported`), the node spins in ``single``
    and one WARN line says why.
    """
    if kind != 'wait_set':
        return kind
    reason = unsupported(node)
    if reason is None:
        return kind
    node.get_logger().warning(
        f'{reason}: spinning in executor single (rclpy SingleThreadedExecutor) instead')
    return 'single'


def guard_change_state(node: Any, warn: Callable[[str], None]) -> bool:
    """
    Answer a request for a transition that is not available with ``success: false``.

    rcl refuses the transition (and logs a WARN line that names it and the state);
    rclpy 7.1.6 lets that RCLError out of the ``~/change_state`` callback, which would end
    the executor's spin. Return False, after one WARN line, if this rclpy has no such
    service among the node's.
    """
    failed = rcl_error()
    for service in node.services:
        if service.srv_type is ChangeState and service.srv_name.endswith('/change_state'):
            callback = service.callback

            def change_state(request: Any, response: Any, callback: Any = callback) -> Any:
                try:
                    return callback(request, response)
                except failed:
                    response.success = False
                    return response
            service.callback = change_state
            return True
    warn('rclpy has no ~/change_state among the services of a lifecycle node: a request for '
         'a transition the current state lacks may end the node')
    return False


def failure_text(error: BaseException) -> str:
    """Return an error as one line: its type and its message, line breaks joined."""
    text = ' '.join(str(error).split())
    return f'{type(error).__name__}: {text}' if text else type(error).__name__
