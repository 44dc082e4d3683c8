"""
The ``monitor`` node: print the converter's outputs as readable lines, live.

It subscribes to ``<converter>/euler``, ``<converter>/axis_angle``,
``<converter>/singularity`` (``<converter>/N/...`` for ``input`` N of a converter with
several; with ``*``, those of every input it finds, from their statuses on ``/diagnostics``
and their topics in the graph, also inputs that appear later) and ``/diagnostics`` and
prints, in lines of at most 100 columns whatever the input (long names, huge numbers), each
starting with the time (``t=+12.350 s``) and, with ``*``, the input's label (``odom:``; see
:func:`input_label`):

* at most ``lines_per_second`` lines a second of the latest conversion of each input: Euler
  angles and axis-angle, both in degrees, and the level of that message's singularity
  report;
* each singularity report, throttled per input and kind (level and the words that name the
  condition, so gimbal lock never hides near gimbal lock, and one busy input never hides
  another's): at most ``lines_per_second`` a second of each; the last one held back is
  printed when its turn comes, with how many of its kind were not shown;
* the converter's conversion status on ``/diagnostics`` (``<converter>: conversion``, or the
  bare ``<node name>: conversion`` of older converters; ``<converter>: N conversion`` for
  ``input`` N of a converter with several, and every input's with ``*``), when it differs
  from the last one
  printed but for its time: level and message, then the counts since start that are not
  zero; then each of its settings (input, outputs, convention, frames, DDS security) the
  first time and again when it changes;
* one line when nothing has come from the converter for :data:`MISSING_AFTER` seconds (no
  publisher of its topics, no status of it), naming the converters whose status is on
  ``/diagnostics``, and one when it is found after that.

The time is when monitor received the message, in seconds of the node clock since
``time_origin``, not the message's header stamp: a stamp is the publisher's, and may be 0
(``ros2 topic pub``), from a recording or from another machine's clock. The stamps still
pair the Euler angles, axis-angle and singularity report of one input.

Angles are in degrees everywhere in these lines, whatever ``angle_unit`` the converter
publishes in; only the text of a singularity report, which comes from the converter, names
its own unit.
"""

import math
import re
import sys
import time
from typing import (Any, Callable, Collection, Dict, Hashable, List, Optional, TextIO,
                    Tuple)

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rot_convert.cli.display import fit
from rot_convert.cli.display import fixed
from rot_convert.cli.display import number
from rot_convert.cli.display import relative_time
from rot_convert.cli.display import WIDTH
from rot_convert.node.messages import level_name
from rot_convert.node.params import INPUT_NAME
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import spin_node
from rot_convert.node.runtime import wants_help

#: How many recent stamps keep their singularity level for the live line.
_RECENT = 64

#: The converter's topics monitor reads, under its name.
OUTPUT_TOPICS = ('euler', 'axis_angle', 'singularity')

#: Seconds with nothing from the converter (no publisher of its topics, no message of it)
#: before monitor says so.
MISSING_AFTER = 3.0

#: Seconds between two looks at the graph for the converter's topics.
WATCH_PERIOD = 0.5

#: What the name of a converter's status on ``/diagnostics`` ends with.
CONVERSION_SUFFIX = ': conversion'

#: Keys of the conversion status that are settings, not counts: shown when they change.
SETTING_KEYS = ('input type', 'input topic', 'input publishers', 'euler sequence', 'angle unit',
                'quaternion sign', 'unwrap euler', 'outputs', 'convention', 'frames',
                'security')

#: Counts shown on the first line of a status summary, zero or not.
MAIN_KEYS = ('received', 'converted', 'rejected')

#: Most columns of the label that names the input of a line with ``input:=*``, ``:`` not
#: counted: a live line with a label this long stays one line.
LABEL_WIDTH = 10

_NUMBER = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?', re.IGNORECASE)


def stamp_key(header: Any) -> tuple:
    """Return a hashable key of a header: (sec, nanosec, frame_id)."""
    return (header.stamp.sec, header.stamp.nanosec, header.frame_id)


