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
Integrating the node the ROS way, checked with the real ``ros2`` CLI and a test-side rclpy node.

Two nodes from the colcon install:

- ``ros2 launch giwc_planner planner.launch.py namespace:=robot1 use_sim_time:=true``, driven
  by a ``/clock`` this test publishes (10x faster than the wall clock): parameter
  descriptors and refusals (``ros2 param describe`` / ``set``), a plan stamped in simulated
  time, read with ``ros2 topic echo --once``, ``~/replan`` from a best-effort ``com_state``
  stamped in simulated time (``ros2 service call``), expiry of an unpaired half on the
  simulated clock, ``/diagnostics``, and its bag, whose topics are ``/robot1/...``;
- ``ros2 run`` in namespace robot2 with ``com_path`` remapped and a QoS override on
  ``com_state`` (``ros2 topic info --verbose``); its bag records the remapped name.

Skipped where no ``ros2`` exists (see ``conftest.ros2_command``); localhost discovery and the
module's random domain id; every process is stopped.
"""

from pathlib import Path
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.formats.topics import TOPICS
from giwc_planner.ros.messages import encode_sequence_messages, ns_to_stamp, stamp_to_ns
from giwc_planner.ros.plan_messages import status_values
from giwc_planner.ros.qos import topic_profile
from nav_msgs.msg import Odometry, Path as PathMsg
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.qos import QoSProfile, ReliabilityPolicy
from ros2cli_harness import node_listed, SPIN_TIME
from rosbags.rosbag2 import Reader
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

pytestmark = [pytest.mark.ros, pytest.mark.ros2cli]

NAMESPACE = 'robot1'
NODE = f'/{NAMESPACE}/planner_node'
#: Simulated time at the start of the test's /clock [s], and its speed (sim s per wall s).
SIM_START_S = 1000.0
SIM_SPEED = 10.0
#: Shortest time a sequence's bag needs to be finished once idle [s] (BAG_IDLE_S + margin).
BAG_WAIT_S = 20.0


class World:
    """A test-side rclpy node in a namespace: /clock, inputs, and what the planner says."""

    def __init__(self, namespace: str, clock: bool):
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('integration_world', namespace=namespace,
                                      context=self.context)
        self.statuses, self.paths, self.diagnostics = [], [], []
        node = self.node
        self.poses = node.create_publisher(PoseArray, 'contact_sequence',
                                           topic_profile('contact_sequence'))
        self.dims = node.create_publisher(Float64MultiArray, 'contact_sequence/dims',
                                          topic_profile('contact_sequence/dims'))
        self.state = node.create_publisher(  # as a state estimator would: best effort
            Odometry, 'com_state', QoSProfile(depth=10,
                                              reliability=ReliabilityPolicy.BEST_EFFORT))
        node.create_subscription(DiagnosticArray, 'planner_status',
                                 lambda m: self.statuses.append(status_values(m)),
                                 topic_profile('planner_status'))
        node.create_subscription(PathMsg, 'com_path', self.paths.append,
                                 topic_profile('com_path'))
        node.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 10)
        self.clock = node.create_publisher(Clock, '/clock', 10) if clock else None
        self._wall0 = time.monotonic()
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(node)
        if clock:
            node.create_timer(0.01, self._tick)
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self):
        try:
            self.executor.spin()
        except Exception:  # noqa: B902 - ends with the context
            pass

    def sim_ns(self) -> int:
        """Return the simulated time now [ns]."""
        return int((SIM_START_S + SIM_SPEED * (time.monotonic() - self._wall0)) * 1e9)

    def _tick(self):
        message = Clock()
        message.clock = ns_to_stamp(self.sim_ns())
        self.clock.publish(message)

    def wait(self, predicate, timeout_s: float, what: str):
        """Wait until ``predicate()`` holds (wall time); fail naming ``what``."""
        deadline = time.monotonic() + timeout_s
        while not predicate():
            assert time.monotonic() < deadline, f'{what} within {timeout_s} s; ' \
                f'statuses {self.statuses[-5:]}'
            time.sleep(0.05)

    def wait_subscribed(self, timeout_s: float = 30.0):
        """Wait until the planner's input subscriptions are matched."""
        self.wait(lambda: self.poses.get_subscription_count() > 0
                  and self.dims.get_subscription_count() > 0
                  and self.state.get_subscription_count() > 0, timeout_s, 'planner found')
        time.sleep(0.5)

    def send(self, scenario: str, stamp_ns: int, halves=('poses', 'dims')) -> int:
        """Publish a scenario's halves stamped ``stamp_ns``; return the stamp."""
        poses, dims = encode_sequence_messages(load_scenario(scenario).sequence, stamp_ns,
                                               'world')
        if 'poses' in halves:
            self.poses.publish(poses)
        if 'dims' in halves:
            self.dims.publish(dims)
        return stamp_ns

    def status(self, stamp_ns: int, events, timeout_s: float = 60.0):
        """Wait for a status of sequence ``stamp_ns`` with an event in ``events``."""
        def found():
            return [s for s in self.statuses if s.get('sequence_stamp') == str(stamp_ns)
                    and s['event'] in events]
        self.wait(found, timeout_s, f'status {events} of {stamp_ns}')
        return found()[-1]

    def path(self, plan_stamp_ns: int, timeout_s: float = 10.0) -> PathMsg:
        """Wait for the last ``com_path`` stamped ``plan_stamp_ns`` (a status may come first)."""
        def found():
            return [p for p in self.paths if stamp_to_ns(p.header.stamp) == plan_stamp_ns]
        self.wait(found, timeout_s, f'com_path stamped {plan_stamp_ns}')
        return found()[-1]

    def publish_state(self, position, stamp_ns: int):
        """Publish a com_state at ``position`` [m], at rest, stamped ``stamp_ns``."""
        message = Odometry()
        message.header.frame_id = 'world'
        message.header.stamp = ns_to_stamp(stamp_ns)
        p = message.pose.pose.position
        p.x, p.y, p.z = (float(v) for v in position)
        message.pose.pose.orientation.w = 1.0
        self.state.publish(message)

    def close(self):
        """Stop spinning and shut the context down."""
        self.executor.shutdown(timeout_sec=2.0)
        self.node.destroy_node()
        rclpy.shutdown(context=self.context)
        self._thread.join(5.0)


