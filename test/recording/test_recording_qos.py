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

"""Tests of the offered QoS YAML helpers (giwc_planner.recording.bag_metadata) in bags."""

from bag_test_helpers import POSES, poses_cdr, rosbags_read, T0
from giwc_planner.recording import bag_metadata, RecordingError
from giwc_planner.recording.recorder import BagRecorder
from mcap.reader import make_reader
import pytest
from rclpy.duration import Duration
from rclpy.qos import (DurabilityPolicy, HistoryPolicy, LivelinessPolicy, QoSProfile,
                       ReliabilityPolicy)
from rosbags.rosbag2 import Reader
import yaml

CALLER_YAML = """
- depth: 3
  history: 1
  reliability: 2
  durability: TRANSIENT_LOCAL
  deadline: {sec: 0, nsec: 5000000}
  lifespan: {sec: 9223372036, nsec: 854775807}
  liveliness: automatic
  liveliness_lease_duration: {sec: 9223372036, nsec: 854775807}
  avoid_ros_namespace_conventions: false
"""


def test_caller_yaml_is_normalized_to_rosbag2_form():
    """Ints, upper-case names and any key order become rosbag2's names in rosbag2's order."""
    text = bag_metadata.normalize_qos_profiles_yaml(CALLER_YAML)
    (profile,) = yaml.safe_load(text)
    assert list(profile) == list(bag_metadata.QOS_PROFILE_KEYS)
    assert (profile['history'], profile['reliability'], profile['durability']) == (
        'keep_last', 'best_effort', 'transient_local')
    assert profile['deadline'] == {'sec': 0, 'nsec': 5_000_000}
    assert bag_metadata.normalize_qos_profiles_yaml(text) == text
    assert bag_metadata.normalize_qos_profiles_yaml(bag_metadata.LATCHED_QOS) == \
        bag_metadata.LATCHED_QOS
    assert bag_metadata.normalize_qos_profiles_yaml('') == ''


def test_rclpy_publisher_qos_converts():
    """Publisher QoSProfile objects of rclpy (graph queries give them) become the YAML list."""
    first = QoSProfile(depth=7, history=HistoryPolicy.KEEP_LAST,
                       reliability=ReliabilityPolicy.BEST_EFFORT,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL,
                       deadline=Duration(seconds=1, nanoseconds=5),
                       liveliness=LivelinessPolicy.MANUAL_BY_TOPIC)
    second = QoSProfile(depth=10)
    profiles = yaml.safe_load(bag_metadata.qos_profiles_yaml_from_endpoints([first, second]))
    assert [(p['depth'], p['reliability'], p['durability'], p['liveliness']) for p in profiles] \
        == [(7, 'best_effort', 'transient_local', 'manual_by_topic'),
            (10, 'reliable', 'volatile', 'system_default')]
    assert profiles[0]['deadline'] == {'sec': 1, 'nsec': 5}
    assert bag_metadata.qos_profiles_yaml_from_endpoints([]) == ''


def test_bad_qos_yaml_raises():
    """Non-YAML, non-list, unknown policies, negative depth or missing keys raise."""
    for bad in ('[unclosed', 'depth: 3', CALLER_YAML.replace('reliability: 2', 'reliability: 9'),
                CALLER_YAML.replace('depth: 3', 'depth: -1'),
                CALLER_YAML.replace('  liveliness: automatic\n', '')):
        with pytest.raises(RecordingError):
            bag_metadata.normalize_qos_profiles_yaml(bad)
    with pytest.raises(RecordingError):
        bag_metadata.normalize_qos_profiles_yaml(None)


def test_bag_records_caller_qos_readably(tmp_path):
    """The caller's QoS lands in channel metadata and metadata.yaml; rosbags reads it back."""
    with BagRecorder(str(tmp_path / 'bag')) as bag:
        bag.add_topic(*POSES, qos_profiles_yaml=CALLER_YAML)
        bag.write(POSES[0], poses_cdr(), T0)
    with open(bag.mcap_path, 'rb') as stream:
        (channel,) = make_reader(stream).get_summary().channels.values()
    assert channel.metadata['offered_qos_profiles'] == \
        bag_metadata.normalize_qos_profiles_yaml(CALLER_YAML)
    with Reader(bag.path) as reader:
        (qos,) = reader.connections[0].ext.offered_qos_profiles
    assert (qos.reliability.name, qos.durability.name, qos.depth) == (
        'BEST_EFFORT', 'TRANSIENT_LOCAL', 3)
    assert len(rosbags_read(bag.path)) == 1


def test_bad_qos_is_refused_by_add_topic(tmp_path):
    """add_topic refuses an offered QoS string that is not rosbag2's format."""
    with BagRecorder(str(tmp_path / 'bag')) as bag:
        with pytest.raises(RecordingError):
            bag.add_topic(*POSES, qos_profiles_yaml='reliable')
