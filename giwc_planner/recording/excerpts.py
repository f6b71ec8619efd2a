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
Bounded excerpts of messages that are not recorded in full.

A message the node rejected, or one larger than the recorder's ``max_message_bytes``, is
recorded as a small, valid summary instead of its (possibly huge or malformed) payload:

- topic :data:`EXCERPT_TOPIC` (``/rejected_inputs``), type :data:`EXCERPT_TYPE`
  (``diagnostic_msgs/msg/DiagnosticArray``), offered QoS reliable, volatile, keep last 10;
- ``header.stamp`` = the log (arrival) time of the original message, ``frame_id`` empty;
- one ``DiagnosticStatus``: ``level`` ERROR for a rejected input, WARN for a message only
  too large; ``name`` :data:`EXCERPT_STATUS_NAME`; ``message`` the reason, a word first
  (``bad_input: 3 poses but 2 sizes``); ``hardware_id``
  empty; ``values`` (all strings), in this order:

  ======================  =================================================================
  ``topic``               topic of the original message
  ``type``                its type, ``pkg/msg/Type``
  ``size_bytes``          size of its CDR payload [bytes] (encapsulation header included)
  ``log_time_ns``         its log (arrival) time [ns since the epoch]
  ``stamp_ns``            its own stamp [ns], for example the sequence stamp; ``''`` unknown
  ``reason``              the reason word: the text of ``message`` before its first ``:``
                          (``bad_input``, ``message_too_large``), as in ``planner_status``
  ``excerpt_bytes``       number of payload bytes in the excerpt, at most ``excerpt_bytes``
  ``excerpt_hex``         the first ``excerpt_bytes`` bytes of the payload, lowercase hex
  ``sha256``              SHA-256 of the whole payload, lowercase hex
  ======================  =================================================================

