"""
Test the converter's outputs as a node, and that it says node-wide things once.

Only what is published is advertised, also after ``outputs`` changes while the node spins
in its own executor.

A converter in a private Context: with several inputs driven without DDS (its parameter
callbacks and its ``/diagnostics`` update called directly), and a single-input one spun by
its :class:`WaitSetExecutor` in a thread while a peer node publishes to it and counts the
publishers of its topics.
"""

import threading
import time
from typing import Any, Dict, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rot_convert.node.converter import ConverterNode
from rot_convert.node.executor import WaitSetExecutor
from rot_convert.pipeline.names import NODE_SETTING_KEYS
from rot_convert.pipeline.names import SETTING_KEYS
from std_msgs.msg import Float64MultiArray
from support.ros import Harness
from support.ros import reliable_qos

TIMEOUT = 10.0


def statuses(node: ConverterNode) -> Dict[str, Dict[str, str]]:
    """Return the node's ``/diagnostics`` statuses of one update, as {name: {key: value}}."""
    captured: List[DiagnosticArray] = []
    node._updater._publisher.publish = captured.append
    node._updater.update()
    (array,) = captured
    return {s.name: {kv.key: kv.value for kv in s.values} for s in array.status}


def test_a_node_wide_change_is_logged_once(several: ConverterNode, capfd: Any) -> None:
    capfd.readouterr()
    (result,) = several.set_parameters([Parameter('diagnostics_period', value=2.5)])
    assert result.successful
    time.sleep(0.1)         # rcutils writes the log line from C
    err = capfd.readouterr().err
    assert err.count('parameter diagnostics_period changed from 1.0 to 2.5') == 1, err
    (result,) = several.set_parameters([Parameter('a.euler_sequence', value='ZYX')])
    time.sleep(0.1)
    assert capfd.readouterr().err.count('parameter a.euler_sequence changed') == 1


def test_security_is_said_once_in_the_summary_of_several_inputs(
        several: ConverterNode, ros_context: Any) -> None:
    found = statuses(several)
    for name in ('/several: a conversion', '/several: b conversion'):
        keys = [k for k in found[name] if k in SETTING_KEYS + NODE_SETTING_KEYS]
        assert keys == list(SETTING_KEYS), name
    assert found['/several: summary']['security'].startswith('off')
    one = ConverterNode('one', context=ros_context)
    try:
        (values,) = statuses(one).values()
        keys = [k for k in values if k in SETTING_KEYS + NODE_SETTING_KEYS]
        assert keys == list(SETTING_KEYS + NODE_SETTING_KEYS)
    finally:
        one.destroy_node()


class Spinning:
    """A node spun by its own WaitSetExecutor in a thread, until :meth:`stop`."""

    def __init__(self, context: Any, node: ConverterNode) -> None:
        self.executor = WaitSetExecutor(context=context)
        self.executor.add_node(node)
        self.error: Any = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            while not self._stop.is_set():
                self.executor.spin_once(timeout_sec=0.02)
        except BaseException as error:      # raised again in the test's thread by stop()
            self.error = error

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(TIMEOUT)
        assert not self._thread.is_alive(), 'the executor did not return'
        self.executor.shutdown()
        if self.error is not None:
            raise self.error


def test_outputs_changed_at_run_time_create_and_destroy_publishers(
        ros_context: Any, ros_executor: Any) -> None:
    node = ConverterNode(context=ros_context, namespace='/oc', parameter_overrides=[
        Parameter('input_qos', value='reliable'), Parameter('outputs', value=['euler'])])
    spinner = Spinning(ros_context, node)
    harness = Harness(ros_executor, ros_context, name='peer', timeout=TIMEOUT)
    try:
        graph = harness.node

        def advertised() -> Dict[str, int]:
            return {topic: graph.count_publishers(f'/oc/rot_convert/{topic}')
                    for topic in ('quaternion', 'euler', 'axis_angle', 'matrix',
                                  'singularity')}

        publisher = harness.publisher(QuaternionStamped, '/oc/input')
        euler = harness.collect(Vector3Stamped, '/oc/rot_convert/euler')
        matrix = harness.collect(Float64MultiArray, '/oc/rot_convert/matrix')
        quaternion = harness.collect(QuaternionStamped, '/oc/rot_convert/quaternion',
                                     reliable_qos())
        assert harness.spin_until(lambda: advertised() == {
            'quaternion': 0, 'euler': 1, 'axis_angle': 0, 'matrix': 0, 'singularity': 1})
        assert harness.spin_until(lambda: publisher.get_subscription_count() == 1)
        msg = QuaternionStamped()
        msg.quaternion.w = 1.0
        sent = 0

        def send_until(done: Any) -> bool:
            nonlocal sent
            deadline = time.monotonic() + TIMEOUT
            while time.monotonic() < deadline:
                msg.header.stamp.sec = sent
                publisher.publish(msg)
                sent += 1
                if harness.spin_until(done, 0.05):
                    return True
            return False

        client = AsyncParameterClient(graph, '/oc/rot_convert')
        assert harness.spin_until(client.services_are_ready)

        def set_outputs(outputs: List[str]) -> None:
            future = client.set_parameters([Parameter('outputs', value=outputs)])
            assert harness.spin_until(future.done)
            assert all(r.successful for r in future.result().results)

        assert send_until(lambda: len(euler) >= 3)
        # While messages flow: euler goes, matrix and quaternion come. The change comes
        # through the parameter service, as `ros2 param set`: in the executor's thread.
        set_outputs(['matrix', 'quaternion'])
        assert harness.spin_until(lambda: advertised() == {
            'quaternion': 1, 'euler': 0, 'axis_angle': 0, 'matrix': 1, 'singularity': 1})
        assert send_until(lambda: len(matrix) >= 3 and len(quaternion) >= 3)
        # And back: the executor serves the entities it gathered again.
        set_outputs(['euler'])
        assert harness.spin_until(lambda: advertised()['matrix'] == 0)
        before = len(euler)
        assert send_until(lambda: len(euler) >= before + 3)
        assert node.channel().counters.rejected_total == 0
    finally:
        spinner.stop()
        harness.node.destroy_node()
        node.destroy_node()
