"""
Test :mod:`rot_convert.node.lifecycle` and the converter's transitions, in a private Context.

The converter is built in the test's own rclpy Context and its transitions are triggered
as its ``~/change_state`` service would (``trigger_*``, or the service's callback), without
spinning: what each state creates, lets through and reports on ``/diagnostics``, the
read-only parameters while unconfigured, a bad value at configure, an error while active,
and the fallbacks where rclpy's internals cannot be relied on. The same transitions over
DDS, with the installed executable, are in ``test/integration/test_lifecycle_node.py``.
"""

import time
from typing import Any, Dict, Iterator, List

from geometry_msgs.msg import QuaternionStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
import pytest
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rot_convert.node import lifecycle
from rot_convert.node.converter import ConverterNode
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.lifecycle import executor_for
from rot_convert.node.lifecycle import failure_text
from rot_convert.node.lifecycle import SUCCESS

#: rcutils writes a log line from C: the time it is given to reach the captured stderr.
LOG_FLUSH = 0.1


def quaternion_bytes(sec: int = 0) -> bytes:
    msg = QuaternionStamped()
    msg.header.stamp.sec = sec
    msg.quaternion.w = 1.0
    return serialize_message(msg)


def status_of(node: ConverterNode, name: Any = None) -> Dict[str, str]:
    status = TaskStatus('s')
    node.fill_diagnostics(status, name)
    return {'message': status.message, 'level': str(status.level),
            **{kv.key: kv.value for kv in status.values}}


def published(node: ConverterNode) -> List[bytes]:
    """Make every publisher of the node's channels append its payload to the list returned."""
    sent: List[bytes] = []
    for channel in node.channels:
        channel._sends = {p: sent.append for p in channel.topics.publishers.values()}
    return sent


def err_lines(capfd: Any, text: str) -> List[str]:
    time.sleep(LOG_FLUSH)
    return [line for line in capfd.readouterr().err.splitlines() if text in line]


@pytest.fixture
def managed(ros_context: Any) -> Iterator[ConverterNode]:
    """Yield a converter started with autostart false, not spun."""
    node = ConverterNode('managed', context=ros_context, parameter_overrides=[
        Parameter('autostart', value=False)])
    try:
        yield node
    finally:
        node.destroy_node()


def test_autostart_configures_and_activates(ros_context: Any) -> None:
    node = ConverterNode('auto', context=ros_context)
    try:
        assert node.lifecycle.label == 'active'
        assert [c.active for c in node.channels] == [True]
        # Its graph is a plain node's: no lifecycle services (a manager starts it with
        # autostart false).
        assert not [s for s in node.services if 'change_state' in s.srv_name]
        assert not [t for t, _ in node.get_publisher_names_and_types_by_node('auto', '/')
                    if t.endswith('transition_event')]
        assert node.describe_parameter('input_type').read_only
        # Its status is a plain node's, but for the count of inactive drops.
        status = status_of(node)
        assert 'lifecycle state' not in status and status['dropped inactive'] == '0'
        sent = published(node)
        node.channel().on_raw(quaternion_bytes())
        assert len(sent) == 3
    finally:
        node.destroy_node()


def test_every_transition_and_its_effect(managed: ConverterNode, capfd: Any) -> None:
    node = managed
    assert node.lifecycle.label == 'unconfigured' and node.channels == []
    assert not any(s.topic_name == '/input' for s in node.subscriptions)
    status = status_of(node)
    assert status['message'] == 'unconfigured' and status['lifecycle state'] == 'unconfigured'

    assert node.trigger_configure() == SUCCESS
    assert node.lifecycle.label == 'inactive' and len(node.channels) == 1
    assert node.describe_parameter('input_type').read_only
    sent = published(node)
    for i in range(3):
        node.channel().on_raw(quaternion_bytes(i))
    assert sent == []
    status = status_of(node)
    assert status['dropped inactive'] == '3' and status['received'] == '0'
    assert status['message'] == 'inactive' and status['lifecycle state'] == 'inactive'

    assert node.trigger_activate() == SUCCESS
    node.channel().on_raw(quaternion_bytes())
    assert len(sent) == 3
    assert status_of(node)['lifecycle state'] == 'active'

    assert node.trigger_deactivate() == SUCCESS
    node.channel().on_raw(quaternion_bytes())
    assert len(sent) == 3 and status_of(node)['dropped inactive'] == '4'

    assert node.trigger_cleanup() == SUCCESS
    assert node.channels == [] and node.lifecycle.label == 'unconfigured'
    assert not any(s.topic_name == '/input' for s in node.subscriptions)
    assert [p.topic_name for p in node.publishers if 'managed' in p.topic_name] == []
    lines = err_lines(capfd, 'lifecycle state')
    assert [line.split(']: ')[1] for line in lines] == [
        'configured: lifecycle state inactive', 'activated: lifecycle state active',
        'deactivated: lifecycle state inactive', 'cleaned up: lifecycle state unconfigured']


