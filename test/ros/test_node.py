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
Integration tests of ``planner_node`` on the ROS graph (node in its own process).

One node serves the module (``max_surfaces`` 10, ``pairing_timeout`` 1 s,
``com_state_timeout`` 2 s); every test uses fresh sequence stamps and filters
``planner_status`` by ``sequence_stamp``. The shutdown test runs its own node on its own
domain.
"""

import dataclasses
import math
import signal

from giwc_planner.formats.encoding import HEADER_SIZE, SLOT_MAGIC, SLOT_VERSION
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.contact import ContactSurface
from giwc_planner.geometry.schedule import ContactPhase, ContactSequence
from giwc_planner.ros.messages import encode_sequence_messages, ns_to_stamp, stamp_to_ns
from mcap.reader import make_reader
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from ros_harness import bag_mcap_path, Client, connected_client, NodeProcess, read_bag
from ros_harness import other_domain_id, wait_for_bag

MAX_SURFACES = 10
PAIRING_TIMEOUT_S = 1.0
COM_STATE_TIMEOUT_S = 2.0
FRAME = 'world'


@pytest.fixture(scope='module')
def node(tmp_path_factory, domain_id):
    """Run one planner_node for the module."""
    with NodeProcess(tmp_path_factory.mktemp('node'), domain_id, {
            'max_surfaces': MAX_SURFACES, 'pairing_timeout': PAIRING_TIMEOUT_S,
            'com_state_timeout': COM_STATE_TIMEOUT_S}) as process:
        yield process


@pytest.fixture(scope='module')
def client(node, domain_id):
    """Return a client that discovered the node."""
    with connected_client(node, domain_id, 'giwc_test_node') as test_client:
        yield test_client


def encode(name, stamp_ns, **changes):
    """Return the PoseArray and dims of a scenario (sequence fields replaced by changes)."""
    sequence = dataclasses.replace(load_scenario(name).sequence, **changes)
    return encode_sequence_messages(sequence, stamp_ns, FRAME)


def field_slot(dims, surface, name):
    """Return the index in ``dims.data`` of field ``name`` of surface ``surface``."""
    labels = dims.layout.dim[1].label.split(',')
    return HEADER_SIZE + surface * len(labels) + labels.index(name)


def set_data(dims, slot, value):
    """Set one value of a dims message."""
    data = list(dims.data)
    data[slot] = value
    dims.data = data


def xyz(vector):
    """Return the x, y, z of a ROS vector or point as a list."""
    return [vector.x, vector.y, vector.z]


def plan_scenario(client, name, ahead_s=0.0, **changes):
    """Publish a scenario stamped ``ahead_s`` [s] ahead; return (stamp, status, path, traj)."""
    stamp_ns = client.now_ns() + int(ahead_s * 1e9)
    client.publish_sequence(*encode(name, stamp_ns, **changes))
    return (stamp_ns,) + client.wait_plan(stamp_ns)


def test_reversed_arrival_order_is_planned(client):
    """A dims half arriving before its PoseArray is paired by stamp and planned."""
    stamp_ns = client.now_ns()
    poses, dims = encode('box', stamp_ns)
    client.publish('contact_sequence/dims', dims)
    client.spin_for(0.3)
    client.publish('contact_sequence', poses)
    status, path, _ = client.wait_plan(stamp_ns)
    accepted = client.statuses_of(stamp_ns, ['accepted'])
    assert len(accepted) == 1 and accepted[0]['surfaces'] == str(len(poses.poses))
    np.testing.assert_allclose(xyz(path.poses[-1].pose.position),
                               load_scenario('box').sequence.goal, atol=1e-6)


def test_halves_with_different_stamps_expire(client):
    """Halves with different stamps are never combined: both expire with a warning."""
    stamp_ns = client.now_ns()
    poses, _ = encode('box', stamp_ns)
    _, dims = encode('box', stamp_ns + 1)
    client.publish_sequence(poses, dims)
    poses_status = client.wait_status(stamp_ns, ['expired'], PAIRING_TIMEOUT_S + 10.0)
    dims_status = client.wait_status(stamp_ns + 1, ['expired'], PAIRING_TIMEOUT_S + 10.0)
    assert 'poses half' in poses_status['message'] and poses_status['level'] == '1'
    assert 'dims half' in dims_status['message'] and dims_status['level'] == '1'
    assert poses_status['reason'] == dims_status['reason'] == 'unpaired'
    client.spin_for(0.5)
    for stamp in (stamp_ns, stamp_ns + 1):
        assert [s['event'] for s in client.statuses_of(stamp)] == ['expired']


def test_newer_sequence_replaces_one_being_solved(client):
    """A sequence arriving mid-solve wins: only its plan is published on com_path."""
    first_path = len(client.outputs['com_path'])
    long_stamp = client.now_ns()
    client.publish_sequence(*encode('oblique', long_stamp))
    client.wait_status(long_stamp, ['accepted'], 20.0)
    short_stamp = client.now_ns()
    client.publish_sequence(*encode('box', short_stamp))
    status, path, _ = client.wait_plan(short_stamp)
    obsolete = client.wait_status(long_stamp)
    assert obsolete['event'] in ('superseded', 'coalesced'), obsolete
    assert client.statuses_of(long_stamp, ['planned']) == []
    client.spin_for(1.0)
    new_paths = client.outputs['com_path'][first_path:]
    assert len(new_paths) == 1
    np.testing.assert_allclose(xyz(new_paths[-1].poses[-1].pose.position),
                               load_scenario('box').sequence.goal, atol=1e-6)
    assert len(new_paths[-1].poses) == int(status['steps']) + 1


def _bad_magic(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, SLOT_MAGIC, 12345.0)
    return poses, dims


def _bad_version(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, SLOT_VERSION, 2.0)
    return poses, dims


def _size_mismatch(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    poses.poses = list(poses.poses)[:-1]
    return poses, dims


def _nan_field(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, field_slot(dims, 1, 'width'), math.nan)
    return poses, dims


def _non_unit_quaternion(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    orientation = poses.poses[2].orientation
    orientation.x, orientation.y, orientation.z, orientation.w = (
        1.1 * orientation.x, 1.1 * orientation.y, 1.1 * orientation.z, 1.1 * orientation.w)
    return poses, dims


def _zero_length(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, field_slot(dims, 0, 'length'), 0.0)
    return poses, dims


def _zero_mu(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, field_slot(dims, 3, 'mu'), 0.0)
    return poses, dims


def _empty_interval(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    set_data(dims, field_slot(dims, 2, 't_off'), dims.data[field_slot(dims, 2, 't_on')])
    return poses, dims


def _too_many_surfaces(stamp_ns):
    return encode('wall_climb', stamp_ns)


def _wrong_frame(stamp_ns):
    poses, dims = encode('box', stamp_ns)
    poses.header.frame_id = 'map'
    return poses, dims


REJECTIONS = {
    'bad_magic': (_bad_magic, 'bad magic'),
    'unknown_version': (_bad_version, 'unsupported format version'),
    'size_mismatch': (_size_mismatch, 'size mismatch'),
    'nan': (_nan_field, 'not finite'),
    'non_unit_quaternion': (_non_unit_quaternion, 'non-unit quaternion'),
    'zero_length': (_zero_length, 'length must be > 0 m'),
    'zero_mu': (_zero_mu, 'mu must be > 0'),
    't_off_not_after_t_on': (_empty_interval, 't_off must be > t_on'),
    'too_many_surfaces': (_too_many_surfaces, 'too many surfaces'),
    'wrong_frame': (_wrong_frame, 'frame mismatch'),
}


@pytest.mark.parametrize('case', sorted(REJECTIONS))
def test_invalid_sequence_is_rejected_and_node_keeps_serving(client, case):
    """An invalid sequence is rejected with its reason; a valid one is planned afterwards."""
    make, reason = REJECTIONS[case]
    stamp_ns = client.now_ns()
    seen = len(client.statuses)
    client.publish_sequence(*make(stamp_ns))
    if case == 'bad_magic':
        # Without the magic the dims stamp is not trusted: the dims half is rejected
        # unstamped (sequence_stamp 0) and the PoseArray half expires unpaired.
        client.wait_status(stamp_ns, ['expired'], PAIRING_TIMEOUT_S + 10.0)
        (status,) = [s for s in client.statuses[seen:] if s['sequence_stamp'] == '0'
                     and s['event'] == 'rejected']
    else:
        status = client.wait_status(stamp_ns, timeout_s=20.0)
    assert status['event'] == 'rejected', status
    assert reason in status['message'], status
    assert status['level'] == '2' and status['reason'] == 'bad_input'
    assert client.statuses_of(stamp_ns, ['accepted']) == []
    _, status, _, _ = plan_scenario(client, 'box')
    assert status['event'] == 'planned'


def odometry(client, position):
    """Return a fresh Odometry in the planning frame at ``position``, at rest."""
    message = Odometry()
    message.header.frame_id = FRAME
    message.header.stamp = ns_to_stamp(client.now_ns())
    message.pose.pose.position.x, message.pose.pose.position.y, \
        message.pose.pose.position.z = (float(v) for v in position)
    message.pose.pose.orientation.w = 1.0
    return message


def test_fresh_com_state_sets_the_start(client, node):
    """A fresh com_state is the start of the next plan (and is recorded with it)."""
    start = (0.03, 0.02, 0.68)
    client.publish('com_state', odometry(client, start))
    client.spin_for(0.3)
    # Stamped ahead: the node takes it before its first step passes even on a busy machine,
    # so the reference itself starts from the state (a later one is a re-plan from it).
    stamp_ns, status, path, _ = plan_scenario(client, 'flat_straight', ahead_s=0.2)
    assert 'from com_state' in status['message']
    np.testing.assert_allclose(xyz(path.poses[0].pose.position), start, atol=1e-6)
    (bag_dir,) = node.run_directories(f'seq_{stamp_ns}_')
    assert wait_for_bag(bag_dir)
    recorded = [m for topic, m, _ in read_bag(bag_dir) if topic == 'com_state']
    assert len(recorded) == 1 and xyz(recorded[0].pose.pose.position) == list(start)


def test_stale_com_state_is_ignored(client):
    """A com_state older than com_state_timeout does not set the start."""
    client.publish('com_state', odometry(client, (0.05, -0.02, 0.65)))
    client.spin_for(COM_STATE_TIMEOUT_S + 0.8)
    _, status, path, _ = plan_scenario(client, 'flat_straight')
    assert 'from com_state' not in status['message']
    np.testing.assert_allclose(xyz(path.poses[0].pose.position),
                               load_scenario('flat_straight').sequence.start, atol=1e-6)


def test_parameter_change_applies_to_next_plan(client):
    """Set formulation and dt at run time: the next plan uses them; mass -1 is refused."""
    duration = load_scenario('flat_straight').sequence.duration
    try:
        results = client.set_parameters({'formulation': 'span', 'dt': 0.05})
        assert all(r.successful for r in results), results
        _, status, path, _ = plan_scenario(client, 'flat_straight')
        assert status['formulation'] == 'span'
        assert int(status['steps']) == round(duration / 0.05) == len(path.poses) - 1
        (refused,) = client.set_parameters({'mass': -1.0})
        assert not refused.successful and 'mass' in refused.reason
        _, status, _, _ = plan_scenario(client, 'flat_straight')
        assert status['formulation'] == 'span'
    finally:
        results = client.set_parameters({'formulation': 'face', 'dt': 0.1})
    assert all(r.successful for r in results), results
    _, status, path, _ = plan_scenario(client, 'flat_straight')
    assert status['formulation'] == 'face'
    assert int(status['steps']) == round(duration / 0.1) == len(path.poses) - 1


def test_replan_service_resolves_last_sequence(client, node):
    """~/replan re-plans the last sequence from now: a later start, the same motion."""
    stamp_ns, _, first_path, _ = plan_scenario(client, 'box')
    response = client.call_replan()
    assert response.success and str(stamp_ns) in response.message
    status, path, _ = client.wait_plan(stamp_ns, count=2)
    assert status['event'] == 'replanned' and status['trigger'] == 'service', status
    start_time = float(status['start_time_s'])
    assert start_time > 0.0 and int(status['plan_stamp']) == stamp_ns + round(start_time * 1e9)
    offset = round(start_time / 0.1)
    assert stamp_to_ns(path.header.stamp) == int(status['plan_stamp'])
    assert len(path.poses) == len(first_path.poses) - offset
    # Without a fresh com_state it starts from the first plan's state at that time and
    # ends at the same goal (re-optimized over what is left: not the same path).
    np.testing.assert_allclose(xyz(path.poses[0].pose.position),
                               xyz(first_path.poses[offset].pose.position), atol=1e-6)
    np.testing.assert_allclose(xyz(path.poses[-1].pose.position),
                               xyz(first_path.poses[-1].pose.position), atol=1e-6)
    (bag_dir,) = node.run_directories(f'seq_{stamp_ns}_')  # one bag per sequence
    assert wait_for_bag(bag_dir)
    assert len([m for topic, m, _ in read_bag(bag_dir) if topic == 'com_path']) == 2


def tilted_sequence():
    """Return a single 60-degree tilted, nearly frictionless surface: no static balance."""
    angle = math.radians(60.0)
    rotation = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(angle), -math.sin(angle)],
                         [0.0, math.sin(angle), math.cos(angle)]])
    surface = ContactSurface(center=np.zeros(3), rotation=rotation, length=0.2, width=0.2,
                             mu=0.05, name='slope')
    return ContactSequence(phases=(ContactPhase(surface, 0.0, 1.0),),
                           goal=np.array([0.0, 0.0, 0.6]))


def test_infeasible_sequence_fails_and_keeps_previous_plan(client):
    """An infeasible sequence fails with a reason; late subscribers still get the last plan."""
    _, _, good_path, _ = plan_scenario(client, 'box')
    stamp_ns = client.now_ns()
    client.publish_sequence(*encode_sequence_messages(tilted_sequence(), stamp_ns, FRAME))
    status = client.wait_status(stamp_ns, timeout_s=60.0)
    assert status['event'] == 'failed' and status['level'] == '2', status
    assert status['reason'] == 'static_infeasible'
    assert 'no plan' in status['message']
    latched = client.late_subscription('com_path')
    assert len(latched) == 1
    assert latched[0].header.stamp == good_path.header.stamp
    assert [xyz(p.pose.position) for p in latched[0].poses] == [
        xyz(p.pose.position) for p in good_path.poses]


def test_sigterm_finalizes_recordings(tmp_path, domain_id):
    """SIGTERM mid-solve ends the node in time and leaves every bag complete and readable."""
    # Drawn from this worker's share: an offset from the module's domain could land in the
    # other worker's, where another module's node then answered this test's sequences.
    own_domain = other_domain_id(domain_id)
    process = NodeProcess(tmp_path, own_domain)
    term_client = None
    try:
        process.start()
        term_client = Client(own_domain, 'giwc_test_sigterm')
        assert term_client.wait_for_node(), process.log_text()
        plan_scenario(term_client, 'box')
        stamp_ns = term_client.now_ns()
        term_client.publish_sequence(*encode('oblique', stamp_ns))
        term_client.wait_status(stamp_ns, ['accepted'], 20.0)
        term_client.spin_for(0.3)
        process.send_signal(signal.SIGTERM)
        code = process.wait(15.0)
        assert code is not None, f'planner_node ignored SIGTERM:\n{process.log_text()}'
        assert code >= 0, f'planner_node was killed by signal {-code}'
    finally:
        if term_client is not None:
            term_client.close()
        process.stop()
    bags = process.run_directories()
    assert len(bags) == 2, bags
    for bag_dir in bags:
        assert (bag_dir / 'metadata.yaml').is_file(), bag_dir
        with open(bag_mcap_path(bag_dir), 'rb') as stream:
            reader = make_reader(stream)
            assert reader.get_summary() is not None, bag_dir
            topics = [channel.topic for _, channel, _ in reader.iter_messages()]
        assert {'/contact_sequence', '/contact_sequence/dims'} <= set(topics), bag_dir
