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
The planner's topics, defined once: relative name, message type and QoS.

The ROS layer turns the QoS into rclpy profiles (:mod:`giwc_planner.ros.qos`), the recorder
into rosbag2's ``offered_qos_profiles`` YAML (:mod:`giwc_planner.recording.bag_metadata`),
``giwc-plan`` writes its bags with the same names and types. Names are relative: they
follow the node's namespace, and remapping renames them.
"""

from dataclasses import dataclass
from typing import Dict, Tuple

from ..recording.bag_metadata import qos_profiles_yaml


@dataclass(frozen=True)
class TopicQos:
    """
    A QoS profile as plain data.

    Attributes
    ----------
    depth : int
        History depth (keep last).
    reliable : bool
        Reliable (True) or best effort.
    transient_local : bool
        Transient local (latched: a late subscriber gets the last message) or volatile.

    """

    depth: int
    reliable: bool = True
    transient_local: bool = False


#: Outputs a subscriber started later (RViz) still gets: reliable, transient local, depth 1.
LATCHED = TopicQos(depth=1, reliable=True, transient_local=True)
#: Inputs and status: reliable, volatile, depth 10.
RELIABLE = TopicQos(depth=10, reliable=True, transient_local=False)
#: Default of the state input: state estimators commonly publish best effort, and a
#: best-effort subscription accepts both reliable and best-effort publishers.
SENSOR = TopicQos(depth=10, reliable=False, transient_local=False)


@dataclass(frozen=True)
class Topic:
    """
    One topic of the planner.

    Attributes
    ----------
    name : str
        Relative topic name (follows the node namespace).
    type_name : str
        Message type, ``pkg/msg/Type``.
    qos : TopicQos
        The profile the node uses (subscribers: requested; publishers: offered).
    output : bool
        Published by the node (else subscribed).

    """

    name: str
    type_name: str
    qos: TopicQos
    output: bool


TOPICS: Dict[str, Topic] = {topic.name: topic for topic in (
    Topic('contact_sequence', 'geometry_msgs/msg/PoseArray', RELIABLE, False),
    Topic('contact_sequence/dims', 'std_msgs/msg/Float64MultiArray', RELIABLE, False),
    Topic('com_state', 'nav_msgs/msg/Odometry', SENSOR, False),
    Topic('com_path', 'nav_msgs/msg/Path', LATCHED, True),
    Topic('com_trajectory', 'trajectory_msgs/msg/MultiDOFJointTrajectory', LATCHED, True),
    Topic('contact_markers', 'visualization_msgs/msg/MarkerArray', LATCHED, True),
    Topic('planner_status', 'diagnostic_msgs/msg/DiagnosticArray', RELIABLE, True),
)}

#: The plan's output topics, in the order they are published.
PLAN_TOPICS: Tuple[str, ...] = ('com_trajectory', 'com_path', 'contact_markers')
#: The aggregated diagnostics topic of ROS (absolute by convention).
DIAGNOSTICS_TOPIC = '/diagnostics'


def offered_qos_yaml(topic: str) -> str:
    """Return the ``offered_qos_profiles`` YAML a bag records for one of the topics."""
    qos = TOPICS[topic].qos
    return qos_profiles_yaml('reliable' if qos.reliable else 'best_effort',
                             'transient_local' if qos.transient_local else 'volatile',
                             'keep_last', qos.depth)
