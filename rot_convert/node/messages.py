"""
What the node's ROS shell needs to know about message types: names and diagnostic levels.

The message boundary itself is :mod:`rot_convert.cdr` (serialized bytes in and out, no
message object) and its input-type table; this module holds the little that concerns the
ROS message classes: the ROS name of a message class and the DiagnosticStatus level bytes.
"""

from diagnostic_msgs.msg import DiagnosticStatus
from rot_convert.core.report import Level

#: The DiagnosticStatus level byte of each report level (STALE = 3 for /diagnostics).
LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
    3: DiagnosticStatus.STALE,
}

_LEVEL_NAMES = {byte: ('STALE' if level == 3 else Level(level).name)
                for level, byte in LEVEL_BYTES.items()}


def level_byte(level: int) -> bytes:
    """Return the DiagnosticStatus level byte of a report level (0 OK ... 3 STALE)."""
    return LEVEL_BYTES[level]


def level_name(level: bytes) -> str:
    """Return OK, WARN, ERROR or STALE for a DiagnosticStatus level byte."""
    return _LEVEL_NAMES.get(level, repr(level))


def ros_type_name(msg_type: type) -> str:
    """Return the ROS name of a message class, e.g. ``sensor_msgs/msg/Imu``."""
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'
