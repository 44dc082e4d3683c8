"""
The ``converter`` node: republish every orientation as quaternion, Euler and axis-angle.

Subscribes to the relative topic ``input`` (type chosen by the read-only parameter
``input_type``), converts each message and publishes ``~/quaternion``, ``~/euler``,
``~/axis_angle`` and ``~/matrix`` (as selected by ``outputs``) with the input header,
``~/singularity`` for every message whose report is not OK, and ``/diagnostics`` every
``diagnostics_period`` seconds. ``input_type: pose_array`` converts all N orientations of a
message in one batch call and publishes ``~/quaternions``, ``~/euler_array`` and
``~/axis_angle_array``.

Each message goes boundary -> stream -> boundary. The subscription is raw: the orientation
and the header are read straight out of the serialized bytes (:mod:`rot_convert.cdr`),
:class:`rot_convert.core.stream.OrientationStream` converts them with the state between
messages, and each output is written as bytes from a template with the input's header bytes
copied (:meth:`ConverterNode.handle_bytes`). A payload in another encoding than
little-endian plain CDR is deserialized by rclpy and takes the typed path
(:meth:`ConverterNode.handle_message`: :mod:`rot_convert.messages` reads the message object
and fills output messages); ``/diagnostics`` counts the messages of each path. Bytes that are
no serialized message of the input type are rejected with reason ``malformed``. Both
handlers return what they would publish, so tests drive them without DDS;
``ConverterNode(typed=True)`` subscribes to message objects and takes the typed path for
every message (for tests and the benchmark's side-by-side figures; no parameter selects it).
Parameters (:mod:`rot_convert.params`) are validated in an on-set callback and applied in
a post-set callback that swaps one immutable settings object; spinning and QoS are in
:mod:`rot_convert.runtime`.
"""

import copy
import sys
import textwrap
import time
from typing import Any, Dict, List, Optional, Sequence, Tuple

from builtin_interfaces.msg import Time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.event_handler import QoSMessageLostInfo
from rclpy.event_handler import QoSOfferedIncompatibleQoSInfo
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_policy_name_from_kind
from rot_convert import cdr
from rot_convert import messages
from rot_convert.core.errors import RotationError
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.report import Level
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.diagnostics import ConversionCounters
from rot_convert.diagnostics import RateMeter
from rot_convert.diagnostics import TaskStatus
from rot_convert.diagnostics import Updater
from rot_convert.graph import GraphWatch
from rot_convert.params import BATCH_INPUT_TYPES
from rot_convert.params import check_command_line
from rot_convert.params import check_start_up
from rot_convert.params import ConfigurationError
from rot_convert.params import expected_value
from rot_convert.params import OUTPUT_NAMES
from rot_convert.params import PARAMETERS
from rot_convert.params import RUNTIME_PARAMETERS
from rot_convert.params import settings_from_values
from rot_convert.runtime import check_rclpy
from rot_convert.runtime import print_help
from rot_convert.runtime import qos_profile
from rot_convert.runtime import security_mode
from rot_convert.runtime import spin_node
from rot_convert.runtime import wants_help
from rot_convert.status import in_ros_order
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header

#: Seconds between two log lines of the same reject reason.
REJECT_LOG_PERIOD = 1.0

#: What a handler returns: (publisher, serialized bytes or message) in publishing order.
Published = List[Tuple[Any, Any]]


