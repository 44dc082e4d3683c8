"""
Re-encode a payload in another CDR encoding as little-endian plain CDR, through rclpy.

The readers of :mod:`rot_convert.cdr.read` read little-endian plain CDR, which is what
rmw_fastrtps writes on every common CPU; a payload in another encoding (big endian) is
deserialized by rclpy and serialized again, and then takes the one path. The node's
re-encoding (``rot-convert bag`` re-encodes with rosbags instead, without ROS); rclpy is
imported when this first runs, as most messages never need it.
"""

from typing import Any

from rot_convert.cdr.read import MalformedMessage


def reencode(data: bytes, msg_type: type) -> bytes:
    """
    Return ``data`` (any CDR encoding rclpy reads) as little-endian plain CDR, via rclpy.

    :raises MalformedMessage: when rclpy cannot deserialize the bytes.
    """
    from rclpy.serialization import serialize_message
    return serialize_message(deserialize(data, msg_type))


def deserialize(data: bytes, msg_type: type) -> Any:
    """
    Deserialize ``data`` with rclpy into a message of ``msg_type``.

    :raises MalformedMessage: when rclpy cannot deserialize the bytes.
    """
    from rclpy.serialization import deserialize_message
    try:
        return deserialize_message(bytes(data), msg_type)
    except RuntimeError as error:       # rclpy's RMWError: Fast CDR could not read it
        raise MalformedMessage(f'not a serialized {msg_type.__name__}: {error}') from None
