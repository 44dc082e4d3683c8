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
import re
from typing import Any, Dict, List, NamedTuple, Sequence, Tuple

from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.cdr.outputs import OUTPUT_NAMES
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.frames import BODY_FRAMES
from rot_convert.core.frames import describe_correction
from rot_convert.core.frames import frame_correction
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.frames import WORLD_FRAMES
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Thresholds
from rot_convert.core.report import WARN_MARGIN_DEG
from rot_convert.core.stream import ANGLE_UNITS
from rot_convert.core.stream import StreamOptions
from rot_convert.pipeline.status import describe_convention
import yaml

#: Every accepted value of ``input_type`` (the rows of the input-type table the node reads).
ALL_INPUT_TYPES = NODE_INPUT_TYPES

#: Executors accepted by the ``executor`` parameter.
EXECUTORS = ('wait_set', 'single')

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
    correction: FrameCorrection = IDENTITY_CORRECTION
    output_frame_id: str = ''

    def frames(self) -> str:
        """Describe the frame conversion in one line (the ``frames`` of diagnostics)."""
        return describe_correction(self.correction, self.output_frame_id)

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
                    correction, values.get('output_frame_id', ''))


def _frames_of(values: Dict[str, Any], outputs: Sequence[str]) -> FrameCorrection:
    """
    Return the frame correction of the read-only frame parameters, or raise.

    ``imu`` in ``outputs`` is refused unless ``input_type`` is ``imu``. A value missing from
    ``values`` takes its default.
    """
    def get(name: str) -> Any:
        return values.get(name, PARAMETERS[name][0])
    input_type = get('input_type')
    if 'imu' in outputs and input_type != 'imu':
        raise ConfigurationError(
            f'outputs: imu republishes an Imu input, expected input_type imu, got input_type '
            f'{input_type}')
    try:
        return frame_correction(get('input_world_frame'), get('input_body_frame'),
                                get('mounting_rpy_deg'))
    except RotationError as error:
        raise ConfigurationError(str(error)) from None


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
_STRING_ARRAY = ParameterType.PARAMETER_STRING_ARRAY

