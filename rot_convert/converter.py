"""
The ``converter`` node: republish every orientation as quaternion, Euler and axis-angle.

Subscribes to the relative topic ``input`` (type chosen by the read-only parameter
``input_type``), converts each message with :mod:`rot_convert.core` and publishes
``~/quaternion``, ``~/euler``, ``~/axis_angle`` and ``~/matrix`` (as selected by
``outputs``) with the input header, ``~/singularity`` for every message whose report is not
OK, and ``/diagnostics`` every ``diagnostics_period`` seconds.

Parameters are validated in an on-set callback and applied in a post-set callback that
swaps one immutable :class:`Settings` object, so every message is converted with one
consistent setting and no parameter is looked up per message.

``input_type: pose_array`` (geometry_msgs/PoseArray) converts all N orientations of a message
in one numpy batch call (:mod:`rot_convert.pose_array`) and publishes ``~/quaternions``,
``~/euler_array`` and ``~/axis_angle_array``.

The per-message path is kept short (measured with ``bench/bench_node.py``): the output
messages are allocated once and refilled (rclpy serializes on ``publish``, so a message
object can be reused at once), and the node spins in the executor chosen by the read-only
parameter ``executor``: ``events`` (rclpy.experimental.EventsExecutor, the default: about half
the CPU per message of ``single``) or ``single`` (SingleThreadedExecutor).
"""

import copy
from dataclasses import dataclass
import math
import signal
import sys
import time
from typing import Any, Callable, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import FloatingPointRange
from rcl_interfaces.msg import IntegerRange
from rcl_interfaces.msg import ParameterDescriptor
from rcl_interfaces.msg import ParameterType
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.event_handler import QoSOfferedIncompatibleQoSInfo
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.executors import ExternalShutdownException
from rclpy.executors import SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy
from rclpy.qos import qos_policy_name_from_kind
from rclpy.qos import qos_profile_sensor_data
from rclpy.qos import QoSProfile
from rclpy.qos import ReliabilityPolicy
from rot_convert import adapters
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import unwrap_euler
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import Level
from rot_convert.core.report import Thresholds
from rot_convert.diagnostics import ConversionCounters
from rot_convert.diagnostics import RateMeter
from rot_convert.diagnostics import TaskStatus
from rot_convert.diagnostics import Updater
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header

RCLError = rclpy_implementation.RCLError

#: Input types converted in one batch call per message (not in ``adapters.INPUTS``).
BATCH_INPUT_TYPES = ('pose_array',)

#: Every accepted value of ``input_type``.
ALL_INPUT_TYPES = adapters.INPUT_TYPES + BATCH_INPUT_TYPES

#: Executors accepted by the ``executor`` parameter.
EXECUTORS = ('events', 'single')

#: QoS names accepted by ``input_qos`` and ``output_qos``.
QOS_NAMES = ('sensor_data', 'reliable', 'system_default')

#: Seconds between two log lines of the same reject reason.
REJECT_LOG_PERIOD = 1.0


class ConfigurationError(ValueError):
    """Raise for a parameter value that the node cannot run with."""


def qos_profile(name: str, depth: int) -> QoSProfile:
    """
    Return the QoS profile called ``name`` with a keep-last history of ``depth``.

    ``sensor_data`` is best effort and volatile: it receives from reliable and best-effort
    publishers alike. ``reliable`` is reliable and volatile: as a publisher it serves
    reliable and best-effort subscribers alike. ``system_default`` leaves reliability and
    durability to the middleware.
    """
    if name == 'sensor_data':
        profile = QoSProfile(
            history=qos_profile_sensor_data.history, depth=depth,
            reliability=qos_profile_sensor_data.reliability,
            durability=qos_profile_sensor_data.durability)
    elif name == 'reliable':
        profile = QoSProfile(depth=depth, reliability=ReliabilityPolicy.RELIABLE)
    elif name == 'system_default':
        profile = QoSProfile(
            history=HistoryPolicy.KEEP_LAST, depth=depth,
            reliability=ReliabilityPolicy.SYSTEM_DEFAULT)
    else:
        raise ConfigurationError(f'unknown QoS {name!r}; expected one of {QOS_NAMES}')
    return profile


