"""
The ``monitor`` node: print a converter's outputs as readable lines, live.

It watches the converter ``converter`` (any node name) and follows every input of it: a
converter without ``inputs`` is the one-input case, ``<converter>/euler``,
``<converter>/axis_angle``, ``<converter>/singularity``; each input N of a converter with
several is ``<converter>/N/...``, found from its status on ``/diagnostics`` or its topics in
the graph, also when it appears later, and its lines are labelled ``N:`` (see
:func:`rot_convert.demo.monitor_format.input_label`). ``input:=N`` follows input N only;
for a name the converter has not, monitor names the inputs it has and keeps waiting. ``*``
is another way of writing every input.

It prints, in lines of at most 100 columns whatever the input (long names, huge numbers),
each starting with the time (``t=+12.350 s``):

* at most ``lines_per_second`` lines a second of the latest conversion of each input: Euler
  angles and axis-angle, both in degrees, and the level of that message's singularity
  report;
* each singularity report, throttled per input and kind (level and the words that name the
  condition, so gimbal lock never hides near gimbal lock, and one busy input never hides
  another's): at most ``lines_per_second`` a second of each; the last one held back is
  printed when its turn comes, with how many of its kind were not shown;
* the converter's conversion status of each input followed on ``/diagnostics``, when it
  differs from the last one printed but for its time: level and message, then the counts
  since start that are not zero; then each of its settings (input, outputs, convention,
  frames, DDS security) the first time and again when it changes;
* one line when nothing has come from the converter for :data:`MISSING_AFTER` seconds (no
  publisher of its topics, no status of it), naming the converters whose status is on
  ``/diagnostics``, and one when it is found after that.

A ``pose_array`` input publishes arrays, not ``euler``: monitor says so in one line and
shows its singularity reports and status only.

The time is when monitor shows the line, in seconds of the node clock since
``time_origin``, so the lines are in time order: a report or a status is shown as it comes,
the live line and a report held back by the throttle when their turn comes. It is not the
message's header stamp, which is the publisher's and may be 0 (``ros2 topic pub``), from
a recording or from another machine's clock; the stamps still pair the Euler angles,
axis-angle and singularity report of one input.

Angles are in degrees everywhere in these lines, whatever ``angle_unit`` the converter
publishes in; only the text of a singularity report, which comes from the converter, names
its own unit. The formatting is in :mod:`rot_convert.demo.monitor_format`.
"""

import re
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, TextIO, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rot_convert.cli.display import fit
from rot_convert.cli.display import number
from rot_convert.cli.display import WIDTH
from rot_convert.demo.monitor_format import array_line
from rot_convert.demo.monitor_format import ARRAY_TOPICS
from rot_convert.demo.monitor_format import converter_of
from rot_convert.demo.monitor_format import format_live_line
from rot_convert.demo.monitor_format import format_singularity
from rot_convert.demo.monitor_format import indented
from rot_convert.demo.monitor_format import input_label
from rot_convert.demo.monitor_format import input_of_status
from rot_convert.demo.monitor_format import is_summary_of
from rot_convert.demo.monitor_format import KindThrottle
from rot_convert.demo.monitor_format import message_kind
from rot_convert.demo.monitor_format import missing_line
from rot_convert.demo.monitor_format import no_such_input_line
from rot_convert.demo.monitor_format import OUTPUT_TOPICS
from rot_convert.demo.monitor_format import settings_lines
from rot_convert.demo.monitor_format import stamp_key
from rot_convert.demo.monitor_format import status_lines
from rot_convert.demo.monitor_format import topic_group
from rot_convert.demo.monitor_format import UNCERTAINTY_TOPICS
from rot_convert.node.command_line import check_arguments
from rot_convert.node.messages import level_name
from rot_convert.node.parameters import declare_checked
from rot_convert.node.parameters import help_rows
from rot_convert.node.parameters import number as number_row
from rot_convert.node.parameters import text
from rot_convert.node.params import INPUT_NAME
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import run
from rot_convert.node.runtime import wants_help