def input_label(name: str, taken: Collection[str] = ()) -> str:
    """
    Return the label of input ``name`` on its lines: at most :data:`LABEL_WIDTH` columns.

    A longer name keeps its head and tail around a ``~`` (``front_left_imu`` is
    ``front~_imu``), which no input name has, so a label never is another input's name; one
    already in ``taken`` (two long names alike at both ends) ends with ``~2``, ``~3``, ...
    instead. Status lines and the line that says an input is followed name it in full.
    """
    if len(name) <= LABEL_WIDTH:
        return name
    head = LABEL_WIDTH // 2
    label = f'{name[:head]}~{name[head + 1 - LABEL_WIDTH:]}'
    count = 1
    while label in taken:
        count += 1
        label = f'{name[:LABEL_WIDTH - 1 - len(str(count))]}~{count}'
    return label


def format_live_line(euler: Vector3Stamped, axis_angle: Optional[Vector3Stamped],
                     sequence: str, unit: str, level: str, seconds: float,
                     label: str = '') -> List[str]:
    """
    Return the live line: ``seconds`` (since the origin), Euler angles, axis-angle, level.

    ``unit`` is the unit of ``euler`` (``rad`` or ``deg``); the line is in degrees. The
    axis-angle part is left out when ``axis_angle`` is not of the same message. Any numbers
    fit: one too large for its column is written with an exponent.

    ``label`` names the input (``input:=*``): the line then starts with ``label:`` after
    the time, and is narrower to make room for it (no word ``euler`` before the sequence,
    Euler angles in 7 columns, the axis to 2 decimals), so that it stays one line.
    """
    v = euler.vector
    to_deg = 1.0 if unit == 'deg' else 180.0 / math.pi
    columns, decimals = (7, 2) if label else (8, 3)
    angles = ' '.join(fixed(a * to_deg, columns, 2) for a in (v.x, v.y, v.z))
    prefix = f'{relative_time(seconds)}  ' + (f'{label}: ' if label else '')
    line = f'{prefix}{"" if label else "euler "}{sequence} {angles}'
    if axis_angle is not None and stamp_key(axis_angle.header) == stamp_key(euler.header):
        r = axis_angle.vector
        theta = math.hypot(r.x, r.y, r.z)
        if 0.0 < theta < math.inf:
            axis = ' '.join(fixed(c / theta, decimals + 3, decimals) for c in (r.x, r.y, r.z))
        else:
            axis = 'undefined'
        line += f'  angle {fixed(math.degrees(theta), 6, 2)} axis {axis}'
    return fit(f'{line}  {level}', indent=len(prefix))


def message_kind(level: str, message: str) -> Tuple[str, ...]:
    """
    Return the kind of a singularity report: its level and the words that name each part.

    A report's message joins its parts with ``'; '``; the kind of a part is its text
    before the first ``':'``, without numbers, at most six words (``'near gimbal lock of
    xyz'``, ``'input rejected (non_finite)'``), so reports that differ only in their figures
    are of one kind and different conditions never are.
    """
    parts = []
    for part in message.split('; '):
        head = _NUMBER.sub('#', part.split(':', 1)[0])
        parts.append(' '.join(head.split()[:6]))
    return (level, *parts)


class KindThrottle:
    """
    Let at most one item of each kind through per ``interval`` seconds, and hide none.

    :meth:`offer` returns ``(item, hidden)`` to print now, or None when the item is held
    back; :meth:`due` returns the held items whose turn has come, each the latest of its
    kind, with ``hidden`` the number of items of that kind that were held and never shown.
    """

    def __init__(self, interval: float) -> None:
        self.interval = interval
        self._last: Dict[Hashable, float] = {}
        self._held: Dict[Hashable, Any] = {}
        self._count: Dict[Hashable, int] = {}

    def offer(self, kind: Hashable, item: Any, now: float) -> Optional[Tuple[Any, int]]:
        """Return ``(item, hidden)`` if ``item`` may be printed now, else hold it."""
        if now - self._last.get(kind, -math.inf) >= self.interval:
            self._last[kind] = now
            self._held.pop(kind, None)
            return item, self._count.pop(kind, 0)
        self._held[kind] = item
        self._count[kind] = self._count.get(kind, 0) + 1
        return None

    def due(self, now: float) -> List[Tuple[Any, int]]:
        """Return the held items whose interval has passed, oldest kind first."""
        ready = []
        for kind in list(self._held):
            if now - self._last[kind] >= self.interval:
                self._last[kind] = now
                ready.append((self._held.pop(kind), self._count.pop(kind) - 1))
        return ready

    def pending(self) -> int:
        """Return how many items are held back or counted and not yet reported."""
        return sum(self._count.values())


