"""
The input types: one row each, read by the node's parameters, the node, the bag and the demo.

Each ``input_type`` names the ROS message type it is, the core kind its values are
(a key of :data:`rot_convert.core.convert.CONVERTERS`), the reader that takes them out of the
serialized bytes (:mod:`rot_convert.cdr.read`), whether the message has a Header of its own,
how many orientations a message carries (``single``: one; ``array``: N, converted in one
batch call; ``frames``: one per child frame, each its own stream, bag only) and whether a bag
topic of that type is converted without being named (the type says what it carries).

Adding an input type is one row here and a reader in :mod:`rot_convert.cdr.read`.
"""

import importlib
from typing import Any, Callable, Dict, List, NamedTuple

from rot_convert.cdr import read


class InputType(NamedTuple):
    """How one ``input_type`` is read."""

    type_name: str          # the ROS type, e.g. sensor_msgs/msg/Imu
    kind: str               # a key of rot_convert.core.convert.CONVERTERS
    reader: Callable[[bytes], Any]
    has_header: bool
    carries: str = 'single'     # 'single', 'array' or 'frames'
    implied: bool = True        # a bag topic of this type is converted unnamed

    @property
    def msg_type(self) -> type:
        """Return the message class (imported on first use, so ROS only when asked)."""
        return message_class(self.type_name)


def message_class(type_name: str) -> type:
    """Return the message class of a ROS type name such as ``sensor_msgs/msg/Imu``."""
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(package + '.msg'), name)


INPUTS: Dict[str, InputType] = {
    'quaternion': InputType(
        'geometry_msgs/msg/QuaternionStamped', 'quaternion', read.read_quaternion_stamped,
        True),
    'imu': InputType('sensor_msgs/msg/Imu', 'quaternion', read.read_imu, True),
    'pose': InputType('geometry_msgs/msg/PoseStamped', 'quaternion', read.read_pose_stamped,
                      True),
    'pose_with_covariance': InputType(
        'geometry_msgs/msg/PoseWithCovarianceStamped', 'quaternion',
        read.read_pose_with_covariance_stamped, True),
    'odometry': InputType('nav_msgs/msg/Odometry', 'quaternion', read.read_odometry, True),
    'transform': InputType(
        'geometry_msgs/msg/TransformStamped', 'quaternion', read.read_transform_stamped, True),
    'euler': InputType('geometry_msgs/msg/Vector3Stamped', 'euler', read.read_vector3_stamped,
                       True, implied=False),
    'axis_angle': InputType(
        'geometry_msgs/msg/Vector3Stamped', 'axis_angle', read.read_vector3_stamped, True,
        implied=False),
    'matrix': InputType('std_msgs/msg/Float64MultiArray', 'matrix',
                        read.read_float64_multiarray, False, implied=False),
    'pose_array': InputType('geometry_msgs/msg/PoseArray', 'quaternion', read.read_pose_array,
                            True, 'array'),
    'tf': InputType('tf2_msgs/msg/TFMessage', 'quaternion', read.read_tf_message, True,
                    'frames'),
}


def input_types(*carries: str) -> tuple:
    """Return the input types whose messages carry orientations as one of ``carries``."""
    return tuple(name for name, row in INPUTS.items() if row.carries in carries)


#: The input types converted one orientation per message.
SINGLE_INPUT_TYPES = input_types('single')

#: The input types converted in one batch call per message.
BATCH_INPUT_TYPES = input_types('array')

#: The ``input_type`` values of the converter node.
NODE_INPUT_TYPES = SINGLE_INPUT_TYPES + BATCH_INPUT_TYPES

#: The reader of each single-message ``input_type``.
READERS = {name: INPUTS[name].reader for name in SINGLE_INPUT_TYPES}

#: The ROS type of each ``input_type`` (every row).
MESSAGE_TYPES = {name: row.type_name for name, row in INPUTS.items()}

#: Message types a bag converts without being named, and the ``input_type`` each is read as.
BY_TYPE = {row.type_name: name for name, row in INPUTS.items() if row.implied}


def input_types_for(type_name: str) -> List[str]:
    """Return the node's ``input_type`` values that are messages of ROS type ``type_name``."""
    return [name for name in NODE_INPUT_TYPES if INPUTS[name].type_name == type_name]
