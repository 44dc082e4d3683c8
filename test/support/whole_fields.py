"""
The fields of the messages republished whole, on typed rclpy messages: a reference for tests.

For each input type of :data:`rot_convert.cdr.whole.LAYOUTS`, where each field of its layout
lives on the typed message (``PATHS``), so that a test can build a typed message from the
layout's doubles (:func:`typed_message`) and read a typed message back into them
(:func:`values_of`) without going through the codec under test.
"""

from typing import Any, Dict, Optional, Tuple

from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.whole import LAYOUTS

#: input type -> field name -> the attribute path on the typed message.
PATHS: Dict[str, Dict[str, str]] = {
    'imu': {name: name for name in (
        'orientation', 'orientation_covariance', 'angular_velocity',
        'angular_velocity_covariance', 'linear_acceleration',
        'linear_acceleration_covariance')},
    'pose': {'position': 'pose.position', 'orientation': 'pose.orientation'},
    'pose_with_covariance': {'position': 'pose.pose.position',
                             'orientation': 'pose.pose.orientation',
                             'covariance': 'pose.covariance'},
    'odometry': {'position': 'pose.pose.position', 'orientation': 'pose.pose.orientation',
                 'pose_covariance': 'pose.covariance', 'linear': 'twist.twist.linear',
                 'angular': 'twist.twist.angular', 'twist_covariance': 'twist.covariance'},
    'transform': {'translation': 'transform.translation', 'rotation': 'transform.rotation'},
    'magnetic_field': {'magnetic_field': 'magnetic_field',
                       'magnetic_field_covariance': 'magnetic_field_covariance'},
}

_XYZW = ('x', 'y', 'z', 'w')


def _owner(msg: Any, path: str) -> Tuple[Any, str]:
    *parents, last = path.split('.')
    for part in parents:
        msg = getattr(msg, part)
    return msg, last


def typed_message(input_type: str, values: Tuple[float, ...], sec: int = 0,
                  nanosec: int = 0, frame_id: str = '',
                  child_frame_id: Optional[str] = None) -> Any:
    """Return the typed message of ``input_type`` holding ``values`` (the layout's doubles)."""
    import numpy as np
    msg = INPUTS[input_type].msg_type()
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = frame_id
    if child_frame_id is not None:
        msg.child_frame_id = child_frame_id
    for f in LAYOUTS[input_type].fields:
        owner, name = _owner(msg, PATHS[input_type][f.name])
        part = values[f.start:f.end]
        if f.end - f.start in (9, 36):
            setattr(owner, name, np.array(part, dtype=float))
        else:
            target = getattr(owner, name)
            for axis, v in zip(_XYZW, part):
                setattr(target, axis, v)
    return msg


def values_of(input_type: str, msg: Any) -> Tuple[float, ...]:
    """Return every double of a typed message of ``input_type``, in the layout's order."""
    out = []
    for f in LAYOUTS[input_type].fields:
        owner, name = _owner(msg, PATHS[input_type][f.name])
        value = getattr(owner, name)
        if f.end - f.start in (9, 36):
            out.extend(float(v) for v in value)
        else:
            out.extend(getattr(value, axis) for axis in _XYZW[:f.end - f.start])
    return tuple(out)
