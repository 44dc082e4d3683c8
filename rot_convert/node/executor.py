"""
The converter's own single-threaded executor: one wait set, filled from cached handles.

rclpy's SingleThreadedExecutor rebuilds its wait set in Python on every wake (an
``ExitStack`` over every entity, a new ``rcl`` wait set, every QoS event added through its
``Waitable``), wraps each callback in a ``Task`` and wakes a second time when that task has
run. For a node whose work is one busy subscription that is most of the cost of a message
(BENCHMARKS.md has the figures).

:class:`WaitSetExecutor` keeps what the node relies on from it: one thread runs every
callback; the input is taken from the middleware's history, so that a node offered more than
it converts keeps a bounded backlog (the history's depth) and its parameter services keep
answering; SIGINT, SIGTERM and a shut-down context end the spin. Per wake it spends only what
the wait itself needs:

* one ``rcl`` wait set, sized for the node's subscriptions, timers, services and QoS
  events, refilled before each wait from handles gathered when the entities last changed;
* the subscriptions ready at the wait are served in turn, one message each a round, each
  passed straight to the callback, until each is empty or has given :data:`DRAIN_LIMIT`
  messages (at most its depth), or the wake has spent :data:`WAKE_BUDGET` seconds of CPU
  time on them (the thread's own time: a node the scheduler preempts, on a shared machine or
  at a low priority, still takes a full budget of messages a wake, so that its per-wake
  overhead does not grow as its share of the CPU falls).
  An input flooded past what the node converts therefore delays a message of another input
  that was ready at the wait by one message of its own, and one that arrived during the
  wake by the rest of that wake, at most the budget: it never starves the others, and the
  delay does not grow with the flood's share of the drain;
* timers, services (the parameter services) and QoS events are run as rclpy's executor runs
  them: ``call_timer`` then the callback; take the request, call back, send the response;
  take the event, call back;
* services and QoS events (incompatible QoS, messages lost) are rare, and waiting on them
  costs more than the rest of a wake together (seven parameter services and seventeen QoS
  events in the converter), so they are in the wait set of a wake at least
  :data:`RARE_PERIOD` after the last wake that had them, and of every wake of an idle node.
  Once a request has been answered, the services are in every wake for
  :data:`SERVICE_HOLD` seconds: a client that asks once usually asks again (``ros2 param``,
  a tuning tool). A request or an event is therefore handled at worst ``RARE_PERIOD`` late,
  and never lost: both wait in the middleware until they are taken.

Entities are created and destroyed while the node spins (a callback may do either, as a
parameter change may re-create a timer). The executor is the node's ``executor``, so every
``create_*`` and ``destroy_*`` of the node wakes it and marks its handles stale: it stops
the wake at once, after the callback that made the change, gathers the node's entities
again (those still valid) and goes on. An entity destroyed by its own ``destroy()``, past
the node, is found when the wait set is next filled, and dropped the same way.

It serves nodes made of subscriptions (whose callbacks take the message, or the message and
its info, as rclpy decides from the callback's signature), timers,
services and QoS event handlers, all with plain (not ``async``) callbacks: what
:func:`unsupported` checks. It calls internals of rclpy (:data:`INTERNALS`) verified on
rclpy :data:`VERIFIED_RCLPY`; :func:`unverified` says when this rclpy may differ, and the
node then spins in rclpy's SingleThreadedExecutor instead.
"""

import importlib
import inspect
import os
from pathlib import Path
import re
import time
from typing import Any, List, Optional, Sequence, Tuple

import rclpy
from rclpy.event_handler import EventHandler
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException
from rclpy.guard_condition import GuardCondition
from rclpy.node import Node
import rclpy.signals

#: Messages taken from one ready subscription per wake, at most (and at most its depth).
DRAIN_LIMIT = 100

#: CPU seconds a wake spends taking messages, at most (plus the callback running when it ends).
WAKE_BUDGET = 0.005

