"""
Test the codec of the messages republished whole (rot_convert.cdr.whole) against rclpy.

For every layout, random headers, child frame ids and doubles (NaN, infinities and -0.0
included): :func:`whole_bytes` deserializes with rclpy to the same fields (zeros positive)
and equals rclpy's bytes but in padding; :func:`read_whole` of rclpy's bytes gives them back
bit for bit, and agrees with the orientation reader of the input table. Truncated bytes are
malformed; another encoding is None.
"""

import struct
from typing import Iterable

from hypothesis import given
from hypothesis import HealthCheck
from hypothesis import settings
from hypothesis import strategies as st
import pytest
from rclpy.serialization import deserialize_message
from rclpy.serialization import serialize_message
from rot_convert.cdr.inputs import INPUTS
from rot_convert.cdr.read import MalformedMessage
from rot_convert.cdr.whole import LAYOUTS
from rot_convert.cdr.whole import read_whole
from rot_convert.cdr.whole import whole_bytes
from rot_convert.cdr.whole import whole_prefix
from rot_convert.cdr.write import header_bytes
from support.whole_fields import typed_message
from support.whole_fields import values_of

SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])
texts = st.text(st.characters(blacklist_categories=('Cs',), blacklist_characters='\x00'),
                max_size=40)
any_floats = st.floats(allow_nan=True, allow_infinity=True)


def bits(values: Iterable[float]) -> bytes:
    values = tuple(values)
    return struct.pack(f'<{len(values)}d', *values)


@pytest.mark.parametrize('input_type', sorted(LAYOUTS))
@SETTINGS
@given(data=st.data(), sec=st.integers(-2 ** 31, 2 ** 31 - 1),
       nanosec=st.integers(0, 2 ** 32 - 1), frame_id=texts, child=texts)
def test_a_whole_message_reads_and_writes_as_rclpy(input_type: str, data: st.DataObject,
                                                   sec: int, nanosec: int, frame_id: str,
                                                   child: str) -> None:
    layout = LAYOUTS[input_type]
    values = tuple(data.draw(st.lists(any_floats, min_size=layout.count,
                                      max_size=layout.count)))
    child_id = child.encode('utf-8') if layout.child_frame else None
    header = header_bytes(sec, nanosec, frame_id)
    ours = whole_bytes(header, child_id, values)
    msg = deserialize_message(ours, INPUTS[input_type].msg_type)
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec, msg.header.frame_id) == (
        sec, nanosec, frame_id)
    if layout.child_frame:
        assert msg.child_frame_id == child
    assert bits(values_of(input_type, msg)) == bits(v + 0.0 for v in values)
    theirs = serialize_message(msg)
    assert len(theirs) == len(ours)
    prefix = len(whole_prefix(header, child_id))
    assert theirs[prefix:] == ours[prefix:]       # every double, no padding among them
    read = read_whole(input_type, theirs)
    assert read.header == header and read.child_frame_id == child_id
    assert bits(read.values) == bits(v + 0.0 for v in values)
    orientation = layout.role_of('orientation')
    if orientation is not None:
        reading = INPUTS[input_type].reader(theirs)
        assert bits(reading.values) == bits(read.values[orientation.start:orientation.end])


@pytest.mark.parametrize('input_type', sorted(LAYOUTS))
def test_typed_messages_round_trip_through_read_whole(input_type: str) -> None:
    layout = LAYOUTS[input_type]
    values = tuple(float(i) - 7.5 for i in range(layout.count))
    msg = typed_message(input_type, values, 3, 4, 'odom',
                        'base_link' if layout.child_frame else None)
    read = read_whole(input_type, serialize_message(msg))
    assert read.values == values and read.frame_id == 'odom' and read.stamp == (3, 4)
    assert read.child_frame_id == (b'base_link' if layout.child_frame else None)


@pytest.mark.parametrize('input_type', sorted(LAYOUTS))
def test_truncated_bytes_are_malformed_and_another_encoding_is_none(input_type: str) -> None:
    msg = INPUTS[input_type].msg_type()
    data = serialize_message(msg)
    with pytest.raises(MalformedMessage, match='shorter than'):
        read_whole(input_type, data[:-8])
    assert read_whole(input_type, b'\x00\x00' + data[2:]) is None      # big endian
    assert read_whole(input_type, memoryview(data)).values == values_of(input_type, msg)


def test_layouts_name_their_fields_in_message_order_with_one_role_each() -> None:
    assert [f.name for f in LAYOUTS['odometry'].fields] == [
        'position', 'orientation', 'pose_covariance', 'linear', 'angular', 'twist_covariance']
    assert LAYOUTS['odometry'].count == 85 and LAYOUTS['imu'].count == 37
    assert LAYOUTS['magnetic_field'].role_of('orientation') is None
    for layout in LAYOUTS.values():
        ends = [f.start for f in layout.fields[1:]]
        assert ends == [f.end for f in layout.fields[:-1]]
