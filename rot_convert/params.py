"""
The ``converter`` node's parameters: their table, their validation and the settings object.

* :data:`PARAMETERS`: every parameter with its default and its descriptor (description,
  type, range, read-only), in the order of the README and of ``config/params.yaml``;
* :class:`Settings`: everything a message's conversion and publication depends on, built
  by :func:`settings_from_values` from the runtime parameters and swapped whole when one
  changes, so every message is converted with one consistent set of values;
* :class:`ConfigurationError`: a value the node cannot run with, with the reason shown to
  whoever set it.

Nothing here needs a node: the validation is a function of a dict of values.
"""

from dataclasses import dataclass
import math
from typing import Any, Dict, List

from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import Thresholds
from rot_convert.core.stream import ANGLE_UNITS
from rot_convert.core.stream import StreamOptions

#: Input types converted one orientation per message.
SINGLE_INPUT_TYPES = (
    'quaternion', 'imu', 'pose', 'pose_with_covariance', 'odometry', 'transform', 'euler',
    'axis_angle', 'matrix')

#: Input types converted in one batch call per message.
BATCH_INPUT_TYPES = ('pose_array',)

#: Every accepted value of ``input_type``.
ALL_INPUT_TYPES = SINGLE_INPUT_TYPES + BATCH_INPUT_TYPES

#: Output keys accepted by the ``outputs`` parameter, in publishing order.
OUTPUT_NAMES = ('quaternion', 'euler', 'axis_angle', 'matrix')

#: Executors accepted by the ``executor`` parameter.
EXECUTORS = ('events', 'single')

#: QoS names accepted by ``input_qos`` and ``output_qos``.
QOS_NAMES = ('sensor_data', 'reliable', 'system_default')


class ConfigurationError(ValueError):
    """Raise for a parameter value that the node cannot run with."""


@dataclass(frozen=True, slots=True)
class Settings:
    """Everything a message's conversion depends on, swapped whole on a parameter change."""

    stream: StreamOptions
    outputs: frozenset
    frame_id: str
    diagnostics_period: float

    def convention(self) -> str:
        """Describe the active convention in one line."""
        stream = self.stream
        kind = 'extrinsic' if stream.sequence.islower() else 'intrinsic'
        return (f'euler {stream.sequence} ({kind}) in {stream.angle_unit}, '
                f'quaternion sign {stream.sign}, unwrap {stream.unwrap}')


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
    outputs = tuple(values['outputs'])
    unknown = [name for name in outputs if name not in OUTPUT_NAMES]
    if unknown:
        raise ConfigurationError(
            f'outputs: unknown {unknown}; expected a list of {OUTPUT_NAMES}')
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
    stream = StreamOptions(
        sequence, values['quaternion_sign'], values['unwrap_euler'], thresholds,
        values['angle_unit'])
    return Settings(stream, frozenset(outputs), values['frame_id'], values['diagnostics_period'])


def _float_range(low: float, high: float) -> List[FloatingPointRange]:
    return [FloatingPointRange(from_value=low, to_value=high, step=0.0)]


def _descriptor(description: str, type_: int, *, read_only: bool = False,
                constraints: str = '', **ranges: Any) -> ParameterDescriptor:
    return ParameterDescriptor(
        description=description, type=type_, read_only=read_only,
        additional_constraints=constraints, **ranges)


_STRING = ParameterType.PARAMETER_STRING
_DOUBLE = ParameterType.PARAMETER_DOUBLE
_INTEGER = ParameterType.PARAMETER_INTEGER

