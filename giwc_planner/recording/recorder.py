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
(with ``--max-bag-size`` when it splits) and that every reader understands (``ros2 bag
info/play``, ``rosbags``, Foxglove)::

    <path>/
        <basename(path)>_0.mcap    the data, written to its final name while recording
        <basename(path)>_1.mcap    next file once _0 reached split_bytes (and so on)
        metadata.yaml              BagMetadata version 9: every file in relative_file_paths
                                   and files; rewritten when a file is finished, final at
                                   close()

Inside each MCAP file the records follow rosbag2_storage_mcap: profile ``ros2``; one schema
per message type, encoding ``ros2msg``, named ``pkg/msg/Type``, whose data is the .msg text of
the type followed by every transitive dependency as a line of 80 ``=``, a line
``MSG: pkg/Type`` and that type's .msg text; one channel per topic with message encoding
``cdr`` and metadata ``offered_qos_profiles`` (yaml-cpp style YAML of the QoS list) and
``topic_type_hash`` (``RIHS01_...``); and, written when the file is finished, a metadata
record ``rosbag2`` holding ``serialized_metadata`` (the BagMetadata YAML of the bag up to
this file) and ``ROS_DISTRO``. Each file is self-contained: every schema and channel is
written again at its start, as rosbag2 does when it splits. Messages are chunked, indexed
and summarized.

Messages
--------
Messages are written in the order they are given (never reordered);
:meth:`BagRecorder.write_batch` writes a group (a PoseArray and its dims) in log-time order,
and :attr:`BagRecorder.out_of_order_count` counts messages logged before an earlier one
(which ``mcap doctor --strict-message-order`` reports). Sequence numbers count 0, 1, 2, ...
on each topic, across the files of a bag, wrapping at 2**32 (rosbag2 Jazzy writes 0 on
every message; counting from there keeps its first value and shows drops). A message
larger than ``max_message_bytes`` is not written; a bounded excerpt of it goes to
``/rejected_inputs`` instead (:mod:`giwc_planner.recording.excerpts`), as does an input the
caller rejected (:meth:`BagRecorder.write_rejected`).

