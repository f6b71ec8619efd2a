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
and no ``metadata.yaml``; :func:`repair_bag` (console command ``giwc-bag-repair IN OUT``)
rewrites every complete message into a new, finished bag directory.

All times are integer nanoseconds.
"""

import argparse
from dataclasses import dataclass
import json
import os
import re
import struct
import sys
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import mcap
from mcap.exceptions import McapError
from mcap.records import Channel, Chunk, DataEnd, Footer, Header, Message, Metadata, Schema
from mcap.stream_reader import breakup_chunk, StreamReader
from mcap.writer import CompressionType, Writer
import yaml

from .exceptions import RecordingError
from .ros_interfaces import message_definition, split_type_name, type_hash

#: MCAP profile of ROS 2 recordings.
PROFILE = 'ros2'

#: Library string stored in the MCAP header.
LIBRARY = f'giwc_planner.recording (mcap-python {mcap.__version__})'

#: ROS distribution stamped into the bag metadata.
ROS_DISTRO = 'jazzy'

#: BagMetadata version written by rosbag2 in Jazzy.
METADATA_VERSION = 9

#: rosbag2 storage identifier of the MCAP plugin.
STORAGE_IDENTIFIER = 'mcap'

#: Name of the metadata file of a bag directory.
METADATA_FILENAME = 'metadata.yaml'

#: Schema encoding of .msg definitions.
SCHEMA_ENCODING = 'ros2msg'

#: Message encoding of CDR-serialized ROS 2 messages.
MESSAGE_ENCODING = 'cdr'

#: Default chunk size of the MCAP C++ writer used by rosbag2 (768 KiB).
DEFAULT_CHUNK_SIZE = 768 * 1024

#: rosbag2 storage presets -> chunk compression.
STORAGE_PRESETS = {
    'none': CompressionType.NONE,
    'zstd_fast': CompressionType.ZSTD,
    'zstd_small': CompressionType.ZSTD,
}

#: ``RMW_DURATION_INFINITE`` as rosbag2 writes it (``sec``, ``nsec``).
INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}

#: rosbag2's starting time of a bag without messages (``nanoseconds::max()``).
NO_MESSAGE_START_NS = 2 ** 63 - 1

HISTORY_POLICIES = ('keep_last', 'keep_all', 'system_default', 'unknown')
RELIABILITY_POLICIES = ('reliable', 'best_effort', 'system_default', 'unknown')
DURABILITY_POLICIES = ('volatile', 'transient_local', 'system_default', 'unknown')

_PLAIN_SCALAR_RE = re.compile(r'^[A-Za-z_/.][A-Za-z0-9_/.\-]*$')
_YAML_RESERVED = frozenset(('true', 'false', 'yes', 'no', 'on', 'off', 'null', 'y', 'n'))


# --------------------------------------------------------------------------------------------
# yaml-cpp style emission


def _yaml_scalar(value) -> str:
    """Return ``value`` as a yaml-cpp style scalar."""
    if value is None:
        return '~'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    text = str(value)
    if text == '':
        return '""'
    if _PLAIN_SCALAR_RE.match(text) and text.lower() not in _YAML_RESERVED:
        return text
    return json.dumps(text)


def _yaml_lines(value, indent: int) -> List[str]:
    """Return the block-style YAML lines of a dict / list tree, indented by ``indent``."""
    pad = ' ' * indent
    lines = []
    if isinstance(value, dict):
        for key, item in value.items():
            if isinstance(item, (dict, list)) and item:
                lines.append(f'{pad}{key}:')
                lines.extend(_yaml_lines(item, indent + 2))
            else:
                lines.append(f'{pad}{key}: {_yaml_empty_or_scalar(item)}')
    else:
        for item in value:
            if isinstance(item, (dict, list)) and item:
                nested = _yaml_lines(item, indent + 2)
                nested[0] = f'{pad}- {nested[0][indent + 2:]}'
                lines.extend(nested)
            else:
                lines.append(f'{pad}- {_yaml_empty_or_scalar(item)}')
    return lines


def _yaml_empty_or_scalar(value) -> str:
    """Return the flow form of an empty container, else the scalar."""
    if isinstance(value, dict):
        return '{}'
    if isinstance(value, list):
        return '[]'
    return _yaml_scalar(value)


def dump_yaml(value) -> str:
    """
    Dump a tree of dicts, lists and scalars the way yaml-cpp's ``YAML::Dump`` does.

    Parameters
    ----------
    value : dict or list
        The tree; dict order is kept.

    Returns
    -------
    str
        Block-style YAML without a trailing newline.

    """
    if isinstance(value, (dict, list)) and value:
        return '\n'.join(_yaml_lines(value, 0))
    return _yaml_empty_or_scalar(value)


# --------------------------------------------------------------------------------------------
# QoS profiles


def qos_profile(reliability: str = 'reliable', durability: str = 'volatile',
                history: str = 'keep_last', depth: int = 10) -> dict:
    """
    Build one offered QoS profile as rosbag2 Jazzy serializes it (metadata version 9).

    Deadline, lifespan and liveliness lease are infinite, liveliness is automatic.

    Parameters
    ----------
    reliability : str
        ``'reliable'`` or ``'best_effort'`` (or ``'system_default'``, ``'unknown'``).
    durability : str
        ``'volatile'`` or ``'transient_local'`` (or ``'system_default'``, ``'unknown'``).
    history : str
        ``'keep_last'`` or ``'keep_all'`` (or ``'system_default'``, ``'unknown'``).
    depth : int
        History depth, >= 0.

    Returns
    -------
    dict
        Keys in rosbag2's order.

    Raises
    ------
    RecordingError
        A policy name is unknown or the depth is negative.

    """
    _check_policy('reliability', reliability, RELIABILITY_POLICIES)
    _check_policy('durability', durability, DURABILITY_POLICIES)
    _check_policy('history', history, HISTORY_POLICIES)
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise RecordingError(f'QoS depth must be an integer >= 0, got {depth!r}')
    return {
        'history': history,
        'depth': depth,
        'reliability': reliability,
        'durability': durability,
        'deadline': dict(INFINITE_DURATION),
        'lifespan': dict(INFINITE_DURATION),
        'liveliness': 'automatic',
        'liveliness_lease_duration': dict(INFINITE_DURATION),
        'avoid_ros_namespace_conventions': False,
    }


def _check_policy(name: str, value: str, allowed: Sequence[str]) -> None:
    """Raise RecordingError when ``value`` is not one of ``allowed``."""
    if value not in allowed:
        raise RecordingError(f'unknown QoS {name} {value!r}; expected one of {list(allowed)}')


def qos_profiles_yaml(reliability: str = 'reliable', durability: str = 'volatile',
                      history: str = 'keep_last', depth: int = 10) -> str:
    """
    Return the ``offered_qos_profiles`` string of a topic offered with one QoS profile.

    Parameters
    ----------
    reliability : str
        See :func:`qos_profile`.
    durability : str
        See :func:`qos_profile`.
    history : str
        See :func:`qos_profile`.
    depth : int
        See :func:`qos_profile`.

    Returns
    -------
    str
        The YAML list rosbag2 Jazzy stores in the channel metadata.

    """
    return dump_yaml([qos_profile(reliability, durability, history, depth)])


def reliable_qos_yaml(depth: int = 10) -> str:
    """Return the offered QoS YAML of a reliable, volatile, keep-last publisher."""
    return qos_profiles_yaml('reliable', 'volatile', 'keep_last', depth)


def latched_qos_yaml(depth: int = 1) -> str:
    """Return the offered QoS YAML of a reliable, transient-local, keep-last publisher."""
    return qos_profiles_yaml('reliable', 'transient_local', 'keep_last', depth)


def best_effort_qos_yaml(depth: int = 10) -> str:
    """Return the offered QoS YAML of a best-effort, volatile, keep-last publisher."""
    return qos_profiles_yaml('best_effort', 'volatile', 'keep_last', depth)


#: Offered QoS of a default ROS 2 publisher: reliable, volatile, keep last 10.
DEFAULT_QOS = reliable_qos_yaml()

#: Offered QoS of a latched publisher: reliable, transient local, keep last 1.
LATCHED_QOS = latched_qos_yaml()

#: Offered QoS of a sensor-data style publisher: best effort, volatile, keep last 10.
BEST_EFFORT_QOS = best_effort_qos_yaml()


def parse_qos_profiles(qos_profiles_yaml_text: str) -> list:
    """
    Parse an ``offered_qos_profiles`` string back to a list of profiles.

    Parameters
    ----------
    qos_profiles_yaml_text : str
        The channel metadata value; empty means no profile.

    Returns
    -------
    list
        The profiles, or ``[]`` when the text is empty or not a YAML list.

    """
    if not qos_profiles_yaml_text:
        return []
    try:
        profiles = yaml.safe_load(qos_profiles_yaml_text)
    except yaml.YAMLError:
        return []
    return profiles if isinstance(profiles, list) else []


# --------------------------------------------------------------------------------------------
# Bag metadata


@dataclass
class _Topic:
    """A recorded topic: its channel and what the bag metadata says about it."""

    name: str
    type_name: str
    channel_id: int
    offered_qos_profiles: str
    type_description_hash: str
    message_count: int = 0
    next_sequence: int = 1


def _topic_entry(topic: _Topic) -> dict:
    """Return one ``topics_with_message_count`` entry."""
    return {
        'topic_metadata': {
            'name': topic.name,
            'type': topic.type_name,
            'serialization_format': MESSAGE_ENCODING,
            'offered_qos_profiles': parse_qos_profiles(topic.offered_qos_profiles),
            'type_description_hash': topic.type_description_hash,
        },
        'message_count': topic.message_count,
    }


def bag_metadata(file_name: str, topics: Sequence[_Topic], start_ns: Optional[int],
                 end_ns: Optional[int], ros_distro: str = ROS_DISTRO) -> dict:
    """
    Build rosbag2's BagMetadata (version 9) of a single-file MCAP bag.

    Parameters
    ----------
    file_name : str
        The .mcap file name, relative to the bag directory.
    topics : Sequence[_Topic]
        Recorded topics with their message counts.
    start_ns : int, optional
        Earliest log time, None when there are no messages.
    end_ns : int, optional
        Latest log time, None when there are no messages.
    ros_distro : str
        ROS distribution name.

    Returns
    -------
    dict
        Keys in rosbag2's order.

    """
    count = sum(topic.message_count for topic in topics)
    start = NO_MESSAGE_START_NS if start_ns is None else start_ns
    duration = 0 if start_ns is None else end_ns - start_ns
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [_topic_entry(topic) for topic in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{
            'path': file_name,
            'starting_time': {'nanoseconds_since_epoch': start},
            'duration': {'nanoseconds': duration},
            'message_count': count,
        }],
        'custom_data': None,
        'ros_distro': ros_distro,
    }


# --------------------------------------------------------------------------------------------
# Recorder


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
        self._topics: Dict[str, _Topic] = {}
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
        return self._add_channel(topic, full_name, SCHEMA_ENCODING,
                                 definition.encode('utf-8'), metadata)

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
        self._write_message(record, bytes(data), log_time_ns, publish, record.next_sequence)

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

    def _add_channel(self, topic: str, type_name: str, schema_encoding: str,
                     schema_data: bytes, metadata: Dict[str, str]) -> int:
        """Register the schema and channel of a topic; return the channel id."""
        try:
            schema_id = self._schema_id(type_name, schema_encoding, schema_data)
            channel_id = self._writer.register_channel(topic, MESSAGE_ENCODING, schema_id,
                                                       dict(metadata))
            self._stream.flush()
        except OSError as error:
            raise self._os_error('cannot write to', error) from error
        self._topics[topic] = _Topic(topic, type_name, channel_id,
                                     metadata.get('offered_qos_profiles', ''),
                                     metadata.get('topic_type_hash', ''))
        return channel_id

    def _write_message(self, record: _Topic, data: bytes, log_time_ns: int,
                       publish_time_ns: int, sequence: int) -> None:
        """Add a message to the current chunk and flush finished chunks to disk."""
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


# --------------------------------------------------------------------------------------------
# Repair


#: What a truncated MCAP tail raises while being parsed.
_TRUNCATION_ERRORS = (McapError, EOFError, ValueError, struct.error, RuntimeError,
                      UnicodeDecodeError)


def _locate_mcap(src: str) -> str:
    """Return the MCAP file of a bag directory, or ``src`` itself when it is a file."""
    if os.path.isfile(src):
        return src
    if not os.path.isdir(src):
        raise RecordingError(f'cannot repair {src}: no such file or directory')
    files = sorted(name for name in os.listdir(src) if name.endswith('.mcap'))
    if len(files) != 1:
        raise RecordingError(f'cannot repair {src}: expected one .mcap file, found {files}')
    return os.path.join(src, files[0])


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
    """Copy the complete records of an MCAP stream into a new bag."""

    def __init__(self, recorder: BagRecorder):
        self.recorder = recorder
        self.schemas: Dict[int, Schema] = {}
        self.channels: Dict[int, _Topic] = {}
        self.count = 0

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
            self.recorder._extra_metadata.append((record.name, dict(record.metadata)))

    def _channel(self, channel: Channel) -> None:
        """Register a channel (and its schema) once."""
        if channel.id in self.channels:
            return
        topic = self.recorder._topics.get(channel.topic)
        if topic is None:
            schema = self.schemas.get(channel.schema_id)
            name = schema.name if schema else ''
            encoding = schema.encoding if schema else ''
            data = schema.data if schema else b''
            self.recorder._add_channel(channel.topic, name, encoding, data,
                                       dict(channel.metadata))
            topic = self.recorder._topics[channel.topic]
        self.channels[channel.id] = topic

    def _message(self, message: Message) -> None:
        """Copy a message of a known channel."""
        topic = self.channels.get(message.channel_id)
        if topic is None:
            return
        self.recorder._write_message(topic, message.data, message.log_time,
                                     message.publish_time, message.sequence)
        self.count += 1


def repair_bag(src: str, dst: str) -> int:
    """
    Rewrite the complete messages of an unfinished or truncated MCAP bag into a new bag.

    Schemas, channels (with their QoS and type hash metadata) and metadata records are kept;
    the ``rosbag2`` metadata record and ``metadata.yaml`` are regenerated.

    Parameters
    ----------
    src : str
        A bag directory holding one .mcap file, or an .mcap file.
    dst : str
        Bag directory to create (see :class:`BagRecorder`).

    Returns
    -------
    int
        Number of messages copied.

    Raises
    ------
    RecordingError
        ``src`` is missing or is not an MCAP file, or ``dst`` cannot be written.

    """
    source = _locate_mcap(os.fspath(src))
    try:
        stream = open(source, 'rb')
    except OSError as error:
        raise RecordingError(f'cannot open {source}: {error}') from error
    with stream:
        if stream.read(8) != b'\x89MCAP0\r\n':
            raise RecordingError(f'{source} is not an MCAP file (bad magic)')
        stream.seek(0)
        with BagRecorder(dst) as recorder:
            repairer = _Repairer(recorder)
            for record in _complete_records(stream):
                repairer.handle(record)
    return repairer.count


def repair_main(argv: Optional[Sequence[str]] = None) -> int:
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
                    'into a new rosbag2 bag directory.')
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


if __name__ == '__main__':
    sys.exit(repair_main())
