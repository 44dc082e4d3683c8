"""
The ``converter`` node: republish every orientation as quaternion, Euler and axis-angle.

Subscribes to the relative topic ``input`` (type chosen by the read-only parameter
``input_type``), converts each message and publishes ``~/quaternion``, ``~/euler``,
``~/axis_angle`` and ``~/matrix`` (as selected by ``outputs``) with the input header,
``~/singularity`` for every message whose report is not OK, and ``/diagnostics`` every
``diagnostics_period`` seconds. ``input_type: pose_array`` converts all N orientations of a
message in one batch call and publishes ``~/quaternions``, ``~/euler_array`` and
``~/axis_angle_array``. With ``inputs`` set, each name N is one input of its own
(:mod:`rot_convert.node.channel`): the topic ``N``, the type ``N.input_type``, the outputs
under ``~/N/``, the parameters ``N.<name>`` and the status ``<node>: N conversion``, beside
one node-wide ``<node>: summary``.

Each message goes through :mod:`rot_convert.pipeline`: the subscription is raw, the
pipeline reads the orientation and the header straight out of the serialized bytes,
converts them with the state between messages and returns every output as bytes (the
input's header bytes copied), which go to ``publish_raw``; ``rot-convert bag`` runs the same
pipeline, so a recording converts as the live node does. A payload in another encoding than
little-endian plain CDR is re-encoded by rclpy first; bytes that are no serialized message
of the input type are rejected with reason ``malformed``. :meth:`ConverterNode.handle_bytes`
returns what a message publishes, so tests drive the node without DDS.
Parameters (:mod:`rot_convert.node.params`, checked in :mod:`rot_convert.node.settings`) are
validated in an on-set callback and applied in a post-set callback that swaps each input's
immutable settings object. The topics are created in :mod:`rot_convert.node.topics`, their
QoS events handled in :mod:`rot_convert.node.qos_events`, spinning and QoS profiles are in
:mod:`rot_convert.node.runtime`, ``--help`` in :mod:`rot_convert.node.usage`.

The node is a managed (lifecycle) node. Configure checks every parameter and creates the
inputs (:class:`Channel`: subscriptions, publishers, graph watches), activate lets them
publish, deactivate drops their input (counted as ``inactive``), cleanup destroys them, and
shutdown, from any state, ends the process with status 0; the state gating, the read-only
lock and what a transition may fail with are in :mod:`rot_convert.node.lifecycle`. With
``autostart: false`` the lifecycle services drive it; with ``autostart`` (the default) it
has neither them nor rclpy's state machine, runs the same transitions on itself while it is
made, and again a second after an error. The ``/diagnostics`` updater lives as long as
the node and reports in every state.
"""

import copy
import sys
from typing import Any, Dict, List, Optional, Sequence

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from rot_convert.node.channel import Channel
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.diagnostics import Updater
from rot_convert.node.fastdds import apply_shipped_profile
from rot_convert.node.lifecycle import ACTIVE
from rot_convert.node.lifecycle import ERROR
from rot_convert.node.lifecycle import executor_for
from rot_convert.node.lifecycle import FAILURE
from rot_convert.node.lifecycle import failure_text
from rot_convert.node.lifecycle import FAILURES
from rot_convert.node.lifecycle import FINALIZED
from rot_convert.node.lifecycle import FINALIZED_LINGER
from rot_convert.node.lifecycle import FIXED_FOR_LIFE
from rot_convert.node.lifecycle import guard_change_state
from rot_convert.node.lifecycle import INACTIVE
from rot_convert.node.lifecycle import LifecycleNodeMixin
from rot_convert.node.lifecycle import LifecycleState
from rot_convert.node.lifecycle import ManagedNode
from rot_convert.node.lifecycle import ReadOnlyLock
from rot_convert.node.lifecycle import RESTART_AFTER
from rot_convert.node.lifecycle import SUCCESS
from rot_convert.node.lifecycle import UNCONFIGURED
from rot_convert.node.lifecycle import UNMANAGED
from rot_convert.node.messages import level_name
from rot_convert.node.parameters import coerce_parameter
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.parameters import declare
from rot_convert.node.parameters import give_checked_overrides
from rot_convert.node.parameters import node_overrides
from rot_convert.node.params import base_name
from rot_convert.node.params import check_value
from rot_convert.node.params import PARAMETERS
from rot_convert.node.params import per_input_descriptor
from rot_convert.node.params import PER_INPUT_PARAMETERS
from rot_convert.node.params import row_of
from rot_convert.node.runtime import check_rclpy
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import RCLError
from rot_convert.node.runtime import run
from rot_convert.node.runtime import wants_help
from rot_convert.node.security import security_mode
from rot_convert.node.settings import check_command_line
from rot_convert.node.settings import check_start_up
from rot_convert.node.settings import settings_from_values
from rot_convert.node.usage import usage
from rot_convert.pipeline.names import CONVERSION
from rot_convert.pipeline.names import LIFECYCLE_STATE_KEY
from rot_convert.pipeline.names import NODE_SETTING_KEYS
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.names import SUMMARY
from rot_convert.pipeline.single import Published


