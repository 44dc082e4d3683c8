"""
Test :mod:`rot_convert.node.graph`: endpoints of another message type on the node's topics.

DDS never connects endpoints of different types, so a wrong ``input_type`` would be silent.
A converter in a private Context and a peer node in a second private Context on the same
domain (another participant, as another process would be: Fast DDS refuses two types on
one topic within a participant); the peer publishes another type on the converter's input
or subscribes with another type to an output, and the converter
says so as docs/node.md ("Wrong message type") tells the user: one WARN per endpoint type
in the log, and a WARN ``/diagnostics`` status with the keys ``input publisher type``,
``input expected type`` and ``input_type that fits`` (``subscriber type on <topic>`` and
``published type on <topic>`` for an output). Every wait is bounded.
"""

import time
from typing import Any, Callable, Dict, Iterator, List

from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry
import pytest
from rclpy.parameter import Parameter
from rot_convert.node.converter import ConverterNode
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.graph import PERIOD
from sensor_msgs.msg import Imu
from std_msgs.msg import String
from support.ros import spin_for
from support.ros import spin_until
from support.ros import wait_for

#: The bound of every wait for the graph to show an endpoint of the same Context.
TIMEOUT = 10.0
#: rcutils writes a log line from C: the time it is given to reach the captured stderr.
LOG_FLUSH = 0.1


@pytest.fixture
def converter(ros_context: Any, ros_executor: Any) -> Iterator[ConverterNode]:
    """Yield a quaternion converter on /input with the outputs quaternion and euler."""
    node = ConverterNode(context=ros_context, parameter_overrides=[
        Parameter('outputs', value=['quaternion', 'euler'])])
    ros_executor.add_node(node)     # the fixture destroys it
    yield node


@pytest.fixture
def peer(ros_domain: int, ros_context: Any) -> Iterator[Any]:
    """Yield a node in a second Context on the test's domain: another DDS participant."""
    import rclpy
    from rclpy.context import Context
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    context = Context()
    rclpy.init(context=context, domain_id=ros_domain,
               signal_handler_options=SignalHandlerOptions.NO)
    node = Node('peer', context=context)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def status_of(node: ConverterNode) -> TaskStatus:
    """Return the node's conversion status of now."""
    status = TaskStatus('/rot_convert: conversion')
    node.fill_diagnostics(status)
    return status


def values(status: TaskStatus) -> Dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


def checked_until(node: ConverterNode, found: Callable[[Any], bool]) -> bool:
    """Look at the graph as the node's timer does until ``found(mismatches)``, bounded."""
    watch = node.channel().graph

    def look() -> bool:
        watch.check()
        return found(watch.mismatches)
    return wait_for(look, TIMEOUT, 0.05)


def warnings(capfd: Any, text: str) -> List[str]:
    time.sleep(LOG_FLUSH)
    return [line for line in capfd.readouterr().err.splitlines() if text in line]


def test_a_publisher_of_another_type_on_the_input_is_reported(
        converter: ConverterNode, peer: Any, capfd: Any) -> None:
    assert not converter.channel().graph.mismatches
    assert 'input publisher type' not in values(status_of(converter))
    capfd.readouterr()
    peer.create_publisher(Imu, '/input', 10)
    assert checked_until(converter, bool)
    text = ('a publisher on /input sends sensor_msgs/msg/Imu, but input_type expects '
            'geometry_msgs/msg/QuaternionStamped; nothing is received from it; '
            'input_type imu would fit')
    assert converter.channel().graph.mismatches == {('/input', 'sensor_msgs/msg/Imu'): text}
    (line,) = warnings(capfd, 'sends sensor_msgs/msg/Imu')
    assert line.startswith('[WARN]') and line.endswith(text)
    converter.channel().graph.check()           # found again: not logged again
    assert warnings(capfd, 'sends sensor_msgs/msg/Imu') == []
    status = status_of(converter)
    assert status.level == 1 and text in status.message
    found = values(status)
    assert found['input publisher type'] == 'sensor_msgs/msg/Imu'
    assert found['input expected type'] == 'geometry_msgs/msg/QuaternionStamped'
    assert found['input_type that fits'] == 'imu'


