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
Pair the two halves of a contact sequence (PoseArray and dims) by their stamp.

Pure Python. The halves may arrive in any order; they are combined only when their stamps
are equal (``msg_defs/ContactSequence.md``), and a half left alone expires.
"""

from collections import OrderedDict
import math
from typing import Any, List, Optional, Tuple

from .stamps import is_int
from ..exceptions import EncodingError


class SequencePairer:
    """
    Match the PoseArray and dims halves of contact sequences by stamp.

    Halves may arrive in any order. A half waits until its partner with exactly the same
    stamp arrives (then the pair is returned and forgotten), until it is older than
    ``timeout_s`` or until ``capacity`` newer halves of its kind wait (then it is dropped
    and reported by :meth:`expire`). A half with the stamp of a waiting half of the same kind
    replaces it. Nothing is ever paired across different stamps.

    Parameters
    ----------
    timeout_s : float
        Age [s] after which an unpaired half is dropped, > 0.
    capacity : int
        Largest number of waiting halves of each kind, >= 1.

    """

    KINDS = ('poses', 'dims')

    def __init__(self, timeout_s: float = 2.0, capacity: int = 8):
        if not (isinstance(timeout_s, (int, float)) and math.isfinite(timeout_s)
                and timeout_s > 0.0):
            raise EncodingError(f'pairer timeout_s must be a finite number > 0 s, got '
                                f'{timeout_s!r}')
        if not is_int(capacity) or capacity < 1:
            raise EncodingError(f'pairer capacity must be an int >= 1, got {capacity!r}')
        self.timeout_s = float(timeout_s)
        self.capacity = int(capacity)
        self._waiting = {kind: OrderedDict() for kind in self.KINDS}
        self._dropped: List[Tuple[str, int]] = []

    def add_poses(self, stamp_ns: int, payload: Any,
                  now_s: float) -> Optional[Tuple[Any, Any]]:
        """
        Offer a PoseArray half.

        Parameters
        ----------
        stamp_ns : int
            ``header.stamp`` of the PoseArray [ns].
        payload : Any
            What to hand back in the pair (typically the message).
        now_s : float
            Current time [s] (any monotonic clock, the same for every call).

        Returns
        -------
        tuple or None
            ``(poses_payload, dims_payload)`` when the dims half was waiting, else None.

        """
        return self._add('poses', stamp_ns, payload, now_s)

    def add_dims(self, stamp_ns: int, payload: Any,
                 now_s: float) -> Optional[Tuple[Any, Any]]:
        """
        Offer a dims half.

        Parameters
        ----------
        stamp_ns : int
            Stamp read from the dims header [ns].
        payload : Any
            What to hand back in the pair (typically the message).
        now_s : float
            Current time [s].

        Returns
        -------
        tuple or None
            ``(poses_payload, dims_payload)`` when the PoseArray half was waiting, else None.

        """
        return self._add('dims', stamp_ns, payload, now_s)

    def expire(self, now_s: float) -> List[Tuple[str, int]]:
        """
        Drop halves older than ``timeout_s`` and report every half dropped since last call.

        Parameters
        ----------
        now_s : float
            Current time [s].

        Returns
        -------
        list of tuple
            ``(kind, stamp_ns)`` with kind ``'poses'`` or ``'dims'``, in drop order; halves
            pushed out by the capacity limit come first.

        """
        self._expire(now_s)
        dropped, self._dropped = self._dropped, []
        return dropped

    def waiting(self, kind: str) -> List[int]:
        """Return the stamps [ns] of the waiting halves of ``kind``, oldest first."""
        return list(self._waiting[kind])

    def __len__(self) -> int:
        """Return the number of waiting halves of both kinds."""
        return sum(len(waiting) for waiting in self._waiting.values())

    def _expire(self, now_s: float):
        for kind in self.KINDS:
            waiting = self._waiting[kind]
            for stamp in [s for s, (_, t) in waiting.items() if now_s - t > self.timeout_s]:
                del waiting[stamp]
                self._dropped.append((kind, stamp))

    def _add(self, kind: str, stamp_ns: int, payload: Any,
             now_s: float) -> Optional[Tuple[Any, Any]]:
        if not is_int(stamp_ns):
            raise EncodingError(f'pairer stamp must be an int [ns], got {stamp_ns!r}')
        stamp_ns = int(stamp_ns)
        self._expire(now_s)
        other = 'dims' if kind == 'poses' else 'poses'
        if stamp_ns in self._waiting[other]:
            partner, _ = self._waiting[other].pop(stamp_ns)
            return (payload, partner) if kind == 'poses' else (partner, payload)
        waiting = self._waiting[kind]
        waiting.pop(stamp_ns, None)
        waiting[stamp_ns] = (payload, now_s)
        while len(waiting) > self.capacity:
            oldest, _ = waiting.popitem(last=False)
            self._dropped.append((kind, oldest))
        return None
