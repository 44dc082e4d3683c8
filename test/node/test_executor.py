"""
Test rot_convert.node.executor.WaitSetExecutor, the converter's default executor, in-process.

A converter in a private Context is spun by a WaitSetExecutor in the test thread; the test's
own node (publishers, collectors, a parameter client) is on a SingleThreadedExecutor, and
:class:`Alternating` spins the two in turn with short bounded waits. What the node relies on
from an executor: messages in and out, parameter services, timers, QoS events, a take per
wake bounded by count and time and served round-robin, entities created later, and an end
when the context shuts down.
"""

import subprocess
import sys
import threading
import time
from typing import Any, Callable, List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
import pytest
from rcl_interfaces.srv import GetParameters
import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.qos import DurabilityPolicy
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rot_convert.node.converter import ConverterNode
from rot_convert.node.executor import DRAIN_LIMIT
from rot_convert.node.executor import RARE_PERIOD
from rot_convert.node.executor import unsupported
from rot_convert.node.executor import WaitSetExecutor
from rot_convert.node.executor import WAKE_BUDGET
from support.ros import Harness

TIMEOUT = 10.0


#: Each choice of the ``executor`` parameter and the executor it names.
EXECUTOR_CLASSES = {'wait_set': WaitSetExecutor, 'single': SingleThreadedExecutor}


class Alternating:
    """The node under test on its executor, every other node on a SingleThreadedExecutor."""

    def __init__(self, context: Any, converter: Node, kind: str = 'wait_set') -> None:
        self.converter = EXECUTOR_CLASSES[kind](context=context)
        self.converter.add_node(converter)
        self.others = SingleThreadedExecutor(context=context)

    def add_node(self, node: Node) -> bool:
        return self.others.add_node(node)

    def spin_once(self, timeout_sec: Optional[float] = None) -> None:
        step = 0.01 if timeout_sec is None else max(0.0, min(timeout_sec, 0.01))
        self.converter.spin_once(timeout_sec=step)
        self.others.spin_once(timeout_sec=0.0)

    def shutdown(self) -> None:
        self.converter.shutdown()
        self.others.shutdown(timeout_sec=1.0)


@pytest.fixture
def make(ros_context: Any) -> Callable[..., Any]:
    """Return a factory of (converter, Alternating, Harness); everything is cleaned up."""
    made: List[Any] = []

    def build(**params: Any) -> Any:
        overrides = [Parameter('input_qos', value='reliable')]
        overrides += [Parameter(name, value=value) for name, value in params.items()]
        node = ConverterNode(context=ros_context, namespace='/ws', parameter_overrides=overrides)
        executor = Alternating(ros_context, node)
        harness = Harness(executor, ros_context, name='peer', timeout=TIMEOUT)
        made.append((node, executor, harness))
        return node, executor, harness

    yield build
    for node, executor, harness in made:
        executor.shutdown()
        harness.node.destroy_node()
        node.destroy_node()


def quaternion_msg(i: int) -> QuaternionStamped:
    msg = QuaternionStamped()
    msg.header.frame_id = f'f{i}'
    msg.header.stamp.sec = i
    msg.quaternion.w = 1.0
    return msg


def test_messages_in_outputs_out(make: Callable[..., Any]) -> None:
    node, _, harness = make()
    publisher = harness.publisher(QuaternionStamped, '/ws/input')
    quaternions = harness.collect(QuaternionStamped, '/ws/rot_convert/quaternion')
    eulers = harness.collect(Vector3Stamped, '/ws/rot_convert/euler')
    rotation_vectors = harness.collect(Vector3Stamped, '/ws/rot_convert/axis_angle')
    harness.wait_matched()
    for i in range(5):
        publisher.publish(quaternion_msg(i))
    assert harness.spin_until(lambda: min(
        len(quaternions), len(eulers), len(rotation_vectors)) >= 5)
    assert [m.header.frame_id for m in quaternions] == [f'f{i}' for i in range(5)]
    assert all(m.quaternion.w == 1.0 for m in quaternions)
    assert node.channel().counters.converted == 5


