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
A minimal CDR encoder: enough to build small ROS 2 messages without rclpy.

ROS 2 (rmw_fastrtps, rmw_cyclonedds) serializes messages as plain CDR (XCDR1), little
endian: a 4-byte encapsulation header ``00 01 00 00`` then each field in order, a
primitive of n bytes aligned to n relative to the end of the header; a string is its
``uint32`` length including the terminating NUL, its UTF-8 bytes and the NUL; a sequence is
its ``uint32`` element count then the elements. Padding bytes are written as zeros (rclpy
leaves them uninitialized, so two encoders agree on the values, not always on the bytes).
"""

import struct

#: Encapsulation header of little-endian plain CDR.
CDR_LE_HEADER = b'\x00\x01\x00\x00'


class CdrWriter:
    r"""
    Append CDR-encoded fields to a buffer.

    Examples
    --------
    >>> writer = CdrWriter()
    >>> writer.write_string('hi')
    >>> writer.to_bytes()
    b'\x00\x01\x00\x00\x03\x00\x00\x00hi\x00'

    """

    def __init__(self):
        self._body = bytearray()

    def _align(self, size: int) -> None:
        """Pad with zeros to a multiple of ``size`` bytes (relative to the payload start)."""
        self._body.extend(b'\x00' * (-len(self._body) % size))

    def write_uint8(self, value: int) -> None:
        """Append a ``byte``/``uint8`` in [0, 255]."""
        self._body.extend(struct.pack('<B', value))

    def write_int32(self, value: int) -> None:
        """Append an ``int32``."""
        self._align(4)
        self._body.extend(struct.pack('<i', value))

    def write_uint32(self, value: int) -> None:
        """Append a ``uint32`` (also a sequence length)."""
        self._align(4)
        self._body.extend(struct.pack('<I', value))

    def write_string(self, text: str) -> None:
        """Append a ``string``: UTF-8 bytes (NUL characters replaced by U+FFFD) and a NUL."""
        data = text.replace('\x00', '\ufffd').encode('utf-8', errors='replace')
        self.write_uint32(len(data) + 1)
        self._body.extend(data)
        self._body.extend(b'\x00')

    def to_bytes(self) -> bytes:
        """Return the serialized message, encapsulation header included."""
        return CDR_LE_HEADER + bytes(self._body)
