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

"""Tests of continuous re-planning recording (giwc_planner.recording.sequence_recorder)."""

import os
import shutil
import threading
import time

from bag_test_helpers import (DIMS, dims_cdr, file_order, metadata_yaml, POSES, poses_cdr,
                              rosbags_read, STATUS, status_cdr, T0)
from giwc_planner.recording import (EXCERPT_TOPIC, InputMessage, LATCHED_QOS,
                                    open_bag_paths, RecordingError, RecordingLimits,
                                    SequenceRecorder)
from giwc_planner.recording import sequence_recorder
from giwc_planner.recording.bag_repair import repair_bag
from giwc_planner.recording.sequence_recorder import MAX_PENDING, REJECTED_KEY
import pytest
from rosbags.rosbag2 import Reader

PATH = ('/com_path', 'nav_msgs/msg/Path')
MS = 1_000_000


def inputs(stamp, poses_ns, dims_ns):
    """Return the two input halves of a sequence with their arrival times."""
    return [InputMessage(POSES[0], POSES[1], poses_cdr(stamp_s=stamp), poses_ns),
            InputMessage(DIMS[0], DIMS[1], dims_cdr(), dims_ns)]


def replan(recorder, now_ns, event='planned'):
    """Record one re-plan's status."""
    recorder.write(STATUS[0], STATUS[1], status_cdr(event), now_ns)


def test_one_bag_per_sequence_inputs_once(tmp_path):
    """Re-plans of one sequence share its bag; inputs are recorded once; a new key opens a bag."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        assert recorder.begin(1, 'seq_1', inputs(1, T0, T0 + MS))
        for k in range(3):
            assert not recorder.begin(1, 'seq_1', inputs(1, T0, T0 + MS))
            replan(recorder, T0 + (10 + k) * MS)
        first = recorder.bag.path
        assert recorder.begin(2, 'seq_2', inputs(2, T0 + 50 * MS, T0 + 51 * MS))
        replan(recorder, T0 + 60 * MS)
        second = recorder.bag.path
    assert sorted(os.listdir(tmp_path)) == sorted([os.path.basename(first),
                                                   os.path.basename(second)])
    topics = [topic for topic, _, _, _ in rosbags_read(first)]
    assert topics == [POSES[0], DIMS[0]] + [STATUS[0]] * 3
    assert [topic for topic, _, _, _ in rosbags_read(second)] == [POSES[0], DIMS[0], STATUS[0]]
    assert open_bag_paths() == []


def test_inputs_written_in_arrival_order(tmp_path):
    """Dims arriving before the PoseArray are written first: file log times never go back."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(1, 'seq', inputs(1, poses_ns=T0 + 5 * MS, dims_ns=T0 + 2 * MS))
        replan(recorder, T0 + 9 * MS)
        bag = recorder.bag
    order = file_order(bag.mcap_path)
    assert [topic for topic, _, _ in order] == [DIMS[0], POSES[0], STATUS[0]]
    times = [time for _, time, _ in order]
    assert times == sorted(times)
    assert bag.out_of_order_count == 0
    assert [seq for _, _, seq in order] == [0, 0, 0]


def test_out_of_order_writes_are_kept_and_counted(tmp_path):
    """The writer never reorders what it is given; a log time going back is counted."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(1, 'seq')
        replan(recorder, T0 + 9 * MS, 'late')
        replan(recorder, T0 + 3 * MS, 'early')
        bag = recorder.bag
    assert [time for _, time, _ in file_order(bag.mcap_path)] == [T0 + 9 * MS, T0 + 3 * MS]
    assert bag.out_of_order_count == 1


def test_input_qos_given_per_channel(tmp_path):
    """An input's offered QoS given by the caller is what rosbags reports for that topic."""
    items = [item._replace(qos_profiles_yaml=LATCHED_QOS) if item.topic == POSES[0] else item
             for item in inputs(1, T0, T0)]
    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(1, 'seq', items)
        path = recorder.bag.path
    with Reader(path) as reader:
        qos = {c.topic: c.ext.offered_qos_profiles[0] for c in reader.connections}
    assert (qos[POSES[0]].durability.name, qos[POSES[0]].depth) == ('TRANSIENT_LOCAL', 1)
    assert (qos[DIMS[0]].durability.name, qos[DIMS[0]].depth) == ('VOLATILE', 10)


