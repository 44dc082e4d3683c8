"""
Watch the topic graph for endpoints of another message type on the node's topics.

DDS never connects a publisher and a subscription of different types, so a converter
started with the wrong ``input_type`` (or an output subscriber expecting another type)
would otherwise just stay silent. :class:`GraphWatch` looks at the graph once a second on
the steady clock (so it runs under a paused ``use_sim_time`` clock too), logs one WARN per
endpoint type it finds on the input topic or an output topic, and adds what it found to
the node's ``/diagnostics`` status, with the ``input_type`` that would fit.
"""

from typing import Any, Dict, Sequence, Tuple

from rclpy.clock import Clock
from rclpy.clock import ClockType
from rclpy.node import Node
from rot_convert.cdr.inputs import input_types_for
from rot_convert.node.diagnostics import TaskStatus
from rot_convert.node.messages import ros_type_name

#: Seconds between two looks at the graph.
PERIOD = 1.0


class GraphWatch:
    """Find publishers of the input topic and subscribers of the outputs of another type."""

    def __init__(self, node: Node, subscription: Any, publishers: Sequence[Any]) -> None:
        self._node = node
        self._input_topic = subscription.topic_name
        self._input_type = ros_type_name(subscription.msg_type)
        self.watch_outputs(publishers)
        self.mismatches: Dict[Tuple[str, str], str] = {}   # (topic, found type): key text
        self._timer = node.create_timer(
            PERIOD, self.check, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def watch_outputs(self, publishers: Sequence[Any]) -> None:
        """Watch the topics of ``publishers`` (the node's outputs, as they are now)."""
        self._outputs = {p.topic_name: ros_type_name(p.msg_type) for p in publishers}

    def check(self) -> None:
        """Look at the graph once; log and keep every endpoint of another type."""
        node = self._node
        found: Dict[Tuple[str, str], str] = {}
        for info in node.get_publishers_info_by_topic(self._input_topic):
            if info.topic_type != self._input_type:
                found[(self._input_topic, info.topic_type)] = self._input_warning(
                    info.topic_type)
        for topic, expected in self._outputs.items():
            for info in node.get_subscriptions_info_by_topic(topic):
                if info.topic_type != expected:
                    found[(topic, info.topic_type)] = (
                        f'a subscriber of {topic} expects {info.topic_type}, but this node '
                        f'publishes {expected} there; they never connect')
        for key, text in found.items():
            if key not in self.mismatches:
                node.get_logger().warning(text)
        self.mismatches = found

    def _input_warning(self, found_type: str) -> str:
        fitting = input_types_for(found_type)
        hint = (f'; input_type {" or ".join(fitting)} would fit' if fitting
                else '; no input_type of this node takes that type')
        return (f'a publisher on {self._input_topic} sends {found_type}, but input_type '
                f'expects {self._input_type}; nothing is received from it{hint}')

    def fill(self, status: TaskStatus) -> None:
        """Add the endpoints of another type to ``status`` and make it at least WARN."""
        if not self.mismatches:
            return
        status.summary(max(status.level, 1), '; '.join(self.mismatches.values()))
        for (topic, found_type) in self.mismatches:
            if topic == self._input_topic:
                status.add('input publisher type', found_type)
                status.add('input expected type', self._input_type)
                status.add('input_type that fits', ' or '.join(input_types_for(found_type))
                           or 'none')
            else:
                status.add(f'subscriber type on {topic}', found_type)
                status.add(f'published type on {topic}', self._outputs[topic])

    def destroy(self) -> None:
        """Destroy the timer."""
        self._node.destroy_timer(self._timer)