def bag_topics(record_dir: Path, stamp_ns: int, timeout_s: float = BAG_WAIT_S):
    """Wait for a finished bag of sequence ``stamp_ns``; return {topic: message count}."""
    deadline = time.monotonic() + timeout_s
    while True:
        bags = sorted(p for p in Path(record_dir).glob(f'seq_{stamp_ns}_*')
                      if (p / 'metadata.yaml').is_file())
        if bags:
            break
        assert time.monotonic() < deadline, f'no finished bag of {stamp_ns} in {record_dir}'
        time.sleep(0.1)
    counts = {}
    for bag in bags:  # a re-plan after the bag was finished opens another one
        with Reader(bag) as reader:
            for connection in reader.connections:
                counts[connection.topic] = counts.get(connection.topic, 0) \
                    + connection.msgcount
    return counts


@pytest.fixture(scope='module')
def sim_launch(ros2cli, tmp_path_factory):
    """Yield (launch process, World, its work dir): robot1 on a simulated clock."""
    work = tmp_path_factory.mktemp('sim_launch')
    world = World(NAMESPACE, clock=True)
    launch = ros2cli.start(
        ['launch', 'giwc_planner', 'planner.launch.py', f'namespace:={NAMESPACE}',
         'use_sim_time:=true'], name='sim_launch', group_sigint=False, cwd=work)
    try:
        ros2cli.run_until(['node', 'list', '--no-daemon', '--spin-time', SPIN_TIME],
                          node_listed(NODE), alive=launch)
        world.wait_subscribed()
        yield launch, world, work
    finally:
        launch.stop()
        world.close()