@dataclass(frozen=True, slots=True)
class Settings:
    """Everything a message's conversion depends on, swapped whole on a parameter change."""

    sequence: str
    angle_unit: str
    sign: str
    unwrap: bool
    outputs: frozenset
    thresholds: Thresholds
    frame_id: str
    diagnostics_period: float

    def convention(self) -> str:
        """Describe the active convention in one line."""
        kind = 'extrinsic' if self.sequence.islower() else 'intrinsic'
        return (f'euler {self.sequence} ({kind}) in {self.angle_unit}, '
                f'quaternion sign {self.sign}, unwrap {self.unwrap}')


def settings_from_values(values: Dict[str, Any]) -> Settings:
    """
    Build :class:`Settings` from parameter values, or raise ConfigurationError.

    The message of the error is the reason shown to whoever set the parameter.
    """
    try:
        sequence = parse_sequence(values['euler_sequence']).name
    except RotationError as error:
        raise ConfigurationError(f'euler_sequence: {error}') from None
    if values['angle_unit'] not in adapters.ANGLE_UNITS:
        raise ConfigurationError(
            f'angle_unit: expected one of {adapters.ANGLE_UNITS}, got {values["angle_unit"]!r}')
    if values['quaternion_sign'] not in SIGN_POLICIES:
        raise ConfigurationError(
            f'quaternion_sign: expected one of {SIGN_POLICIES}, '
            f'got {values["quaternion_sign"]!r}')
    outputs = tuple(values['outputs'])
    unknown = [name for name in outputs if name not in adapters.OUTPUT_NAMES]
    if unknown:
        raise ConfigurationError(
            f'outputs: unknown {unknown}; expected a list of {adapters.OUTPUT_NAMES}')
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
    return Settings(
        sequence, values['angle_unit'], values['quaternion_sign'], values['unwrap_euler'],
        frozenset(outputs), thresholds, values['frame_id'], values['diagnostics_period'])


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
        constraints='a list of ' + ', '.join(adapters.OUTPUT_NAMES))),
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
}

#: The parameters that the settings object is built from (all but input_type and QoS).
RUNTIME_PARAMETERS = tuple(
    name for name, (_, d) in PARAMETERS.items() if not d.read_only)


