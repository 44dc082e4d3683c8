"""
The ``monitor`` node: print the converter's outputs as readable lines, live.

It subscribes to ``<converter>/euler``, ``<converter>/axis_angle``,
``<converter>/singularity`` and ``/diagnostics`` and prints

* at most ``lines_per_second`` lines of the latest conversion: stamp, Euler angles in
  degrees, axis-angle, and the level of that message's singularity report;
* each singularity report (at most ``lines_per_second`` a second per level, the rest
  counted);
* a summary of every ``<converter node>: conversion`` status on ``/diagnostics``.
"""

import math
import sys
import time
from typing import Any, Dict, List, Optional, TextIO

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rot_convert.messages import level_name
from rot_convert.runtime import print_help
from rot_convert.runtime import spin_node
from rot_convert.runtime import wants_help

#: How many recent stamps keep their singularity level for the live line.
_RECENT = 64


def stamp_key(header: Any) -> tuple:
    """Return a hashable key of a header: (sec, nanosec, frame_id)."""
    return (header.stamp.sec, header.stamp.nanosec, header.frame_id)


def format_live_line(euler: Vector3Stamped, axis_angle: Optional[Vector3Stamped],
                     sequence: str, unit: str, level: str) -> str:
    """Return one live line: stamp, Euler in degrees, axis-angle, level."""
    stamp = euler.header.stamp.sec + euler.header.stamp.nanosec * 1e-9
    v = euler.vector
    to_deg = 1.0 if unit == 'deg' else 180.0 / math.pi
    line = (f'{stamp:14.3f}  euler {sequence} [deg] {v.x * to_deg:8.2f} {v.y * to_deg:8.2f} '
            f'{v.z * to_deg:8.2f}')
    if axis_angle is not None and stamp_key(axis_angle.header) == stamp_key(euler.header):
        r = axis_angle.vector
        theta = math.sqrt(r.x * r.x + r.y * r.y + r.z * r.z)
        if theta > 0.0:
            axis = f'{r.x / theta:6.3f} {r.y / theta:6.3f} {r.z / theta:6.3f}'
        else:
            axis = '   (undefined)    '
        line += f'  | angle {math.degrees(theta):7.2f} deg axis {axis}'
    return f'{line}  | {level}'


def format_diagnostics(status: DiagnosticStatus) -> str:
    """Return a compact multi-line summary of a conversion status."""
    values = {kv.key: kv.value for kv in status.values}
    keys = ('received', 'converted', 'rejected', 'normalised', 'projected', 'near gimbal lock',
            'at gimbal lock', 'axis-angle near 0', 'axis-angle near pi',
            'skipped (imu without orientation)', 'incompatible QoS events', 'input rate (Hz)')
    counts = ', '.join(f'{k} {values[k]}' for k in keys if k in values)
    rejected = ', '.join(f'{k[9:]} {v}' for k, v in values.items()
                         if k.startswith('rejected ') and v != '0')
    lines = [f'== {status.name} [{level_name(status.level)}] {status.message}',
             f'   {counts}']
    if rejected:
        lines.append(f'   rejected by reason: {rejected}')
    if 'convention' in values:
        lines.append(f'   input {values.get("input type", "?")} on '
                     f'{values.get("input topic", "?")}; {values["convention"]}')
    return '\n'.join(lines)


class Monitor(Node):
    """Print the converter's outputs, throttled."""

    def __init__(self, node_name: str = 'rot_convert_monitor', out: TextIO = sys.stdout,
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.declare_parameter('converter', '/rot_convert', ParameterDescriptor(
            description='fully qualified name of the converter node', read_only=True))
        self.declare_parameter('lines_per_second', 5.0, ParameterDescriptor(
            description='at most this many live lines and singularity lines a second',
            read_only=True,
            floating_point_range=[FloatingPointRange(from_value=0.1, to_value=1000.0)]))
        self._out = out
        prefix = self.get_parameter('converter').value.rstrip('/')
        self._min_interval = 1.0 / self.get_parameter('lines_per_second').value
        self._sequence = 'xyz'
        self._unit = 'rad'
        self._euler: Optional[Vector3Stamped] = None
        self._axis_angle: Optional[Vector3Stamped] = None
        self._printed_euler: Optional[Vector3Stamped] = None
        self._levels: Dict[tuple, str] = {}
        self._last_report: Dict[str, float] = {}
        self._suppressed: Dict[str, int] = {}
        self._status_name = f'{prefix.rsplit("/", 1)[-1]}: conversion'
        # Best effort receives from the converter's reliable (or best-effort) publishers.
        qos = qos_profile_sensor_data
        self.create_subscription(Vector3Stamped, f'{prefix}/euler', self.on_euler, qos)
        self.create_subscription(
            Vector3Stamped, f'{prefix}/axis_angle', self.on_axis_angle, qos)
        self.create_subscription(
            DiagnosticArray, f'{prefix}/singularity', self.on_singularity, qos)
        self.create_subscription(
            DiagnosticArray, '/diagnostics', self.on_diagnostics, QoSProfile(depth=10))
        self._timer = self.create_timer(self._min_interval, self.on_timer)
        self._print(f'monitor: watching {prefix}/{{euler,axis_angle,singularity}} and '
                    '/diagnostics (Ctrl-C to stop)')

    def _print(self, text: str) -> None:
        # One write per line, so that lines of other processes on the terminal do not
        # land in the middle of ours.
        self._out.write(text + '\n')
        self._out.flush()

    def on_euler(self, msg: Vector3Stamped) -> None:
        """Keep the latest Euler angles."""
        self._euler = msg

    def on_axis_angle(self, msg: Vector3Stamped) -> None:
        """Keep the latest rotation vector."""
        self._axis_angle = msg

    def on_singularity(self, msg: DiagnosticArray) -> None:
        """Print a singularity report, at most ``lines_per_second`` a second per level."""
        key = stamp_key(msg.header)
        for status in msg.status:
            level = level_name(status.level)
            self._levels[key] = level
            if len(self._levels) > _RECENT:
                self._levels.pop(next(iter(self._levels)))
            now = time.monotonic()
            if now - self._last_report.get(level, -math.inf) < self._min_interval:
                self._suppressed[level] = self._suppressed.get(level, 0) + 1
                continue
            self._last_report[level] = now
            more = self._suppressed.pop(level, 0)
            more = f' (+{more} more)' if more else ''
            stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
            self._print(f'{stamp:14.3f}  ** {level}: {status.message}{more}')

    def on_diagnostics(self, msg: DiagnosticArray) -> None:
        """Print the converter's conversion status and learn its convention."""
        for status in msg.status:
            if status.name != self._status_name:
                continue
            for kv in status.values:
                if kv.key == 'euler sequence':
                    self._sequence = kv.value
                elif kv.key == 'angle unit':
                    self._unit = kv.value
            self._print(format_diagnostics(status))

    def on_timer(self) -> None:
        """Print the latest conversion if it is new."""
        euler = self._euler
        if euler is None or euler is self._printed_euler:
            return
        self._printed_euler = euler
        level = self._levels.get(stamp_key(euler.header), 'OK')
        self._print(format_live_line(euler, self._axis_angle, self._sequence, self._unit, level))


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
