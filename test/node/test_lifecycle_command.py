"""
Test :mod:`rot_convert.node.lifecycle_command`, the ``lifecycle`` command, without DDS.

Its arguments, the words it prints (those of ``ros2 lifecycle``) and its exit statuses. The
command against a running converter, over DDS, is in
``test/integration/test_lifecycle_node.py``.
"""

from typing import Any, List

from lifecycle_msgs.msg import TransitionDescription
import pytest
from rot_convert.node import lifecycle_command
from rot_convert.node.lifecycle_command import CommandError
from rot_convert.node.lifecycle_command import find_transition
from rot_convert.node.lifecycle_command import node_name
from rot_convert.node.lifecycle_command import parse
from rot_convert.node.lifecycle_command import transition_lines


def description(id_: int, label: str, start: str, goal: str) -> TransitionDescription:
    item = TransitionDescription()
    item.transition.id, item.transition.label = id_, label
    item.start_state.label, item.goal_state.label = start, goal
    return item


AVAILABLE = [description(1, 'configure', 'unconfigured', 'configuring'),
             description(5, 'shutdown', 'unconfigured', 'shuttingdown')]


def test_the_arguments_of_each_verb() -> None:
    args, ros_args = parse(['set', '/rot_convert', 'configure'])
    assert (args.verb, args.node, args.transition, args.timeout) == (
        'set', '/rot_convert', 'configure', 10.0)
    assert ros_args == []
    args, ros_args = parse(['get', 'conv', '--timeout', '2', '--ros-args', '-r',
                            '__ns:=/x'])
    assert (args.verb, args.timeout, ros_args) == ('get', 2.0, ['--ros-args', '-r', '__ns:=/x'])


@pytest.mark.parametrize('argv', [[], ['set', '/n'], ['get', '/n', 'configure'],
                                  ['go', '/n'], ['list', '/n', '--timeout', '0'],
                                  ['get', '/n', '--timeout', 'soon']])
def test_bad_arguments_are_refused(argv: List[str]) -> None:
    with pytest.raises(CommandError):
        parse(argv)


def test_bad_arguments_end_in_one_line_and_status_2(capsys: Any) -> None:
    assert lifecycle_command.main(['set', '/rot_convert']) == 2
    err = capsys.readouterr().err
    assert err == 'rot_convert lifecycle: error: set needs a TRANSITION, e.g. configure\n'


def test_help(capsys: Any) -> None:
    assert lifecycle_command.main(['--help']) == 0
    out = capsys.readouterr().out
    assert out.startswith('usage: lifecycle ') and 'lifecycle set /rot_convert configure' in out


def test_node_names_and_transitions() -> None:
    assert node_name('rot_convert') == '/rot_convert'
    assert node_name('/robot/conv') == '/robot/conv'
    assert find_transition('configure', AVAILABLE).id == 1
    assert find_transition('5', AVAILABLE).label == 'shutdown'
    assert find_transition('activate', AVAILABLE) is None
    assert transition_lines(AVAILABLE[:1]) == [
        '- configure [1]', '\tStart: unconfigured', '\tGoal: configuring']


class FakeCaller:
    """Answers as a node in the unconfigured state would."""

    def __init__(self, success: bool = True) -> None:
        self.success = success
        self.requests: List[Any] = []

    def call(self, srv_type: Any, service: str, request: Any) -> Any:
        self.requests.append((service, request))
        response = srv_type.Response()
        if service == 'get_state':
            response.current_state.id, response.current_state.label = 1, 'unconfigured'
        elif service == 'get_available_transitions':
            response.available_transitions = AVAILABLE
        else:
            response.success = self.success
        return response


@pytest.mark.parametrize('argv,success,status,out,err', [
    (['get', '/n'], True, 0, 'unconfigured [1]\n', ''),
    (['set', '/n', 'configure'], True, 0, 'Transitioning successful\n', ''),
    (['set', '/n', 'configure'], False, 1, '', 'Transitioning failed\n'),
    (['set', '/n', 'activate'], True, 1, '',
     'Unknown transition requested, available ones are:\n- configure [1]\n'),
    (['list', '/n'], True, 0, '- configure [1]\n\tStart: unconfigured\n', ''),
])
def test_what_each_verb_prints(capsys: Any, argv: List[str], success: bool, status: int,
                               out: str, err: str) -> None:
    args, _ = parse(argv)
    caller = FakeCaller(success)
    assert lifecycle_command.run(args, caller) == status
    printed = capsys.readouterr()
    assert printed.out.startswith(out) and printed.err.startswith(err), printed
    if argv[0] == 'set' and status == 0:
        service, request = caller.requests[-1]
        assert service == 'change_state' and request.transition.id == 1


@pytest.mark.ros
@pytest.mark.parametrize('ros_args, words', [
    (['--ros-args', '-p'], "--ros-args: failed to initialize rcl: Couldn't parse trailing -p"),
    (['--ros-args', '--bogus'], '--ros-args: unknown ROS arguments: --bogus'),
])
def test_ros_arguments_rcl_refuses_end_in_one_line_and_status_2(
        ros_domain: int, ros_args: List[str], words: str) -> None:
    from support.ros import run_executable
    result = run_executable('lifecycle', ['get', '/rot_convert', *ros_args], ros_domain)
    lines = result.stderr.strip().splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and 'Traceback' not in result.stderr, result.stderr
    assert lines[0].startswith(f'rot_convert lifecycle: error: {words}'), lines
