"""
Helpers of the raw-CDR path tests: input messages of every type, orientations, exact values.

* :func:`make_message`: a message of an ``input_type`` carrying given values and header;
* :data:`VALUES`: hypothesis strategies of the values of each core kind (random rotations,
  every singular and bad class the core knows);
* :func:`exact`: a message as nested tuples in which floats are their IEEE bits, so that
  ``-0.0`` and ``0.0`` differ and two messages compare exactly;
* :func:`published_values`: what a handler of the converter returns, deserialized through
  rclpy, as ``(topic, exact(message))`` pairs;
* :func:`valid_payload`, :func:`mutations`: serialized inputs and their damaged variants.
"""

import math
import random
import struct
from typing import Any, Iterator, List, Sequence, Tuple

from hypothesis import strategies as st

INT32 = (-2 ** 31, 2 ** 31 - 1)
UINT32_MAX = 2 ** 32 - 1

secs = st.one_of(st.sampled_from((INT32[0], INT32[1], 0, -1, 1)), st.integers(*INT32))
nanosecs = st.one_of(st.sampled_from((0, UINT32_MAX, 999_999_999, 1_000_000_000)),
                     st.integers(0, UINT32_MAX))
#: Text rclpy carries in a string: no NUL (it ends a C string), no lone surrogates.
frame_ids = st.one_of(
    st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
            max_size=300),
    st.sampled_from(('', 'a', 'map', 'x' * 300, '\u00fcber_\u6846\U0001f600' * 20)))

_S = math.sqrt(0.5)
_EDGE = (0.0, -0.0, 5e-324, 1e-300, 1e-12, 0.5, 1.0, -1.0, 1.0 + 2 ** -52, 2.0, 1e300,
         -1e308, math.pi, -math.pi, math.pi / 2, math.nan, math.inf, -math.inf)
_edge = st.sampled_from(_EDGE)
_unit = st.floats(-1.0, 1.0)


@st.composite
def _unit_quaternion(draw: Any) -> Tuple[float, float, float, float]:
    """Return a random unit quaternion x, y, z, w."""
    q = [draw(_unit) for _ in range(4)]
    norm = math.sqrt(sum(v * v for v in q))
    if norm < 1e-3:
        return (0.0, 0.0, 0.0, 1.0)
    return tuple(v / norm for v in q)


@st.composite
def _scaled_quaternion(draw: Any) -> Tuple[float, ...]:
    """Return a unit quaternion scaled: normalised, or too far from unit, or near zero."""
    factor = draw(st.sampled_from((1.0001, 0.9999, 1.05, 1.2, 0.5, 1e-13, 1e-300, 0.0, -1.0)))
    return tuple(v * factor for v in draw(_unit_quaternion()))


_near = math.pi / 2 - 1e-4
#: Quaternions x, y, z, w at the singular classes: gimbal lock of xyz, near it, angle near
#: pi (axis sign ambiguous) and near 0.
SINGULAR_QUATERNIONS = (
    (0.0, _S, 0.0, _S), (0.0, -_S, 0.0, _S), (0.0, math.sin(_near / 2), 0.0, math.cos(_near / 2)),
    (1.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1.0, 1e-9), (math.sin(1e-9), 0.0, 0.0, math.cos(1e-9)),
    (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, -1.0), (0.5, 0.5, 0.5, 0.5))

quaternions = st.one_of(
    _unit_quaternion(), _scaled_quaternion(), st.sampled_from(SINGULAR_QUATERNIONS),
    st.tuples(_edge, _edge, _edge, _edge), st.tuples(*[st.floats()] * 4))

_angle = st.floats(-4.0, 4.0)
vectors = st.one_of(
    st.tuples(_angle, _angle, _angle),
    st.sampled_from(((0.0, math.pi / 2, 0.0), (0.1, -math.pi / 2, 0.3), (math.pi, 0.0, 0.0),
                     (0.0, 0.0, math.pi - 1e-9), (1e-10, 0.0, 0.0), (0.0, 0.0, 0.0),
                     (90.0, 45.0, 180.0), (1e300, 0.0, 0.0))),
    st.tuples(_edge, _edge, _edge), st.tuples(*[st.floats()] * 3))


def _rotation_matrix(xyzw: Sequence[float]) -> List[float]:
    """Return the row-major matrix of a unit quaternion x, y, z, w."""
    x, y, z, w = xyzw
    return [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]


@st.composite
def _matrix(draw: Any) -> List[float]:
    """Return 9 values: a rotation, slightly or far off, a reflection, zero, or not finite."""
    values = _rotation_matrix(draw(_unit_quaternion()))
    kind = draw(st.sampled_from(('rotation', 'noise', 'far', 'reflection', 'zero', 'edge')))
    if kind == 'noise':
        values[draw(st.integers(0, 8))] += 1e-5
    elif kind == 'far':
        values[draw(st.integers(0, 8))] += 0.5
    elif kind == 'reflection':
        values[6:9] = [-v for v in values[6:9]]
    elif kind == 'zero':
        values = [0.0] * 9
    elif kind == 'edge':
        values[draw(st.integers(0, 8))] = draw(_edge)
    return values


