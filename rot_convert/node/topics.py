"""
The converter's topics: the raw ``input`` subscription and the output publishers of its mode.

Every output of the mode is created up front, so that the topic graph does not change when
``outputs`` changes; the other mode's outputs are never advertised. The publishers are keyed
by the names the pipeline gives its targets, so the pipeline publishes to them directly.
"""

from typing import Any, Callable, Dict, NamedTuple, Optional, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3Stamped
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rot_convert.cdr.inputs import BATCH_INPUT_TYPES
from rot_convert.cdr.inputs import INPUTS
from rot_convert.node.qos_events import QosEvents
from rot_convert.node.runtime import qos_profile
from std_msgs.msg import Float64MultiArray

#: The outputs of single-orientation input, in creation order: (name, message type).
SINGLE_OUTPUTS: Tuple[Tuple[str, type], ...] = (
    ('quaternion', QuaternionStamped), ('euler', Vector3Stamped),
    ('axis_angle', Vector3Stamped), ('matrix', Float64MultiArray),
    ('singularity', DiagnosticArray))

#: The outputs of PoseArray input, in creation order.
ARRAY_OUTPUTS: Tuple[Tuple[str, type], ...] = (
    ('quaternions', PoseArray), ('euler_array', Float64MultiArray),
    ('axis_angle_array', Float64MultiArray), ('singularity', DiagnosticArray))


class Topics(NamedTuple):
    """The subscription and the publishers (``~/<name>``, by name) of one converter."""

    subscription: Any
    publishers: Dict[str, Any]


def create_topics(node: Node, input_type: str, on_raw: Callable[[bytes], None],
                  events: QosEvents, topic: str = 'input', prefix: str = '~/',
                  input_qos: Optional[Tuple[str, int]] = None) -> Topics:
    """
    Create the publishers of the input type's mode and its raw subscription.

    The subscription is on ``topic`` with ``input_qos`` (name, depth; None: the node's
    ``input_qos`` and ``input_qos_depth``), the publishers are ``<prefix><name>``: one
    input of a node with several is the topic ``N`` and the prefix ``~/N/``.
    """
    qos_name, depth = input_qos or (node.get_parameter('input_qos').value,
                                    node.get_parameter('input_qos_depth').value)
    input_qos_profile = qos_profile(qos_name, depth)
    output_qos = qos_profile(
        node.get_parameter('output_qos').value, node.get_parameter('output_qos_depth').value)
    callbacks = PublisherEventCallbacks(incompatible_qos=events.on_output_incompatible_qos)
    outputs = ARRAY_OUTPUTS if input_type in BATCH_INPUT_TYPES else SINGLE_OUTPUTS
    if input_type == 'imu':
        # ``~/imu``, the whole Imu in ENU and the output body frame, before ``~/singularity``.
        from sensor_msgs.msg import Imu
        outputs = outputs[:-1] + (('imu', Imu),) + outputs[-1:]
    publishers = {
        name: node.create_publisher(output_type, f'{prefix}{name}', output_qos,
                                    event_callbacks=callbacks)
        for name, output_type in outputs}
    subscription = node.create_subscription(
        INPUTS[input_type].msg_type, topic, on_raw, input_qos_profile,
        event_callbacks=SubscriptionEventCallbacks(
            incompatible_qos=events.on_input_incompatible_qos,
            message_lost=events.on_input_message_lost),
        raw=True)
    events.input_topic = subscription.topic_name
    return Topics(subscription, publishers)
