"""
The numpy backend of the conversions: N rotations at once, with the semantics of the scalar path.

Public API: the four converters :func:`convert_quaternions`, :func:`convert_eulers`,
:func:`convert_rotation_vectors` and :func:`convert_matrices`, the batch counterparts of
:mod:`rot_convert.core.convert`'s and keyed alike in :data:`CONVERTERS` (their ``frames``
too: a :class:`~rot_convert.core.frames.FrameCorrection` applied to every row); their result
:class:`BatchConversion`; :func:`apply_sign_policy`; and the frame correction of
:mod:`rot_convert.core.frames` on N quaternions and on N positions,
:func:`output_quaternions_from_input` and :func:`output_positions_from_input`. Everything
else (the maps between representations, checks and projections on arrays) is private to the
package: each has the conventions and results of its scalar counterpart. The modules mirror
the scalar ones:

* :mod:`~rot_convert.core.batch.quaternion`, :mod:`~rot_convert.core.batch.euler`,
  :mod:`~rot_convert.core.batch.axis_angle`, :mod:`~rot_convert.core.batch.matrix` and
  :mod:`~rot_convert.core.batch.frames`: one representation each, as
  :mod:`rot_convert.core.quaternion`, :mod:`~rot_convert.core.euler`,
  :mod:`~rot_convert.core.axis_angle`, :mod:`~rot_convert.core.matrix` and
  :mod:`~rot_convert.core.frames`;
* :mod:`~rot_convert.core.batch.convert`: the conversions, as :mod:`rot_convert.core.convert`;
* :mod:`~rot_convert.core.batch.euler_uncertainty`: Euler Jacobians, covariances and rates, as
  :mod:`rot_convert.core.euler_uncertainty`;
* :mod:`~rot_convert.core.batch.shared`: turning values into arrays, norms, reason codes.

Arrays are

* quaternions ``(N, 4)`` in w, x, y, z order (Hamilton, scalar first);
* rotation matrices ``(N, 3, 3)``;
* rotation vectors and Euler angles ``(N, 3)`` in radians.

No function loops in Python over the N rows; the only per-row Python work is formatting the
message of a rejected row (see below), so its cost grows with the number of rejected rows only.

Errors. The ``convert_*`` functions take ``on_error``:

* ``'raise'`` (default): the first bad row raises
  :class:`~rot_convert.core.errors.RotationError` whose message starts with ``row <i>:`` and
  goes on with the scalar path's message for that row (expected form, values got), and whose
  ``reason`` is the scalar path's reason code;
* ``'mask'``: nothing is raised for bad rows; the result carries a boolean ``valid`` mask and
  per-row reason codes. Every output array of an invalid row is NaN (its ``level`` is
  ``Level.ERROR`` and its ``at_gimbal_lock`` False).

A wrong array shape, an unknown sequence or an unknown sign policy concern the whole call and
always raise.

Sign. ``sign`` and ``previous`` of the converters mean what they mean for one rotation,
element by element: with ``'continuous'``, ``previous`` is the (N, 4) ``quaternion`` array of
the previous call's result (the same N bodies, one call later), and row i is put in the
hemisphere of ``previous[i]`` exactly as the scalar
:func:`~rot_convert.core.quaternion.apply_sign_policy` puts one quaternion in the hemisphere
of one previous quaternion. Rows of one call are never chained to each other. A ``previous``
of another shape (or None) keeps every row.

Agreement with the scalar path. The formulas and their order of operations are the scalar
modules'; the results agree to about 1e-15 (test/core/test_batch.py holds them to it), and are
often bit-identical. The differences: a norm here is the sqrt of the sum of squares (hypot
only where that under- or overflows) where the scalar path sometimes calls math.hypot (1 ulp
apart), and a matrix beyond the orthonormality tolerance is projected by SVD here and by
Newton iteration there (both the polar factor, to ~1e-15). The gimbal-lock decisions are the
same except, in principle, for a margin within an ulp of GIMBAL_LOCK_EPS.
:meth:`BatchConversion.report` builds row i's report with the same
:func:`~rot_convert.core.report.make_report` call as the scalar conversion.
"""