def test_long_sequence_splits_and_applies_retention(tmp_path):
    """A sequence past split_bytes goes on in new files of one bag; a split trims old bags."""
    limits = RecordingLimits(split_bytes=16 * 1024, max_bags=2, max_bytes=32 * 1024)
    with SequenceRecorder(str(tmp_path), limits) as recorder:
        for key in range(3):
            recorder.begin(key, f'old{key}', inputs(key, T0 + key, T0 + key))
        recorder.begin(9, 'long', inputs(9, T0 + 10 * MS, T0 + 10 * MS))
        recorder.sync()  # finishes and retention run on the recorder's thread
        # The open bag counts toward the bound: the newest finished one stays beside it.
        assert sorted(name.split('_')[0] for name in os.listdir(tmp_path)) == [
            'long', 'old2']
        for k in range(40):
            recorder.write(STATUS[0], STATUS[1], status_cdr(str(k), 1000), T0 + (20 + k) * MS)
        bag = recorder.bag
        assert bag.file_count >= 3
        recorder.sync()
        # Past 32 KiB in all, a split's retention pass removed old2; the open bag stays.
        assert sorted(name.split('_')[0] for name in os.listdir(tmp_path)) == ['long']
    assert sorted(name.split('_')[0] for name in os.listdir(tmp_path)) == ['long']
    meta = metadata_yaml(bag.path)
    assert meta['relative_file_paths'] == [os.path.basename(p) for p in bag.mcap_paths]
    assert len(rosbags_read(bag.path)) == 42


def test_start_up_retention_trims_the_directory(tmp_path):
    """Creating the recorder applies the bounds to bags left by earlier runs."""
    with SequenceRecorder(str(tmp_path), RecordingLimits(max_bags=0)) as recorder:
        for key in range(4):
            recorder.begin(key, f'run{key}', inputs(key, T0 + key, T0 + key))
    assert len(os.listdir(tmp_path)) == 4
    recorder = SequenceRecorder(str(tmp_path), RecordingLimits(max_bags=1))
    assert len(recorder.last_removed) == 3
    assert len(os.listdir(tmp_path)) == 1
    recorder.close()


def test_rejected_input_without_sequence_gets_own_bag(tmp_path):
    """A rejected input with no sequence open goes to a bag of its own, not a sequence's."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        path = recorder.write_rejected(DIMS[0], DIMS[1], b'\x00\x01', T0, 'bad_input: stamp')
        assert recorder.key is REJECTED_KEY and recorder.bag.path == path
        with pytest.raises(RecordingError, match='begin'):
            replan(recorder, T0)  # no sequence: a re-plan's record has no bag
    assert [(topic, typ) for topic, typ, _, _ in rosbags_read(path)] == [
        (EXCERPT_TOPIC, 'diagnostic_msgs/msg/DiagnosticArray')]
    with pytest.raises(RecordingError, match='closed'):
        recorder.begin(1, 'seq')


def test_inputs_rejected_together_share_one_bag(tmp_path):
    """A rejected sequence's two halves, with no sequence open, go to one bag."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        path = recorder.write_rejected_inputs(
            [(POSES[0], POSES[1], b'\x00\x01', T0), (DIMS[0], DIMS[1], b'\x02', T0 + 5)],
            'bad_input: mu', T0)
        assert recorder.key is REJECTED_KEY
    assert os.listdir(tmp_path) == [os.path.basename(path)]
    excerpts = list(rosbags_read(path))
    assert [topic for topic, _, _, _ in excerpts] == [EXCERPT_TOPIC, EXCERPT_TOPIC]
    assert [stamp for _, _, stamp, _ in excerpts] == [T0, T0 + 5]


def test_a_flood_of_rejected_inputs_fills_one_bag(tmp_path):
    """
    500 rejected inputs with no sequence open make one bag, not 500.

    A bag each would let a flood of bad messages push every earlier recording out through
    retention (record_max_bags). The bag is finished when a sequence's bag opens; later
    rejected inputs go into that sequence's bag.
    """
    with SequenceRecorder(str(tmp_path), RecordingLimits(max_bags=3)) as recorder:
        recorder.begin(1, 'kept', inputs(1, T0, T0))
        kept = recorder.bag.path
        recorder.end()
        for k in range(500):
            recorder.write_rejected(DIMS[0], DIMS[1], bytes([k % 256]) * 40, T0 + k * MS,
                                    'bad_input: magic')
        rejected = recorder.bag.path
        assert recorder.begin(2, 'next', inputs(2, T0 + 600 * MS, T0 + 600 * MS))
        recorder.write_rejected(DIMS[0], DIMS[1], b'\x00', T0 + 601 * MS, 'bad_input: magic')
        following = recorder.bag.path
    assert sorted(os.listdir(tmp_path)) == sorted(
        os.path.basename(path) for path in (kept, rejected, following))
    assert len(rosbags_read(rejected)) == 500
    topics = [topic for topic, _, _, _ in rosbags_read(following)]
    assert topics == [POSES[0], DIMS[0], EXCERPT_TOPIC]


