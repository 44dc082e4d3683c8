"""
A typed reference of the converter, for the tests: rclpy message objects, then the core.

The node has one path (serialized bytes in and out, :mod:`rot_convert.pipeline`); the tests
hold it to this small reference, which knows nothing of CDR: rclpy deserializes the input
into a message object, the values are taken out of its fields (x, y, z, w -> the core's
w, x, y, z), :class:`rot_convert.core.stream.OrientationStream` converts them, and the
outputs are built as message objects.

* :data:`INPUTS`: where each ``input_type`` carries its orientation (``extract``);
* :func:`convert_message` and the builders: one message to core values and back;
* :class:`TypedReference`: what a message publishes, as ``(topic, exact message)``.
"""

from typing import Any, Callable, List, NamedTuple, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from diagnostic_msgs.msg import DiagnosticStatus
from diagnostic_msgs.msg import KeyValue
from geometry_msgs.msg import Quaternion as QuaternionMsg
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import Vector3
from geometry_msgs.msg import Vector3Stamped
from rot_convert.cdr import INPUTS as TABLE
from rot_convert.cdr import SINGLE_INPUT_TYPES
from rot_convert.core.convention import in_ros_order
from rot_convert.core.convert import Conversion
from rot_convert.core.errors import RotationError
from rot_convert.core.matrix import matrix_from_row_major
from rot_convert.core.quaternion import quaternion_from_xyzw
from rot_convert.core.quaternion import xyzw_from_quaternion
from rot_convert.core.report import Level
from rot_convert.core.report import SingularityReport
from rot_convert.core.stream import DEFAULT_OPTIONS
from rot_convert.core.stream import euler_in_unit
from rot_convert.core.stream import OrientationStream
from rot_convert.core.stream import StreamOptions
from rot_convert.node.messages import level_byte
from rot_convert.node.messages import LEVEL_BYTES
from rot_convert.pipeline.counts import Counts
from rot_convert.pipeline.status import rejection_fields
from rot_convert.pipeline.status import singularity_fields
from rot_convert.pipeline.status import StatusFields
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import Header
from std_msgs.msg import MultiArrayDimension
from std_msgs.msg import MultiArrayLayout

__all__ = ['level_byte', 'QuaternionMsg']


def quaternion_from_msg(q: Any) -> tuple:
    """Return a geometry_msgs Quaternion (x, y, z, w) as a core tuple (w, x, y, z)."""
    return quaternion_from_xyzw((q.x, q.y, q.z, q.w))


def positive_zeros(values: Sequence[float]) -> List[float]:
    """Return ``values`` with ``-0.0`` as ``0.0``: the node never publishes a negative zero."""
    return [float(v) + 0.0 for v in values]


def quaternion_to_msg(q: Sequence[float]) -> QuaternionMsg:
    """Return a core quaternion (w, x, y, z) as a geometry_msgs Quaternion (x, y, z, w)."""
    x, y, z, w = positive_zeros(xyzw_from_quaternion(q))
    return QuaternionMsg(x=x, y=y, z=z, w=w)


def imu_has_orientation(msg: Any) -> bool:
    """Return False when an Imu message says it has no orientation (REP 145)."""
    return msg.orientation_covariance[0] != -1.0


def matrix_from_multiarray(msg: Float64MultiArray) -> tuple:
    """Return the 9 row-major values after ``layout.data_offset`` as three rows."""
    return matrix_from_row_major(msg.data, msg.layout.data_offset)


class InputSpec(NamedTuple):
    """How one ``input_type`` is read from a message object."""

    name: str
    type_name: str
    kind: str
    extract: Callable[[Any], Any]
    has_header: bool

    @property
    def msg_type(self) -> type:
        """Return the message class."""
        return TABLE[self.name].msg_type


_EXTRACT = {
    'quaternion': lambda m: quaternion_from_msg(m.quaternion),
    'imu': lambda m: quaternion_from_msg(m.orientation),
    'pose': lambda m: quaternion_from_msg(m.pose.orientation),
    'pose_with_covariance': lambda m: quaternion_from_msg(m.pose.pose.orientation),
    'odometry': lambda m: quaternion_from_msg(m.pose.pose.orientation),
    'transform': lambda m: quaternion_from_msg(m.transform.rotation),
    'euler': lambda m: (m.vector.x, m.vector.y, m.vector.z),
    'axis_angle': lambda m: (m.vector.x, m.vector.y, m.vector.z),
    'matrix': matrix_from_multiarray,
}

INPUTS = {name: InputSpec(name, TABLE[name].type_name, TABLE[name].kind, _EXTRACT[name],
                          TABLE[name].has_header) for name in SINGLE_INPUT_TYPES}

#: The input types read one orientation per message.
INPUT_TYPES = tuple(INPUTS)


