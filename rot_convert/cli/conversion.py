"""
One orientation as ``rot-convert`` reads it from numbers and writes it as JSON.

Shared by the one-shot command (:mod:`rot_convert.cli.command`) and the ``--stdin`` stream
(:mod:`rot_convert.cli.stdin`):

* :data:`ARITY`: how many numbers each kind takes; :class:`Options`: the parsed command line;
* :func:`parse_numbers` and :func:`core_input`: the numbers of a kind, in the core's order;
* :func:`as_json` and :func:`conversion_json`: the documented JSON object of a conversion.
"""

import math
from typing import List, Optional, Sequence

from rot_convert.cli.display import no_negative_zero
from rot_convert.cli.options import UsageError
from rot_convert.core.convert import Conversion
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import IDENTITY_CORRECTION
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.report import SingularityReport

ARITY = {'quaternion': 4, 'euler': 3, 'axis_angle': 3, 'matrix': 9}


class Options:
    """The parsed command line."""

    def __init__(self) -> None:
        self.json = False
        self.sequence = 'xyz'
        self.degrees = False
        self.sign = 'keep'
        self.stdin = False
        self.kind: Optional[str] = None
        self.numbers: List[str] = []
        self.frames: FrameCorrection = IDENTITY_CORRECTION
        self.covariance: Optional[tuple] = None         # --covariance, 9 numbers (rad^2)
        self.covariance_side = 'world'
        self.angular_velocity: Optional[tuple] = None   # --angular-velocity (rad/s)


def parse_numbers(kind: str, tokens: Sequence[str]) -> List[float]:
    """Turn ``tokens`` into the floats of ``kind``; raise UsageError naming a bad token."""
    if len(tokens) != ARITY[kind]:
        raise UsageError(
            f'{kind} takes {ARITY[kind]} numbers, got {len(tokens)}: {" ".join(tokens)!r}')
    values = []
    for token in tokens:
        try:
            values.append(float(token))
        except ValueError:
            raise UsageError(f'not a number: {token!r}') from None
    return values


def core_input(kind: str, values: Sequence[float], degrees: bool) -> object:
    """Reorder or reshape the command-line numbers into what the core expects."""
    if kind == 'quaternion':
        return quaternion_from_xyzw(values)
    if kind == 'matrix':
        return (tuple(values[0:3]), tuple(values[3:6]), tuple(values[6:9]))
    if kind == 'euler' and degrees:
        return [math.radians(v) for v in values]
    return values


def as_json(
    quaternion: Sequence[float],
    euler: Sequence[float],
    sequence: str,
    axis: Sequence[float],
    angle: float,
    rotation_vector: Sequence[float],
    matrix: Sequence[Sequence[float]],
    report: SingularityReport,
    degrees: bool,
) -> dict:
    """
    Lay out one conversion as the documented JSON object (quaternion x, y, z, w).

    A zero is written ``0.0``, never ``-0.0`` (no value changes, see
    :func:`rot_convert.cli.display.no_negative_zero`).
    """
    angles = [math.degrees(a) if degrees else float(a) for a in euler]
    return no_negative_zero({
        'quaternion': [float(c) for c in xyzw_from_quaternion(quaternion)],
        'euler': {'sequence': sequence, 'unit': 'deg' if degrees else 'rad', 'angles': angles},
        'axis_angle': {
            'axis': [float(a) for a in axis],
            'angle': float(angle),
            'rotation_vector': [float(r) for r in rotation_vector],
        },
        'matrix': [[float(v) for v in row] for row in matrix],
        'report': report.as_dict(),
    })


def conversion_json(conversion: Conversion, degrees: bool) -> dict:
    """Lay out a scalar :class:`Conversion` as JSON."""
    c = conversion
    return as_json(
        c.quaternion, c.euler, c.sequence, c.axis, c.angle, c.rotation_vector, c.matrix,
        c.report, degrees)
