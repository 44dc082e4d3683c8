"""
Test :mod:`rot_convert.cdr.write`: every writer's bytes are rclpy's bytes of the same message.

Each writer is given random values (hypothesis: NaN, infinities, ``-0.0``, stamps at their
extremes, frame_ids of any text) and its bytes are held to
``rclpy.serialization.serialize_message`` of the message object built from the same values,
with ``-0.0`` made ``0.0``: the same length, the same bytes except in padding (rclpy leaves
padding uninitialised; the writers write 0 there), and the same fields when read back,
floats compared by their bits. No writer writes a negative zero, and the input's header
bytes are copied into the output as they are. ``cdr/`` imports no ROS; the message classes
are only needed here, so a run without them skips this file.
"""

from array import array
import math
import struct
from typing import Any, Iterable, Iterator, List, Sequence, Tuple

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import numpy as np
import pytest
from rot_convert.cdr import read_pose_array
from rot_convert.cdr import write
from rot_convert.cdr.whole import whole_bytes

serialization = pytest.importorskip('rclpy.serialization')
diagnostic_msgs = pytest.importorskip('diagnostic_msgs.msg')
geometry_msgs = pytest.importorskip('geometry_msgs.msg')
sensor_msgs = pytest.importorskip('sensor_msgs.msg')
nav_msgs = pytest.importorskip('nav_msgs.msg')
std_msgs = pytest.importorskip('std_msgs.msg')

SETTINGS = settings(max_examples=120, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

INT32 = (-2 ** 31, 2 ** 31 - 1)
UINT32_MAX = 2 ** 32 - 1

secs = st.one_of(st.sampled_from((INT32[0], INT32[1], 0, -1)), st.integers(*INT32))
nanosecs = st.one_of(st.sampled_from((0, UINT32_MAX, 999_999_999)), st.integers(0, UINT32_MAX))
#: Any text a ROS string carries: no NUL, no lone surrogates.
texts = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
                max_size=40)
frame_ids = st.one_of(texts, st.sampled_from(('', 'a', 'base_link', '\u00fcber_\u6846')))
#: Every float, with the zeros of both signs drawn often.
floats = st.one_of(st.sampled_from((-0.0, 0.0, math.inf, -math.inf, math.nan)),
                   st.floats(allow_nan=True, allow_infinity=True))


def positive(values: Iterable[float]) -> List[float]:
    """Return ``values`` with ``-0.0`` made ``0.0``: what the writers write."""
    return [v + 0.0 for v in values]


def fields_of(value: Any, path: str = '') -> Iterator[Tuple[str, Any]]:
    """Yield every leaf field of a message as (path, value), a float as its IEEE bits."""
    if hasattr(value, 'get_fields_and_field_types'):
        for name in value.get_fields_and_field_types():
            yield from fields_of(getattr(value, name), f'{path}.{name}')
    elif isinstance(value, (list, tuple, array, np.ndarray)):
        for index, item in enumerate(value):
            yield from fields_of(item, f'{path}[{index}]')
    elif isinstance(value, (float, np.floating)):
        yield path, struct.pack('<d', float(value))
    else:
        yield path, value


def floats_of(msg: Any) -> List[float]:
    """Return every float field of a message, in message order."""
    return [struct.unpack('<d', v)[0] for _, v in fields_of(msg) if isinstance(v, bytes)
            and len(v) == 8]


def assert_rclpy_bytes(ours: bytes, expected: Any, empty_sequence: bool = False,
                       copied: bytes = b'') -> None:
    """
    Assert ``ours`` is rclpy's serialization of ``expected`` but for zeroed padding.

    ``copied`` are input bytes the writer copied to the start of ``ours``, padding as
    the input had it.

    With ``empty_sequence`` the message ends in an empty sequence of doubles, which rclpy
    aligns to 8 all the same while the writers end after the count (no element, nothing to
    align; the bytes rosbags writes): rclpy's trailing padding is left out.
    """
    theirs = serialization.serialize_message(expected)
    assert ours[:4] == write.ENCAPSULATION == theirs[:4]
    if empty_sequence:
        assert len(theirs) - len(ours) == -(len(ours) - 4) % 8
        theirs = theirs[:len(ours)]
    assert len(ours) == len(theirs)
    differ = [i for i, (a, b) in enumerate(zip(ours, theirs)) if a != b]
    assert all(ours[i] == 0 or ours[i:i + 1] == copied[i:i + 1] for i in differ), differ
    got = serialization.deserialize_message(ours, type(expected))
    assert list(fields_of(got)) == list(fields_of(expected))
    assert not [v for v in floats_of(got) if v == 0.0 and math.copysign(1.0, v) < 0]


