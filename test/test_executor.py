"""
Test rot_convert.executor.WaitSetExecutor, the converter's default executor, in-process.

A converter in a private Context is spun by a WaitSetExecutor in the test thread; the test's
own node (publishers, collectors, a parameter client) is on a SingleThreadedExecutor, and
:class:`Alternating` spins the two in turn with short bounded waits. What the node relies on
from an executor: messages in and out, parameter services, timers, QoS events, a bounded
take per wake, entities created later, and an end when the context shuts down.
"""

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
from rot_convert.converter import ConverterNode
from rot_convert.executor import DRAIN_LIMIT
from rot_convert.executor import RARE_PERIOD
from rot_convert.executor import unsupported
from rot_convert.executor import WaitSetExecutor
from support.ros import Harness

TIMEOUT = 10.0


class Alternating:
    """The converter on a WaitSetExecutor, every other node on a SingleThreadedExecutor."""

    def __init__(self, context: Any, converter: ConverterNode) -> None:
        self.converter = WaitSetExecutor(context=context)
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
    assert node._counters.converted == 5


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
    assert harness.spin_until(lambda: node._counters.converted == sent)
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
    assert harness.spin_until(lambda: node._counters.qos_incompatible >= 1)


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
    while time.monotonic() < deadline and node._subscription.get_publisher_count() == 0:
        executor.others.spin_once(timeout_sec=0.01)
    time.sleep(0.5)
    before = node._counters.converted
    executor.converter.spin_once(timeout_sec=1.0)
    taken = node._counters.converted - before
    assert 0 < taken <= DRAIN_LIMIT
    assert harness.spin_until(lambda: node._counters.converted == count)


def test_entities_created_later_are_served(make: Callable[..., Any]) -> None:
    node, _, harness = make()
    ticks: List[int] = []
    node.create_timer(0.05, lambda: ticks.append(1))
    assert harness.spin_until(lambda: len(ticks) >= 3)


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
        assert 'not a plain one-argument one' in unsupported(node)
        executor = WaitSetExecutor(context=ros_context)
        with pytest.raises(ValueError, match='cannot spin odd'):
            executor.add_node(node)
        executor.shutdown()
    finally:
        node.destroy_node()
    node = rclpy.create_node('client', context=ros_context)
    try:
        node.create_client(GetParameters, 'get')
        assert unsupported(node) == 'the node has service clients'
    finally:
        node.destroy_node()

    async def coroutine(_: Any) -> None:
        return None

    node = rclpy.create_node('coroutine', context=ros_context)
    try:
        node.create_subscription(QuaternionStamped, 'q', coroutine, 1)
        assert 'not a plain one-argument one' in unsupported(node)
    finally:
        node.destroy_node()