def test_a_callback_that_takes_the_message_info_gets_it(ros_context: Any) -> None:
    """As in rclpy: a two-argument callback gets the message and its info, raw or not."""
    node = rclpy.create_node('info', context=ros_context)
    got: List[Any] = []
    node.create_subscription(QuaternionStamped, '/info/q', lambda msg, info: got.append(
        (msg, info)), QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    node.create_subscription(QuaternionStamped, '/info/q', lambda data, info: got.append(
        (data, info)), QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE), raw=True)
    executor = Alternating(ros_context, node)
    harness = Harness(executor, ros_context, name='peer', timeout=TIMEOUT)
    try:
        publisher = harness.publisher(QuaternionStamped, '/info/q')
        assert harness.spin_until(lambda: publisher.get_subscription_count() == 2)
        before = time.time_ns()
        publisher.publish(quaternion_msg(7))
        assert harness.spin_until(lambda: len(got) == 2)
    finally:
        executor.shutdown()
        harness.node.destroy_node()
        node.destroy_node()
    kinds = sorted(type(message).__name__ for message, _ in got)
    assert kinds == ['QuaternionStamped', 'bytes']
    for _, info in got:
        assert before <= info['source_timestamp'] <= info['received_timestamp']


def test_parameter_services_answer(make: Callable[..., Any]) -> None:
    _, _, harness = make()
    client = AsyncParameterClient(harness.node, '/ws/rot_convert')
    assert harness.spin_until(lambda: client.services_are_ready())
    future = client.set_parameters([Parameter('euler_sequence', value='ZYX')])
    assert harness.spin_until(future.done)
    assert future.result().results[0].successful
    future = client.get_parameters(['euler_sequence', 'executor'])
    assert harness.spin_until(future.done)
    assert [v.string_value for v in future.result().values] == ['ZYX', 'wait_set']


def test_parameter_replies_while_messages_flow(make: Callable[..., Any]) -> None:
    """Services are in the wait set at least every RARE_PERIOD, however busy the input."""
    node, executor, harness = make(input_qos_depth=1000)
    publisher = harness.publisher(QuaternionStamped, '/ws/input', QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    client = harness.node.create_client(GetParameters, '/ws/rot_convert/get_parameters')
    harness.wait_matched()
    assert harness.spin_until(lambda: client.service_is_ready())
    latencies = []
    sent = 0
    for _ in range(5):
        future = client.call_async(GetParameters.Request(names=['input_type']))
        asked = time.monotonic()
        while not future.done() and time.monotonic() - asked < TIMEOUT:
            for _ in range(20):     # keep the input busy: 20 messages per round
                publisher.publish(quaternion_msg(sent))
                sent += 1
            executor.spin_once(timeout_sec=0.01)
        latencies.append(time.monotonic() - asked)
        assert future.done()
        assert future.result().values[0].string_value == 'quaternion'
    assert harness.spin_until(lambda: node.channel().counters.converted == sent)
    # The bound is loose on a shared machine; the point is that replies do not wait for
    # the input to go quiet (it never did).
    assert max(latencies) < RARE_PERIOD + 2.0, latencies


def test_diagnostics_timer_runs(make: Callable[..., Any]) -> None:
    _, _, harness = make(diagnostics_period=0.1)
    arrays = harness.collect(DiagnosticArray, '/diagnostics')
    harness.wait_matched()
    assert harness.spin_until(lambda: len(arrays) >= 3)
    assert any(s.name == '/ws/rot_convert: conversion' for a in arrays for s in a.status)


def test_qos_event_reaches_the_node(make: Callable[..., Any]) -> None:
    """A transient-local subscriber of a volatile output: offered incompatible QoS."""
    node, _, harness = make()
    harness.node.create_subscription(
        QuaternionStamped, '/ws/rot_convert/quaternion', lambda _: None,
        QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                   durability=DurabilityPolicy.TRANSIENT_LOCAL))
    assert harness.spin_until(lambda: node.channel().counters.qos_incompatible >= 1)