#: (values, data_offset): 9 values after the offset, or another count (a ``shape`` error).
matrices = st.one_of(
    st.tuples(_matrix(), st.just(0)),
    st.tuples(_matrix().map(lambda v: [7.0, -1.0] + v), st.just(2)),
    st.tuples(st.lists(st.floats(), max_size=12).filter(lambda v: len(v) != 9),
              st.integers(0, 3)),
    st.tuples(_matrix(), st.integers(1, 12)))

#: Strategies of the values of each ``input_type``.
VALUES = {'quaternion': quaternions, 'imu': quaternions, 'pose': quaternions,
          'pose_with_covariance': quaternions, 'odometry': quaternions,
          'transform': quaternions, 'euler': vectors, 'axis_angle': vectors,
          'matrix': matrices}


def make_message(input_type: str, values: Any, sec: int = 0, nanosec: int = 0,
                 frame_id: str = '', child: str = 'child', covariance0: float = 0.0) -> Any:
    """Return a message of ``input_type`` carrying ``values`` (ROS order) and the header."""
    from rot_convert.cdr import INPUTS
    msg = INPUTS[input_type].msg_type()
    if input_type == 'matrix':
        data, offset = values
        msg.data = [float(v) for v in data]
        msg.layout.data_offset = offset
        return msg
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = frame_id
    if input_type in ('euler', 'axis_angle'):
        msg.vector.x, msg.vector.y, msg.vector.z = values
        return msg
    if input_type == 'magnetic_field':      # a vector, no orientation
        msg.magnetic_field.x, msg.magnetic_field.y, msg.magnetic_field.z = values
        return msg
    target = {
        'quaternion': lambda m: m.quaternion, 'imu': lambda m: m.orientation,
        'pose': lambda m: m.pose.orientation, 'transform': lambda m: m.transform.rotation,
        'pose_with_covariance': lambda m: m.pose.pose.orientation,
        'odometry': lambda m: m.pose.pose.orientation,
    }[input_type](msg)
    target.x, target.y, target.z, target.w = values
    if input_type == 'imu':
        msg.orientation_covariance[0] = covariance0
        msg.linear_acceleration_covariance[8] = -7.0
    elif input_type in ('odometry', 'transform'):
        msg.child_frame_id = child
    return msg


def exact(value: Any, name: str = '') -> Any:
    """
    Return a message (or field) as nested tuples; floats as their IEEE bits.

    With ``name`` (a node's fully qualified name), strings have it replaced by ``<node>``,
    so that the outputs of two nodes compare.
    """
    if hasattr(value, 'get_fields_and_field_types'):
        return tuple((field, exact(getattr(value, field), name))
                     for field in value.get_fields_and_field_types())
    if isinstance(value, float):
        return struct.pack('<d', value)
    if isinstance(value, str):
        return value.replace(name, '<node>') if name else value
    if isinstance(value, (bytes, int)):
        return value
    return tuple(exact(v, name) for v in value)     # lists, arrays, numpy arrays


def published_values(published: List[Tuple[Any, Any]], name: str = '') -> List[Tuple[str, Any]]:
    """
    Return a handler's publications as (topic, exact message), through rclpy's serializer.

    ``name``: the node's fully qualified name, written ``<node>`` in topics and strings.
    """
    from rclpy.serialization import deserialize_message
    from rclpy.serialization import serialize_message
    found = []
    for publisher, payload in published:
        data = payload if isinstance(payload, bytes) else serialize_message(payload)
        found.append((publisher.topic_name.replace(name, '<node>') if name else
                      publisher.topic_name,
                      exact(deserialize_message(data, publisher.msg_type), name)))
    return found


def valid_payload(input_type: str, frame_id: str = 'base_link') -> bytes:
    """Return a serialized message of ``input_type`` with a valid orientation (or field)."""
    from rclpy.serialization import serialize_message
    if input_type == 'matrix':
        values: Any = (_rotation_matrix((0.1, 0.2, 0.3, math.sqrt(1 - 0.14))), 0)
    elif input_type in ('euler', 'axis_angle', 'magnetic_field'):
        values = (0.1, 0.2, 0.3)
    else:
        values = (0.1, 0.2, 0.3, math.sqrt(1 - 0.14))
    return serialize_message(make_message(input_type, values, 5, 6, frame_id, 'odom'))


def mutations(payload: bytes, rng: random.Random) -> Iterator[bytes]:
    """Yield damaged variants of ``payload``: truncated, bit-flipped, length bytes, random."""
    yield payload[:rng.randrange(len(payload))]
    flipped = bytearray(payload)
    for _ in range(rng.randint(1, 4)):
        bit = rng.randrange(8 * len(flipped))
        flipped[bit // 8] ^= 1 << (bit % 8)
    yield bytes(flipped)
    lengths = bytearray(payload)
    lengths[rng.randrange(len(lengths))] = rng.choice((0, 1, 0x7F, 0xFF))
    yield bytes(lengths)
    yield b'\x00\x01\x00\x00' + rng.randbytes(rng.randrange(0, 200))
    yield rng.randbytes(rng.randrange(1, 100))


def big_endian_quaternion(sec: int, nanosec: int, frame_id: bytes, q: Sequence[float]) -> bytes:
    """Return a QuaternionStamped (x, y, z, w) in big-endian plain CDR, written by hand."""
    body = struct.pack('>iII', sec, nanosec, len(frame_id) + 1) + frame_id + b'\x00'
    body += b'\x00' * (-len(body) % 8)
    return b'\x00\x00\x00\x00' + body + struct.pack('>4d', *q)
