"""The converter's Fast DDS profile: when it is applied, what it says, what it holds."""

from pathlib import Path
import signal
import subprocess
import time
import xml.etree.ElementTree as ElementTree

import pytest
from rot_convert.node.fastdds import apply_shipped_profile
from rot_convert.node.fastdds import profile_to_apply
from rot_convert.node.fastdds import PROFILE_VARIABLE
from rot_convert.node.fastdds import shipped_profile
from support.reliability import kill_group
from support.reliability import python_script
from support.ros import Harness
from support.ros import ros_env
from support.ros import wait_for

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = ROOT / 'config' / 'fastdds.xml'
NS = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


@pytest.mark.parametrize('environ, applied', [
    ({}, True),
    ({'RMW_IMPLEMENTATION': 'rmw_fastrtps_cpp'}, True),
    ({'RMW_IMPLEMENTATION': 'rmw_fastrtps_dynamic_cpp'}, True),
    ({'RMW_IMPLEMENTATION': 'rmw_cyclonedds_cpp'}, False),
    ({PROFILE_VARIABLE: '/home/me/my_profile.xml'}, False),
    ({PROFILE_VARIABLE: ''}, False),
    ({'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}, False),
    ({'FASTDDS_BUILTIN_TRANSPORTS': 'DEFAULT'}, False),
    ({'SKIP_DEFAULT_XML_FILE': '1'}, False),
])
def test_the_profile_is_applied_only_when_the_user_chose_none(
        environ, applied, tmp_path) -> None:
    assert profile_to_apply(environ, tmp_path, SHIPPED) == (SHIPPED if applied else None)


def test_a_profile_file_in_the_working_directory_is_the_users_choice(tmp_path) -> None:
    (tmp_path / 'DEFAULT_FASTRTPS_PROFILES.xml').write_text('<profiles/>')
    assert profile_to_apply({}, tmp_path, SHIPPED) is None


def test_no_shipped_file_applies_nothing(tmp_path) -> None:
    assert profile_to_apply({}, tmp_path, None) is None


def test_applying_points_fast_dds_at_the_file_and_says_so_in_one_line() -> None:
    environ = {}
    line = apply_shipped_profile(environ)
    assert environ == {PROFILE_VARIABLE: str(shipped_profile())}
    assert '\n' not in line and 'a shared-memory port of 8192 messages' in line
    assert str(shipped_profile()) in line and PROFILE_VARIABLE in line


def test_a_users_profile_is_left_alone() -> None:
    environ = {PROFILE_VARIABLE: '/home/me/my_profile.xml'}
    assert apply_shipped_profile(environ) is None
    assert environ == {PROFILE_VARIABLE: '/home/me/my_profile.xml'}


def test_the_source_checkout_finds_its_config() -> None:
    assert shipped_profile() is not None and shipped_profile().read_bytes() == \
        SHIPPED.read_bytes()


def test_the_profile_is_fast_dds_builtin_transports_with_a_larger_port() -> None:
    """Shared memory and UDPv4 (Fast DDS's built-in pair), the port queue of 8192."""
    root = ElementTree.parse(SHIPPED).getroot()
    kinds = {d.find('p:transport_id', NS).text: d.find('p:type', NS).text
             for d in root.iterfind('p:transport_descriptors/p:transport_descriptor', NS)}
    assert sorted(kinds.values()) == ['SHM', 'UDPv4']
    shm = next(d for d in root.iterfind('p:transport_descriptors/p:transport_descriptor', NS)
               if d.find('p:type', NS).text == 'SHM')
    assert shm.find('p:port_queue_capacity', NS).text == '8192'
    participant = root.find('p:participant', NS)
    assert participant.get('is_default_profile') == 'true'
    rtps = participant.find('p:rtps', NS)
    assert rtps.find('p:useBuiltinTransports', NS).text == 'false'
    assert sorted(t.text for t in rtps.iterfind('p:userTransports/p:transport_id', NS)) == \
        sorted(kinds)


#: Publishers sending to a converter while it is stopped, each at RATE for STOPPED s: about
#: 2700 messages, more than Fast DDS's default port holds (512), fewer than the shipped one.
WRITERS = 3
RATE = 3000.0
#: Seconds the converter is stopped: less than Fast DDS's shared-memory watchdog allows a
#: listener that takes nothing (1 s), after which it gives the whole port up.
STOPPED = 0.3
#: A stop that a busy machine stretched past this is not the scene: it is run again.
STOPPED_AT_MOST = 0.8


def freeze_and_flood(ros_processes, ros_executor, ros_context, tmp_path: Path,
                     extra_env) -> tuple:
    """
    Stop a converter (SIGSTOP) while WRITERS publishers send to it; send it a request.

    While the process is stopped its receive thread takes nothing from its shared-memory
    port, as when a flooded node's receive thread waits for a CPU: what the port cannot
    hold is dropped there. The request is sent near the end of the stop, behind the burst.
    Return (seconds from the resume to the answer, seconds stopped, the converter's output).
    """
    from rcl_interfaces.srv import GetParameters

    node = ros_processes.start(
        'converter', '--ros-args', '-r', '__node:=frozen', '-r', 'input:=/frozen/input',
        '-p', 'outputs:=[quaternion]', extra_env=extra_env)
    harness = Harness(ros_executor, ros_context, timeout=30.0)
    client = harness.node.create_client(GetParameters, '/frozen/get_parameters')
    assert node.wait_for_output('converting', 30.0), node.output()
    assert client.wait_for_service(timeout_sec=30.0), ('no get_parameters', node.output())
    logs = [tmp_path / f'writer{index}.log' for index in range(WRITERS)]
    writers = [subprocess.Popen(
        python_script('reliability_publisher.py') + [
            '--topic', '/frozen/input', '--rate', str(RATE), '--duration', '10',
            '--qos', 'best_effort'], env=ros_env(ros_processes.domain_id),
        stdout=open(log, 'w'), stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
        start_new_session=True) for log in logs]
    try:
        def said(text: str) -> bool:
            return all(text in log.read_text() for log in logs)
        assert wait_for(lambda: said('publishing'), 30.0), [log.read_text() for log in logs]
        node.popen.send_signal(signal.SIGSTOP)
        stopped = time.monotonic()
        try:
            time.sleep(STOPPED - 0.1)
            future = client.call_async(GetParameters.Request(names=['euler_sequence']))
            harness.spin_until(lambda: False, 0.1)
        finally:
            node.popen.send_signal(signal.SIGCONT)
        resumed = time.monotonic()
        stopped_for = resumed - stopped
        assert harness.spin_until(future.done, 10.0), 'get_parameters did not answer in 10 s'
        answered = time.monotonic() - resumed
    finally:
        for writer in writers:
            kill_group(writer)
    assert future.result().values[0].string_value == 'xyz'
    output = node.output()
    node.stop()
    return answered, stopped_for, output


def test_a_request_behind_a_burst_waits_in_the_port_and_is_answered_at_once(
        ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """With the shipped profile, the request waits in the port behind the burst."""
    for _ in range(3):
        answered, stopped_for, output = freeze_and_flood(
            ros_processes, ros_executor, ros_context, tmp_path, None)
        if stopped_for < STOPPED_AT_MOST:
            break
    assert stopped_for < STOPPED_AT_MOST, ('this machine stretched every stop', stopped_for)
    assert output.count('Fast DDS profile') == 1, output
    assert answered < 1.0, answered


@pytest.mark.long
def test_with_fast_dds_defaults_the_request_is_dropped_and_sent_again_late(
        ros_processes, ros_executor, ros_context, tmp_path) -> None:
    """
    The cause, shown with Fast DDS's own transports (the user's choice): a port of 512.

    The burst fills it; the request behind is dropped there and sent again on its writer's
    first heartbeat, 3 s after the request. Whether the burst fills the port in time depends
    on the writers' pace, so this runs with ``make test-long`` on a quiet machine: a CI run
    of the whole suite once saw the writers too slow and the request answered in 1.5 ms.
    """
    answered, _, output = freeze_and_flood(
        ros_processes, ros_executor, ros_context, tmp_path,
        {'FASTDDS_BUILTIN_TRANSPORTS': 'DEFAULT'})
    assert 'Fast DDS profile' not in output, output
    assert answered > 1.0, answered
