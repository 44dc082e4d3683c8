"""
Test :mod:`rot_convert.cdr` against rclpy's own serializer, with no DDS.

Readers: every single-message input type, serialized by ``rclpy.serialization`` with random
orientations (NaN and infinities included), frame_ids of 0 to 300 characters (non-ASCII
included) and stamps at their extremes, reads back exactly; what is read is written back
(the input's header into the outputs) as rclpy would, except in padding
(rclpy leaves padding bytes uninitialised; ours are 0); the writers alone are tested in
``test_write.py``. Fuzz: random, truncated and bit-flipped payloads give a reading, None
(another encoding) or :class:`MalformedMessage` (matrix input: also a ``shape``
RotationError), never another exception; and a reading agrees with what rclpy makes of the
same bytes.
"""

import math
from pathlib import Path
import struct
import subprocess
import sys
from typing import Any, Callable, Iterable, List, Tuple

from geometry_msgs.msg import PoseStamped
from geometry_msgs.msg import PoseWithCovarianceStamped
from geometry_msgs.msg import QuaternionStamped
from geometry_msgs.msg import TransformStamped
from geometry_msgs.msg import Vector3Stamped
from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
from nav_msgs.msg import Odometry
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert import cdr
from rot_convert.core.errors import RotationError
from rot_convert.node.reencode import deserialize
from rot_convert.node.reencode import reencode
from sensor_msgs.msg import Imu
from std_msgs.msg import Float64MultiArray
from std_msgs.msg import MultiArrayDimension
from support import typed as messages

ROOT = Path(__file__).resolve().parents[2]

SETTINGS = settings(max_examples=150, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

INT32 = (-2 ** 31, 2 ** 31 - 1)
UINT32_MAX = 2 ** 32 - 1

secs = st.one_of(st.sampled_from((INT32[0], INT32[1], 0, -1, 1)), st.integers(*INT32))
nanosecs = st.one_of(st.sampled_from((0, UINT32_MAX, 999_999_999, 1_000_000_000)),
                     st.integers(0, UINT32_MAX))
#: Any text rclpy can carry in a string: no NUL (it ends a C string), no lone surrogates.
texts = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
                max_size=300)
frame_ids = st.one_of(texts, st.sampled_from(('', 'a', 'map', 'base_link', 'x' * 300,
                                              '\u00fcber_\u6846\U0001f600')))
any_floats = st.floats(allow_nan=True, allow_infinity=True)


@st.composite
def unit_quaternions(draw: Callable) -> Tuple[float, float, float, float]:
    """Return a random rotation as a unit quaternion x, y, z, w."""
    q = [draw(st.floats(-1.0, 1.0)) for _ in range(4)]
    norm = math.sqrt(sum(v * v for v in q))
    if norm < 1e-3:
        return (0.0, 0.0, 0.0, 1.0)
    return tuple(v / norm for v in q)


quaternions = st.one_of(unit_quaternions(), st.tuples(*[any_floats] * 4))
vectors = st.tuples(*[any_floats] * 3)


def bits(values: Iterable[float]) -> bytes:
    """Return the IEEE bits of doubles, so that NaN, -0.0 and inf compare exactly."""
    values = tuple(values)
    return struct.pack('<%dd' % len(values), *values)


def positive(values: Iterable[float]) -> Tuple[float, ...]:
    """Return ``values`` with every ``-0.0`` made ``0.0``, as the writers write them."""
    return tuple(v + 0.0 for v in values)


def header_of(sec: int, nanosec: int, frame_id: str) -> bytes:
    """Return the serialized Header of these fields, written out here from the CDR rules."""
    text = frame_id.encode('utf-8')
    return struct.pack('<iII', sec, nanosec, len(text) + 1) + text + b'\x00'


def set_header(msg: Any, sec: int, nanosec: int, frame_id: str) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = sec, nanosec
    msg.header.frame_id = frame_id


def set_quaternion(target: Any, q: Tuple[float, ...]) -> None:
    target.x, target.y, target.z, target.w = q


# --- the stamped input types ---------------------------------------------------------------

