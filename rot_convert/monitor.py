"""
The ``monitor`` node: print the converter's outputs as readable lines, live.

It subscribes to ``<converter>/euler``, ``<converter>/axis_angle``,
``<converter>/singularity`` and ``/diagnostics`` and prints, in lines of at most 100
columns, each starting with the time in seconds since ``time_origin`` (``t=+12.350 s``):

* at most ``lines_per_second`` lines a second of the latest conversion: Euler angles and
  axis-angle, both in degrees, and the level of that message's singularity report;
* each singularity report, throttled per kind (level and the words that name the
  condition, so gimbal lock never hides near gimbal lock): at most ``lines_per_second`` a
  second of each kind; the last one held back is printed when its turn comes, with how many
  of its kind were not shown;
* the converter's conversion status on ``/diagnostics`` (``<converter>: conversion``, or the
  bare ``<node name>: conversion`` of older converters) on a few short lines: level and
  message, then the counts since start that are not zero; its settings (sequence, unit,
  ...) only when they change.

Angles are in degrees everywhere in these lines, whatever ``angle_unit`` the converter
publishes in; only the text of a singularity report, which comes from the converter, names
its own unit.
"""

import math
import re
import sys
import time
from typing import Any, Callable, Dict, Hashable, List, Optional, TextIO, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rot_convert.display import fit
from rot_convert.display import number
from rot_convert.display import relative_time
from rot_convert.messages import level_name
from rot_convert.runtime import print_help
from rot_convert.runtime import spin_node
from rot_convert.runtime import wants_help

#: How many recent stamps keep their singularity level for the live line.
_RECENT = 64

#: Keys of the conversion status that are settings, not counts: shown when they change.
SETTING_KEYS = ('input type', 'input topic', 'input publishers', 'euler sequence', 'angle unit',
                'quaternion sign', 'unwrap euler', 'outputs', 'convention')

#: Counts shown on the first line of a status summary, zero or not.
MAIN_KEYS = ('received', 'converted', 'rejected')

_NUMBER = re.compile(r'[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?', re.IGNORECASE)


def stamp_key(header: Any) -> tuple:
    """Return a hashable key of a header: (sec, nanosec, frame_id)."""
    return (header.stamp.sec, header.stamp.nanosec, header.frame_id)


def stamp_seconds(header: Any) -> float:
    """Return the stamp of a header in seconds."""
    return header.stamp.sec + header.stamp.nanosec * 1e-9


def format_live_line(euler: Vector3Stamped, axis_angle: Optional[Vector3Stamped],
                     sequence: str, unit: str, level: str, origin: float = 0.0) -> str:
    """
    Return one live line: time since ``origin``, Euler angles, axis-angle, level.

    ``unit`` is the unit of ``euler`` (``rad`` or ``deg``); the line is in degrees. The
    axis-angle part is left out when ``axis_angle`` is not of the same message.
    """
    v = euler.vector
    to_deg = 1.0 if unit == 'deg' else 180.0 / math.pi
    angles = ' '.join(number(a * to_deg, '8.2f') for a in (v.x, v.y, v.z))
    line = f'{relative_time(stamp_seconds(euler.header) - origin)}  euler {sequence} {angles}'
    if axis_angle is not None and stamp_key(axis_angle.header) == stamp_key(euler.header):
        r = axis_angle.vector
        theta = math.sqrt(r.x * r.x + r.y * r.y + r.z * r.z)
        if theta > 0.0:
            axis = ' '.join(number(c / theta, '6.3f') for c in (r.x, r.y, r.z))
        else:
            axis = 'undefined'
        line += f'  angle {number(math.degrees(theta), "6.2f")} axis {axis}'
    return f'{line}  {level}'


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


def format_singularity(status: DiagnosticStatus, stamp: float, origin: float,
                       hidden: int = 0) -> List[str]:
    """Return the lines of one singularity report, with how many of its kind were hidden."""
    prefix = f'{relative_time(stamp - origin)}  {level_name(status.level):<5}  '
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


def format_diagnostics(status: DiagnosticStatus, stamp: float, origin: float,
                       settings: bool = True) -> List[str]:
    """
    Return the summary lines of a conversion status, each at most 100 columns.

    The first line has the time, name, level and message; the next the counts since start
    (``received``, ``converted``, ``rejected``, the input rate, then every other count that
    is not zero); with ``settings`` a last line has the converter's settings.
    """
    values = {kv.key: kv.value for kv in status.values}
    prefix = relative_time(stamp - origin) + '  '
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
    if counts:
        lines.extend(fit(indent + ', '.join(counts), indent=len(indent)))
    if others:
        lines.extend(fit(indent + ', '.join(others), indent=len(indent)))
    if settings:
        lines.extend(fit(indent + 'converter: ' + settings_text(values), indent=len(indent)))
    return lines


def settings_text(values: Dict[str, str]) -> str:
    """Return the converter's settings from the key/values of its conversion status."""
    text = f'input {values.get("input type", "?")} on {values.get("input topic", "?")}'
    if 'input publishers' in values:
        text += f' ({values["input publishers"]} publishers)'
    if 'convention' in values:
        text += f'; publishes {values["convention"]}'
    if 'outputs' in values:
        text += f'; outputs {values["outputs"]}'
    return text


def status_names(converter: str) -> Tuple[str, ...]:
    """
    Return the names the conversion status of ``converter`` may have on ``/diagnostics``.

    ``converter`` is the fully qualified node name (``/rot_convert``); the status is
    ``'/rot_convert: conversion'``, or ``'rot_convert: conversion'`` from converters that
    name it by their bare node name.
    """
    full = '/' + converter.strip('/')
    return (f'{full}: conversion', f'{full.rsplit("/", 1)[-1]}: conversion')


