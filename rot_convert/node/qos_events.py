"""
The converter's QoS events: incompatible QoS on its input and outputs, input messages lost.

Each event is counted for ``/diagnostics``; an incompatible QoS is also logged, once per
event, with the policy that does not match, since nothing flows on that link until it does.
"""

from typing import Any

from rclpy.event_handler import QoSMessageLostInfo
from rclpy.event_handler import QoSOfferedIncompatibleQoSInfo
from rclpy.event_handler import QoSRequestedIncompatibleQoSInfo
from rclpy.qos import qos_policy_name_from_kind
from rot_convert.node.diagnostics import ConversionCounters


class QosEvents:
    """The event callbacks of the converter's subscription and publishers."""

    def __init__(self, counters: ConversionCounters, logger: Any) -> None:
        self._counters = counters
        self._logger = logger
        #: The resolved name of the input topic, once the subscription exists.
        self.input_topic = 'input'

    def on_input_incompatible_qos(self, event: QoSRequestedIncompatibleQoSInfo) -> None:
        """Count and log a publisher on ``input`` whose QoS does not match ours."""
        self._counters.qos_event()
        self._logger.warning(
            f'input {self.input_topic}: a publisher offers incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')

    def on_input_message_lost(self, event: QoSMessageLostInfo) -> None:
        """Count input messages that the middleware reports lost before we took them."""
        self._counters.lost_event(event.total_count_change)

    def on_output_incompatible_qos(self, event: QoSOfferedIncompatibleQoSInfo) -> None:
        """Count and log a subscriber of an output whose QoS does not match ours."""
        self._counters.qos_event()
        self._logger.warning(
            'an output subscriber requests incompatible QoS '
            f'({qos_policy_name_from_kind(event.last_policy_kind)}); '
            f'{event.total_count} so far')