def make_quaternion(q: tuple, child: str, extra: float) -> QuaternionStamped:
    msg = QuaternionStamped()
    set_quaternion(msg.quaternion, q)
    return msg


def make_imu(q: tuple, child: str, extra: float) -> Imu:
    msg = Imu()
    set_quaternion(msg.orientation, q)
    msg.orientation_covariance[0] = extra
    msg.orientation_covariance[8] = 3.0
    msg.angular_velocity.z = extra
    msg.linear_acceleration_covariance[8] = -7.0
    return msg


def make_pose(q: tuple, child: str, extra: float) -> PoseStamped:
    msg = PoseStamped()
    msg.pose.position.x, msg.pose.position.z = extra, -1.5
    set_quaternion(msg.pose.orientation, q)
    return msg


def make_pose_with_covariance(q: tuple, child: str, extra: float) -> PoseWithCovarianceStamped:
    msg = PoseWithCovarianceStamped()
    msg.pose.pose.position.y = extra
    set_quaternion(msg.pose.pose.orientation, q)
    msg.pose.covariance[35] = 2.5
    return msg


def make_odometry(q: tuple, child: str, extra: float) -> Odometry:
    msg = Odometry()
    msg.child_frame_id = child
    msg.pose.pose.position.x = extra
    set_quaternion(msg.pose.pose.orientation, q)
    msg.twist.twist.angular.z = 4.0
    msg.twist.covariance[35] = extra
    return msg


def make_transform(q: tuple, child: str, extra: float) -> TransformStamped:
    msg = TransformStamped()
    msg.child_frame_id = child
    msg.transform.translation.x = extra
    set_quaternion(msg.transform.rotation, q)
    return msg


def make_vector(v: tuple, child: str, extra: float) -> Vector3Stamped:
    msg = Vector3Stamped()
    msg.vector.x, msg.vector.y, msg.vector.z = v
    return msg


#: input_type: (message builder, values strategy).
STAMPED = {
    'quaternion': (make_quaternion, quaternions),
    'imu': (make_imu, quaternions),
    'pose': (make_pose, quaternions),
    'pose_with_covariance': (make_pose_with_covariance, quaternions),
    'odometry': (make_odometry, quaternions),
    'transform': (make_transform, quaternions),
    'euler': (make_vector, vectors),
    'axis_angle': (make_vector, vectors),
}


def test_readers_cover_every_single_message_input() -> None:
    assert set(cdr.READERS) == set(messages.INPUT_TYPES)
    assert set(STAMPED) | {'matrix'} == set(messages.INPUT_TYPES)


@pytest.mark.parametrize('input_type', sorted(STAMPED))
@SETTINGS
@given(data=st.data(), sec=secs, nanosec=nanosecs, frame_id=frame_ids,
       child=frame_ids, extra=st.one_of(st.just(-1.0), any_floats))
def test_stamped_reader_reads_rclpy_bytes_exactly(
        input_type: str, data: Any, sec: int, nanosec: int, frame_id: str, child: str,
        extra: float) -> None:
    make, values = STAMPED[input_type]
    value = data.draw(values)
    msg = make(value, child, extra)
    set_header(msg, sec, nanosec, frame_id)
    reading = cdr.READERS[input_type](serialize_message(msg))
    assert reading.header == header_of(sec, nanosec, frame_id)
    assert reading.frame_id == frame_id
    assert reading.stamp == (sec, nanosec)
    assert bits(reading.values) == bits(value)
    if input_type == 'imu':
        assert bits([reading.covariance0]) == bits([extra])
    else:
        assert reading.covariance0 is None
    # The values are what the typed path takes out of the same message.
    expected = messages.INPUTS[input_type].extract(msg)
    if messages.INPUTS[input_type].kind == 'quaternion':   # core order w, x, y, z
        expected = expected[1:] + expected[:1]
    assert bits(reading.values) == bits(expected)