from rot_convert.core.batch.axis_angle import _axis_angle_from_matrix
from rot_convert.core.batch.axis_angle import _axis_angle_from_quaternion
from rot_convert.core.batch.axis_angle import _matrix_from_rotation_vector
from rot_convert.core.batch.axis_angle import _quaternion_from_rotation_vector
from rot_convert.core.batch.axis_angle import _rotation_vector_from_matrix
from rot_convert.core.batch.axis_angle import _rotation_vector_from_quaternion
from rot_convert.core.batch.convert import BatchConversion
from rot_convert.core.batch.convert import convert_eulers
from rot_convert.core.batch.convert import convert_matrices
from rot_convert.core.batch.convert import convert_quaternions
from rot_convert.core.batch.convert import convert_rotation_vectors
from rot_convert.core.batch.convert import CONVERTERS
from rot_convert.core.batch.euler import _euler_from_matrix
from rot_convert.core.batch.euler import _euler_from_matrix_with_margin
from rot_convert.core.batch.euler import _euler_from_quaternion
from rot_convert.core.batch.euler import _euler_from_quaternion_with_margin
from rot_convert.core.batch.euler import _quaternion_from_euler
from rot_convert.core.batch.euler_uncertainty import BatchEulerResult
from rot_convert.core.batch.euler_uncertainty import euler_covariances_from_rotation_covariances
from rot_convert.core.batch.euler_uncertainty import euler_jacobians
from rot_convert.core.batch.euler_uncertainty import euler_rates_from_angular_velocities
from rot_convert.core.batch.euler_uncertainty import euler_stddevs_from_euler_covariances
from rot_convert.core.batch.frames import output_positions_from_input
from rot_convert.core.batch.frames import output_quaternions_from_input
from rot_convert.core.batch.matrix import _check_matrices
from rot_convert.core.batch.matrix import _determinant
from rot_convert.core.batch.matrix import _nearest_rotation
from rot_convert.core.batch.matrix import _orthonormality_error
from rot_convert.core.batch.quaternion import _check_quaternions
from rot_convert.core.batch.quaternion import _matrix_from_quaternion
from rot_convert.core.batch.quaternion import _quaternion_from_matrix
from rot_convert.core.batch.quaternion import apply_sign_policy
from rot_convert.core.batch.shared import ON_ERROR
from rot_convert.core.quaternion import SIGN_POLICIES

__all__ = [
    'BatchConversion', 'BatchEulerResult', 'CONVERTERS', 'ON_ERROR', 'SIGN_POLICIES',
    'apply_sign_policy', 'convert_eulers', 'convert_matrices', 'convert_quaternions',
    'convert_rotation_vectors', 'euler_covariances_from_rotation_covariances',
    'euler_jacobians', 'euler_rates_from_angular_velocities',
    'euler_stddevs_from_euler_covariances', 'output_positions_from_input',
    'output_quaternions_from_input',
]

# The maps between representations and the checks, private to the package, are reached here
# by the tests and benchmarks that hold them to the scalar path and to scipy.
_PRIVATE_MAPS = (
    _axis_angle_from_matrix, _axis_angle_from_quaternion, _check_matrices, _check_quaternions,
    _determinant, _euler_from_matrix, _euler_from_matrix_with_margin, _euler_from_quaternion,
    _euler_from_quaternion_with_margin, _matrix_from_quaternion, _matrix_from_rotation_vector,
    _nearest_rotation, _orthonormality_error, _quaternion_from_euler, _quaternion_from_matrix,
    _quaternion_from_rotation_vector, _rotation_vector_from_matrix,
    _rotation_vector_from_quaternion,
)