def format_singularity(status: DiagnosticStatus, seconds: float, hidden: int = 0,
                       label: str = '') -> List[str]:
    """
    Return the lines of one singularity report, with how many of its kind were hidden.

    ``label`` names the input (``input:=*``): ``label:`` after the time, before the level.
    """
    labelled = f'{label}: ' if label else ''
    prefix = f'{relative_time(seconds)}  {labelled}{level_name(status.level):<5}  '
    text = prefix + status.message
    if status.hardware_id:
        text += f' [{status.hardware_id}]'
    if hidden:
        text += f' (+{hidden} earlier of this kind not shown)'
    return fit(text, indent=len(prefix))


def _count_text(key: str, value: str) -> str:
    if key == 'input rate (Hz)':
        return f'input rate {value} Hz' if value != 'unknown' else 'input rate unknown'
    return f'{key} {value}'


def status_lines(status: DiagnosticStatus, seconds: float) -> List[str]:
    """
    Return the lines of a conversion status without its settings, each at most 100 columns.

    The first line has the time, name, level and message; the next the counts since start
    (``received``, ``converted``, ``rejected``, the input rate), then every other count that
    is not zero.
    """
    values = {kv.key: kv.value for kv in status.values}
    prefix = relative_time(seconds) + '  '
    indent = ' ' * len(prefix)
    head = f'{prefix}{status.name}  {level_name(status.level)}'
    if status.message:
        head += f'  {status.message}'
    counts = [_count_text(k, values[k]) for k in MAIN_KEYS if k in values]
    if 'input rate (Hz)' in values:
        counts.append(_count_text('input rate (Hz)', values['input rate (Hz)']))
    others = [_count_text(k, v) for k, v in values.items()
              if k not in MAIN_KEYS and k not in SETTING_KEYS and k != 'input rate (Hz)'
              and v not in ('0', '', 'False', 'false')]
    lines = fit(head, indent=len(indent) + 2)
    for part in (counts, others):
        if part:
            lines.extend(fit(indent + ', '.join(part), indent=len(indent)))
    return lines


def settings_lines(values: Dict[str, str]) -> List[str]:
    """
    Return the converter's settings from the key/values of its conversion status.

    One line each, unwrapped and not indented: its input, its outputs, their convention,
    the frame conversion, its DDS security; a line whose keys are missing is left out.
    """
    lines = []
    if 'input type' in values or 'input topic' in values:
        text = (f'converter: input {values.get("input type", "?")} on '
                f'{values.get("input topic", "?")}')
        if 'input publishers' in values:
            text += f' ({values["input publishers"]} publishers)'
        lines.append(text)
    if 'outputs' in values:
        lines.append(f'converter: outputs {values["outputs"]}')
    if 'convention' in values:
        lines.append(f'converter: publishes {values["convention"]}')
    if 'frames' in values:
        lines.append(f'converter: frames {values["frames"]}')
    if 'security' in values:
        lines.append(f'converter: DDS security {values["security"]}')
    return lines


def format_diagnostics(status: DiagnosticStatus, seconds: float, settings: bool = True
                       ) -> List[str]:
    """Return the lines of a conversion status, with its settings when ``settings``."""
    lines = status_lines(status, seconds)
    if settings:
        values = {kv.key: kv.value for kv in status.values}
        for line in settings_lines(values):
            lines.extend(indented(line, seconds))
    return lines


def indented(text: str, seconds: float) -> List[str]:
    """Return ``text`` as the continuation of a line that starts with the time ``seconds``."""
    indent = len(relative_time(seconds)) + 2
    return fit(' ' * indent + text, indent=indent)


def status_names(converter: str, input_name: str = '') -> Tuple[str, ...]:
    """
    Return the names the conversion status of ``converter`` may have on ``/diagnostics``.

    ``converter`` is the fully qualified node name (``/rot_convert``); the status is
    ``'/rot_convert: conversion'``, or ``'rot_convert: conversion'`` from converters that
    name it by their bare node name. Input N of a converter with several has
    ``'/rot_convert: N conversion'``.
    """
    full = '/' + converter.strip('/')
    if input_name not in ('', '*'):
        return (f'{full}: {input_name} conversion',)
    return (f'{full}: conversion', f'{full.rsplit("/", 1)[-1]}: conversion')