class ConverterNode(ManagedNode):
    """Convert every orientation on ``input`` (or on each of ``inputs``), with diagnostics."""

    def __init__(self, node_name: str = 'rot_convert', *,
                 start_up_warnings: Sequence[str] = (), start_up_lines: Sequence[str] = (),
                 **kwargs: Any) -> None:
        Node.__init__(self, node_name, **kwargs)
        self.inputs: List[str] = self._declare_parameters()
        for warning in start_up_warnings:
            self.get_logger().warning(warning)
        for line in start_up_lines:
            self.get_logger().info(line)
        #: Configure and activate itself, or be driven through the lifecycle services.
        self.autostart = self.get_parameter('autostart').value or UNMANAGED is not None
        if not self.autostart:
            # rclpy's state machine, its services and ~/transition_event: only when managed,
            # so that a node with autostart has the graph of a plain node.
            LifecycleNodeMixin.__init__(self)
            guard_change_state(self, self.get_logger().warning)
        elif UNMANAGED is not None and not self.get_parameter('autostart').value:
            self.get_logger().warning(f'{UNMANAGED}: the node is not managed; it configures '
                                      'and activates itself at start-up')
        self.executor_kind, self._raw_publish = check_rclpy(
            self, self.get_parameter('executor').value, raw_publish=True)
        self.executor_kind = executor_for(self, self.executor_kind)
        self._security = security_mode()
        self.lifecycle = LifecycleState()
        self._read_only = ReadOnlyLock(self, self._lockable, self.get_logger().warning)
        #: Why the node is going through error processing (one line), None otherwise.
        self._failure: Optional[str] = None
        self._autostarting = False
        self._entities_before: frozenset = frozenset()
        self._finalize_timer: Any = None
        self._restart_timer: Any = None
        self.channels: List[Channel] = []
        self._by_name: Dict[Optional[str], Channel] = {}
        self._updater = Updater(self, self.get_parameter('diagnostics_period').value)
        fqn = self.get_fully_qualified_name()
        for name in self.inputs or [None]:
            self._updater.add(status_name(fqn, CONVERSION, name), self._filler(name),
                              hardware_id=self.resolve_topic_name(name or 'input'))
        if self.inputs:
            self._updater.add(status_name(fqn, SUMMARY), self.fill_summary, hardware_id=fqn)
        self.add_pre_set_parameters_callback(self.before_set_parameters)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        if self.autostart:
            self._start()
        log = (self.get_logger().warning if self._security.mode == 'permissive'
               and self._security.secure_root is None else self.get_logger().info)
        log(f'DDS security {self._security.describe()}')
        if not self.autostart:
            self._read_only.unlock()
            self.get_logger().info(
                f'lifecycle state unconfigured: configure it through {fqn}/change_state')

    def _declare_parameters(self) -> List[str]:
        """
        Declare every parameter, after checking the values the node was started with.

        An integer given for a floating-point parameter (``-p diagnostics_period:=5``) is
        taken as that number; any other bad value raises ConfigurationError, which ``main``
        turns into one line on stderr and exit status 2. Return the names of ``inputs``;
        each gets its ``N.<name>`` parameters, whose default is the node-wide value.
        """
        overrides = node_overrides(self) or {}
        inputs = list(overrides['inputs'].value or []) if 'inputs' in overrides else []
        give_checked_overrides(self, PARAMETERS, check_start_up,
                               lambda name: row_of(name, inputs))
        # No default for inputs: an empty list has no type for rclpy.
        self.declare_parameter('inputs', Parameter.Type.STRING_ARRAY,
                               copy.deepcopy(PARAMETERS['inputs'].descriptor))
        declare(self, PARAMETERS, skip=('inputs',))
        for input_name in inputs:
            for name in PER_INPUT_PARAMETERS:
                self.declare_parameter(f'{input_name}.{name}', self.get_parameter(name).value,
                                       per_input_descriptor(input_name, name))
        return inputs

    # --- the single input, as before ----------------------------------------------------

    def channel(self, name: Optional[str] = None) -> Channel:
        """Return the input called ``name`` (None: the single ``input`` of a plain node)."""
        return self._by_name[name]

    def handle_bytes(self, data: bytes, input_name: Optional[str] = None) -> Published:
        """Convert one serialized message of an input; return (publisher, bytes) in order."""
        return self._by_name[input_name].handle_bytes(data)

    # --- parameters ---------------------------------------------------------------------

    def on_set_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        """Accept a change only if every input's resulting settings are valid."""
        if self.inputs:
            for parameter in parameters:
                if parameter.name in PER_INPUT_PARAMETERS:
                    return SetParametersResult(successful=False, reason=(
                        f'{parameter.name}: this node has inputs, each with its own; set '
                        f'<input>.{parameter.name} (inputs: {", ".join(self.inputs)})'))
        if not self.lifecycle.configured:
            # Unconfigured: each value alone (read-only ones too); all together at configure.
            for parameter in parameters:
                if base_name(parameter.name) in PARAMETERS:
                    try:
                        check_value(parameter.name, parameter.value)
                    except ConfigurationError as error:
                        return SetParametersResult(successful=False, reason=str(error))
            return SetParametersResult(successful=True)
        for channel in self.channels:
            try:
                settings_from_values(channel.parameter_values(parameters))
            except ConfigurationError as error:
                where = '' if channel.name is None else f'input {channel.name}: '
                return SetParametersResult(successful=False, reason=f'{where}{error}')
        return SetParametersResult(successful=True)

    def before_set_parameters(self, parameters: List[Parameter]) -> List[Parameter]:
        """Take an integer for a floating-point parameter as that number, [] as its type's."""
        return [coerce_parameter(PARAMETERS, p, base_name(p.name)) for p in parameters]

    def on_parameters_set(self, parameters: List[Parameter]) -> None:
        """
        Swap in each input's new settings (its next message is converted with them).

        Each value that changed is logged once, also a node-wide one that every input
        reads.
        """
        changes: Dict[str, Any] = {}
        for channel in self.channels:
            for name, before, after in channel.apply_parameters():
                changes.setdefault(name, (before, after))
        for name, (before, after) in changes.items():
            self.get_logger().info(f'parameter {name} changed from {before!r} to {after!r}')
        self._updater.set_period(self.get_parameter('diagnostics_period').value)

    # --- the lifecycle ------------------------------------------------------------------

    def _lockable(self) -> List[str]:
        """Return the read-only parameters that may change while the node is unconfigured."""
        names = [name for name in PARAMETERS if name not in FIXED_FOR_LIFE]
        names += [f'{i}.{name}' for i in self.inputs for name in PER_INPUT_PARAMETERS]
        return [name for name in names if self.describe_parameter(name).read_only]

    def _values(self) -> Dict[str, Any]:
        """Return the value of every parameter of the node's table, by name."""
        names = [name for name in PARAMETERS if name != 'inputs']
        names += [f'{i}.{name}' for i in self.inputs for name in PER_INPUT_PARAMETERS]
        values = {name: self.get_parameter(name).value for name in names}
        values['inputs'] = list(self.inputs)
        return values

    def _entities(self) -> frozenset:
        return frozenset(id(e) for group in (self.subscriptions, self.publishers, self.timers)
                         for e in group)

    def _trigger(self, transition: str) -> Any:
        """
        Trigger a transition by label; None if the current state has none such (rcl says so).

        A node with ``autostart`` has no rclpy state machine: it runs the callbacks itself,
        as the state machine would (error processing after an ERROR).
        """
        if self.autostart:
            result = getattr(self, f'on_{transition}')(None)
            return self.on_error(None) if result == ERROR else result
        try:
            return getattr(self, f'trigger_{transition}')()
        except RCLError:
            return None

    def _start(self) -> None:
        """Configure and activate the node (``autostart``), without a line for either."""
        if self._restart_timer is not None:
            self.destroy_timer(self._restart_timer)
            self._restart_timer = None
        self._autostarting = True
        try:
            if self._trigger('configure') == SUCCESS:
                self._trigger('activate')
        finally:
            self._autostarting = False

    def on_configure(self, state: Any) -> Any:
        """
        Check every parameter, then create each input's subscription, publishers and watch.

        A value the node cannot run with fails the transition with the one line of a bad
        value at start-up; the node stays unconfigured.
        """
        self._read_only.lock()
        try:
            check_start_up(self._values())
        except ConfigurationError as error:
            self.get_logger().error(f'invalid parameter {error}')
            self._read_only.unlock()
            return FAILURE
        self._entities_before = self._entities()
        try:
            for name in self.inputs or [None]:
                channel = Channel(self, name, self._raw_publish, on_error=self.fail_active)
                self.channels.append(channel)
                self._by_name[name] = channel
            for channel in self.channels:
                self.get_logger().info(channel.start_up_line())
        except FAILURES as error:
            self._failure = f'configure failed ({failure_text(error)})'
            return ERROR
        self._said('configured: lifecycle state inactive')
        self.lifecycle.label = INACTIVE
        return SUCCESS

    def on_activate(self, state: Any) -> Any:
        """Let every input publish its outputs (said first: nothing published is before)."""
        self._said('activated: lifecycle state active')
        for channel in self.channels:
            channel.active = True
        self.lifecycle.label = ACTIVE
        return SUCCESS

    def on_deactivate(self, state: Any) -> Any:
        """Stop publishing: input that arrives is dropped and counted as ``inactive``."""
        for channel in self.channels:
            channel.active = False
        if self._failure is not None:
            return ERROR
        self.lifecycle.label = INACTIVE
        self._said('deactivated: lifecycle state inactive')
        return SUCCESS

    def on_cleanup(self, state: Any) -> Any:
        """Destroy the inputs' entities; the read-only parameters may then change."""
        try:
            self._close_channels()
        except FAILURES as error:
            self._failure = f'cleanup failed ({failure_text(error)})'
            return ERROR
        self._read_only.unlock()
        self.lifecycle.label = UNCONFIGURED
        self._said('cleaned up: lifecycle state unconfigured')
        return SUCCESS

    def on_shutdown(self, state: Any) -> Any:
        """Destroy the inputs' entities, then end the process (status 0) once answered."""
        self._finalize()
        try:
            self._close_channels()
        except FAILURES as error:
            self._failure = f'shutdown failed ({failure_text(error)})'
            return ERROR
        self.lifecycle.label = FINALIZED
        self.get_logger().info('shutting down: lifecycle state finalized')
        return SUCCESS

    def on_error(self, state: Any) -> Any:
        """
        Recover from a failed transition or an error while active: destroy, unconfigure.

        One ERROR line says what failed and that the node is unconfigured.
        """
        what = self._failure or 'a transition failed'
        self._failure = None
        try:
            self._close_channels()
            stray = self._entities() - self._entities_before
            for group, destroy in ((self.subscriptions, self.destroy_subscription),
                                   (self.publishers, self.destroy_publisher),
                                   (self.timers, self.destroy_timer)):
                for entity in [e for e in group if id(e) in stray]:
                    destroy(entity)
        except FAILURES as error:
            self.get_logger().error(f'{what}; error processing failed '
                                    f'({failure_text(error)}): lifecycle state finalized')
            self.lifecycle.label = FINALIZED
            self._finalize()
            return FAILURE
        self.lifecycle.label = UNCONFIGURED
        if self.autostart:
            self.get_logger().error(f'{what}: error processing, lifecycle state unconfigured; '
                                    f'autostart in {RESTART_AFTER:g} s')
            if self._restart_timer is None:
                self._restart_timer = self.create_timer(RESTART_AFTER, self._start)
            return SUCCESS
        self._read_only.unlock()
        self.get_logger().error(f'{what}: error processing, lifecycle state unconfigured')
        return SUCCESS

    def fail_active(self, error: BaseException) -> None:
        """
        Take the node from active through error processing to unconfigured, for ``error``.

        An input calls this when converting or publishing a message raised; nothing is
        published from then on.
        """
        for channel in self.channels:
            channel.active = False
        if self._failure is not None or not self.lifecycle.active:
            return
        self._failure = f'error while active ({failure_text(error)})'
        self._trigger('deactivate')

    def _said(self, line: str) -> None:
        """Log a transition's outcome, unless the node is configuring itself at start-up."""
        if not self._autostarting:
            self.get_logger().info(line)

    def _close_channels(self) -> None:
        channels, self.channels, self._by_name = self.channels, [], {}
        for channel in channels:
            channel.close()

    def _finalize(self) -> None:
        """End the process soon: the context shuts down once the node has answered."""
        if self._finalize_timer is None:
            self._finalize_timer = self.create_timer(FINALIZED_LINGER, self._exit)

    def _exit(self) -> None:
        self.destroy_timer(self._finalize_timer)
        self.context.try_shutdown()

    # --- diagnostics --------------------------------------------------------------------

    def fill_diagnostics(self, status: TaskStatus, input_name: Optional[str] = None) -> None:
        """Fill the ``<node>: [N ]conversion`` status of an input (None: the single one)."""
        channel = self._by_name.get(input_name)
        if channel is not None:
            channel.fill_diagnostics(status, None if self.inputs else self._security.describe())
        else:
            status.summary(0, self.lifecycle.label)
            if not self.inputs:
                status.add(NODE_SETTING_KEYS[0], self._security.describe())
        if not self.inputs and not self.autostart:
            status.add(LIFECYCLE_STATE_KEY, self.lifecycle.label)

    def _filler(self, name: Optional[str]) -> Any:
        return lambda status: self.fill_diagnostics(status, name)

    def fill_summary(self, status: TaskStatus) -> None:
        """
        Fill the ``<node>: summary`` status of a node with inputs: the worst level of them.

        The inputs' own statuses are filled first in the same update, so this one reads
        what they said.
        """
        if not self.lifecycle.configured:
            status.summary(0, f'{len(self.inputs)} inputs, {self.lifecycle.label}')
            status.add('inputs', ','.join(self.inputs))
            status.add(NODE_SETTING_KEYS[0], self._security.describe())
            if not self.autostart:
                status.add(LIFECYCLE_STATE_KEY, self.lifecycle.label)
            return
        level = 0
        totals: Dict[str, int] = {'received': 0, 'converted': 0, 'rejected': 0, 'lost': 0}
        for channel in self.channels:
            counters = channel.counters
            level = max(level, channel.last_level)
            totals['received'] += counters.received
            totals['converted'] += counters.converted
            totals['rejected'] += sum(counters.rejected.values())
            totals['lost'] += counters.lost
        not_ok = [f'{c.name} {level_name(c.last_level)}' for c in self.channels
                  if c.last_level]
        status.summary(level, f'{len(self.channels)} inputs' + (
            ': ' + ', '.join(not_ok) if not_ok else ', all OK') + (
            '' if self.lifecycle.active else f', {self.lifecycle.label}'))
        status.add('inputs', ','.join(self.inputs))
        for channel in self.channels:
            status.add(f'{channel.name}', channel.last_message)
        for key, value in totals.items():
            status.add(key if key != 'lost' else 'input messages lost', value)
        status.add(NODE_SETTING_KEYS[0], self._security.describe())
        if not self.autostart:
            status.add(LIFECYCLE_STATE_KEY, self.lifecycle.label)

    def destroy_node(self) -> None:
        """Destroy the diagnostics updater and the graph watches, then the node."""
        self._updater.destroy()
        for channel in self.channels:
            channel.destroy()
        super().destroy_node()


def main(args: Optional[List[str]] = None) -> None:
    """Run the converter node until SIGINT or SIGTERM; exit with status 0 either way."""
    if wants_help(sys.argv if args is None else args):
        print_help(usage())
        return
    # Before rclpy.init, which creates the participant that reads the profile.
    lines = [line for line in [apply_shipped_profile()] if line]
    run('converter',
        lambda warnings: ConverterNode(start_up_warnings=warnings, start_up_lines=lines),
        check_command_line, args)


if __name__ == '__main__':
    main()
