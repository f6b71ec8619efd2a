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

"""Tests of size caps and excerpts (giwc_planner.recording.excerpts, BagRecorder caps)."""

import hashlib

from bag_test_helpers import (metadata_yaml, POSES, poses_cdr, rosbags_read, STATUS,
                              status_cdr, T0)
from diagnostic_msgs.msg import DiagnosticArray
from giwc_planner.recording import excerpts, RecordingError
from giwc_planner.recording.cdr import CdrWriter
from giwc_planner.recording.recorder import BagRecorder
from mcap_ros2.reader import read_ros2_messages
import pytest
from rclpy.serialization import deserialize_message
from std_msgs.msg import String


def values_of(status):
    """Return the key/values of a DiagnosticStatus as a dict."""
    return {item.key: item.value for item in status.values}


def test_cdr_writer_matches_rclpy_decoder():
    """Strings of every length mod 4 after a byte decode with rclpy (alignment is right)."""
    for text in ('', 'a', 'ab', 'abc', 'abcd', 'h\u00e9llo'):
        writer = CdrWriter()
        writer.write_string(text)
        assert deserialize_message(writer.to_bytes(), String).data == text


def test_excerpt_decodes_with_rclpy_and_rosbags():
    """The excerpt is a valid DiagnosticArray carrying the documented keys and values."""
    payload = bytes(range(256)) * 10
    data = excerpts.build_excerpt('/contact_sequence', POSES[1], payload, T0 + 5,
                                  'bad_input: 3 poses, 2 sizes', stamp_ns=T0, excerpt_bytes=16)
    msg = deserialize_message(data, DiagnosticArray)
    (status,) = msg.status
    assert status.level == bytes([excerpts.LEVEL_ERROR])
    assert status.name == excerpts.EXCERPT_STATUS_NAME
    assert status.message == 'bad_input: 3 poses, 2 sizes'
    assert msg.header.stamp.sec * 10 ** 9 + msg.header.stamp.nanosec == T0 + 5
    assert values_of(status) == {
        'topic': '/contact_sequence', 'type': POSES[1], 'size_bytes': '2560',
        'log_time_ns': str(T0 + 5), 'stamp_ns': str(T0),
        'reason': 'bad_input', 'excerpt_bytes': '16',
        'excerpt_hex': bytes(range(16)).hex(), 'sha256': hashlib.sha256(payload).hexdigest()}
    decoded = excerpts_rosbags(data)
    assert [v.key for v in decoded.status[0].values] == [v.key for v in status.values]


def excerpts_rosbags(data):
    """Decode an excerpt with the rosbags typestore."""
    from bag_test_helpers import TYPESTORE
    return TYPESTORE.deserialize_cdr(data, excerpts.EXCERPT_TYPE)


def test_excerpt_is_bounded_whatever_the_input():
    """A 10 MB payload with a 100 kB reason and topic gives an excerpt under the bound."""
    data = excerpts.build_excerpt('/' + 't' * 100_000, 'x/msg/Y', b'\xff' * 10_000_000, T0,
                                  '\u00e9' * 100_000, excerpt_bytes=excerpts.MAX_EXCERPT_BYTES)
    assert len(data) <= excerpts.max_excerpt_message_bytes(excerpts.MAX_EXCERPT_BYTES)
    assert len(data) < 20_000
    default = excerpts.build_excerpt('/t', 'x/msg/Y', b'\x00' * 10_000_000, T0, 'r' * 10_000)
    assert len(default) <= excerpts.max_excerpt_message_bytes() < 7_500
    status = deserialize_message(default, DiagnosticArray).status[0]
    assert len(status.message) == excerpts.MAX_TEXT_CHARS
    assert len(values_of(status)['excerpt_hex']) == 2 * excerpts.DEFAULT_EXCERPT_BYTES


