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

"""The node's recording layer, without a ROS graph (giwc_planner/ros/run_recording.py)."""

import time

from giwc_planner.recording import EXCERPT_TOPIC, InputMessage, RecordingLimits, REJECTED_KEY
from giwc_planner.ros.run_recording import (EXCERPT_BUDGET, EXCERPT_BURST, EXCERPT_RATE,
                                            RunRecording)
from rosbags.rosbag2 import Reader

DIMS = ('/contact_sequence/dims', 'std_msgs/msg/Float64MultiArray')


def test_a_flood_of_rejected_inputs_is_recorded_at_the_excerpt_rate(tmp_path):
    """Past the burst, excerpts are recorded at EXCERPT_RATE; the rest are counted."""
    errors, dropped = [], []
    recording = RunRecording(None, str(tmp_path), RecordingLimits(), errors.append,
                             dropped.append)
    begin = time.monotonic()
    paths = [recording.write_rejected(DIMS[0], DIMS[1], bytes(64), 1_000 + k,
                                      'bad_input: magic') for k in range(1000)]
    elapsed = time.monotonic() - begin
    recording.close()
    written = [path for path in paths if path is not None]
    assert errors == []
    assert EXCERPT_BURST <= len(written) <= EXCERPT_BURST + EXCERPT_RATE * elapsed + 1
    assert recording.excerpts_dropped == sum(dropped) == 1000 - len(written)
    (bag,) = set(written)  # all in the one bag of rejected inputs
    with Reader(bag) as reader:
        assert [c.topic for c in reader.connections] == [EXCERPT_TOPIC]
        assert reader.message_count == len(written)


def test_the_excerpt_rate_refills(tmp_path):
    """After a pause, a new burst is recorded again."""
    recording = RunRecording(None, str(tmp_path), RecordingLimits(), lambda text: None)
    try:
        begin = time.monotonic()
        for _ in range(EXCERPT_BURST + 20):
            recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 1, 'bad_input: magic')
        refilled = EXCERPT_RATE * (time.monotonic() - begin)
        assert recording.excerpts_dropped >= 20 - refilled - 1
        time.sleep(EXCERPT_BURST / EXCERPT_RATE)
        before = recording.excerpts_dropped
        for _ in range(EXCERPT_BURST - 5):
            assert recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 2,
                                            'bad_input: magic') is not None
        assert recording.excerpts_dropped == before
    finally:
        recording.close()


def test_the_run_records_at_most_its_excerpt_budget(tmp_path):
    """Past EXCERPT_BUDGET excerpts in a run, rejected inputs are only counted."""
    recording = RunRecording(None, str(tmp_path), RecordingLimits(), lambda text: None)
    try:
        recording.excerpts_recorded = EXCERPT_BUDGET - 3  # as after a long flood
        written = [recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 1, 'bad_input: x')
                   for _ in range(10)]
        assert sum(path is not None for path in written) == 3
        assert (recording.excerpts_recorded, recording.excerpts_dropped) == (EXCERPT_BUDGET, 7)
    finally:
        recording.close()


def test_rejected_inputs_do_not_keep_a_sequence_bag_open(tmp_path):
    """Only records into the bag of rejected inputs count as its activity."""
    recording = RunRecording(None, str(tmp_path), RecordingLimits(), lambda text: None)
    try:
        recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 1, 'bad_input: x')
        assert recording.key is REJECTED_KEY
        rejected_activity = recording.last_write_s
        assert recording.begin(('seq', 1), 'seq', [InputMessage(*DIMS, bytes(8), 2)])
        time.sleep(0.01)
        recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 3, 'bad_input: x')
        assert recording.key == ('seq', 1)
        assert recording.last_write_s == rejected_activity  # the sequence's bag: not kept
        # A record keyed to another sequence is not written into this one's bag.
        assert not recording.write(('seq', 2), '/com_path', 'nav_msgs/msg/Path', b'', 4)
        assert recording.write(('seq', 1), '/com_path', 'nav_msgs/msg/Path', bytes(28), 4)
    finally:
        recording.close()