def test_param_describe_shows_descriptions_ranges_and_read_only(ros2cli, sim_launch):
    """``ros2 param describe``: each parameter says what it is, its range, if read-only."""
    launch, _, _ = sim_launch
    result = ros2cli.run_until(
        ['param', 'describe', '--no-daemon', '--spin-time', SPIN_TIME, NODE, 'mass', 'record_dir',
         'max_steps'], lambda r: r.returncode == 0 and 'Parameter name: mass' in r.output,
        alive=launch)
    text = result.output
    mass = text.split('Parameter name: mass')[1].split('Parameter name:')[0]
    assert 'Description: ' in mass and '[kg]' in mass, text
    assert 'Min value: 0.0' in mass and 'Max value: 10000.0' in mass, text
    record_dir = text.split('Parameter name: record_dir')[1].split('Parameter name:')[0]
    assert 'Read only: true' in record_dir, text
    max_steps = text.split('Parameter name: max_steps')[1]
    assert 'Min value: 1' in max_steps and 'Max value: 100000' in max_steps, text
    assert '``' not in text and ':data:' not in text, text  # plain text, not reST


def test_param_set_refuses_bad_values_with_the_reason(ros2cli, sim_launch):
    """``ros2 param set`` of a bad value fails with the reason; the old value stays."""
    launch, _, _ = sim_launch
    for name, value, fragment in (('mass', '-5.0', 'mass'),
                                  ('linear_solver', 'ma97', 'mumps'),  # names what loads
                                  ('record_dir', '/tmp/elsewhere', 'read-only')):
        result = ros2cli.run_until(
            ['param', 'set', '--no-daemon', '--spin-time', SPIN_TIME, NODE, name, value],
            lambda r: 'Setting parameter' in r.output, alive=launch)
        assert 'Setting parameter failed' in result.output, str(result)
        assert fragment in result.output, str(result)
    after = ros2cli.run_until(['param', 'get', '--no-daemon', '--spin-time', SPIN_TIME, NODE,
                               'mass'], lambda r: 'value is:' in r.output, alive=launch)
    assert 'Double value is: 50.0' in after.output, str(after)


def test_plan_on_simulated_time_seen_with_the_cli(ros2cli, sim_launch):
    """Stamps, freshness and expiry follow /clock; ~/replan uses a best-effort com_state."""
    launch, world, work = sim_launch
    stamp_ns = world.send('box', world.sim_ns())
    status = world.status(stamp_ns, ('planned', 'failed'))
    assert status['event'] == 'planned', status
    assert int(status['plan_stamp']) == stamp_ns  # the sequence's t = 0, simulated time
    path = world.path(stamp_ns)
    assert abs(stamp_to_ns(path.poses[1].header.stamp) - stamp_ns - 100_000_000) <= 1
    # Type and QoS given: echo subscribes at once, latched like the node's output, and gets
    # the stored path when it matches (chosen from the publishers it found, a late discovery
    # gave a volatile subscription that waited the call's 20 s out for a next path).
    echo = ros2cli.run_until(['topic', 'echo', '--once', '--qos-durability', 'transient_local',
                              '--qos-reliability', 'reliable', f'/{NAMESPACE}/com_path',
                              'nav_msgs/msg/Path'],
                             lambda r: r.returncode == 0 and 'frame_id: world' in r.output,
                             alive=launch)
    sec = stamp_ns // 1_000_000_000
    assert f'sec: {sec}' in echo.output and sec < 10_000, echo.output  # not wall time

    # A best-effort com_state stamped in simulated time is fresh and starts the next plan;
    # one stamped in wall time is not (it lies decades ahead of the simulated clock).
    result = ros2cli.run_until(['param', 'set', '--no-daemon', '--spin-time', SPIN_TIME, NODE,
                                'com_state_timeout', '5.0'],
                               lambda r: 'Set' in r.output and 'parameter' in r.output,
                               alive=launch)
    assert 'Set parameter successful' in result.output, str(result)
    position = (0.01, 0.02, 0.65)
    world.publish_state(position, world.sim_ns())
    time.sleep(0.05)
    # The sequence is stamped 3 s (0.3 s of wall time) ahead, so the node takes it before its
    # first step has passed unless the machine stalls that long: the reference then starts
    # from the measured state at t = 0 ('planned'; a step late, the node would re-plan from
    # the state propagated along the reference, 'replanned', as it did on a loaded CI run).
    # The state, at rest and about 3.5 s older than t = 0, is fresh (timeout 5 s) and is taken
    # as the state at t = 0.
    fresh = world.send('box', world.sim_ns() + 3_000_000_000)
    status = world.status(fresh, ('planned', 'replanned', 'failed'))
    assert status['event'] == 'planned', status
    assert 'from com_state' in status['message'], status
    path = world.path(int(status['plan_stamp']))
    first = path.poses[0].pose.position
    assert (first.x, first.y, first.z) == pytest.approx(position, abs=1e-6)
    world.wait(lambda: world.sim_ns() > fresh, 5.0, 'the simulated clock past the stamp')
    world.publish_state(position, time.time_ns())
    time.sleep(0.05)
    stale = world.send('box', world.sim_ns())  # newer than `fresh`, which it replaces
    status = world.status(stale, ('planned', 'replanned', 'failed'))
    assert status['event'] == 'planned' and 'from com_state' not in status['message'], status
    call = ros2cli.run_until(['service', 'call', f'{NODE}/replan', 'std_srvs/srv/Trigger'],
                             lambda r: r.returncode == 0 and 'response:' in r.output,
                             alive=launch)
    assert 'success=True' in call.output and str(stale) in call.output, call.output

    # Expiry on the simulated clock: pairing_timeout (5 s) passes in 0.5 s of wall time.
    lone = world.send('box', world.sim_ns(), halves=('poses',))
    begin = time.monotonic()
    expired = world.status(lone, ('expired',), timeout_s=10.0)
    assert time.monotonic() - begin < 3.0, expired
    assert expired['reason'] == 'unpaired'

    # /diagnostics: this node's statuses, with its fully qualified name.
    world.wait(lambda: any(d.status and d.status[0].name == NODE for d in world.diagnostics),
               10.0, '/diagnostics from the node')
    ours = [d.status[0] for d in world.diagnostics if d.status and d.status[0].name == NODE]
    assert {s.hardware_id for s in ours} == {'giwc_planner'}
    assert any(s.message.startswith('summary') for s in ours)

    # The bag of the sequence records the resolved (namespaced) topic names.
    topics = bag_topics(work / 'giwc_recordings', stamp_ns)
    assert {f'/{NAMESPACE}/contact_sequence', f'/{NAMESPACE}/contact_sequence/dims',
            f'/{NAMESPACE}/com_path', f'/{NAMESPACE}/com_trajectory',
            f'/{NAMESPACE}/planner_status'} <= set(topics), topics
    assert all(name.startswith(f'/{NAMESPACE}/') for name in topics), topics