def test_bad_excerpt_arguments_raise():
    """Excerpt sizes past 4096, non-bytes data and non-integer times raise RecordingError."""
    with pytest.raises(RecordingError):
        excerpts.build_excerpt('/t', 'a/msg/B', b'', T0, 'r', excerpt_bytes=4097)
    with pytest.raises(RecordingError):
        excerpts.build_excerpt('/t', 'a/msg/B', 'text', T0, 'r')
    with pytest.raises(RecordingError):
        excerpts.build_excerpt('/t', 'a/msg/B', b'', 1.5, 'r')
    with pytest.raises(RecordingError):
        BagRecorder('/tmp/unused_never_created', excerpt_bytes=-1)


def test_message_over_cap_is_recorded_as_excerpt(tmp_path):
    """A message over max_message_bytes is not written; its excerpt is, and write says so."""
    small, big = poses_cdr(2), poses_cdr(400)
    with BagRecorder(str(tmp_path / 'bag'), max_message_bytes=len(small)) as bag:
        bag.add_topic(*POSES)
        assert bag.write(POSES[0], small, T0) is True
        assert bag.write(POSES[0], big, T0 + 1) is False
        assert bag.excerpt_count == 1
    read = rosbags_read(bag.path)
    assert [(topic, time) for topic, _, time, _ in read] == [
        (POSES[0], T0), (excerpts.EXCERPT_TOPIC, T0 + 1)]
    assert read[1][1] == excerpts.EXCERPT_TYPE
    values = values_of(read[1][3].status[0])
    assert values['size_bytes'] == str(len(big))
    assert values['reason'] == 'message_too_large'
    assert read[1][3].status[0].message.startswith(f'message_too_large: {len(big)} bytes')
    assert values['topic'] == POSES[0]
    assert values['excerpt_hex'] == big[:excerpts.DEFAULT_EXCERPT_BYTES].hex()
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in metadata_yaml(bag.path)['topics_with_message_count']}
    assert counts == {POSES[0]: 1, excerpts.EXCERPT_TOPIC: 1}


def test_zero_cap_writes_everything(tmp_path):
    """max_message_bytes=0 means no cap: a 2 MB message is written in full."""
    big = status_cdr('planned', 2_000_000)
    with BagRecorder(str(tmp_path / 'bag'), max_message_bytes=0) as bag:
        bag.add_topic(*STATUS)
        assert bag.write(STATUS[0], big, T0)
    (message,) = read_ros2_messages(bag.mcap_path)
    assert len(message.ros_msg.status[0].message) == 2_000_000


def test_write_rejected_records_reason_and_stamp(tmp_path):
    """A rejected input is recorded as an ERROR excerpt with its reason, readable by mcap_ros2."""
    payload = b'\x00\x01\x00\x00garbage that is no PoseArray'
    with BagRecorder(str(tmp_path / 'bag')) as bag:
        bag.add_topic(*STATUS)
        bag.write(STATUS[0], status_cdr('accepted'), T0)
        bag.write_rejected(POSES[0], POSES[1], payload, T0 + 10, 'bad_input: truncated',
                           stamp_ns=T0 - 7)
    messages = list(read_ros2_messages(bag.mcap_path))
    assert [m.channel.topic for m in messages] == [STATUS[0], excerpts.EXCERPT_TOPIC]
    status = messages[1].ros_msg.status[0]
    assert status.level == excerpts.LEVEL_ERROR
    assert values_of(status)['stamp_ns'] == str(T0 - 7)
    assert values_of(status)['excerpt_hex'] == payload.hex()
    assert values_of(status)['reason'] == 'bad_input'
    assert status.message == 'bad_input: truncated'
    assert messages[1].channel.metadata['topic_type_hash'].startswith('RIHS01_')


def test_excerpt_topic_of_another_type_raises(tmp_path):
    """Declaring /rejected_inputs with another type makes excerpts fail loudly."""
    with BagRecorder(str(tmp_path / 'bag')) as bag:
        bag.add_topic(excerpts.EXCERPT_TOPIC, POSES[1])
        with pytest.raises(RecordingError, match='already recorded'):
            bag.write_rejected(POSES[0], POSES[1], b'', T0, 'bad_input')