#: name: (default, descriptor). Every parameter of the node, in the order of the README.
PARAMETERS = {
    'input_type': ('quaternion', _descriptor(
        'message type of the input topic', _STRING, read_only=True,
        constraints='one of ' + ', '.join(ALL_INPUT_TYPES))),
    'euler_sequence': ('xyz', _descriptor(
        'Euler sequence of ~/euler and of euler input: lower case extrinsic, upper case '
        'intrinsic, alias rpy = xyz (REP 103 roll, pitch, yaw)', _STRING,
        constraints='any of the 24 sequences, e.g. xyz, ZYX, zyz, or rpy')),
    'angle_unit': ('rad', _descriptor(
        'unit of ~/euler and of euler input', _STRING, constraints='rad or deg')),
    'quaternion_sign': ('keep', _descriptor(
        'sign of ~/quaternion: keep as computed, positive_w, or continuous (same hemisphere '
        'as the previous message)', _STRING, constraints=', '.join(SIGN_POLICIES))),
    'unwrap_euler': (False, _descriptor(
        'keep each Euler angle continuous between messages instead of wrapping at +-pi',
        ParameterType.PARAMETER_BOOL)),
    'outputs': (['quaternion', 'euler', 'axis_angle'], _descriptor(
        'output topics to publish', ParameterType.PARAMETER_STRING_ARRAY,
        constraints='a list of ' + ', '.join(OUTPUT_NAMES))),
    'gimbal_warn_margin_deg': (1.0, _descriptor(
        'WARN when the middle Euler angle is closer than this to its singular value (deg)',
        _DOUBLE, floating_point_range=_float_range(0.0, 90.0))),
    'axis_angle_warn_margin_deg': (1.0, _descriptor(
        'report the rotation angle closer than this to 0 (OK) or to pi (WARN) (deg)',
        _DOUBLE, floating_point_range=_float_range(0.0, 90.0))),
    'norm_tolerance': (1e-6, _descriptor(
        'normalise and WARN when | |q| - 1 | exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 1.0))),
    'max_norm_error': (0.1, _descriptor(
        'reject a quaternion when | |q| - 1 | exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 1.0))),
    'orthonormality_tolerance': (1e-6, _descriptor(
        'project and WARN when ||R^T R - I||_F exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 10.0))),
    'max_orthonormality_error': (0.1, _descriptor(
        'reject a matrix when ||R^T R - I||_F exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 10.0))),
    'frame_id': ('', _descriptor(
        'frame_id of the outputs for matrix input, which has no header', _STRING)),
    'input_qos': ('sensor_data', _descriptor(
        'QoS of the input subscription; sensor_data (best effort) receives from reliable and '
        'best-effort publishers', _STRING, read_only=True,
        constraints=', '.join(QOS_NAMES))),
    'output_qos': ('reliable', _descriptor(
        'QoS of the output publishers; reliable serves reliable and best-effort subscribers',
        _STRING, read_only=True, constraints=', '.join(QOS_NAMES))),
    'input_qos_depth': (10, _descriptor(
        'history depth of the input subscription', _INTEGER, read_only=True,
        integer_range=[IntegerRange(from_value=1, to_value=10000, step=1)])),
    'output_qos_depth': (10, _descriptor(
        'history depth of the output publishers', _INTEGER, read_only=True,
        integer_range=[IntegerRange(from_value=1, to_value=10000, step=1)])),
    'diagnostics_period': (1.0, _descriptor(
        'seconds between two /diagnostics messages (REP 107: about 1)', _DOUBLE,
        floating_point_range=_float_range(0.01, 3600.0))),
    'executor': ('events', _descriptor(
        'executor the node spins in: events (rclpy.experimental.EventsExecutor, least CPU per '
        'message) or single (SingleThreadedExecutor)', _STRING, read_only=True,
        constraints=', '.join(EXECUTORS))),
    'max_batch_size': (100000, _descriptor(
        'largest PoseArray (poses) converted; a larger one is rejected as too_large '
        'unconverted (pose_array input; about 550 bytes of memory per pose)', _INTEGER,
        read_only=True, integer_range=[IntegerRange(from_value=1, to_value=10000000, step=1)])),
}

#: The parameters that the settings object is built from (all but the read-only ones).
RUNTIME_PARAMETERS = tuple(
    name for name, (_, d) in PARAMETERS.items() if not d.read_only)


def check_start_up(values: Dict[str, Any]) -> None:
    """Raise ConfigurationError for a read-only value the node cannot start with."""
    if values['input_type'] not in ALL_INPUT_TYPES:
        raise ConfigurationError(
            f'input_type: expected one of {ALL_INPUT_TYPES}, got {values["input_type"]!r}')
    if values['executor'] not in EXECUTORS:
        raise ConfigurationError(
            f'executor: expected one of {EXECUTORS}, got {values["executor"]!r}')
    for name in ('input_qos', 'output_qos'):
        if values[name] not in QOS_NAMES:
            raise ConfigurationError(
                f'{name}: expected one of {QOS_NAMES}, got {values[name]!r}')
