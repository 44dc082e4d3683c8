"""
Whole messages in the output conventions, and the Euler uncertainty figures taken from them.

A message republished whole (:mod:`rot_convert.cdr.whole`: Imu, Odometry, PoseStamped,
PoseWithCovarianceStamped, TransformStamped, MagneticField) has each of its fields taken to
ENU world axes and the output body frame by the formula of its role
(:mod:`rot_convert.core.frames`): positions and translations ``W p``, body vectors ``A v``,
3x3 body covariances ``A S A^T``, 6x6 pose covariances ``blockdiag(W, W)`` and twist
covariances ``blockdiag(A, A)``; the orientation is the converted one. :func:`output_values`
does it once per message; the whole output and the Euler uncertainty outputs both read its
result.

:class:`Uncertainty` turns an output orientation and those values into the Euler
covariance, standard deviations and rates (:mod:`rot_convert.core.euler_uncertainty`):

=========================  ============================================  ===============
input type                 rotation covariance (side)                    angular velocity
=========================  ============================================  ===============
``imu``                    ``orientation_covariance`` (body)             ``angular_velocity``
``pose_with_covariance``   rotation block of ``pose.covariance`` (world)  --
``odometry``               rotation block of ``pose.covariance`` (world)  ``twist.twist.angular``
=========================  ============================================  ===============

The rotation block is rows and columns 3 to 5 of the 6x6, the rotation about the fixed
axes, as geometry_msgs documents it; the twist of an Odometry is in its ``child_frame_id``,
the body. What a message cannot give is left out, counted and said once.
"""

from math import isfinite
from typing import Any, Callable, Dict, NamedTuple, Optional, Tuple

from rot_convert.cdr.whole import BODY_COVARIANCE
from rot_convert.cdr.whole import BODY_VECTOR
from rot_convert.cdr.whole import Field
from rot_convert.cdr.whole import Layout
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.cdr.whole import ORIENTATION
from rot_convert.cdr.whole import TWIST_COVARIANCE
from rot_convert.cdr.whole import WORLD_COVARIANCE
from rot_convert.cdr.whole import WORLD_VECTOR
from rot_convert.cdr.write import matrix_3x3
from rot_convert.cdr.write import vector3_stamped
from rot_convert.core.errors import RotationError
from rot_convert.core.euler_uncertainty import covariance_state
from rot_convert.core.euler_uncertainty import euler_covariance_from_rotation_covariance
from rot_convert.core.euler_uncertainty import euler_rates_from_angular_velocity
from rot_convert.core.euler_uncertainty import euler_stddev_from_euler_covariance
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import output_covariance_from_input
from rot_convert.core.frames import output_pose_covariance_from_input
from rot_convert.core.frames import output_position_from_input
from rot_convert.core.frames import output_twist_covariance_from_input
from rot_convert.core.frames import output_vector_from_input
from rot_convert.core.frames import output_world_covariance_from_input

#: The frame step of each role: ``function(correction, values) -> values``.
ROTATIONS: Dict[str, Callable[[FrameCorrection, Any], Any]] = {
    WORLD_VECTOR: output_position_from_input,
    BODY_VECTOR: output_vector_from_input,
    BODY_COVARIANCE: output_covariance_from_input,
    WORLD_COVARIANCE: output_pose_covariance_from_input,
    TWIST_COVARIANCE: output_twist_covariance_from_input,
}

#: How a 3x3 rotation covariance on each side is taken to the output frames: as the rotation
#: block of its field in :data:`ROTATIONS`, bit for bit.
_COVARIANCE_ROTATIONS: Dict[str, Callable[[FrameCorrection, Any], Any]] = {
    'body': output_covariance_from_input,
    'world': output_world_covariance_from_input,
}

#: The outputs of the Euler angles' uncertainty and rates.
UNCERTAINTY = ('euler_covariance', 'euler_stddev', 'euler_rate')

_DEG = 57.29577951308232


def _steps(layout: Layout) -> Tuple[Tuple[int, int, Any], ...]:
    """Return (start, end, frame step or None for the orientation) of each field."""
    return tuple((f.start, f.end, None if f.role == ORIENTATION else ROTATIONS[f.role])
                 for f in layout.fields)


#: The frame steps of each layout's fields, laid out once.
STEPS = {name: _steps(layout) for name, layout in LAYOUTS.items()}


def output_values(layout: Layout, values: Tuple[float, ...], frames: FrameCorrection,
                  orientation: Optional[Tuple[float, ...]] = None) -> Tuple[float, ...]:
    """
    Return every double of a message of ``layout`` in the output conventions.

    ``orientation`` (x, y, z, w), when given, replaces the message's (the converted one);
    else the orientation is kept as given (an Imu without orientation). ``values`` itself
    when there is nothing to do.
    """
    if frames.is_identity and orientation is None:
        return values
    out: list = []
    extend = out.extend
    for start, end, step in STEPS[layout.name]:
        if step is None:
            extend(values[start:end] if orientation is None else orientation)
        else:
            extend(step(frames, values[start:end]))
    return tuple(out)