def test_cleanup_lets_read_only_parameters_change(managed: ConverterNode) -> None:
    node = managed
    assert node.trigger_configure() == SUCCESS
    (result,) = node.set_parameters([Parameter('input_type', value='euler')])
    assert not result.successful and 'read-only' in result.reason
    assert node.trigger_cleanup() == SUCCESS
    assert not node.describe_parameter('input_type').read_only
    assert node.describe_parameter('executor').read_only     # fixed for the process's life
    (result,) = node.set_parameters([Parameter('executor', value='single')])
    assert not result.successful
    (result,) = node.set_parameters([Parameter('input_type', value='rotation')])
    assert not result.successful and 'input_type' in result.reason
    (result,) = node.set_parameters([Parameter('input_type', value='euler')])
    assert result.successful, result.reason
    assert node.trigger_configure() == SUCCESS
    assert node.channel().input_type == 'euler'
    assert node.channel().subscription.msg_type.__name__ == 'Vector3Stamped'


def test_a_bad_value_fails_configure_with_the_start_up_line(
        ros_context: Any, capfd: Any) -> None:
    node = ConverterNode('bad', context=ros_context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('input_type', value='imu'),
        Parameter('outputs', value=['quaternion', 'imu'])])
    try:
        capfd.readouterr()
        (result,) = node.set_parameters([Parameter('input_type', value='quaternion')])
        assert result.successful    # each value alone; both together at configure
        assert node.trigger_configure() == lifecycle.FAILURE
        (line,) = err_lines(capfd, 'invalid parameter')
        assert '[ERROR]' in line and line.endswith(
            'invalid parameter outputs: imu republishes an Imu input, expected input_type '
            'imu, got input_type quaternion')
        assert node.lifecycle.label == 'unconfigured' and node.channels == []
        assert not node.describe_parameter('input_type').read_only
        (result,) = node.set_parameters([Parameter('outputs', value=['quaternion'])])
        assert result.successful
        assert node.trigger_configure() == SUCCESS
    finally:
        node.destroy_node()


def test_an_error_while_active_goes_to_unconfigured_in_one_line(managed: ConverterNode,
                                                                capfd: Any) -> None:
    node = managed
    assert node.trigger_configure() == SUCCESS and node.trigger_activate() == SUCCESS
    capfd.readouterr()

    def broken(*args: Any) -> Any:
        raise RuntimeError('publisher gone\nfor good')
    node.channel().pipeline.process = broken
    node.channel().on_raw(quaternion_bytes())
    assert node.lifecycle.label == 'unconfigured' and node.channels == []
    time.sleep(LOG_FLUSH)
    errors = [line for line in capfd.readouterr().err.splitlines() if '[ERROR]' in line]
    assert len(errors) == 1 and errors[0].endswith(
        'error while active (RuntimeError: publisher gone for good): error processing, '
        'lifecycle state unconfigured'), errors
    assert not node.describe_parameter('input_type').read_only
    assert node.trigger_configure() == SUCCESS and node.trigger_activate() == SUCCESS


def test_a_failing_transition_goes_through_error_processing(managed: ConverterNode,
                                                            capfd: Any,
                                                            monkeypatch: Any) -> None:
    node = managed

    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise ValueError('no subscription today')
    monkeypatch.setattr('rot_convert.node.channel.create_topics', refuse)
    capfd.readouterr()
    assert node.trigger_configure() == lifecycle.ERROR
    assert node.lifecycle.label == 'unconfigured' and node.channels == []
    (line,) = err_lines(capfd, '[ERROR]')
    assert line.endswith('configure failed (ValueError: no subscription today): error '
                         'processing, lifecycle state unconfigured')
    monkeypatch.undo()
    assert node.trigger_configure() == SUCCESS


