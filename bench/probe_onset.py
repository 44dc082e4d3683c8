#!/usr/bin/env python3
"""
Time the converter's parameter service across the onset of a flood, and split each call.

The scene of ``test/integration/test_fairness_node.py``: the installed converter with
``inputs: [flood, steady]``; a best-effort publisher floods ``flood`` (at a lower CPU
priority), then a reliable one sends ``steady`` at 50 Hz. From before the flood starts to
``--seconds`` after it, this process calls ``get_parameters`` every ``--period`` seconds and
splits each call by the middleware's timestamps of the response:

* ``request``: the call to the response's ``source_timestamp`` (the node sent its answer):
  the request's transport to the node, the wait for the node's executor and the callback;
* ``reply``: that to the response's ``received_timestamp`` here (the answer's transport);
* ``take``: that to this process taking it (its own polling, at most 1 ms).

Calls that take more than 0.5 s are printed one by one, with their time from the flood's
first message; every round prints its worst call. ``--node-profile`` and
``--client-profile`` give the converter, or this process, a Fast DDS XML profile
(``FASTRTPS_DEFAULT_PROFILES_FILE``); ``--node-env NAME=VALUE`` sets anything else in the
converter's environment. Usage (from the repository root, after ``colcon build``)::

    python bench/probe_onset.py --rounds 5 --seconds 8 --flood-rate 12000
"""

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

import common  # noqa: F401 (puts the test helpers on the path)
from probe_fairness import publisher
from probe_fairness import stop
from probe_fairness import wait_line
from support.domain import DomainLock
from support.ros import ros_env
from support.ros import shm_ports

ROOT = Path(__file__).resolve().parents[1]
CONVERTER = ROOT / 'install' / 'rot_convert' / 'lib' / 'rot_convert' / 'converter'


def call(client, request, response_type, timeout: float) -> Dict[str, float]:
    """Send one request through the client's handle; poll for its answer; split the time."""
    asked = time.time_ns()
    sequence = client.handle.send_request(request)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        taken = client.handle.take_response(response_type)
        if taken is not None and taken[0] is not None:
            header = taken[0]
            if header.request_id.sequence_number != sequence:
                continue
            done = time.time_ns()
            return {'asked': asked, 'total': (done - asked) / 1e9,
                    'request': (header.source_timestamp - asked) / 1e9,
                    'reply': (header.received_timestamp - header.source_timestamp) / 1e9,
                    'take': (done - header.received_timestamp) / 1e9}
        time.sleep(0.001)
    return {'asked': asked, 'total': float('inf'), 'request': float('nan'),
            'reply': float('nan'), 'take': float('nan')}


def one_round(args: argparse.Namespace, env: dict, work: Path) -> List[Dict[str, float]]:
    """Start a converter, flood it, call it throughout; return the calls."""
    import rclpy
    from rcl_interfaces.srv import GetParameters

    node_env = dict(env)
    if args.node_profile:
        node_env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(Path(args.node_profile).resolve())
    for item in args.node_env:
        name, _, value = item.partition('=')
        node_env[name] = value
    node = subprocess.Popen(
        [str(CONVERTER), '--ros-args', '-r', '__node:=fair', '-p', 'inputs:=[flood, steady]',
         '-p', 'flood.input_type:=quaternion', '-p', 'steady.input_type:=quaternion',
         '-p', 'steady.input_qos:=reliable', '-p', 'steady.input_qos_depth:=100',
         '-r', 'flood:=/fair/in/flood', '-r', 'steady:=/fair/in/steady'],
        env=node_env, stdout=open(work / 'node.log', 'w'), stderr=subprocess.STDOUT,
        stdin=subprocess.DEVNULL, start_new_session=True)
    children = [node]
    calls: List[Dict[str, float]] = []
    context = rclpy.Context()
    rclpy.init(context=context)
    probe = rclpy.create_node('probe_onset', context=context)
    client = probe.create_client(GetParameters, '/fair/get_parameters')
    request = GetParameters.Request(names=['steady.euler_sequence'])
    try:
        wait_line(work / 'node.log', 'converting', 30.0)
        ports = shm_ports(node.pid)
        if not client.wait_for_service(timeout_sec=20.0):
            raise SystemExit('the converter offers no get_parameters')
        for _ in range(5):
            calls.append(call(client, request, GetParameters.Response, 10.0))
            time.sleep(args.period)
        flood = publisher(env, work / 'flood.log', '/fair/in/flood', args.flood_rate,
                          args.seconds + 5.0, args.flood_nice, 'best_effort', [])
        children.append(flood)
        flooded = None
        steady = None
        end = time.monotonic() + args.seconds + 30.0
        while time.monotonic() < end:
            calls.append(call(client, request, GetParameters.Response, 10.0))
            log = (work / 'flood.log').read_text(errors='replace')
            if flooded is None and 'publishing' in log:
                flooded = time.time_ns()
                end = time.monotonic() + args.seconds
                if args.steady:
                    steady = publisher(env, work / 'steady.log', '/fair/in/steady', 50.0,
                                       args.seconds, 0, 'reliable', ['--stamp-wall'])
                    children.append(steady)
            time.sleep(max(0.0, args.period - calls[-1]['total']))
        for entry in calls:
            entry['ports'] = ports
            entry['since_flood'] = (entry['asked'] - flooded) / 1e9 if flooded else None
    finally:
        # SIGINT (then SIGKILL after 10 s): a killed participant leaves its shared-memory
        # ports behind, and the next one with its participant id opens them as they are.
        for child in reversed(children):
            stop(child)
        probe.destroy_node()
        rclpy.shutdown(context=context)
    return calls


def main() -> int:
    """Run the rounds; print the slow calls and each round's worst."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--rounds', type=int, default=5)
    parser.add_argument('--seconds', type=float, default=8.0)
    parser.add_argument('--period', type=float, default=0.1)
    parser.add_argument('--flood-rate', type=float, default=12000.0)
    parser.add_argument('--flood-nice', type=int, default=10)
    parser.add_argument('--no-steady', dest='steady', action='store_false')
    parser.add_argument('--node-profile')
    parser.add_argument('--client-profile')
    parser.add_argument('--node-env', action='append', default=[])
    parser.add_argument('--out', help='write every call as JSON here')
    args = parser.parse_args()
    if args.client_profile:
        os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(Path(args.client_profile).resolve())

    lock = DomainLock()
    env = ros_env(lock.domain_id)
    env.pop('FASTRTPS_DEFAULT_PROFILES_FILE', None)
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE')})
    rounds = []
    try:
        for number in range(args.rounds):
            work = Path(tempfile.mkdtemp(prefix='probe_onset_'))
            calls = one_round(args, env, work)
            rounds.append(calls)
            worst = max(calls, key=lambda entry: entry['total'])
            for entry in calls:
                if entry['total'] > 0.5:
                    print(f"round {number}: {entry['total']:.3f} s at "
                          f"{entry['since_flood']} s from the flood: request "
                          f"{entry['request']:.3f}, reply {entry['reply']:.3f}, "
                          f"take {entry['take']:.3f}")
            print(f"round {number}: {len(calls)} calls, worst {worst['total']:.3f} s "
                  f"(request {worst['request']:.3f}, reply {worst['reply']:.3f}) at "
                  f"{worst['since_flood']} s; the node's ports {worst['ports']}", flush=True)
    finally:
        lock.release()
    if args.out:
        Path(args.out).write_text(json.dumps(rounds) + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())
