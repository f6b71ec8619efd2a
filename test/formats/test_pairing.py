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

"""Tests of giwc_planner.formats.pairing: stamps pair exactly, newest first, bounded."""

from collections import Counter
import itertools

from giwc_planner.exceptions import EncodingError
from giwc_planner.formats.pairing import PAIRED, SequencePairer, SUPERSEDED, WAITING
import numpy as np
import pytest


def test_pairer_pairs_in_either_order():
    """A pose array and a dims message with equal stamps pair whichever comes first."""
    pairer = SequencePairer(timeout_s=1.0)
    assert pairer.add_poses(5, 'P5', 0.0) is None
    assert pairer.add_dims(5, 'D5', 0.1) == ('P5', 'D5')
    assert pairer.add_dims(6, 'D6', 0.2) is None
    assert pairer.add_poses(6, 'P6', 0.3) == ('P6', 'D6')
    assert len(pairer) == 0 and pairer.expire(10.0) == []


def test_pairer_never_pairs_across_stamps():
    """Halves with different stamps never pair, even interleaved."""
    pairer = SequencePairer(timeout_s=5.0, capacity=100)
    rng = np.random.default_rng(0)
    stamps = rng.permutation(40) + 1
    pairs = []
    for i, stamp in enumerate(stamps):
        kind = 'poses' if i % 2 else 'dims'
        result = getattr(pairer, f'add_{kind}')(int(stamp), (kind, int(stamp)), 0.01 * i)
        pairs.append(result)
    assert all(p is None for p in pairs)
    outcomes = Counter()
    for stamp in stamps:
        for kind in ('poses', 'dims'):
            if int(stamp) in pairer.waiting(kind):
                other = 'dims' if kind == 'poses' else 'poses'
                result = pairer.offer(other, int(stamp), (other, int(stamp)), 0.5)
                assert result.poses == ('poses', int(stamp))
                assert result.dims == ('dims', int(stamp))
                outcomes[result.outcome] += 1
    assert len(pairer) == 0
    assert sum(outcomes.values()) == 40 and outcomes['paired'] >= 1


def test_pairer_replaces_same_stamp():
    """A second pose array with the stamp of a waiting one replaces it."""
    pairer = SequencePairer()
    pairer.add_poses(7, 'old', 0.0)
    pairer.add_poses(7, 'new', 0.1)
    assert pairer.waiting('poses') == [7]
    assert pairer.add_dims(7, 'D7', 0.2) == ('new', 'D7')


def test_pairer_expires_after_timeout():
    """Unpaired halves are dropped and reported once older than timeout_s, and never paired."""
    pairer = SequencePairer(timeout_s=1.0)
    pairer.add_poses(1, 'P1', 0.0)
    pairer.add_dims(2, 'D2', 0.5)
    assert pairer.expire(1.0) == []
    assert pairer.expire(1.2) == [('poses', 1)]
    assert pairer.add_poses(2, 'P2', 1.4) == ('P2', 'D2')
    pairer.add_dims(3, 'D3', 2.0)
    assert pairer.add_poses(3, 'P3', 3.5) is None
    assert pairer.expire(3.5) == [('dims', 3)]
    assert pairer.waiting('poses') == [3]


def test_pairer_is_bounded():
    """At most capacity halves of each kind wait; the oldest are dropped and reported."""
    pairer = SequencePairer(timeout_s=100.0, capacity=3)
    for stamp in range(1, 11):
        pairer.add_poses(stamp, stamp, float(stamp))
        pairer.add_dims(1000 + stamp, stamp, float(stamp))
        assert len(pairer.waiting('poses')) <= 3 and len(pairer.waiting('dims')) <= 3
    assert pairer.waiting('poses') == [8, 9, 10]
    dropped = pairer.expire(11.0)
    assert [s for k, s in dropped if k == 'poses'] == list(range(1, 8))
    assert [s for k, s in dropped if k == 'dims'] == list(range(1001, 1008))
    assert pairer.expire(11.0) == []


