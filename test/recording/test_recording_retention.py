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

"""Tests of the retention of a recording directory (giwc_planner.recording.retention)."""

import os

from bag_test_helpers import STATUS, status_cdr, T0
from giwc_planner.recording import limits, RecordingError, retention
from giwc_planner.recording.recorder import BagRecorder
import pytest


def make_bag(root, name, age_s, size=0, close=True):
    """Record a finished bag ``name`` of about ``size`` bytes, last modified ``age_s`` ago."""
    bag = BagRecorder(str(root / name))
    bag.add_topic(*STATUS)
    bag.write(STATUS[0], status_cdr('planned', size), T0)
    if close:
        bag.close()
        set_age(root / name, age_s)
    return bag


def set_age(path, age_s):
    """Set the modification time of every file of a directory to ``age_s`` seconds ago."""
    when = 1_700_000_000 - age_s
    for name in os.listdir(path):
        os.utime(path / name, (when, when))


def names(paths):
    """Return the base names of paths."""
    return [os.path.basename(path) for path in paths]


def test_max_bags_removes_oldest_first_and_keeps_current(tmp_path):
    """Past max_bags the oldest bags go first; the kept (current) one stays though oldest."""
    for i, name in enumerate(['a', 'b', 'c', 'd', 'e']):
        make_bag(tmp_path, name, age_s=100 - i)       # a is the oldest
    removed = retention.enforce_retention(str(tmp_path), max_bytes=0, max_bags=2,
                                          keep=[str(tmp_path / 'a')])
    assert names(removed) == ['b', 'c', 'd']
    assert sorted(os.listdir(tmp_path)) == ['a', 'e']


def test_max_bytes_bounds_the_total(tmp_path):
    """Past max_bytes, bags are removed oldest first until the total fits."""
    for i, name in enumerate(['a', 'b', 'c', 'd']):
        make_bag(tmp_path, name, age_s=100 - i, size=20_000)
    sizes = {bag.path: bag.size_bytes for bag in retention.list_bags(str(tmp_path))}
    bound = sum(sizes.values()) - min(sizes.values()) - 1   # forces two removals
    removed = retention.enforce_retention(str(tmp_path), max_bytes=bound, max_bags=0)
    assert names(removed) == ['a', 'b']
    assert sum(bag.size_bytes for bag in retention.list_bags(str(tmp_path))) <= bound


def test_zero_bounds_mean_unbounded(tmp_path):
    """max_bytes=0 and max_bags=0 remove nothing."""
    for i in range(3):
        make_bag(tmp_path, f'bag{i}', age_s=i)
    assert retention.enforce_retention(str(tmp_path), max_bytes=0, max_bags=0) == []
    assert len(os.listdir(tmp_path)) == 3


def test_foreign_files_and_directories_are_never_touched(tmp_path):
    """Only directories that are all ours go: other files, links and bags stay."""
    make_bag(tmp_path, 'ours', age_s=10)
    sqlite = tmp_path / 'sqlite_bag'
    sqlite.mkdir()
    (sqlite / 'metadata.yaml').write_text(
        'rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n')
    (sqlite / 'sqlite_bag_0.db3').write_bytes(b'x')
    extra = make_bag(tmp_path, 'with_notes', age_s=1000).path
    with open(os.path.join(extra, 'notes.txt'), 'w') as stream:
        stream.write('mine')
    renamed = tmp_path / 'renamed'
    renamed.mkdir()
    (renamed / 'other_0.mcap').write_bytes(b'\x89MCAP0\r\n')
    nested = make_bag(tmp_path, 'nested', age_s=1000).path
    os.mkdir(os.path.join(nested, 'sub'))
    (tmp_path / 'loose.mcap').write_bytes(b'data')
    os.symlink(tmp_path / 'ours', tmp_path / 'link_to_ours')
    set_age(tmp_path, 5000)
    removed = retention.enforce_retention(str(tmp_path), max_bytes=1, max_bags=1)
    assert names(removed) == ['ours']
    assert sorted(os.listdir(tmp_path)) == ['link_to_ours', 'loose.mcap', 'nested',
                                            'renamed', 'sqlite_bag', 'with_notes']
    assert os.listdir(extra) != [] and os.path.isfile(os.path.join(extra, 'notes.txt'))


def test_crashed_bag_without_metadata_counts_as_ours(tmp_path):
    """A bag cut short (only <name>_0.mcap) is ours: it counts and is removed when oldest."""
    crashed = make_bag(tmp_path, 'crashed', age_s=0, close=False)
    crashed.flush()
    assert os.listdir(crashed.path) == ['crashed_0.mcap']
    make_bag(tmp_path, 'new', age_s=0)
    crashed.close()
    os.unlink(os.path.join(crashed.path, 'metadata.yaml'))
    set_age(tmp_path / 'crashed', 500)
    assert names(b.path for b in retention.list_bags(str(tmp_path))) == ['crashed', 'new']
    assert names(retention.enforce_retention(str(tmp_path), max_bags=1)) == ['crashed']