def test_rejected_inputs_are_on_disk_as_they_come(tmp_path):
    """
    A crash loses no rejected input: each is in the file before the write returns.

    The open bag's file is copied as a ``kill -9`` would leave it (no summary) and repaired;
    every excerpt written so far is in the repaired bag, in a sequence's bag too.
    """
    with SequenceRecorder(str(tmp_path / 'rec')) as recorder:
        for k in range(3):
            recorder.write_rejected(DIMS[0], DIMS[1], bytes([k]) * 40, T0 + k * MS,
                                    'bad_input: magic')
        rejected = recorder.bag.path
        assert recorder.begin(1, 'seq', inputs(1, T0 + 10 * MS, T0 + 10 * MS))
        recorder.write_rejected(DIMS[0], DIMS[1], b'\x00' * 40, T0 + 11 * MS, 'bad_input: mu')
        sequence = recorder.bag.path
        recorder.sync()  # the rejected bag is finished; the sequence's is still open
        cut = tmp_path / 'cut'
        shutil.copytree(sequence, cut)  # what kill -9 leaves of the open bag
    assert len(rosbags_read(rejected)) == 3
    repaired = tmp_path / 'repaired'
    count = repair_bag(str(cut), str(repaired))
    topics = [topic for topic, _, _, _ in rosbags_read(str(repaired))]
    assert count == 3 and topics == [POSES[0], DIMS[0], EXCERPT_TOPIC], topics


def test_begin_returns_before_the_previous_bag_is_finished(tmp_path):
    """A new sequence's bag opens at once; bags waiting to be finished survive retention."""
    release = threading.Event()
    with SequenceRecorder(str(tmp_path), RecordingLimits(max_bags=1)) as recorder:
        recorder.begin(1, 'first', inputs(1, T0, T0))
        first = recorder.bag
        # Hold the first bag's file operations, as a slow disk would.
        held = first._io.submit(release.wait)
        try:
            assert recorder.begin(2, 'second', inputs(2, T0 + MS, T0 + MS))
            second = recorder.bag
            assert recorder.begin(3, 'third', inputs(3, T0 + 2 * MS, T0 + 2 * MS))
            replan(recorder, T0 + 3 * MS)
            third = recorder.bag
            # Neither retired bag is finished, and max_bags=1 removed neither.
            assert not first.finished and not second.finished
            assert sorted(os.listdir(tmp_path)) == sorted(
                os.path.basename(bag.path) for bag in (first, second, third))
        finally:
            release.set()
        held.wait(5.0)
        recorder.sync()
        assert first.finished and second.finished and not third.finished
        assert sorted(os.listdir(tmp_path)) == sorted(
            os.path.basename(bag.path) for bag in (second, third))
    assert os.listdir(tmp_path) == [os.path.basename(third.path)]
    assert [topic for topic, _, _, _ in rosbags_read(third.path)] == [POSES[0], DIMS[0],
                                                                      STATUS[0]]
    assert open_bag_paths() == []


def test_a_failed_background_finish_is_reported_once(tmp_path):
    """A bag whose directory vanished fails its finish: the next sync raises it, once."""
    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(1, 'lost', inputs(1, T0, T0))
        shutil.rmtree(recorder.bag.path)
        assert recorder.begin(2, 'kept', inputs(2, T0 + MS, T0 + MS))  # not raised here
        with pytest.raises(RecordingError, match='lost'):
            recorder.sync()
        recorder.sync()  # reported once
        recorder.begin(3, 'lost_too', inputs(3, T0 + 2 * MS, T0 + 2 * MS))
        shutil.rmtree(recorder.bag.path)
        recorder.end(wait=False)
        deadline = time.monotonic() + 5.0
        errors = []
        while not errors and time.monotonic() < deadline:
            errors = recorder.take_errors()
            time.sleep(0.01)
        assert len(errors) == 1 and 'lost_too' in errors[0]
        recorder.sync()
        assert recorder.take_errors() == []
    assert open_bag_paths() == []