#: How many recent stamps keep their singularity level for the live line.
_RECENT = 64

#: Seconds with nothing from the converter (no publisher of its topics, no message of it)
#: before monitor says so.
MISSING_AFTER = 3.0

#: Seconds between two looks at the graph for the converter's topics.
WATCH_PERIOD = 0.5

#: A node's fully qualified name, its leading ``/`` optional: tokens of a ROS name.
NODE_NAME = re.compile(r'/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*/?')

#: How the settings line of the converter's DDS security starts: one line for all inputs.
SECURITY_LINE = 'converter: DDS security '

#: How the line of the converter's lifecycle state starts: the node's, shown when it changes.
LIFECYCLE_LINE = 'converter: lifecycle state '

#: What ``input`` takes besides an input name: every input ('' or ``*``).
EVERY_INPUT = ('', '*')


def _node_name(value: str) -> Optional[str]:
    return value if NODE_NAME.fullmatch(value) else None


def _input(value: str) -> Optional[str]:
    name = value.strip('/')
    return value if name in EVERY_INPUT or INPUT_NAME.fullmatch(name) else None


#: The parameters of the node, all read-only.
PARAMETERS = {
    'converter': text(
        '/rot_convert', 'the converter to watch, by its node name with its namespace',
        read_only=True, check=_node_name,
        expected='a node name such as /rot_convert or /robot1/imu_conv (names of letters, '
        'digits and _, not starting with a digit, between single /)'),
    'input': text(
        '', "the converter's input to follow: N, input N only; unset (''), every input, "
        'each line labelled N: when it has several',
        read_only=True, check=_input,
        expected="an input name of letters, digits and _ starting with a letter, or ''"),
    'lines_per_second': number_row(
        5.0, 'at most this many live lines a second of each input, and as many singularity '
        'lines of each input and kind', 0.1, 1000.0, read_only=True),
    'time_origin': number_row(
        0.0, 'time 0 of the printed times, in seconds of the node clock (0: when monitor '
        'starts)', 0.0, 1e12, read_only=True),
}


class Followed:
    """
    One input monitor follows: its topics, label, latest conversion and recent levels.

    ``name`` is '' for the single input of a converter without ``inputs``; ``label`` is ''
    unless it is one of several inputs monitor follows.
    """

    def __init__(self, converter: str, name: str, label: str) -> None:
        self.name = name
        self.label = label
        self.base = f'{converter}/{name}' if name else converter
        self.topics = tuple(f'{self.base}/{topic}' for topic in OUTPUT_TOPICS)
        self.sequence = 'xyz'
        self.unit = 'rad'
        self.array = False          # a pose_array input: reports and status only
        self.euler: Optional[Vector3Stamped] = None
        self.axis_angle: Optional[Vector3Stamped] = None
        self.stddev: Optional[Vector3Stamped] = None    # ~/euler_stddev, when published
        self.rate: Optional[Vector3Stamped] = None      # ~/euler_rate, when published
        self.printed_euler: Optional[Vector3Stamped] = None
        self.levels: Dict[tuple, str] = {}


