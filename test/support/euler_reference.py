"""
Euler angles' Jacobian and rates by central differences of scipy: the tests' reference.

Independent of :mod:`rot_convert.core.euler_uncertainty`: scipy's ``as_euler`` of the
orientation turned about its own (body) axes, or about the fixed (world) axes.
"""

import numpy as np
from scipy.spatial.transform import Rotation

#: The step of the differences (radians, and seconds of an angular velocity).
H = 1e-6


def body_jacobian(r: Rotation, sequence: str) -> np.ndarray:
    """Return d(angles)/d(delta) for R exp([delta]x), by central differences of scipy."""
    columns = []
    for k in range(3):
        step = np.zeros(3)
        step[k] = H
        plus = (r * Rotation.from_rotvec(step)).as_euler(sequence)
        minus = (r * Rotation.from_rotvec(-step)).as_euler(sequence)
        columns.append((plus - minus) / (2 * H))
    return np.array(columns).T


def body_rates(r: Rotation, omega: np.ndarray, sequence: str) -> np.ndarray:
    """Return the Euler rates of R turning at body rate ``omega``, by central differences."""
    plus = (r * Rotation.from_rotvec(omega * H)).as_euler(sequence)
    minus = (r * Rotation.from_rotvec(-omega * H)).as_euler(sequence)
    return (plus - minus) / (2 * H)


def world_jacobian(r: Rotation, sequence: str) -> np.ndarray:
    """Return d(angles)/d(delta) for exp([delta]x) R (about the fixed axes), by differences."""
    columns = []
    for k in range(3):
        step = np.zeros(3)
        step[k] = H
        plus = (Rotation.from_rotvec(step) * r).as_euler(sequence)
        minus = (Rotation.from_rotvec(-step) * r).as_euler(sequence)
        columns.append((plus - minus) / (2 * H))
    return np.array(columns).T
