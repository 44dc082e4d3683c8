"""The frame correction on N quaternions: the counterpart of :mod:`rot_convert.core.frames`."""


import numpy as np

from rot_convert.core import frames as _frames
from rot_convert.core.batch.shared import _as_rows
from rot_convert.core.frames import FrameCorrection


def output_quaternions_from_input(correction: FrameCorrection, quaternions):
    """
    Return ``q_W (x) q (x) q_B`` of every row of (N, 4) quaternions (w, x, y, z).

    Row by row the result of :func:`rot_convert.core.frames.output_quaternion_from_input`,
    bit for bit (that function, on the columns). ``quaternions`` itself when the correction
    is the identity; else a new (N, 4) float64 array.

    :raises RotationError: ``'shape'`` for anything but an (N, 4) array of real numbers.
    """
    if correction.is_identity:
        return quaternions
    columns = _as_rows(quaternions, (4,), 'quaternions (w, x, y, z)').T
    columns = _frames.output_quaternion_from_input(correction, columns)
    return np.stack(columns, axis=1)


def output_positions_from_input(correction: FrameCorrection, positions):
    """
    Return ``W p`` of every row of (N, 3) positions: the input world frame's, in ENU.

    Row by row the result of :func:`rot_convert.core.frames.output_position_from_input`,
    bit for bit (that function, on the columns: ``p W^T`` in the scalar order of
    operations, no -0.0). ``positions`` itself when ``W`` is the identity; else a new
    (N, 3) float64 array. For the positions of a PoseArray, which are in its header's world
    frame.

    :raises RotationError: ``'shape'`` for anything but an (N, 3) array of real numbers.
    """
    if correction.world_is_identity:
        return positions
    columns = _as_rows(positions, (3,), 'positions (x, y, z)').T
    return np.stack(_frames.output_position_from_input(correction, columns), axis=1)
