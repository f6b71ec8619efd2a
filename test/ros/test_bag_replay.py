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
Replay the contact-sequence bags of ``test/data`` to ``planner_node`` and check its plans.

One node serves the module. Each bag is replayed with a fresh stamp; the plan must reach
the goal at rest and be feasible by the independent LP of
:mod:`giwc_planner.verify.contact_forces`, and the node's own recording of the run must hold
what was sent and received, readable by both
``mcap_ros2`` and the independent ``rosbags`` reader.
"""

from pathlib import Path

from giwc_planner.formats.topics import TOPICS
from giwc_planner.geometry.schedule import compute_stance_schedule
from giwc_planner.ros.messages import decode_sequence_messages
from giwc_planner.ros.plan_messages import trajectory_to_arrays
from giwc_planner.verify.contact_forces import check_trajectory
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
import numpy as np
import pytest
from ros_harness import bag_mcap_path, connected_client, DATA_DIR, NodeProcess, replay_bag
from ros_harness import wait_for_bag
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores

BAGS = sorted(p.name for p in DATA_DIR.iterdir() if (p / 'metadata.yaml').is_file())
MASS = 50.0
GRAVITY = (0.0, 0.0, -9.81)
DT = 0.1


@pytest.fixture(scope='module')
def node(tmp_path_factory, domain_id):
    """Run one planner_node for the module."""
    with NodeProcess(tmp_path_factory.mktemp('bag_replay'), domain_id) as process:
        yield process


@pytest.fixture(scope='module')
def client(node, domain_id):
    """Return a client that discovered the node."""
    with connected_client(node, domain_id, 'giwc_bag_replay') as test_client:
        yield test_client


@pytest.fixture(scope='module')
def runs(node, client):
    """Replay every bag once; return {bag: (sent, status, path, trajectory, stamp)}."""
    results = {}
    for name in BAGS:
        stamp_ns = client.now_ns()
        sent = replay_bag(client, DATA_DIR / name, stamp_ns)
        status, path, trajectory = client.wait_plan(stamp_ns, timeout_s=90.0)
        results[name] = (dict(sent), status, path, trajectory, stamp_ns)
    return results


def xyz(vector):
    """Return the x, y, z of a ROS vector or point as a list."""
    return [vector.x, vector.y, vector.z]


def test_data_bags_present():
    """Test data holds the five seed scenarios, under 1 MB in total."""
    assert {'flat_straight', 'oblique', 'stairs', 'wall_climb', 'box'} <= set(BAGS)
    size = sum(f.stat().st_size for f in DATA_DIR.rglob('*') if f.is_file())
    assert size < 1_000_000


@pytest.mark.parametrize('bag', BAGS)
def test_replayed_bag_is_planned_feasibly(runs, bag):
    """A replayed bag is planned to its goal at rest, every step realizable by the LP."""
    sent, status, path, trajectory, _ = runs[bag]
    assert status['event'] == 'planned' and status['level'] == '0'
    sequence = decode_sequence_messages(sent['contact_sequence'],
                                        sent['contact_sequence/dims'])
    arrays = trajectory_to_arrays(trajectory)
    np.testing.assert_allclose(xyz(path.poses[-1].pose.position), sequence.goal, atol=1e-6)
    np.testing.assert_allclose(arrays['positions'][-1], sequence.goal, atol=1e-6)
    np.testing.assert_allclose(arrays['velocities'][-1], np.zeros(3), atol=1e-6)
    assert len(path.poses) == len(trajectory.points) == int(status['steps']) + 1
    np.testing.assert_allclose([xyz(p.pose.position) for p in path.poses],
                               arrays['positions'], atol=1e-12)
    schedule = compute_stance_schedule(sequence, DT)
    check = check_trajectory(sequence, schedule, arrays['positions'],
                             arrays['accelerations'][:-1], MASS, GRAVITY)
    assert check.passed, (f'{bag}: step {check.worst_step} not realizable, residual '
                          f'{check.max_residual:.3g}')


def recording_of(node: NodeProcess, stamp_ns: int) -> Path:
    """Return the node's finished bag directory of sequence ``stamp_ns``."""
    dirs = node.run_directories(f'seq_{stamp_ns}_')
    assert len(dirs) == 1, f'recordings of {stamp_ns}: {dirs}'
    assert wait_for_bag(dirs[0]), f'{dirs[0]} was never finished'
    return dirs[0]


