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
The plan's two real-time outputs serialized straight to CDR, without message objects.

``com_trajectory`` (``trajectory_msgs/MultiDOFJointTrajectory``) and ``com_path``
(``nav_msgs/Path``) are what a controller reads at every re-plan; building them through
message objects costs about 1.5 ms for 20 steps, writing their CDR directly a tenth of it.
The bytes decode (rclpy and rosbags, tested) to the messages :mod:`giwc_planner.formats.messages`
describes; they differ from rclpy's own only in padding, which Fast CDR leaves
uninitialized and this zeroes. XCDR1, little endian,
plain encapsulation ``00 01 00 00``; primitives aligned to their size from the end of the
encapsulation header; strings as ``uint32`` length with the NUL, then the bytes and the NUL;
sequences as a ``uint32`` count, then the elements.
"""

import struct
from typing import Tuple

import numpy as np

from ..plan import Plan

_HEADER = b'\x00\x01\x00\x00'
_IDENTITY = (0.0, 0.0, 0.0, 1.0)


class _Writer:
    """Append CDR primitives to a buffer, aligned from the end of the encapsulation."""

    def __init__(self):
        self.buffer = bytearray(_HEADER)

    def align(self, size: int):
        padding = -(len(self.buffer) - 4) % size
        if padding:
            self.buffer += b'\x00' * padding

    def uint32(self, value: int):
        self.align(4)
        self.buffer += struct.pack('<I', value)

    def time(self, sec: int, nanosec: int):
        self.align(4)
        self.buffer += struct.pack('<iI', sec, nanosec)

    def string(self, text: str):
        data = text.encode()
        self.uint32(len(data) + 1)
        self.buffer += data + b'\x00'

    def doubles(self, values):
        self.align(8)
        self.buffer += struct.pack(f'<{len(values)}d', *values)

    def header(self, frame_id: str, stamp_ns: int):
        self.time(*split_time(stamp_ns))
        self.string(frame_id)


def split_time(stamp_ns: int) -> Tuple[int, int]:
    """Return ``(sec, nanosec)`` of a non-negative time [ns]."""
    return stamp_ns // 1_000_000_000, stamp_ns % 1_000_000_000


def serialize_trajectory(plan: Plan, frame_id: str, stamp_ns: int) -> bytes:
    """
    Return the CDR of :func:`giwc_planner.formats.messages.trajectory` (joint ``com``).

    Parameters
    ----------
    plan : Plan
        The plan.
    frame_id : str
        Planning frame.
    stamp_ns : int
        Time of the plan's step 0 [ns], >= 0.

    """
    writer = _Writer()
    writer.header(frame_id, stamp_ns)
    writer.uint32(1)
    writer.string('com')
    positions = np.asarray(plan.positions, dtype=float)
    velocities = np.asarray(plan.velocities, dtype=float)
    accelerations = np.asarray(plan.accelerations, dtype=float)
    writer.uint32(len(plan.times))
    for k, t in enumerate(plan.times):
        writer.uint32(1)
        writer.doubles(tuple(positions[k]) + _IDENTITY)
        writer.uint32(1)
        writer.doubles(tuple(velocities[k]) + (0.0, 0.0, 0.0))
        writer.uint32(1)
        writer.doubles(tuple(accelerations[k]) + (0.0, 0.0, 0.0))
        writer.time(*split_time(int(round(float(t) * 1e9))))
    return bytes(writer.buffer)


def serialize_path(plan: Plan, frame_id: str, stamp_ns: int) -> bytes:
    """Return the CDR of :func:`giwc_planner.formats.messages.path` (pose k at stamp + t_k)."""
    writer = _Writer()
    writer.header(frame_id, stamp_ns)
    positions = np.asarray(plan.positions, dtype=float)
    writer.uint32(len(plan.times))
    for k, t in enumerate(plan.times):
        writer.header(frame_id, stamp_ns + int(round(float(t) * 1e9)))
        writer.doubles(tuple(positions[k]) + _IDENTITY)
    return bytes(writer.buffer)


#: Topic -> serializer of the outputs written directly.
SERIALIZERS = {'com_trajectory': serialize_trajectory, 'com_path': serialize_path}