@pytest.mark.parametrize('input_type', sorted(STAMPED))
def test_readers_take_any_bytes_like(input_type: str) -> None:
    make, _ = STAMPED[input_type]
    msg = make((0.5, 0.5, 0.5) + ((0.5,) if input_type not in ('euler', 'axis_angle') else ()),
               'child', 0.25)
    set_header(msg, 3, 4, 'frame')
    data = serialize_message(msg)
    read = cdr.READERS[input_type]
    assert read(bytearray(data)) == read(memoryview(data)) == read(data)


# --- matrix input ---------------------------------------------------------------------------

@SETTINGS
@given(values=st.lists(any_floats, max_size=20), offset=st.integers(0, 12),
       labels=st.lists(texts, max_size=3), size=st.integers(0, UINT32_MAX))
def test_matrix_reader_matches_typed_path(values: List[float], offset: int,
                                          labels: List[str], size: int) -> None:
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=label, size=size, stride=7)
                      for label in labels]
    msg.layout.data_offset = offset
    msg.data = values
    data = serialize_message(msg)
    try:
        expected = messages.matrix_from_multiarray(msg)
    except RotationError as error:
        with pytest.raises(RotationError) as raised:
            cdr.read_float64_multiarray(data)
        assert not isinstance(raised.value, cdr.MalformedMessage)
        assert raised.value.reason == 'shape'
        assert str(raised.value) == str(error)
        return
    reading = cdr.read_float64_multiarray(data)
    assert reading.header is None and reading.frame_id == '' and reading.covariance0 is None
    assert bits(reading.values) == bits(v for row in expected for v in row)


# --- readers and writers together ----------------------------------------------------------

def same_but_padding(ours: bytes, theirs: bytes, padding: Iterable[int]) -> None:
    """Assert equal bytes everywhere but at ``padding``, where ours are 0."""
    padding = set(padding)
    assert len(ours) == len(theirs)
    for index, (a, b) in enumerate(zip(ours, theirs)):
        if index in padding:
            assert a == 0, index
        else:
            assert a == b, index


def stamped_padding(header: bytes) -> range:
    """Return the padding positions between a header and the doubles after it."""
    start = 4 + len(header)
    return range(start, start + (-len(header)) % 8)


@SETTINGS
@given(input_type=st.sampled_from(sorted(STAMPED)), sec=secs, nanosec=nanosecs,
       frame_id=frame_ids, q=quaternions)
def test_outputs_copy_the_input_header(input_type: str, sec: int, nanosec: int,
                                       frame_id: str, q: tuple) -> None:
    make, _ = STAMPED[input_type]
    msg = make(q[:3] if input_type in ('euler', 'axis_angle') else q, 'c', 0.0)
    set_header(msg, sec, nanosec, frame_id)
    reading = cdr.READERS[input_type](serialize_message(msg))
    out = deserialize_message(
        cdr.quaternion_stamped(cdr.stamped_prefix(reading.header), q), QuaternionStamped)
    assert out.header == msg.header


# --- other encodings and the typed path ----------------------------------------------------

def big_endian_quaternion(sec: int, nanosec: int, frame_id: bytes, q: tuple) -> bytes:
    """Return a QuaternionStamped in big-endian plain CDR, written by hand."""
    body = struct.pack('>iII', sec, nanosec, len(frame_id) + 1) + frame_id + b'\x00'
    body += b'\x00' * (-len(body) % 8)
    return b'\x00\x00\x00\x00' + body + struct.pack('>4d', *q)


def test_big_endian_goes_to_the_typed_path() -> None:
    data = big_endian_quaternion(-7, 9, b'map', (0.1, 0.2, 0.3, 0.4))
    assert cdr.read_quaternion_stamped(data) is None
    msg = deserialize(data, QuaternionStamped)
    assert msg.header.frame_id == 'map' and msg.quaternion.w == 0.4
    reading = cdr.read_quaternion_stamped(reencode(data, QuaternionStamped))
    assert reading.values == (0.1, 0.2, 0.3, 0.4)
    assert reading.header == header_of(-7, 9, 'map')


