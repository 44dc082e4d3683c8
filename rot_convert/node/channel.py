"""
One input of the ``converter`` node: its topics, settings, pipeline, counts and status.

A converter hosts one :class:`Channel` per input. Without ``inputs`` there is one, the
topic ``input`` with the node-wide parameters and the outputs ``~/quaternion`` and the rest;
with ``inputs``, input N is the topic ``N`` with the parameters ``N.<name>`` (each defaulting
to the node-wide value) and the outputs ``~/N/quaternion`` and the rest. Each channel keeps
its own stream state (``continuous``, ``unwrap``), counts, lost-message count, history
depth, graph watch, ``/diagnostics`` status and start-up line, so the single-input converter
is the one-channel case of the same code. A channel publishes only while ``active`` (the
node's lifecycle state); input that arrives otherwise is dropped and counted as
``inactive``. A channel lives from the node's configure to its cleanup (:meth:`close`).
"""

import time
from typing import Any, Callable, Dict, List, Optional, Tuple

from rclpy.node import Node
from rclpy.parameter import Parameter
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.outputs import OUTPUT_NAMES
from rot_convert.cdr.outputs import unpublished_outputs
from rot_convert.cdr.write import EMPTY_HEADER
from rot_convert.cdr.write import header_bytes
from rot_convert.core.errors import RotationError
from rot_convert.node.diagnostics import ConversionCounters
from rot_convert.node.diagnostics import INACTIVE
from rot_convert.node.diagnostics import RateMeter
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.graph import GraphWatch
from rot_convert.node.lifecycle import FAILURES
from rot_convert.node.params import PER_INPUT_PARAMETERS
from rot_convert.node.params import SETTINGS_PARAMETERS
from rot_convert.node.qos_events import QosEvents
from rot_convert.node.reencode import reencode
from rot_convert.node.settings import Settings
from rot_convert.node.settings import settings_from_values
from rot_convert.node.topics import create_topics
from rot_convert.pipeline import create_pipeline
from rot_convert.pipeline.names import CONVERSION
from rot_convert.pipeline.names import NODE_SETTING_KEYS
from rot_convert.pipeline.names import SETTING_KEYS
from rot_convert.pipeline.names import SINGULARITY
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.single import Published

#: Seconds between two log lines of the same reject reason (per input).
REJECT_LOG_PERIOD = 1.0

#: One parameter that changed: (its name, the value before, the value after).
Change = Tuple[str, Any, Any]


