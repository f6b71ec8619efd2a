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
Record already-serialized ROS 2 messages into a rosbag2 (Jazzy) compatible MCAP bag.

This module is pure Python: it does not import rclpy or any message package. The caller
serializes each message to CDR (``rclpy.serialization.serialize_message``) and hands the
bytes to :meth:`BagRecorder.write`.

On-disk layout
--------------
A recording is a rosbag2 **bag directory**, the layout ``ros2 bag record -s mcap`` produces
and that every reader understands (``ros2 bag info/play``, ``rosbags``, Foxglove)::

    <path>/
        <basename(path)>_0.mcap    the data, written to its final name while recording
        metadata.yaml              BagMetadata version 9, written by close()

Inside the MCAP file the records follow rosbag2_storage_mcap: profile ``ros2``; one schema per
message type, encoding ``ros2msg``, named ``pkg/msg/Type``, whose data is the .msg text of the
type followed by every transitive dependency as a line of 80 ``=``, a line ``MSG: pkg/Type``
and that type's .msg text; one channel per topic with message encoding ``cdr`` and metadata
``offered_qos_profiles`` (yaml-cpp style YAML of the QoS list) and ``topic_type_hash``
(``RIHS01_...``); and, written at close, a metadata record ``rosbag2`` holding
``serialized_metadata`` (the BagMetadata YAML) and ``ROS_DISTRO``. Messages are chunked,
indexed, and summarized.

Crash safety
------------
Each finished chunk is flushed to the file at once, so a crash loses at most the chunk in
progress (call :meth:`BagRecorder.flush` to bound that). A crashed recording has no summary
and no ``metadata.yaml``; :func:`giwc_planner.recording.bag_repair.repair_bag` (console command
``giwc-bag-repair IN OUT``) rewrites every complete message into a new, finished bag
directory. The QoS and metadata values are built by :mod:`giwc_planner.recording.bag_metadata`.

