"""
The input types: one row each, read by the node's parameters, the node, the bag and the demo.

Each ``input_type`` names the ROS message type it is, the core kind its values are
(a key of :data:`rot_convert.core.convert.CONVERTERS`), the reader that takes them out of the
serialized bytes (:mod:`rot_convert.cdr.read`), whether the message has a Header of its own,
how many orientations a message carries (``single``: one; ``array``: N, converted in one
batch call; ``frames``: one per child frame, each its own stream, bag only; ``vector``: none,
a vector measured in the body, the magnetic field), whether a bag topic of that type is
converted without being named (the type says what it carries) and which frame its header's
``frame_id`` names (REP 105):

* ``world``: the frame the orientation is relative to, the frame of its positions. The
  stamped orientations (QuaternionStamped, a Vector3Stamped of Euler angles or a rotation
  vector), PoseStamped, PoseWithCovarianceStamped, Odometry, TransformStamped, PoseArray
  and TFMessage; those with a ``child_frame_id`` (Odometry, TransformStamped) name the body
  there;
* ``body``: the sensor's own frame, in which it measures: Imu and MagneticField.

``output_world_frame_id`` replaces the first, ``output_frame_id`` the second and every
``child_frame_id`` (:func:`frame_ids`).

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
    carries: str = 'single'     # 'single', 'array', 'frames' or 'vector'
    implied: bool = True        # a bag topic of this type is converted unnamed
    header_frame: str = 'world'     # what the header's frame_id names: 'world' or 'body'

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
    'imu': InputType('sensor_msgs/msg/Imu', 'quaternion', read.read_imu, True,
                     header_frame='body'),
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
    'magnetic_field': InputType('sensor_msgs/msg/MagneticField', 'vector',
                                read.read_magnetic_field, True, 'vector', header_frame='body'),
}


def input_types(*carries: str) -> tuple:
    """Return the input types whose messages carry orientations as one of ``carries``."""
    return tuple(name for name, row in INPUTS.items() if row.carries in carries)


#: The input types converted one orientation per message.
SINGLE_INPUT_TYPES = input_types('single')

#: The input types converted in one batch call per message.
BATCH_INPUT_TYPES = input_types('array')

#: The input types that carry no orientation: a vector measured in the body.
VECTOR_INPUT_TYPES = input_types('vector')

#: The ``input_type`` values of the converter node.
NODE_INPUT_TYPES = SINGLE_INPUT_TYPES + BATCH_INPUT_TYPES + VECTOR_INPUT_TYPES

#: The reader of each single-message ``input_type``.
READERS = {name: INPUTS[name].reader for name in SINGLE_INPUT_TYPES}

#: The ROS type of each ``input_type`` (every row).
MESSAGE_TYPES = {name: row.type_name for name, row in INPUTS.items()}

#: Message types a bag converts without being named, and the ``input_type`` each is read as.
BY_TYPE = {row.type_name: name for name, row in INPUTS.items() if row.implied}


def frame_ids(input_type: str, output_frame_id: str = '',
              output_world_frame_id: str = '') -> tuple:
    """
    Return the frame ids an input's outputs carry: (header frame_id, child_frame_id).

    The header's is ``output_world_frame_id`` for an input whose header names a world frame,
    ``output_frame_id`` for one whose header names the body (Imu, MagneticField); the child
    frame id is ``output_frame_id``. '' keeps the input's.
    """
    if INPUTS[input_type].header_frame == 'body':
        return output_frame_id, output_frame_id
    return output_world_frame_id, output_frame_id


def input_types_for(type_name: str) -> List[str]:
    """Return the node's ``input_type`` values that are messages of ROS type ``type_name``."""
    return [name for name in NODE_INPUT_TYPES if INPUTS[name].type_name == type_name]