def test_open_bag_of_this_process_is_never_removed(tmp_path):
    """A bag still being written is kept even when not named in keep."""
    writing = make_bag(tmp_path, 'writing', age_s=0, close=False)
    writing.flush()
    set_age(tmp_path / 'writing', 1000)
    make_bag(tmp_path, 'done', age_s=10)
    assert names(retention.enforce_retention(str(tmp_path), max_bags=1)) == ['done']
    writing.close()
    assert os.path.isdir(writing.path)


def test_missing_root_and_bad_bounds(tmp_path):
    """A missing root holds no bag; negative bounds and a file as root raise RecordingError."""
    assert retention.enforce_retention(str(tmp_path / 'missing'), 1, 1) == []
    with pytest.raises(RecordingError):
        retention.enforce_retention(str(tmp_path), max_bytes=-1)
    (tmp_path / 'file').write_text('x')
    with pytest.raises(RecordingError):
        retention.enforce_retention(str(tmp_path / 'file'), max_bags=1)


def test_limits_defaults_and_parameters():
    """Defaults are 1 MiB, 256 B, 64 MiB, 2 GiB, 1000 bags; parameters override and are checked."""
    default = limits.RecordingLimits()
    assert (default.max_message_bytes, default.excerpt_bytes, default.split_bytes,
            default.max_bytes, default.max_bags) == (2 ** 20, 256, 64 * 2 ** 20, 2 * 2 ** 30,
                                                     1000)
    custom = limits.RecordingLimits.from_parameters(
        {'record_max_bytes': 0, 'record_max_bags': 5, 'record_split_bytes': 4096,
         'unrelated': 'x'})
    assert (custom.max_bytes, custom.max_bags, custom.split_bytes) == (0, 5, 4096)
    for bad in ({'record_max_bags': -1}, {'record_split_bytes': 10},
                {'record_excerpt_bytes': 5000}, {'record_max_bytes': 1.5}):
        with pytest.raises(RecordingError):
            limits.RecordingLimits.from_parameters(bad)


def test_index_passes_read_only_new_bags_and_rescan_for_the_rest(tmp_path):
    """Between full listings the index sees the bags it is told of; others at the next one."""
    for i, name in enumerate(['a', 'b', 'c']):
        make_bag(tmp_path, name, age_s=100 - i)
    index = retention.RetentionIndex(str(tmp_path), max_bytes=0, max_bags=3, rescan_every=3)
    assert index.enforce() == []                       # pass 1: full listing, 3 bags
    make_bag(tmp_path, 'd', age_s=50)
    assert names(index.enforce(finished=[str(tmp_path / 'd')])) == ['a']   # pass 2
    make_bag(tmp_path, 'x', age_s=40)                   # another program's bag: not told
    open_bag = make_bag(tmp_path, 'e', age_s=0, close=False)  # open in this process: seen
    assert names(index.enforce(keep=[str(tmp_path / 'e')])) == ['b']      # pass 3
    assert sorted(os.listdir(tmp_path)) == ['c', 'd', 'e', 'x']
    open_bag.close()
    set_age(tmp_path / 'e', 0)
    # Pass 4 lists the directory again: x counts now, and the oldest goes.
    assert names(index.enforce()) == ['c']
    assert sorted(os.listdir(tmp_path)) == ['d', 'e', 'x']


def test_index_forgets_bags_removed_by_others(tmp_path):
    """A bag gone from the directory is dropped from the index, never counted or removed."""
    for i, name in enumerate(['a', 'b', 'c']):
        make_bag(tmp_path, name, age_s=100 - i)
    index = retention.RetentionIndex(str(tmp_path), max_bytes=0, max_bags=3, rescan_every=8)
    assert index.enforce() == []
    for name in os.listdir(tmp_path / 'a'):
        os.unlink(tmp_path / 'a' / name)
    os.rmdir(tmp_path / 'a')
    make_bag(tmp_path, 'd', age_s=10)
    # a is in the index but gone: it is dropped and not counted, so b, c and d fit.
    assert index.enforce(finished=[str(tmp_path / 'd')]) == []
    make_bag(tmp_path, 'e', age_s=5)
    assert names(index.enforce(finished=[str(tmp_path / 'e')])) == ['b']
    assert sorted(os.listdir(tmp_path)) == ['c', 'd', 'e']
    with pytest.raises(RecordingError, match='rescan_every'):
        retention.RetentionIndex(str(tmp_path), rescan_every=0)


def test_index_keeps_a_bag_written_since_it_was_listed(tmp_path):
    """An old bag that another program writes to again is not removed on a stale age."""
    for i, name in enumerate(['a', 'b']):
        make_bag(tmp_path, name, age_s=100 - i)
    index = retention.RetentionIndex(str(tmp_path), max_bytes=0, max_bags=2, rescan_every=8)
    assert index.enforce() == []
    with open(tmp_path / 'a' / 'a_0.mcap', 'ab') as stream:  # a is being written again
        stream.write(b'\0' * 100)
    make_bag(tmp_path, 'c', age_s=10)
    # The index still has a as the oldest, but it changed: b goes instead.
    assert names(index.enforce(finished=[str(tmp_path / 'c')])) == ['b']
    assert sorted(os.listdir(tmp_path)) == ['a', 'c']
