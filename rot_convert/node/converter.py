"""
The ``converter`` node: republish every orientation as quaternion, Euler and axis-angle.

Subscribes to the relative topic ``input`` (type chosen by the read-only parameter
``input_type``), converts each message and publishes ``~/quaternion``, ``~/euler``,
``~/axis_angle`` and ``~/matrix`` (as selected by ``outputs``) with the input header,
``~/singularity`` for every message whose report is not OK, and ``/diagnostics`` every
``diagnostics_period`` seconds. ``input_type: pose_array`` converts all N orientations of a
message in one batch call and publishes ``~/quaternions``, ``~/euler_array`` and
``~/axis_angle_array``.

Each message goes through :mod:`rot_convert.pipeline`: the subscription is raw, the
pipeline reads the orientation and the header straight out of the serialized bytes,
converts them with the state between messages and returns every output as bytes (the
input's header bytes copied), which go to ``publish_raw``; ``rot-convert bag`` runs the same
pipeline, so a recording converts as the live node does. A payload in another encoding than
little-endian plain CDR is re-encoded by rclpy first; bytes that are no serialized message
of the input type are rejected with reason ``malformed``. :meth:`ConverterNode.handle_bytes`
returns what a message publishes, so tests drive the node without DDS.
Parameters (:mod:`rot_convert.node.params`) are validated in an on-set callback and applied in
a post-set callback that swaps one immutable settings object. The topics are created in
:mod:`rot_convert.node.topics`, their QoS events handled in :mod:`rot_convert.node.qos_events`,
spinning and QoS profiles are in :mod:`rot_convert.node.runtime`, ``--help`` in
:mod:`rot_convert.node.usage`.
"""

import copy
import sys
import time
from typing import Any, Dict, List, Optional, Sequence

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rot_convert.cdr.inputs import BATCH_INPUT_TYPES
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.reencode import reencode
from rot_convert.cdr.write import EMPTY_HEADER
from rot_convert.cdr.write import header_bytes
from rot_convert.core.errors import RotationError
from rot_convert.node.diagnostics import ConversionCounters
from rot_convert.node.diagnostics import RateMeter
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.diagnostics import Updater
from rot_convert.node.graph import GraphWatch
from rot_convert.node.params import check_command_line
from rot_convert.node.params import check_start_up
from rot_convert.node.params import ConfigurationError
from rot_convert.node.params import OUTPUT_NAMES
from rot_convert.node.params import PARAMETERS
from rot_convert.node.params import settings_from_values
from rot_convert.node.params import SETTINGS_PARAMETERS
from rot_convert.node.qos_events import QosEvents
from rot_convert.node.runtime import check_rclpy
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import security_mode
from rot_convert.node.runtime import spin_node
from rot_convert.node.runtime import wants_help
from rot_convert.node.topics import create_topics
from rot_convert.node.usage import usage
from rot_convert.pipeline.pose_array import ArrayPipeline
from rot_convert.pipeline.single import Published
from rot_convert.pipeline.single import SinglePipeline

#: Seconds between two log lines of the same reject reason.
REJECT_LOG_PERIOD = 1.0


class ConverterNode(Node):
    """Convert every orientation on ``input`` into the typed outputs, with diagnostics."""

    def __init__(self, node_name: str = 'rot_convert', *,
                 start_up_warnings: Sequence[str] = (), **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self._declare_parameters()
        for warning in start_up_warnings:
            self.get_logger().warning(warning)
        self._input_type = self.get_parameter('input_type').value
        self.executor_kind, self._raw_publish = check_rclpy(
            self, self.get_parameter('executor').value, raw_publish=True)
        self._values = self._runtime_values()
        self._settings = settings_from_values(self._values)
        self._batch = self._input_type in BATCH_INPUT_TYPES
        self._spec = INPUTS[self._input_type]
        self._max_batch_size = self.get_parameter('max_batch_size').value
        self._security = security_mode()
        self._counters = ConversionCounters()
        self._last_reject_log: Dict[str, float] = {}
        self._suppressed: Dict[str, int] = {}
        self._topics = create_topics(self, self._input_type, self.on_raw,
                                     QosEvents(self._counters, self.get_logger()))
        self._subscription = self._topics.subscription
        self._pipeline = self._create_pipeline()
        self._graph = GraphWatch(self, self._subscription, list(self._topics.publishers.values()))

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
            f'QoS; {self._settings.convention()}; frames: {self._settings.frames()}')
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

    def _create_pipeline(self) -> Any:
        """Return the pipeline of the input type, publishing to this node's publishers."""
        msg_type = self._spec.msg_type
        common = {'status_name': f'{self.get_fully_qualified_name()}: singularity',
                  'reencode': lambda data: reencode(data, msg_type),
                  'counts': self._counters, 'on_reject': self._log_reject,
                  'output_frame_id': self._settings.output_frame_id}
        if self._batch:
            return ArrayPipeline(self._topics.publishers,
                                 max_batch_size=self._max_batch_size, **common)
        return SinglePipeline(self._input_type, self._topics.publishers, **common)

    # --- parameters ---------------------------------------------------------------------

    def _runtime_values(self, changes: Optional[List[Parameter]] = None) -> Dict[str, Any]:
        values = {name: self.get_parameter(name).value for name in SETTINGS_PARAMETERS}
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

    # --- per message --------------------------------------------------------------------

    def on_raw(self, data: bytes) -> None:
        """
        Convert one serialized input message and publish its outputs.

        The payloads are bytes, so each goes straight to the publisher's handle:
        ``Publisher.publish`` would only check the type again and guard against a
        concurrent ``destroy``, which cannot happen while the node's single executor thread
        is in this callback. Where that internal cannot be relied on
        (:func:`rot_convert.node.runtime.check_rclpy`), ``Publisher.publish`` sends the same bytes.
        """
        published = self._pipeline.process(data, self._settings, self._no_header)
        if self._raw_publish:
            for publisher, payload in published:
                publisher.handle.publish_raw(payload)
        else:
            for publisher, payload in published:
                publisher.publish(payload)

    def handle_bytes(self, data: bytes) -> Published:
        """Convert one serialized input message; return (publisher, bytes) in order."""
        return self._pipeline.process(data, self._settings, self._no_header)

    def _no_header(self) -> bytes:
        """
        Return the header of input that has none, or whose own cannot be read.

        Matrix input has no header: its outputs get the node's clock and ``frame_id``; the
        rejection of unreadable bytes of a type with a header gets an empty header.
        """
        if self._spec.has_header:
            return EMPTY_HEADER
        sec, nanosec = self.get_clock().now().seconds_nanoseconds()
        return header_bytes(sec, nanosec, self._settings.frame_id)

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
        status.add('frames', settings.frames())
        status.add('security', self._security.describe())

    def destroy_node(self) -> None:
        """Destroy the diagnostics updater and the graph watch, then the node."""
        self._updater.destroy()
        self._graph.destroy()
        super().destroy_node()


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
