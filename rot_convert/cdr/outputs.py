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
standard deviations and rates (from an orientation covariance and an angular velocity,
:mod:`rot_convert.core.euler_uncertainty`), then the whole messages (``imu``, ``odometry``,
``pose``, ``pose_with_covariance``, ``transform``, ``magnetic_field``: each the input's own
type, every field in the output conventions, named after the input type that alone gives
it), then ``~/singularity``, last, so that a subscriber that sees
a status has already been sent the outputs it is about. The node (:mod:`rot_convert.node.topics`,
the ``outputs`` parameter), the pipeline (:mod:`rot_convert.pipeline`) and ``rot-convert
bag`` read this table.

Adding an output is one row here and a writer: its byte layout in
:mod:`rot_convert.cdr.write`, and what it takes from a conversion in the pipeline's
``WRITERS`` (:mod:`rot_convert.pipeline.single`, or :mod:`rot_convert.pipeline.pose_array`
for an array output).
"""

from typing import Iterable, NamedTuple, Optional, Tuple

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

#: The input types whose messages carry an orientation covariance, and an angular velocity.
_WITH_COVARIANCE = ('imu', 'pose_with_covariance', 'odometry')
_WITH_RATES = ('imu', 'odometry')


def _whole(input_type: str, type_name: str, carries: Tuple[str, ...] = _ONE) -> Output:
    """Return the output that republishes an input of ``input_type`` whole, by its name."""
    return Output(input_type, type_name, input_type, carries, (input_type,))


#: Every output, in publishing order.
OUTPUTS: Tuple[Output, ...] = (
    Output('quaternion', 'geometry_msgs/msg/QuaternionStamped', 'quaternion', _ONE),
    Output('euler', 'geometry_msgs/msg/Vector3Stamped', 'euler', _ONE),
    Output('axis_angle', 'geometry_msgs/msg/Vector3Stamped', 'axis_angle', _ONE),
    Output('matrix', 'std_msgs/msg/Float64MultiArray', 'matrix', _ONE),
    Output('euler_covariance', 'std_msgs/msg/Float64MultiArray', 'euler_covariance', _ONE,
           _WITH_COVARIANCE),
    Output('euler_stddev', 'geometry_msgs/msg/Vector3Stamped', 'euler_stddev', _ONE,
           _WITH_COVARIANCE),
    Output('euler_rate', 'geometry_msgs/msg/Vector3Stamped', 'euler_rate', _ONE, _WITH_RATES),
    Output('quaternions', 'geometry_msgs/msg/PoseArray', 'quaternion', ('array',)),
    Output('euler_array', 'std_msgs/msg/Float64MultiArray', 'euler', ('array',)),
    Output('axis_angle_array', 'std_msgs/msg/Float64MultiArray', 'axis_angle', ('array',)),
    _whole('imu', 'sensor_msgs/msg/Imu'),
    _whole('odometry', 'nav_msgs/msg/Odometry'),
    _whole('pose', 'geometry_msgs/msg/PoseStamped'),
    _whole('pose_with_covariance', 'geometry_msgs/msg/PoseWithCovarianceStamped'),
    _whole('transform', 'geometry_msgs/msg/TransformStamped'),
    _whole('magnetic_field', 'sensor_msgs/msg/MagneticField', ('vector',)),
    Output('singularity', 'diagnostic_msgs/msg/DiagnosticArray', '', _ONE + ('array', 'vector')),
)

#: The values the ``outputs`` parameter accepts, in publishing order.
OUTPUT_NAMES: Tuple[str, ...] = tuple(dict.fromkeys(o.selected_by for o in OUTPUTS
                                                    if o.selected_by))

#: The outputs published when none are chosen: the node's default ``outputs`` and the bag's.
DEFAULT_OUTPUTS: Tuple[str, ...] = ('quaternion', 'euler', 'axis_angle')


def default_outputs(input_type: str) -> Tuple[str, ...]:
    """
    Return the outputs of an input of ``input_type`` whose ``outputs`` were left as they are.

    :data:`DEFAULT_OUTPUTS`, but for an input that carries no orientation (a vector:
    ``magnetic_field``) its one output, its own whole message, of the same name.
    """
    return (input_type,) if INPUTS[input_type].carries == 'vector' else DEFAULT_OUTPUTS


#: The output every message that has something to report is published on.
SINGULARITY = 'singularity'

#: The rows by topic.
BY_TOPIC = {o.topic: o for o in OUTPUTS}

#: The output that republishes an input whole (every field in the output conventions), by
#: the input type it republishes: its topic is the input type's name.
WHOLE_OUTPUTS = {o.topic: o for o in OUTPUTS if o.input_types == (o.topic,)}

#: The outputs computed from an orientation: all but the whole messages and ``singularity``.
ORIENTATION_OUTPUTS: Tuple[str, ...] = tuple(
    name for name in OUTPUT_NAMES if name not in WHOLE_OUTPUTS)


#: What the outputs made for some input types only take from a message, in words.
_NEEDS = {'euler_covariance': 'needs an orientation covariance',
          'euler_stddev': 'needs an orientation covariance',
          'euler_rate': 'needs an angular velocity'}


def refused_output(input_type: str, names: Iterable[str]) -> Optional[str]:
    """
    Return why ``outputs`` ``names`` do not fit an input of ``input_type``, or None.

    An output made for some input types only (a whole message, the Euler uncertainty) is
    refused for another input type: asking for ``odometry`` of an Imu is a mistake to say,
    not to ignore. (An output the input type has no form of, ``matrix`` of a PoseArray,
    selects nothing; the orientation outputs of an input without orientation are said
    apart: :func:`unpublished_outputs`.)
    """
    for name in names:
        rows = [o for o in OUTPUTS if o.selected_by == name]
        if (rows and all(o.input_types for o in rows)
                and not any(o.given_by(input_type) for o in rows)):
            allowed = [t for t in INPUTS if any(t in o.input_types for o in rows)]
            if name in WHOLE_OUTPUTS:
                type_name = INPUTS[name].type_name.rsplit('/', 1)[-1]
                what = f'republishes {"an" if type_name[0] in "AEIOU" else "a"} {type_name} input'
            else:
                what = _NEEDS.get(name, 'is not given by this input type')
            return (f'outputs: {name} {what}, expected input_type '
                    f'{" or ".join(allowed)}, got input_type {input_type}')
    return None


def unpublished_outputs(input_type: str, names: Iterable[str]) -> Tuple[str, ...]:
    """Return the orientation outputs among ``names`` that an input without one cannot give."""
    if INPUTS[input_type].carries != 'vector':
        return ()
    return tuple(name for name in names if name in ORIENTATION_OUTPUTS)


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
