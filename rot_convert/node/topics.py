"""
The converter's topics: the raw ``input`` subscription and the publishers of its outputs.

The outputs are the rows of :data:`rot_convert.cdr.outputs.OUTPUTS` that the input type
gives and ``outputs`` selects, ``~/singularity`` always: only what is published is
advertised. :meth:`Topics.select` creates and destroys publishers when ``outputs`` changes
at run time (the node's executor gathers its entities again after such a change). The
publishers are keyed by the output's topic, the name the pipeline gives its targets, so the
pipeline publishes to them directly.
"""

from typing import Any, Callable, Dict, Iterable, Optional, Tuple

from rclpy.event_handler import PublisherEventCallbacks
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.outputs import selected
from rot_convert.node.qos_events import QosEvents
from rot_convert.node.runtime import qos_profile


class Topics:
    """The subscription and the publishers (``<prefix><topic>``, by topic) of one input."""

    def __init__(self, node: Node, input_type: str, prefix: str, output_qos: Any,
                 callbacks: PublisherEventCallbacks) -> None:
        self._node = node
        self._input_type = input_type
        self._prefix = prefix
        self._qos = output_qos
        self._callbacks = callbacks
        self.subscription: Any = None
        #: The publishers of the selected outputs, by topic, in publishing order.
        self.publishers: Dict[str, Any] = {}

    def select(self, names: Iterable[str]) -> bool:
        """
        Have a publisher for each output that ``outputs`` ``names`` select, and no other.

        Return True if a publisher was created or destroyed. The order of
        :attr:`publishers` stays the publishing order.
        """
        wanted = selected(self._input_type, names)
        old = self.publishers
        new = {}
        for output in wanted:
            publisher = old.get(output.topic)
            if publisher is None:
                publisher = self._node.create_publisher(
                    output.msg_type, self._prefix + output.topic, self._qos,
                    event_callbacks=self._callbacks)
            new[output.topic] = publisher
        for topic, publisher in old.items():
            if topic not in new:
                self._node.destroy_publisher(publisher)
        self.publishers = new
        return list(new.values()) != list(old.values())

    def destroy(self) -> None:
        """Destroy the subscription and every publisher (the node's cleanup)."""
        if self.subscription is not None:
            self._node.destroy_subscription(self.subscription)
        for publisher in self.publishers.values():
            self._node.destroy_publisher(publisher)
        self.publishers = {}


def create_topics(node: Node, input_type: str, on_raw: Callable[[bytes], None],
                  events: QosEvents, outputs: Iterable[str], topic: str = 'input',
                  prefix: str = '~/', input_qos: Optional[Tuple[str, int]] = None) -> Topics:
    """
    Create the publishers of the selected ``outputs`` and the raw subscription.

    The subscription is on ``topic`` with ``input_qos`` (name, depth; None: the node's
    ``input_qos`` and ``input_qos_depth``), the publishers are ``<prefix><topic>``: one
    input of a node with several is the topic ``N`` and the prefix ``~/N/``.
    """
    qos_name, depth = input_qos or (node.get_parameter('input_qos').value,
                                    node.get_parameter('input_qos_depth').value)
    input_qos_profile = qos_profile(qos_name, depth)
    output_qos = qos_profile(
        node.get_parameter('output_qos').value, node.get_parameter('output_qos_depth').value)
    topics = Topics(node, input_type, prefix, output_qos, PublisherEventCallbacks(
        incompatible_qos=events.on_output_incompatible_qos))
    topics.select(outputs)
    topics.subscription = node.create_subscription(
        INPUTS[input_type].msg_type, topic, on_raw, input_qos_profile,
        event_callbacks=SubscriptionEventCallbacks(
            incompatible_qos=events.on_input_incompatible_qos,
            message_lost=events.on_input_message_lost),
        raw=True)
    events.input_topic = topics.subscription.topic_name
    return topics