def test_pairer_rejects_bad_configuration():
    """The pairer rejects a non-positive timeout, a zero capacity and non-int stamps."""
    with pytest.raises(EncodingError, match='pairer timeout_s'):
        SequencePairer(timeout_s=0.0)
    with pytest.raises(EncodingError, match='pairer capacity'):
        SequencePairer(capacity=0)
    with pytest.raises(EncodingError, match='pairer stamp'):
        SequencePairer().add_poses(1.0, 'P', 0.0)


def test_pairer_rejects_bad_arguments():
    """A bad kind, a non-finite time or a bad order window raises a named EncodingError."""
    pairer = SequencePairer()
    with pytest.raises(EncodingError, match='pairer kind'):
        pairer.offer('markers', 1, 'X', 0.0)
    with pytest.raises(EncodingError, match='pairer now_s'):
        pairer.add_dims(1, 'D', float('nan'))
    with pytest.raises(EncodingError, match='pairer now_s'):
        pairer.expire(float('inf'))
    with pytest.raises(EncodingError, match='pairer order_window_s'):
        SequencePairer(order_window_s=-1.0)


# --- order: an older sequence never supersedes a newer one -----------------------------------

def test_older_pair_completed_last_is_superseded():
    """Halves P1 P2 D2 D1: sequence 2 is paired, then sequence 1 is superseded, not returned."""
    pairer = SequencePairer(timeout_s=2.0)
    assert pairer.add_poses(1, 'P1', 0.0) is None
    assert pairer.add_poses(2, 'P2', 0.1) is None
    assert pairer.add_dims(2, 'D2', 0.2) == ('P2', 'D2')
    assert pairer.add_dims(1, 'D1', 0.3) is None
    assert pairer.newest_stamp_ns == 2
    assert pairer.counts == {'paired': 1, 'superseded': 1, 'replaced': 0, 'dropped': 0,
                             'expired': 0}
    assert len(pairer) == 0 and pairer.expire(10.0) == []


def test_offer_reports_the_superseded_pair():
    """offer() returns the superseded pair with both payloads and the newer stamp."""
    pairer = SequencePairer(timeout_s=2.0)
    assert pairer.offer('poses', 1, 'P1', 0.0).outcome == WAITING
    assert pairer.offer('poses', 2, 'P2', 0.1).outcome == WAITING
    newer = pairer.offer('dims', 2, 'D2', 0.2)
    assert (newer.outcome, newer.pair) == (PAIRED, ('P2', 'D2'))
    older = pairer.offer('dims', 1, 'D1', 0.3)
    assert (older.outcome, older.stamp_ns, older.newer_stamp_ns) == (SUPERSEDED, 1, 2)
    assert (older.poses, older.dims, older.pair) == ('P1', 'D1', None)


def test_every_arrival_order_returns_the_newest_last():
    """For all 24 orders of P1 D1 P2 D2, returned pairs increase and sequence 2 is paired."""
    halves = [('poses', 1), ('dims', 1), ('poses', 2), ('dims', 2)]
    for order in itertools.permutations(halves):
        pairer = SequencePairer(timeout_s=2.0)
        results = [pairer.offer(kind, stamp, (kind, stamp), 0.1 * i)
                   for i, (kind, stamp) in enumerate(order)]
        paired = [r.stamp_ns for r in results if r.outcome == PAIRED]
        superseded = [r.stamp_ns for r in results if r.outcome == SUPERSEDED]
        assert paired[-1] == 2 and paired == sorted(set(paired)), order
        assert sorted(paired + superseded) == [1, 2], order
        # sequence 1 is superseded exactly when its pair completes after sequence 2's
        done = {stamp: max(i for i, h in enumerate(order) if h[1] == stamp) for stamp in (1, 2)}
        assert (superseded == [1]) == (done[1] > done[2]), order