All times are integer nanoseconds.
"""

import os
from typing import Dict, List, Optional, Tuple

import mcap
from mcap.writer import CompressionType, Writer

from .bag_metadata import (bag_metadata, DEFAULT_QOS, dump_yaml, MESSAGE_ENCODING,
                           METADATA_FILENAME, RecordedTopic, ROS_DISTRO)
from .interfaces import message_definition, split_type_name, type_hash
from ..exceptions import RecordingError

#: MCAP profile of ROS 2 recordings.
PROFILE = 'ros2'

#: Library string stored in the MCAP header.
LIBRARY = f'giwc_planner.recording.recorder (mcap-python {mcap.__version__})'

#: Schema encoding of .msg definitions.
SCHEMA_ENCODING = 'ros2msg'

#: Default chunk size of the MCAP C++ writer used by rosbag2 (768 KiB).
DEFAULT_CHUNK_SIZE = 768 * 1024

#: rosbag2 storage presets -> chunk compression.
STORAGE_PRESETS = {
    'none': CompressionType.NONE,
    'zstd_fast': CompressionType.ZSTD,
    'zstd_small': CompressionType.ZSTD,
}


class BagRecorder:
    """
    Write CDR-serialized messages into a rosbag2 Jazzy MCAP bag directory.

    Use as a context manager, or call :meth:`close` (idempotent) to finish the bag.

    Parameters
    ----------
    path : str
        Bag directory to create; it must not exist or be empty. The data goes to
        ``<path>/<basename>_0.mcap``.
    storage_preset : str
        rosbag2 MCAP preset: ``'none'`` (no compression, rosbag2's default), ``'zstd_fast'``
        or ``'zstd_small'``.
    chunk_size : int
        Chunk size in bytes; a crash loses at most the chunk in progress.

    Raises
    ------
    RecordingError
        Bad preset or chunk size, non-empty directory, or the file cannot be created.

    """

    def __init__(self, path: str, storage_preset: str = 'none',
                 chunk_size: int = DEFAULT_CHUNK_SIZE):
        if storage_preset not in STORAGE_PRESETS:
            raise RecordingError(f'unknown storage preset {storage_preset!r}; expected one of '
                                 f'{sorted(STORAGE_PRESETS)}')
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size <= 0:
            raise RecordingError(f'chunk_size must be a positive integer, got {chunk_size!r}')
        self._path = os.path.abspath(os.fspath(path))
        self._file_name = f'{os.path.basename(self._path)}_0.mcap'
        self._topics: Dict[str, RecordedTopic] = {}
        self._schemas: Dict[str, int] = {}
        self._extra_metadata: List[Tuple[str, Dict[str, str]]] = []
        self._start_ns: Optional[int] = None
        self._end_ns: Optional[int] = None
        self._closed = False
        self._stream = _create_bag_file(self._path, self._file_name)
        try:
            self._writer = Writer(self._stream, chunk_size=chunk_size,
                                  compression=STORAGE_PRESETS[storage_preset])
            self._writer.start(profile=PROFILE, library=LIBRARY)
            self._stream.flush()
        except OSError as error:
            self._stream.close()
            raise self._os_error('cannot start', error) from error

    @property
    def path(self) -> str:
        """Return the bag directory."""
        return self._path

    @property
    def mcap_path(self) -> str:
        """Return the path of the MCAP file inside the bag directory."""
        return os.path.join(self._path, self._file_name)

    @property
    def message_count(self) -> int:
        """Return the number of messages written so far."""
        return sum(topic.message_count for topic in self._topics.values())

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` was called."""
        return self._closed

    def __enter__(self) -> 'BagRecorder':
        """Return the recorder."""
        return self

    def __exit__(self, exc_type, exc_value, traceback) -> None:
        """Close the recorder."""
        self.close()

    def add_topic(self, topic: str, type_name: str,
                  qos_profiles_yaml: str = DEFAULT_QOS) -> int:
        """
        Declare a topic; its schema is resolved from the installed .msg files.

        Parameters
        ----------
        topic : str
            Topic name, for example ``'/giwc/path'``.
        type_name : str
            Message type, for example ``'nav_msgs/msg/Path'``.
        qos_profiles_yaml : str
            The ``offered_qos_profiles`` YAML (see :func:`qos_profiles_yaml`).

        Returns
        -------
        int
            MCAP channel id; the same id when the topic was already declared with this type.

        Raises
        ------
        RecordingError
            Closed recorder, unknown type, or topic already declared with another type.

        """
        self._check_open()
        if not isinstance(topic, str) or not topic:
            raise RecordingError(f'topic must be a non-empty string, got {topic!r}')
        package, type_short = split_type_name(type_name)
        full_name = f'{package}/msg/{type_short}'
        existing = self._topics.get(topic)
        if existing is not None:
            if existing.type_name != full_name:
                raise RecordingError(f'topic {topic} already recorded as {existing.type_name}, '
                                     f'cannot add it as {full_name}')
            return existing.channel_id
        definition = message_definition(full_name)
        metadata = {'offered_qos_profiles': qos_profiles_yaml,
                    'topic_type_hash': type_hash(full_name)}
        return self.add_channel(topic, full_name, SCHEMA_ENCODING, definition.encode('utf-8'),
                                metadata)

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None) -> None:
        """
        Append one serialized message.

        Parameters
        ----------
        topic : str
            A topic declared with :meth:`add_topic`.
        data : bytes
            The CDR-serialized message.
        log_time_ns : int
            Receive (log) time, nanoseconds since the epoch, >= 0.
        publish_time_ns : int, optional
            Publish time; defaults to ``log_time_ns``.

        Raises
        ------
        RecordingError
            Closed recorder, undeclared topic, bad time or data, or a failed write.

        """
        self._check_open()
        record = self._topics.get(topic)
        if record is None:
            raise RecordingError(f'topic {topic!r} was not added to the recorder')
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        _check_time('log_time_ns', log_time_ns)
        _check_time('publish_time_ns', publish)
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise RecordingError(f'data must be bytes, got {type(data).__name__}')
        self.copy_message(record, bytes(data), log_time_ns, publish, record.next_sequence)

    def flush(self) -> None:
        """
        Finish the chunk in progress and push the file to disk (fsync).

        Raises
        ------
        RecordingError
            Closed recorder or a failed write.

        """
        self._check_open()
        try:
            self._writer.flush()
            os.fsync(self._stream.fileno())
        except OSError as error:
            raise self._os_error('cannot flush', error) from error

    def close(self) -> None:
        """
        Write the rosbag2 metadata record, the MCAP summary and ``metadata.yaml``.

        Calling it again does nothing.

        Raises
        ------
        RecordingError
            The file or ``metadata.yaml`` cannot be written.

        """
        if self._closed:
            return
        self._closed = True
        metadata = bag_metadata(self._file_name, list(self._topics.values()),
                                self._start_ns, self._end_ns)
        try:
            try:
                for name, values in self._extra_metadata:
                    self._writer.add_metadata(name, values)
                self._writer.add_metadata('rosbag2', {
                    'serialized_metadata': dump_yaml(metadata),
                    'ROS_DISTRO': ROS_DISTRO,
                })
                self._writer.finish()
                self._stream.flush()
                os.fsync(self._stream.fileno())
            finally:
                self._stream.close()
            _write_text(os.path.join(self._path, METADATA_FILENAME),
                        dump_yaml({'rosbag2_bagfile_information': metadata}) + '\n')
        except OSError as error:
            raise self._os_error('cannot finish', error) from error

    def _check_open(self) -> None:
        """Raise RecordingError once the recorder is closed."""
        if self._closed:
            raise RecordingError(f'bag {self._path} is closed; cannot write to it')

    def _os_error(self, action: str, error: OSError) -> RecordingError:
        """Wrap an OSError with the file name."""
        return RecordingError(f'{action} bag file {self.mcap_path}: {error}')

    def _schema_id(self, name: str, encoding: str, data: bytes) -> int:
        """Return the schema id of a type, registering the schema on first use."""
        if name not in self._schemas:
            self._schemas[name] = self._writer.register_schema(name, encoding, data)
        return self._schemas[name]

    def topic_record(self, topic: str) -> Optional[RecordedTopic]:
        """Return what is recorded of a topic (its channel and counts), or None."""
        return self._topics.get(topic)

    def add_metadata(self, name: str, values: Dict[str, str]) -> None:
        """Queue an MCAP metadata record, written at :meth:`close` before ``rosbag2``'s."""
        self._check_open()
        self._extra_metadata.append((name, dict(values)))

    def add_channel(self, topic: str, type_name: str, schema_encoding: str,
                    schema_data: bytes, metadata: Dict[str, str]) -> int:
        """
        Register a topic with a given schema and channel metadata (to copy a bag).

        :meth:`add_topic` is the usual way in: it finds the schema and writes the metadata.

        Returns
        -------
        int
            The MCAP channel id.

        Raises
        ------
        RecordingError
            The file cannot be written.

        """
        self._check_open()
        try:
            schema_id = self._schema_id(type_name, schema_encoding, schema_data)
            channel_id = self._writer.register_channel(topic, MESSAGE_ENCODING, schema_id,
                                                       dict(metadata))
            self._stream.flush()
        except OSError as error:
            raise self._os_error('cannot write to', error) from error
        self._topics[topic] = RecordedTopic(topic, type_name, channel_id,
                                            metadata.get('offered_qos_profiles', ''),
                                            metadata.get('topic_type_hash', ''))
        return channel_id

    def copy_message(self, record: RecordedTopic, data: bytes, log_time_ns: int,
                     publish_time_ns: int, sequence: int) -> None:
        """
        Append a message as given, sequence number included (to copy a bag).

        :meth:`write` is the usual way in: it checks its arguments and numbers the message.

        Raises
        ------
        RecordingError
            Closed recorder, or the file cannot be written.

        """
        self._check_open()
        try:
            self._writer.add_message(record.channel_id, log_time_ns, data, publish_time_ns,
                                     sequence)
            self._stream.flush()
        except OSError as error:
            raise self._os_error('cannot write to', error) from error
        record.message_count += 1
        record.next_sequence = sequence + 1
        self._start_ns = log_time_ns if self._start_ns is None else min(self._start_ns,
                                                                        log_time_ns)
        self._end_ns = log_time_ns if self._end_ns is None else max(self._end_ns, log_time_ns)


def _check_time(name: str, value: int) -> None:
    """Raise RecordingError unless ``value`` is an int of nanoseconds in [0, 2**64)."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2 ** 64:
        raise RecordingError(f'{name} must be integer nanoseconds in [0, 2**64), got {value!r}')


def _create_bag_file(path: str, file_name: str):
    """Create the bag directory and open its MCAP file for writing."""
    try:
        if os.path.exists(path) and (not os.path.isdir(path) or os.listdir(path)):
            raise RecordingError(f'bag path {path} already exists and is not an empty directory')
        os.makedirs(path, exist_ok=True)
        return open(os.path.join(path, file_name), 'wb')
    except OSError as error:
        raise RecordingError(f'cannot create bag {path}: {error}') from error


def _write_text(path: str, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file and an atomic rename."""
    temporary = f'{path}.tmp'
    with open(temporary, 'w', encoding='utf-8') as stream:
        stream.write(text)
        stream.flush()
        os.fsync(stream.fileno())
    os.replace(temporary, path)
