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
are equal (``msg_defs/ContactSequence.md``), a half left alone expires, and the arrival
order of the halves cannot let an older sequence supersede a newer one: a pair older than
a pair already returned is reported ``'superseded'``, never returned as the newest sequence.
Time is an explicit ``now_s`` argument (the node passes its clock), so tests need no sleeps.
"""

from collections import deque, OrderedDict
from dataclasses import dataclass
import math
from typing import Any, Dict, List, Optional, Tuple

from .stamps import is_int
from ..exceptions import EncodingError

#: Outcomes of :meth:`SequencePairer.offer`.
WAITING, PAIRED, SUPERSEDED = 'waiting', 'paired', 'superseded'
#: Most dropped halves kept for :meth:`SequencePairer.expire` between two calls (the
#: counters keep the totals).
MAX_DROP_REPORTS = 1024


@dataclass(frozen=True)
class PairingResult:
    """
    What became of one half offered to a :class:`SequencePairer`.

    Attributes
    ----------
    outcome : str
        ``'waiting'`` (no partner yet), ``'paired'`` (a sequence newer than every one
        returned before: plan it) or ``'superseded'`` (the pair is complete but a newer
        sequence was already paired: report it, do not plan it).
    stamp_ns : int
        Stamp of the half [ns].
    poses, dims : Any
        The two payloads, for ``'paired'`` and ``'superseded'``; None while waiting.
    newer_stamp_ns : int or None
        For ``'superseded'``: the stamp of the newer sequence paired before [ns].

    """

    outcome: str
    stamp_ns: int
    poses: Any = None
    dims: Any = None
    newer_stamp_ns: Optional[int] = None

    @property
    def pair(self) -> Optional[Tuple[Any, Any]]:
        """``(poses, dims)`` if the outcome is ``'paired'``, else None."""
        return (self.poses, self.dims) if self.outcome == PAIRED else None


class SequencePairer:
    """
    Match the PoseArray and dims halves of contact sequences by stamp, newest first.

    Halves may arrive in any order. A half waits until its partner with exactly the same
    stamp arrives, until it is older than ``timeout_s`` or until ``capacity`` newer halves
    of its kind wait (then it is dropped and reported by :meth:`expire`). A half with the
    stamp of a waiting half of the same kind replaces it. Nothing is ever paired across
    different stamps.

    Order: once a pair with stamp ``S`` has been returned, a pair completed with a stamp
    older than ``S`` within ``order_window_s`` is ``'superseded'`` (halves P1 P2 D2 D1
    give sequence 2, then sequence 1 superseded). As the window is at least ``timeout_s``,
    every pair whose halves waited while a newer one paired is caught; the window only
    ends so that a publisher whose clock went back (a restarted simulation) is heard again
    after it. Pairs returned are thus in strictly increasing stamp order within the
    window; a pair with the stamp of the newest one (a re-publication) is returned again.

    Halves that can only form a superseded pair go first when the capacity is full, then
    the earliest arrival. Counters (:attr:`counts`) tell the load: pairs returned,
    superseded, halves replaced, dropped for capacity and expired.

    Parameters
    ----------
    timeout_s : float
        Age [s] after which an unpaired half is dropped, > 0.
    capacity : int
        Largest number of waiting halves of each kind, >= 1.
    order_window_s : float
        Time [s] during which a returned pair supersedes older ones, finite and > 0; the
        larger of it and ``timeout_s`` is used.

    """

    KINDS = ('poses', 'dims')

    def __init__(self, timeout_s: float = 2.0, capacity: int = 8,
                 order_window_s: float = 10.0):
        for name, value in (('timeout_s', timeout_s), ('order_window_s', order_window_s)):
            if not _is_time(value) or value <= 0.0:
                raise EncodingError(f'pairer {name} must be a finite number > 0 s, got '
                                    f'{value!r}')
        if not is_int(capacity) or capacity < 1:
            raise EncodingError(f'pairer capacity must be an int >= 1, got {capacity!r}')
        self.timeout_s = float(timeout_s)
        self.capacity = int(capacity)
        self.order_window_s = float(order_window_s)
        self._waiting = {kind: OrderedDict() for kind in self.KINDS}
        self._dropped = deque(maxlen=MAX_DROP_REPORTS)  # (kind, stamp) not yet reported
        self._newest: Optional[Tuple[int, float]] = None  # (stamp, time) of the newest pair
        self._counts = {'paired': 0, 'superseded': 0, 'replaced': 0, 'dropped': 0,
                        'expired': 0}

    # ------------------------------------------------------------------ offering halves
    def offer(self, kind: str, stamp_ns: int, payload: Any, now_s: float) -> PairingResult:
        """
        Offer a half and say what became of it.

        Parameters
        ----------
        kind : str
            ``'poses'`` (PoseArray, stamp ``header.stamp``) or ``'dims'`` (stamp from the
            dims header slots).
        stamp_ns : int
            Stamp of the half [ns].
        payload : Any
            What to hand back in the pair (typically the message).
        now_s : float
            Current time [s] (any monotonic clock, the same for every call).

        Returns
        -------
        PairingResult
            ``'waiting'``, ``'paired'`` (with both payloads) or ``'superseded'`` (with both
            payloads and the newer stamp).

        Raises
        ------
        EncodingError
            ``pairer kind``, ``pairer stamp`` or ``pairer now_s`` on a bad argument.

        """
        if kind not in self.KINDS:
            raise EncodingError(f'pairer kind must be one of {self.KINDS}, got {kind!r}')
        if not is_int(stamp_ns):
            raise EncodingError(f'pairer stamp must be an int [ns], got {stamp_ns!r}')
        if not _is_time(now_s):
            raise EncodingError(f'pairer now_s must be a finite time [s], got {now_s!r}')
        stamp_ns, now_s = int(stamp_ns), float(now_s)
        self._expire(now_s)
        other = 'dims' if kind == 'poses' else 'poses'
        if stamp_ns in self._waiting[other]:
            partner, _ = self._waiting[other].pop(stamp_ns)
            poses, dims = (payload, partner) if kind == 'poses' else (partner, payload)
            newer = self._newer_than(stamp_ns, now_s)
            if newer is not None:
                self._counts['superseded'] += 1
                return PairingResult(SUPERSEDED, stamp_ns, poses, dims, newer)
            self._newest = (stamp_ns, now_s)
            self._counts['paired'] += 1
            return PairingResult(PAIRED, stamp_ns, poses, dims)
        waiting = self._waiting[kind]
        if waiting.pop(stamp_ns, None) is not None:
            self._counts['replaced'] += 1
        waiting[stamp_ns] = (payload, now_s)
        while len(waiting) > self.capacity:
            victim = self._eviction_victim(waiting, now_s)
            del waiting[victim]
            self._dropped.append((kind, victim))
            self._counts['dropped'] += 1
        return PairingResult(WAITING, stamp_ns)

    def add_poses(self, stamp_ns: int, payload: Any,
                  now_s: float) -> Optional[Tuple[Any, Any]]:
        """
        Offer a PoseArray half (:meth:`offer` returning only a pair to plan).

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
            ``(poses_payload, dims_payload)`` when the dims half was waiting and no newer
            sequence was paired before, else None (a superseded pair is only counted; use
            :meth:`offer` to report it).

        """
        return self.offer('poses', stamp_ns, payload, now_s).pair

    def add_dims(self, stamp_ns: int, payload: Any,
                 now_s: float) -> Optional[Tuple[Any, Any]]:
        """
        Offer a dims half (:meth:`offer` returning only a pair to plan).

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
            ``(poses_payload, dims_payload)`` when the PoseArray half was waiting and no
            newer sequence was paired before, else None.

        """
        return self.offer('dims', stamp_ns, payload, now_s).pair

    # ------------------------------------------------------------------ expiry and state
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
        if not _is_time(now_s):
            raise EncodingError(f'pairer now_s must be a finite time [s], got {now_s!r}')
        self._expire(float(now_s))
        dropped = list(self._dropped)
        self._dropped.clear()
        return dropped

    def waiting(self, kind: str) -> List[int]:
        """Return the stamps [ns] of the waiting halves of ``kind``, earliest arrival first."""
        return list(self._waiting[kind])

    @property
    def newest_stamp_ns(self) -> Optional[int]:
        """Return the stamp [ns] of the newest pair returned, or None before the first one."""
        return None if self._newest is None else self._newest[0]

    @property
    def counts(self) -> Dict[str, int]:
        """Return the totals: paired, superseded, replaced, dropped and expired."""
        return dict(self._counts)

    @property
    def dropped(self) -> int:
        """Return the number of halves pushed out by the capacity limit since creation."""
        return self._counts['dropped']

    @property
    def expired(self) -> int:
        """Return the number of halves dropped after ``timeout_s`` without their partner."""
        return self._counts['expired']

    @property
    def superseded(self) -> int:
        """Return the number of complete pairs not returned, older than a pair returned."""
        return self._counts['superseded']

    def __len__(self) -> int:
        """Return the number of waiting halves of both kinds."""
        return sum(len(waiting) for waiting in self._waiting.values())

    # ------------------------------------------------------------------ internals
    def _newer_than(self, stamp_ns: int, now_s: float) -> Optional[int]:
        """Return the newest returned stamp if it supersedes ``stamp_ns`` now, else None."""
        if self._newest is None:
            return None
        newest, paired_s = self._newest
        window = max(self.order_window_s, self.timeout_s)
        if stamp_ns < newest and now_s - paired_s <= window:
            return newest
        return None

    def _eviction_victim(self, waiting: OrderedDict, now_s: float) -> int:
        """Return the stamp to drop: a half that can only be superseded, else the earliest."""
        for stamp in waiting:
            if self._newer_than(stamp, now_s) is not None:
                return stamp
        return next(iter(waiting))

    def _expire(self, now_s: float):
        for kind in self.KINDS:
            waiting = self._waiting[kind]
            for stamp in [s for s, (_, t) in waiting.items() if now_s - t > self.timeout_s]:
                del waiting[stamp]
                self._dropped.append((kind, stamp))
                self._counts['expired'] += 1


def _is_time(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)