#: Seconds between two wakes whose wait set holds the services and QoS events, at most.
RARE_PERIOD = 0.05

#: Seconds the services stay in every wake's wait set after a request was answered.
SERVICE_HOLD = 1.0

#: The rclpy release whose internals this module (and the converter's raw publish) use.
VERIFIED_RCLPY = '7.1.6'

#: The internals of rclpy that :class:`WaitSetExecutor` calls: ``_rclpy`` is rclpy's C
#: extension (:func:`rclpy_extension`); ``Node._wake_executor`` is how a node tells its
#: executor of a new or destroyed entity.
INTERNALS = (
    '_rclpy.WaitSet.clear_entities', '_rclpy.WaitSet.add_subscription',
    '_rclpy.WaitSet.add_timer', '_rclpy.WaitSet.add_service',
    '_rclpy.WaitSet.add_guard_condition', '_rclpy.WaitSet.add_event', '_rclpy.WaitSet.wait',
    '_rclpy.WaitSet.is_ready', '_rclpy.Subscription.take_message',
    '_rclpy.Timer.is_timer_ready', '_rclpy.Timer.call_timer',
    '_rclpy.Service.service_take_request', 'signals.SignalHandlerGuardCondition',
    'Node._wake_executor')

#: The internal the converter publishes its serialized outputs with.
RAW_PUBLISH = ('_rclpy.Publisher.publish_raw',)

#: Where rclpy 7.1.6 keeps its C extension: an internal module, imported only when asked for.
EXTENSION_MODULE = 'rclpy.impl.implementation_singleton'


def rclpy_extension() -> Any:
    """
    Return rclpy's C extension (``rclpy_implementation``), or None if this rclpy moved it.

    The import is an internal of rclpy; a release that moves it makes :func:`unverified`
    say so, and the node falls back to rclpy's public API instead of failing at import.
    """
    try:
        module = importlib.import_module(EXTENSION_MODULE)
    except ImportError:
        return None
    return getattr(module, 'rclpy_implementation', None)


def rcl_error() -> type:
    """
    Return rclpy's ``RCLError``, what rcl failures raise, to catch them by.

    Where the extension cannot be found (:func:`rclpy_extension`), its base class
    RuntimeError: the same errors are caught, and a few more.
    """
    error = getattr(rclpy_extension(), 'RCLError', None)
    return error if isinstance(error, type) and issubclass(error, Exception) else RuntimeError


def rclpy_version() -> Optional[str]:
    """
    Return the installed rclpy release, or None if it cannot be told.

    The PyPI wheels are told by the name of their ``dist-info`` directory beside the
    ``rclpy`` package (what ``importlib.metadata`` reads, without its imports at every
    start-up); a ROS distribution by the ``package.xml`` of rclpy in ``AMENT_PREFIX_PATH``.
    """
    site = Path(rclpy.__file__).resolve().parent.parent
    for distribution in ('ros_jazzy_rclpy', 'rclpy'):
        for found in sorted(site.glob(f'{distribution}-*.dist-info')):
            return found.name[len(distribution) + 1:-len('.dist-info')]
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        package = Path(prefix) / 'share' / 'rclpy' / 'package.xml'
        if prefix and package.is_file():
            match = re.search(r'<version>\s*([^<\s]+)\s*</version>', package.read_text())
            return match.group(1) if match else None
    return None


def unverified(internals: Sequence[str] = INTERNALS) -> Optional[str]:
    """
    Return why ``internals`` may not behave as verified here, or None if they will.

    They were verified on rclpy :data:`VERIFIED_RCLPY`: another release (or one whose
    version cannot be told) may change them without notice, and one may be missing.
    """
    version = rclpy_version()
    if version != VERIFIED_RCLPY:
        return (f'rclpy {version or "of unknown version"} is not the verified '
                f'{VERIFIED_RCLPY}')
    roots = {'_rclpy': rclpy_extension(), 'signals': rclpy.signals, 'Node': Node}
    for dotted in internals:
        root, *path = dotted.split('.')
        found: Any = roots[root]
        if found is None:
            return f'rclpy has no {EXTENSION_MODULE}.rclpy_implementation'
        for name in path:
            found = getattr(found, name, None)
            if found is None:
                return f'rclpy has no {dotted}'
    return None