def test_remap_and_qos_override_with_ros2_run(ros2cli, tmp_path):
    """-r com_path:=planned_com_path in /robot2 and a QoS override: live and in the bag."""
    record = tmp_path / 'recordings'
    node = ros2cli.start(
        ['run', 'giwc_planner', 'planner_node', '--ros-args', '-r', '__ns:=/robot2',
         '-r', 'com_path:=planned_com_path', '-p', f'record_dir:={record}',
         '-p', 'qos_overrides./robot2/com_state.subscription.reliability:=reliable'],
        name='ros2_run_remap', group_sigint=True, cwd=tmp_path)
    world = None
    try:
        ros2cli.run_until(['node', 'list', '--no-daemon', '--spin-time', SPIN_TIME],
                          node_listed('/robot2/planner_node'), alive=node)
        info = ros2cli.run_until(
            ['topic', 'info', '--verbose', '--no-daemon', '/robot2/com_state'],
            lambda r: r.returncode == 0 and 'Subscription count: 1' in r.output, alive=node)
        assert 'Reliability: RELIABLE' in info.output, info.output  # default: BEST_EFFORT
        world = World('robot2', clock=False)
        world.wait(lambda: world.poses.get_subscription_count() > 0
                   and world.dims.get_subscription_count() > 0, 30.0, 'planner found')
        time.sleep(0.5)
        stamp_ns = world.send('box', time.time_ns())
        assert world.status(stamp_ns, ('planned', 'failed'))['event'] == 'planned'
        topics = bag_topics(record, stamp_ns)
        assert '/robot2/planned_com_path' in topics and '/robot2/com_path' not in topics
        assert TOPICS['com_path'].type_name  # the remapped topic keeps its type
    finally:
        if world is not None:
            world.close()
        code = node.stop()
    assert code == 0, node.log_text()
