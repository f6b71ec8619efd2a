# Copyright 2026 The giwc_planner Authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
One .mcap file of a bag being written: header, schemas, channels, messages and summary.

:class:`McapFile` wraps mcap's :class:`~mcap.writer.Writer` on a file created exclusively,
pushes every finished chunk to the file at once, and keeps an estimate of the file size that
counts the chunk in progress (:attr:`McapFile.size_estimate`), so that a bag can split before
a file passes its size limit. Every OSError becomes a RecordingError naming the file.
"""

import os
from typing import Dict, Iterable, Tuple

from mcap.writer import CompressionType, Writer

from .errors import RecordingError

#: Bytes a message adds to a file besides its data: the record (31) and its index entry (16).
MESSAGE_RECORD_OVERHEAD = 47

#: Bytes a chunk adds besides its records (its header), and per channel (message index).
CHUNK_OVERHEAD = 64
CHUNK_CHANNEL_OVERHEAD = 16


def _text_size(*texts: str) -> int:
    """Return the UTF-8 size of ``texts`` plus a 4-byte length each [bytes]."""
    return sum(4 + len(text.encode('utf-8')) for text in texts)


class McapFile:
    """
    Write one MCAP file.

    Parameters
    ----------
    path : str
        File to create; it must not exist.
    profile : str
        MCAP profile (``'ros2'``).
    library : str
        Library string of the header.
    chunk_size : int
        Chunk size [bytes].
    compression : CompressionType
        Chunk compression.

    Raises
    ------
    RecordingError
        The file exists or cannot be created or written.

    """

    def __init__(self, path: str, profile: str, library: str, chunk_size: int,
                 compression: CompressionType):
        self.path = path
        try:
            self._stream = open(path, 'xb')
        except OSError as error:
            raise RecordingError(f'cannot create bag file {path}: {error}') from error
        self._schemas: Dict[str, int] = {}
        self._channels = 0
        try:
            self._writer = Writer(self._stream, chunk_size=chunk_size, compression=compression)
            self._writer.start(profile=profile, library=library)
            self._stream.flush()
            self._position, self._pending = self._stream.tell(), 0
        except OSError as error:
            self._stream.close()
            raise RecordingError(f'cannot start bag file {path}: {error}') from error

    @property
    def name(self) -> str:
        """Return the base name of the file, as the bag metadata lists it."""
        return os.path.basename(self.path)

    def size_estimate(self, extra_bytes: int = 0) -> int:
        """
        Return the file size once the chunk in progress and ``extra_bytes`` of data are written.

        Counts the header, schemas, channels, finished chunks and their indexes exactly, the
        chunk in progress from its records, and the next message's record and index entry.
        The summary and metadata records written by :meth:`finish` come on top.
        """
        chunk = CHUNK_OVERHEAD + CHUNK_CHANNEL_OVERHEAD * self._channels
        return self._position + self._pending + chunk + MESSAGE_RECORD_OVERHEAD + extra_bytes

    def add_channel(self, topic: str, message_encoding: str, schema: Tuple[str, str, bytes],
                    metadata: Dict[str, str]) -> int:
        """
        Register a channel, and its schema ``(name, encoding, data)`` once per file.

        Returns
        -------
        int
            The channel id in this file.

        """
        name, encoding, data = schema
        try:
            if name not in self._schemas:
                self._schemas[name] = self._writer.register_schema(name, encoding, data)
                self._track(15 + _text_size(name, encoding) + len(data))
            channel_id = self._writer.register_channel(topic, message_encoding,
                                                       self._schemas[name], metadata)
            self._track(17 + _text_size(topic, message_encoding, *metadata.keys(),
                                        *metadata.values()))
            self._stream.flush()
        except OSError as error:
            raise self._error('cannot write to', error) from error
        self._channels += 1
        return channel_id

    def add_message(self, channel_id: int, log_time_ns: int, data: bytes,
                    publish_time_ns: int, sequence: int) -> None:
        """Append a message record (to the chunk in progress, flushed when it is full)."""
        try:
            self._writer.add_message(channel_id, log_time_ns, data, publish_time_ns, sequence)
            self._stream.flush()
        except OSError as error:
            raise self._error('cannot write to', error) from error
        self._track(MESSAGE_RECORD_OVERHEAD + len(data))

    def flush(self, sync: bool = True) -> None:
        """
        Write the chunk in progress to the file; with ``sync``, push the file to disk (fsync).

        Without ``sync`` the data is with the operating system: it survives the process
        (``kill -9``), not a power loss.
        """
        try:
            self._writer.flush()
            self._stream.flush()
            if sync:
                os.fsync(self._stream.fileno())
        except OSError as error:
            raise self._error('cannot flush', error) from error
        self._position, self._pending = self._stream.tell(), 0

    def finish(self, metadata_records: Iterable[Tuple[str, Dict[str, str]]]) -> None:
        """Write the metadata records, the summary and the footer; fsync and close."""
        try:
            try:
                for name, values in metadata_records:
                    self._writer.add_metadata(name, values)
                self._writer.finish()
                self._stream.flush()
                os.fsync(self._stream.fileno())
            finally:
                self._stream.close()
        except OSError as error:
            raise self._error('cannot finish', error) from error

    def _track(self, size: int) -> None:
        """Account for a record of ``size`` bytes given to the writer."""
        position = self._stream.tell()
        if position != self._position:
            self._position, self._pending = position, 0   # the chunk went to the file
        else:
            self._pending += size

    def _error(self, action: str, error: OSError) -> RecordingError:
        """Wrap an OSError with the file name."""
        return RecordingError(f'{action} bag file {self.path}: {error}')