def _is_plain(callback: Any) -> bool:
    """Return True if ``callback`` is an ordinary function, not a coroutine function."""
    return callable(callback) and not inspect.iscoroutinefunction(callback)


def unsupported(node: Node) -> Optional[str]:
    """Return why :class:`WaitSetExecutor` cannot spin ``node``, or None if it can."""
    if list(node.clients):
        return 'the node has service clients'
    if list(node.guards):
        return 'the node has guard conditions'
    for waitable in node.waitables:
        if not isinstance(waitable, EventHandler):
            return f'the node has a waitable of type {type(waitable).__name__}'
        if not _is_plain(waitable.callback):
            return 'a QoS event callback is a coroutine function'
    for subscription in node.subscriptions:
        if not _is_plain(subscription.callback):
            return f'the callback of {subscription.topic_name} is a coroutine function'
    for entity in list(node.timers) + list(node.services):
        if not _is_plain(entity.callback):
            return 'a timer or service callback is a coroutine function'
    return None


def _with_info(subscription: Any) -> bool:
    """
    Return True if the callback of ``subscription`` takes the message and its info.

    rclpy's rule: a callback that accepts one argument gets the message only.
    """
    try:
        inspect.signature(subscription.callback).bind(object())
    except TypeError:
        return True
    return False


def _valid(handle: Any) -> bool:
    """Return False if ``handle`` (or a QoS event handler's event) was destroyed."""
    try:
        with handle:
            return True
    except InvalidHandle:
        return False


def _alive(entity: Any) -> bool:
    """Return False if ``entity`` (or, for a QoS event handler, its event) was destroyed."""
    return _valid(entity if isinstance(entity, EventHandler) else entity.handle)


def _run(coroutine: Any) -> None:
    """Run a coroutine that never suspends (a Waitable's execute of a plain callback)."""
    try:
        coroutine.send(None)
    except StopIteration:
        return
    coroutine.close()
    raise RuntimeError('a QoS event callback suspended; WaitSetExecutor runs plain ones only')


