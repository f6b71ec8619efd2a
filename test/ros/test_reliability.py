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
Reliability: overload, signals, crashes and failing recordings; the node keeps serving.

Each test runs ``planner_node`` as its own process (localhost discovery, a random domain)
and talks to it over real DDS.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.recording.bag_repair import repair_bag
from giwc_planner.ros.messages import encode_sequence_messages
from mcap.reader import make_reader
from overload import run_overload
import pytest
from ros_harness import bag_mcap_path, connected_client, NodeProcess, read_bag, wait_for_bag

pytestmark = pytest.mark.ros


@pytest.fixture
def node_and_client(tmp_path, domain_id, request):
    """Start a node with the test's parameters and a client; stop both afterwards."""
    parameters = getattr(request, 'param', {})
    node = NodeProcess(tmp_path, domain_id, parameters).start()
    try:
        with connected_client(node, domain_id) as client:
            yield node, client
    finally:
        node.stop()


def _send(client, scenario_name):
    scenario = load_scenario(scenario_name)
    stamp_ns = client.now_ns()
    client.publish_sequence(*encode_sequence_messages(scenario.sequence, stamp_ns, 'world'))
    return stamp_ns, scenario


def _readable(mcap_path: Path) -> int:
    """Return the number of messages of a finished MCAP file (raises if unfinished)."""
    with open(mcap_path, 'rb') as stream:
        reader = make_reader(stream)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        return summary.statistics.message_count


def test_burst_and_stream_keep_the_node_responsive(node_and_client):
    """200 sequences in 1 s then 20 Hz: answers keep coming, memory stays flat, newest wins."""
    node, client = node_and_client
    report = run_overload(client, node, burst=200, burst_s=1.0, rate_hz=20.0, stream_s=8.0)
    summary = report.summary()
    print(f'\noverload: {summary}')
    assert node.is_running(), node.log_text()
    assert report.last_planned_stamp == report.last_stamp, summary
    assert report.last_path_end == pytest.approx(report.last_goal, abs=1e-6)
    assert 0 < report.planned < report.sent
    assert report.coalesced + report.superseded > 0
    assert summary['accept_latency_median_s'] < 0.5, summary
    # After the first quarter (caches and DDS buffers warm up) the node's memory is flat.
    assert summary['rss_last_mb'] - summary['rss_quartiles_mb'][0] < 15.0, summary


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_signal_during_solve_finishes_every_bag(node_and_client, signum):
    """A signal during a solve ends the node promptly with every bag finished and readable."""
    node, client = node_and_client
    stamp_ns, _ = _send(client, 'flat_straight')
    client.wait_status(stamp_ns, ['planned'], 60.0)
    long_stamp, _ = _send(client, 'oblique')
    client.wait_status(long_stamp, ['accepted'], 30.0)
    node.send_signal(signum)
    assert node.wait(20.0) == 0, f'node did not exit 0 after the signal: {node.log_text()}'
    runs = node.run_directories('seq_')
    assert len(runs) == 2
    for run in runs:
        assert (run / 'metadata.yaml').is_file(), run
        assert _readable(bag_mcap_path(run)) >= 2
    interrupted = [r for r in runs if r.name.startswith(f'seq_{long_stamp}')][0]
    topics = [topic for topic, _, _ in read_bag(interrupted)]
    assert topics[:2] == ['contact_sequence', 'contact_sequence/dims']


def test_kill9_loses_at_most_the_run_in_progress(node_and_client, tmp_path):
    """After kill -9 earlier bags are finished and the cut one is repaired to a finished one."""
    node, client = node_and_client
    stamp_ns, _ = _send(client, 'stairs')
    client.wait_status(stamp_ns, ['planned'], 60.0)
    done = node.run_directories(f'seq_{stamp_ns}')[0]
    assert wait_for_bag(done)
    long_stamp, _ = _send(client, 'oblique')
    client.wait_status(long_stamp, ['accepted'], 30.0)
    node.send_signal(signal.SIGKILL)
    assert node.wait(10.0) is not None
    assert _readable(bag_mcap_path(done)) >= 6
    cut = node.run_directories(f'seq_{long_stamp}')[0]
    assert not (cut / 'metadata.yaml').is_file()
    repaired = tmp_path / 'repaired'
    count = repair_bag(str(cut), str(repaired))
    assert count >= 3  # both input halves and the 'accepted' status were flushed
    assert _readable(bag_mcap_path(repaired)) == count
    command = subprocess.run([sys.executable, '-m', 'giwc_planner.recording.bag_repair', str(cut),
                              str(tmp_path / 'repaired_cli')], capture_output=True,
                             text=True, timeout=60)
    assert command.returncode == 0, command.stderr
    assert f'wrote {count} messages' in command.stdout


@pytest.mark.parametrize('node_and_client', [{'record_dir': '/dev/null/recordings'}],
                         indirect=True)
def test_unwritable_recording_is_reported_and_planning_goes_on(node_and_client):
    """A recording directory that cannot be created is reported; plans are still published."""
    node, client = node_and_client
    stamp_ns, scenario = _send(client, 'stairs')
    status, path, _ = client.wait_plan(stamp_ns, 60.0)
    errors = [s for s in client.statuses if s.get('event') == 'recording_error']
    assert errors and '/dev/null/recordings' in errors[0]['message']
    end = path.poses[-1].pose.position
    assert (end.x, end.y, end.z) == pytest.approx(tuple(scenario.sequence.goal), abs=1e-6)


def test_solver_failure_does_not_kill_the_node(node_and_client):
    """A linear solver this IPOPT lacks is refused; an IPOPT failure is 'failed'; plans go on."""
    node, client = node_and_client
    (refused,) = client.set_parameters({'linear_solver': 'ma97'})
    assert not refused.successful and 'linear_solver' in refused.reason, refused
    assert 'mumps' in refused.reason  # it names the solvers that load here
    client.set_parameters({'max_iter': 1})
    try:
        stamp_ns, _ = _send(client, 'stairs')
        status = client.wait_status(stamp_ns, ['failed', 'planned'], 60.0)
        assert status['event'] == 'failed' and status['reason'] == 'max_iterations', status
    finally:
        client.set_parameters({'max_iter': 500})
    stamp_ns, _ = _send(client, 'stairs')
    status, _, _ = client.wait_plan(stamp_ns, 60.0)
    assert node.is_running()
    assert os.path.isdir(node.record_dir)
