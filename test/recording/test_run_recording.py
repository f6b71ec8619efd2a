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

from giwc_planner.recording import EXCERPT_TOPIC, RecordingLimits
from giwc_planner.ros.run_recording import EXCERPT_BURST, EXCERPT_RATE, RunRecording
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
        for _ in range(EXCERPT_BURST + 10):
            recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 1, 'bad_input: magic')
        assert recording.excerpts_dropped >= 9
        time.sleep(EXCERPT_BURST / EXCERPT_RATE)
        before = recording.excerpts_dropped
        for _ in range(EXCERPT_BURST - 5):
            assert recording.write_rejected(DIMS[0], DIMS[1], bytes(8), 2,
                                            'bad_input: magic') is not None
        assert recording.excerpts_dropped == before
    finally:
        recording.close()
