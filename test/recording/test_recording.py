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

"""Tests of giwc_planner.recording.recorder, bag_metadata and bag_repair (rosbag2 MCAP bags)."""

import errno
import os
from pathlib import Path
import shutil

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose, PoseArray, PoseStamped
from giwc_planner.exceptions import GiwcPlannerError, RecordingError
from giwc_planner.recording import (bag_metadata, bag_repair, interfaces as ros_interfaces,
                                    recorder as recording)
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
from nav_msgs.msg import Path as PathMsg
import pytest
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores
from std_msgs.msg import Float64MultiArray, MultiArrayDimension
import yaml

T0 = 1_700_000_000_000_000_000
STEP = 10_000_000

TOPICS = {
    '/giwc/contacts': ('geometry_msgs/msg/PoseArray', bag_metadata.LATCHED_QOS),
    '/giwc/path': ('nav_msgs/msg/Path', bag_metadata.DEFAULT_QOS),
    '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', bag_metadata.DEFAULT_QOS),
    '/giwc/wrench': ('std_msgs/msg/Float64MultiArray', bag_metadata.BEST_EFFORT_QOS),
}


def make_pose_array(i):
    msg = PoseArray()
    msg.header.frame_id = 'world'
    msg.header.stamp.sec = i
    msg.poses = [Pose() for _ in range(i % 3 + 1)]
    for k, pose in enumerate(msg.poses):
        pose.position.x = float(i + k)
        pose.orientation.w = 1.0
    return msg


def make_path(i):
    msg = PathMsg()
    msg.header.frame_id = 'map'
    for k in range(i % 4 + 1):
        stamped = PoseStamped()
        stamped.header.frame_id = 'map'
        stamped.pose.position.y = 0.5 * k + i
        msg.poses.append(stamped)
    return msg


def make_diagnostics(i):
    msg = DiagnosticArray()
    msg.header.frame_id = 'diag'
    status = DiagnosticStatus(level=DiagnosticStatus.WARN, name='giwc', message=f'step {i}')
    status.values = [KeyValue(key='iteration', value=str(i))]
    msg.status = [status]
    return msg


def make_wrench(i):
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='w', size=6, stride=6)]
    msg.data = [float(i) * k for k in range(6)]
    return msg


MAKERS = {
    '/giwc/contacts': make_pose_array,
    '/giwc/path': make_path,
    '/diagnostics': make_diagnostics,
    '/giwc/wrench': make_wrench,
}


def message_plan(count):
    """Return (topic, index, log_time) of ``count`` messages cycling through the topics."""
    names = list(TOPICS)
    return [(names[i % len(names)], i, T0 + i * STEP) for i in range(count)]


def record(path, count, chunk_size=recording.DEFAULT_CHUNK_SIZE, close=True):
    recorder = recording.BagRecorder(str(path), chunk_size=chunk_size)
    for topic, (type_name, qos) in TOPICS.items():
        recorder.add_topic(topic, type_name, qos)
    for topic, index, log_time in message_plan(count):
        recorder.write(topic, serialize_message(MAKERS[topic](index)), log_time,
                       log_time - 1000)
    if close:
        recorder.close()
    return recorder


def rosbags_messages(bag_dir):
    """Read a bag with the independent rosbags reader: list of (topic, type, time, msg)."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    out = []
    with Reader(Path(bag_dir)) as reader:
        for connection, timestamp, raw in reader.messages():
            msg = typestore.deserialize_cdr(raw, connection.msgtype)
            out.append((connection.topic, connection.msgtype, timestamp, msg))
    return out


@pytest.fixture
def bag(tmp_path):
    recorder = record(tmp_path / 'run', 20)
    return recorder


def test_mcap_ros2_round_trip_decodes_fields(bag):
    """Every message decodes with mcap_ros2 to the values that were serialized."""
    messages = list(read_ros2_messages(bag.mcap_path))
    plan = message_plan(20)
    assert len(messages) == len(plan) == bag.message_count
    for message, (topic, index, log_time) in zip(messages, plan):
        assert message.channel.topic == topic
        assert message.log_time_ns == log_time
        assert message.publish_time_ns == log_time - 1000
        expected = MAKERS[topic](index)
        decoded = message.ros_msg
        if topic == '/giwc/contacts':
            assert [p.position.x for p in decoded.poses] == [p.position.x for p in expected.poses]
            assert decoded.header.stamp.sec == index
        elif topic == '/giwc/path':
            assert [p.pose.position.y for p in decoded.poses] == [
                p.pose.position.y for p in expected.poses]
        elif topic == '/diagnostics':
            assert decoded.status[0].message == f'step {index}'
            assert decoded.status[0].values[0].value == str(index)
            assert decoded.status[0].level == DiagnosticStatus.WARN[0]
        else:
            assert list(decoded.data) == list(expected.data)
            assert decoded.layout.dim[0].label == 'w'


def test_sequence_numbers_count_per_topic(bag):
    """Message sequence numbers count from 0 on each topic, as rosbag2's first message has."""
    seen = {}
    for message in read_ros2_messages(bag.mcap_path, log_time_order=False):
        seen.setdefault(message.channel.topic, []).append(message.sequence_count)
    assert all(values == list(range(len(values))) for values in seen.values())
    assert sum(len(values) for values in seen.values()) == 20