Finishing and crash safety
--------------------------
Every file operation of a bag runs on its own daemon thread
(:class:`~giwc_planner.recording.io_thread.IoThread`), one at a time in call order; the
calling thread waits for it. A KeyboardInterrupt or a signal handler's exception (Python
raises them in the main thread only) therefore stops a caller's wait, never a write half
done. :meth:`BagRecorder.close` is idempotent and thread safe, and may be called from a
signal handler: it queues the finish behind the calls already queued (a write it
interrupted included) and waits for it at most ``timeout_s``. Every open recorder is
finished at interpreter exit (``atexit``, which also runs after an uncaught
KeyboardInterrupt), and :func:`finish_open_bags` does the same on demand, for example from
a SIGTERM handler (Python's default SIGTERM action ends the process without ``atexit``);
see :mod:`giwc_planner.recording.open_bags`.

Each finished chunk is flushed to the file at once, so a crash (``kill -9``) loses at most
the chunk in progress (call :meth:`BagRecorder.flush` to bound that). A crashed file has no
summary and is missing from ``metadata.yaml``;
:func:`giwc_planner.recording.bag_repair.repair_bag` (console command ``giwc-bag-repair IN
OUT``) rewrites every complete message of every file into a new, finished bag directory.
The QoS and metadata values are built by :mod:`giwc_planner.recording.bag_metadata`.

All times are integer nanoseconds.
"""

import os
from typing import Dict, Iterable, List, Optional, Tuple

import mcap
from mcap.writer import CompressionType

from .bag_metadata import (bag_metadata, BagFile, DEFAULT_QOS, dump_yaml, MESSAGE_ENCODING,
                           METADATA_FILENAME, normalize_qos_profiles_yaml, RecordedTopic,
                           ROS_DISTRO)
from .errors import RecordingError
from .excerpts import (build_excerpt, check_excerpt_bytes, DEFAULT_EXCERPT_BYTES,
                       EXCERPT_TOPIC, EXCERPT_TYPE, LEVEL_ERROR, LEVEL_WARN, REASON_TOO_LARGE)
from .interfaces import message_definition, split_type_name, type_hash
from .io_thread import Call, IoThread, IoThreadStopped
from .limits import (check_count, check_split_bytes, DEFAULT_MAX_MESSAGE_BYTES,
                     DEFAULT_SPLIT_BYTES)
from .mcap_file import McapFile
from .open_bags import register, unregister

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

#: How long :meth:`BagRecorder.close` waits for the finish [s].
CLOSE_TIMEOUT_S = 5.0

#: Sequence numbers wrap here (MCAP stores them as uint32).
SEQUENCE_MODULUS = 2 ** 32


class BagRecorder:
    """
    Write CDR-serialized messages into a rosbag2 Jazzy MCAP bag directory.

    Use as a context manager, or call :meth:`close` (idempotent) to finish the bag. Every
    method is thread safe; file operations run on the bag's I/O thread, in call order.

    Parameters
    ----------
    path : str
        Bag directory to create; it must not exist or be empty. The data goes to
        ``<path>/<basename>_0.mcap``, then ``_1.mcap``, ... when the bag splits.
    storage_preset : str
        rosbag2 MCAP preset: ``'none'`` (no compression, rosbag2's default), ``'zstd_fast'``
        or ``'zstd_small'``.
    chunk_size : int
        Chunk size [bytes]; a crash loses at most the chunk in progress.
    max_message_bytes : int
        Cap of one message's CDR data [bytes], default 1 MiB; a larger message is recorded as
        an excerpt on ``/rejected_inputs``. 0: no cap.
    split_bytes : int
        Size of one file [bytes], default 64 MiB: before each message, when the file with
        its chunk in progress and the message would exceed it, the bag goes on in the next
        file (a message larger than that gets a file of its own; summary and metadata
        records come on top). 0: one file; else at least 1024.
    excerpt_bytes : int
        Payload bytes kept in an excerpt, default 256, at most 4096.

    Raises
    ------
    RecordingError
        Bad preset or size, non-empty directory, or the file cannot be created.

    """

    def __init__(self, path: str, storage_preset: str = 'none',
                 chunk_size: int = DEFAULT_CHUNK_SIZE,
                 max_message_bytes: int = DEFAULT_MAX_MESSAGE_BYTES,
                 split_bytes: int = DEFAULT_SPLIT_BYTES,
                 excerpt_bytes: int = DEFAULT_EXCERPT_BYTES):
        if storage_preset not in STORAGE_PRESETS:
            raise RecordingError(f'unknown storage preset {storage_preset!r}; expected one of '
                                 f'{sorted(STORAGE_PRESETS)}')
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size <= 0:
            raise RecordingError(f'chunk_size must be a positive integer, got {chunk_size!r}')
        self._max_message_bytes = check_count('max_message_bytes', max_message_bytes)
        self._split_bytes = check_split_bytes(split_bytes)
        self._excerpt_bytes = check_excerpt_bytes(excerpt_bytes)
        self._compression: CompressionType = STORAGE_PRESETS[storage_preset]
        self._chunk_size = chunk_size
        self._path = os.path.abspath(os.fspath(path))
        self._base = os.path.basename(self._path)
        self._topics: Dict[str, RecordedTopic] = {}
        self._schemas: Dict[str, Tuple[str, str, bytes]] = {}
        self._channel_metadata: Dict[str, Dict[str, str]] = {}
        self._extra_metadata: List[Tuple[str, Dict[str, str]]] = []
        self._files: List[BagFile] = []
        self._message_count = 0
        self._excerpts = 0
        self._out_of_order = 0
        self._last_log_ns: Optional[int] = None
        self._close_requested = False
        self._finished = False
        self._finish_call: Optional[Call] = None
        self._finish_error: Optional[RecordingError] = None
        self._error_reported = False
        _create_bag_directory(self._path)
        self._file = self._new_file()
        self._io = IoThread(f'bag {self._base}')
        register(self)

    # ---------------------------------------------------------------------------- properties
    @property
    def path(self) -> str:
        """Return the bag directory."""
        return self._path

    @property
    def mcap_path(self) -> str:
        """Return the path of the MCAP file being written (the last one once finished)."""
        return os.path.join(self._path, self._files[-1].path)

    @property
    def mcap_paths(self) -> List[str]:
        """Return the paths of every MCAP file of the bag, in order."""
        return [os.path.join(self._path, item.path) for item in list(self._files)]

    @property
    def file_count(self) -> int:
        """Return the number of MCAP files (1 until the bag splits)."""
        return len(self._files)

    @property
    def message_count(self) -> int:
        """Return the number of messages written so far (excerpts included)."""
        return self._message_count

    @property
    def excerpt_count(self) -> int:
        """Return the number of excerpts written (rejected or too large messages)."""
        return self._excerpts

    @property
    def out_of_order_count(self) -> int:
        """Return the number of messages written with a log time before an earlier one."""
        return self._out_of_order

    @property
    def max_message_bytes(self) -> int:
        """Return the cap of one message [bytes] (0: none)."""
        return self._max_message_bytes

    @property
    def split_bytes(self) -> int:
        """Return the file size from which the bag splits [bytes] (0: never)."""
        return self._split_bytes

    @property
    def closed(self) -> bool:
        """Return True once :meth:`close` was called (no more calls are accepted)."""
        return self._close_requested or self._finished

    @property
    def finished(self) -> bool:
        """Return whether the bag is finished; also True after finishing failed and raised."""
        return self._finished

    def __enter__(self) -> 'BagRecorder':
        """Return the recorder."""
        return self

    def __exit__(self, exc_type, exc_value, traceback) -> None:
        """Close the recorder."""
        self.close()

    # ---------------------------------------------------------------------------- public
    def add_topic(self, topic: str, type_name: str,
                  qos_profiles_yaml: Optional[str] = DEFAULT_QOS) -> int:
        """
        Declare a topic; its schema is resolved from the installed .msg files.

        Parameters
        ----------
        topic : str
            Topic name, for example ``'/giwc/path'``.
        type_name : str
            Message type, for example ``'nav_msgs/msg/Path'``.
        qos_profiles_yaml : str, optional
            The offered QoS as rosbag2's ``offered_qos_profiles`` YAML, for example the
            publisher's (see ``bag_metadata.qos_profiles_yaml_from_endpoints``); checked and
            stored in canonical form. None: ``bag_metadata.DEFAULT_QOS``.

        Returns
        -------
        int
            MCAP channel id in the current file; the same id when the topic was already
            declared with this type (its first QoS is kept).

        Raises
        ------
        RecordingError
            Closed recorder, unknown type, bad QoS, or topic already declared with another
            type.

        """
        return self._run(self._add_topic, topic, type_name, qos_profiles_yaml)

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
            Closed recorder, or the file cannot be written.

        """
        return self._run(self._add_channel, topic, type_name, schema_encoding,
                         bytes(schema_data), dict(metadata))

    def topic_record(self, topic: str) -> Optional[RecordedTopic]:
        """Return what is recorded of a topic (its channel and counts), or None."""
        return self._topics.get(topic)

    def add_metadata(self, name: str, values: Dict[str, str]) -> None:
        """Queue an MCAP metadata record, written in each file before ``rosbag2``'s."""
        self._run(self._extra_metadata.append, (name, dict(values)))

    def write(self, topic: str, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None) -> bool:
        """
        Append one serialized message, or its excerpt when it exceeds ``max_message_bytes``.

        Parameters
        ----------
        topic : str
            A topic declared with :meth:`add_topic`.
        data : bytes
            The CDR-serialized message.
        log_time_ns : int
            Receive (log) time, nanoseconds since the epoch, in [0, 2**64).
        publish_time_ns : int, optional
            Publish time [ns]; defaults to ``log_time_ns``.

        Returns
        -------
        bool
            True when the message was written in full, False when only its excerpt was.

        Raises
        ------
        RecordingError
            Closed recorder, undeclared topic, bad time or data, or a failed write.

        """
        return self._run(self._write_batch, [(topic, data, log_time_ns, publish_time_ns)])[0]

    def write_batch(self, messages: Iterable[tuple]) -> List[bool]:
        """
        Write messages in log-time order (stable): for example a PoseArray and its dims.

        Every message is checked before any is written, and no other call interleaves.

        Parameters
        ----------
        messages : Iterable[tuple]
            ``(topic, data, log_time_ns)`` or ``(topic, data, log_time_ns, publish_time_ns)``.

        Returns
        -------
        list of bool
            For each message in the given order, as :meth:`write` returns.

        Raises
        ------
        RecordingError
            As :meth:`write`; nothing is written when a message is invalid.

        """
        items = []
        for message in messages:
            if not isinstance(message, (tuple, list)) or len(message) not in (3, 4):
                raise RecordingError('a batch item must be (topic, data, log_time_ns'
                                     f'[, publish_time_ns]), got {message!r}')
            items.append(tuple(message) + (None,) * (4 - len(message)))
        return self._run(self._write_batch, items, True)

    def write_rejected(self, topic: str, type_name: str, data: bytes, log_time_ns: int,
                       reason: str, stamp_ns: Optional[int] = None) -> None:
        """
        Record an input the caller rejected as a bounded excerpt on ``/rejected_inputs``.

        See :mod:`giwc_planner.recording.excerpts` for the message: the topic, type, size,
        times, reason, the first ``excerpt_bytes`` bytes (hex) and a SHA-256 of ``data``.

        Parameters
        ----------
        topic : str
            Topic the input came on (need not be declared).
        type_name : str
            Its type, ``pkg/msg/Type``.
        data : bytes
            Its CDR payload, any size and content.
        log_time_ns : int
            Its receive (log) time [ns], in [0, 2**64).
        reason : str
            Why it was rejected, a word first (``'bad_input: 3 poses, 2 sizes'``); cut to
            512 characters.
        stamp_ns : int, optional
            Its own stamp [ns] (the sequence stamp), when known.

        Raises
        ------
        RecordingError
            Closed recorder, bad time or data, or a failed write.

        """
        _check_time('log_time_ns', log_time_ns)
        excerpt = build_excerpt(topic, type_name, data, log_time_ns, str(reason), stamp_ns,
                                self._excerpt_bytes, LEVEL_ERROR)
        self._run(self._write_excerpt, excerpt, log_time_ns)

    def copy_message(self, record: RecordedTopic, data: bytes, log_time_ns: int,
                     publish_time_ns: int, sequence: int) -> None:
        """
        Append a message as given, sequence number included (to copy a bag; no size cap).

        :meth:`write` is the usual way in: it checks its arguments and numbers the message.

        Raises
        ------
        RecordingError
            Closed recorder, or the file cannot be written.

        """
        self._run(self._append, record, bytes(data), log_time_ns, publish_time_ns,
                  sequence % SEQUENCE_MODULUS)

    def flush(self, sync: bool = True) -> None:
        """
        Finish the chunk in progress and push the file to disk (fsync).

        Parameters
        ----------
        sync : bool
            False: write the chunk to the file but skip the fsync (it then survives the
            process, not a power loss).

        Raises
        ------
        RecordingError
            Closed recorder or a failed write.

        """
        self._run(lambda: self._file.flush(sync))

    def close(self, timeout_s: float = CLOSE_TIMEOUT_S) -> bool:
        """
        Finish the bag: metadata records, MCAP summary and ``metadata.yaml``.

        Idempotent, thread safe, and safe in a signal handler: the finish is queued behind
        the calls already queued (also one the handler interrupted).

        Parameters
        ----------
        timeout_s : float
            Longest wait for the finish [s]; it still completes later on the I/O thread.

        Returns
        -------
        bool
            True when the bag is finished, False when it was not finished within
            ``timeout_s`` or finishing failed (and raised) before.

        Raises
        ------
        RecordingError
            The file or ``metadata.yaml`` cannot be written (raised to one caller only).

        """
        self._close_requested = True
        call = self._finish_call
        if call is None:
            if self._finished:   # a failed split ended the bag and raised then
                return self._finish_error is None
            # Concurrent first calls may queue two finishes: the second one is a no-op.
            call = self._finish_call = self._io.submit(self._finish)
        try:
            call.wait(timeout_s)
        except TimeoutError:
            return False
        except IoThreadStopped:   # a concurrent close's finish ran first
            return self._finish_error is None
        except RecordingError:
            if self._error_reported:
                return False
            self._error_reported = True
            raise
        return self._finish_error is None

    # ------------------------------------------------------------- on the I/O thread only
    def _run(self, function, *args):
        """Run ``function(*args)`` on the I/O thread unless the recorder is closed."""
        if self._close_requested or self._finished:
            raise self._closed_error()
        try:
            return self._io.call(self._guarded, function, args)
        except IoThreadStopped as error:   # closed between the check and the call
            raise self._closed_error() from error

    def _guarded(self, function, args):
        """Run a queued call, refusing it when the bag was finished meanwhile."""
        if self._finished:
            raise self._closed_error()
        return function(*args)

    def _add_topic(self, topic: str, type_name: str, qos_profiles_yaml: Optional[str]) -> int:
        """Declare a topic."""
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
        qos = normalize_qos_profiles_yaml(DEFAULT_QOS if qos_profiles_yaml is None
                                          else qos_profiles_yaml)
        definition = message_definition(full_name).encode('utf-8')
        metadata = {'offered_qos_profiles': qos, 'topic_type_hash': type_hash(full_name)}
        return self._add_channel(topic, full_name, SCHEMA_ENCODING, definition, metadata)

    def _add_channel(self, topic: str, type_name: str, schema_encoding: str,
                     schema_data: bytes, metadata: Dict[str, str]) -> int:
        """Register a channel in the current file and remember it for the next files."""
        schema = self._schemas.setdefault(type_name, (type_name, schema_encoding, schema_data))
        channel_id = self._file.add_channel(topic, MESSAGE_ENCODING, schema, metadata)
        self._channel_metadata[topic] = metadata
        self._topics[topic] = RecordedTopic(topic, type_name, channel_id,
                                            metadata.get('offered_qos_profiles', ''),
                                            metadata.get('topic_type_hash', ''))
        return channel_id

    def _write_batch(self, items: List[tuple], ordered: bool = False) -> List[bool]:
        """Check every message, then write them (in log-time order when ``ordered``)."""
        checked = [self._check_message(*item) for item in items]
        order = range(len(checked))
        if ordered:
            order = sorted(order, key=lambda index: checked[index][2])
        results = [False] * len(checked)
        for index in order:
            results[index] = self._write_checked(*checked[index])
        return results

    def _check_message(self, topic: str, data: bytes, log_time_ns: int,
                       publish_time_ns: Optional[int]) -> tuple:
        """Return ``(record, data, log, publish)`` of a valid message, else raise."""
        record = self._topics.get(topic)
        if record is None:
            raise RecordingError(f'topic {topic!r} was not added to the recorder')
        publish = log_time_ns if publish_time_ns is None else publish_time_ns
        _check_time('log_time_ns', log_time_ns)
        _check_time('publish_time_ns', publish)
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise RecordingError(f'data must be bytes, got {type(data).__name__}')
        return record, bytes(data), log_time_ns, publish

    def _write_checked(self, record: RecordedTopic, data: bytes, log_time_ns: int,
                       publish_time_ns: int) -> bool:
        """Write a checked message, or its excerpt when it is too large."""
        if self._max_message_bytes and len(data) > self._max_message_bytes:
            reason = (f'{REASON_TOO_LARGE}: {len(data)} bytes > max_message_bytes '
                      f'{self._max_message_bytes}')
            self._write_excerpt(build_excerpt(record.name, record.type_name, data, log_time_ns,
                                              reason, None, self._excerpt_bytes, LEVEL_WARN),
                                log_time_ns)
            return False
        self._append(record, data, log_time_ns, publish_time_ns, record.next_sequence)
        return True

    def _write_excerpt(self, excerpt: bytes, log_time_ns: int) -> None:
        """Write an excerpt message on :data:`EXCERPT_TOPIC`."""
        record = self._topics.get(EXCERPT_TOPIC)
        if record is None or record.type_name != EXCERPT_TYPE:
            self._add_topic(EXCERPT_TOPIC, EXCERPT_TYPE, DEFAULT_QOS)
            record = self._topics[EXCERPT_TOPIC]
        self._append(record, excerpt, log_time_ns, log_time_ns, record.next_sequence)
        self._excerpts += 1

    def _append(self, record: RecordedTopic, data: bytes, log_time_ns: int,
                publish_time_ns: int, sequence: int) -> None:
        """Write one message record, splitting the bag first when the file is full."""
        if (self._split_bytes and self._files[-1].message_count
                and self._file.size_estimate(len(data)) > self._split_bytes):
            self._split()
        self._file.add_message(record.channel_id, log_time_ns, data, publish_time_ns, sequence)
        record.message_count += 1
        record.next_sequence = (sequence + 1) % SEQUENCE_MODULUS
        self._files[-1].add(log_time_ns)
        self._message_count += 1
        if self._last_log_ns is not None and log_time_ns < self._last_log_ns:
            self._out_of_order += 1
        else:
            self._last_log_ns = log_time_ns

    def _new_file(self) -> McapFile:
        """Create the next .mcap file with every schema and channel declared so far."""
        name = f'{self._base}_{len(self._files)}.mcap'
        mcap_file = McapFile(os.path.join(self._path, name), PROFILE, LIBRARY,
                             self._chunk_size, self._compression)
        for topic, record in self._topics.items():
            record.channel_id = mcap_file.add_channel(topic, MESSAGE_ENCODING,
                                                      self._schemas[record.type_name],
                                                      self._channel_metadata[topic])
        self._files.append(BagFile(name))
        return mcap_file

    def _finish_file(self) -> dict:
        """Finish the current file; return the bag metadata up to it."""
        metadata = bag_metadata(self._files, list(self._topics.values()))
        self._file.finish(self._extra_metadata + [('rosbag2', {
            'serialized_metadata': dump_yaml(metadata), 'ROS_DISTRO': ROS_DISTRO})])
        return metadata

    def _split(self) -> None:
        """Finish the current file, list it in ``metadata.yaml`` and go on in a new one."""
        try:
            self._write_metadata_file(self._finish_file())
            self._file = self._new_file()
        except RecordingError as error:
            self._finished = self._close_requested = True
            self._finish_error = error
            unregister(self)
            self._io.stop()
            raise

    def _write_metadata_file(self, metadata: dict) -> None:
        """Write ``metadata.yaml`` (atomically)."""
        path = os.path.join(self._path, METADATA_FILENAME)
        try:
            _write_text(path, dump_yaml({'rosbag2_bagfile_information': metadata}) + '\n')
        except OSError as error:
            raise RecordingError(f'cannot write {path}: {error}') from error

    def _finish(self) -> None:
        """Finish the last file and write ``metadata.yaml``; no-op when already finished."""
        if self._finished:
            return
        self._finished = self._close_requested = True
        try:
            self._write_metadata_file(self._finish_file())
        except RecordingError as error:
            self._finish_error = error
            raise
        finally:
            # Registered until the files are done: the exit safety net waits for a finish
            # running on this thread (one queued by a SequenceRecorder in the background).
            unregister(self)
            self._io.stop()

    def _closed_error(self) -> RecordingError:
        """Return the error of a call on a closed recorder."""
        return RecordingError(f'bag {self._path} is closed; cannot write to it')


def _check_time(name: str, value: int) -> None:
    """Raise RecordingError unless ``value`` is an int of nanoseconds in [0, 2**64)."""
    if isinstance(value, bool) or not isinstance(value, int) or not 0 <= value < 2 ** 64:
        raise RecordingError(f'{name} must be integer nanoseconds in [0, 2**64), got {value!r}')


def _create_bag_directory(path: str) -> None:
    """Create the (empty) bag directory."""
    try:
        if os.path.exists(path) and (not os.path.isdir(path) or os.listdir(path)):
            raise RecordingError(f'bag path {path} already exists and is not an empty directory')
        os.makedirs(path, exist_ok=True)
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