def test_one_wake_takes_at_most_the_drain_limit(make: Callable[..., Any]) -> None:
    node, executor, harness = make(input_qos_depth=1000)
    publisher = harness.publisher(QuaternionStamped, '/ws/input', QoSProfile(
        depth=1000, reliability=ReliabilityPolicy.RELIABLE))
    harness.wait_matched()
    count = DRAIN_LIMIT * 3
    for i in range(count):
        publisher.publish(quaternion_msg(i))
    # Let every sample reach the converter's history without the converter taking any.
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline and node.channel().subscription.get_publisher_count() == 0:
        executor.others.spin_once(timeout_sec=0.01)
    time.sleep(0.5)
    before = node.channel().counters.converted
    executor.converter.spin_once(timeout_sec=1.0)
    taken = node.channel().counters.converted - before
    assert 0 < taken <= DRAIN_LIMIT
    assert harness.spin_until(lambda: node.channel().counters.converted == count)


def test_one_wake_serves_every_input_with_a_bounded_drain(
        make: Callable[..., Any]) -> None:
    node, executor, harness = flood_and_steady(make, DRAIN_LIMIT * 3, 1)
    executor.converter.spin_once(timeout_sec=1.0)
    # The flooded input is served up to the drain limit, and the other in the same wake.
    assert 0 < node.channel('flood').counters.converted <= DRAIN_LIMIT
    assert node.channel('steady').counters.converted == 1
    assert harness.spin_until(lambda: node.channel('flood').counters.converted == 300)


def flood_and_steady(make: Callable[..., Any], flooded: int, steadied: int) -> Any:
    """Return a node with inputs flood and steady, ``flooded`` and ``steadied`` queued."""
    params = {'inputs': ['flood', 'steady'], 'flood.input_type': 'quaternion',
              'steady.input_type': 'quaternion', 'flood.input_qos_depth': 1000,
              'flood.input_qos': 'reliable', 'steady.input_qos': 'reliable'}
    node, executor, harness = make(**params)
    qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
    flood = harness.publisher(QuaternionStamped, '/ws/flood', qos)
    steady = harness.publisher(QuaternionStamped, '/ws/steady', qos)
    harness.wait_matched()
    for i in range(flooded):
        flood.publish(quaternion_msg(i))
    for i in range(steadied):
        steady.publish(quaternion_msg(i))
    time.sleep(0.5)     # every sample in the converter's histories, none taken yet
    return node, executor, harness


def wrap_callback(node: Any, executor: Alternating, name: str,
                  before: Callable[[], None]) -> None:
    """Run ``before`` ahead of each message of input ``name``; the executor gathers anew."""
    subscription = node.channel(name).subscription
    callback = subscription.callback

    def wrapped(data: Any) -> None:
        before()
        callback(data)

    subscription.callback = wrapped
    executor.converter.wake()       # its cached callbacks are stale


def test_inputs_are_served_round_robin(make: Callable[..., Any]) -> None:
    node, executor, harness = flood_and_steady(make, DRAIN_LIMIT * 3, 3)
    order: List[str] = []
    for name in ('flood', 'steady'):
        wrap_callback(node, executor, name, lambda name=name: order.append(name))
    deadline = time.monotonic() + TIMEOUT
    while node.channel('steady').counters.converted < 3 and time.monotonic() < deadline:
        executor.converter.spin_once(timeout_sec=1.0)
    # One message of each ready input in turn: the steady input waits for one flood
    # message, not for the flood's drain, whatever the wakes' bounds cut.
    assert order[:6] == ['flood', 'steady'] * 3, order[:10]
    assert harness.spin_until(lambda: node.channel('flood').counters.converted == 300)


def test_one_wake_spends_at_most_the_budget(make: Callable[..., Any]) -> None:
    node, executor, harness = flood_and_steady(make, DRAIN_LIMIT * 3, 0)
    step = 0.001

    def busy() -> None:         # the budget is CPU time: spend it, as a conversion does
        until = time.thread_time() + step
        while time.thread_time() < until:
            pass

    wrap_callback(node, executor, 'flood', busy)
    executor.converter.spin_once(timeout_sec=1.0)       # gathers anew, then one wake
    taken = node.channel('flood').counters.converted
    # Each message takes at least ``step`` of CPU: the wake ends on its budget, long before the
    # drain limit, after the message during which the budget ran out.
    assert 0 < taken <= int(WAKE_BUDGET / step) + 1 < DRAIN_LIMIT
    assert harness.spin_until(lambda: node.channel('flood').counters.converted == 300)


