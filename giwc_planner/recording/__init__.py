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
Recording runs to MCAP in rosbag2's layout, in plain Python.

The writer (:class:`BagRecorder`: size cap, excerpts, split files, exit safety net), the
recorder of continuous re-planning (:class:`SequenceRecorder`: one bag per sequence), the
retention of a recording directory (:func:`enforce_retention`), the bag metadata and QoS
YAML (:mod:`.bag_metadata`), and the repair of bags cut short (:func:`repair_bag`,
``giwc-bag-repair``).
"""

from .bag_metadata import (BEST_EFFORT_QOS, DEFAULT_QOS, LATCHED_QOS,
                           normalize_qos_profiles_yaml, QOS_BY_KIND,
                           qos_profiles_yaml_from_endpoints)
from .bag_repair import repair_bag
from .errors import RecordingError, RecordingWarning
from .excerpts import build_excerpt, EXCERPT_TOPIC, EXCERPT_TYPE
from .limits import (DEFAULT_MAX_MESSAGE_BYTES, DEFAULT_RECORD_MAX_BAGS,
                     DEFAULT_RECORD_MAX_BYTES, DEFAULT_SPLIT_BYTES, RecordingLimits)
from .open_bags import finish_open_bags, open_bag_paths
from .recorder import BagRecorder
from .retention import enforce_retention, list_bags, RetentionIndex
from .sequence_recorder import InputMessage, new_bag_path, REJECTED_KEY, SequenceRecorder

__all__ = [
    'BagRecorder',
    'BEST_EFFORT_QOS',
    'build_excerpt',
    'DEFAULT_MAX_MESSAGE_BYTES',
    'DEFAULT_QOS',
    'DEFAULT_RECORD_MAX_BAGS',
    'DEFAULT_RECORD_MAX_BYTES',
    'DEFAULT_SPLIT_BYTES',
    'enforce_retention',
    'EXCERPT_TOPIC',
    'EXCERPT_TYPE',
    'finish_open_bags',
    'InputMessage',
    'LATCHED_QOS',
    'list_bags',
    'new_bag_path',
    'normalize_qos_profiles_yaml',
    'open_bag_paths',
    'QOS_BY_KIND',
    'qos_profiles_yaml_from_endpoints',
    'RecordingError',
    'RecordingLimits',
    'RecordingWarning',
    'REJECTED_KEY',
    'repair_bag',
    'RetentionIndex',
    'SequenceRecorder',
]
