"""
The ``converter``'s values checked together: its frozen :class:`Settings`, start-up checks.

* :class:`Settings`: everything a message's conversion and publication depends on, built
  by :func:`settings_from_values` from the runtime parameters and swapped whole when one
  changes, so every message is converted with one consistent set of values;
* :func:`check_start_up`: every value a node starts with, with the combinations a single
  value cannot show (a tolerance over its maximum, ``imu`` in ``outputs`` for another
  input type, each of several inputs);
* :func:`check_command_line`: the converter's command line, checked with its table before
  rclpy starts.

A bad value raises :class:`rot_convert.node.parameters.ConfigurationError`, whose message is
the reason shown to whoever set it. Nothing here needs a node.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Sequence

from rot_convert.cdr.outputs import DEFAULT_OUTPUTS
from rot_convert.cdr.outputs import default_outputs
from rot_convert.cdr.outputs import refused_output
from rot_convert.core.convention import describe_convention
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.frames import frame_correction
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import Thresholds
from rot_convert.core.stream import ANGLE_UNITS
from rot_convert.core.stream import StreamOptions
from rot_convert.node.command_line import check_sources
from rot_convert.node.command_line import parameter_sources
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.params import ALL_INPUT_TYPES
from rot_convert.node.params import check_value
from rot_convert.node.params import input_values
from rot_convert.node.params import known_parameter
from rot_convert.node.params import PARAMETERS
from rot_convert.node.params import row_of
from rot_convert.node.params import SETTINGS_PARAMETERS
from rot_convert.pipeline.status import describe_frames


@dataclass(frozen=True, slots=True)
class Settings:
    """Everything a message's conversion depends on, swapped whole on a parameter change."""

    stream: StreamOptions
    outputs: frozenset
    frame_id: str
    diagnostics_period: float
    correction: FrameCorrection = IDENTITY_CORRECTION
    output_frame_id: str = ''
    output_world_frame_id: str = ''
    input_type: str = 'quaternion'

    def frames(self) -> str:
        """Describe the frame conversion in one line (the ``frames`` of diagnostics)."""
        return describe_frames(self.correction, self.input_type, self.output_frame_id,
                               self.output_world_frame_id)

    def convention(self) -> str:
        """Describe the active convention in one line."""
        return describe_convention(self.stream)


def settings_from_values(values: Dict[str, Any]) -> Settings:
    """
    Build :class:`Settings` from parameter values, or raise ConfigurationError.

    The message of the error is the reason shown to whoever set the parameter.
    """
    try:
        sequence = parse_sequence(values['euler_sequence']).name
    except RotationError as error:
        raise ConfigurationError(f'euler_sequence: {error}') from None
    if values['angle_unit'] not in ANGLE_UNITS:
        raise ConfigurationError(
            f'angle_unit: expected one of {ANGLE_UNITS}, got {values["angle_unit"]!r}')
    if values['quaternion_sign'] not in SIGN_POLICIES:
        raise ConfigurationError(
            f'quaternion_sign: expected one of {SIGN_POLICIES}, '
            f'got {values["quaternion_sign"]!r}')
    outputs = tuple(check_value('outputs', list(values['outputs'])))
    input_type = values.get('input_type', PARAMETERS['input_type'].default)
    if outputs == DEFAULT_OUTPUTS:      # left as it is: the input type's own defaults
        outputs = default_outputs(input_type)
    for name in ('gimbal_warn_margin_deg', 'axis_angle_warn_margin_deg', 'norm_tolerance',
                 'max_norm_error', 'orthonormality_tolerance', 'max_orthonormality_error',
                 'diagnostics_period'):
        if not math.isfinite(values[name]):
            raise ConfigurationError(f'{name}: expected a finite number, got {values[name]}')
    if values['norm_tolerance'] > values['max_norm_error']:
        raise ConfigurationError(
            f'norm_tolerance ({values["norm_tolerance"]}) must not exceed '
            f'max_norm_error ({values["max_norm_error"]})')
    if values['orthonormality_tolerance'] > values['max_orthonormality_error']:
        raise ConfigurationError(
            f'orthonormality_tolerance ({values["orthonormality_tolerance"]}) must not exceed '
            f'max_orthonormality_error ({values["max_orthonormality_error"]})')
    thresholds = Thresholds(
        gimbal_warn_margin=math.radians(values['gimbal_warn_margin_deg']),
        axis_angle_warn_margin=math.radians(values['axis_angle_warn_margin_deg']),
        norm_tolerance=values['norm_tolerance'],
        max_norm_error=values['max_norm_error'],
        orthonormality_tolerance=values['orthonormality_tolerance'],
        max_orthonormality_error=values['max_orthonormality_error'])
    correction = _frames_of(values, outputs)
    stream = StreamOptions(
        sequence, values['quaternion_sign'], values['unwrap_euler'], thresholds,
        values['angle_unit'], None if correction.is_identity else correction)
    return Settings(stream, frozenset(outputs), values['frame_id'], values['diagnostics_period'],
                    correction, values.get('output_frame_id', ''),
                    values.get('output_world_frame_id', ''), input_type)