class Channel:
    """
    One input: subscription, publishers, settings, pipeline, counts and diagnostics.

    ``name`` is None for the single input ``input`` of a node without ``inputs``.
    ``on_error`` is called with what converting or publishing a message raised (the node
    goes through error processing); None lets it through.
    """

    def __init__(self, node: Node, name: Optional[str], raw_publish: bool,
                 on_error: Optional[Callable[[BaseException], None]] = None) -> None:
        self.node = node
        #: Whether the input's outputs are published: the node's lifecycle state is active.
        self.active = False
        self._on_error = on_error
        self.name = name
        self._raw_publish = raw_publish
        self.parameter_prefix = '' if name is None else name + '.'
        fqn = node.get_fully_qualified_name()
        self.status_name = status_name(fqn, CONVERSION, name)
        self.values = self.parameter_values()
        self.settings = settings_from_values(self.values)
        self.input_type = self.values['input_type']
        self._spec = INPUTS[self.input_type]
        self.counters = ConversionCounters()
        self._last_reject_log: Dict[str, float] = {}
        self._suppressed: Dict[str, int] = {}
        self._log = node.get_logger() if name is None else node.get_logger().get_child(name)
        self.input_qos = self._parameter('input_qos').value
        self.topics = create_topics(
            node, self.input_type, self.on_raw, QosEvents(self.counters, self._log),
            self.settings.outputs, topic='input' if name is None else name,
            prefix='~/' if name is None else f'~/{name}/',
            input_qos=(self.input_qos, self._parameter('input_qos_depth').value))
        self.subscription = self.topics.subscription
        self._sends = self._senders()
        self.pipeline = self._create_pipeline(status_name(fqn, SINGULARITY, name))
        unpublished = unpublished_outputs(self.input_type, self.settings.outputs)
        if unpublished:
            self._log.warning(
                f'input_type {self.input_type} carries no orientation: outputs '
                f'{", ".join(o for o in OUTPUT_NAMES if o in unpublished)} are not published '
                f'for it; its output is {self.input_type}')
        self.graph = GraphWatch(node, self.subscription, list(self.topics.publishers.values()))
        self._rate = RateMeter(node.get_clock())
        #: The level and message of this input's last status (the node's summary reads them).
        self.last_level = 0
        self.last_message = 'waiting for input'

    def start_up_line(self) -> str:
        """Return the ``converting ...`` line the node logs for this input at start-up."""
        return (f'converting {self.input_type} ({self.subscription.msg_type.__name__}) on '
                f'{self.subscription.topic_name} with {self.input_qos} QoS; '
                f'{self.settings.convention()}; frames: {self.settings.frames()}')

    def _parameter(self, base: str) -> Parameter:
        return self.node.get_parameter(self.parameter_name(base))

    def parameter_name(self, base: str) -> str:
        """Return the name of the parameter that sets ``base`` for this input."""
        return self.parameter_prefix + base if base in PER_INPUT_PARAMETERS else base

    def _create_pipeline(self, status_name: str) -> Any:
        """Return the pipeline of the input type, publishing to this input's publishers."""
        msg_type = self._spec.msg_type
        return create_pipeline(
            self.input_type, self.topics.publishers, status_name,
            lambda data: reencode(data, msg_type),
            max_batch_size=self._parameter('max_batch_size').value, on_note=self._log_note,
            counts=self.counters, on_reject=self._log_reject,
            output_frame_id=self.settings.output_frame_id,
            output_world_frame_id=self.settings.output_world_frame_id)

    def _log_note(self, text: str) -> None:
        """Log, once, why some outputs of a message were left out (the pipeline says when)."""
        self._log.warning(text)

    # --- parameters ---------------------------------------------------------------------

    def parameter_values(self, changes: Optional[List[Parameter]] = None) -> Dict[str, Any]:
        """Return this input's settings values by base name, with ``changes`` applied."""
        names = {self.parameter_name(base): base for base in SETTINGS_PARAMETERS}
        values = {base: self.node.get_parameter(name).value for name, base in names.items()}
        for parameter in changes or ():
            if parameter.name in names:
                values[names[parameter.name]] = parameter.value
        return values

    def apply_parameters(self) -> List[Change]:
        """
        Swap in the settings of the current parameters; return each value that changed.

        The node logs the changes, once each: a node-wide parameter is a change of every
        input's. When ``outputs`` changed, the publishers of the outputs no longer selected
        are destroyed and those of the new ones created before the next message.
        """
        before = self.values
        self.values = self.parameter_values()
        if self.values == before:
            return []   # a change of another input's
        settings = settings_from_values(self.values)
        if settings.outputs != self.settings.outputs and self.topics.select(settings.outputs):
            self._sends = self._senders()
            self.pipeline.retarget(self.topics.publishers)
            self.graph.watch_outputs(list(self.topics.publishers.values()))
        self.settings = settings
        return [(self.parameter_name(base), before[base], value)
                for base, value in self.values.items() if value != before[base]]

    # --- per message --------------------------------------------------------------------

    def on_raw(self, data: bytes) -> None:
        """
        Convert one serialized input message and publish its outputs.

        The payloads are bytes, so each goes straight to the publisher's handle:
        ``Publisher.publish`` would only check the type again and guard against a
        concurrent ``destroy``, which cannot happen while the node's single executor thread
        is in this callback (a change of ``outputs`` destroys publishers in that thread,
        between two messages, and swaps the senders before the next). Where that internal
        cannot be relied on (:func:`rot_convert.node.runtime.check_rclpy`),
        ``Publisher.publish`` sends the same bytes.
        """
        if not self.active:
            self.counters.drop(INACTIVE)
            return
        sends = self._sends
        try:
            for publisher, payload in self.pipeline.process(data, self.settings,
                                                            self._no_header):
                send = sends[publisher]     # the publisher's publish_raw, bound once
                send(payload)
        except FAILURES as error:
            if self._on_error is None:
                raise
            self._on_error(error)

    def _senders(self) -> Dict[Any, Any]:
        """Return what sends a payload, by publisher: its handle's ``publish_raw``, or it."""
        return {publisher: publisher.handle.publish_raw if self._raw_publish
                else publisher.publish for publisher in self.topics.publishers.values()}

    def handle_bytes(self, data: bytes) -> Published:
        """Convert one serialized input message; return (publisher, bytes) in order."""
        return self.pipeline.process(data, self.settings, self._no_header)

    def _no_header(self) -> bytes:
        """
        Return the header of input that has none, or whose own cannot be read.

        Matrix input has no header: its outputs get the node's clock and ``frame_id``; the
        rejection of unreadable bytes of a type with a header gets an empty header.
        """
        if self._spec.has_header:
            return EMPTY_HEADER
        sec, nanosec = self.node.get_clock().now().seconds_nanoseconds()
        return header_bytes(sec, nanosec, self.settings.frame_id)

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
        self._log.error(f'input rejected ({reason}): {error}{suffix}')

    # --- diagnostics --------------------------------------------------------------------

    def fill_diagnostics(self, status: TaskStatus, security: Optional[str]) -> None:
        """
        Fill this input's ``<node>: [N ]conversion`` status of ``/diagnostics``.

        Its settings are the keys :data:`SETTING_KEYS`, in order, then ``security``
        (:data:`NODE_SETTING_KEYS`) unless it is None: a node with several inputs says it
        once, in its summary.
        """
        settings: Settings = self.settings
        stream = settings.stream
        self.counters.fill(status, self._rate.sample(self.counters.received))
        if not self.active:
            status.summary(status.level, INACTIVE if status.message in (
                'converting', 'waiting for input', 'no input in the last periods')
                else f'{INACTIVE}, {status.message}')
        self.graph.fill(status)
        values = (self.input_type, self.subscription.topic_name,
                  self.subscription.get_publisher_count(), stream.sequence,
                  stream.angle_unit, stream.sign, stream.unwrap,
                  ','.join(n for n in OUTPUT_NAMES if n in settings.outputs),
                  settings.convention(), settings.frames())
        for key, value in zip(SETTING_KEYS, values, strict=True):
            status.add(key, value)
        if security is not None:
            status.add(NODE_SETTING_KEYS[0], security)
        self.last_level, self.last_message = status.level, status.message

    def destroy(self) -> None:
        """Destroy the graph watch's timer (the node destroys the topics)."""
        self.graph.destroy()

    def close(self) -> None:
        """Destroy the graph watch's timer, the subscription and the publishers."""
        self.active = False
        self.graph.destroy()
        self.topics.destroy()