def test_rosbags_reads_bag_directory(bag):
    """The independent rosbags reader opens the bag directory and decodes every message."""
    messages = rosbags_messages(bag.path)
    plan = message_plan(20)
    assert [(m[0], m[2]) for m in messages] == [(t, time) for t, _, time in plan]
    assert {m[0]: m[1] for m in messages} == {t: ty for t, (ty, _) in TOPICS.items()}
    path_msgs = [m[3] for m in messages if m[0] == '/giwc/path']
    path_indices = [index for topic, index, _ in plan if topic == '/giwc/path']
    assert [len(m.poses) for m in path_msgs] == [len(make_path(i).poses) for i in path_indices]
    assert path_msgs[-1].poses[-1].pose.position.y == make_path(
        path_indices[-1]).poses[-1].pose.position.y
    wrench = [m[3] for m in messages if m[0] == '/giwc/wrench']
    assert list(wrench[-1].data) == list(make_wrench(19).data)


def test_rosbags_sees_qos_hash_and_counts(bag):
    """Rosbags reports topics, per-topic counts, QoS and type hashes from the metadata."""
    with Reader(Path(bag.path)) as reader:
        connections = {c.topic: c for c in reader.connections}
        assert reader.message_count == 20
        assert reader.start_time == T0
    assert set(connections) == set(TOPICS)
    for topic, (type_name, _) in TOPICS.items():
        assert connections[topic].msgcount == 5
        assert connections[topic].digest == ros_interfaces.type_hash(type_name)
        assert connections[topic].digest.startswith('RIHS01_')
    latched = connections['/giwc/contacts'].ext.offered_qos_profiles[0]
    assert latched.durability.name == 'TRANSIENT_LOCAL'
    assert latched.depth == 1
    best_effort = connections['/giwc/wrench'].ext.offered_qos_profiles[0]
    assert best_effort.reliability.name == 'BEST_EFFORT'


def test_mcap_layout_follows_rosbag2(bag):
    """Profile, schema encoding, channel metadata and the rosbag2 metadata record match."""
    with open(bag.mcap_path, 'rb') as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == 'ros2'
    assert header.library == recording.LIBRARY
    assert summary.statistics.message_count == 20
    assert summary.statistics.chunk_count >= 1
    assert summary.chunk_indexes
    schemas = {s.name: s for s in summary.schemas.values()}
    assert set(schemas) == {ty for ty, _ in TOPICS.values()}
    assert all(s.encoding == 'ros2msg' for s in schemas.values())
    for channel in summary.channels.values():
        type_name, qos = TOPICS[channel.topic]
        assert channel.message_encoding == 'cdr'
        assert channel.metadata['offered_qos_profiles'] == qos
        assert channel.metadata['topic_type_hash'] == ros_interfaces.type_hash(type_name)
    assert metadata['rosbag2']['ROS_DISTRO'] == 'jazzy'
    serialized = yaml.safe_load(metadata['rosbag2']['serialized_metadata'])
    assert serialized['version'] == 9
    assert serialized['message_count'] == 20
    assert serialized['ros_distro'] == 'jazzy'
    assert serialized['relative_file_paths'] == ['run_0.mcap']
    on_disk = yaml.safe_load(Path(bag.path, 'metadata.yaml').read_text())
    assert on_disk['rosbag2_bagfile_information'] == serialized


def test_path_schema_has_dependency_sections():
    """The Path schema text carries PoseStamped and Header definitions after separators."""
    text = ros_interfaces.message_definition('nav_msgs/msg/Path')
    separator = '=' * 80
    assert f'\n{separator}\nMSG: geometry_msgs/PoseStamped\n' in text
    assert f'\n{separator}\nMSG: std_msgs/Header\n' in text
    assert f'\n{separator}\nMSG: builtin_interfaces/Time\n' in text
    assert text.count('MSG: std_msgs/Header') == 1
    assert text.startswith(Path(ros_interfaces.find_interface_file('nav_msgs', 'Path', 'msg'))
                           .read_text())