@pytest.mark.parametrize('msg_type, type_name, fits', [
    (Odometry, 'nav_msgs/msg/Odometry', 'odometry'),
    (PoseStamped, 'geometry_msgs/msg/PoseStamped', 'pose'),
    (String, 'std_msgs/msg/String', 'none')])
def test_the_input_type_that_fits_is_named(converter: ConverterNode, peer: Any,
                                           msg_type: type, type_name: str, fits: str) -> None:
    peer.create_publisher(msg_type, '/input', 10)
    assert checked_until(converter, bool)
    (text,) = converter.channel().graph.mismatches.values()
    if fits == 'none':
        assert text.endswith('; no input_type of this node takes that type')
    else:
        assert text.endswith(f'; input_type {fits} would fit')
    found = values(status_of(converter))
    assert (found['input publisher type'], found['input_type that fits']) == (type_name, fits)


def test_a_subscriber_of_another_type_on_an_output_is_reported(
        converter: ConverterNode, peer: Any, capfd: Any) -> None:
    capfd.readouterr()
    peer.create_subscription(QuaternionStamped, '/rot_convert/euler', lambda m: None, 10)
    peer.create_subscription(Vector3Stamped, '/rot_convert/quaternion', lambda m: None, 10)
    assert checked_until(converter, lambda m: len(m) == 2)
    (euler,) = warnings(capfd, 'a subscriber of /rot_convert/euler')
    assert euler.startswith('[WARN]') and euler.endswith(
        'a subscriber of /rot_convert/euler expects geometry_msgs/msg/QuaternionStamped, but '
        'this node publishes geometry_msgs/msg/Vector3Stamped there; they never connect')
    status = status_of(converter)
    assert status.level == 1
    found = values(status)
    assert found['subscriber type on /rot_convert/euler'] == (
        'geometry_msgs/msg/QuaternionStamped')
    assert found['published type on /rot_convert/euler'] == 'geometry_msgs/msg/Vector3Stamped'
    assert found['subscriber type on /rot_convert/quaternion'] == (
        'geometry_msgs/msg/Vector3Stamped')
    assert 'input publisher type' not in found


def test_endpoints_of_the_right_type_are_not_reported_and_a_gone_one_clears(
        converter: ConverterNode, peer: Any, ros_context: Any, ros_executor: Any) -> None:
    from rclpy.node import Node
    right = Node('right', context=ros_context)
    ros_executor.add_node(right)                # the fixture destroys it
    right.create_publisher(QuaternionStamped, '/input', 10)
    right.create_subscription(Vector3Stamped, '/rot_convert/euler', lambda m: None, 10)
    assert wait_for(lambda: converter.count_subscribers('/rot_convert/euler') == 1, TIMEOUT)
    wrong = peer.create_publisher(Imu, '/input', 10)
    assert checked_until(converter, bool)
    assert list(converter.channel().graph.mismatches) == [('/input', 'sensor_msgs/msg/Imu')]
    peer.destroy_publisher(wrong)
    assert checked_until(converter, lambda m: not m)
    status = status_of(converter)
    assert 'input publisher type' not in values(status)
    assert status.level == 0


def test_outputs_no_longer_published_are_no_longer_watched(
        converter: ConverterNode, peer: Any) -> None:
    peer.create_subscription(QuaternionStamped, '/rot_convert/euler', lambda m: None, 10)
    assert checked_until(converter, bool)
    (result,) = converter.set_parameters([Parameter('outputs', value=['quaternion'])])
    assert result.successful
    converter.channel().graph.check()
    assert converter.channel().graph.mismatches == {}


def test_the_node_looks_by_itself_once_a_period_and_warns_once(
        converter: ConverterNode, peer: Any, ros_executor: Any, capfd: Any) -> None:
    capfd.readouterr()
    peer.create_publisher(Imu, '/input', 10)
    assert spin_until(ros_executor, lambda: bool(converter.channel().graph.mismatches),
                      TIMEOUT)
    spin_for(ros_executor, 2.5 * PERIOD)        # two more looks at the graph
    assert len(warnings(capfd, 'sends sensor_msgs/msg/Imu')) == 1
