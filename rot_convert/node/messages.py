"""
What the node's ROS shell needs to know about message types: names and diagnostic levels.

The message boundary itself is :mod:`rot_convert.cdr` (serialized bytes in and out, no
message object) and its input-type table; this module holds the little that concerns the
ROS message classes: the ROS name of a message class and the DiagnosticStatus level bytes.
"""

from typing import Union

from diagnostic_msgs.msg import DiagnosticStatus
from rot_convert.core.report import Level
from rot_convert.core.report import LEVEL_NAMES

#: The DiagnosticStatus level byte of each report level (STALE = 3 for /diagnostics).
LEVEL_BYTES = {
    Level.OK: DiagnosticStatus.OK,
    Level.WARN: DiagnosticStatus.WARN,
    Level.ERROR: DiagnosticStatus.ERROR,
    3: DiagnosticStatus.STALE,
}


def level_byte(level: int) -> bytes:
    """Return the DiagnosticStatus level byte of a report level (0 OK ... 3 STALE)."""
    return LEVEL_BYTES[level]


def level_name(level: Union[bytes, int]) -> str:
    """Return OK, WARN, ERROR or STALE for a DiagnosticStatus level byte or a level number."""
    number = level[0] if isinstance(level, bytes) and len(level) == 1 else level
    if isinstance(number, int) and 0 <= number < len(LEVEL_NAMES):
        return LEVEL_NAMES[number]
    return repr(level)


def ros_type_name(msg_type: type) -> str:
    """Return the ROS name of a message class, e.g. ``sensor_msgs/msg/Imu``."""
    return f'{msg_type.__module__.split(".")[0]}/msg/{msg_type.__name__}'
