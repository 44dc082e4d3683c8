"""
The conventions as a ROS user reads them: the conversion settings, quaternions x, y, z, w.

The core works with quaternions in w, x, y, z order and says so in its error messages;
ROS messages and the command line give them as x, y, z, w. :func:`in_ros_order` rewrites
an error about a quaternion in the order the user gave it, and :func:`describe_convention`
writes the settings of a stream in one line. The node, ``rot-convert bag`` and
``rot-convert`` all use both, so that the three say the same.
"""

from typing import Sequence

from rot_convert.core.errors import RotationError
from rot_convert.core.stream import StreamOptions


def describe_convention(options: StreamOptions) -> str:
    """Describe the conversion settings in one line (node log and diagnostics, bag summary)."""
    kind = 'extrinsic' if options.sequence.islower() else 'intrinsic'
    return (f'euler {options.sequence} ({kind}) in {options.angle_unit}, '
            f'quaternion sign {options.sign}, unwrap {options.unwrap}')


def _rendering(values: Sequence[float]) -> str:
    """Write numbers as the core's error messages do: ``(1.0, nan, 0.0, 0.0)``."""
    return '(' + ', '.join(repr(float(v)) for v in values) + ')'


def in_ros_order(error: RotationError, q_wxyz: Sequence[float]) -> RotationError:
    """
    Return ``error`` about the quaternion ``q_wxyz`` with the quaternion written x, y, z, w.

    The core works in w, x, y, z and says so in its messages; ROS messages and the
    command line give quaternions as x, y, z, w, so that is how a user must read them back.
    """
    text = str(error)
    try:
        w, x, y, z = (float(c) for c in q_wxyz)
    except (TypeError, ValueError):
        return error
    text = text.replace(_rendering((w, x, y, z)), _rendering((x, y, z, w)))
    text = text.replace('(w, x, y, z)', '(x, y, z, w)')
    if '(x, y, z, w)' not in text:
        text = text.replace('quaternion', 'quaternion (x, y, z, w)', 1)
    return RotationError(text, error.reason)