class ConverterNode(Node):
    """Convert every orientation on ``input`` into the typed outputs, with diagnostics."""

    def __init__(self, node_name: str = 'rot_convert', **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        for name, (default, descriptor) in PARAMETERS.items():
            self.declare_parameter(name, default, copy.deepcopy(descriptor))
        self._input_type = self.get_parameter('input_type').value
        if self._input_type not in ALL_INPUT_TYPES:
            raise ConfigurationError(
                f'input_type: expected one of {ALL_INPUT_TYPES}, '
                f'got {self._input_type!r}')
        self.executor_kind = self.get_parameter('executor').value
        if self.executor_kind not in EXECUTORS:
            raise ConfigurationError(
                f'executor: expected one of {EXECUTORS}, got {self.executor_kind!r}')
        self._batch = self._input_type in BATCH_INPUT_TYPES
        self._spec = None if self._batch else adapters.INPUTS[self._input_type]
        msg_type = PoseArray if self._batch else self._spec.msg_type
        self._settings = settings_from_values(self._runtime_values())
        input_qos_name = self.get_parameter('input_qos').value
        input_qos = qos_profile(input_qos_name, self.get_parameter('input_qos_depth').value)
        output_qos = qos_profile(
            self.get_parameter('output_qos').value, self.get_parameter('output_qos_depth').value)

        self._counters = ConversionCounters()
        self._previous_quaternion = None
        self._previous_euler: Optional[tuple] = None   # (sequence, unwrapped angles)
        self._last_reject_log: Dict[str, float] = {}
        self._suppressed: Dict[str, int] = {}
        self._status_name = f'{self.get_name()}: singularity'

        # All output publishers are created up front, enabled or not, so that the topic
        # graph does not change when ``outputs`` changes at runtime.
        events = PublisherEventCallbacks(incompatible_qos=self.on_output_incompatible_qos)
        self._pub_quaternion = self.create_publisher(
            QuaternionStamped, '~/quaternion', output_qos, event_callbacks=events)
        self._pub_euler = self.create_publisher(
            Vector3Stamped, '~/euler', output_qos, event_callbacks=events)
        self._pub_axis_angle = self.create_publisher(
            Vector3Stamped, '~/axis_angle', output_qos, event_callbacks=events)
        self._pub_matrix = self.create_publisher(
            Float64MultiArray, '~/matrix', output_qos, event_callbacks=events)
        self._pub_singularity = self.create_publisher(
            DiagnosticArray, '~/singularity', output_qos, event_callbacks=events)
        # Reused output messages (see the module docstring).
        self._out_quaternion = QuaternionStamped()
        self._out_euler = Vector3Stamped()
        self._out_axis_angle = Vector3Stamped()
        if self._batch:
            # Imported here: numpy and the batch path cost start-up time the other inputs
            # do not need.
            from rot_convert import pose_array
            self._pose_array_io = pose_array
            self._pub_quaternions = self.create_publisher(
                PoseArray, '~/quaternions', output_qos, event_callbacks=events)
            self._pub_euler_array = self.create_publisher(
                Float64MultiArray, '~/euler_array', output_qos, event_callbacks=events)
            self._pub_axis_angle_array = self.create_publisher(
                Float64MultiArray, '~/axis_angle_array', output_qos, event_callbacks=events)
            self._previous_batch = None
        self._subscription = self.create_subscription(
            msg_type, 'input', self.on_pose_array if self._batch else self.on_input,
            input_qos, event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=self.on_input_incompatible_qos), raw=self._batch)

        self._rate = RateMeter(self.get_clock())
        self._updater = Updater(self, self._settings.diagnostics_period)
        self._updater.add(f'{self.get_name()}: conversion', self.fill_diagnostics)

        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.get_logger().info(
            f'converting {self._input_type} ({msg_type.__name__}) on '
            f'{self._subscription.topic_name} with {input_qos_name} QoS; '
            f'{self._settings.convention()}')

    # --- parameters ---------------------------------------------------------------------

    def _runtime_values(self, changes: Optional[List[Parameter]] = None) -> Dict[str, Any]:
        values = {name: self.get_parameter(name).value for name in RUNTIME_PARAMETERS}
        for parameter in changes or ():
            if parameter.name in values:
                values[parameter.name] = parameter.value
        return values

    def on_set_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        """Accept a change only if the resulting settings are valid, else give the reason."""
        try:
            settings_from_values(self._runtime_values(parameters))
        except ConfigurationError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def on_parameters_set(self, parameters: List[Parameter]) -> None:
        """Swap in the new settings; the next message is converted with them."""
        settings = settings_from_values(self._runtime_values())
        if settings.unwrap and not self._settings.unwrap:
            self._previous_euler = None     # unwrap afresh, not from a stale angle
        self._settings = settings
        self._updater.set_period(settings.diagnostics_period)

    # --- QoS events ---------------------------------------------------------------------

    def on_input_incompatible_qos(self, event: QoSRequestedIncompatibleQoSInfo) -> None:
        """Count and log a publisher on ``input`` whose QoS does not match ours."""
        self._counters.qos_event()
        self.get_logger().warning(
            f'input {self._subscription.topic_name}: a publisher offers incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')

    def on_output_incompatible_qos(self, event: QoSOfferedIncompatibleQoSInfo) -> None:
        """Count and log a subscriber of an output whose QoS does not match ours."""
        self._counters.qos_event()
        self.get_logger().warning(
            'an output subscriber requests incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')

    # --- per message --------------------------------------------------------------------

    def on_input(self, msg: Any) -> None:
        """Convert one input message and publish its outputs."""
        settings = self._settings
        counters = self._counters
        counters.received += 1
        spec = self._spec
        if self._input_type == 'imu' and msg.orientation_covariance[0] == -1.0:
            counters.skipped_no_orientation += 1
            return
        if spec.has_header:
            header = msg.header
        else:
            header = Header(stamp=self.get_clock().now().to_msg(), frame_id=settings.frame_id)
        previous = self._previous_quaternion if settings.sign == 'continuous' else None
        try:
            conversion = adapters.convert_message(
                msg, self._input_type, sequence=settings.sequence, sign=settings.sign,
                previous=previous, thresholds=settings.thresholds,
                angle_unit=settings.angle_unit)
        except RotationError as error:
            counters.reject(error.reason)
            self._pub_singularity.publish(adapters.diagnostic_array(
                header, adapters.rejected_status(
                    self._status_name, header.frame_id, error, self._input_type)))
            self._log_reject(error)
            return
        report = conversion.report
        counters.record(report)
        self._previous_quaternion = conversion.quaternion
        outputs = settings.outputs
        if 'quaternion' in outputs:
            out = self._out_quaternion
            out.header = header
            q, o = conversion.quaternion, out.quaternion
            o.x, o.y, o.z, o.w = q[1], q[2], q[3], q[0]
            self._pub_quaternion.publish(out)
        if 'euler' in outputs or settings.unwrap:
            angles = conversion.euler
            if settings.unwrap:
                last = self._previous_euler
                if last is not None and last[0] == settings.sequence:
                    angles = unwrap_euler(angles, last[1])
                self._previous_euler = (settings.sequence, angles)
            if 'euler' in outputs:
                if settings.angle_unit != 'rad':
                    angles = adapters.euler_in_unit(angles, settings.angle_unit)
                out = self._out_euler
                out.header = header
                v = out.vector
                v.x, v.y, v.z = angles
                self._pub_euler.publish(out)
        if 'axis_angle' in outputs:
            out = self._out_axis_angle
            out.header = header
            v = out.vector
            v.x, v.y, v.z = conversion.rotation_vector
            self._pub_axis_angle.publish(out)
        if 'matrix' in outputs:
            self._pub_matrix.publish(adapters.matrix_multiarray(conversion.matrix))
        if report.level != Level.OK:
            self._pub_singularity.publish(adapters.diagnostic_array(
                header, adapters.singularity_status(
                    self._status_name, header.frame_id, report, self._input_type)))

    def on_pose_array(self, data: bytes) -> None:
        """Convert the N orientations of one serialized PoseArray in one batch call."""
        settings = self._settings
        counters = self._counters
        pose_array_io = self._pose_array_io
        try:
            view = pose_array_io.read_pose_array(data)
        except ValueError as error:
            counters.received += 1
            self._reject_whole(RotationError(f'unreadable PoseArray: {error}', 'shape'))
            return
        counters.received += len(view.poses)
        try:
            conversion = pose_array_io.convert_poses(
                view, sequence=settings.sequence, sign=settings.sign,
                previous=self._previous_batch, thresholds=settings.thresholds)
        except RotationError as error:   # a bad option; rows are masked, never raised
            self._reject_whole(error)
            return
        self._previous_batch = conversion.quaternion
        outputs = settings.outputs
        if 'quaternion' in outputs:
            self._pub_quaternions.publish(
                pose_array_io.pose_array_bytes(view, pose_array_io.xyzw_of(conversion)))
        if 'euler' in outputs:
            self._pub_euler_array.publish(pose_array_io.multiarray_n_by_3(pose_array_io.voided(
                pose_array_io.euler_in_unit(conversion.euler, settings.angle_unit),
                conversion.valid)))
        if 'axis_angle' in outputs:
            self._pub_axis_angle_array.publish(pose_array_io.multiarray_n_by_3(
                pose_array_io.voided(conversion.rotation_vector, conversion.valid)))
        found = pose_array_io.statuses(
            self._status_name, view.frame_id, conversion, self._input_type, counters)
        if found:
            header = Header(frame_id=view.frame_id)
            header.stamp.sec, header.stamp.nanosec = view.stamp
            self._pub_singularity.publish(DiagnosticArray(header=header, status=found))
            index = pose_array_io.first_invalid(conversion)
            if index is not None:
                self._log_reject(RotationError(
                    f'pose {index}: {conversion.errors[index]}', str(conversion.reasons[index])))

    def _reject_whole(self, error: RotationError) -> None:
        """Count, report and log a PoseArray that could not be converted at all."""
        self._counters.reject(error.reason)
        header = Header()
        self._pub_singularity.publish(adapters.diagnostic_array(header, adapters.rejected_status(
            self._status_name, '', error, self._input_type)))
        self._log_reject(error)

    def _log_reject(self, error: RotationError) -> None:
        """Log a rejected input, at most once per REJECT_LOG_PERIOD per reason."""
        now = time.monotonic()
        reason = error.reason
        last = self._last_reject_log.get(reason)
        if last is not None and now - last < REJECT_LOG_PERIOD:
            self._suppressed[reason] = self._suppressed.get(reason, 0) + 1
            return
        self._last_reject_log[reason] = now
        more = self._suppressed.pop(reason, 0)
        suffix = f' ({more} more rejected for this reason since the last line)' if more else ''
        self.get_logger().error(f'input rejected ({reason}): {error}{suffix}')

    # --- diagnostics --------------------------------------------------------------------

    def fill_diagnostics(self, status: TaskStatus) -> None:
        """Fill the ``<node name>: conversion`` status of ``/diagnostics``."""
        settings = self._settings
        self._counters.fill(status, self._rate.sample(self._counters.received))
        status.add('input type', self._input_type)
        status.add('input topic', self._subscription.topic_name)
        status.add('input publishers', self._subscription.get_publisher_count())
        status.add('euler sequence', settings.sequence)
        status.add('angle unit', settings.angle_unit)
        status.add('quaternion sign', settings.sign)
        status.add('unwrap euler', settings.unwrap)
        status.add('outputs', ','.join(n for n in adapters.OUTPUT_NAMES if n in settings.outputs))
        status.add('convention', settings.convention())

    def destroy_node(self) -> None:
        """Destroy the diagnostics updater, then the node."""
        self._updater.destroy()
        super().destroy_node()