def non_finite_field(layout: Layout, values: Tuple[float, ...],
                     orientation_too: bool = False) -> Optional[Field]:
    """
    Return the first field of a message that holds a NaN or an infinity, or None.

    The orientation is left to the conversion (which rejects it with its own words) unless
    ``orientation_too`` (an Imu whose orientation is flagged absent is republished as given,
    so it must be finite). One sum finds that every value is finite.
    """
    if isfinite(sum(values)):
        return None
    for f in layout.fields:
        if (f.role != ORIENTATION or orientation_too) and not all(
                map(isfinite, values[f.start:f.end])):
            return f
    return None


def non_finite_error(layout: Layout, values: Tuple[float, ...], f: Field) -> RotationError:
    """Return the rejection of a message whose field ``f`` is not finite."""
    type_name = layout.type_name.rsplit('/', 1)[-1]
    return RotationError(f'expected a finite {type_name} {f.name}, got '
                         f'{tuple(values[f.start:f.end])}', 'non_finite')


class Source(NamedTuple):
    """Where a message type's rotation covariance and angular velocity are."""

    covariance: Field               # the field that holds the rotation covariance
    block: Optional[Tuple[int, ...]]    # its 9 indices in that field (None: the field)
    side: str                       # where its small rotation acts: 'body' or 'world'
    covariance_name: str            # the field, in words
    rates: Optional[Field] = None   # the body angular velocity
    rates_flag: Optional[int] = None    # the index whose -1 says "not present" (REP 145)
    rates_name: str = ''


#: The rotation block of a 6x6 covariance: rows and columns 3 to 5, row-major.
ROTATION_BLOCK = tuple(6 * r + c for r in range(3, 6) for c in range(3, 6))

_IMU, _POSE, _ODOMETRY = LAYOUTS['imu'], LAYOUTS['pose_with_covariance'], LAYOUTS['odometry']

#: The sources of each input type that has an orientation covariance.
SOURCES = {
    'imu': Source(_IMU.field('orientation_covariance'), None, 'body', 'orientation_covariance',
                  _IMU.field('angular_velocity'),
                  _IMU.field('angular_velocity_covariance').start, 'angular_velocity'),
    'pose_with_covariance': Source(_POSE.field('covariance'), ROTATION_BLOCK, 'world',
                                   'pose covariance (its rotation block)'),
    'odometry': Source(_ODOMETRY.field('pose_covariance'), ROTATION_BLOCK, 'world',
                       'pose covariance (its rotation block)', _ODOMETRY.field('angular'),
                       None, 'twist angular velocity'),
}


def _in_output_frames(f: Field, message: Tuple[float, ...],
                      values: Optional[Tuple[float, ...]], frames: Any) -> Any:
    """Return field ``f`` in the output frames: of ``values`` if given, else of ``message``."""
    if values is not None:
        return values[f.start:f.end]
    part = message[f.start:f.end]
    return part if frames is None else ROTATIONS[f.role](frames, part)