class Monitor(Node):
    """Print the converter's outputs, throttled per kind, in lines of at most 100 columns."""

    def __init__(self, node_name: str = 'rot_convert_monitor', out: TextIO = sys.stdout,
                 monotonic: Callable[[], float] = time.monotonic, **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.declare_parameter('converter', '/rot_convert', ParameterDescriptor(
            description='fully qualified name of the converter node', read_only=True))
        self.declare_parameter('lines_per_second', 5.0, ParameterDescriptor(
            description='at most this many live lines a second, and as many singularity '
            'lines of each kind',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=1000.0)]))
        self.declare_parameter('time_origin', 0.0, ParameterDescriptor(
            description='time 0 of the printed times, in seconds of the node clock '
            '(0.0: when the monitor starts)', read_only=True))
        self._out = out
        self._monotonic = monotonic
        converter = '/' + self.get_parameter('converter').value.strip('/')
        self._min_interval = 1.0 / self.get_parameter('lines_per_second').value
        origin = self.get_parameter('time_origin').value
        self._origin = origin if origin != 0.0 else self._now()
        self._sequence = 'xyz'
        self._unit = 'rad'
        self._euler: Optional[Vector3Stamped] = None
        self._axis_angle: Optional[Vector3Stamped] = None
        self._printed_euler: Optional[Vector3Stamped] = None
        self._levels: Dict[tuple, str] = {}
        self._throttle = KindThrottle(self._min_interval)
        self._settings: Optional[str] = None
        self._status_names = status_names(converter)
        # Best effort receives from the converter's reliable (or best-effort) publishers.
        qos = qos_profile_sensor_data
        self.create_subscription(Vector3Stamped, f'{converter}/euler', self.on_euler, qos)
        self.create_subscription(
            Vector3Stamped, f'{converter}/axis_angle', self.on_axis_angle, qos)
        self.create_subscription(
            DiagnosticArray, f'{converter}/singularity', self.on_singularity, qos)
        self.create_subscription(
            DiagnosticArray, '/diagnostics', self.on_diagnostics, QoSProfile(depth=10))
        self._timer = self.create_timer(self._min_interval, self.on_timer)
        rate = number(self.get_parameter('lines_per_second').value, 'g')
        self._print_lines(fit(
            f'monitor: {converter}/{{euler,axis_angle,singularity}} and /diagnostics; '
            'Ctrl-C to stop', indent=9))
        self._print_lines(fit(
            'monitor: t = seconds since start; angles in degrees; at most '
            f'{rate} lines a second of each kind', indent=9))

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _print_lines(self, lines: List[str]) -> None:
        # One write for all lines, so that lines of other processes on the terminal do not
        # land in the middle of ours.
        self._out.write(''.join(line + '\n' for line in lines))
        self._out.flush()

    def on_euler(self, msg: Vector3Stamped) -> None:
        """Keep the latest Euler angles."""
        self._euler = msg

    def on_axis_angle(self, msg: Vector3Stamped) -> None:
        """Keep the latest rotation vector."""
        self._axis_angle = msg

    def on_singularity(self, msg: DiagnosticArray) -> None:
        """Print each singularity report, at most ``lines_per_second`` a second per kind."""
        key = stamp_key(msg.header)
        stamp = stamp_seconds(msg.header)
        now = self._monotonic()
        for status in msg.status:
            level = level_name(status.level)
            self._levels[key] = level
            if len(self._levels) > _RECENT:
                self._levels.pop(next(iter(self._levels)))
            passed = self._throttle.offer(
                message_kind(level, status.message), (status, stamp), now)
            if passed is not None:
                (status, stamp), hidden = passed
                self._print_lines(format_singularity(status, stamp, self._origin, hidden))

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Print the converter's conversion status and learn its convention."""
        stamp = stamp_seconds(msg.header) or self._now()
        for status in msg.status:
            if status.name not in self._status_names:
                continue
            values = {kv.key: kv.value for kv in status.values}
            self._sequence = values.get('euler sequence', self._sequence)
            self._unit = values.get('angle unit', self._unit)
            settings = settings_text(values)
            changed = settings != self._settings
            self._settings = settings
            self._print_lines(format_diagnostics(status, stamp, self._origin, changed))

    def on_timer(self) -> None:
        """Print the singularity reports whose turn has come, then the latest conversion."""
        for (status, stamp), hidden in self._throttle.due(self._monotonic()):
            self._print_lines(format_singularity(status, stamp, self._origin, hidden))
        euler = self._euler
        if euler is None or euler is self._printed_euler:
            return
        self._printed_euler = euler
        level = self._levels.get(stamp_key(euler.header), 'OK')
        self._print_lines([format_live_line(
            euler, self._axis_angle, self._sequence, self._unit, level, self._origin)])


USAGE = """\
usage: monitor [-h] [--ros-args [-p NAME:=VALUE]...]

Print the converter's outputs as readable lines, live: the latest conversion, each
singularity report, and the converter's status on /diagnostics.

topics: <converter>/euler, <converter>/axis_angle, <converter>/singularity, /diagnostics

parameters (default; read-only):
  converter (/rot_convert)   fully qualified name of the converter node to watch
  lines_per_second (5.0)     at most this many live lines and singularity lines a second

example:
  monitor --ros-args -p converter:=/robot1/imu_conv"""


def main(args: Optional[List[str]] = None) -> None:
    """Run the node until SIGINT or SIGTERM; exit with status 0 either way."""
    if wants_help(sys.argv if args is None else args):
        print_help(USAGE)
        return
    spin_node(Monitor, args)


if __name__ == '__main__':
    main()
