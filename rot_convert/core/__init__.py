"""
Pure-Python rotation conversions with singularity reports; no ROS imports.

The scalar path (this package's modules, re-exported here) works on plain floats with the
``math`` module and is what the node calls per message. The batch path,
:mod:`rot_convert.core.batch`, is the numpy backend: the same converters on arrays of N
rotations (``batch.CONVERTERS``, keyed as :data:`rot_convert.core.convert.CONVERTERS`); it
is not imported here, so that importing the scalar core does not import numpy. Neither
are :mod:`rot_convert.core.stream` (the state between messages), :mod:`~.frames` (world and
body frames, the mounting) and :mod:`~.convention` (the settings and quaternions as a ROS
user reads them).

Functions are named ``<to>_from_<from>``; quaternions are Hamilton and scalar first,
``Quaternion(w, x, y, z)``. Every convention is stated in ``docs/conventions.md``.
"""

from rot_convert.core.axis_angle import axis_angle_from_matrix
from rot_convert.core.axis_angle import axis_angle_from_quaternion
from rot_convert.core.axis_angle import check_rotation_vector
from rot_convert.core.axis_angle import matrix_from_axis_angle
from rot_convert.core.axis_angle import matrix_from_rotation_vector
from rot_convert.core.axis_angle import quaternion_from_axis_angle
from rot_convert.core.axis_angle import quaternion_from_rotation_vector
from rot_convert.core.axis_angle import rotation_vector_from_matrix
from rot_convert.core.axis_angle import rotation_vector_from_quaternion
from rot_convert.core.convert import Conversion
from rot_convert.core.convert import convert_euler
from rot_convert.core.convert import convert_matrix
from rot_convert.core.convert import convert_quaternion
from rot_convert.core.convert import convert_rotation_vector
from rot_convert.core.errors import RotationError
from rot_convert.core.euler import check_euler
from rot_convert.core.euler import euler_from_matrix
from rot_convert.core.euler import euler_from_matrix_with_margin
from rot_convert.core.euler import euler_from_quaternion
from rot_convert.core.euler import euler_from_quaternion_with_margin
from rot_convert.core.euler import matrix_from_euler
from rot_convert.core.euler import parse_sequence
from rot_convert.core.euler import quaternion_from_euler
from rot_convert.core.euler import SEQUENCE_ALIASES
from rot_convert.core.euler import SEQUENCES
from rot_convert.core.euler import unwrap_euler
from rot_convert.core.euler_uncertainty import check_angular_velocity
from rot_convert.core.euler_uncertainty import check_rotation_covariance
from rot_convert.core.euler_uncertainty import covariance_state
from rot_convert.core.euler_uncertainty import euler_covariance_from_rotation_covariance
from rot_convert.core.euler_uncertainty import euler_jacobian
from rot_convert.core.euler_uncertainty import euler_rates_from_angular_velocity
from rot_convert.core.euler_uncertainty import euler_stddev_from_euler_covariance
from rot_convert.core.euler_uncertainty import EulerResult
from rot_convert.core.matrix import check_matrix
from rot_convert.core.matrix import determinant
from rot_convert.core.matrix import hat
from rot_convert.core.matrix import matrix_from_row_major
from rot_convert.core.matrix import nearest_rotation
from rot_convert.core.matrix import orthonormality_error
from rot_convert.core.matrix import vee
from rot_convert.core.quaternion import apply_sign_policy
from rot_convert.core.quaternion import check_quaternion
from rot_convert.core.quaternion import IDENTITY_QUATERNION
from rot_convert.core.quaternion import left_compound_matrix
from rot_convert.core.quaternion import matrix_from_quaternion
from rot_convert.core.quaternion import Quaternion
from rot_convert.core.quaternion import quaternion_conjugate
from rot_convert.core.quaternion import quaternion_from_matrix
from rot_convert.core.quaternion import quaternion_inverse
from rot_convert.core.quaternion import quaternion_multiply
from rot_convert.core.quaternion import quaternion_norm
from rot_convert.core.quaternion import right_compound_matrix
from rot_convert.core.quaternion import rotate_vector
from rot_convert.core.quaternion import SIGN_POLICIES
from rot_convert.core.report import DEFAULT_THRESHOLDS
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport
from rot_convert.core.report import Thresholds

__all__ = [
    'Conversion', 'DEFAULT_THRESHOLDS', 'IDENTITY_QUATERNION', 'Level', 'Quaternion',
    'RotationError', 'SEQUENCES', 'SEQUENCE_ALIASES', 'SIGN_POLICIES', 'SingularityReport',
    'Thresholds', 'apply_sign_policy', 'axis_angle_from_matrix', 'axis_angle_from_quaternion',
    'check_euler', 'check_matrix', 'check_quaternion', 'check_rotation_vector',
    'convert_euler', 'convert_matrix', 'convert_quaternion', 'convert_rotation_vector',
    'determinant', 'euler_from_matrix', 'euler_from_matrix_with_margin',
    'euler_from_quaternion', 'euler_from_quaternion_with_margin', 'hat',
    'left_compound_matrix', 'matrix_from_axis_angle', 'matrix_from_euler',
    'matrix_from_quaternion', 'matrix_from_rotation_vector', 'matrix_from_row_major',
    'nearest_rotation', 'orthonormality_error', 'parse_sequence', 'quaternion_conjugate',
    'quaternion_from_axis_angle', 'quaternion_from_euler', 'quaternion_from_matrix',
    'quaternion_from_rotation_vector', 'quaternion_inverse', 'quaternion_multiply',
    'quaternion_norm', 'right_compound_matrix', 'rotate_vector', 'rotation_vector_from_matrix',
    'rotation_vector_from_quaternion', 'unwrap_euler', 'vee',
    'EulerResult', 'check_angular_velocity', 'check_rotation_covariance', 'covariance_state',
    'euler_covariance_from_rotation_covariance', 'euler_jacobian',
    'euler_rates_from_angular_velocity', 'euler_stddev_from_euler_covariance',
]