@pytest.mark.parametrize('input_type', sorted(cdr.READERS))
def test_other_encapsulations_return_none(input_type: str) -> None:
    for head in (b'\x00\x00\x00\x00', b'\x00\x03\x00\x00', b'\x00\x07\x00\x00', b'\x01\x01'):
        assert cdr.READERS[input_type](head + b'\x00' * 40) is None


def test_typed_path_reports_unreadable_bytes_as_malformed() -> None:
    with pytest.raises(cdr.MalformedMessage) as raised:
        deserialize(b'\x00\x00\x00\x00\x00\x00', QuaternionStamped)
    assert raised.value.reason == 'malformed'
    with pytest.raises(cdr.MalformedMessage):
        reencode(b'\x00\x00\x00\x00\x00\x00', QuaternionStamped)


# --- malformed payloads ----------------------------------------------------------------------

def quaternion_bytes(frame: bytes, length: int = -1, tail: int = 32) -> bytes:
    body = struct.pack('<iII', 1, 2, len(frame) if length < 0 else length) + frame
    body += b'\x00' * (-len(body) % 8)
    return cdr.ENCAPSULATION + body + bytes(tail)


@pytest.mark.parametrize('data, words', [
    (b'', 'shorter'),
    (b'\x00\x01\x00', 'shorter'),
    (b'\x00\x01\x00\x00' + bytes(8), 'shorter'),
    (quaternion_bytes(b'', 0), 'length 0'),
    (quaternion_bytes(b'abcd'), 'not ended by NUL'),
    (quaternion_bytes(b'abc\x00', 0xFFFFFFFF), 'frame_id of 4294967295 bytes'),
    (quaternion_bytes(b'abc\x00', 100), 'frame_id of 100 bytes'),
    (quaternion_bytes(b'abc\x00', tail=31), 'shorter'),
])
def test_malformed_quaternion_has_a_clear_message(data: bytes, words: str) -> None:
    with pytest.raises(cdr.MalformedMessage) as raised:
        cdr.read_quaternion_stamped(data)
    assert words in str(raised.value)
    assert 'QuaternionStamped' in str(raised.value)
    assert isinstance(raised.value, ValueError) and raised.value.reason == 'malformed'


def test_nul_inside_a_string_ends_it_as_for_rclpy() -> None:
    data = quaternion_bytes(b'a\x00c\x00')
    assert cdr.read_quaternion_stamped(data).frame_id == 'a' == deserialize_message(
        data, QuaternionStamped).header.frame_id


def test_trailing_bytes_are_ignored_as_by_rclpy() -> None:
    data = quaternion_bytes(b'map\x00', tail=40)
    assert cdr.read_quaternion_stamped(data).values == (0.0,) * 4


def test_matrix_with_impossible_dims_is_malformed() -> None:
    data = cdr.ENCAPSULATION + struct.pack('<I', 0xFFFFFFFF) + bytes(64)
    with pytest.raises(cdr.MalformedMessage, match='dims'):
        cdr.read_float64_multiarray(data)


#: input_type: the message class, for the differential fuzz against rclpy.
TYPES = {
    'quaternion': QuaternionStamped, 'imu': Imu, 'pose': PoseStamped,
    'pose_with_covariance': PoseWithCovarianceStamped, 'odometry': Odometry,
    'transform': TransformStamped, 'euler': Vector3Stamped, 'axis_angle': Vector3Stamped,
    'matrix': Float64MultiArray,
}


def typed_values(input_type: str, msg: Any) -> tuple:
    """Return what the raw reader must give for a typed message (ROS order)."""
    value = messages.INPUTS[input_type].extract(msg)
    kind = messages.INPUTS[input_type].kind
    if kind == 'quaternion':
        return value[1:] + value[:1]
    if kind == 'matrix':
        return tuple(v for row in value for v in row)
    return tuple(value)