Every text field is cut to :data:`MAX_TEXT_CHARS` characters (the reason word to
:data:`MAX_WORD_CHARS`), so a summary never exceeds :func:`max_excerpt_message_bytes` bytes
whatever the input (7.4 kB with the default 256 excerpt bytes; typically 1 kB).
"""

import hashlib
from typing import Optional

from .cdr import CdrWriter
from .errors import RecordingError

#: Topic of the excerpts in a bag.
EXCERPT_TOPIC = '/rejected_inputs'

#: Message type of the excerpts.
EXCERPT_TYPE = 'diagnostic_msgs/msg/DiagnosticArray'

#: ``DiagnosticStatus.name`` of an excerpt.
EXCERPT_STATUS_NAME = 'giwc_planner/recording'

#: Default number of payload bytes kept in an excerpt.
DEFAULT_EXCERPT_BYTES = 256

#: Largest allowed number of payload bytes in an excerpt.
MAX_EXCERPT_BYTES = 4096

#: Longest topic, type or reason text kept [characters].
MAX_TEXT_CHARS = 512

#: Longest reason word kept [characters].
MAX_WORD_CHARS = 64

#: ``DiagnosticStatus`` levels.
LEVEL_WARN = 1
LEVEL_ERROR = 2

#: Reason word of a message larger than the recorder's cap.
REASON_TOO_LARGE = 'message_too_large'

_VALUE_KEYS = ('topic', 'type', 'size_bytes', 'log_time_ns', 'stamp_ns', 'reason',
               'excerpt_bytes', 'excerpt_hex', 'sha256')
_INT32_MAX = 2 ** 31 - 1


def check_excerpt_bytes(excerpt_bytes: int) -> int:
    """
    Return ``excerpt_bytes`` after checking it is an integer in [0, MAX_EXCERPT_BYTES].

    Raises
    ------
    RecordingError
        The value is out of range or not an integer.

    """
    if (isinstance(excerpt_bytes, bool) or not isinstance(excerpt_bytes, int)
            or not 0 <= excerpt_bytes <= MAX_EXCERPT_BYTES):
        raise RecordingError(f'excerpt_bytes must be an integer in [0, {MAX_EXCERPT_BYTES}], '
                             f'got {excerpt_bytes!r}')
    return excerpt_bytes


def max_excerpt_message_bytes(excerpt_bytes: int = DEFAULT_EXCERPT_BYTES) -> int:
    """
    Return an upper bound of the size of an excerpt message [bytes].

    Parameters
    ----------
    excerpt_bytes : int
        Payload bytes kept, see :func:`build_excerpt`.

    Returns
    -------
    int
        Bound on the CDR size: headers, three texts of at most :data:`MAX_TEXT_CHARS`
        characters (topic, type, reason), the reason word, four numbers, the hex excerpt and
        the digest, each with its length and padding.

    """
    def string(size):  # length, bytes, NUL, up to 3 bytes of padding before the next
        return 4 + size + 1 + 3
    text = string(4 * MAX_TEXT_CHARS)               # UTF-8: at most 4 bytes a character
    number = string(20)                             # decimal digits of an int64 or uint64
    header = 4 + 4 + 4 + string(0)                  # encapsulation, stamp, frame_id
    status = 4 + 4 + string(len(EXCERPT_STATUS_NAME)) + text + string(0) + 4
    keys = sum(string(len(key)) for key in _VALUE_KEYS)
    values = (2 * text + string(4 * MAX_WORD_CHARS) + 4 * number + string(2 * excerpt_bytes)
              + string(64))
    return header + status + keys + values


def _cut(text: str, limit: int = MAX_TEXT_CHARS) -> str:
    """Return ``text`` cut to ``limit`` characters (marked with an ellipsis)."""
    text = str(text)
    if len(text) <= limit:
        return text
    return text[:limit - 1] + '\u2026'


def build_excerpt(topic: str, type_name: str, data: bytes, log_time_ns: int, reason: str,
                  stamp_ns: Optional[int] = None, excerpt_bytes: int = DEFAULT_EXCERPT_BYTES,
                  level: int = LEVEL_ERROR) -> bytes:
    """
    Serialize the excerpt message of a message not recorded in full (see the module doc).

    Parameters
    ----------
    topic : str
        Topic of the original message.
    type_name : str
        Its type, for example ``'geometry_msgs/msg/PoseArray'``.
    data : bytes
        Its CDR payload (any bytes: it need not be a valid message).
    log_time_ns : int
        Its log (arrival) time [ns], also the excerpt's ``header.stamp``.
    reason : str
        Why it is not recorded in full; start with a word (``'bad_input: ...'``).
    stamp_ns : int, optional
        Its own stamp [ns] (the sequence stamp of a contact sequence), when known.
    excerpt_bytes : int
        Number of leading payload bytes to keep, in [0, MAX_EXCERPT_BYTES].
    level : int
        ``DiagnosticStatus`` level: :data:`LEVEL_ERROR` (rejected) or :data:`LEVEL_WARN`.

    Returns
    -------
    bytes
        The CDR-serialized ``diagnostic_msgs/msg/DiagnosticArray``.

    Raises
    ------
    RecordingError
        ``data`` is not bytes, a time is not integer nanoseconds, or ``excerpt_bytes`` or
        ``level`` is out of range.

    """
    if not isinstance(data, (bytes, bytearray, memoryview)):
        raise RecordingError(f'data must be bytes, got {type(data).__name__}')
    check_excerpt_bytes(excerpt_bytes)
    if level not in (0, LEVEL_WARN, LEVEL_ERROR, 3):
        raise RecordingError(f'level must be a DiagnosticStatus level 0..3, got {level!r}')
    for name, value in (('log_time_ns', log_time_ns), ('stamp_ns', stamp_ns)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                  or not -2 ** 63 <= value < 2 ** 64):
            raise RecordingError(f'{name} must be integer nanoseconds, got {value!r}')
    data = bytes(data)
    head = data[:excerpt_bytes]
    reason_text = _cut(reason)
    values = {
        'topic': _cut(topic),
        'type': _cut(type_name),
        'size_bytes': str(len(data)),
        'log_time_ns': str(log_time_ns),
        'stamp_ns': '' if stamp_ns is None else str(stamp_ns),
        'reason': _cut(reason_text.split(':', 1)[0].strip(), MAX_WORD_CHARS),
        'excerpt_bytes': str(len(head)),
        'excerpt_hex': head.hex(),
        'sha256': hashlib.sha256(data).hexdigest(),
    }
    writer = CdrWriter()
    seconds, nanoseconds = divmod(log_time_ns, 1_000_000_000)
    writer.write_int32(max(min(seconds, _INT32_MAX), -_INT32_MAX - 1))  # Header stamp.sec
    writer.write_uint32(nanoseconds)                # stamp.nanosec
    writer.write_string('')                         # frame_id
    writer.write_uint32(1)                          # status[] length
    writer.write_uint8(level)
    writer.write_string(EXCERPT_STATUS_NAME)
    writer.write_string(reason_text)                # message
    writer.write_string('')                         # hardware_id
    writer.write_uint32(len(values))                # values[] length
    for key in _VALUE_KEYS:
        writer.write_string(key)
        writer.write_string(values[key])
    return writer.to_bytes()