def test_a_flood_of_new_bags_waits_instead_of_piling_up(tmp_path):
    """While finishing is held up, at most MAX_PENDING retired bags wait; begin then waits."""
    release = threading.Event()
    released_at = []

    def let_go():
        released_at.append(time.monotonic())
        release.set()

    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(0, 'held', inputs(0, T0, T0))
        held = recorder.bag._io.submit(release.wait)  # the first finish cannot complete
        timer = threading.Timer(1.0, let_go)
        timer.start()
        try:
            ends, open_counts = [], []
            for key in range(1, MAX_PENDING + 3):
                recorder.begin(key, f'seq{key}', inputs(key, T0 + key, T0 + key))
                ends.append(time.monotonic())
                open_counts.append(len(open_bag_paths()))
        finally:
            timer.cancel()
            release.set()
        held.wait(5.0)
        # The first MAX_PENDING switches returned before the held finish was let go; the
        # next one waited for it, so no more than MAX_PENDING retired bags were ever open.
        assert released_at, 'the switches did not wait for the held finish'
        assert max(ends[:MAX_PENDING]) < released_at[0] <= ends[MAX_PENDING], ends
        assert max(open_counts) <= MAX_PENDING + 1, open_counts
        recorder.sync()
        assert open_bag_paths() == [recorder.bag.path]
    assert open_bag_paths() == []
    assert len(os.listdir(tmp_path)) == MAX_PENDING + 3


def test_every_sync_waits_for_the_finishes_queued_before_it(tmp_path):
    """Two threads syncing at once both wait; neither returns while a finish is held."""
    release = threading.Event()
    with SequenceRecorder(str(tmp_path)) as recorder:
        recorder.begin(1, 'held', inputs(1, T0, T0))
        held_bag = recorder.bag
        held = held_bag._io.submit(release.wait)
        recorder.begin(2, 'next', inputs(2, T0 + MS, T0 + MS))
        returned = []
        syncs = [threading.Thread(target=lambda: (recorder.sync(), returned.append(
            held_bag.finished))) for _ in range(2)]
        for thread in syncs:
            thread.start()
        time.sleep(0.3)
        assert returned == []  # both still waiting
        release.set()
        for thread in syncs:
            thread.join(5.0)
        assert returned == [True, True]
        held.wait(5.0)


def test_a_finish_queued_after_the_finisher_stopped_still_runs(tmp_path):
    """A bag retired as a signal handler's close() stopped the finisher is finished anyway."""
    recorder = SequenceRecorder(str(tmp_path))
    recorder.begin(1, 'first', inputs(1, T0, T0))
    first = recorder.bag
    recorder._finisher.stop()  # what close() in a handler does while begin() runs
    recorder.begin(2, 'second', inputs(2, T0 + MS, T0 + MS))
    second = recorder.bag
    recorder.close()
    assert first.finished and second.finished and open_bag_paths() == []
    assert [topic for topic, _, _, _ in rosbags_read(first.path)] == [POSES[0], DIMS[0]]


def test_a_failed_start_leaves_no_thread(tmp_path):
    """A recording directory that cannot be made raises before any thread is started."""
    blocker = tmp_path / 'file'
    blocker.write_text('not a directory')
    before = threading.active_count()
    for _ in range(3):
        with pytest.raises(RecordingError, match='cannot create'):
            SequenceRecorder(str(blocker / 'recordings'))
    assert threading.active_count() == before


def test_a_long_flood_of_rejected_inputs_rolls_its_bag(tmp_path, monkeypatch):
    """The bag of rejected inputs takes new ones for REJECTED_BAG_S, then another opens."""
    monkeypatch.setattr(sequence_recorder, 'REJECTED_BAG_S', 0.05)
    with SequenceRecorder(str(tmp_path)) as recorder:
        first = recorder.write_rejected(DIMS[0], DIMS[1], b'\x00', T0, 'bad_input: magic')
        assert recorder.write_rejected(DIMS[0], DIMS[1], b'\x01', T0 + 1, 'bad') == first
        time.sleep(0.1)
        second = recorder.write_rejected(DIMS[0], DIMS[1], b'\x02', T0 + 2, 'bad')
        assert second != first and recorder.key is REJECTED_KEY
    assert [len(rosbags_read(path)) for path in (first, second)] == [2, 1]
