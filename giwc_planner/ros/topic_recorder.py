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
Record ROS messages of the planner's topics into a rosbag2 MCAP bag.

A thin layer over :class:`giwc_planner.recording.recorder.BagRecorder` (which takes CDR bytes):
it knows the planner's topics (:data:`giwc_planner.formats.topics.TOPICS`), registers each
with the QoS it is offered with, and serializes message objects with rclpy's CDR
serializer (no ROS graph needed).
"""

import os
import time
from typing import Optional

from rclpy.serialization import serialize_message

from ..formats.topics import offered_qos_yaml, TOPICS
from ..recording.recorder import BagRecorder


def make_run_directory(root: str, label: str = 'run', now_ns: Optional[int] = None) -> str:
    """
    Return a new bag directory path ``<root>/<label>_<UTC date-time>_<ns>`` (not created).

    Parameters
    ----------
    root : str
        Recording directory.
    label : str
        Prefix, for example the scenario name.
    now_ns : int, optional
        Wall time [ns]; defaults to now.

    Returns
    -------
    str
        The path.

    """
    now_ns = time.time_ns() if now_ns is None else now_ns
    stamp = time.strftime('%Y%m%dT%H%M%S', time.gmtime(now_ns // 1_000_000_000))
    safe = ''.join(c if c.isalnum() or c in '-_' else '_' for c in label) or 'run'
    return os.path.join(root, f'{safe}_{stamp}_{now_ns % 1_000_000_000:09d}')


class TopicRecorder:
    """
    Record planner topics (message objects) into one bag directory.

    Parameters
    ----------
    path : str
        Bag directory to create.

    """

    def __init__(self, path: str):
        self.bag = BagRecorder(path)
        self._registered = set()

    @property
    def path(self) -> str:
        """Return the bag directory."""
        return self.bag.path

    @property
    def message_count(self) -> int:
        """Return the number of messages written."""
        return self.bag.message_count

    def record(self, topic: str, message, log_time_ns: int,
               publish_time_ns: Optional[int] = None):
        """
        Serialize and write one message of a planner topic.

        Parameters
        ----------
        topic : str
            A key of :data:`TOPICS` (relative name, as published).
        message : object
            The ROS message.
        log_time_ns : int
            Receive or publish time [ns].
        publish_time_ns : int, optional
            Publish time [ns]; defaults to ``log_time_ns``.

        """
        if topic not in self._registered:
            self.bag.add_topic('/' + topic, TOPICS[topic].type_name, offered_qos_yaml(topic))
            self._registered.add(topic)
        self.bag.write('/' + topic, serialize_message(message), log_time_ns, publish_time_ns)

    def flush(self):
        """Finish the current chunk on disk (a crash then loses nothing written before)."""
        self.bag.flush()

    def close(self):
        """Finish the bag (idempotent)."""
        self.bag.close()

    def __enter__(self) -> 'TopicRecorder':
        """Return self."""
        return self

    def __exit__(self, *exc_info):
        """Close the bag, also when an exception leaves the block."""
        self.close()