def _ignore_signals() -> None:
    """Ignore SIGINT and SIGTERM while the node shuts down (cleanup is bounded)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_IGN)


def spin(node: Node, kind: str = 'single') -> None:
    """
    Spin ``node`` in the executor ``kind`` names until the context shuts down.

    ``single`` is rclpy's SingleThreadedExecutor (what ``rclpy.spin`` runs, here on the
    node's own context). ``events`` is
    rclpy.experimental.EventsExecutor; its ``spin()`` never returns in the rclpy 7.1.6
    wheels (it busy-loops with the GIL held, runs no callback and ignores SIGINT), while
    ``spin_once`` with a timeout delivers messages and timers, runs other threads and ends
    on SIGINT and SIGTERM, so that is what runs here. Shutting the context down wakes it.
    """
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        executor = EventsExecutor(context=node.context)
    else:
        executor = SingleThreadedExecutor(context=node.context)
    try:
        executor.add_node(node)
        while node.context.ok():
            executor.spin_once(timeout_sec=0.5)
    finally:
        executor.shutdown()


def spin_node(make_node: Callable[[], Node], args: Optional[List[str]] = None) -> None:
    """
    Initialise rclpy, spin the node ``make_node`` returns until SIGINT or SIGTERM, clean up.

    rclpy 7.1.6 installs handlers for both signals in ``rclpy.init``: they shut the
    context down, so spin raises ExternalShutdownException (SIGINT may also raise
    KeyboardInterrupt). If the signal lands while spin_once builds its wait set, rclpy
    raises RCLError ("the given context is not valid") instead; with the context shut
    down that is the same clean shutdown. Once spin has returned, further signals are
    ignored so that a second Ctrl-C cannot interrupt the cleanup halfway. Exit status 0.
    """
    rclpy.init(args=args)
    node = None
    try:
        node = make_node()
        spin(node, getattr(node, 'executor_kind', 'single'))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except RCLError:
        if rclpy.ok():
            raise
    finally:
        _ignore_signals()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()


def main(args: Optional[List[str]] = None) -> None:
    """Run the converter node until SIGINT or SIGTERM; exit with status 0 either way."""
    try:
        spin_node(ConverterNode, args)
    except ConfigurationError as error:
        print(f'rot_convert converter: invalid parameter: {error}', file=sys.stderr)
        sys.exit(2)


if __name__ == '__main__':
    main()
