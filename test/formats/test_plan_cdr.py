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

"""The trajectory and path written straight to CDR decode to the messages the dicts describe."""

from giwc_planner.formats.plan_cdr import serialize_path, serialize_trajectory
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.planner import Planner
from giwc_planner.ros.plan_messages import plan_to_messages
from nav_msgs.msg import Path
import pytest
from rclpy.serialization import deserialize_message
from rosbags.typesys import get_typestore, Stores
from trajectory_msgs.msg import MultiDOFJointTrajectory

STAMP_NS = 1_797_365_000_123_456_789


@pytest.fixture(scope='module')
def plans():
    planner = Planner()
    return {name: (planner.plan(load_scenario(name).sequence), load_scenario(name).sequence)
            for name in ('box', 'wall_climb')}


@pytest.mark.parametrize('name', ['box', 'wall_climb'])
@pytest.mark.parametrize('frame', ['world', 'w', 'odom_frame', 'abcdefgh'])  # every padding
def test_direct_cdr_decodes_to_the_built_messages(plans, name, frame):
    plan, sequence = plans[name]
    built = dict(plan_to_messages(plan, sequence, frame, STAMP_NS))
    assert deserialize_message(serialize_trajectory(plan, frame, STAMP_NS),
                               MultiDOFJointTrajectory) == built['com_trajectory']
    assert deserialize_message(serialize_path(plan, frame, STAMP_NS), Path) == built['com_path']


def test_an_independent_reader_agrees(plans):
    plan, _ = plans['wall_climb']
    store = get_typestore(Stores.ROS2_JAZZY)
    path = store.deserialize_cdr(serialize_path(plan, 'world', STAMP_NS), 'nav_msgs/msg/Path')
    assert len(path.poses) == len(plan.times)
    last = path.poses[-1]
    assert (last.pose.position.x, last.pose.position.y, last.pose.position.z) == tuple(
        plan.positions[-1])
    stamp = last.header.stamp.sec * 10 ** 9 + last.header.stamp.nanosec
    assert stamp == STAMP_NS + round(plan.times[-1] * 1e9)
    trajectory = store.deserialize_cdr(serialize_trajectory(plan, 'world', STAMP_NS),
                                       'trajectory_msgs/msg/MultiDOFJointTrajectory')
    assert trajectory.joint_names == ['com']
    assert trajectory.points[5].accelerations[0].linear.z == plan.accelerations[5][2]