def test_msg_dependencies_parses_field_forms():
    """Arrays, bounded arrays, relative types, Header, constants and comments are parsed."""
    text = '\n'.join([
        '# comment geometry_msgs/Ignored x',
        'uint8 LEVEL=1  # constant',
        'string<=10 name',
        'Header header',
        'Point[] points',
        'Point32[<=4] small',
        'geometry_msgs/msg/Pose[3] fixed',
        'std_msgs/ColorRGBA color',
        'float64[] data',
    ])
    assert ros_interfaces.msg_dependencies(text, 'geometry_msgs') == [
        'geometry_msgs/Point', 'geometry_msgs/Point32', 'geometry_msgs/Pose',
        'std_msgs/ColorRGBA', 'std_msgs/Header']


def test_qos_yaml_has_rosbag2_fields():
    """The QoS helpers emit the nine rosbag2 keys with the requested policies."""
    (profile,) = yaml.safe_load(bag_metadata.latched_qos_yaml())
    assert list(profile) == ['history', 'depth', 'reliability', 'durability', 'deadline',
                             'lifespan', 'liveliness', 'liveliness_lease_duration',
                             'avoid_ros_namespace_conventions']
    assert (profile['reliability'], profile['durability'], profile['depth']) == (
        'reliable', 'transient_local', 1)
    (profile,) = yaml.safe_load(bag_metadata.best_effort_qos_yaml())
    assert (profile['reliability'], profile['history'], profile['depth']) == (
        'best_effort', 'keep_last', 10)
    assert profile['deadline'] == bag_metadata.INFINITE_DURATION


def expected_after_cut(finished_mcap, cut):
    """Return the log times of the messages in chunks that end before byte ``cut``."""
    with open(finished_mcap, 'rb') as stream:
        summary = make_reader(stream).get_summary()
    complete = [c for c in summary.chunk_indexes
                if c.chunk_start_offset + c.chunk_length <= cut]
    last = max(c.message_end_time for c in complete)
    return [t for _, _, t in message_plan(200) if t <= last], len(complete)


def test_truncated_bag_is_repaired(tmp_path):
    """A file cut after some chunks is repaired into a bag holding the complete chunks."""
    bag = record(tmp_path / 'full', 200, chunk_size=2048)
    with open(bag.mcap_path, 'rb') as stream:
        data = stream.read()
    with open(bag.mcap_path, 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    assert len(chunks) > 4
    cut = chunks[3].chunk_start_offset + chunks[3].chunk_length // 2
    expected, complete = expected_after_cut(bag.mcap_path, cut)
    assert complete == 3
    broken = tmp_path / 'broken.mcap'
    broken.write_bytes(data[:cut])
    count = bag_repair.repair_bag(str(broken), str(tmp_path / 'fixed'))
    assert count == len(expected)
    fixed_dir = tmp_path / 'fixed'
    assert [m.log_time_ns for m in read_ros2_messages(str(fixed_dir / 'fixed_0.mcap'))] == \
        expected
    rosbags_read = rosbags_messages(fixed_dir)
    assert [m[2] for m in rosbags_read] == expected
    with Reader(fixed_dir) as reader:
        digests = {c.topic: c.digest for c in reader.connections}
    assert digests['/giwc/path'] == ros_interfaces.type_hash('nav_msgs/msg/Path')


def test_unclosed_recording_is_repaired(tmp_path):
    """A recording never closed (a crash) keeps its finished chunks and is repairable."""
    recorder = record(tmp_path / 'crashed', 120, chunk_size=1024, close=False)
    snapshot = tmp_path / 'snapshot'
    shutil.copytree(recorder.path, snapshot)
    recorder.close()
    assert not (snapshot / 'metadata.yaml').exists()
    count = bag_repair.repair_bag(str(snapshot), str(tmp_path / 'repaired'))
    assert 0 < count < 120
    times = [m[2] for m in rosbags_messages(tmp_path / 'repaired')]
    assert times == [t for _, _, t in message_plan(120)][:count]


def test_repair_main_reports_and_fails_cleanly(tmp_path, capsys):
    """The CLI prints a one-line summary, and exits 1 with a message on unreadable input."""
    bag = record(tmp_path / 'ok', 8)
    assert bag_repair.repair_main([bag.path, str(tmp_path / 'copy')]) == 0
    assert 'wrote 8 messages' in capsys.readouterr().out
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'not an mcap file at all')
    assert bag_repair.repair_main([str(junk), str(tmp_path / 'out')]) == 1
    assert 'not an MCAP file' in capsys.readouterr().err
    assert bag_repair.repair_main([str(tmp_path / 'missing'), str(tmp_path / 'out2')]) == 1


