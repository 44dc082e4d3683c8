"""
rosbags' rosbag2 Writer with a leaner per-message path, writing the same bytes.

``rot-convert bag`` writes four messages per input message (the copy and three outputs), so
the writer's per-message cost matters as much as the conversion's. rosbags'
``McapWriter.write`` builds each MCAP message record in a fresh ``BytesIO`` with five calls;
:class:`LeanMcapWriter` packs the same record with one :mod:`struct` call.
:class:`BagWriter` also skips the list search that ``Writer.write`` does to check that the
connection is its own (every connection passed here was made by the same writer). The
output is byte for byte rosbags' (the tests compare the files).

Written for rosbags 0.11.9 (pinned in ``requirements.txt``): it relies on the fields of
its MCAP storage writer.
"""

import struct
from typing import Any

from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer
from rosbags.rosbag2.enums import CompressionMode
from rosbags.rosbag2.storage_mcap import McapWriter
from rosbags.rosbag2.storage_sqlite3 import Sqlite3Writer

_MESSAGE = struct.Struct('<BQHIQQ')     # opcode, record length, channel, sequence, 2 times
_CHUNK_SIZE = 2 ** 20                   # rosbags closes a chunk past this many bytes


class LeanMcapWriter(McapWriter):
    """rosbags' MCAP storage writer with ``write`` in one pack and one buffer write."""

    def write(self, connection: Any, timestamp: int, data: Any) -> None:
        """Write one message record, exactly as ``McapWriter.write`` does."""
        cid = connection.id
        if timestamp < self.message_start_time:
            self.message_start_time = timestamp
        if timestamp > self.message_end_time:
            self.message_end_time = timestamp
        self.channel_stats[cid] += 1
        chunk = self.chunk
        if timestamp < chunk.message_start_time:
            chunk.message_start_time = timestamp
        if timestamp > chunk.message_end_time:
            chunk.message_end_time = timestamp
        bio = chunk.bio
        chunk.msgs[cid].append((timestamp, bio.tell()))
        bio.write(_MESSAGE.pack(0x05, 22 + len(data), cid, 0, timestamp, timestamp))
        bio.write(data)
        if bio.tell() > _CHUNK_SIZE:
            self.close_chunk()


class BagWriter(Writer):
    """rosbags' rosbag2 Writer on :class:`LeanMcapWriter`, for uncompressed bags."""

    STORAGE_PLUGINS = {
        StoragePlugin.SQLITE3: Sqlite3Writer,
        StoragePlugin.MCAP: LeanMcapWriter,
    }

    def write(self, connection: Any, timestamp: int, data: Any) -> None:
        """Write one message on a connection of this writer (no compression)."""
        if self.compression_mode != CompressionMode.NONE:
            super().write(connection, timestamp, data)
            return
        self.storage.write(connection, timestamp, data)
        self.counts[connection.id] += 1
        if timestamp < self.min_timestamp:
            self.min_timestamp = timestamp
        if timestamp > self.max_timestamp:
            self.max_timestamp = timestamp