def converter_of(status_name: str) -> Optional[str]:
    """
    Return the converter a ``'<name>: conversion'`` status is of, or None.

    The status of input N of a converter with several, ``'<name>: N conversion'``, is of
    ``<name>`` too.
    """
    if status_name.endswith(CONVERSION_SUFFIX) and len(status_name) > len(CONVERSION_SUFFIX):
        return status_name[:-len(CONVERSION_SUFFIX)]
    name, sep, rest = status_name.partition(': ')
    if sep and name and rest.endswith(' conversion') and ' ' not in rest[:-len(' conversion')]:
        return name
    return None


def missing_line(converter: str, seconds: float, others: List[str]) -> str:
    """
    Return the one line that says nothing came from ``converter`` for ``seconds`` seconds.

    It names the converters whose status is on ``/diagnostics`` (``others``), as many as
    fit in 100 columns, and how many more there are.
    """
    head = f'monitor: no {converter} for {number(seconds, "g")} s; '
    if not others:
        return fit(head + 'no converter status on /diagnostics')[0]
    head += 'converters on /diagnostics: '
    for shown in range(len(others), 0, -1):
        more = len(others) - shown
        line = head + ', '.join(others[:shown]) + (f' (+{more} more)' if more else '')
        if len(line) <= WIDTH:
            return line
    return fit(f'{head}{others[0]}' + (f' (+{len(others) - 1} more)' if len(others) > 1
                                       else ''))[0]


#: The parameters of the node: name, default, description, ``help`` text. All read-only.
PARAMETERS = (
    ('converter', '/rot_convert', 'fully qualified name of the converter node',
     'fully qualified name of the converter node to watch'),
    ('input', '', 'input of a converter with several to follow: N (its outputs ~/N/... and '
     "status '<converter>: N conversion'), * (every input, found from its status and "
     "topics, also later; each line names its input 'N:'), or '' (the single input of a "
     'converter without inputs)',
     'input N of a converter with inputs; * every input, found also later, each line '
     "labelled 'N:'; '' none"),
    ('lines_per_second', 5.0, 'at most this many live lines a second of each input, and as '
     'many singularity lines of each input and kind',
     'live lines per input, singularity lines per input and kind, a second (0.1 to 1000)'),
    ('time_origin', 0.0, 'time 0 of the printed times, in seconds of the node clock '
     '(0.0: when the monitor starts)',
     'time 0 of the printed times, s of the node clock (0.0: monitor start)'),
)


class Followed:
    """
    One input monitor follows: its topics, label, latest conversion and recent levels.

    ``name`` is '' for the single input of a converter without ``inputs``; ``label`` is ''
    unless monitor follows every input (``input:=*``).
    """

    def __init__(self, converter: str, name: str, label: str) -> None:
        self.name = name
        self.label = label
        self.base = f'{converter}/{name}' if name else converter
        self.topics = tuple(f'{self.base}/{topic}' for topic in OUTPUT_TOPICS)
        self.sequence = 'xyz'
        self.unit = 'rad'
        self.euler: Optional[Tuple[Vector3Stamped, float]] = None
        self.axis_angle: Optional[Vector3Stamped] = None
        self.printed_euler: Optional[Vector3Stamped] = None
        self.levels: Dict[tuple, str] = {}


