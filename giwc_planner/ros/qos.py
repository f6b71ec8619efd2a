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

"""The topics' QoS as rclpy profiles, from the table of :mod:`giwc_planner.formats.topics`."""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from ..formats.topics import TopicQos, TOPICS


def to_profile(qos: TopicQos) -> QoSProfile:
    """Return the rclpy profile of a :class:`~giwc_planner.formats.topics.TopicQos`."""
    return QoSProfile(
        depth=qos.depth, history=HistoryPolicy.KEEP_LAST,
        reliability=ReliabilityPolicy.RELIABLE if qos.reliable
        else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if qos.transient_local
        else DurabilityPolicy.VOLATILE)


def topic_profile(topic: str) -> QoSProfile:
    """Return the profile of one of the planner's topics (its relative name)."""
    return to_profile(TOPICS[topic].qos)