def test_a_transition_the_state_lacks_is_answered_false(managed: ConverterNode) -> None:
    (service,) = [s for s in managed.services if s.srv_name.endswith('/change_state')]
    request = ChangeState.Request()
    request.transition.id = Transition.TRANSITION_ACTIVATE
    response = service.callback(request, ChangeState.Response())
    assert response.success is False and managed.lifecycle.label == 'unconfigured'
    request.transition.id = Transition.TRANSITION_CONFIGURE
    assert service.callback(request, ChangeState.Response()).success is True


def test_several_inputs_share_one_lifecycle(ros_context: Any) -> None:
    node = ConverterNode('several', context=ros_context, parameter_overrides=[
        Parameter('autostart', value=False), Parameter('inputs', value=['a', 'b']),
        Parameter('a.input_type', value='quaternion'), Parameter('b.input_type', value='imu')])
    try:
        summary = TaskStatus('summary')
        node.fill_summary(summary)
        assert summary.message == '2 inputs, unconfigured'
        assert status_of(node, 'a')['message'] == 'unconfigured'
        assert node.trigger_configure() == SUCCESS
        assert [c.name for c in node.channels] == ['a', 'b']
        assert not any(c.active for c in node.channels)
        assert node.trigger_activate() == SUCCESS
        assert all(c.active for c in node.channels)
        summary = TaskStatus('summary')
        node.fill_summary(summary)
        values = {kv.key: kv.value for kv in summary.values}
        assert values['lifecycle state'] == 'active'
        assert node.trigger_deactivate() == SUCCESS
        assert not any(c.active for c in node.channels)
        assert node.trigger_cleanup() == SUCCESS
        assert not node.describe_parameter('b.input_type').read_only
        assert node.describe_parameter('inputs').read_only
    finally:
        node.destroy_node()


def test_read_only_parameters_stay_so_where_the_lock_cannot_work(
        ros_context: Any, monkeypatch: Any, capfd: Any) -> None:
    monkeypatch.setattr(lifecycle, 'unverified', lambda internals: 'rclpy 9 is not 7.1.6')
    capfd.readouterr()
    node = ConverterNode('old', context=ros_context, parameter_overrides=[
        Parameter('autostart', value=False)])
    try:
        assert node.describe_parameter('input_type').read_only
        assert node.trigger_configure() == SUCCESS and node.trigger_cleanup() == SUCCESS
        warnings = err_lines(capfd, '[WARN]')
        assert len(warnings) == 1 and 'rclpy 9 is not 7.1.6: the read-only parameters stay '
        'read-only' in warnings[0], warnings
    finally:
        node.destroy_node()


def test_executor_for_falls_back_to_single_with_one_warning(managed: ConverterNode,
                                                            capfd: Any) -> None:
    assert executor_for(managed, 'wait_set') == 'wait_set'
    assert executor_for(managed, 'single') == 'single'
    client = managed.create_client(ChangeState, 'elsewhere/change_state')
    try:
        capfd.readouterr()
        assert executor_for(managed, 'wait_set') == 'single'
        (line,) = err_lines(capfd, '[WARN]')
        assert 'the node has service clients: spinning in executor single' in line
    finally:
        managed.destroy_client(client)


def test_failure_text_is_one_line() -> None:
    assert failure_text(RuntimeError('a\n  b')) == 'RuntimeError: a b'
    assert failure_text(KeyError()) == 'KeyError'


def test_autostart_brings_the_node_up_again_after_an_error(ros_context: Any,
                                                           capfd: Any) -> None:
    node = ConverterNode('again', context=ros_context)
    try:
        capfd.readouterr()

        def broken(*args: Any) -> Any:
            raise RuntimeError('boom')
        node.channel().pipeline.process = broken
        node.channel().on_raw(quaternion_bytes())
        assert node.lifecycle.label == 'unconfigured' and node.channels == []
        (line,) = err_lines(capfd, '[ERROR]')
        assert line.endswith('error while active (RuntimeError: boom): error processing, '
                             'lifecycle state unconfigured; autostart in 1 s')
        (timer,) = [t for t in node.timers if t is node._restart_timer]
        timer.callback()
        assert node.lifecycle.label == 'active' and len(node.channels) == 1
        assert node._restart_timer is None
        assert err_lines(capfd, '[ERROR]') == []
    finally:
        node.destroy_node()