def assert_same_inputs(poses, dims, sent):
    """Check recorded input halves (any message classes) against the sent ones."""
    expected_poses, expected_dims = sent['contact_sequence'], sent['contact_sequence/dims']
    assert poses.header.frame_id == expected_poses.header.frame_id
    assert (poses.header.stamp.sec, poses.header.stamp.nanosec) == (
        expected_poses.header.stamp.sec, expected_poses.header.stamp.nanosec)
    assert [xyz(p.position) + [p.orientation.x, p.orientation.y, p.orientation.z,
                               p.orientation.w] for p in poses.poses] == [
        xyz(p.position) + [p.orientation.x, p.orientation.y, p.orientation.z,
                           p.orientation.w] for p in expected_poses.poses]
    assert list(dims.data) == list(expected_dims.data)
    assert [(d.label, d.size, d.stride) for d in dims.layout.dim] == [
        (d.label, d.size, d.stride) for d in expected_dims.layout.dim]
    assert dims.layout.data_offset == expected_dims.layout.data_offset


def assert_same_path(recorded, received):
    """Check a recorded com_path against the received one, pose by pose."""
    assert len(recorded.poses) == len(received.poses)
    assert [xyz(p.pose.position) for p in recorded.poses] == [
        xyz(p.pose.position) for p in received.poses]
    assert [(p.header.stamp.sec, p.header.stamp.nanosec) for p in recorded.poses] == [
        (p.header.stamp.sec, p.header.stamp.nanosec) for p in received.poses]


@pytest.mark.parametrize('bag', BAGS)
def test_recording_read_by_mcap_ros2(node, runs, bag):
    """The node's recording of a replay holds the inputs, outputs and status (mcap_ros2)."""
    sent, status, path, trajectory, stamp_ns = runs[bag]
    messages = {}
    with open(bag_mcap_path(recording_of(node, stamp_ns)), 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _, channel, _, decoded in reader.iter_decoded_messages(log_time_order=True):
            messages.setdefault(channel.topic, []).append(decoded)
    assert set(messages) == {'/contact_sequence', '/contact_sequence/dims', '/com_path',
                             '/com_trajectory', '/contact_markers', '/planner_status'}
    assert_same_inputs(messages['/contact_sequence'][0], messages['/contact_sequence/dims'][0],
                       sent)
    assert_same_path(messages['/com_path'][-1], path)
    recorded_points = messages['/com_trajectory'][-1].points
    assert [xyz(p.accelerations[0].linear) for p in recorded_points] == [
        xyz(p.accelerations[0].linear) for p in trajectory.points]
    events = [{kv.key: kv.value for kv in m.status[0].values}['event']
              for m in messages['/planner_status']]
    assert events == ['accepted', 'planned']
    assert messages['/planner_status'][-1].status[0].message == status['message']


@pytest.mark.parametrize('bag', BAGS)
def test_recording_read_by_rosbags(node, runs, bag):
    """The recording opens with rosbags: same content, QoS profiles and type hashes."""
    sent, status, path, _, stamp_ns = runs[bag]
    typestore = get_typestore(Stores.ROS2_JAZZY)
    messages = {}
    with Reader(recording_of(node, stamp_ns)) as reader:
        connections = {c.topic: c for c in reader.connections}
        for connection, _, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                typestore.deserialize_cdr(raw, connection.msgtype))
    assert set(connections) == {'/' + t for t in TOPICS if t != 'com_state'}
    for topic, connection in connections.items():
        type_name, qos = TOPICS[topic[1:]].type_name, TOPICS[topic[1:]].qos
        assert connection.msgtype == type_name
        assert connection.digest == typestore.hash_rihs01(type_name)
        profiles = connection.ext.offered_qos_profiles
        assert len(profiles) == 1 and profiles[0].reliability.name == 'RELIABLE'
        if TOPICS[topic[1:]].output:  # what the node offers
            expected = ('TRANSIENT_LOCAL', 1) if qos.transient_local else ('VOLATILE', 10)
        else:  # the input's publisher, as the ROS graph reports it: no history depth
            expected = ('VOLATILE', 0)
        assert (profiles[0].durability.name, profiles[0].depth) == expected, topic
    assert_same_inputs(messages['/contact_sequence'][0], messages['/contact_sequence/dims'][0],
                       sent)
    assert_same_path(messages['/com_path'][-1], path)
    last_status = messages['/planner_status'][-1].status[0]
    assert last_status.message == status['message']
    assert {kv.key: kv.value for kv in last_status.values}['sequence_stamp'] == str(stamp_ns)


def test_status_values_round_trip(runs):
    """Every plan's status carries its steps, formulation ('auto' resolved) and status."""
    expected = {'box': 'span', 'flat_straight': 'span', 'oblique': 'span', 'stairs': 'span',
                'wall_climb': 'hybrid'}
    for name, (_, status, _, _, stamp_ns) in runs.items():
        assert status['sequence_stamp'] == str(stamp_ns)
        assert status['formulation'] == expected[name]
        assert int(status['steps']) > 0
        # Published only after the independent check of every step, which it reports.
        assert 0.0 <= float(status['verification']) <= 1e-6
        assert float(status['verify_time_s']) > 0.0
