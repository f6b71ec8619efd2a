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

"""Shared helpers of the recording tests: messages, and independent readers of bags."""

from pathlib import Path

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose, PoseArray
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.rosbag2 import Reader
from rosbags.typesys import get_typestore, Stores
from std_msgs.msg import Float64MultiArray
import yaml

T0 = 1_700_000_000_000_000_000
POSES = ('/contact_sequence', 'geometry_msgs/msg/PoseArray')
DIMS = ('/contact_sequence/dims', 'std_msgs/msg/Float64MultiArray')
STATUS = ('/planner_status', 'diagnostic_msgs/msg/DiagnosticArray')
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def poses_cdr(count=3, stamp_s=1):
    """Return a serialized PoseArray of ``count`` poses."""
    msg = PoseArray()
    msg.header.frame_id = 'world'
    msg.header.stamp.sec = stamp_s
    msg.poses = [Pose() for _ in range(count)]
    for k, pose in enumerate(msg.poses):
        pose.position.x = float(k)
        pose.orientation.w = 1.0
    return serialize_message(msg)


def dims_cdr(values=(0.2, 0.1, 0.7)):
    """Return a serialized Float64MultiArray."""
    return serialize_message(Float64MultiArray(data=list(values)))


def status_cdr(event, size=0):
    """Return a serialized planner status with an ``event`` value and ``size`` bytes of text."""
    status = DiagnosticStatus(name='giwc_planner', message='x' * size)
    status.values = [KeyValue(key='event', value=event)]
    return serialize_message(DiagnosticArray(status=[status]))


def rosbags_read(bag_dir):
    """Read a bag directory with rosbags: (topic, msgtype, log time, decoded message) list."""
    out = []
    with Reader(Path(bag_dir)) as reader:
        for connection, timestamp, raw in reader.messages():
            out.append((connection.topic, connection.msgtype, timestamp,
                        TYPESTORE.deserialize_cdr(raw, connection.msgtype)))
    return out


def file_order(mcap_path):
    """Return (topic, log_time, sequence) of every message in file order."""
    with open(mcap_path, 'rb') as stream:
        return [(channel.topic, message.log_time, message.sequence)
                for _, channel, message in make_reader(stream).iter_messages(
                    log_time_order=False)]


def metadata_yaml(bag_dir):
    """Return the rosbag2_bagfile_information of a bag directory."""
    text = Path(bag_dir, 'metadata.yaml').read_text()
    return yaml.safe_load(text)['rosbag2_bagfile_information']
