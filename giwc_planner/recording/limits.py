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
Size bounds of the recordings, their defaults and the node parameters that set them.

=============================  ===============  ==========================================
parameter                      default          bounds
=============================  ===============  ==========================================
``record_max_message_bytes``   1 MiB            one message [bytes]; a larger one is
                                                recorded as an excerpt (0: no cap)
``record_excerpt_bytes``       256              payload bytes kept in an excerpt
                                                (0..4096)
``record_split_bytes``         64 MiB           one .mcap file of a bag [bytes]; the bag
                                                goes on in ``<bag>_<k+1>.mcap`` (0: never
                                                split; else >= 1024, rosbag2's minimum)
``record_max_bytes``           2 GiB            all bags of ``record_dir`` [bytes]; the
                                                oldest are removed (0: unbounded)
``record_max_bags``            1000             number of bags of ``record_dir`` (0:
                                                unbounded)
=============================  ===============  ==========================================

Why these defaults (measured here on ``flat_straight``: 2 inputs, 3 outputs and a status,
31 346 bytes of CDR data): a run recorded as its own bag takes 90 373 bytes with
``giwc-plan`` (schemas and metadata make up two thirds; about 48 kB with ``zstd_fast``),
and a re-plan added to an open sequence bag takes 30 446 bytes. A day of interactive use on
a laptop (a run every 90 s for 24 h, about 1000 runs) then fits both bounds: 1000
single-run bags are 90 MB, well under 2 GiB. Continuous re-planning fills 2 GiB with about
70 000 re-plans, a re-plan every 1.2 s for 24 h; faster re-planning keeps the most recent
part of the day. 2 GiB is under 1 % of a 256 GB laptop disk. A 64 MiB file holds about
2200 re-plans. The largest valid message is about 112 kB (``com_trajectory`` at
``max_steps`` 600, 187 bytes a step), so the 1 MiB cap never truncates a valid plan (raise
it with ``max_steps`` past about 5000) and bounds a hostile input.
"""

from dataclasses import dataclass, fields
from typing import Mapping

from .errors import RecordingError
from .excerpts import DEFAULT_EXCERPT_BYTES, MAX_EXCERPT_BYTES

#: Default cap of one recorded message [bytes] (1 MiB).
DEFAULT_MAX_MESSAGE_BYTES = 1024 * 1024

#: Default size at which a bag goes on in a new .mcap file [bytes] (64 MiB).
DEFAULT_SPLIT_BYTES = 64 * 1024 * 1024

#: Smallest split size rosbag2's MCAP storage accepts [bytes].
MIN_SPLIT_BYTES = 1024

#: Default bound of all bags in a recording directory [bytes] (2 GiB).
DEFAULT_RECORD_MAX_BYTES = 2 * 1024 ** 3

#: Default bound of the number of bags in a recording directory.
DEFAULT_RECORD_MAX_BAGS = 1000

#: Node parameter name -> :class:`RecordingLimits` field.
PARAMETER_NAMES = {
    'record_max_message_bytes': 'max_message_bytes',
    'record_excerpt_bytes': 'excerpt_bytes',
    'record_split_bytes': 'split_bytes',
    'record_max_bytes': 'max_bytes',
    'record_max_bags': 'max_bags',
}


def check_count(name: str, value: int) -> int:
    """Return ``value`` after checking it is an integer >= 0 (raise RecordingError)."""
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise RecordingError(f'{name} must be an integer >= 0 (0: unbounded), got {value!r}')
    return value


def check_split_bytes(split_bytes: int) -> int:
    """Return ``split_bytes`` after checking it is 0 or at least :data:`MIN_SPLIT_BYTES`."""
    check_count('split_bytes', split_bytes)
    if 0 < split_bytes < MIN_SPLIT_BYTES:
        raise RecordingError(f'split_bytes must be 0 (no split) or >= {MIN_SPLIT_BYTES}, got '
                             f'{split_bytes}')
    return split_bytes


@dataclass(frozen=True)
class RecordingLimits:
    """
    Size bounds of the recordings (see the module table); 0 means unbounded.

    Parameters
    ----------
    max_message_bytes : int
        Cap of one recorded message [bytes].
    excerpt_bytes : int
        Payload bytes kept in an excerpt, in [0, 4096].
    split_bytes : int
        Size of one .mcap file at which the bag goes on in the next [bytes].
    max_bytes : int
        Bound of all bags of a recording directory [bytes].
    max_bags : int
        Bound of the number of bags of a recording directory.

    Raises
    ------
    RecordingError
        A value is negative, not an integer, or out of its range.

    """

    max_message_bytes: int = DEFAULT_MAX_MESSAGE_BYTES
    excerpt_bytes: int = DEFAULT_EXCERPT_BYTES
    split_bytes: int = DEFAULT_SPLIT_BYTES
    max_bytes: int = DEFAULT_RECORD_MAX_BYTES
    max_bags: int = DEFAULT_RECORD_MAX_BAGS

    def __post_init__(self):
        for name in ('max_message_bytes', 'max_bytes', 'max_bags'):
            check_count(name, getattr(self, name))
        check_split_bytes(self.split_bytes)
        check_count('excerpt_bytes', self.excerpt_bytes)
        if self.excerpt_bytes > MAX_EXCERPT_BYTES:
            raise RecordingError(f'excerpt_bytes must be <= {MAX_EXCERPT_BYTES}, got '
                                 f'{self.excerpt_bytes}')

    @classmethod
    def from_parameters(cls, parameters: Mapping[str, int]) -> 'RecordingLimits':
        """
        Build the limits from node parameters (:data:`PARAMETER_NAMES`); others are ignored.

        Parameters
        ----------
        parameters : Mapping[str, int]
            For example ``{'record_max_bytes': 2147483648, 'record_max_bags': 1000}``;
            a missing name keeps its default.

        Returns
        -------
        RecordingLimits
            The checked limits.

        Raises
        ------
        RecordingError
            A value is not valid (the message names the field).

        """
        known = {item.name for item in fields(cls)}
        values = {field: parameters[name] for name, field in PARAMETER_NAMES.items()
                  if name in parameters and field in known}
        return cls(**values)