class Uncertainty:
    """
    The Euler uncertainty outputs of one input: what each message publishes, and why not.

    :param input_type: a key of :data:`SOURCES`.
    :param counts: where left-out figures are counted
        (:class:`rot_convert.pipeline.counts.Counts`).
    :param on_note: called once with each reason figures are left out for.
    """

    def __init__(self, input_type: str, counts: Any,
                 on_note: Optional[Callable[[str], None]] = None) -> None:
        self.source = SOURCES[input_type]
        name = LAYOUTS[input_type].type_name.rsplit('/', 1)[-1]
        self.type_name = ('an ' if name[0] in 'AEIOU' else 'a ') + name
        self.counts = counts
        self._on_note = on_note
        self._noted: set = set()
        #: The figures the last message published, by output, in the angle unit (the
        #: covariance in its square, the rates per second): for a caller that tabulates.
        self.figures: Dict[str, Tuple[float, ...]] = {}
        self._targets: Any = None
        self._asked: frozenset = frozenset()

    def published(self, targets: Tuple[Tuple[str, Any], ...], prefix: bytes, q: Any,
                  message: Tuple[float, ...], values: Optional[Tuple[float, ...]],
                  stream: Any) -> list:
        """
        Return the Euler uncertainty outputs of one converted message, in publishing order.

        ``targets``: (topic, target) of the outputs asked for; ``q``: the output orientation;
        ``message``: the input's doubles (for the REP 145 flags); ``values``: the doubles in
        the output conventions (:func:`output_values`) when the whole output has them, else
        None: the two fields needed are then taken to the output frames here; ``stream``:
        the stream options (the sequence, the angle unit, the thresholds, the frames). At the
        output orientation and in the output frames: ``J Sigma J^T``, its square-rooted
        diagonal, ``J omega``. What a message cannot give is left out and counted: a
        covariance that REP 145 flags or that is no covariance, an angular velocity flagged
        absent, and every figure near gimbal lock, where the first and third rows of ``J``
        are unbounded (``~/singularity`` already says "near gimbal lock" with the sequence
        and the margin). Never NaN.
        """
        scale = _DEG if stream.angle_unit == 'deg' else 1.0
        if targets is not self._targets:        # what is asked, once per plan
            self._targets = targets
            self._asked = frozenset(topic for topic, _ in targets)
        asked = self._asked
        figures: Dict[str, Tuple[float, ...]] = {}
        withheld = False
        if 'euler_covariance' in asked or 'euler_stddev' in asked:
            result = self._covariance(q, message, values, stream)
            if result is not None and result.values is None:
                withheld = True
            elif result is not None:
                if scale == 1.0:
                    figures['euler_covariance'] = result.values
                else:
                    squared = scale * scale
                    figures['euler_covariance'] = tuple([v * squared for v in result.values])
                figures['euler_stddev'] = euler_stddev_from_euler_covariance(result).values
        if 'euler_rate' in asked:
            result = self._rates(q, message, values, stream)
            if result is not None and result.values is None:
                withheld = True
            elif result is not None:
                figures['euler_rate'] = result.values
        if withheld:
            self.counts.euler_withheld_near_lock += 1
        out = []
        shown: Dict[str, Tuple[float, ...]] = {}
        for topic, target in targets:
            v = figures.get(topic)
            if v is None:
                continue
            if topic == 'euler_covariance':
                shown[topic] = v
                out.append((target, matrix_3x3((v[0:3], v[3:6], v[6:9]))))
            else:
                if scale != 1.0:
                    v = (v[0] * scale, v[1] * scale, v[2] * scale)
                shown[topic] = v
                out.append((target, vector3_stamped(prefix, v)))
        self.figures = shown
        return out

    def _covariance(self, q: Any, message: Tuple[float, ...],
                    values: Optional[Tuple[float, ...]], stream: Any) -> Any:
        """Return the Euler covariance (rad^2), or None (counted, said once)."""
        source = self.source
        f = source.covariance
        covariance = (message if values is None else values)[f.start:f.end]
        if source.block is not None:
            covariance = tuple([covariance[i] for i in source.block])
        if values is None and stream.frames is not None:    # the block alone to the output
            covariance = _COVARIANCE_ROTATIONS[source.side](stream.frames, covariance)
        try:
            return euler_covariance_from_rotation_covariance(
                q, covariance, stream.sequence, source.side, stream.thresholds)
        except RotationError as error:
            self.counts.no_euler_covariance += 1
            # What REP 145 says of it is looked at only for a covariance the core refused.
            state = covariance_state(covariance)
            if state != 'usable':
                words = ('says "not present" (-1 in [0], REP 145)' if state == 'not_present'
                         else 'is all zeros ("unknown", REP 145)')
                self._note(f'no Euler covariance for {self.type_name} whose '
                           f'{source.covariance_name} {words}')
            else:
                self._note(f'no Euler covariance for {self.type_name} whose '
                           f'{source.covariance_name} is not a covariance ({error.reason}): '
                           f'{error}')
            return None

    def _rates(self, q: Any, message: Tuple[float, ...], values: Tuple[float, ...],
               stream: Any) -> Any:
        """Return the Euler rates (rad/s), or None (counted, said once)."""
        source = self.source
        if source.rates_flag is not None and message[source.rates_flag] == -1.0:
            self.counts.no_euler_rate += 1
            self._note(f'no Euler rates for {self.type_name} whose {source.rates_name}'
                       '_covariance says "not present" (-1 in [0], REP 145)')
            return None
        omega = _in_output_frames(source.rates, message, values, stream.frames)
        try:
            return euler_rates_from_angular_velocity(
                q, omega, stream.sequence, 'body', stream.thresholds)
        except RotationError as error:      # a rate too large for a float
            self.counts.no_euler_rate += 1
            self._note(f'no Euler rates for {self.type_name} whose {source.rates_name} '
                       f'is too large ({error.reason}): {error}')
            return None

    def _note(self, text: str) -> None:
        """Say ``text`` once (by its first words) through ``on_note``."""
        key = text.split(':', 1)[0]
        if key not in self._noted:
            self._noted.add(key)
            if self._on_note is not None:
                self._on_note(text)
