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

"""Tests that every bag is finished on every exit path (close, signals, atexit, crashes)."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

from bag_test_helpers import metadata_yaml, rosbags_read, STATUS, status_cdr, T0
from giwc_planner.recording import (bag_repair, BagRecorder, EXCERPT_TOPIC, finish_open_bags,
                                    open_bag_paths, RecordingError)
from mcap.reader import make_reader
import pytest

CHILD_PRELUDE = """
import os, signal, sys, time
from giwc_planner.recording import BagRecorder, finish_open_bags
path, status = sys.argv[1], bytes.fromhex(sys.argv[2])
bag = BagRecorder(path, chunk_size=4096)
bag.add_topic('/planner_status', 'diagnostic_msgs/msg/DiagnosticArray')
bag.write('/planner_status', status, 1)
bag.write_rejected('/contact_sequence', 'geometry_msgs/msg/PoseArray', b'bad', 2,
                   'bad_input: no poses')
bag.write('/planner_status', status, 3)
"""


def run_child(tmp_path, body, send=None, delay_s=0.003):
    """Run a recording child; optionally send ``send`` ``delay_s`` after it printed 'ready'."""
    script = CHILD_PRELUDE + textwrap.dedent(body)
    path = str(tmp_path / 'bag')
    child = subprocess.Popen([sys.executable, '-c', script, path, status_cdr('rejected').hex()],
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if send is not None:
        assert child.stdout.readline().strip() == 'ready'
        time.sleep(delay_s)
        child.send_signal(send)
    _, err = child.communicate(timeout=30)
    return child.returncode, err, path


def assert_finished(path, at_least):
    """Check a bag is finished: metadata.yaml, MCAP summary, and rosbags reads it all."""
    meta = metadata_yaml(path)
    read = rosbags_read(path)
    assert len(read) >= at_least
    assert abs(meta['message_count'] - len(read)) <= 1   # an interrupted write may be cut
    with open(meta['relative_file_paths'][-1] and os.path.join(
            path, meta['relative_file_paths'][-1]), 'rb') as stream:
        assert make_reader(stream).get_summary() is not None
    assert EXCERPT_TOPIC in {topic for topic, _, _, _ in read}
    return read


def test_exit_without_close_finishes_bag(tmp_path):
    """A process that forgets close() still leaves a finished bag (atexit)."""
    code, err, path = run_child(tmp_path, 'pass\n')
    assert code == 0, err
    assert len(assert_finished(path, 3)) == 3


def test_sigint_3ms_after_rejected_status_finishes_bag(tmp_path):
    """SIGINT 3 ms after a rejected status, the node idle: the bag is finished."""
    code, err, path = run_child(tmp_path, """
        print('ready', flush=True)
        time.sleep(20)
    """, send=signal.SIGINT)
    assert code != 0 and 'KeyboardInterrupt' in err
    assert len(assert_finished(path, 3)) == 3


def test_sigint_during_writes_finishes_bag(tmp_path):
    """SIGINT landing inside a stream of writes still leaves a finished, readable bag."""
    code, err, path = run_child(tmp_path, """
        print('ready', flush=True)
        i = 0
        while True:
            bag.write('/planner_status', status, 10 + i)
            i += 1
    """, send=signal.SIGINT, delay_s=0.05)
    assert code != 0 and 'KeyboardInterrupt' in err
    assert len(assert_finished(path, 4)) > 4


def test_sigterm_handler_finishes_bags_before_exit(tmp_path):
    """A SIGTERM handler calling finish_open_bags() then os._exit leaves a finished bag."""
    code, err, path = run_child(tmp_path, """
        def on_term(signum, frame):
            finish_open_bags()
            os._exit(3)
        signal.signal(signal.SIGTERM, on_term)
        print('ready', flush=True)
        i = 0
        while True:
            try:
                bag.write('/planner_status', status, 10 + i)
            except Exception as error:  # closed by the handler during this write
                print(error, file=sys.stderr)
            i += 1
    """, send=signal.SIGTERM, delay_s=0.05)
    assert code == 3, err
    assert len(assert_finished(path, 4)) > 4


def test_close_from_signal_handler_during_writes(tmp_path):
    """A signal handler closing the bag mid-stream: every write that returned is in the bag."""
    bag = BagRecorder(str(tmp_path / 'bag'))
    bag.add_topic(*STATUS)
    data = status_cdr('planned')
    closed = []
    previous = signal.signal(signal.SIGALRM, lambda signum, frame: closed.append(bag.close()))
    written = 0
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.02)
        with pytest.raises(RecordingError, match='closed'):
            for _ in range(10 ** 6):
                bag.write(STATUS[0], data, T0 + written)
                written += 1
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)
    assert closed == [True] and bag.finished and written > 0
    assert len(rosbags_read(bag.path)) == metadata_yaml(bag.path)['message_count'] == written


def test_close_while_other_thread_writes(tmp_path):
    """close() times out behind a slow write, refuses new writes, and the bag still finishes."""
    bag = BagRecorder(str(tmp_path / 'bag'))
    bag.add_topic(*STATUS)
    entered, release = threading.Event(), threading.Event()
    original = bag._file.add_message

    def slow(*args, **kwargs):
        entered.set()
        release.wait(10)
        return original(*args, **kwargs)
    bag._file.add_message = slow
    results = []
    worker = threading.Thread(
        target=lambda: results.append(bag.write(STATUS[0], status_cdr('planned'), T0)))
    worker.start()
    assert entered.wait(10)
    started = time.monotonic()
    assert bag.close(timeout_s=0.05) is False
    assert bag.closed and not bag.finished
    with pytest.raises(RecordingError, match='closed'):
        bag.write(STATUS[0], status_cdr('late'), T0 + 1)
    assert time.monotonic() - started < 5
    release.set()
    worker.join(10)
    assert results == [True] and bag.close() is True and bag.finished
    assert [time for _, _, time, _ in rosbags_read(bag.path)] == [T0]


def test_finish_open_bags_finishes_every_open_bag(tmp_path):
    """finish_open_bags() finishes the bags still open and forgets them; close stays idempotent."""
    bags = [BagRecorder(str(tmp_path / name)) for name in ('a', 'b')]
    assert {b.path for b in bags} <= set(open_bag_paths())
    assert set(finish_open_bags()) >= {b.path for b in bags}
    assert all(b.finished and b.close() for b in bags)
    assert not {b.path for b in bags} & set(open_bag_paths())
    assert all(os.path.isfile(os.path.join(b.path, 'metadata.yaml')) for b in bags)


def test_repair_entry_point_is_main_with_alias():
    """giwc-bag-repair's entry function is main; repair_main stays as an alias."""
    assert bag_repair.repair_main is bag_repair.main