def typed_header(sec: int, nanosec: int, frame_id: str) -> Any:
    header = std_msgs.Header(frame_id=frame_id)
    header.stamp.sec, header.stamp.nanosec = sec, nanosec
    return header


def serialized_header(header: Any) -> bytes:
    """Return a Header's bytes as rclpy writes them: what a reader hands the writers."""
    return serialization.serialize_message(header)[4:]


def set_xyzw(target: Any, values: Sequence[float]) -> None:
    target.x, target.y, target.z, target.w = positive(values)


def set_xyz(target: Any, values: Sequence[float]) -> None:
    target.x, target.y, target.z = positive(values)


# --- headers --------------------------------------------------------------------------------

@SETTINGS
@given(sec=secs, nanosec=nanosecs, frame_id=frame_ids, other=frame_ids)
def test_headers_are_rclpy_headers(sec: int, nanosec: int, frame_id: str, other: str) -> None:
    header = write.header_bytes(sec, nanosec, frame_id)
    assert header == serialized_header(typed_header(sec, nanosec, frame_id))
    renamed = write.with_frame_id(header, other.encode('utf-8'))
    assert renamed == serialized_header(typed_header(sec, nanosec, other))


def test_the_empty_header_is_stamp_zero_and_no_frame() -> None:
    assert write.EMPTY_HEADER == serialized_header(std_msgs.Header())


@pytest.mark.parametrize('sec, nanosec', [(INT32[1] + 1, 0), (INT32[0] - 1, 0), (0, -1),
                                          (0, UINT32_MAX + 1)])
def test_a_stamp_out_of_range_is_refused(sec: int, nanosec: int) -> None:
    with pytest.raises(struct.error):
        write.header_bytes(sec, nanosec, 'f')


# --- the stamped outputs --------------------------------------------------------------------

@SETTINGS
@given(sec=secs, nanosec=nanosecs, frame_id=frame_ids, q=st.tuples(*[floats] * 4),
       v=st.tuples(*[floats] * 3))
def test_stamped_outputs_are_rclpy_bytes_with_the_header_as_given(
        sec: int, nanosec: int, frame_id: str, q: tuple, v: tuple) -> None:
    header_msg = typed_header(sec, nanosec, frame_id)
    header = serialized_header(header_msg)
    prefix = write.stamped_prefix(header)
    assert prefix[4:4 + len(header)] == header
    assert len(prefix) % 8 == 4                         # the doubles are 8-aligned

    ours = write.quaternion_stamped(prefix, q)
    assert ours.startswith(write.ENCAPSULATION + header)
    expected = geometry_msgs.QuaternionStamped(header=header_msg)
    set_xyzw(expected.quaternion, q)
    assert_rclpy_bytes(ours, expected)
    # The node's writer takes the core's order (w, x, y, z): the same bytes.
    x, y, z, w = q
    assert write.quaternion_stamped_wxyz(prefix, (w, x, y, z)) == ours

    ours = write.vector3_stamped(prefix, v)
    assert ours.startswith(write.ENCAPSULATION + header)
    expected = geometry_msgs.Vector3Stamped(header=header_msg)
    set_xyz(expected.vector, v)
    assert_rclpy_bytes(ours, expected)


# --- the arrays -----------------------------------------------------------------------------

def multiarray(rows: int, data: Sequence[float]) -> Any:
    """Return the Float64MultiArray of ``rows`` rows of 3, as the converter lays it out."""
    msg = std_msgs.Float64MultiArray(data=positive(data))
    msg.layout.dim = [std_msgs.MultiArrayDimension(label='rows', size=rows, stride=3 * rows),
                      std_msgs.MultiArrayDimension(label='cols', size=3, stride=3)]
    return msg


@SETTINGS
@given(values=st.lists(floats, min_size=9, max_size=9))
def test_the_matrix_is_rclpy_bytes(values: list) -> None:
    ours = write.matrix_3x3((values[0:3], values[3:6], values[6:9]))
    assert_rclpy_bytes(ours, multiarray(3, values))


@SETTINGS
@given(rows=st.integers(0, 12), data=st.data())
def test_n_by_3_arrays_are_rclpy_bytes(rows: int, data: Any) -> None:
    values = data.draw(st.lists(floats, min_size=3 * rows, max_size=3 * rows))
    ours = write.multiarray_n_by_3(np.array(values, dtype=float).reshape(rows, 3))
    assert_rclpy_bytes(ours, multiarray(rows, values), empty_sequence=rows == 0)


