"""
``rot-convert``'s Euler uncertainty: an orientation's covariance and angular velocity, by hand.

``--covariance S11 S12 ... S33`` (rad², row-major) is the covariance of a small rotation
about the orientation, on the side ``--covariance-side`` names: ``world`` (the default,
about the fixed axes, as geometry_msgs poses give it) or ``body`` (about the body axes, as
an Imu's ``orientation_covariance``). ``--angular-velocity WX WY WZ`` (rad/s) is the body
angular velocity. With frame options both are taken to the output frames first, as the
node's frame step takes them (a world covariance by ``W S W^T``, a body one and the angular
velocity by ``A``). The results are the node's ``~/euler_covariance``, ``~/euler_stddev``
and ``~/euler_rate``, with the same core functions (:mod:`rot_convert.core.euler_uncertainty`);
near gimbal lock only the middle angle's figure is given, with the reason.
"""

import math
from typing import Any, Dict, Optional, Sequence

from rot_convert.cli.options import UsageError
from rot_convert.core.euler_uncertainty import euler_covariance_from_rotation_covariance
from rot_convert.core.euler_uncertainty import euler_rates_from_angular_velocity
from rot_convert.core.euler_uncertainty import euler_stddev_from_euler_covariance
from rot_convert.core.frames import FrameCorrection
from rot_convert.core.frames import output_covariance_from_input
from rot_convert.core.frames import output_vector_from_input
from rot_convert.core.frames import output_world_covariance_from_input

#: The values of ``--covariance-side``.
SIDES = ('world', 'body')


def _numbers(value: Sequence[float], name: str) -> tuple:
    return tuple(value)


#: The options of many numbers: their Options attribute, how many numbers, their check
#: (the core checks the values themselves, in its words).
NUMBER_OPTIONS = {
    '--covariance': ('covariance', 9, _numbers),
    '--angular-velocity': ('angular_velocity', 3, _numbers),
}


def side_option(value: str) -> str:
    """Return the ``--covariance-side`` value if it is one of :data:`SIDES`."""
    if value not in SIDES:
        raise UsageError(f'--covariance-side must be world or body, got {value!r}')
    return value


def uncertainty_json(conversion: Any, covariance: Optional[tuple], side: str,
                     angular_velocity: Optional[tuple], frames: FrameCorrection,
                     degrees: bool) -> Dict[str, Any]:
    """
    Return the Euler uncertainty of a conversion as the ``euler_uncertainty`` JSON object.

    ``covariance`` and ``angular_velocity`` are the command line's (in the input frames);
    None leaves that part out. Keys: ``sequence``, ``unit``, ``side``, then ``covariance``
    (3 rows, unit²) and ``stddev`` (unit), ``rates`` (unit/s); each None near gimbal lock,
    with ``middle_stddev`` / ``middle_rate`` and ``withheld`` (the reason and the margin).

    :raises RotationError: for a covariance that is no covariance, or a non-finite number.
    """
    q = conversion.quaternion
    scale = 180.0 / math.pi if degrees else 1.0
    out: Dict[str, Any] = {'sequence': conversion.sequence, 'unit': 'deg' if degrees else 'rad'}
    withheld = None
    if covariance is not None:
        rotated = (output_world_covariance_from_input(frames, covariance) if side == 'world'
                   else output_covariance_from_input(frames, covariance))
        result = euler_covariance_from_rotation_covariance(q, rotated, conversion.sequence,
                                                           side)
        stddev = euler_stddev_from_euler_covariance(result)
        out['side'] = side
        if result.values is None:
            out['covariance'] = out['stddev'] = None
            withheld = result
        else:
            v = [x * scale * scale for x in result.values]
            out['covariance'] = [v[0:3], v[3:6], v[6:9]]
            out['stddev'] = [x * scale for x in stddev.values]
        out['middle_stddev'] = stddev.middle * scale
    if angular_velocity is not None:
        result = euler_rates_from_angular_velocity(
            q, output_vector_from_input(frames, angular_velocity), conversion.sequence, 'body')
        out['rates'] = None if result.values is None else [x * scale for x in result.values]
        out['middle_rate'] = result.middle * scale
        withheld = withheld or (result if result.values is None else None)
    if withheld is not None:
        out['withheld'] = {'reason': withheld.reason, 'margin_rad': withheld.margin}
    return out


def uncertainty_rows(data: Dict[str, Any]) -> list:
    """Return the table rows (label, values, note, scale) of an ``euler_uncertainty`` object."""
    unit = data['unit']
    note = '(near gimbal lock: middle angle only)' if 'withheld' in data else ''
    rows = []
    if 'side' in data:
        if data['covariance'] is not None:
            rows.extend((f'euler covariance row {k + 1} [{unit}^2]', row, '', 0.0)
                        for k, row in enumerate(data['covariance']))
            rows.append((f'euler stddev [{unit}]', data['stddev'], '', 0.0))
        else:
            rows.append((f'euler stddev, middle [{unit}]', [data['middle_stddev']], note, 0.0))
    if 'middle_rate' in data:
        if data['rates'] is not None:
            rows.append((f'euler rates [{unit}/s]', data['rates'], '', 0.0))
        else:
            rows.append((f'euler rate, middle [{unit}/s]', [data['middle_rate']], note, 0.0))
    return rows