class Monitor(Node):
    """Print the converter's outputs, throttled per kind, in lines of at most 100 columns."""

    def __init__(self, node_name: str = 'rot_convert_monitor', out: TextIO = sys.stdout,
                 monotonic: Callable[[], float] = time.monotonic, *,
                 start_up_warnings: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        declare_checked(self, PARAMETERS, start_up_warnings)
        self._out = out
        self._monotonic = monotonic
        converter = '/' + self.get_parameter('converter').value.strip('/')
        self._converter = converter
        rate = self.get_parameter('lines_per_second').value
        self._min_interval = 1.0 / rate
        origin = self.get_parameter('time_origin').value
        self._origin = origin if origin != 0.0 else self._now()
        self._throttle = KindThrottle(self._min_interval)
        self._settings: Dict[Tuple[str, str], str] = {}
        self._input = self.get_parameter('input').value.strip('/')
        self._every = self._input in EVERY_INPUT
        self._rate = number(rate, 'g')
        self._others: Dict[str, None] = {}
        self._inputs: Dict[str, None] = {}      # the converter's inputs seen on its statuses
        self._said_inputs: Optional[List[str]] = None
        self._last_statuses: Dict[str, List[str]] = {}
        self._last_seen = monotonic()
        self._missing: Optional[List[str]] = None   # the converters named when last missed
        self._followed: Dict[str, Followed] = {}
        # Every input: the outputs of a converter without ``inputs``, unlabelled; every
        # input's as it is found.
        self._follow('' if self._every else self._input)
        self.create_subscription(
            DiagnosticArray, '/diagnostics', self.on_diagnostics, QoSProfile(depth=10))
        self._timer = self.create_timer(self._min_interval, self.on_timer)
        # On the steady clock, so that it runs under a paused use_sim_time clock too.
        self._watch = self.create_timer(
            WATCH_PERIOD, self.watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        first = self._followed['' if self._every else self._input]
        for line in (
                f'monitor: {topic_group(first.base)} and /diagnostics; Ctrl-C to stop',
                'monitor: t = time shown, s since start; angles in degrees; '
                f'at most {self._rate} lines a second per kind'):
            self._print_lines(fit(line, indent=9))

    def _follow(self, name: str, array: bool = False) -> None:
        """Subscribe to the outputs of input ``name``, once; say so when it is labelled."""
        if name in self._followed:
            if array:
                self._mark_array(self._followed[name])
            return
        label = input_label(name, [f.label for f in self._followed.values()]) if (
            self._every and name) else ''
        followed = Followed(self._converter, name, label)
        followed.array = array
        self._followed[name] = followed
        # Best effort receives from the converter's reliable (or best-effort) publishers.
        qos = qos_profile_sensor_data
        self.create_subscription(Vector3Stamped, followed.topics[0],
                                 lambda msg: self.on_euler(msg, name), qos)
        self.create_subscription(Vector3Stamped, followed.topics[1],
                                 lambda msg: self.on_axis_angle(msg, name), qos)
        self.create_subscription(DiagnosticArray, followed.topics[2],
                                 lambda msg: self.on_singularity(msg, name), qos)
        for topic in UNCERTAINTY_TOPICS:
            self.create_subscription(
                Vector3Stamped, f'{followed.base}/{topic}',
                lambda msg, attribute=topic[6:]: setattr(self._followed[name], attribute, msg),
                qos)
        if label:
            if len(self._followed) == 2:     # the first input found beside ''
                self._print_lines(fit(
                    f'monitor: {self._converter} has inputs: lines of input N start N:; '
                    f'at most {self._rate} lines a second per input and kind', indent=9))
            named = name if label == name else f'{name} as {label}'
            topics = ('singularity',) if array else OUTPUT_TOPICS
            self._print_lines(fit(
                f'monitor: found input {named}: {topic_group(followed.base, topics)}',
                indent=9))
        if array:
            self._print_lines(array_line(self._converter, name, followed.base))

    def _mark_array(self, followed: Followed) -> None:
        """Note that ``followed`` is a pose_array input, and say so once."""
        if not followed.array:
            followed.array = True
            self._print_lines(array_line(self._converter, followed.name, followed.base))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _shown(self) -> float:
        """Return the time now in seconds since the origin: the time of a line shown now."""
        return self._now() - self._origin

    def _print_lines(self, lines: List[str]) -> None:
        # One write for all lines, so that lines of other processes on the terminal do not
        # land in the middle of ours.
        self._out.write(''.join(line + '\n' for line in lines))
        self._out.flush()

    def _seen(self) -> None:
        """Note that the converter is there; say so if it was said to be missing."""
        self._last_seen = self._monotonic()
        if self._missing is not None:
            self._missing = None
            self._print_lines([f'monitor: found {self._converter}'[:WIDTH]])

    def on_euler(self, msg: Vector3Stamped, name: str = '') -> None:
        """Keep the latest Euler angles of input ``name``."""
        self._seen()
        self._followed[name].euler = msg

    def on_axis_angle(self, msg: Vector3Stamped, name: str = '') -> None:
        """Keep the latest rotation vector of input ``name``."""
        self._seen()
        self._followed[name].axis_angle = msg

    def on_singularity(self, msg: DiagnosticArray, name: str = '') -> None:
        """Print each singularity report, at most ``lines_per_second`` a second per kind."""
        self._seen()
        followed = self._followed[name]
        key = stamp_key(msg.header)
        now = self._monotonic()
        for status in msg.status:
            level = level_name(status.level)
            followed.levels[key] = level
            if len(followed.levels) > _RECENT:
                followed.levels.pop(next(iter(followed.levels)))
            # Per input too: a busy input never holds back another's report of a kind.
            passed = self._throttle.offer(
                (name, message_kind(level, status.message)), (status, name), now)
            if passed is not None:
                self._print_singularity(*passed)

    def _print_singularity(self, item: Tuple[DiagnosticStatus, str], hidden: int) -> None:
        status, name = item
        self._print_lines(format_singularity(status, self._shown(), hidden,
                                             self._followed[name].label))

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Print the converter's conversion status when it changes; note other converters."""
        for status in msg.status:
            name = input_of_status(self._converter, status.name)
            if name is None and is_summary_of(self._converter, status.name):
                self._print_node_settings({kv.key: kv.value for kv in status.values})
                continue
            if name is None:
                other = converter_of(status.name)
                if other is not None and other not in (self._converter,
                                                       self._converter.lstrip('/')):
                    self._others[other] = None
                continue
            self._seen()
            self._inputs[name] = None
            values = {kv.key: kv.value for kv in status.values}
            array = values.get('input type') == 'pose_array'
            if self._every and (name == '' or INPUT_NAME.fullmatch(name)):
                self._follow(name, array)
            followed = self._followed.get(name)
            if followed is None:
                continue
            followed.sequence = values.get('euler sequence', followed.sequence)
            followed.unit = values.get('angle unit', followed.unit)
            if array:
                self._mark_array(followed)
            self._print_status(status, values)
        self._check_input()

    def _print_status(self, status: DiagnosticStatus, values: Dict[str, str]) -> None:
        """Print a status of an input followed, unless it is the last one but for its time."""
        seconds = self._shown()
        lines = status_lines(status, seconds)
        # One key for the names of the single input's status; each input's own otherwise.
        key = '' if input_of_status(self._converter, status.name) == '' else status.name
        body = [lines[0].split('  ', 1)[-1]] + lines[1:]
        changed = []
        for line in settings_lines(values):
            # Each input's own, but DDS security, which is the node's: shown once.
            kind = (('', line) if line.startswith(SECURITY_LINE) else
                    ('', LIFECYCLE_LINE) if line.startswith(LIFECYCLE_LINE) else
                    (key, line.split()[1]))
            if self._settings.get(kind) != line:
                self._settings[kind] = line
                changed.extend(indented(line, seconds))
        if body == self._last_statuses.get(key) and not changed:
            return
        self._last_statuses[key] = body
        self._print_lines(lines + changed)

    def _print_node_settings(self, values: Dict[str, str]) -> None:
        """Print the node-wide settings of a summary (DDS security, lifecycle state) on change."""
        for line in settings_lines(values):
            kind = ('', LIFECYCLE_LINE) if line.startswith(LIFECYCLE_LINE) else ('', line)
            if (line.startswith((SECURITY_LINE, LIFECYCLE_LINE))
                    and self._settings.get(kind) != line):
                self._settings[kind] = line
                self._print_lines(indented(line, self._shown()))

    def _check_input(self) -> None:
        """Say once (again when they change) which inputs exist when ``input`` is not one."""
        if self._every or not self._inputs or self._input in self._inputs:
            return
        inputs = sorted(self._inputs)
        if inputs != self._said_inputs:
            self._said_inputs = inputs
            self._print_lines(no_such_input_line(self._converter, self._input, inputs))

    def _find_inputs(self) -> None:
        """Follow every input whose outputs are in the graph."""
        head = self._converter + '/'
        found: Dict[str, set] = {}
        for topic, _ in self.get_topic_names_and_types():
            if topic.startswith(head):
                name, _, output = topic[len(head):].partition('/')
                found.setdefault(name, set()).add(output)
        for name, outputs in found.items():
            if INPUT_NAME.fullmatch(name) and outputs & set(OUTPUT_TOPICS + ARRAY_TOPICS):
                self._follow(name, 'euler_array' in outputs)
        single = self._followed.get('')
        if single is not None and {'euler_array', 'quaternions'} & set(found):
            self._mark_array(single)

    def watch(self) -> None:
        """Say in one line when nothing has come from the converter for a while."""
        if self._every:
            self._find_inputs()
        if any(self.count_publishers(topic) for followed in self._followed.values()
               for topic in followed.topics):
            self._seen()
            return
        waited = self._monotonic() - self._last_seen
        others = sorted(self._others)
        if waited >= MISSING_AFTER and self._missing != others:
            self._missing = others
            self._print_lines([missing_line(self._converter, MISSING_AFTER, others)])

    def on_timer(self) -> None:
        """Print the singularity reports whose turn has come, then each latest conversion."""
        for item, hidden in self._throttle.due(self._monotonic()):
            self._print_singularity(item, hidden)
        for followed in self._followed.values():
            euler = followed.euler
            if euler is None or euler is followed.printed_euler:
                continue
            followed.printed_euler = euler
            level = followed.levels.get(stamp_key(euler.header), 'OK')
            self._print_lines(format_live_line(
                euler, followed.axis_angle, followed.sequence, followed.unit, level,
                self._shown(), followed.label, followed.stddev, followed.rate))


def usage() -> str:
    """Return the ``--help`` text, with every parameter of :data:`PARAMETERS`."""
    return USAGE.format(parameters='\n'.join(help_rows(PARAMETERS)),
                        after=number(MISSING_AFTER, 'g'))


USAGE = """\
usage: monitor [-h] [--ros-args [-p NAME:=VALUE]... [--params-file FILE]]

Print a converter's outputs as readable lines, live: the latest conversion, each
singularity report, and the converter's status on /diagnostics when it changes. Times are
when monitor shows each line, in seconds since it started. After {after} s with nothing from
the converter it says so in one line, with the converters whose status is on /diagnostics.

Watch any converter by its node name: -p converter:=/NAMESPACE/NAME. Without input, monitor
follows every input of it: <converter>/euler, <converter>/axis_angle and
<converter>/singularity of a converter with one input; <converter>/N/... of each input N of
a converter with several, found on its status or in the graph, also later, each line
labelled N: (a long name shortened, e.g. front~_imu). -p input:=N follows input N only. A
pose_array input shows its singularity reports and status only.

parameters (default):
{parameters}

examples:
  monitor --ros-args -p converter:=/robot1/imu_conv
  monitor --ros-args -p converter:=/robot1/imu_conv -p input:=front_imu"""


def check_command_line(argv: Sequence[str]) -> List[str]:
    """Check monitor's command line with its table; return the warnings for its log."""
    return check_arguments(PARAMETERS, argv, 'rot_convert_monitor')


def main(args: Optional[List[str]] = None) -> None:
    """Run the node until SIGINT or SIGTERM; exit 0 either way, 2 for a bad parameter."""
    if wants_help(sys.argv if args is None else args):
        print_help(usage())
        return
    run('monitor', lambda warnings: Monitor(start_up_warnings=warnings), check_command_line,
        args)


if __name__ == '__main__':
    main()
