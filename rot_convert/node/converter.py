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
from rot_convert.node.messages import level_name
from rot_convert.node.parameters import coerce_parameter
from rot_convert.node.parameters import ConfigurationError
from rot_convert.node.parameters import declare
from rot_convert.node.parameters import give_checked_overrides
from rot_convert.node.parameters import node_overrides
from rot_convert.node.params import base_name
from rot_convert.node.params import PARAMETERS
from rot_convert.node.params import per_input_descriptor
from rot_convert.node.params import PER_INPUT_PARAMETERS
from rot_convert.node.params import row_of
from rot_convert.node.runtime import check_rclpy
from rot_convert.node.runtime import print_help
from rot_convert.node.runtime import run
from rot_convert.node.runtime import wants_help
from rot_convert.node.security import security_mode
from rot_convert.node.settings import check_command_line
from rot_convert.node.settings import check_start_up
from rot_convert.node.settings import settings_from_values
from rot_convert.node.usage import usage
from rot_convert.pipeline.names import NODE_SETTING_KEYS
from rot_convert.pipeline.names import status_name
from rot_convert.pipeline.names import SUMMARY
from rot_convert.pipeline.single import Published


class ConverterNode(Node):
    """Convert every orientation on ``input`` (or on each of ``inputs``), with diagnostics."""

    def __init__(self, node_name: str = 'rot_convert', *,
                 start_up_warnings: Sequence[str] = (), start_up_lines: Sequence[str] = (),
                 **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        self.inputs: List[str] = self._declare_parameters()
        for warning in start_up_warnings:
            self.get_logger().warning(warning)
        for line in start_up_lines:
            self.get_logger().info(line)
        self.executor_kind, self._raw_publish = check_rclpy(
            self, self.get_parameter('executor').value, raw_publish=True)
        self._security = security_mode()
        self.channels = [Channel(self, name, self._raw_publish)
                         for name in self.inputs or [None]]
        self._by_name = {channel.name: channel for channel in self.channels}
        self._updater = Updater(self, self.get_parameter('diagnostics_period').value)
        for channel in self.channels:
            self._updater.add(channel.status_name, self._filler(channel),
                              hardware_id=channel.subscription.topic_name)
        if self.inputs:
            self._updater.add(status_name(self.get_fully_qualified_name(), SUMMARY),
                              self.fill_summary,
                              hardware_id=self.get_fully_qualified_name())
        self.add_pre_set_parameters_callback(self.before_set_parameters)
        self.add_on_set_parameters_callback(self.on_set_parameters)
        self.add_post_set_parameters_callback(self.on_parameters_set)
        for channel in self.channels:
            self.get_logger().info(channel.start_up_line())
        log = (self.get_logger().warning if self._security.mode == 'permissive'
               and self._security.secure_root is None else self.get_logger().info)
        log(f'DDS security {self._security.describe()}')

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

    # --- diagnostics --------------------------------------------------------------------

    def fill_diagnostics(self, status: TaskStatus, input_name: Optional[str] = None) -> None:
        """Fill the ``<node>: [N ]conversion`` status of an input (None: the single one)."""
        self._by_name[input_name].fill_diagnostics(
            status, None if self.inputs else self._security.describe())

    def _filler(self, channel: Channel) -> Any:
        return lambda status: self.fill_diagnostics(status, channel.name)

    def fill_summary(self, status: TaskStatus) -> None:
        """
        Fill the ``<node>: summary`` status of a node with inputs: the worst level of them.

        The inputs' own statuses are filled first in the same update, so this one reads
        what they said.
        """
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
            ': ' + ', '.join(not_ok) if not_ok else ', all OK'))
        status.add('inputs', ','.join(self.inputs))
        for channel in self.channels:
            status.add(f'{channel.name}', channel.last_message)
        for key, value in totals.items():
            status.add(key if key != 'lost' else 'input messages lost', value)
        status.add(NODE_SETTING_KEYS[0], self._security.describe())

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