def test_entities_created_later_are_served(make: Callable[..., Any]) -> None:
    node, _, harness = make()
    ticks: List[int] = []
    node.create_timer(0.05, lambda: ticks.append(1))
    assert harness.spin_until(lambda: len(ticks) >= 3)


def run_python(code: str) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh Python of the venv, to its end, with a bound."""
    return subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)


@pytest.mark.parametrize('quiet', [False, True])
def test_an_executor_cut_short_in_its_init_says_nothing_at_exit(quiet: bool) -> None:
    # Ctrl-C handled inside an executor's __init__ (the signal came on another thread):
    # what is left of it is finalized. rclpy's finalizer then fails on attributes never
    # set; the node processes' hook drops exactly that, and nothing else.
    script = (
        'import gc, sys\n'
        'from rclpy.executors import SingleThreadedExecutor\n'
        'from rclpy.signals import SignalHandlerGuardCondition\n'
        'from rot_convert.node.runtime import quiet_half_built\n'
        f'if {quiet}:\n'
        '    sys.unraisablehook = quiet_half_built(sys.unraisablehook)\n'
        'half = object.__new__(SingleThreadedExecutor)\n'
        'guard = object.__new__(SignalHandlerGuardCondition)\n'
        'del half, guard\n'
        'gc.collect()\n'
        'class Other:\n'
        '    def __del__(self):\n'
        '        raise AttributeError("not rclpy")\n'
        'Other()\n'
        'gc.collect()\n')
    result = run_python(script)
    assert result.returncode == 0, result.stderr
    assert ('_sigint_gc' in result.stderr) is not quiet, result.stderr
    assert ('_GuardCondition__gc' in result.stderr) is not quiet, result.stderr
    assert 'not rclpy' in result.stderr       # any other finalizer's error is still shown


@pytest.mark.parametrize('kind', ['wait_set', 'single'])
def test_spin_on_a_context_shut_down_while_the_node_was_made(
        ros_context: Any, kind: str, capfd: pytest.CaptureFixture) -> None:
    # What Ctrl-C does at start-up: the signal shuts the context down before the executor
    # exists. spin returns, and no half-built executor prints "Exception ignored".
    import gc

    from rot_convert.node.runtime import spin

    node = ConverterNode(context=ros_context, namespace='/early')
    try:
        rclpy.try_shutdown(context=ros_context)
        spin(node, kind)
        gc.collect()
    finally:
        node.destroy_node()
    assert 'Exception ignored' not in capfd.readouterr().err


def test_shutdown_ends_spin(ros_context: Any) -> None:
    node = ConverterNode(context=ros_context, namespace='/end')
    executor = WaitSetExecutor(context=ros_context)
    executor.add_node(node)
    timer = threading.Timer(0.3, lambda: rclpy.try_shutdown(context=ros_context))
    timer.start()
    started = time.monotonic()
    try:
        with pytest.raises(ExternalShutdownException):
            executor.spin()
    finally:
        timer.join()
        executor.shutdown()
        node.destroy_node()
    assert time.monotonic() - started < 3.0


def test_unsupported_nodes_are_refused(ros_context: Any) -> None:
    node = rclpy.create_node('odd', context=ros_context)
    try:
        assert unsupported(node) is None
        node.create_subscription(QuaternionStamped, 'q', lambda msg, info: None, 1)
        assert unsupported(node) is None
        node.create_client(GetParameters, 'get')
        assert unsupported(node) == 'the node has service clients'
        executor = WaitSetExecutor(context=ros_context)
        with pytest.raises(ValueError, match='cannot spin odd: the node has service clients'):
            executor.add_node(node)
        executor.shutdown()
    finally:
        node.destroy_node()

    async def coroutine(_: Any) -> None:
        return None

    node = rclpy.create_node('coroutine', context=ros_context)
    try:
        node.create_subscription(QuaternionStamped, 'q', coroutine, 1)
        assert unsupported(node) == 'the callback of /q is a coroutine function'
    finally:
        node.destroy_node()


# --- entities destroyed and created while spinning ------------------------------------------

def test_every_executor_choice_is_covered() -> None:
    from rot_convert.node.params import EXECUTORS
    assert sorted(EXECUTOR_CLASSES) == sorted(EXECUTORS)


class InThread:
    """The node under test spun by the executor ``kind`` names, in a thread of its own."""

    def __init__(self, context: Any, node: Node, kind: str) -> None:
        self.executor = EXECUTOR_CLASSES[kind](context=context)
        self.executor.add_node(node)
        self.error: Optional[BaseException] = None
        self._stop = False
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while not self._stop:
                self.executor.spin_once(timeout_sec=0.05)
        except BaseException as error:      # reported by stop(), in the test's thread
            self.error = error

    def alive(self) -> bool:
        """Return True while the executor spins (it has raised nothing)."""
        return self._thread.is_alive()

    def stop(self) -> None:
        """Stop spinning (bounded); raise what the executor raised, if anything."""
        self._stop = True
        self._thread.join(TIMEOUT)
        assert not self._thread.is_alive(), 'the executor did not return from spin_once'
        self.executor.shutdown()
        if self.error is not None:
            raise self.error


def set_and_wait(harness: Harness, spinner: InThread, client: AsyncParameterClient,
                 parameters: List[Parameter], busy: Callable[[], None]) -> None:
    """Set ``parameters``, keeping the input busy, until the reply came (bounded)."""
    future = client.set_parameters(parameters)
    asked = time.monotonic()
    while not future.done() and time.monotonic() - asked < TIMEOUT and spinner.alive():
        busy()
        harness.executor.spin_once(timeout_sec=0.005)
    assert spinner.alive(), 'the executor raised'
    assert future.done(), f'no reply to {[p.name for p in parameters]} in {TIMEOUT} s'
    assert all(r.successful for r in future.result().results), future.result()


@pytest.mark.parametrize('kind', sorted(EXECUTOR_CLASSES))
def test_diagnostics_period_changes_while_messages_flow(
        ros_context: Any, ros_executor: Any, kind: str) -> None:
    """Each change re-times the /diagnostics timer; no message or reply is lost to it."""
    node = ConverterNode(context=ros_context, namespace='/dp', parameter_overrides=[
        Parameter('input_qos', value='reliable'), Parameter('input_qos_depth', value=5000),
        Parameter('diagnostics_period', value=0.02)])
    spinner = InThread(ros_context, node, kind)
    harness = Harness(ros_executor, ros_context, name='peer', timeout=TIMEOUT)
    try:
        publisher = harness.publisher(QuaternionStamped, '/dp/input', QoSProfile(
            depth=5000, reliability=ReliabilityPolicy.RELIABLE))
        arrays = harness.collect(DiagnosticArray, '/diagnostics')
        client = AsyncParameterClient(harness.node, '/dp/rot_convert')
        harness.wait_matched()
        assert harness.spin_until(lambda: client.services_are_ready())
        sent = 0

        def busy() -> None:
            nonlocal sent
            for _ in range(5):
                publisher.publish(quaternion_msg(sent))
                sent += 1

        for round_ in range(40):
            busy()
            period = (0.02, 0.05, 0.01, 0.5)[round_ % 4]
            set_and_wait(harness, spinner, client,
                         [Parameter('diagnostics_period', value=period)], busy)
            assert node._updater.period == period
        assert harness.spin_until(lambda: node.channel().counters.converted == sent), (
            node.channel().counters.converted, sent)
        # The last period is the one in force: an hour, then 20 ms.
        set_and_wait(harness, spinner, client,
                     [Parameter('diagnostics_period', value=3600.0)], lambda: None)
        answered = node.get_clock().now().nanoseconds
        harness.spin_until(lambda: False, 1.0)
        assert not [a for a in arrays if a.header.stamp.sec * 10**9 + a.header.stamp.nanosec
                    > answered]
        set_and_wait(harness, spinner, client,
                     [Parameter('diagnostics_period', value=0.02)], lambda: None)
        assert harness.spin_until(lambda: len(arrays) >= 3)
        assert spinner.alive(), 'the executor raised'
    finally:
        spinner.stop()
        node.destroy_node()


class Churn:
    """
    A node whose callbacks destroy and re-create its own entities, every kind of them.

    A timer re-creates itself and another timer on every tick and, every other tick, the
    subscription, a publisher with its QoS event handlers and the service. The
    subscription's callback destroys and re-creates the subscription being drained now and
    then, the service's callback the timers and the subscription. Every entity the executor
    held is so destroyed under it, inside the callback of another one or of itself.
    """

    def __init__(self, context: Any) -> None:
        self.node = rclpy.create_node('churn', context=context)
        self.ticks = 0
        self.received = 0
        self.answered = 0
        self.churning = True
        self.timer = self.node.create_timer(0.005, self.on_timer)
        self.other_timer = self.node.create_timer(0.005, lambda: None)
        self._make_subscription()
        self._make_publisher()
        self._make_service()

    def _make_subscription(self) -> None:
        self.subscription = self.node.create_subscription(
            QuaternionStamped, '/churn/in', self.on_message,
            QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE))

    def _make_publisher(self) -> None:
        from rclpy.event_handler import PublisherEventCallbacks
        self.publisher = self.node.create_publisher(
            QuaternionStamped, '/churn/out', 10,
            event_callbacks=PublisherEventCallbacks(incompatible_qos=lambda _: None))

    def _make_service(self) -> None:
        self.service = self.node.create_service(GetParameters, '/churn/get', self.on_request)

    def _remake_timers(self) -> None:
        node = self.node
        node.destroy_timer(self.timer)
        node.destroy_timer(self.other_timer)        # ready in the same wake, maybe
        self.timer = node.create_timer(0.005, self.on_timer)
        self.other_timer = node.create_timer(0.005, lambda: None)

    def on_timer(self) -> None:
        if not self.churning:
            return
        self.ticks += 1
        self._remake_timers()
        if self.ticks % 2 == 0:
            node = self.node
            node.destroy_subscription(self.subscription)
            self._make_subscription()
            node.destroy_publisher(self.publisher)
            self._make_publisher()
            node.destroy_service(self.service)
            self._make_service()

    def on_message(self, msg: QuaternionStamped) -> None:
        self.received += 1
        self.publisher.publish(msg)
        if self.received % 7 == 0:      # the subscription being drained goes away
            self.node.destroy_subscription(self.subscription)
            self._make_subscription()

    def on_request(self, request: Any, response: Any) -> Any:
        self.answered += 1
        self._remake_timers()
        self.node.destroy_subscription(self.subscription)
        self._make_subscription()
        return response


@pytest.mark.parametrize('kind', sorted(EXECUTOR_CLASSES))
def test_entities_changed_inside_callbacks(
        ros_context: Any, ros_executor: Any, kind: str) -> None:
    """Timers, subscriptions, publishers (QoS events) and services churn; all keep working."""
    churn = Churn(ros_context)
    spinner = InThread(ros_context, churn.node, kind)
    harness = Harness(ros_executor, ros_context, name='peer', timeout=TIMEOUT)
    try:
        publisher = harness.publisher(QuaternionStamped, '/churn/in', QoSProfile(
            depth=100, reliability=ReliabilityPolicy.RELIABLE))
        client = harness.node.create_client(GetParameters, '/churn/get')
        sent = 0
        requests = []
        deadline = time.monotonic() + 3 * TIMEOUT
        while (churn.ticks < 200 or churn.received < 50) and time.monotonic() < deadline \
                and spinner.alive():
            for _ in range(5):
                publisher.publish(quaternion_msg(sent))
                sent += 1
            if client.service_is_ready() and len(requests) < 20 and sent % 50 == 0:
                requests.append(client.call_async(GetParameters.Request()))
            harness.executor.spin_once(timeout_sec=0.005)
        assert spinner.alive(), 'the executor raised'
        assert churn.ticks >= 200 and churn.received >= 50, (churn.ticks, churn.received)
        # Still served after the churn (a request sent to a service that is destroyed before
        # it is taken is lost with it): a fresh request and fresh messages.
        churn.churning = False
        assert harness.spin_until(lambda: client.service_is_ready())
        future = client.call_async(GetParameters.Request())
        assert harness.spin_until(future.done)
        received = churn.received
        assert harness.repeat_until(lambda: publisher.publish(quaternion_msg(0)),
                                    lambda: churn.received > received)
        assert spinner.alive(), 'the executor raised'
    finally:
        spinner.stop()
        churn.node.destroy_node()


# --- an rclpy whose internals cannot be relied on ---------------------------------------------

@pytest.mark.parametrize('case', ['version', 'executor internal', 'publish_raw',
                                  'extension moved'])
def test_unverified_rclpy_falls_back(ros_context: Any, ros_executor: Any,
                                     monkeypatch: pytest.MonkeyPatch, capfd: Any,
                                     case: str) -> None:
    """One WARN line; then rclpy's SingleThreadedExecutor or Publisher.publish, converting."""
    import rot_convert.node.executor as executor_module
    import rot_convert.node.runtime as runtime

    if case == 'version':
        monkeypatch.setattr(executor_module, 'rclpy_version', lambda: '7.2.0')
    elif case == 'executor internal':
        monkeypatch.setattr(runtime, 'INTERNALS', (*runtime.INTERNALS, '_rclpy.WaitSet.gone'))
    elif case == 'publish_raw':
        monkeypatch.setattr(runtime, 'RAW_PUBLISH', ('_rclpy.Publisher.gone',))
    capfd.readouterr()
    with monkeypatch.context() as moved:
        if case == 'extension moved':   # an rclpy that keeps its C extension elsewhere
            moved.setitem(sys.modules, executor_module.EXTENSION_MODULE, None)
        node = ConverterNode(context=ros_context, namespace='/old', parameter_overrides=[
            Parameter('input_qos', value='reliable')])
    warnings = [line for line in capfd.readouterr().err.splitlines() if '[WARN]' in line]
    assert len(warnings) == 1, warnings
    if case == 'version':
        assert 'rclpy 7.2.0 is not the verified 7.1.6' in warnings[0]
    elif case == 'extension moved':
        assert ('rclpy has no rclpy.impl.implementation_singleton.rclpy_implementation: '
                in warnings[0]), warnings
    else:
        assert 'rclpy has no _rclpy.' in warnings[0] and '.gone' in warnings[0]
    assert ('publishing through Publisher.publish' in warnings[0]) == (case != 'executor '
                                                                       'internal')
    assert node._raw_publish == (case == 'executor internal')
    assert node.executor_kind == ('wait_set' if case == 'publish_raw' else 'single')
    spinner = InThread(ros_context, node, node.executor_kind)
    harness = Harness(ros_executor, ros_context, name='peer', timeout=TIMEOUT)
    try:
        publisher = harness.publisher(QuaternionStamped, '/old/input')
        quaternions = harness.collect(QuaternionStamped, '/old/rot_convert/quaternion')
        harness.wait_matched()
        for i in range(5):
            publisher.publish(quaternion_msg(i))
        assert harness.spin_until(lambda: len(quaternions) >= 5)
        assert [m.header.frame_id for m in quaternions] == [f'f{i}' for i in range(5)]
        assert all(m.quaternion.w == 1.0 for m in quaternions)
    finally:
        spinner.stop()
        node.destroy_node()


