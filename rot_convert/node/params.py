"""
The ``converter`` node's parameter table: every parameter, its default, descriptor and check.

* :data:`PARAMETERS`: every parameter as a :class:`rot_convert.node.parameters.Row`
  (default, descriptor, the words of what it takes, its check), in the order of the README
  and of ``config/params.yaml``; ``PARAMETERS[name][0]`` is its default and
  ``PARAMETERS[name][1]`` its descriptor;
* which of them change at run time, which stay node-wide with ``inputs`` and how an input's
  ``N.<name>`` maps to its row (:func:`base_name`, :func:`input_values`);
* :func:`check_value`: one value as the node takes it, or ConfigurationError in one line.

The values together become the node's ``Settings`` in :mod:`rot_convert.node.settings`; the
command line is read by :mod:`rot_convert.node.command_line`. Nothing here needs a node.
"""

import re
from typing import Any, Dict, Optional, Sequence

from rcl_interfaces.msg import ParameterDescriptor
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.cdr.outputs import DEFAULT_OUTPUTS
from rot_convert.cdr.outputs import OUTPUT_NAMES
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.frames import BODY_FRAMES
from rot_convert.core.frames import WORLD_FRAMES
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import WARN_MARGIN_DEG
from rot_convert.core.stream import ANGLE_UNITS
from rot_convert.node import parameters
from rot_convert.node.parameters import choice
from rot_convert.node.parameters import ConfigurationError  # noqa: F401 (its errors)
from rot_convert.node.parameters import flag
from rot_convert.node.parameters import number
from rot_convert.node.parameters import number_list
from rot_convert.node.parameters import QOS_NAMES
from rot_convert.node.parameters import Row
from rot_convert.node.parameters import text
from rot_convert.node.parameters import text_list
from rot_convert.node.parameters import whole

#: Every accepted value of ``input_type`` (the rows of the input-type table the node reads).
ALL_INPUT_TYPES = NODE_INPUT_TYPES

#: Executors accepted by the ``executor`` parameter.
EXECUTORS = ('wait_set', 'single')

#: What an input name may be: a relative topic name of one token.
INPUT_NAME = re.compile(r'[A-Za-z][A-Za-z0-9_]*')


def _euler_sequence(value: str) -> str:
    """Return ``value`` if it names one of the 24 Euler sequences (or rpy), else None."""
    try:
        parse_sequence(value)
    except RotationError:
        return None
    return value


def _input_names(names: Sequence[str]) -> bool:
    return (all(INPUT_NAME.fullmatch(name) for name in names)
            and len(set(names)) == len(names))


def _output_names(names: Sequence[str]) -> bool:
    # An empty list is refused: a node that converts every message and publishes none of
    # it is a mistake (singularity reports are no output).
    return len(names) > 0 and all(name in OUTPUT_NAMES for name in names)


def _margin(description: str) -> Row:
    return number(WARN_MARGIN_DEG, description, 0.0, 90.0)