def pose_array(header: Any, poses: Sequence[Sequence[float]]) -> Any:
    """Return a PoseArray of (position x, y, z, orientation x, y, z, w) rows."""
    msg = geometry_msgs.PoseArray(header=header)
    for row in poses:
        pose = geometry_msgs.Pose()
        set_xyz(pose.position, row[0:3])
        set_xyzw(pose.orientation, row[3:7])
        msg.poses.append(pose)
    return msg


@SETTINGS
@given(sec=secs, nanosec=nanosecs, frame_id=frame_ids, count=st.integers(0, 6), data=st.data())
def test_pose_arrays_are_rclpy_bytes_with_the_positions_as_given(
        sec: int, nanosec: int, frame_id: str, count: int, data: Any) -> None:
    header_msg = typed_header(sec, nanosec, frame_id)
    poses = [data.draw(st.lists(st.floats(-1e6, 1e6), min_size=7, max_size=7))
             for _ in range(count)]
    orientations = [data.draw(st.lists(floats, min_size=4, max_size=4)) for _ in range(count)]
    given_bytes = serialization.serialize_message(pose_array(header_msg, poses))
    view = read_pose_array(given_bytes)
    ours = write.pose_array_bytes(view, np.array(orientations, dtype=float).reshape(count, 4))
    assert ours.startswith(view.prefix) and given_bytes.startswith(view.prefix)
    expected = pose_array(header_msg, [p[0:3] + o for p, o in zip(poses, orientations)])
    assert_rclpy_bytes(ours, expected, copied=view.prefix)
    # The prefix written for a PoseArray of no input (a refusal): the input's but padding.
    prefix = write.pose_array_prefix(serialized_header(header_msg), count)
    assert len(prefix) == len(view.prefix)
    assert all(a in (0, b) for a, b in zip(prefix, view.prefix))


# --- diagnostics ----------------------------------------------------------------------------

statuses = st.lists(st.builds(
    write.Status, level=st.integers(0, 3), name=texts, message=texts, hardware_id=texts,
    values=st.lists(st.tuples(texts, texts), max_size=4)), max_size=5)


@SETTINGS
@given(sec=secs, nanosec=nanosecs, frame_id=frame_ids, found=statuses)
def test_diagnostic_arrays_are_rclpy_bytes(sec: int, nanosec: int, frame_id: str,
                                           found: List[write.Status]) -> None:
    header_msg = typed_header(sec, nanosec, frame_id)
    ours = write.diagnostic_array(serialized_header(header_msg), found)
    expected = diagnostic_msgs.DiagnosticArray(header=header_msg, status=[
        diagnostic_msgs.DiagnosticStatus(
            level=bytes((s.level,)), name=s.name, message=s.message,
            hardware_id=s.hardware_id,
            values=[diagnostic_msgs.KeyValue(key=k, value=v) for k, v in s.values])
        for s in found])
    assert ours.startswith(write.ENCAPSULATION + serialized_header(header_msg))
    assert_rclpy_bytes(ours, expected)


# --- no negative zero -----------------------------------------------------------------------

def test_no_writer_writes_a_negative_zero() -> None:
    z = -0.0
    header = write.header_bytes(1, 2, 'imu_link')
    prefix = write.stamped_prefix(header)
    view = read_pose_array(serialization.serialize_message(
        pose_array(std_msgs.Header(), [[z] * 7] * 2)))
    outputs = [
        (write.quaternion_stamped(prefix, (z, z, z, -1.0)), geometry_msgs.QuaternionStamped),
        (write.quaternion_stamped_wxyz(prefix, (-1.0, z, z, z)),
         geometry_msgs.QuaternionStamped),
        (write.vector3_stamped(prefix, (z, z, z)), geometry_msgs.Vector3Stamped),
        (whole_bytes(header, None, (z, z, z, 1.0) + (z,) * 33), sensor_msgs.Imu),
        (whole_bytes(header, b'base_link', (z,) * 85), nav_msgs.Odometry),
        (write.matrix_3x3(((z, z, z),) * 3), std_msgs.Float64MultiArray),
        (write.multiarray_n_by_3(np.full((2, 3), z)), std_msgs.Float64MultiArray),
        (write.pose_array_bytes(view, np.full((2, 4), z)), geometry_msgs.PoseArray),
    ]
    for ours, msg_type in outputs:
        values = floats_of(serialization.deserialize_message(ours, msg_type))
        assert values and all(math.copysign(1.0, v) > 0 for v in values if v == 0), msg_type
        assert struct.pack('<d', -0.0) not in ours[len(prefix):], msg_type
