"""
Run a graph across hosts: source, converter and sink each on its own test host.

The hosts are network namespaces made by this test (``ip netns``), each with one veth
linked to a bridge that sits in a namespace of its own, with private test addresses
10.213.N.x that exist only inside those namespaces. They discover each other through Fast
DDS's discovery server (``fast-discovery-server``, shipped with the ROS wheels), running on
a fourth test host. Shared memory is switched off (``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``):
namespaces share /dev/shm, so without that the data could bypass the veths. The test checks
the veth packet counters to show the stream crossed them.

Inside the namespaces ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is ``SUBNET``, not ``LOCALHOST``
(which would confine every participant to its own namespace's loopback): the only subnet
there is the test's own bridge, so no traffic can leave the namespaces made here, and they
are deleted (with their links) when the test ends, pass or fail. The test is skipped, with
the reason, where namespaces cannot be created (no root, no iproute2, no netns support).
"""

import glob
import json
import os
from pathlib import Path
import subprocess
import sys
import time

import pytest
from support.reliability import kill_group
from support.reliability import Netns
from support.reliability import NetnsUnavailable
from support.reliability import python_script
from support.reliability import wait_for_line
from support.ros import executable
from support.ros import INSTALL_BASE
from support.ros import python_site_packages

DISCOVERY_PORT = 11811


def discovery_server() -> tuple:
    """Return (command, LD_LIBRARY_PATH) of the venv's ``fast-discovery-server``."""
    prefix = Path(sys.prefix)
    binary = prefix / 'bin' / 'fast-discovery-server'
    if not binary.exists():
        pytest.skip(f'fast-discovery-server not found in {prefix / "bin"}')
    libs = [str(prefix / 'lib')] + sorted(glob.glob(
        str(prefix / 'lib' / 'python*' / 'site-packages' / 'ros_fastrtps.libs')))
    return [str(binary)], os.pathsep.join(libs)


@pytest.fixture
def hosts():
    """Create the four test hosts; delete them afterwards whatever happened."""
    tag = os.getpid() % 10000
    try:
        net = Netns(f'rc{tag}', ['ds', 'src', 'conv', 'sink'], net=tag % 250)
    except NetnsUnavailable as error:
        pytest.skip(f'multi-host test needs network namespaces: {error}')
    try:
        yield net
    finally:
        net.cleanup()


def host_env(net: Netns, domain_id: int, library_path: str = '') -> dict:
    """Return the environment of a ROS process on one of the test hosts."""
    env = dict(os.environ)
    env.pop('ROS_STATIC_PEERS', None)
    env.update({
        'ROS_DOMAIN_ID': str(domain_id),
        # SUBNET: the only subnet in these namespaces is the test's own bridge.
        'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET',
        'ROS_DISCOVERY_SERVER': f'{net.addresses["ds"]}:{DISCOVERY_PORT}',
        'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4',
        'PYTHONUNBUFFERED': '1',
        'PYTHONPATH': os.pathsep.join(
            [str(python_site_packages(INSTALL_BASE))] + (
                [env['PYTHONPATH']] if env.get('PYTHONPATH') else [])),
    })
    if library_path:
        env['LD_LIBRARY_PATH'] = library_path + (
            os.pathsep + env['LD_LIBRARY_PATH'] if env.get('LD_LIBRARY_PATH') else '')
    return env


def test_stream_converted_across_hosts(hosts: Netns, ros_domain: int, tmp_path: Path) -> None:
    if not executable('converter').exists():
        pytest.fail(f'{executable("converter")} not found: run `make build` first')
    server_command, library_path = discovery_server()
    count = 500
    processes = []

    def start(host: str, name: str, args: list, env: dict) -> tuple:
        log = tmp_path / f'{name}.log'
        out = open(log, 'w')
        popen = subprocess.Popen(
            hosts.command(host, args), env=env, stdout=out, stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL, start_new_session=True)
        processes.append((popen, out))
        return popen, log

    env = host_env(hosts, ros_domain)
    before = {host: hosts.counters(host) for host in ('src', 'conv', 'sink')}
    try:
        server, server_log = start('ds', 'discovery-server', server_command + [
            '-i', '0', '-l', hosts.addresses['ds'], '-p', str(DISCOVERY_PORT)],
            host_env(hosts, ros_domain, library_path))
        assert wait_for_line(server_log, 'Server is running', 20.0, server), (
            server_log.read_text())
        converter, converter_log = start('conv', 'converter', [
            str(executable('converter')), '--ros-args', '-r', '__node:=mh',
            '-r', 'input:=/mh/input', '-p', 'input_qos:=reliable',
            '-p', 'input_qos_depth:=1000', '-p', 'output_qos_depth:=1000'], env)
        sink, sink_log = start('sink', 'sink', python_script('reliability_sink.py') + [
            '--topic', '/mh/quaternion', '--count', str(count), '--timeout', '90'], env)
        assert wait_for_line(converter_log, 'converting', 30.0, converter), (
            converter_log.read_text())
        assert wait_for_line(sink_log, 'matched 1', 40.0, sink), sink_log.read_text()
        # The sink's reader knows the converter's writer; the writer learns of the reader
        # through the same discovery server at about the same time: a bounded grace.
        time.sleep(1.0)
        source, source_log = start('src', 'source', python_script(
            'reliability_publisher.py') + [
            '--topic', '/mh/input', '--rate', '100', '--duration', str(count / 100),
            '--keep-all', '--match-timeout', '40'], env)
        assert source.wait(90) == 0, source_log.read_text()
        assert sink.wait(90) == 0, sink_log.read_text()
        assert converter.poll() is None, converter_log.read_text()
        after = {host: hosts.counters(host) for host in ('src', 'conv', 'sink')}
    finally:
        for popen, out in reversed(processes):
            kill_group(popen)
            out.close()
    result = None
    for line in sink_log.read_text().splitlines():
        if line.startswith('result '):
            result = json.loads(line[len('result '):])
    assert result is not None, sink_log.read_text()
    assert result['indices'] == list(range(count)), (
        f'{len(result["indices"])} of {count} arrived')
    assert result['bad_values'] == 0
    # The stream crossed the veths: the converter's host received the input and sent the
    # outputs, the sink's host received them (far more packets than the messages).
    crossed = {host: {k: after[host][k] - before[host][k] for k in after[host]}
               for host in after}
    assert crossed['src']['tx_packets'] >= count, crossed
    assert crossed['conv']['rx_packets'] >= count and crossed['conv']['tx_packets'] >= count, (
        crossed)
    assert crossed['sink']['rx_packets'] >= count, crossed
    print(f'multihost: {count} messages across 3 hosts, packets {crossed}, '
          f'{time.strftime("%H:%M:%S")}')
