"""
The converter's own single-threaded executor: one wait set, filled from cached handles.

rclpy's SingleThreadedExecutor rebuilds its wait set in Python on every wake (an
``ExitStack`` over every entity, a new ``rcl`` wait set, every QoS event added through its
``Waitable``), wraps each callback in a ``Task`` and wakes a second time when that task has
run. For a node whose work is one busy subscription that is most of the cost of a message:
about 0.3 ms of the converter's 0.5 ms at 1,000 msg/s on the project's machine.

:class:`WaitSetExecutor` keeps what the node relies on from it: one thread runs every
callback; the input is taken from the middleware's history, so that a node offered more than
it converts keeps a bounded backlog (the history's depth) and its parameter services keep
answering; SIGINT, SIGTERM and a shut-down context end the spin. Per wake it spends only what
the wait itself needs:

* one ``rcl`` wait set, sized once for the node's subscriptions, timers, services and QoS
  events, refilled before each wait from handles gathered when the executor was made;
* a ready subscription is drained: up to :data:`DRAIN_LIMIT` messages (at most its history
  depth) per wake, each passed straight to the callback;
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

It serves nodes made of subscriptions whose callbacks take the message only, timers,
services and QoS event handlers, all with plain (not ``async``) callbacks: what
:func:`unsupported` checks. Entities created after the executor are picked up within
:data:`RARE_PERIOD`.
"""

import inspect
import time
from typing import Any, Optional, Tuple

from rclpy.event_handler import EventHandler
from rclpy.exceptions import InvalidHandle
from rclpy.executors import ExternalShutdownException
from rclpy.guard_condition import GuardCondition
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerGuardCondition

#: Messages taken from one ready subscription per wake, at most (and at most its depth).
DRAIN_LIMIT = 100

#: Seconds between two wakes whose wait set holds the services and QoS events, at most.
RARE_PERIOD = 0.05

#: Seconds the services stay in every wake's wait set after a request was answered.
SERVICE_HOLD = 1.0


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
        callback = subscription.callback
        if not _is_plain(callback) or len(inspect.signature(callback).parameters) != 1:
            return f'the callback of {subscription.topic_name} is not a plain one-argument one'
    for entity in list(node.timers) + list(node.services):
        if not _is_plain(entity.callback):
            return 'a timer or service callback is a coroutine function'
    return None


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

    The interface is the part of rclpy's Executor that :func:`rot_convert.runtime.spin`
    uses (``add_node``, ``spin_once``, ``shutdown``) and ``spin``, which returns when the
    context shuts down.
    """

    def __init__(self, *, context: Any) -> None:
        self._context = context
        self._node: Optional[Node] = None
        self._wake = GuardCondition(None, None, context=context)
        self._sigint = SignalHandlerGuardCondition(context=context)
        self._rare_due = 0.0
        self._services_until = 0.0
        self._signature: Tuple[int, ...] = ()
        self._wait_set: Any = None
        context.on_shutdown(self.wake)

    def add_node(self, node: Node) -> bool:
        """Spin ``node``, which :func:`unsupported` must accept; return True."""
        if self._node is not None and self._node is not node:
            raise ValueError('WaitSetExecutor spins one node')
        reason = unsupported(node)
        if reason is not None:
            raise ValueError(f'WaitSetExecutor cannot spin {node.get_name()}: {reason}')
        self._node = node
        self._gather()
        return True

    def wake(self) -> None:
        """Wake the executor from its wait (rclpy calls this when the context shuts down)."""
        try:
            self._wake.trigger()
        except InvalidHandle:
            pass

    def shutdown(self, timeout_sec: Optional[float] = None) -> bool:
        """Release the wait set and the guard conditions; the node is left as it is."""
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
        """Cache the node's entities and size the wait set for them."""
        node = self._node
        self._subscriptions = [
            (sub.handle, sub.msg_type, sub.raw, sub.callback,
             max(1, min(DRAIN_LIMIT, sub.qos_profile.depth or DRAIN_LIMIT)))
            for sub in node.subscriptions]
        self._timers = list(node.timers)
        self._services = list(node.services)
        self._events = [waitable for waitable in node.waitables if waitable.callback]
        events = sum(waitable.get_num_entities().num_events for waitable in self._events)
        self._wait_set = _rclpy.WaitSet(
            len(self._subscriptions), 2, len(self._timers), 0, len(self._services), events,
            self._context.handle)
        self._signature = self._entity_signature()

    def spin(self) -> None:
        """Run callbacks until the context shuts down (then ExternalShutdownException)."""
        while True:
            self._spin(-1, once=False)

    def spin_once(self, timeout_sec: Optional[float] = None) -> None:
        """Wait up to ``timeout_sec`` (None: forever) and run what is ready."""
        self._spin(-1 if timeout_sec is None or timeout_sec < 0 else int(timeout_sec * 1e9),
                   once=True)

    def _spin(self, timeout_ns: int, once: bool) -> None:
        """
        Wake after wake, until ``once`` or the node's entities change; see the module docs.

        Everything the loop touches is bound to a local first: this is the per-message path.
        """
        if self._node is None:
            raise RuntimeError('WaitSetExecutor spins after add_node only')
        context_ok = self._context.ok
        monotonic = time.monotonic
        wait_set = self._wait_set
        clear = wait_set.clear_entities
        add_subscription = wait_set.add_subscription
        add_timer = wait_set.add_timer
        add_service = wait_set.add_service
        add_guard = wait_set.add_guard_condition
        wait = wait_set.wait
        is_ready = wait_set.is_ready
        subscriptions = [(sub[0].take_message,) + sub for sub in self._subscriptions]
        timers = [(timer, timer.handle) for timer in self._timers]
        services = self._services
        events = self._events
        guards = (self._wake.handle, self._sigint.handle)
        while True:
            now = monotonic()
            rare = now >= self._rare_due
            if rare:
                if self._entity_signature() != self._signature:
                    self._gather()
                    return          # the caller comes back with the new entities
                self._rare_due = now + RARE_PERIOD
                timeout = timeout_ns
            else:
                until_rare = int((self._rare_due - now) * 1e9) + 1
                timeout = until_rare if timeout_ns < 0 else min(timeout_ns, until_rare)
            with_services = rare or now < self._services_until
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
            wait(timeout)
            if not context_ok():
                raise ExternalShutdownException()
            for index, (timer, handle) in enumerate(timers):
                if is_ready('timer', index) and handle.is_timer_ready():
                    handle.call_timer()
                    timer.callback()
            for index, (take, _, msg_type, raw, callback, limit) in enumerate(subscriptions):
                if is_ready('subscription', index):
                    for _ in range(limit):
                        taken = take(msg_type, raw)
                        if taken is None:
                            break
                        callback(taken[0])
            if with_services:
                for index, service in enumerate(services):
                    if is_ready('service', index):
                        _run_service(service)
                        self._services_until = monotonic() + SERVICE_HOLD
            if rare:
                for waitable in events:
                    if waitable.is_ready(wait_set):
                        _run(waitable.execute(waitable.take_data()))
            if once:
                return


def _run_service(service: Any) -> None:
    """Take one request of a ready service, call its callback and send the response."""
    taken = service.handle.service_take_request(service.srv_type.Request)
    if taken is None:
        return
    request, header = taken
    if header is None:
        return
    service.send_response(service.callback(request, service.srv_type.Response()), header)