def test_random_streams_pair_in_increasing_stamp_order():
    """Shuffled streams of halves: pairs come out in increasing stamps, each stamp once."""
    rng = np.random.default_rng(42)
    for _ in range(200):
        count = int(rng.integers(1, 12))
        halves = [(kind, stamp) for stamp in range(1, count + 1) for kind in ('poses', 'dims')]
        # each half is delayed by up to 3 positions: a realistic reordering of two topics
        keys = [i + rng.uniform(0.0, 3.0) for i in range(len(halves))]
        order = [halves[i] for i in np.argsort(keys)]
        pairer = SequencePairer(timeout_s=10.0, capacity=4)
        paired, superseded = [], []
        for i, (kind, stamp) in enumerate(order):
            result = pairer.offer(kind, stamp, (kind, stamp), 0.01 * i)
            if result.outcome != WAITING:
                assert result.poses == ('poses', stamp) and result.dims == ('dims', stamp)
                (paired if result.outcome == PAIRED else superseded).append(stamp)
            assert len(pairer.waiting('poses')) <= 4 and len(pairer.waiting('dims')) <= 4
        assert paired == sorted(paired) and len(set(paired)) == len(paired)
        assert paired[-1] == count and not set(paired) & set(superseded)
        lost = count - len(paired) - len(superseded)  # both halves dropped or still waiting
        assert 2 * lost == pairer.dropped + len(pairer)


def test_republished_newest_is_paired_again():
    """A sequence re-published with the stamp of the newest pair is returned again."""
    pairer = SequencePairer()
    pairer.add_poses(5, 'P5', 0.0)
    assert pairer.add_dims(5, 'D5', 0.1) == ('P5', 'D5')
    pairer.add_dims(5, 'D5b', 0.2)
    assert pairer.add_poses(5, 'P5b', 0.3) == ('P5b', 'D5b')


def test_order_window_lets_a_clock_reset_through():
    """After order_window_s, a publisher whose clock went back is paired again."""
    pairer = SequencePairer(timeout_s=1.0, order_window_s=5.0)
    pairer.add_poses(100, 'P100', 0.0)
    assert pairer.add_dims(100, 'D100', 0.0) is not None
    pairer.add_poses(3, 'P3', 4.0)
    assert pairer.add_dims(3, 'D3', 4.5) is None  # within the window: superseded
    pairer.add_poses(4, 'P4', 5.5)
    assert pairer.add_dims(4, 'D4', 5.6) == ('P4', 'D4')
    assert pairer.newest_stamp_ns == 4 and pairer.superseded == 1


def test_window_never_shorter_than_timeout():
    """A half that waited while a newer pair formed is superseded even if the window is short."""
    pairer = SequencePairer(timeout_s=3.0, order_window_s=0.5)
    pairer.add_poses(1, 'P1', 0.0)
    pairer.add_poses(2, 'P2', 0.0)
    assert pairer.add_dims(2, 'D2', 0.1) is not None
    assert pairer.add_dims(1, 'D1', 2.9) is None and pairer.superseded == 1


def test_capacity_drops_stale_halves_first():
    """When full, a half that can only be superseded goes before a newer waiting half."""
    pairer = SequencePairer(timeout_s=100.0, capacity=2)
    pairer.add_poses(10, 'P10', 0.0)
    assert pairer.add_dims(10, 'D10', 0.0) is not None
    pairer.add_poses(11, 'P11', 1.0)  # newer, waiting for its dims
    pairer.add_poses(3, 'P3', 2.0)  # older than the newest pair: can only be superseded
    pairer.add_poses(4, 'P4', 3.0)
    assert pairer.waiting('poses') == [11, 4]
    assert pairer.expire(3.0) == [('poses', 3)]
    assert pairer.add_dims(11, 'D11', 4.0) == ('P11', 'D11')


def test_counters_tell_the_load():
    """Counters count replaced, dropped (capacity) and expired (timeout) halves."""
    pairer = SequencePairer(timeout_s=1.0, capacity=2)
    pairer.add_poses(1, 'a', 0.0)
    pairer.add_poses(1, 'b', 0.1)
    pairer.add_poses(2, 'c', 0.2)
    pairer.add_poses(3, 'd', 0.3)
    pairer.add_dims(9, 'e', 0.4)
    assert (pairer.dropped, pairer.expired) == (1, 0)
    assert pairer.expire(1.35) == [('poses', 1), ('poses', 2), ('poses', 3)]
    assert (pairer.dropped, pairer.expired) == (1, 2)
    assert pairer.counts['replaced'] == 1
    assert pairer.expire(5.0) == [('dims', 9)] and pairer.expired == 3