def convert_message(msg: Any, input_type: str,
                    options: StreamOptions = DEFAULT_OPTIONS) -> Conversion:
    """Convert the orientation carried by one message of ``input_type``, as a stream of one."""
    spec = INPUTS[input_type]
    return OrientationStream(spec.kind).convert(spec.extract(msg), options)


def quaternion_stamped(header: Header, q: Sequence[float]) -> QuaternionStamped:
    """Build a ``~/quaternion`` message from a core quaternion (w, x, y, z)."""
    return QuaternionStamped(header=header, quaternion=quaternion_to_msg(q))


def vector3_stamped(header: Header, v: Sequence[float]) -> Vector3Stamped:
    """Build a Vector3Stamped from three floats (a zero positive)."""
    x, y, z = positive_zeros(v)
    return Vector3Stamped(header=header, vector=Vector3(x=x, y=y, z=z))


def matrix_multiarray(rows: Sequence[Sequence[float]]) -> Float64MultiArray:
    """Build the ``~/matrix`` message: 9 values, row-major, layout 3x3."""
    r0, r1, r2 = rows
    return Float64MultiArray(
        layout=MultiArrayLayout(dim=[MultiArrayDimension(label='rows', size=3, stride=9),
                                     MultiArrayDimension(label='cols', size=3, stride=3)],
                                data_offset=0),
        data=positive_zeros((*r0, *r1, *r2)))


def status_msg(name: str, hardware_id: str, fields: StatusFields) -> DiagnosticStatus:
    """Wrap the fields of a status in a DiagnosticStatus."""
    return DiagnosticStatus(
        level=LEVEL_BYTES[fields.level], name=name, message=fields.message,
        hardware_id=hardware_id,
        values=[KeyValue(key=key, value=value) for key, value in fields.values])


def singularity_status(name: str, hardware_id: str, report: SingularityReport,
                       input_type: str) -> DiagnosticStatus:
    """Build the ``~/singularity`` status of a conversion whose report is not OK."""
    return status_msg(name, hardware_id, singularity_fields(report, input_type))


def rejected_status(name: str, hardware_id: str, error: RotationError,
                    input_type: str) -> DiagnosticStatus:
    """Build the ERROR ``~/singularity`` status of an input the core rejected."""
    return status_msg(name, hardware_id, rejection_fields(error, input_type))


def diagnostic_array(header: Header, status: DiagnosticStatus) -> DiagnosticArray:
    """Wrap one status in a DiagnosticArray with the given header."""
    return DiagnosticArray(header=header, status=[status])


class TypedReference:
    """
    What the converter publishes for one message object of ``input_type``, built typed.

    :meth:`publications` returns ``(topic, message)`` pairs with the node written
    ``<node>``, in the node's order; :attr:`counts` counts as the node does.
    """

    def __init__(self, input_type: str) -> None:
        self.input_type = input_type
        self.spec = INPUTS[input_type]
        self.stream = OrientationStream(self.spec.kind)
        self.counts = Counts()

    def publications(self, msg: Any, settings: Any,
                     now: Tuple[int, int] = (0, 0)) -> List[Tuple[str, Any]]:
        """Convert ``msg`` with the node's ``settings``; return what the node publishes."""
        name = '<node>: singularity'
        spec = self.spec
        self.counts.received += 1
        if self.input_type == 'imu' and not imu_has_orientation(msg):
            self.counts.skipped_no_orientation += 1
            return []
        if spec.has_header:
            header = msg.header
        else:
            header = Header(frame_id=settings.frame_id)
            header.stamp.sec, header.stamp.nanosec = now
        value = None
        try:
            value = spec.extract(msg)
            conversion = self.stream.convert(value, settings.stream)
        except RotationError as error:
            if spec.kind == 'quaternion':
                error = in_ros_order(error, value)
            self.counts.reject(error.reason)
            return [('<node>/singularity', diagnostic_array(header, rejected_status(
                name, header.frame_id, error, self.input_type)))]
        report = conversion.report
        self.counts.record(report)
        outputs = settings.outputs
        found = []
        if 'quaternion' in outputs:
            found.append(('<node>/quaternion', quaternion_stamped(header, conversion.quaternion)))
        if 'euler' in outputs:
            found.append(('<node>/euler', vector3_stamped(
                header, euler_in_unit(conversion.euler, settings.stream.angle_unit))))
        if 'axis_angle' in outputs:
            found.append(('<node>/axis_angle', vector3_stamped(
                header, conversion.rotation_vector)))
        if 'matrix' in outputs:
            found.append(('<node>/matrix', matrix_multiarray(conversion.matrix)))
        if report.level != Level.OK:
            found.append(('<node>/singularity', diagnostic_array(header, singularity_status(
                name, header.frame_id, report, self.input_type))))
        return found


def _msg_type_of(type_name: str) -> type:
    """Return the message class of a ROS type name such as ``std_msgs/msg/Header``."""
    import importlib
    package, _, name = type_name.split('/')
    return getattr(importlib.import_module(package + '.msg'), name)
