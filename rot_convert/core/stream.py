"""
A stream of orientations: the state a conversion carries from one message to the next.

Two settings make a message's result depend on the messages before it:

* the sign policy ``continuous``: each quaternion is put in the hemisphere of the previous
  output (no q -> -q flips between messages);
* ``unwrap``: each Euler angle is moved by whole turns to the value closest to the previous
  output (yaw goes on past +-pi instead of jumping).

:class:`OrientationStream` owns that state for one input topic, so that the live node and
the conversion of a recorded bag give the same result for the same messages: each calls
:meth:`OrientationStream.convert` once per message, in order. For messages that carry many
orientations (a PoseArray), :meth:`OrientationStream.convert_array` converts them in one
batch call and element ``i`` follows element ``i`` of the previous message.

Nothing here imports ROS; :meth:`OrientationStream.convert_array` imports numpy on first use.
"""

from dataclasses import dataclass
import math
from typing import Any, Optional, Sequence

from rot_convert.core.convert import Conversion
from rot_convert.core.convert import CONVERTERS
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import unwrap_euler
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Thresholds

#: Units of Euler angles, in input and output.
ANGLE_UNITS = ('rad', 'deg')


@dataclass(frozen=True, slots=True)
class StreamOptions:
    """
    How every orientation of a stream is converted; swapped whole when a setting changes.

    ``angle_unit`` is the unit of Euler input (and, for the caller, of Euler output); the
    stream itself returns angles in radians. ``frames`` is the
    :class:`~rot_convert.core.frames.FrameCorrection` of the input (None: the input is
    already in ENU and the output body frame).
    """

    sequence: str = 'xyz'
    sign: str = 'keep'
    unwrap: bool = False
    thresholds: Thresholds = DEFAULT_THRESHOLDS
    angle_unit: str = 'rad'
    frames: Optional[FrameCorrection] = None


DEFAULT_OPTIONS = StreamOptions()


def euler_in_unit(angles: Sequence[float], angle_unit: str) -> tuple:
    """Return three Euler angles in radians converted to ``angle_unit``."""
    if angle_unit == 'deg':
        return (math.degrees(angles[0]), math.degrees(angles[1]), math.degrees(angles[2]))
    return tuple(angles)


class OrientationStream:
    """
    Convert the orientations of one input, in order, keeping the state between them.

    :param kind: the representation of the input values, a key of
        :data:`rot_convert.core.convert.CONVERTERS` (``quaternion`` as w, x, y, z,
        ``euler`` in ``options.angle_unit``, ``axis_angle`` as a rotation vector, ``matrix``
        as three rows).
    """

    __slots__ = ('kind', '_convert', '_previous_quaternion', '_previous_euler',
                 '_previous_array')

    def __init__(self, kind: str) -> None:
        if kind not in CONVERTERS:
            raise RotationError(
                f'expected an input kind, one of {", ".join(map(repr, CONVERTERS))}, '
                f'got {kind!r}', 'option')
        self.kind = kind
        self._convert = CONVERTERS[kind]
        self._previous_quaternion: Optional[Quaternion] = None
        self._previous_euler: Optional[tuple] = None    # (sequence, unwrapped angles)
        self._previous_array: Any = None                # (N, 4) output of the last array

    def reset(self) -> None:
        """Forget the previous messages: the next one starts the stream afresh."""
        self._previous_quaternion = None
        self._previous_euler = None
        self._previous_array = None

    def convert(self, value: Any, options: StreamOptions = DEFAULT_OPTIONS) -> Conversion:
        """
        Convert the next orientation of the stream.

        The result's ``euler`` is in radians and, with ``options.unwrap``, continuous with
        the previous result of the same sequence. A rejected value raises
        :class:`RotationError` and leaves the state as it was.
        """
        if self.kind == 'euler' and options.angle_unit == 'deg':
            value = (math.radians(value[0]), math.radians(value[1]), math.radians(value[2]))
        previous = self._previous_quaternion if options.sign == 'continuous' else None
        conversion = self._convert(
            value, sequence=options.sequence, sign=options.sign, previous=previous,
            thresholds=options.thresholds, frames=options.frames)
        self._previous_quaternion = conversion.quaternion
        if options.unwrap:
            last = self._previous_euler
            if last is not None and last[0] == conversion.sequence:
                conversion = conversion._replace(euler=unwrap_euler(conversion.euler, last[1]))
            self._previous_euler = (conversion.sequence, conversion.euler)
        else:
            self._previous_euler = None     # unwrap afresh when it is switched on
        return conversion

    def convert_array(self, quaternions: Any, options: StreamOptions = DEFAULT_OPTIONS) -> Any:
        """
        Convert the (N, 4) quaternions (w, x, y, z) of one message in one batch call.

        Returns a :class:`rot_convert.core.batch.BatchConversion` with rejected elements
        masked (never raised). With ``continuous``, element ``i`` is put in the hemisphere
        of element ``i`` of the previous array, when that had the same length. ``unwrap``
        does not apply to arrays.
        """
        from rot_convert.core import batch
        conversion = batch.convert_quaternions(
            quaternions, sequence=options.sequence, sign=options.sign,
            previous=self._previous_array, thresholds=options.thresholds, on_error='mask',
            frames=options.frames)
        self._previous_array = conversion.quaternion
        return conversion