def check_payload(input_type: str, data: bytes) -> None:
    """
    Read ``data``: a reading, None or MalformedMessage only; agree with rclpy.

    A reading must be what rclpy reads from the same bytes. Where rclpy reads bytes that we
    call malformed, the reason must be one we are stricter about than rclpy.
    """
    read = cdr.READERS[input_type]
    try:
        reading = read(data)
    except cdr.MalformedMessage as error:
        try:
            deserialize_message(data, TYPES[input_type])
        except RuntimeError:
            return
        # rclpy reads these too: Fast CDR takes a string of length 0 or without its NUL,
        # and rosidl's type support reads a sequence longer than the buffer as empty (it
        # prints 'sequence size exceeds remaining buffer') and reads on from the wrong offset.
        assert any(words in str(error) for words in (
            'length 0', 'not ended by NUL', 'dims in a', 'values in a')), str(error)
        return
    except RotationError as error:
        assert input_type == 'matrix' and error.reason == 'shape'
        return
    if reading is None:
        assert data[:2] != cdr.CDR_LE
        return
    msg = deserialize_message(data, TYPES[input_type])
    assert bits(reading.values) == bits(typed_values(input_type, msg))
    if reading.header is not None:
        assert reading.frame_id == msg.header.frame_id
        assert reading.stamp == (msg.header.stamp.sec, msg.header.stamp.nanosec)
    if input_type == 'imu':
        assert bits([reading.covariance0]) == bits([msg.orientation_covariance[0]])


def valid_payload(input_type: str, frame_id: str = 'base_link', child: str = 'odom') -> bytes:
    if input_type == 'matrix':
        msg = Float64MultiArray()
        msg.layout.dim = [MultiArrayDimension(label='rows', size=3, stride=9)]
        msg.data = [float(i) for i in range(9)]
        return serialize_message(msg)
    make, _ = STAMPED[input_type]
    msg = make((0.1, 0.2, 0.3) + (() if input_type in ('euler', 'axis_angle') else (0.9,)),
               child, -1.0)
    set_header(msg, 5, 6, frame_id)
    return serialize_message(msg)


@pytest.mark.parametrize('input_type', sorted(cdr.READERS))
def test_every_truncation_is_malformed(input_type: str) -> None:
    data = valid_payload(input_type)
    check_payload(input_type, data)
    for end in range(len(data)):
        with pytest.raises(cdr.MalformedMessage):
            cdr.READERS[input_type](data[:end])


@pytest.mark.parametrize('input_type', sorted(cdr.READERS))
@settings(max_examples=300, deadline=None)
@given(data=st.data(), frame_id=st.sampled_from(('', 'a', 'abc', 'map_1234')))
def test_bit_flips_never_raise_anything_else(input_type: str, data: Any, frame_id: str) -> None:
    payload = bytearray(valid_payload(input_type, frame_id, frame_id[::-1]))
    for _ in range(data.draw(st.integers(1, 4))):
        bit = data.draw(st.integers(0, 8 * len(payload) - 1))
        payload[bit // 8] ^= 1 << (bit % 8)
    if data.draw(st.booleans()):      # a whole byte of a length field, to sizes near 0 and 2^32
        at = data.draw(st.integers(0, len(payload) - 1))
        payload[at] = data.draw(st.sampled_from((0, 1, 0x7F, 0xFF)))
    check_payload(input_type, bytes(payload))


@pytest.mark.parametrize('input_type', sorted(cdr.READERS))
@settings(max_examples=200, deadline=None)
@given(payload=st.one_of(
    st.binary(max_size=800),
    st.binary(max_size=800).map(lambda b: cdr.ENCAPSULATION + b),
    st.binary(max_size=800).map(lambda b: cdr.ENCAPSULATION + struct.pack(
        '<iII', 0, 0, len(b) % 9) + b)))
def test_random_bytes_never_raise_anything_else(input_type: str, payload: bytes) -> None:
    check_payload(input_type, payload)


def test_import_does_not_load_rclpy() -> None:
    code = ('import sys\nimport rot_convert.cdr\n'
            'assert not [m for m in sys.modules if m.split(".")[0] in '
            '("rclpy", "geometry_msgs", "std_msgs", "numpy")], sorted(sys.modules)\n')
    subprocess.run([sys.executable, '-c', code], check=True, timeout=60, cwd=str(ROOT))
