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
Recover a crashed or truncated MCAP recording into a new, finished rosbag2 bag.

A recording cut short (``kill -9``, power loss) has no MCAP summary in its last file, that
file is missing from ``metadata.yaml`` (or there is no ``metadata.yaml``), and it may end in
a partial record. :func:`repair_bag` reads every .mcap file of the bag in order
(``<bag>_0.mcap``, ``<bag>_1.mcap``, ...), each record by record up to its first incomplete
one, and copies every complete schema, channel (with its QoS and type hash metadata),
message (sequence number included) and metadata record through a
:class:`~giwc_planner.recording.recorder.BagRecorder`, which writes the summary, the
``rosbag2`` metadata record and ``metadata.yaml``. Console command: ``giwc-bag-repair IN OUT``
(entry function :func:`main`; :func:`repair_main` is its former name).
"""

import argparse
import os
import re
import struct
import sys
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk, StreamReader

from .bag_metadata import RecordedTopic
from .recorder import BagRecorder, PROFILE
from ..exceptions import RecordingError


#: The first bytes of an MCAP file.
MAGIC = b'\x89MCAP0\r\n'

#: What a truncated MCAP tail raises while being parsed.
_TRUNCATION_ERRORS = (McapError, EOFError, ValueError, struct.error, RuntimeError,
                      UnicodeDecodeError)


def _locate_mcaps(src: str) -> List[str]:
    """Return the MCAP files of a bag directory in recording order, or ``[src]`` for a file."""
    if os.path.isfile(src):
        return [src]
    if not os.path.isdir(src):
        raise RecordingError(f'cannot repair {src}: no such file or directory')
    names = [name for name in os.listdir(src) if name.endswith('.mcap')]
    if not names:
        raise RecordingError(f'cannot repair {src}: no .mcap file in it')

    def order(name: str) -> Tuple[int, str]:
        match = re.search(r'_(\d+)\.mcap$', name)
        return (int(match.group(1)) if match else -1, name)
    return [os.path.join(src, name) for name in sorted(names, key=order)]


def _complete_records(stream) -> Iterator[object]:
    """Yield the records of an MCAP stream, stopping quietly at a truncated tail."""
    reader = StreamReader(stream, emit_chunks=True, record_size_limit=None)
    records = reader.records
    while True:
        try:
            record = next(records)
            if isinstance(record, Chunk):
                inner = _chunk_records(record)
        except StopIteration:
            return
        except _TRUNCATION_ERRORS:
            return
        if isinstance(record, Chunk):
            yield from inner
        else:
            yield record
        if isinstance(record, (DataEnd, Footer)):
            return


def _chunk_records(chunk: Chunk) -> list:
    """Return the records of a chunk, raising ValueError when the chunk is truncated."""
    if chunk.compression == '' and len(chunk.data) != chunk.uncompressed_size:
        raise ValueError('truncated chunk')
    return breakup_chunk(chunk, validate_crc=True)


class _Repairer:
    """Copy the complete records of MCAP streams into a new bag."""

    def __init__(self, recorder: BagRecorder):
        self.recorder = recorder
        self.schemas: Dict[int, Schema] = {}
        self.channels: Dict[int, RecordedTopic] = {}
        self.metadata = set()
        self.count = 0

    def start_file(self) -> None:
        """Forget the schema and channel ids of the previous file (each file has its own)."""
        self.schemas = {}
        self.channels = {}

    def handle(self, record) -> None:
        """Copy one record (schema, channel, message or metadata)."""
        if isinstance(record, Header) and record.profile not in ('', PROFILE):
            raise RecordingError(f'not a ROS 2 MCAP file (profile {record.profile!r})')
        if isinstance(record, Schema):
            self.schemas[record.id] = record
        elif isinstance(record, Channel):
            self._channel(record)
        elif isinstance(record, Message):
            self._message(record)
        elif isinstance(record, Metadata) and record.name != 'rosbag2':
            key = (record.name, tuple(sorted(record.metadata.items())))
            if key not in self.metadata:  # a split bag repeats them in every file
                self.metadata.add(key)
                self.recorder.add_metadata(record.name, dict(record.metadata))

    def _channel(self, channel: Channel) -> None:
        """Register a channel (and its schema) once."""
        if channel.id in self.channels:
            return
        topic = self.recorder.topic_record(channel.topic)
        if topic is None:
            schema = self.schemas.get(channel.schema_id)
            name = schema.name if schema else ''
            encoding = schema.encoding if schema else ''
            data = schema.data if schema else b''
            self.recorder.add_channel(channel.topic, name, encoding, data,
                                      dict(channel.metadata))
            topic = self.recorder.topic_record(channel.topic)
        self.channels[channel.id] = topic

    def _message(self, message: Message) -> None:
        """Copy a message of a known channel."""
        topic = self.channels.get(message.channel_id)
        if topic is None:
            return
        self.recorder.copy_message(topic, message.data, message.log_time,
                                   message.publish_time, message.sequence)
        self.count += 1


def repair_bag(src: str, dst: str, split_bytes: int = 0) -> int:
    """
    Rewrite the complete messages of an unfinished or truncated MCAP bag into a new bag.

    Schemas, channels (with their QoS and type hash metadata), sequence numbers and metadata
    records are kept; the ``rosbag2`` metadata record and ``metadata.yaml`` are regenerated.

    Parameters
    ----------
    src : str
        A bag directory holding one or more .mcap files (a split bag), or an .mcap file.
    dst : str
        Bag directory to create (see :class:`BagRecorder`).
    split_bytes : int
        Split the new bag at this file size [bytes]; 0 (default): one file.

    Returns
    -------
    int
        Number of messages copied.

    Raises
    ------
    RecordingError
        ``src`` is missing or is not an MCAP file, or ``dst`` cannot be written.

    """
    sources = _locate_mcaps(os.fspath(src))
    streams = []
    try:
        for source in sources:
            try:
                stream = open(source, 'rb')
            except OSError as error:
                raise RecordingError(f'cannot open {source}: {error}') from error
            streams.append(stream)
            if stream.read(8) != MAGIC:
                raise RecordingError(f'{source} is not an MCAP file (bad magic)')
            stream.seek(0)
        with BagRecorder(dst, max_message_bytes=0, split_bytes=split_bytes) as recorder:
            repairer = _Repairer(recorder)
            for stream in streams:
                repairer.start_file()
                for record in _complete_records(stream):
                    repairer.handle(record)
    finally:
        for stream in streams:
            stream.close()
    return repairer.count


def main(argv: Optional[Sequence[str]] = None) -> int:
    """
    Run ``giwc-bag-repair IN OUT``: repair a crashed recording into a new bag directory.

    Parameters
    ----------
    argv : Sequence[str], optional
        Arguments without the program name; defaults to ``sys.argv[1:]``.

    Returns
    -------
    int
        Exit status: 0 on success, 1 when the input cannot be repaired.

    """
    parser = argparse.ArgumentParser(
        prog='giwc-bag-repair',
        description='Rewrite the complete messages of a crashed or truncated MCAP recording '
                    '(every file of a split bag) into a new rosbag2 bag directory.')
    parser.add_argument('input', metavar='IN', help='bag directory or .mcap file to repair')
    parser.add_argument('output', metavar='OUT', help='new bag directory to write')
    args = parser.parse_args(argv)
    try:
        count = repair_bag(args.input, args.output)
    except RecordingError as error:
        print(f'giwc-bag-repair: error: {error}', file=sys.stderr)
        return 1
    print(f'giwc-bag-repair: wrote {count} messages from {args.input} to {args.output}')
    return 0


#: Former name of :func:`main` (``setup.py`` entry point until it names ``main``).
repair_main = main


if __name__ == '__main__':
    sys.exit(main())