class ConverterNode(Node):
    """
    Convert every orientation on ``input`` into the typed outputs, with diagnostics.

    :param typed: subscribe to message objects and take the typed path for every message,
        not the raw-CDR path (tests and benchmarks only; the outputs are the same).
    """

    def __init__(self, node_name: str = 'rot_convert', *,
                 start_up_warnings: Sequence[str] = (), typed: bool = False,
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._typed = typed
        self._raw_messages = 0
        self._typed_messages = 0
        self._declare_parameters()
        for warning in start_up_warnings:
            self.get_logger().warning(warning)
        self._input_type = self.get_parameter('input_type').value
        self.executor_kind, self._raw_publish = check_rclpy(
            self, self.get_parameter('executor').value, raw_publish=True)
        self._values = self._runtime_values()
        self._settings = settings_from_values(self._values)
        self._batch = self._input_type in BATCH_INPUT_TYPES
        self._spec = None if self._batch else messages.INPUTS[self._input_type]
        self._kind = 'quaternion' if self._batch else self._spec.kind
        self._read = None if self._batch else cdr.READERS[self._input_type]
        self._stream = OrientationStream(self._kind)
        self._max_batch_size = self.get_parameter('max_batch_size').value
        self._security = security_mode()
        self._counters = ConversionCounters()
        self._last_reject_log: Dict[str, float] = {}
        self._suppressed: Dict[str, int] = {}
        self._status_name = f'{self.get_fully_qualified_name()}: singularity'
        self._create_topics()
        self._graph = GraphWatch(self, self._subscription, self._outputs)

        self._rate = RateMeter(self.get_clock())
        self._updater = Updater(self, self._settings.diagnostics_period,
                                hardware_id=self._subscription.topic_name)
        self._updater.add(f'{self.get_fully_qualified_name()}: conversion',
                          self.fill_diagnostics)
        self.add_pre_set_parameters_callback(self.before_set_parameters)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        self.get_logger().info(
            f'converting {self._input_type} ({self._subscription.msg_type.__name__}) on '
            f'{self._subscription.topic_name} with {self.get_parameter("input_qos").value} '
            f'QoS; {self._settings.convention()}')
        log = (self.get_logger().warning if self._security.mode == 'permissive'
               and self._security.secure_root is None else self.get_logger().info)
        log(f'DDS security {self._security.describe()}')

    def _declare_parameters(self) -> None:
        """
        Declare every parameter, after checking the values the node was started with.

        An integer given for a floating-point parameter (``-p diagnostics_period:=5``) is
        taken as that number; any other bad value raises ConfigurationError, which ``main``
        turns into one line on stderr and exit status 2.
        """
        overrides = self._parameter_overrides
        given = {name: overrides[name].value for name in PARAMETERS if name in overrides}
        for name, value in check_start_up(given).items():
            if value is not given[name]:
                overrides[name] = Parameter(name, value=value)
        for name, (default, descriptor) in PARAMETERS.items():
            self.declare_parameter(name, default, copy.deepcopy(descriptor))

    def _create_topics(self) -> None:
        """Create the subscription and every output publisher, enabled or not."""
        input_qos = qos_profile(
            self.get_parameter('input_qos').value, self.get_parameter('input_qos_depth').value)
        output_qos = qos_profile(
            self.get_parameter('output_qos').value,
            self.get_parameter('output_qos_depth').value)
        events = PublisherEventCallbacks(incompatible_qos=self.on_output_incompatible_qos)

        self._outputs: List[Any] = []

        def publisher(msg_type: type, topic: str) -> Any:
            created = self.create_publisher(msg_type, topic, output_qos, event_callbacks=events)
            self._outputs.append(created)
            return created

        # Every output of the mode is created up front, so that the topic graph does not
        # change when ``outputs`` changes; the other mode's outputs are never advertised.
        if self._batch:
            self._pub_quaternions = publisher(PoseArray, '~/quaternions')
            self._pub_euler_array = publisher(Float64MultiArray, '~/euler_array')
            self._pub_axis_angle_array = publisher(Float64MultiArray, '~/axis_angle_array')
        else:
            self._pub_quaternion = publisher(QuaternionStamped, '~/quaternion')
            self._pub_euler = publisher(Vector3Stamped, '~/euler')
            self._pub_axis_angle = publisher(Vector3Stamped, '~/axis_angle')
            self._pub_matrix = publisher(Float64MultiArray, '~/matrix')
            self._out = messages.OutputMessages()
        self._pub_singularity = publisher(DiagnosticArray, '~/singularity')
        if self._batch:
            callback = self.on_pose_array
        else:
            callback = self.on_input if self._typed else self.on_raw
        self._subscription = self.create_subscription(
            PoseArray if self._batch else self._spec.msg_type, 'input', callback, input_qos,
            event_callbacks=SubscriptionEventCallbacks(
                incompatible_qos=self.on_input_incompatible_qos,
                message_lost=self.on_input_message_lost),
            raw=self._batch or not self._typed)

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

    def before_set_parameters(self, parameters: List[Parameter]) -> List[Parameter]:
        """Take an integer given for a floating-point parameter as that number."""
        return [Parameter(p.name, value=float(p.value))
                if p.type_ == Parameter.Type.INTEGER and p.name in PARAMETERS
                and PARAMETERS[p.name][1].type == Parameter.Type.DOUBLE.value else p
                for p in parameters]

    def on_parameters_set(self, parameters: List[Parameter]) -> None:
        """Swap in the new settings (the next message is converted with them); log each."""
        before = self._values
        self._values = self._runtime_values()
        self._settings = settings_from_values(self._values)
        self._updater.set_period(self._settings.diagnostics_period)
        for name, value in self._values.items():
            if value != before[name]:
                self.get_logger().info(f'parameter {name} changed from {before[name]!r} to '
                                       f'{value!r}')

    # --- QoS events ---------------------------------------------------------------------

    def on_input_incompatible_qos(self, event: QoSRequestedIncompatibleQoSInfo) -> None:
        """Count and log a publisher on ``input`` whose QoS does not match ours."""
        self._counters.qos_event()
        self.get_logger().warning(
            f'input {self._subscription.topic_name}: a publisher offers incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')

    def on_input_message_lost(self, event: QoSMessageLostInfo) -> None:
        """Count input messages that the middleware reports lost before we took them."""
        self._counters.lost_event(event.total_count_change)

    def on_output_incompatible_qos(self, event: QoSOfferedIncompatibleQoSInfo) -> None:
        """Count and log a subscriber of an output whose QoS does not match ours."""
        self._counters.qos_event()
        self.get_logger().warning(
            'an output subscriber requests incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')

    # --- per message --------------------------------------------------------------------

    def on_raw(self, data: bytes) -> None:
        """
        Convert one serialized input message and publish its outputs.

        The payloads are bytes (or, for ``~/singularity``, a message object), so each goes
        straight to the publisher's handle: ``Publisher.publish`` would only check the type
        again and guard against a concurrent ``destroy``, which cannot happen while the
        node's single executor thread is in this callback. Where that internal cannot be
        relied on (:func:`rot_convert.runtime.check_rclpy`), ``Publisher.publish`` sends
        the same bytes.
        """
        raw_publish = self._raw_publish
        for publisher, payload in self.handle_bytes(data):
            if raw_publish and type(payload) is bytes:
                publisher.handle.publish_raw(payload)
            else:
                publisher.publish(payload)

    def on_input(self, msg: Any) -> None:
        """Convert one input message object (typed path) and publish its outputs."""
        for publisher, payload in self.handle_message(msg):
            publisher.publish(payload)

    def handle_bytes(self, data: bytes) -> Published:
        """
        Convert one serialized input message; return what it publishes, in order.

        Little-endian plain CDR is read and written as bytes (the outputs copy the input's
        header bytes); any other encoding is deserialized by rclpy and goes to
        :meth:`handle_message`. Bytes that are no serialized message of the input type are
        rejected with reason ``malformed``.
        """
        counters = self._counters
        try:
            reading = self._read(data)
        except RotationError as error:      # malformed, or matrix input without 9 values
            counters.received += 1
            self._raw_messages += 1
            return [self._rejection(self._no_header(), error)]
        if reading is None:
            try:
                msg = cdr.deserialize(data, self._spec.msg_type)
            except RotationError as error:
                counters.received += 1
                self._typed_messages += 1
                return [self._rejection(self._no_header(), error)]
            return self.handle_message(msg)
        counters.received += 1
        self._raw_messages += 1
        if reading.covariance0 == -1.0:     # an Imu without orientation (REP 145)
            counters.skipped_no_orientation += 1
            return []
        settings = self._settings
        kind = self._kind
        values = reading.values
        if kind == 'quaternion':
            value = quaternion_from_xyzw(values)
        elif kind == 'matrix':
            value = (values[0:3], values[3:6], values[6:9])
        else:
            value = values
        header = reading.header
        if header is None:                  # matrix input: the node's stamp and frame_id
            sec, nanosec = self.get_clock().now().seconds_nanoseconds()
            header = cdr.header_bytes(sec, nanosec, settings.frame_id)
        try:
            conversion = self._stream.convert(value, settings.stream)
        except RotationError as error:
            if kind == 'quaternion':
                error = in_ros_order(error, value)
            return [self._rejection(_header_msg(header), error)]
        report = conversion.report
        counters.record(report)
        outputs = settings.outputs
        prefix = cdr.stamped_prefix(header)
        published = []
        if 'quaternion' in outputs:
            published.append((self._pub_quaternion, cdr.quaternion_stamped(
                prefix, *xyzw_from_quaternion(conversion.quaternion))))
        if 'euler' in outputs:
            e = euler_in_unit(conversion.euler, settings.stream.angle_unit)
            published.append((self._pub_euler, cdr.vector3_stamped(prefix, e[0], e[1], e[2])))
        if 'axis_angle' in outputs:
            r = conversion.rotation_vector
            published.append((self._pub_axis_angle,
                              cdr.vector3_stamped(prefix, r[0], r[1], r[2])))
        if 'matrix' in outputs:
            published.append((self._pub_matrix, cdr.matrix_3x3(conversion.matrix)))
        if report.level != Level.OK:
            header_msg = _header_msg(header)
            published.append((self._pub_singularity, messages.diagnostic_array(
                header_msg, messages.singularity_status(
                    self._status_name, header_msg.frame_id, report, self._input_type))))
        return published

    def handle_message(self, msg: Any) -> Published:
        """Convert one input message object (the typed path); return what it publishes."""
        settings = self._settings
        counters = self._counters
        counters.received += 1
        self._typed_messages += 1
        spec = self._spec
        if self._input_type == 'imu' and not messages.imu_has_orientation(msg):
            counters.skipped_no_orientation += 1
            return []
        if spec.has_header:
            header = msg.header
        else:
            header = Header(stamp=self.get_clock().now().to_msg(), frame_id=settings.frame_id)
        value = None
        try:
            value = spec.extract(msg)
            conversion = self._stream.convert(value, settings.stream)
        except RotationError as error:
            if spec.kind == 'quaternion':
                error = in_ros_order(error, value)
            return [self._rejection(header, error)]
        report = conversion.report
        counters.record(report)
        outputs = settings.outputs
        out = self._out
        published = []
        if 'quaternion' in outputs:
            published.append((self._pub_quaternion, out.quaternion(header, conversion.quaternion)))
        if 'euler' in outputs:
            published.append((self._pub_euler, out.euler(
                header, euler_in_unit(conversion.euler, settings.stream.angle_unit))))
        if 'axis_angle' in outputs:
            published.append((self._pub_axis_angle,
                              out.axis_angle(header, conversion.rotation_vector)))
        if 'matrix' in outputs:
            published.append((self._pub_matrix, messages.matrix_multiarray(conversion.matrix)))
        if report.level != Level.OK:
            published.append((self._pub_singularity, messages.diagnostic_array(
                header, messages.singularity_status(
                    self._status_name, header.frame_id, report, self._input_type))))
        return published

    def _no_header(self) -> Header:
        """Return the header of an input whose own cannot be read: the node's, for matrix."""
        if self._spec.has_header:
            return Header()
        return Header(stamp=self.get_clock().now().to_msg(), frame_id=self._settings.frame_id)

    def on_pose_array(self, data: bytes) -> None:
        """Convert the N orientations of one serialized PoseArray in one batch call."""
        settings = self._settings
        counters = self._counters
        if data[:2] == cdr.CDR_LE:
            self._raw_messages += 1
        else:
            self._typed_messages += 1
        length = messages.pose_array_length(data)
        if length is not None and length > self._max_batch_size:
            self._reject_too_large(data, length)
            return
        try:
            view = messages.read_pose_array(data)
        except ValueError as error:
            counters.received += 1
            self._reject(Header(), '', RotationError(f'unreadable PoseArray: {error}', 'shape'))
            return
        counters.received += len(view.poses)
        if len(view.poses) > self._max_batch_size:    # another CDR encoding
            counters.received -= len(view.poses)
            self._reject_too_large(data, len(view.poses))
            return
        try:
            conversion = self._stream.convert_array(view.quaternions(), settings.stream)
        except RotationError as error:   # a bad option; rows are masked, never raised
            self._reject(Header(), '', error)
            return
        outputs = settings.outputs
        if 'quaternion' in outputs:
            self._pub_quaternions.publish(
                messages.pose_array_bytes(view, messages.xyzw_rows(conversion)))
        if 'euler' in outputs:
            self._pub_euler_array.publish(
                messages.euler_array(conversion, settings.stream.angle_unit))
        if 'axis_angle' in outputs:
            self._pub_axis_angle_array.publish(messages.axis_angle_array(conversion))
        found = messages.array_statuses(
            self._status_name, view.frame_id, conversion, self._input_type, counters,
            view.quaternions())
        if found:
            self._pub_singularity.publish(DiagnosticArray(header=view.header(), status=found))
            index = messages.first_invalid(conversion)
            if index is not None:
                error = in_ros_order(RotationError(
                    str(conversion.errors[index]), str(conversion.reasons[index])),
                    view.quaternions()[index])
                self._log_reject(RotationError(f'pose {index}: {error}', error.reason))

    def _reject_too_large(self, data: bytes, length: int) -> None:
        """Refuse a PoseArray above ``max_batch_size`` unconverted; count its poses."""
        self._counters.received += length
        self._counters.rejected['too_large'] += length - 1
        try:
            header = messages.read_pose_array(data).header()   # a view: no copy of the poses
        except ValueError:
            header = Header()
        self._reject(header, header.frame_id, RotationError(
            f'PoseArray of {length} poses ({len(data)} bytes) exceeds max_batch_size '
            f'({self._max_batch_size}); not converted', 'too_large'))

    def _reject(self, header: Header, hardware_id: str, error: RotationError) -> None:
        """Count, report on ``~/singularity`` and log an input that cannot be converted."""
        self._counters.reject(error.reason)
        self._pub_singularity.publish(messages.diagnostic_array(header, messages.rejected_status(
            self._status_name, hardware_id, error, self._input_type)))
        self._log_reject(error)

    def _rejection(self, header: Header, error: RotationError) -> Tuple[Any, Any]:
        """Count and log a rejected input; return its ``~/singularity`` publication."""
        self._counters.reject(error.reason)
        self._log_reject(error)
        return (self._pub_singularity, messages.diagnostic_array(
            header, messages.rejected_status(
                self._status_name, header.frame_id, error, self._input_type)))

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
        stream = settings.stream
        self._counters.fill(status, self._rate.sample(self._counters.received))
        status.add('raw CDR messages', self._raw_messages)
        status.add('typed messages', self._typed_messages)
        self._graph.fill(status)
        status.add('input type', self._input_type)
        status.add('input topic', self._subscription.topic_name)
        status.add('input publishers', self._subscription.get_publisher_count())
        status.add('euler sequence', stream.sequence)
        status.add('angle unit', stream.angle_unit)
        status.add('quaternion sign', stream.sign)
        status.add('unwrap euler', stream.unwrap)
        status.add('outputs', ','.join(n for n in OUTPUT_NAMES if n in settings.outputs))
        status.add('convention', settings.convention())
        status.add('security', self._security.describe())

    def destroy_node(self) -> None:
        """Destroy the diagnostics updater and the graph watch, then the node."""
        self._updater.destroy()
        self._graph.destroy()
        super().destroy_node()


def _header_msg(header: bytes) -> Header:
    """Return a serialized Header (as the raw path copies it) as a message."""
    reading = cdr.Reading(header, (), None)
    sec, nanosec = reading.stamp
    return Header(stamp=Time(sec=sec, nanosec=nanosec), frame_id=reading.frame_id)


def usage() -> str:
    """Return the ``converter --help`` text: what it does, topics, parameters, an example."""
    lines = [
        'usage: converter [-h] [--ros-args [-p NAME:=VALUE]... [--params-file FILE]',
        '                 [-r input:=TOPIC] [-r __node:=NAME] [-r __ns:=NAMESPACE]]',
        '',
        'Subscribe to orientations on the topic `input` and republish them as a unit',
        'quaternion, Euler angles and a rotation vector, with diagnostics near singularities.',
        '',
        'topics (with the default node name rot_convert):',
        '  input                   subscribed; its type is chosen by input_type',
        '  ~/quaternion            geometry_msgs/msg/QuaternionStamped',
        '  ~/euler                 geometry_msgs/msg/Vector3Stamped (angles of euler_sequence)',
        '  ~/axis_angle            geometry_msgs/msg/Vector3Stamped (rotation vector, rad)',
        '  ~/matrix                std_msgs/msg/Float64MultiArray (when outputs has matrix)',
        '  ~/quaternions, ~/euler_array, ~/axis_angle_array   for input_type pose_array',
        '  ~/singularity           diagnostic_msgs/msg/DiagnosticArray, inputs not OK',
        '  /diagnostics            the status <node>: conversion with counts',
        '',
        'parameters (default):',
    ]
    for name, (default, descriptor) in PARAMETERS.items():
        shown = '[' + ', '.join(default) + ']' if isinstance(default, list) else str(default)
        flag = ', read-only' if descriptor.read_only else ''
        lines.append(f'  {name} ({shown}{flag})')
        lines.extend(textwrap.wrap(
            f'{descriptor.description}; {expected_value(name)}', 88,
            initial_indent=' ' * 6, subsequent_indent=' ' * 6))
    lines += [
        '',
        'Parameter sources apply in command-line order: the later one wins.',
        '',
        'example:',
        '  converter --ros-args --params-file install/rot_convert/share/rot_convert/config/'
        'params.yaml \\',
        '      -p input_type:=imu -r input:=/imu/data',
    ]
    return '\n'.join(lines)


def main(args: Optional[List[str]] = None) -> None:
    """Run the converter node until SIGINT or SIGTERM; exit with status 0 either way."""
    argv = sys.argv if args is None else args
    if wants_help(argv):
        print_help(usage())
        return
    try:
        warnings = check_command_line(argv)
        spin_node(lambda: ConverterNode(start_up_warnings=warnings), args)
    except ConfigurationError as error:
        print(f'rot_convert converter: invalid parameter {error}', file=sys.stderr)
        sys.exit(2)


if __name__ == '__main__':
    main()
