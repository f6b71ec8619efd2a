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
Reliability round 2 over real DDS: what a hostile user sends cannot crash, stall or bloat.

One ``planner_node`` process for the module (a few tests start their own); each test is a
row of the reliability issue and failed on the node before the planning process, the size
checks and the parameter ranges: oversized labels and pose arrays rejected before any work,
out-of-range fields and stamps rejected with their reason, halves out of order, bad
``com_state``, ``~/replan`` during a solve, the whole-plan timeout and a crashed planning
process, harmful parameters, a bad parameters file, signals, and a flood whose losses show
in the counters. Every test ends with the node alive and answering.
"""

import math
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import Pose
from giwc_planner.formats.encoding import HEADER_SIZE, SLOT_GOAL_X
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.ros.messages import encode_sequence_messages, ns_to_stamp
from nav_msgs.msg import Odometry
from overload import pads_sequence
import psutil
import pytest
from ros_harness import (assert_callbacks_quick, connected_client, NodeProcess, other_domain_id,
                         ros_environment)
from std_msgs.msg import MultiArrayDimension

FRAME = 'world'


@pytest.fixture(scope='module')
def node(tmp_path_factory, domain_id):
    """Run one planner_node for the module."""
    with NodeProcess(tmp_path_factory.mktemp('hostile'), domain_id,
                     {'com_state_timeout': 2.0}) as process:
        yield process


@pytest.fixture(scope='module')
def client(node, domain_id):
    """Return a client that discovered the node."""
    with connected_client(node, domain_id, 'giwc_test_hostile') as test_client:
        yield test_client


def encode(name='box', stamp_ns=None, sequence=None):
    """Return the PoseArray and dims of a scenario or sequence with stamp ``stamp_ns``."""
    return encode_sequence_messages(sequence or load_scenario(name).sequence, stamp_ns, FRAME)


def set_field(dims, surface, field, value):
    """Set field ``field`` of surface ``surface`` in a dims message."""
    labels = dims.layout.dim[1].label.split(',')
    data = list(dims.data)
    data[HEADER_SIZE + surface * len(labels) + labels.index(field)] = value
    dims.data = data


def planned_after(client, stamp_ns=None, timeout_s=60.0):
    """Publish box and wait for its plan: the node still serves."""
    stamp_ns = stamp_ns or client.now_ns()
    client.publish_sequence(*encode('box', stamp_ns))
    status, _, _ = client.wait_plan(stamp_ns, timeout_s)
    return status


def last_values(client):
    """Return the key/values of the latest status carrying the load counters."""
    return [s for s in client.statuses if 'halves_received' in s][-1]


def test_huge_field_label_is_rejected_at_once(client):
    """A dims label of 40 000 field names (269 kB): rejected by size, not parsed for seconds."""
    stamp_ns = client.now_ns()
    poses, dims = encode('box', stamp_ns)
    label = ','.join(f'f{i:05d}' for i in range(40_000))
    dims.layout.dim[1] = MultiArrayDimension(label=label, size=dims.layout.dim[1].size,
                                             stride=dims.layout.dim[1].stride)
    seen = len(client.statuses)
    begin = time.monotonic()
    client.publish('contact_sequence/dims', dims)
    client.spin_until(lambda: any(s['event'] == 'rejected' for s in client.statuses[seen:]),
                      10.0)
    (status,) = [s for s in client.statuses[seen:] if s['event'] == 'rejected']
    assert time.monotonic() - begin < 2.0
    assert status['reason'] == 'message_too_large' and 'bytes' in status['message'], status
    assert_callbacks_quick(planned_after(client))  # no callback so far slow, this one included


def test_huge_pose_array_is_rejected_before_deserializing(client, node):
    """200 000 poses (11 MB) unpaired: rejected at once; a valid sequence right after plans."""
    stamp_ns = client.now_ns()
    poses, _ = encode('box', stamp_ns)
    pose = Pose()
    pose.orientation.w = 1.0
    poses.poses = [pose] * 200_000
    rss_before = psutil.Process(node.process.pid).memory_info().rss
    seen = len(client.statuses)
    client.publish('contact_sequence', poses)
    status = planned_after(client, timeout_s=30.0)  # not expired, not delayed
    assert status['event'] == 'planned'
    rejected = [s for s in client.statuses[seen:] if s['event'] == 'rejected']
    assert rejected and rejected[0]['reason'] == 'message_too_large', rejected
    grown = psutil.Process(node.process.pid).memory_info().rss - rss_before
    assert grown < 100 * 2 ** 20, grown


@pytest.mark.parametrize('case, reason, fragment', [
    ('t_off', 'bad_input', 't_off must be <= 86400 s'),
    ('mu', 'bad_input', 'mu must be <= 10'),
    ('goal', 'bad_input', 'goal out of range'),
    ('off_grid', 'contact_error', 'not a multiple of the time step'),
    ('stamp', 'bad_input', 'non-canonical stamp'),
])
def test_out_of_range_inputs_are_rejected_with_the_reason(client, case, reason, fragment):
    """1e308 times, 1.7e308 friction, a 1e300 goal, off-grid times, (0 s, 2e9 ns) stamps."""
    stamp_ns = client.now_ns()
    poses, dims = encode('box', stamp_ns)
    if case == 't_off':
        set_field(dims, 1, 't_off', 1e308)
    elif case == 'mu':
        set_field(dims, 1, 'mu', 1.7e308)
    elif case == 'goal':
        data = list(dims.data)
        data[SLOT_GOAL_X] = 1e300
        dims.data = data
    elif case == 'off_grid':
        set_field(dims, 1, 't_on', 0.05)
    seen = len(client.statuses)
    if case == 'stamp':
        poses.header.stamp.sec, poses.header.stamp.nanosec = 0, 1_999_999_999
        client.publish('contact_sequence', poses)
        client.spin_until(lambda: any(s['event'] == 'rejected'
                                      for s in client.statuses[seen:]), 10.0)
        status = [s for s in client.statuses[seen:] if s['event'] == 'rejected'][0]
    else:
        client.publish_sequence(poses, dims)
        status = client.wait_status(stamp_ns, timeout_s=20.0)
    assert status['event'] == 'rejected' and status['reason'] == reason, status
    assert fragment in status['message'], status


def test_halves_out_of_order_cannot_let_the_older_win(client):
    """P1 P2 D2 D1: sequence 2 is planned, sequence 1 is superseded, not planned."""
    one = client.now_ns()
    two = one + 1_000_000
    p1, d1 = encode('box', one)
    p2, d2 = encode('flat_straight', two)
    for topic, message in (('contact_sequence', p1), ('contact_sequence', p2),
                           ('contact_sequence/dims', d2), ('contact_sequence/dims', d1)):
        client.publish(topic, message)
        client.spin_for(0.02)
    assert client.wait_status(two)['event'] == 'planned'
    status = client.wait_status(one, timeout_s=10.0)
    assert status['event'] == 'superseded', status
    client.spin_for(0.5)
    assert not client.statuses_of(one, ['planned', 'replanned'])


@pytest.mark.parametrize('position, stamp', [
    ((math.nan, 0.0, 0.7), 'now'), ((math.inf, 0.0, 0.7), 'now'),
    ((1e300, 0.0, 0.7), 'now'), ((0.0, 0.0, 0.68), 'zero')])
def test_bad_com_state_is_ignored_with_a_status(client, position, stamp):
    """NaN, inf, 1e300 or a stamp of 0: not used as the start; the plan is from the dims."""
    message = Odometry()
    message.header.frame_id = FRAME
    message.header.stamp = ns_to_stamp(client.now_ns()) if stamp == 'now' else ns_to_stamp(0)
    p = message.pose.pose.position
    p.x, p.y, p.z = position
    message.pose.pose.orientation.w = 1.0
    client.spin_for(1.1)  # past the warning throttle of the previous case
    seen = len(client.statuses)
    client.publish('com_state', message)
    client.spin_for(0.3)
    status = planned_after(client)
    assert 'from com_state' not in status['message'], status
    if stamp == 'now':
        ignored = [s for s in client.statuses[seen:] if s['event'] == 'state_ignored']
        assert ignored and ignored[0]['reason'] == 'bad_state', client.statuses[seen:]


def test_plan_timeout_bounds_the_whole_plan_and_inputs_stay_responsive(client):
    """A plan past plan_timeout (its cones alone take longer) fails 'timeout' in time."""
    client.set_parameters({'formulation': 'face', 'plan_timeout': 0.3})
    try:
        slow = client.now_ns()
        client.publish_sequence(*encode(stamp_ns=slow, sequence=pads_sequence()))
        accepted = client.wait_status(slow, ['accepted'], 10.0)
        quick = client.now_ns()
        client.publish_sequence(*encode('box', quick))  # during the slow plan
        client.wait_status(quick, ['accepted'], 10.0)
        assert client.statuses_of(quick, ['accepted'])[0]['stamp_ns'] - quick < 0.5e9
        failed = client.wait_status(slow, ['failed', 'planned'], 10.0)
        assert failed['event'] == 'failed' and failed['reason'] == 'timeout', failed
        assert (failed['stamp_ns'] - accepted['stamp_ns']) * 1e-9 < 0.3 + 1.0, failed
        # The quick one runs in the replacement process, cold: within 0.3 s here, not
        # always on a busy machine. Either way it is reported, and the node goes on.
        status = client.wait_status(quick, ['planned', 'failed'], 60.0)
        assert status['event'] == 'planned' or status['reason'] == 'timeout', status
    finally:
        client.set_parameters({'formulation': 'auto', 'plan_timeout': 30.0})
    planned_after(client)  # the replacement process plans what comes next


def test_planning_process_crash_is_reported_and_recovered(client, node):
    """A kill -9 of the planning process mid-plan: 'crashed'; a new one plans what comes next."""
    client.set_parameters({'formulation': 'face'})
    try:
        planned_after(client)  # a process that is ready (not one starting up)
        (child,) = psutil.Process(node.process.pid).children()
        idle_cpu_s = sum(child.cpu_times()[:2])
        slow = client.now_ns()
        client.publish_sequence(*encode(stamp_ns=slow, sequence=pads_sequence(seed=2)))
        client.wait_status(slow, ['accepted'], 10.0)
        # Killed once it computes the job (accepted is not yet sent on a busy machine).
        assert client.spin_until(lambda: sum(child.cpu_times()[:2]) > idle_cpu_s + 0.2, 10.0)
        child.kill()
        status = client.wait_status(slow, ['failed', 'planned'], 20.0)
        assert status['event'] == 'failed' and status['reason'] == 'crashed', status
    finally:
        client.set_parameters({'formulation': 'auto'})
    planned_after(client)
    (replacement,) = psutil.Process(node.process.pid).children()
    assert replacement.pid != child.pid
    assert node.wait_for_log(rf'planning process {replacement.pid} ready', 5.0)  # logged


def test_replan_during_a_solve_plans_the_last_accepted_sequence(client):
    """~/replan while A solves and B waits: B is planned (it was A before)."""
    client.set_parameters({'formulation': 'face'})
    try:
        a = client.now_ns()
        client.publish_sequence(*encode(stamp_ns=a, sequence=pads_sequence(seed=3)))
        client.wait_status(a, ['accepted'], 10.0)
        b = client.now_ns()
        client.publish_sequence(*encode('box', b))
        client.wait_status(b, ['accepted'], 10.0)
        response = client.call_replan()
        assert response.success and str(b) in response.message, response
        status = client.wait_status(b, ['planned', 'replanned', 'failed'], 60.0)
        assert status['event'] in ('planned', 'replanned'), status
    finally:
        client.set_parameters({'formulation': 'auto'})


@pytest.mark.parametrize('name, value', [
    ('max_iter', 2 ** 40), ('pairing_timeout', 1e-300), ('frame_id', ''),
    ('max_steps', 2 ** 62), ('dt', 1e-310), ('mass', 1e308),
    ('gravity', [0.0, 0.0, 1e308]), ('linear_solver', 'ma97'), ('horizon', -1.0),
    ('replan_rate', 1e9), ('com_state_timeout', 0.0)])
def test_harmful_parameters_are_refused_with_the_reason(client, name, value):
    """Each value refused with a reason naming the parameter; the node plans on."""
    (result,) = client.set_parameters({name: value})
    assert not result.successful, (name, value)
    assert name in result.reason or 'range' in result.reason, result.reason


def test_counters_make_a_flood_visible(client):
    """1000 halves in about a second: whatever DDS drops shows as message_gaps."""
    stamp = client.now_ns()
    poses, _ = encode('box', stamp)
    for i in range(1000):
        poses.header.stamp = ns_to_stamp(stamp + i)
        client.publish('contact_sequence', poses)
        if i % 50 == 0:
            client.spin_for(0.0)
    client.spin_for(2.0)
    planned_after(client)
    values = last_values(client)
    assert int(values['halves_received']) + int(values['message_gaps']) >= 1000, values
    assert int(values['pairing_dropped']) > 0, values  # 8 unpaired halves are kept at most
    assert_callbacks_quick(values)


def own_domain() -> int:
    """Return a domain id for a node of its own (not the module node's)."""
    return other_domain_id(int(os.environ.get('ROS_DOMAIN_ID', '-1')))


def write_params(path: Path, line: str) -> Path:
    """Write a params file with one planner parameter line."""
    path.write_text('/**:\n  ros__parameters:\n    ' + line + '\n')
    return path


@pytest.mark.parametrize('line', ['mass: heavy', 'gravity: [0.0, 0.0, 1.0e+308]',
                                  'max_steps: 0', 'record_max_bags: -1', 'mass: [1'])
def test_bad_params_file_is_a_one_line_error(tmp_path, line):
    """A bad value in the params file: one line on stderr, exit 2, no traceback."""
    params = write_params(tmp_path / 'bad.yaml', line)
    result = subprocess.run(
        [sys.executable, '-m', 'giwc_planner.ros.planner_node', '--ros-args', '--params-file',
         str(params), '-p', f'record_dir:={tmp_path / "rec"}'],
        env=ros_environment(own_domain()), capture_output=True, text=True, timeout=60)
    assert result.returncode == 2, result.stdout + result.stderr
    errors = [t for t in result.stderr.splitlines() if t.startswith('planner_node: error')]
    assert len(errors) == 1, result.stderr
    assert 'Traceback' not in result.stderr + result.stdout


@pytest.mark.parametrize('signum, ignore_sigint', [
    (signal.SIGTERM, False), (signal.SIGINT, True)], ids=['SIGTERM', 'SIGINT-inherited-ignored'])
def test_signals_exit_zero(tmp_path, signum, ignore_sigint):
    """SIGTERM exits 0 like SIGINT; so does SIGINT when the node inherited it ignored."""
    def preexec():
        os.setsid()
        if ignore_sigint:
            signal.signal(signal.SIGINT, signal.SIG_IGN)
    process = subprocess.Popen(
        [sys.executable, '-m', 'giwc_planner.ros.planner_node', '--ros-args', '-p',
         f'record_dir:={tmp_path / "rec"}'], env=ros_environment(own_domain()),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, preexec_fn=preexec)
    try:
        deadline = time.monotonic() + 30.0
        log = b''
        while b'planner_node ready' not in log and time.monotonic() < deadline:
            log += process.stdout.read1(4096)
        assert b'planner_node ready' in log, log
        os.killpg(process.pid, signum)
        code = process.wait(timeout=20.0)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait()
    if ignore_sigint and code is None:
        pytest.fail('SIGINT inherited as ignored: the node did not stop')
    assert code == 0, log + process.stdout.read()


#: The start of an earlier run's metadata.yaml (retention reads its storage identifier).
EARLIER_METADATA = (b'rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n'
                    b'  duration:\n    nanoseconds: 0\n' + b'  # ...\n' * 60)


def test_a_full_recording_directory_does_not_stall_new_sequences(tmp_path):
    """
    With ``record_max_bags`` (1000) bags in ``record_dir``, new sequences stay quick.

    Each new sequence finishes the previous bag and applies retention. Listing the 1000 bag
    directories takes 80-90 ms of CPU; the node lists them at start-up and then keeps an
    index, on the recorder's finisher thread, not in the callback. So the callbacks' CPU time
    stays small, and retention still holds the bound: the oldest bags go.
    """
    record_dir = tmp_path / 'recordings'
    old = time.time() - 3600.0  # older than the node's bags
    for k in range(1000):
        bag = record_dir / f'earlier_run_{k:04d}'
        bag.mkdir(parents=True)
        for name, content in ((f'{bag.name}_0.mcap', b'\x89MCAP0\r\n' + bytes(4096)),
                              ('metadata.yaml', EARLIER_METADATA)):
            (bag / name).write_bytes(content)
            os.utime(bag / name, (old + k, old + k))
    domain_id = own_domain()
    with NodeProcess(tmp_path, domain_id) as process:
        with connected_client(process, domain_id, 'giwc_test_full_dir') as client:
            for _ in range(3):
                values = planned_after(client)
            assert_callbacks_quick(values)
            process.send_signal(signal.SIGINT)
            assert process.wait(20.0) == 0, process.log_text()
    names = sorted(path.name for path in record_dir.iterdir())
    assert len(names) == 1000
    assert names[:2] == ['earlier_run_0003', 'earlier_run_0004']  # the three oldest went
    assert sum(name.startswith('seq_') for name in names) == 3


def test_rejected_input_then_sigint_leaves_a_finished_bounded_bag(tmp_path):
    """Twenty rejected sequences, then SIGINT: exit 0, one finished bag of excerpts, small."""
    domain_id = own_domain()
    with NodeProcess(tmp_path, domain_id) as process:
        with connected_client(process, domain_id, 'giwc_test_excerpt') as client:
            stamp_ns = client.now_ns()
            for k in range(20):
                poses, dims = encode('box', stamp_ns + k)
                set_field(dims, 0, 'mu', 1.7e308)
                client.publish_sequence(poses, dims)
                client.spin_for(0.05)  # within the topics' keep-last-10 queues
            assert client.spin_until(lambda: sum(
                s['event'] == 'rejected' for s in client.statuses) == 20, 20.0), [
                s['event'] for s in client.statuses]
            process.send_signal(signal.SIGINT)
            assert process.wait(20.0) == 0, process.log_text()
    bags = [p for p in process.record_dir.iterdir() if p.is_dir()]
    # Both halves of each rejected sequence, all in one bag: a bag each would push earlier
    # recordings out through retention.
    assert len(bags) == 1, bags
    assert (bags[0] / 'metadata.yaml').is_file(), bags
    assert 'message_count: 40' in (bags[0] / 'metadata.yaml').read_text()
    assert sum(f.stat().st_size for b in bags for f in b.iterdir()) < 128 * 1024