def test_modules_import_where_rclpy_moved_its_extension() -> None:
    """The private extension module is imported inside the guard, never at import time."""
    code = (
        'import sys\n'
        'import rclpy.node\n'     # rclpy itself has its extension
        'sys.modules["rclpy.impl.implementation_singleton"] = None\n'
        'import rot_convert.node.converter\n'
        'from rot_convert.node import executor, runtime\n'
        'print(executor.unverified())\n'
        'print(executor.unverified(executor.RAW_PUBLISH))\n'
        'print(runtime.RCLError is RuntimeError)\n')
    result = run_python(code)
    assert result.returncode == 0, result.stderr
    missing = 'rclpy has no rclpy.impl.implementation_singleton.rclpy_implementation'
    assert result.stdout.splitlines() == [missing, missing, 'True'], result.stdout


def test_rcl_error_is_rclpy_s() -> None:
    from rclpy.impl.implementation_singleton import rclpy_implementation

    from rot_convert.node.executor import rcl_error
    from rot_convert.node.runtime import RCLError
    assert rcl_error() is RCLError is rclpy_implementation.RCLError


def test_rclpy_version_is_the_installed_one() -> None:
    from importlib import metadata

    from rot_convert.node.executor import rclpy_version
    from rot_convert.node.executor import unverified
    assert rclpy_version() == metadata.version('ros-jazzy-rclpy')
    assert unverified() is None     # this environment is the verified one