class WaitSetExecutor:
    """
    Spin one node in the calling thread with one reused wait set (see the module docstring).

    The interface is the part of rclpy's Executor that :func:`rot_convert.node.runtime.spin`
    and the node use (``add_node``, ``remove_node``, ``wake``, ``spin_once``, ``shutdown``)
    and ``spin``, which returns when the context shuts down.
    """

    def __init__(self, *, context: Any) -> None:
        self._rclpy = rclpy_extension()     # present: unverified() said so before spinning
        self._context = context
        self._node: Optional[Node] = None
        self._wake = GuardCondition(None, None, context=context)
        self._sigint = rclpy.signals.SignalHandlerGuardCondition(context=context)
        self._rare_due = 0.0
        self._services_until = 0.0
        self._signature: Tuple[int, ...] = ()
        self._wait_set: Any = None
        self._stale = True
        context.on_shutdown(self.wake)

    def add_node(self, node: Node) -> bool:
        """
        Spin ``node``, which :func:`unsupported` must accept; return False if it was added.

        The executor becomes the node's ``executor``: the node then wakes it on every entity
        it creates or destroys.
        """
        if self._node is node:
            return False
        if self._node is not None:
            raise ValueError('WaitSetExecutor spins one node')
        reason = unsupported(node)
        if reason is not None:
            raise ValueError(f'WaitSetExecutor cannot spin {node.get_name()}: {reason}')
        self._node = node
        self._gather()
        node.executor = self        # calls add_node again, which returns False
        return True

    def remove_node(self, node: Node) -> None:
        """Stop spinning ``node`` (rclpy calls this when the node moves to another executor)."""
        if self._node is node:
            self._node = None
            self._wait_set = None

    def wake(self) -> None:
        """
        Wake the executor from its wait, its handles stale.

        The node calls this for each entity it creates or destroys, rclpy when the context
        shuts down.
        """
        self._stale = True
        try:
            self._wake.trigger()
        except InvalidHandle:
            pass

    def shutdown(self, timeout_sec: Optional[float] = None) -> bool:
        """Release the wait set and the guard conditions; detach from the node."""
        node = self._node
        if node is not None and node.executor is self:
            node.executor = None        # calls remove_node
        self._node = None
        self._wait_set = None
        for condition in (self._sigint, self._wake):
            try:
                condition.destroy()
            except (InvalidHandle, ValueError):
                pass
        return True

    def _entity_signature(self) -> Tuple[int, ...]:
        node = self._node
        return tuple(id(entity) for group in (
            node.subscriptions, node.timers, node.services, node.waitables) for entity in group)

    def _gather(self) -> None:
        """Cache the node's valid entities and size the wait set for them."""
        self._stale = False         # first: a change while gathering makes them stale again
        node = self._node
        self._subscriptions = [
            (sub.handle.take_message, sub.handle, sub.msg_type, sub.raw, sub.callback,
             max(1, min(DRAIN_LIMIT, sub.qos_profile.depth or DRAIN_LIMIT)), _with_info(sub))
            for sub in node.subscriptions if _alive(sub)]
        self._timers = [timer for timer in node.timers if _alive(timer)]
        self._services = [service for service in node.services if _alive(service)]
        self._events = [waitable for waitable in node.waitables
                        if waitable.callback and _alive(waitable)]
        events = sum(waitable.get_num_entities().num_events for waitable in self._events)
        self._wait_set = self._rclpy.WaitSet(
            len(self._subscriptions), 2, len(self._timers), 0, len(self._services), events,
            self._context.handle)
        self._signature = self._entity_signature()

    def _gathered(self) -> List[Any]:
        """Return the handles (and QoS event handlers) gathered last."""
        return ([sub[1] for sub in self._subscriptions] + [t.handle for t in self._timers]
                + [s.handle for s in self._services] + list(self._events))

    def spin(self) -> None:
        """Run callbacks until the context shuts down (then ExternalShutdownException)."""
        while True:
            self._spin(-1, once=False)

    def spin_once(self, timeout_sec: Optional[float] = None) -> None:
        """Wait up to ``timeout_sec`` (None: forever) and run what is ready."""
        self._spin(-1 if timeout_sec is None or timeout_sec < 0 else int(timeout_sec * 1e9),
                   once=True)

    def _spin(self, timeout_ns: int, once: bool) -> None:
        """Wake after wake (one if ``once``), gathering the entities again when stale."""
        if self._node is None:
            raise RuntimeError('WaitSetExecutor spins after add_node only')
        while not self._wakes(timeout_ns, once):
            if self._node is None:
                return
            self._gather()

    def _wakes(self, timeout_ns: int, once: bool) -> bool:
        """
        Wake after wake; return True after one if ``once``, False when the handles are stale.

        A callback that creates or destroys an entity makes them stale (:meth:`wake`): what
        else the wake found ready is left in the middleware for the next one. Everything
        the loop touches is bound to a local first: this is the per-message path.
        """
        context_ok = self._context.ok
        monotonic = time.monotonic
        thread_time = time.thread_time
        wait_set = self._wait_set
        clear = wait_set.clear_entities
        add_subscription = wait_set.add_subscription
        add_timer = wait_set.add_timer
        add_service = wait_set.add_service
        add_guard = wait_set.add_guard_condition
        wait = wait_set.wait
        is_ready = wait_set.is_ready
        subscriptions = self._subscriptions
        drain = self._drain
        timers = [(timer, timer.handle) for timer in self._timers]
        services = self._services
        events = self._events
        guards = (self._wake.handle, self._sigint.handle)
        rcl_failure = self._rclpy.RCLError
        while True:
            if self._stale:
                return False
            now = monotonic()
            rare = now >= self._rare_due
            if rare:
                if self._entity_signature() != self._signature:
                    return False
                self._rare_due = now + RARE_PERIOD
                timeout = timeout_ns
            else:
                until_rare = int((self._rare_due - now) * 1e9) + 1
                timeout = until_rare if timeout_ns < 0 else min(timeout_ns, until_rare)
            with_services = rare or now < self._services_until
            try:
                clear()
                for sub in subscriptions:
                    add_subscription(sub[1])
                for _, handle in timers:
                    add_timer(handle)
                add_guard(guards[0])
                add_guard(guards[1])
                if with_services:
                    for service in services:
                        add_service(service.handle)
                if rare:
                    for waitable in events:
                        waitable.add_to_wait_set(wait_set)
            except (InvalidHandle, rcl_failure):
                # An entity destroyed past the node (its own destroy()): gather again.
                if all(_valid(handle) for handle in self._gathered()):
                    raise
                return False
            wait(timeout)
            if not context_ok():
                raise ExternalShutdownException()
            for index, (timer, handle) in enumerate(timers):
                if is_ready('timer', index) and handle.is_timer_ready():
                    handle.call_timer()
                    timer.callback()
                    if self._stale:
                        return False
            ready = [[sub[0], sub[2], sub[3], sub[4], sub[5], sub[6]]
                     for index, sub in enumerate(subscriptions)
                     if is_ready('subscription', index)]
            if ready and not drain(ready, thread_time() + WAKE_BUDGET):
                return False
            if with_services:
                for index, service in enumerate(services):
                    if is_ready('service', index):
                        _run_service(service)
                        self._services_until = monotonic() + SERVICE_HOLD
                        if self._stale:
                            return False
            if rare:
                for waitable in events:
                    if waitable.is_ready(wait_set):
                        _run(waitable.execute(waitable.take_data()))
                        if self._stale:
                            return False
            if once:
                return True

    def _drain(self, ready: List[List[Any]], deadline: float) -> bool:
        """
        Serve the ``ready`` subscriptions round-robin; return False if the handles went stale.

        Each entry is ``[take, msg_type, raw, callback, left, with_info]``, ``left`` the
        messages it may still give in this wake, ``with_info`` True if the callback also takes
        the message info. A round takes one message of each entry in turn; an entry
        that is empty or has given its share leaves; the rounds end when none is left or
        when ``deadline`` (``time.thread_time``) has passed. What is not taken waits in the
        middleware for the next wake.
        """
        thread_time = time.thread_time
        while ready:
            left_one = False
            for entry in ready:
                take, msg_type, raw, callback, _, with_info = entry
                # Without rclpy's `with handle:`: the take holds the GIL throughout, so no
                # thread destroys the subscription during it (BENCHMARKS.md, test_executor).
                taken = take(msg_type, raw)
                if taken is None:
                    entry[4] = 0
                    left_one = True
                    continue
                if with_info:
                    callback(taken[0], taken[1])
                else:
                    callback(taken[0])
                if self._stale:
                    return False
                entry[4] -= 1
                left_one = left_one or not entry[4]
            if thread_time() >= deadline:
                return True
            if left_one:
                ready = [entry for entry in ready if entry[4]]
        return True


def _run_service(service: Any) -> None:
    """Take one request of a ready service, call its callback and send the response."""
    taken = service.handle.service_take_request(service.srv_type.Request)
    if taken is None:
        return
    request, header = taken
    if header is None:
        return
    response = service.callback(request, service.srv_type.Response())
    try:
        service.send_response(response, header)
    except InvalidHandle:
        pass        # the callback destroyed its own service: nothing left to answer through