#: name: Row(default, descriptor, expected, check). Every parameter of the node, in the
#: order of the README.
PARAMETERS: Dict[str, Row] = {
    'inputs': text_list(
        [], 'names of several inputs in this node: input N subscribes to the relative topic N '
        '(type N.input_type, required), publishes under ~/N/ and has its own N.<parameter> '
        'for every conversion parameter; empty: the one topic input',
        'a list of distinct names of letters, digits and _ (starting with a letter), each a '
        'relative topic', check=_input_names, read_only=True,
        constraints='names of letters, digits and _, each once'),
    'input_type': choice('quaternion', 'message type of the input topic', ALL_INPUT_TYPES,
                         read_only=True),
    'euler_sequence': text(
        'xyz', 'Euler sequence of ~/euler and of euler input: lower case extrinsic, upper case '
        'intrinsic, alias rpy = xyz (REP 103 roll, pitch, yaw)',
        constraints='any of the 24 sequences, e.g. xyz, ZYX, zyz, or rpy',
        expected='one of the 24 Euler sequences (e.g. xyz, ZYX, zyz) or rpy',
        check=_euler_sequence),
    'angle_unit': choice('rad', 'unit of ~/euler and of euler input', ANGLE_UNITS),
    'quaternion_sign': choice(
        'keep', 'sign of ~/quaternion: keep as computed, positive_w, or continuous (same '
        'hemisphere as the previous message)', SIGN_POLICIES),
    'unwrap_euler': flag(
        False, 'keep each Euler angle continuous between messages instead of wrapping at +-pi'),
    'outputs': text_list(
        list(DEFAULT_OUTPUTS), 'output topics to publish',
        'a list of ' + ', '.join(OUTPUT_NAMES) + ' (euler_covariance, euler_stddev, '
        'euler_rate and the whole messages, imu to magnetic_field, for the input types '
        'docs/node.md gives; one or more)',
        check=_output_names, constraints='a list of ' + ', '.join(OUTPUT_NAMES)),
    'gimbal_warn_margin_deg': _margin(
        'WARN when the middle Euler angle is closer than this to its singular value (deg)'),
    'axis_angle_warn_margin_deg': _margin(
        'report the rotation angle closer than this to 0 (OK) or to pi (WARN) (deg)'),
    'norm_tolerance': number(
        DEFAULT_THRESHOLDS.norm_tolerance, 'normalise and WARN when | |q| - 1 | exceeds this',
        0.0, 1.0),
    'max_norm_error': number(
        DEFAULT_THRESHOLDS.max_norm_error, 'reject a quaternion when | |q| - 1 | exceeds this',
        0.0, 1.0),
    'orthonormality_tolerance': number(
        DEFAULT_THRESHOLDS.orthonormality_tolerance,
        'project and WARN when ||R^T R - I||_F exceeds this', 0.0, 10.0),
    'max_orthonormality_error': number(
        DEFAULT_THRESHOLDS.max_orthonormality_error,
        'reject a matrix when ||R^T R - I||_F exceeds this', 0.0, 10.0),
    'frame_id': text('', 'frame_id of the outputs for matrix input, which has no header'),
    'input_world_frame': choice(
        'enu', 'world axes of the input orientation: enu (x east, y north, z up: REP 103), '
        'ned (x north, y east, z down), nwu (x north, y west, z up), in either case; every '
        'output is in ENU', WORLD_FRAMES, read_only=True, any_case=True),
    'input_body_frame': choice(
        'flu', 'body axes of the input: flu (x forward, y left, z up: REP 103) or frd (x '
        'forward, y right, z down), in either case; every output is in the output body '
        'frame (FLU)', BODY_FRAMES, read_only=True, any_case=True),
    'mounting_rpy_deg': number_list(
        [0.0, 0.0, 0.0], 'roll, pitch, yaw (deg, REP 103 extrinsic x, y, z) of the sensor '
        'body frame, once input_body_frame is applied, relative to the output body frame: '
        'the angles of a static transform from the output frame to the sensor frame', 3,
        'a list of 3 finite numbers: roll, pitch, yaw in degrees', read_only=True,
        constraints='3 finite numbers'),
    'output_frame_id': text(
        '', 'frame_id of the output body frame: the header of the outputs of Imu and '
        'MagneticField input, the child_frame_id of Odometry and Transform; empty keeps the '
        "input's", read_only=True),
    'output_world_frame_id': text(
        '', 'frame_id of the output world frame: the header of the outputs of every input '
        "but Imu and MagneticField; empty keeps the input's", read_only=True),
    'input_qos': choice(
        'sensor_data', 'QoS of the input subscription; sensor_data (best effort) receives '
        'from reliable and best-effort publishers', QOS_NAMES, read_only=True),
    'output_qos': choice(
        'reliable', 'QoS of the output publishers; reliable serves reliable and best-effort '
        'subscribers', QOS_NAMES, read_only=True),
    'input_qos_depth': whole(10, 'history depth of the input subscription', 1, 10000,
                             read_only=True),
    'output_qos_depth': whole(10, 'history depth of the output publishers', 1, 10000,
                              read_only=True),
    'diagnostics_period': number(
        1.0, 'seconds between two /diagnostics messages (REP 107: about 1)', 0.01, 3600.0),
    'executor': choice(
        'wait_set', "executor the node spins in: wait_set (the package's own single-threaded "
        'loop over one reused wait set, bounded under overload) or single '
        '(SingleThreadedExecutor: the same behaviour); their CPU per message is in '
        'BENCHMARKS.md', EXECUTORS, read_only=True),
    'autostart': flag(
        True, 'configure and activate the node at start-up; false: it starts unconfigured '
        'and the lifecycle services (~/change_state) drive it', read_only=True),
    'max_batch_size': whole(
        100000, 'largest PoseArray (poses) converted; a larger one is rejected as too_large '
        'unconverted (pose_array input; memory grows with the poses: docs/node.md)', 1,
        10000000, read_only=True),
}

#: The parameters that can change while the node runs (all but the read-only ones).
RUNTIME_PARAMETERS = tuple(
    name for name, row in PARAMETERS.items() if not row.descriptor.read_only)

#: The read-only parameters the settings object also depends on.
FIXED_SETTINGS_PARAMETERS = ('input_type', 'input_world_frame', 'input_body_frame',
                             'mounting_rpy_deg', 'output_frame_id', 'output_world_frame_id')

#: The parameters that the settings object is built from.
SETTINGS_PARAMETERS = RUNTIME_PARAMETERS + FIXED_SETTINGS_PARAMETERS

#: The parameters that stay node-wide with ``inputs`` set; every other one is per input.
NODE_WIDE_PARAMETERS = ('inputs', 'output_qos', 'output_qos_depth', 'diagnostics_period',
                        'executor', 'autostart')

#: The parameters each input N of ``inputs`` has its own ``N.<name>`` of.
PER_INPUT_PARAMETERS = tuple(name for name in PARAMETERS if name not in NODE_WIDE_PARAMETERS)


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
    out = {name: values.get(name, row.default) for name, row in PARAMETERS.items()}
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


def row_of(name: str, inputs: Sequence[str] = ()) -> Optional[str]:
    """Return the row of :data:`PARAMETERS` that checks ``name``; None for no parameter."""
    return base_name(name) if known_parameter(name, inputs) else None


def expected_value(name: str) -> str:
    """Describe in words what parameter ``name`` accepts."""
    return PARAMETERS[name].expected


def check_value(name: str, value: Any, where: str = '') -> Any:
    """
    Return ``value`` as parameter ``name`` (``N.<parameter>`` too) takes it, or raise.

    An integer is accepted for a floating-point parameter (and returned as a float), as a
    ROS user writes ``-p diagnostics_period:=5``; a frame name in either case is returned
    as the table spells it. The ConfigurationError names the parameter, the value given
    (and ``where`` it came from) and what is expected, in one line.
    """
    return parameters.check_value(PARAMETERS, name, value, where, base_name(name))
