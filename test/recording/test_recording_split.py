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

"""Tests of bags split into several .mcap files (BagRecorder split_bytes) and their repair."""

import os
from pathlib import Path
import shutil

from bag_test_helpers import (DIMS, dims_cdr, file_order, metadata_yaml, POSES, poses_cdr,
                              rosbags_read, STATUS, status_cdr, T0)
from giwc_planner.recording import bag_repair, RecordingError
from giwc_planner.recording.recorder import BagRecorder
from mcap.reader import make_reader
from mcap_ros2.reader import read_ros2_messages
import pytest
from rosbags.rosbag2 import Reader
import yaml

SPLIT = 24 * 1024
STEP = 1_000_000


def record_split(path, count, split=SPLIT, close=True):
    """Record ``count`` statuses of about 1.5 kB (and one input pair) with a small split."""
    bag = BagRecorder(str(path), split_bytes=split, chunk_size=4096)
    for topic in (POSES, DIMS, STATUS):
        bag.add_topic(*topic)
    bag.write_batch([(POSES[0], poses_cdr(), T0), (DIMS[0], dims_cdr(), T0)])
    for i in range(count):
        bag.write(STATUS[0], status_cdr(f'planned {i}', 1500), T0 + (i + 1) * STEP)
    if close:
        bag.close()
    return bag


def data_end(mcap_path):
    """Return the end offset of the last chunk's message indexes in a finished file."""
    with open(mcap_path, 'rb') as stream:
        chunks = make_reader(stream).get_summary().chunk_indexes
    return max(c.chunk_start_offset + c.chunk_length + c.message_index_length for c in chunks)


def test_bag_splits_into_files_listed_in_metadata(tmp_path):
    """Files roll over at split_bytes; metadata.yaml lists each with its own count and times."""
    bag = record_split(tmp_path / 'seq', 60)
    assert bag.file_count >= 3
    names = [os.path.basename(p) for p in bag.mcap_paths]
    assert names == [f'seq_{k}.mcap' for k in range(bag.file_count)]
    meta = metadata_yaml(bag.path)
    assert meta['relative_file_paths'] == names
    assert [f['path'] for f in meta['files']] == names
    assert sum(f['message_count'] for f in meta['files']) == meta['message_count'] == 62
    for item, path in zip(meta['files'], bag.mcap_paths):
        times = [t for _, t, _ in file_order(path)]
        assert item['message_count'] == len(times)
        assert item['starting_time']['nanoseconds_since_epoch'] == min(times)
        assert item['duration']['nanoseconds'] == max(times) - min(times)
        assert data_end(path) <= SPLIT


def test_rosbags_reads_split_bag_as_one(tmp_path):
    """Rosbags reads every message of every file once, in order, with the totals per topic."""
    bag = record_split(tmp_path / 'seq', 60)
    read = rosbags_read(bag.path)
    assert [t for _, _, t, _ in read] == [T0, T0] + [T0 + (i + 1) * STEP for i in range(60)]
    assert [m.status[0].values[0].value for topic, _, _, m in read if topic == STATUS[0]] == [
        f'planned {i}' for i in range(60)]
    with Reader(Path(bag.path)) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts == {POSES[0]: 1, DIMS[0]: 1, STATUS[0]: 60}


def test_every_file_is_self_contained(tmp_path):
    """Each file has every schema and channel and decodes alone with mcap_ros2."""
    bag = record_split(tmp_path / 'seq', 60)
    total = 0
    for path in bag.mcap_paths:
        with open(path, 'rb') as stream:
            summary = make_reader(stream).get_summary()
        assert {c.topic for c in summary.channels.values()} == {POSES[0], DIMS[0], STATUS[0]}
        total += len(list(read_ros2_messages(path)))
        with open(path, 'rb') as stream:
            record = {m.name: m.metadata for m in make_reader(stream).iter_metadata()}
        listed = yaml.safe_load(record['rosbag2']['serialized_metadata'])['relative_file_paths']
        assert listed[-1] == os.path.basename(path)   # the bag up to this file
    assert total == 62
    assert listed == metadata_yaml(bag.path)['relative_file_paths']


def test_sequence_numbers_continue_across_files(tmp_path):
    """Sequence numbers count from 0 per topic and go on across the files of a bag."""
    bag = record_split(tmp_path / 'seq', 60)
    sequences = [s for path in bag.mcap_paths for topic, _, s in file_order(path)
                 if topic == STATUS[0]]
    assert sequences == list(range(60))


def test_message_larger_than_split_gets_its_own_file(tmp_path):
    """A message bigger than split_bytes is written whole, alone in a file; nothing loops."""
    with BagRecorder(str(tmp_path / 'big'), split_bytes=2048, max_message_bytes=0) as bag:
        bag.add_topic(*STATUS)
        for i in range(3):
            bag.write(STATUS[0], status_cdr(str(i), 5000), T0 + i)
    assert bag.file_count == 3
    assert [len(file_order(p)) for p in bag.mcap_paths] == [1, 1, 1]


def test_split_below_minimum_raises(tmp_path):
    """split_bytes between 1 and 1023 is refused (rosbag2's MCAP minimum is 1024)."""
    with pytest.raises(RecordingError, match='1024'):
        BagRecorder(str(tmp_path / 'bag'), split_bytes=100)


def test_crash_in_second_file_keeps_first_readable_and_repairs_all(tmp_path):
    """Killed during file 2: rosbags reads the finished files, repair recovers the rest too."""
    bag = record_split(tmp_path / 'seq', 40, close=False)
    assert bag.file_count >= 2
    bag.flush()
    crashed = tmp_path / 'crashed'
    shutil.copytree(bag.path, crashed / 'seq')
    bag.close()
    listed = metadata_yaml(crashed / 'seq')['relative_file_paths']
    assert len(listed) == bag.file_count - 1
    finished = sum(len(file_order(crashed / 'seq' / name)) for name in listed)
    assert len(rosbags_read(crashed / 'seq')) == finished < 42
    count = bag_repair.repair_bag(str(crashed / 'seq'), str(tmp_path / 'fixed'))
    assert count == 42
    assert [t for _, _, t, _ in rosbags_read(tmp_path / 'fixed')] == [
        t for _, _, t, _ in rosbags_read(bag.path)]
