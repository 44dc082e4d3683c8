"""
The outputs: one row each, in publishing order, beside the input-type table.

Each output names the topic it is published on (``~/<topic>`` in the node, ``~/N/<topic>``
for input N, ``T/<topic>`` in a bag), its ROS message type, the value of the ``outputs``
parameter that selects it (empty: published whenever there is something to say, as
``~/singularity``) and which inputs give it: the ways of carrying orientations
(:data:`rot_convert.cdr.inputs.INPUTS`' ``carries``) and, when not every input type of
those, the input types themselves (``imu`` republishes an Imu only).

The order of the rows is the order a message's outputs are published in, and the order the
node creates their publishers in: the conversions first, then the Euler angles' covariance,
standard deviations and rates (from an Imu's orientation covariance and angular velocity,
:mod:`rot_convert.core.euler_uncertainty`), then ``imu`` (the whole message,
from the same conversion), then ``~/singularity``, last, so that a subscriber that sees
a status has already been sent the outputs it is about. The node (:mod:`rot_convert.node.topics`,
the ``outputs`` parameter), the pipeline (:mod:`rot_convert.pipeline`) and ``rot-convert
bag`` read this table.

Adding an output is one row here and a writer: its byte layout in
:mod:`rot_convert.cdr.write`, and what it takes from a conversion in the pipeline's
``WRITERS`` (:mod:`rot_convert.pipeline.single`, or :mod:`rot_convert.pipeline.pose_array`
for an array output).
"""

from typing import Iterable, NamedTuple, Tuple

from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.inputs import message_class


class Output(NamedTuple):
    """One output topic: what it is and which inputs give it."""

    topic: str                  # ~/<topic>; also the pipeline's target name
    type_name: str              # the ROS type, e.g. geometry_msgs/msg/QuaternionStamped
    selected_by: str            # the value of ``outputs`` that publishes it; '' always
    carries: Tuple[str, ...]    # the inputs' ``carries`` that give it
    input_types: Tuple[str, ...] = ()   # when not empty, only these input types give it

    @property
    def msg_type(self) -> type:
        """Return the message class (imported on first use, so ROS only when asked)."""
        return message_class(self.type_name)

    def given_by(self, input_type: str) -> bool:
        """Return True if an input of ``input_type`` can publish this output."""
        return (INPUTS[input_type].carries in self.carries
                and (not self.input_types or input_type in self.input_types))


_ONE = ('single', 'frames')

#: The input types whose messages carry what the Euler uncertainty outputs are made of.
_IMU = ('imu',)

#: Every output, in publishing order.
OUTPUTS: Tuple[Output, ...] = (
    Output('quaternion', 'geometry_msgs/msg/QuaternionStamped', 'quaternion', _ONE),
    Output('euler', 'geometry_msgs/msg/Vector3Stamped', 'euler', _ONE),
    Output('axis_angle', 'geometry_msgs/msg/Vector3Stamped', 'axis_angle', _ONE),
    Output('matrix', 'std_msgs/msg/Float64MultiArray', 'matrix', _ONE),
    Output('euler_covariance', 'std_msgs/msg/Float64MultiArray', 'euler_covariance', _ONE,
           _IMU),
    Output('euler_stddev', 'geometry_msgs/msg/Vector3Stamped', 'euler_stddev', _ONE, _IMU),
    Output('euler_rate', 'geometry_msgs/msg/Vector3Stamped', 'euler_rate', _ONE, _IMU),
    Output('quaternions', 'geometry_msgs/msg/PoseArray', 'quaternion', ('array',)),
    Output('euler_array', 'std_msgs/msg/Float64MultiArray', 'euler', ('array',)),
    Output('axis_angle_array', 'std_msgs/msg/Float64MultiArray', 'axis_angle', ('array',)),
    Output('imu', 'sensor_msgs/msg/Imu', 'imu', _ONE, ('imu',)),
    Output('singularity', 'diagnostic_msgs/msg/DiagnosticArray', '', _ONE + ('array',)),
)

#: The values the ``outputs`` parameter accepts, in publishing order.
OUTPUT_NAMES: Tuple[str, ...] = tuple(dict.fromkeys(o.selected_by for o in OUTPUTS
                                                    if o.selected_by))

#: The outputs published when none are chosen: the node's default ``outputs`` and the bag's.
DEFAULT_OUTPUTS: Tuple[str, ...] = ('quaternion', 'euler', 'axis_angle')

#: The output every message that has something to report is published on.
SINGULARITY = 'singularity'

#: The rows by topic.
BY_TOPIC = {o.topic: o for o in OUTPUTS}


def outputs_of(input_type: str) -> Tuple[Output, ...]:
    """Return every output an input of ``input_type`` can publish, in publishing order."""
    return tuple(o for o in OUTPUTS if o.given_by(input_type))


def selected(input_type: str, names: Iterable[str]) -> Tuple[Output, ...]:
    """
    Return the outputs an input of ``input_type`` publishes with ``outputs`` ``names``.

    In publishing order; ``~/singularity`` is always among them. A name the input type has
    no output for (``matrix`` for a PoseArray) selects nothing.
    """
    chosen = set(names)
    return tuple(o for o in outputs_of(input_type)
                 if not o.selected_by or o.selected_by in chosen)