# --- a destroy while a message is in flight ---------------------------------------------------

#: Bytes of the message in flight: large enough that one call lasts milliseconds.
IN_FLIGHT_BYTES = 20_000_000


def _in_flight_call(node: Any, entity: str) -> tuple:
    """Return (the call the node makes without ``with handle:``, the entity to destroy)."""
    from rclpy.serialization import serialize_message
    from std_msgs.msg import UInt8MultiArray

    payload = serialize_message(UInt8MultiArray(data=bytes(IN_FLIGHT_BYTES)))
    publisher = node.create_publisher(UInt8MultiArray, 'in_flight', 10)
    if entity == 'publisher':
        handle = publisher.handle
        return (lambda: handle.publish_raw(payload)), publisher
    subscription = node.create_subscription(UInt8MultiArray, 'in_flight', lambda _: None,
                                            10, raw=True)
    handle = subscription.handle

    def take() -> Any:
        """Take one message; publish one first, so that there is one to take."""
        deadline = time.monotonic() + TIMEOUT
        taken = None
        while taken is None and time.monotonic() < deadline:
            taken = handle.take_message(UInt8MultiArray, True)
        assert taken is not None and len(taken[0]) == len(payload), 'no message to take'
        return taken

    for _ in range(4):      # one for each take below (calibration, the one in flight)
        publisher.publish(payload)
    return take, subscription


