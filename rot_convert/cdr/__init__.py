"""
The ROS-free CDR codec: serialized messages in, values out; values in, serialized outputs out.

* :mod:`rot_convert.cdr.read`: the readers of every input type (one set of length rules,
  :class:`MalformedMessage` for bytes that are none);
* :mod:`rot_convert.cdr.write`: the writers of every output, DiagnosticArray included;
* :mod:`rot_convert.cdr.whole`: the layouts of the messages republished whole, their
  reader and writer;
* :mod:`rot_convert.cdr.inputs`: the input-type table;
* :mod:`rot_convert.cdr.outputs`: the outputs table.

Nothing here imports ROS (another encoding is re-encoded by the caller: rclpy in the node,
:mod:`rot_convert.node.reencode`; rosbags in the bag), nor numpy outside the PoseArray
functions.
"""

from rot_convert.cdr.inputs import BATCH_INPUT_TYPES
from rot_convert.cdr.inputs import BY_TYPE
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.inputs import InputType
from rot_convert.cdr.inputs import MESSAGE_TYPES
from rot_convert.cdr.inputs import NODE_INPUT_TYPES
from rot_convert.cdr.inputs import READERS
from rot_convert.cdr.inputs import SINGLE_INPUT_TYPES
from rot_convert.cdr.read import CDR_LE
from rot_convert.cdr.read import frame_id_of
from rot_convert.cdr.read import MalformedMessage
from rot_convert.cdr.read import pose_array_length
from rot_convert.cdr.read import PoseArrayView
from rot_convert.cdr.read import read_float64_multiarray
from rot_convert.cdr.read import read_imu
from rot_convert.cdr.read import read_magnetic_field
from rot_convert.cdr.read import read_odometry
from rot_convert.cdr.read import read_pose_array
from rot_convert.cdr.read import read_pose_stamped
from rot_convert.cdr.read import read_pose_with_covariance_stamped
from rot_convert.cdr.read import read_quaternion_stamped
from rot_convert.cdr.read import read_tf_message
from rot_convert.cdr.read import read_transform_stamped
from rot_convert.cdr.read import read_vector3_stamped
from rot_convert.cdr.read import Reading
from rot_convert.cdr.read import stamp_of
from rot_convert.cdr.read import Transform
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.cdr.whole import read_whole
from rot_convert.cdr.whole import whole_bytes
from rot_convert.cdr.whole import WholeMessage
from rot_convert.cdr.write import diagnostic_array
from rot_convert.cdr.write import EMPTY_HEADER
from rot_convert.cdr.write import ENCAPSULATION
from rot_convert.cdr.write import header_bytes
from rot_convert.cdr.write import matrix_3x3
from rot_convert.cdr.write import multiarray_n_by_3
from rot_convert.cdr.write import pose_array_bytes
from rot_convert.cdr.write import pose_array_prefix
from rot_convert.cdr.write import quaternion_stamped
from rot_convert.cdr.write import quaternion_stamped_wxyz
from rot_convert.cdr.write import stamped_prefix
from rot_convert.cdr.write import Status
from rot_convert.cdr.write import vector3_stamped
from rot_convert.cdr.write import with_frame_id

__all__ = [
    'BATCH_INPUT_TYPES', 'BY_TYPE', 'CDR_LE', 'diagnostic_array',
    'EMPTY_HEADER', 'ENCAPSULATION', 'frame_id_of', 'header_bytes',
    'INPUTS', 'LAYOUTS', 'InputType',
    'MalformedMessage', 'matrix_3x3', 'MESSAGE_TYPES', 'multiarray_n_by_3',
    'NODE_INPUT_TYPES', 'pose_array_bytes', 'pose_array_length', 'pose_array_prefix',
    'PoseArrayView',
    'quaternion_stamped', 'quaternion_stamped_wxyz', 'read_float64_multiarray', 'read_imu',
    'read_magnetic_field',
    'read_odometry',
    'read_pose_array', 'read_pose_stamped', 'read_pose_with_covariance_stamped',
    'read_quaternion_stamped', 'read_tf_message', 'read_transform_stamped',
    'read_vector3_stamped', 'read_whole', 'Reading', 'READERS', 'SINGLE_INPUT_TYPES',
    'stamp_of', 'stamped_prefix', 'Status', 'Transform', 'vector3_stamped',
    'whole_bytes', 'WholeMessage', 'with_frame_id',
]