def _frames_of(values: Dict[str, Any], outputs: Sequence[str]) -> FrameCorrection:
    """
    Return the frame correction of the read-only frame parameters, or raise.

    An output made for other input types (``odometry`` of an Imu, ``euler_covariance`` of a
    QuaternionStamped) is refused (:func:`rot_convert.cdr.outputs.refused_output`). A value
    missing from ``values`` takes its default.
    """
    def get(name: str) -> Any:
        return values.get(name, PARAMETERS[name].default)
    refused = refused_output(get('input_type'), outputs)
    if refused is not None:
        raise ConfigurationError(refused)
    try:
        return frame_correction(get('input_world_frame'), get('input_body_frame'),
                                get('mounting_rpy_deg'))
    except RotationError as error:
        raise ConfigurationError(str(error)) from None


def check_inputs(values: Dict[str, Any]) -> List[str]:
    """
    Return the names of ``inputs`` in ``values``, or raise if one has no ``N.input_type``.

    Each settings of an input (its own values over the node-wide ones) is checked too, and
    its error names the input.
    """
    inputs = list(values.get('inputs') or [])
    for input_name in inputs:
        if f'{input_name}.input_type' not in values:
            raise ConfigurationError(
                f'{input_name}.input_type: missing; each name of inputs needs its input_type, '
                f'one of {", ".join(ALL_INPUT_TYPES)}')
        try:
            settings_from_values(input_values(values, input_name))
        except ConfigurationError as error:
            raise ConfigurationError(f'input {input_name}: {error}') from None
    return inputs


def check_start_up(values: Dict[str, Any]) -> Dict[str, Any]:
    """
    Check every parameter value a node starts with; return them, integers made floats.

    :raises ConfigurationError: for the first value the node cannot run with.
    """
    inputs = check_value('inputs', values.get('inputs') or [])
    checked = {name: check_value(name, value) for name, value in values.items()
               if known_parameter(name, inputs)}
    if inputs:
        check_inputs(checked)
    else:
        settings_from_values({name: checked.get(name, PARAMETERS[name].default)
                              for name in SETTINGS_PARAMETERS})
    return checked


def check_command_line(argv: Sequence[str], node_name: str = 'rot_convert') -> List[str]:
    """
    Check every parameter value of the converter's command line; return warnings for the log.

    ``inputs`` (its last value) decides which ``N.<parameter>`` names are parameters; then
    :func:`rot_convert.node.command_line.check_sources` checks each value, and
    :func:`check_start_up` the values the node ends up with.

    :raises ConfigurationError: for the first bad value.
    """
    sources = parameter_sources(argv, node_name)
    inputs: List[str] = []
    for source in sources:
        if source.name == 'inputs':
            inputs = check_value('inputs', source.value, source.where)
    return check_sources(PARAMETERS, sources, row_of=lambda name: row_of(name, inputs),
                         finish=check_start_up)