@pytest.mark.parametrize('entity', ['publisher', 'subscription'])
def test_a_destroy_cannot_land_while_a_call_is_in_flight(ros_context: Any, entity: str) -> None:
    """
    ``publish_raw`` and ``take_message`` hold the GIL for the whole call: a destroy waits.

    The node calls both without rclpy's ``with handle:`` (BENCHMARKS.md has its cost), since
    no thread can destroy the entity while one runs; and an entity destroyed before a call
    makes that call raise RCLError, a clean error. This fails if an rclpy releases the GIL
    in either: the destroy would then start while the call runs.
    """
    from rot_convert.node.runtime import RCLError

    node = rclpy.create_node('in_flight', context=ros_context)
    try:
        call, target = _in_flight_call(node, entity)
        durations = []
        for _ in range(3):
            start = time.monotonic()
            call()
            durations.append(time.monotonic() - start)
        shortest = min(durations)
        assert shortest > 0.002, f'a call of {shortest * 1e3:.2f} ms is too short to tell'
        started = threading.Event()
        destroyed_at = []

        def destroy() -> None:
            started.wait(TIMEOUT)
            destroyed_at.append(time.monotonic())
            target.destroy()

        thread = threading.Thread(target=destroy)
        thread.start()
        start = time.monotonic()
        started.set()
        call()      # in flight when the other thread asks to destroy: it completes
        thread.join(TIMEOUT)
        assert destroyed_at, 'the destroying thread did not run'
        waited = destroyed_at[0] - start
        assert waited >= 0.5 * shortest, (
            f'the destroy started {waited * 1e3:.2f} ms into a call of at least '
            f'{shortest * 1e3:.2f} ms')
        with pytest.raises(RCLError, match='invalid'):
            call()
    finally:
        node.destroy_node()
