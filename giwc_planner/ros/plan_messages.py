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
The plan's ROS messages as message objects, for publishing.

Built once as dicts by :mod:`giwc_planner.formats.messages` and converted here; see there
for what each topic carries.
"""

from typing import Dict, List, Mapping, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
import numpy as np
from trajectory_msgs.msg import MultiDOFJointTrajectory

from .conversion import to_message
from ..formats import messages
from ..formats.topics import PLAN_TOPICS, TOPICS
from ..geometry.schedule import ContactSequence
from ..plan import Plan


def to_topic_message(topic: str, values: Dict):
    """Return the message object of one of the planner's topics from its dict."""
    return to_message(TOPICS[topic].type_name, values)


def plan_to_messages(plan: Plan, sequence: ContactSequence, frame_id: str, stamp_ns: int,
                     topics: Sequence[str] = PLAN_TOPICS) -> List[Tuple[str, object]]:
    """Return ``(topic, message)`` of the plan outputs in ``topics``, in publishing order."""
    return [(topic, to_topic_message(topic, values)) for topic, values
            in messages.plan_messages(plan, sequence, frame_id, stamp_ns, topics)]


def make_status(level: str, message: str, values: Mapping[str, object], stamp_ns: int,
                hardware_id: Optional[str] = None,
                name: str = messages.STATUS_NAME) -> DiagnosticArray:
    """Return a ``planner_status`` message (see :func:`giwc_planner.formats.messages.status`)."""
    return to_topic_message('planner_status', messages.status(level, message, values, stamp_ns,
                                                              hardware_id, name))


def status_values(status_message: DiagnosticArray) -> Dict[str, str]:
    """Return the key/values of the first status of a ``planner_status`` message."""
    status = status_message.status[0]
    return dict({kv.key: kv.value for kv in status.values}, message=status.message,
                level=str(int.from_bytes(status.level, 'little')
                          if isinstance(status.level, bytes) else status.level))


def trajectory_to_arrays(trajectory: MultiDOFJointTrajectory) -> Dict[str, np.ndarray]:
    """
    Read positions, velocities, accelerations and times back from a trajectory message.

    Returns
    -------
    dict
        ``times`` (N + 1,) [s] and ``positions``, ``velocities``, ``accelerations``
        (N + 1, 3).

    """
    def xyz(vector):
        return [vector.x, vector.y, vector.z]
    points = trajectory.points
    return {
        'times': np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                           for p in points]),
        'positions': np.array([xyz(p.transforms[0].translation) for p in points]),
        'velocities': np.array([xyz(p.velocities[0].linear) for p in points]),
        'accelerations': np.array([xyz(p.accelerations[0].linear) for p in points]),
    }