#: name: (default, descriptor). Every parameter of the node, in the order of the README.
PARAMETERS = {
    'inputs': ([], _descriptor(
        'names of several inputs in this node: input N subscribes to the relative topic N '
        '(type N.input_type, required), publishes under ~/N/ and has its own N.<parameter> '
        'for every conversion parameter; empty: the one topic input', _STRING_ARRAY,
        read_only=True, constraints='names of letters, digits and _, each once')),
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
        'output topics to publish', _STRING_ARRAY,
        constraints='a list of ' + ', '.join(OUTPUT_NAMES))),
    'gimbal_warn_margin_deg': (WARN_MARGIN_DEG, _descriptor(
        'WARN when the middle Euler angle is closer than this to its singular value (deg)',
        _DOUBLE, floating_point_range=_float_range(0.0, 90.0))),
    'axis_angle_warn_margin_deg': (WARN_MARGIN_DEG, _descriptor(
        'report the rotation angle closer than this to 0 (OK) or to pi (WARN) (deg)',
        _DOUBLE, floating_point_range=_float_range(0.0, 90.0))),
    'norm_tolerance': (DEFAULT_THRESHOLDS.norm_tolerance, _descriptor(
        'normalise and WARN when | |q| - 1 | exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 1.0))),
    'max_norm_error': (DEFAULT_THRESHOLDS.max_norm_error, _descriptor(
        'reject a quaternion when | |q| - 1 | exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 1.0))),
    'orthonormality_tolerance': (DEFAULT_THRESHOLDS.orthonormality_tolerance, _descriptor(
        'project and WARN when ||R^T R - I||_F exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 10.0))),
    'max_orthonormality_error': (DEFAULT_THRESHOLDS.max_orthonormality_error, _descriptor(
        'reject a matrix when ||R^T R - I||_F exceeds this', _DOUBLE,
        floating_point_range=_float_range(0.0, 10.0))),
    'frame_id': ('', _descriptor(
        'frame_id of the outputs for matrix input, which has no header', _STRING)),
    'input_world_frame': ('enu', _descriptor(
        'world axes of the input orientation: enu (x east, y north, z up: REP 103), ned (x '
        'north, y east, z down), nwu (x north, y west, z up); every output is in ENU',
        _STRING, read_only=True, constraints=', '.join(WORLD_FRAMES))),
    'input_body_frame': ('flu', _descriptor(
        'body axes of the input: flu (x forward, y left, z up: REP 103) or frd (x forward, '
        'y right, z down); every output is in the output body frame (FLU)', _STRING,
        read_only=True, constraints=', '.join(BODY_FRAMES))),
    'mounting_rpy_deg': ([0.0, 0.0, 0.0], _descriptor(
        'roll, pitch, yaw (deg, REP 103 extrinsic x, y, z) of the sensor body frame, once '
        'input_body_frame is applied, relative to the output body frame: the angles of a '
        'static transform from the output frame to the sensor frame',
        ParameterType.PARAMETER_DOUBLE_ARRAY, read_only=True,
        constraints='3 finite numbers')),
    'output_frame_id': ('', _descriptor(
        "frame_id of every output; empty keeps the input's", _STRING, read_only=True)),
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
    'executor': ('wait_set', _descriptor(
        "executor the node spins in: wait_set (the package's own single-threaded loop over "
        'one reused wait set: least CPU per message, bounded under overload) or single '
        '(SingleThreadedExecutor: the same behaviour, more CPU per message)', _STRING,
        read_only=True, constraints=', '.join(EXECUTORS))),
    'max_batch_size': (100000, _descriptor(
        'largest PoseArray (poses) converted; a larger one is rejected as too_large '
        'unconverted (pose_array input; about 550 bytes of memory per pose)', _INTEGER,
        read_only=True, integer_range=[IntegerRange(from_value=1, to_value=10000000, step=1)])),
}

#: The parameters that can change while the node runs (all but the read-only ones).
RUNTIME_PARAMETERS = tuple(
    name for name, (_, d) in PARAMETERS.items() if not d.read_only)

#: The read-only parameters the settings object also depends on.
FIXED_SETTINGS_PARAMETERS = ('input_type', 'input_world_frame', 'input_body_frame',
                             'mounting_rpy_deg', 'output_frame_id')

#: The parameters that the settings object is built from.
SETTINGS_PARAMETERS = RUNTIME_PARAMETERS + FIXED_SETTINGS_PARAMETERS

#: The parameters that stay node-wide with ``inputs`` set; every other one is per input.
NODE_WIDE_PARAMETERS = ('inputs', 'output_qos', 'output_qos_depth', 'diagnostics_period',
                        'executor')

#: The parameters each input N of ``inputs`` has its own ``N.<name>`` of.
PER_INPUT_PARAMETERS = tuple(name for name in PARAMETERS if name not in NODE_WIDE_PARAMETERS)

#: What an input name may be: a relative topic name of one token.
INPUT_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')


def base_name(name: str) -> str:
    """Return the parameter of the table that ``name`` (``N.<parameter>`` or one) sets."""
    prefix, dot, base = name.rpartition('.')
    return base if dot and prefix and base in PER_INPUT_PARAMETERS else name


def per_input_descriptor(input_name: str, name: str) -> ParameterDescriptor:
    """Return the descriptor of ``<input_name>.<name>``: what it overrides, for which input."""
    descriptor = PARAMETERS[name][1]
    if name == 'input_type':
        description = (f'message type of the topic {input_name} of input {input_name} '
                       '(required with inputs)')
    else:
        description = (f'{name} of input {input_name} only: {descriptor.description}; '
                       f'defaults to the node-wide {name}')
    return ParameterDescriptor(
        description=description, type=descriptor.type, read_only=descriptor.read_only,
        additional_constraints=descriptor.additional_constraints,
        floating_point_range=descriptor.floating_point_range,
        integer_range=descriptor.integer_range)


def input_values(values: Dict[str, Any], input_name: str) -> Dict[str, Any]:
    """
    Return the values of input ``input_name`` by base name: its own, else the node-wide ones.

    ``values`` holds node-wide names and ``N.<name>`` names; a value missing from both takes
    its default.
    """
    out = {name: values.get(name, default) for name, (default, _) in PARAMETERS.items()}
    prefix = input_name + '.'
    for name, value in values.items():
        if name.startswith(prefix) and name[len(prefix):] in PER_INPUT_PARAMETERS:
            out[name[len(prefix):]] = value
    return out


def known_parameter(name: str, inputs: Sequence[str]) -> bool:
    """Return True if ``name`` is a parameter of a node with these ``inputs``."""
    if name in PARAMETERS:
        return True
    prefix, dot, base = name.rpartition('.')
    return bool(dot) and prefix in inputs and base in PER_INPUT_PARAMETERS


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


#: The accepted values of the parameters that take one of a few words.
CHOICES = {
    'input_type': ALL_INPUT_TYPES,
    'angle_unit': ANGLE_UNITS,
    'quaternion_sign': SIGN_POLICIES,
    'input_qos': QOS_NAMES,
    'output_qos': QOS_NAMES,
    'executor': EXECUTORS,
    'input_world_frame': WORLD_FRAMES,
    'input_body_frame': BODY_FRAMES,
}


def expected_value(name: str) -> str:
    """Describe in words what parameter ``name`` accepts."""
    descriptor = PARAMETERS[name][1]
    if name in CHOICES:
        return 'one of ' + ', '.join(CHOICES[name])
    if name == 'euler_sequence':
        return 'one of the 24 Euler sequences (e.g. xyz, ZYX, zyz) or rpy'
    if name == 'outputs':
        return 'a list of ' + ', '.join(OUTPUT_NAMES) + ' (imu for Imu input only; one or more)'
    if name == 'mounting_rpy_deg':
        return 'a list of 3 finite numbers: roll, pitch, yaw in degrees'
    if name == 'inputs':
        return ('a list of distinct names of letters, digits and _ (starting with a letter), '
                'each a relative topic')
    if descriptor.type == _DOUBLE:
        r = descriptor.floating_point_range[0]
        return f'a number from {r.from_value:g} to {r.to_value:g}'
    if descriptor.type == _INTEGER:
        r = descriptor.integer_range[0]
        return f'a whole number from {r.from_value} to {r.to_value}'
    if descriptor.type == ParameterType.PARAMETER_BOOL:
        return 'true or false'
    return 'a string'


def check_value(name: str, value: Any, where: str = '') -> Any:
    """
    Return ``value`` as parameter ``name`` takes it, or raise ConfigurationError.

    An integer is accepted for a floating-point parameter (and returned as a float), as a
    ROS user writes ``-p diagnostics_period:=5``. The error names the parameter, the value
    given (and ``where`` it came from) and what is expected, in one line.
    """
    base = base_name(name)
    descriptor = PARAMETERS[base][1]
    kind = descriptor.type
    ok = True
    if base == 'inputs':
        ok = (isinstance(value, (list, tuple)) and all(
            isinstance(v, str) and INPUT_NAME.fullmatch(v) for v in value)
            and len(set(value)) == len(value))
    elif kind == _DOUBLE:
        if isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        r = descriptor.floating_point_range[0]
        ok = (isinstance(value, float) and math.isfinite(value)
              and r.from_value <= value <= r.to_value)
    elif kind == _INTEGER:
        r = descriptor.integer_range[0]
        ok = (isinstance(value, int) and not isinstance(value, bool)
              and r.from_value <= value <= r.to_value)
    elif kind == ParameterType.PARAMETER_BOOL:
        ok = isinstance(value, bool)
    elif kind == ParameterType.PARAMETER_DOUBLE_ARRAY:
        # mounting_rpy_deg, the only one: integers are taken as numbers ([0, 0, 90]).
        ok = (isinstance(value, (list, tuple)) and len(value) == 3
              and all(isinstance(v, (int, float)) and not isinstance(v, bool)
                      and math.isfinite(v) for v in value))
        if ok:
            value = [float(v) for v in value]
    elif kind == _STRING_ARRAY:
        # outputs, the other list: an empty one is refused, as a node that converts every
        # message and publishes none of it is a mistake (singularity reports are no output).
        ok = (isinstance(value, (list, tuple)) and len(value) > 0
              and all(isinstance(v, str) for v in value)
              and all(v in OUTPUT_NAMES for v in value))
    else:
        ok = isinstance(value, str)
        if ok and base in CHOICES:
            ok = value in CHOICES[base]
        elif ok and base == 'euler_sequence':
            try:
                parse_sequence(value)
            except RotationError:
                ok = False
    if not ok:
        source = f' ({where})' if where else ''
        raise ConfigurationError(
            f'{name}: got {_show(value)}{source}; expected {expected_value(base)}')
    return value


def _show(value: Any) -> str:
    """Write a parameter value as a user typed it (YAML-like, strings quoted)."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, list):
        return '[' + ', '.join(_show(v) for v in value) + ']'
    return repr(value)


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
        settings_from_values({name: checked.get(name, PARAMETERS[name][0])
                              for name in SETTINGS_PARAMETERS})
    return checked


# --- the command line -------------------------------------------------------------------

class ParameterSource(NamedTuple):
    """One value of one parameter on the command line: where it came from, name, value."""

    where: str
    name: str
    value: Any


#: ROS arguments that take a value we do not need (skipped with it).
_ROS_FLAGS_WITH_VALUE = ('--log-level', '--log-file-name', '-e', '--enclave',
                         '--log-config-file')


def _node_identity(ros_args: Sequence[str], default_name: str) -> Tuple[str, str]:
    """Return (namespace, name) of the node after ``-r __ns:=`` and ``-r __node:=``."""
    namespace, name = '/', default_name
    for flag, value in zip(ros_args, ros_args[1:]):
        if flag in ('-r', '--remap') and ':=' in value:
            key, _, target = value.rpartition(':=')
            key = key.split(':')[-1]
            if key == '__ns':
                namespace = '/' + target.strip('/')
            elif key in ('__node', '__name'):
                name = target
    return namespace, name


def split_ros_arguments(argv: Sequence[str]) -> Tuple[List[str], List[str]]:
    """
    Return (the arguments outside every ``--ros-args`` section, those inside), in order.

    A section runs from ``--ros-args`` to ``--`` or the end, as rcl reads it; the markers
    themselves are in neither list.
    """
    outside: List[str] = []
    inside: List[str] = []
    within = False
    for arg in argv:
        if arg == '--ros-args':
            within = True
        elif arg == '--':
            within = False
        else:
            (inside if within else outside).append(arg)
    return outside, inside


def _file_keys_apply(key: str, fqn: str) -> bool:
    """Return True if a params-file node key (``/**``, ``name``, ``/ns/*``) names ``fqn``."""
    if key == '/**':
        return True
    pattern = re.escape('/' + key.lstrip('/')).replace(r'/\*\*', '(/[^/]+)*')
    return re.fullmatch(pattern.replace(r'\*', '[^/]*'), fqn) is not None


def _file_sources(path: str, fqn: str) -> List[ParameterSource]:
    """Return the values a params file gives the node ``fqn``, wildcard entries first."""
    where = f'--params-file {path}'
    try:
        with open(path, encoding='utf-8') as stream:
            content = yaml.safe_load(stream)
    except OSError as error:
        raise ConfigurationError(f'params file {path}: {error.strerror}') from None
    except yaml.YAMLError as error:
        first = str(error).splitlines()[0]
        raise ConfigurationError(f'params file {path} is not valid YAML: {first}') from None
    if not isinstance(content, dict):
        raise ConfigurationError(
            f'params file {path}: expected node names with ros__parameters, got '
            f'{type(content).__name__}')
    keys = [k for k in content if isinstance(k, str) and _file_keys_apply(k, fqn)]
    keys.sort(key=lambda k: k != '/**')
    sources = []
    for key in keys:
        entry = content[key]
        if not isinstance(entry, dict) or not isinstance(entry.get('ros__parameters'), dict):
            raise ConfigurationError(
                f'params file {path}: {key} has no ros__parameters mapping')
        for name, value in _flatten(entry['ros__parameters']):
            sources.append(ParameterSource(where, name, value))
    return sources


def _flatten(mapping: Dict[Any, Any], prefix: str = '') -> List[Tuple[str, Any]]:
    """Return (dotted name, value) of a parameters mapping: a nested mapping is a prefix."""
    out = []
    for key, value in mapping.items():
        name = prefix + str(key)
        if isinstance(value, dict):
            out.extend(_flatten(value, name + '.'))
        else:
            out.append((name, value))
    return out


def parameter_sources(argv: Sequence[str], node_name: str = 'rot_convert'
                      ) -> List[ParameterSource]:
    """
    Return every parameter value of the command line for the node, in command-line order.

    Reads ``-p``/``--param NAME:=VALUE`` (the value is YAML, as ROS reads it; a
    ``node:NAME:=VALUE`` for another node is skipped) and ``--params-file FILE`` (the
    entries for ``/**`` and for the node's fully qualified name). ROS applies them in this
    order: the later one wins.

    :raises ConfigurationError: for a params file that cannot be read.
    """
    _, ros_args = split_ros_arguments(argv)
    namespace, name = _node_identity(ros_args, node_name)
    fqn = namespace.rstrip('/') + '/' + name
    sources: List[ParameterSource] = []
    i = 0
    while i < len(ros_args):
        flag = ros_args[i]
        value = ros_args[i + 1] if i + 1 < len(ros_args) else None
        if flag in ('-p', '--param') and value is not None:
            key, sep, text = value.partition(':=')
            if sep:
                target, _, key = key.rpartition(':')
                if not target or target in (name, fqn, fqn.lstrip('/')):
                    try:
                        parsed = yaml.safe_load(text) if text else ''
                    except yaml.YAMLError:
                        parsed = text
                    sources.append(ParameterSource(f'-p {value}', key, parsed))
            i += 2
        elif flag == '--params-file' and value is not None:
            sources.extend(_file_sources(value, fqn))
            i += 2
        elif flag in ('-r', '--remap') + _ROS_FLAGS_WITH_VALUE:
            i += 2
        else:
            i += 1
    return sources


def check_command_line(argv: Sequence[str], node_name: str = 'rot_convert'
                       ) -> List[str]:
    """
    Check every parameter value of the command line; return warnings for the log.

    Each value is checked on its own, so a bad value is reported even where ROS would
    silently drop it (a ``-p`` of another type than a params file's). A warning says
    when a params file later on the command line overrides a ``-p`` value, and when a
    name is not a parameter of the node.

    :raises ConfigurationError: for the first bad value.
    """
    warnings = []
    explicit: Dict[str, Tuple[ParameterSource, Any]] = {}   # the last -p of each name
    final: Dict[str, Any] = {}
    sources = parameter_sources(argv, node_name)
    inputs: List[str] = []
    for source in sources:
        if source.name == 'inputs':
            inputs = check_value('inputs', source.value, source.where)
    for source in sources:
        if not known_parameter(source.name, inputs):
            if source.name != 'use_sim_time' and not source.name.startswith('qos_overrides'):
                warnings.append(
                    f'{source.name} ({source.where}) is not a parameter of this node; '
                    'it has no effect')
            continue
        value = check_value(source.name, source.value, source.where)
        if source.where.startswith('-p'):
            explicit[source.name] = (source, value)
        elif source.name in explicit and explicit[source.name][1] != value:
            warnings.append(
                f'{source.name}: {explicit[source.name][0].where} is overridden by the later '
                f'{source.where} ({_show(value)}); ROS applies parameter sources in '
                'command-line order and the later one wins')
        final[source.name] = value
    check_start_up(final)
    return warnings