def test_unknown_type_raises(tmp_path):
    """Adding a topic of an unknown or malformed type raises RecordingError."""
    with recording.BagRecorder(str(tmp_path / 'bag')) as recorder:
        with pytest.raises(RecordingError, match='unknown message type'):
            recorder.add_topic('/x', 'no_such_msgs/msg/Thing')
        with pytest.raises(RecordingError):
            recorder.add_topic('/x', 'not a type')
    with pytest.raises(RecordingError):
        ros_interfaces.type_hash('std_msgs/msg/NoSuchType')


def test_write_after_close_raises(tmp_path):
    """Writing or adding topics after close raises; close itself is idempotent."""
    recorder = recording.BagRecorder(str(tmp_path / 'bag'))
    recorder.add_topic('/path', 'nav_msgs/msg/Path')
    recorder.close()
    recorder.close()
    with pytest.raises(RecordingError, match='closed'):
        recorder.write('/path', serialize_message(make_path(0)), T0)
    with pytest.raises(GiwcPlannerError):
        recorder.add_topic('/other', 'nav_msgs/msg/Path')


def test_bad_writes_raise(tmp_path):
    """Unknown topics, negative times, non-bytes data and type clashes raise RecordingError."""
    with recording.BagRecorder(str(tmp_path / 'bag')) as recorder:
        recorder.add_topic('/path', 'nav_msgs/msg/Path')
        with pytest.raises(RecordingError):
            recorder.write('/unknown', b'\x00\x01\x00\x00', T0)
        with pytest.raises(RecordingError):
            recorder.write('/path', b'\x00\x01\x00\x00', -1)
        with pytest.raises(RecordingError):
            recorder.write('/path', 'text', T0)
        with pytest.raises(RecordingError):
            recorder.add_topic('/path', 'geometry_msgs/msg/PoseArray')
        assert recorder.add_topic('/path', 'nav_msgs/msg/Path') == recorder.add_topic(
            '/path', 'nav_msgs/msg/Path')
        assert recorder.message_count == 0


def test_unwritable_directory_raises(tmp_path):
    """Creating a bag where even root may not write raises RecordingError naming the path."""
    # Permission bits do not stop root; sysfs refuses new directories to everyone. Off
    # Linux, a read-only directory stands in (effective for non-root users).
    target = Path('/sys/giwc_planner_bag')
    if not Path('/sys/kernel').is_dir():
        locked = tmp_path / 'locked'
        locked.mkdir(mode=0o500)
        target = locked / 'bag'
    with pytest.raises(RecordingError, match='giwc_planner_bag|locked'):
        recording.BagRecorder(str(target))


def test_existing_path_raises(tmp_path):
    """A bag path that is a file or a non-empty directory is refused."""
    (tmp_path / 'file').write_text('x')
    with pytest.raises(RecordingError, match='already exists'):
        recording.BagRecorder(str(tmp_path / 'file'))


def test_uncreatable_directory_raises(tmp_path):
    """A bag path below a regular file fails with a RecordingError naming the path."""
    (tmp_path / 'file').write_text('x')
    with pytest.raises(RecordingError, match='cannot create bag .*file/bag'):
        recording.BagRecorder(str(tmp_path / 'file' / 'bag'))


class FullDisk:
    """Stand-in for a file on a full disk: every flush fails with ENOSPC."""

    def __init__(self, stream):
        self.stream = stream

    def flush(self):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    def fileno(self):
        return self.stream.fileno()

    def tell(self):
        return self.stream.tell()

    def close(self):
        self.stream.close()


def test_full_disk_is_wrapped(tmp_path):
    """An OSError from the file system during a write becomes a RecordingError with the path."""
    recorder = recording.BagRecorder(str(tmp_path / 'bag'))
    recorder.add_topic('/path', 'nav_msgs/msg/Path')
    recorder._file._stream = FullDisk(recorder._file._stream)
    with pytest.raises(RecordingError, match='bag_0.mcap.*No space left'):
        recorder.write('/path', serialize_message(make_path(1)), T0)
    with pytest.raises(RecordingError, match='No space left'):
        recorder.close()
    recorder.close()