class Monitor(Node):
    """Print the converter's outputs, throttled per kind, in lines of at most 100 columns."""

    def __init__(self, node_name: str = 'rot_convert_monitor', out: TextIO = sys.stdout,
                 monotonic: Callable[[], float] = time.monotonic, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        for name, default, description, _ in PARAMETERS:
            ranges = {'floating_point_range': [FloatingPointRange(
                from_value=0.1, to_value=1000.0)]} if name == 'lines_per_second' else {}
            self.declare_parameter(name, default, ParameterDescriptor(
                description=description, read_only=True, **ranges))
        self._out = out
        self._monotonic = monotonic
        converter = '/' + self.get_parameter('converter').value.strip('/')
        self._converter = converter
        self._min_interval = 1.0 / self.get_parameter('lines_per_second').value
        origin = self.get_parameter('time_origin').value
        if not math.isfinite(origin):
            self.get_logger().warning(
                f'time_origin {origin} is not a finite number; times count from the start')
            origin = 0.0
        self._origin = origin if origin != 0.0 else self._now()
        self._throttle = KindThrottle(self._min_interval)
        self._settings: Dict[Tuple[str, int], str] = {}
        self._input = self.get_parameter('input').value.strip('/')
        self._every = self._input == '*'
        self._status_names = status_names(converter, self._input)
        self._others: Dict[str, None] = {}
        self._last_statuses: Dict[str, List[str]] = {}
        self._last_seen = monotonic()
        self._missing: Optional[List[str]] = None   # the converters named when last missed
        self._followed: Dict[str, Followed] = {}
        # With ``*``: the outputs of a converter without ``inputs``, unlabelled; every
        # input's as it is found.
        self._follow('' if self._every else self._input)
        self.create_subscription(
            DiagnosticArray, '/diagnostics', self.on_diagnostics, QoSProfile(depth=10))
        self._timer = self.create_timer(self._min_interval, self.on_timer)
        # On the steady clock, so that it runs under a paused use_sim_time clock too.
        self._watch = self.create_timer(
            WATCH_PERIOD, self.watch, clock=Clock(clock_type=ClockType.STEADY_TIME))
        rate = number(self.get_parameter('lines_per_second').value, 'g')
        if self._every:
            lines = [f'monitor: {converter}/*/{{euler,axis_angle,singularity}} and /diagnostics; '
                     'Ctrl-C to stop',
                     'monitor: t = time received, s since start; angles in degrees; '
                     '* = every input N, as found',
                     'monitor: lines of input N start N:; '
                     f'at most {rate} lines a second per input and kind']
        else:
            lines = [f'monitor: {self._followed[self._input].base}'
                     '/{euler,axis_angle,singularity} and /diagnostics; Ctrl-C to stop',
                     'monitor: t = time received, s since start; angles in degrees; '
                     f'at most {rate} lines a second per kind']
        for line in lines:
            self._print_lines(fit(line, indent=9))

    def _follow(self, name: str) -> None:
        """Subscribe to the outputs of input ``name``, once; say so with ``*``."""
        if name in self._followed:
            return
        label = input_label(name, [f.label for f in self._followed.values()]) if (
            self._every) else ''
        followed = Followed(self._converter, name, label)
        self._followed[name] = followed
        # Best effort receives from the converter's reliable (or best-effort) publishers.
        qos = qos_profile_sensor_data
        self.create_subscription(Vector3Stamped, followed.topics[0],
                                 lambda msg: self.on_euler(msg, name), qos)
        self.create_subscription(Vector3Stamped, followed.topics[1],
                                 lambda msg: self.on_axis_angle(msg, name), qos)
        self.create_subscription(DiagnosticArray, followed.topics[2],
                                 lambda msg: self.on_singularity(msg, name), qos)
        if label:
            named = name if label == name else f'{name} as {label}'
            self._print_lines(fit(
                f'monitor: found input {named}: {followed.base}'
                '/{euler,axis_angle,singularity}', indent=9))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _received(self) -> float:
        """Return the time now in seconds since the origin, and note the converter seen."""
        self._seen()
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
        """Keep the latest Euler angles of input ``name`` and when they came."""
        self._followed[name].euler = (msg, self._received())

    def on_axis_angle(self, msg: Vector3Stamped, name: str = '') -> None:
        """Keep the latest rotation vector of input ``name``."""
        self._seen()
        self._followed[name].axis_angle = msg

    def on_singularity(self, msg: DiagnosticArray, name: str = '') -> None:
        """Print each singularity report, at most ``lines_per_second`` a second per kind."""
        followed = self._followed[name]
        key = stamp_key(msg.header)
        seconds = self._received()
        now = self._monotonic()
        for status in msg.status:
            level = level_name(status.level)
            followed.levels[key] = level
            if len(followed.levels) > _RECENT:
                followed.levels.pop(next(iter(followed.levels)))
            # Per input too: a busy input never holds back another's report of a kind.
            passed = self._throttle.offer(
                (name, message_kind(level, status.message)), (status, seconds, name), now)
            if passed is not None:
                self._print_singularity(*passed)

    def _print_singularity(self, item: Tuple[DiagnosticStatus, float, str], hidden: int
                           ) -> None:
        status, seconds, name = item
        self._print_lines(format_singularity(status, seconds, hidden,
                                             self._followed[name].label))

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Print the converter's conversion status when it changes; note other converters."""
        for status in msg.status:
            name = self._input_of(status.name)
            if name is None:
                other = converter_of(status.name)
                if other is not None:
                    self._others[other] = None
                continue
            if self._every and INPUT_NAME.fullmatch(name):
                self._follow(name)
            seconds = self._received()
            values = {kv.key: kv.value for kv in status.values}
            followed = self._followed.get(name)
            if followed is not None:
                followed.sequence = values.get('euler sequence', followed.sequence)
                followed.unit = values.get('angle unit', followed.unit)
            lines = status_lines(status, seconds)
            # One key for the names of the status followed; each input's own with ``*``.
            key = '' if status.name in self._status_names else status.name
            # Unchanged but for the time: nothing to show.
            body = [lines[0].split('  ', 1)[-1]] + lines[1:]
            changed = []
            for index, text in enumerate(settings_lines(values)):
                if self._settings.get((key, index)) != text:
                    self._settings[(key, index)] = text
                    changed.extend(indented(text, seconds))
            if body == self._last_statuses.get(key) and not changed:
                continue
            self._last_statuses[key] = body
            self._print_lines(lines + changed)

    def _input_of(self, status_name: str) -> Optional[str]:
        """
        Return the input a status followed is of ('' for a converter without inputs).

        None for any other status: of another converter, its summary, or, unless monitor
        follows every input (``*``), of another input.
        """
        if status_name in self._status_names:
            return self._input if not self._every else ''
        head = self._converter + ': '
        if self._every and status_name.startswith(head) and status_name.endswith(
                ' conversion'):
            return status_name[len(head):-len(' conversion')]
        return None

    def _find_inputs(self) -> None:
        """Follow every input whose outputs are in the graph (``*``)."""
        head = self._converter + '/'
        for topic, _ in self.get_topic_names_and_types():
            if not topic.startswith(head):
                continue
            name, _, output = topic[len(head):].partition('/')
            if output in OUTPUT_TOPICS and INPUT_NAME.fullmatch(name):
                self._follow(name)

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
            if followed.euler is None or followed.euler[0] is followed.printed_euler:
                continue
            euler, seconds = followed.euler
            followed.printed_euler = euler
            level = followed.levels.get(stamp_key(euler.header), 'OK')
            self._print_lines(format_live_line(
                euler, followed.axis_angle, followed.sequence, followed.unit, level, seconds,
                followed.label))


def usage() -> str:
    """Return the ``--help`` text, with every parameter of :data:`PARAMETERS`."""
    rows = []
    for name, default, _, text in PARAMETERS:
        rows.extend(fit(f'  {f"{name} ({default})":<25}  {text}', indent=29))
    return USAGE.format(parameters='\n'.join(rows), after=number(MISSING_AFTER, 'g'))


USAGE = """\
usage: monitor [-h] [--ros-args [-p NAME:=VALUE]...]

Print the converter's outputs as readable lines, live: the latest conversion, each
singularity report, and the converter's status on /diagnostics when it changes. Times are
when monitor received each message. After {after} s with nothing from the converter it says so
in one line, with the converters whose status is on /diagnostics.

topics: <converter>/euler, <converter>/axis_angle, <converter>/singularity, /diagnostics;
<converter>/N/... for input N; with input:='*' those of every input found, on its status or
in the graph, also later, each line labelled N: (a long name shortened, e.g. front~_imu)

parameters (default; read-only):
{parameters}

examples:
  monitor --ros-args -p converter:=/robot1/imu_conv
  monitor --ros-args -p input:='*'"""


def main(args: Optional[List[str]] = None) -> None:
    """Run the node until SIGINT or SIGTERM; exit with status 0 either way."""
    if wants_help(sys.argv if args is None else args):
        print_help(usage())
        return
    spin_node(Monitor, args)


if __name__ == '__main__':
    main()
