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

"""Time semantics of re-planning: grid rounding, exact propagation, shifted sequences."""

from giwc_planner.exceptions import ContactError
from giwc_planner.geometry.schedule import compute_stance_schedule
from giwc_planner.online.timing import (carry_state, compute_start_step, propagate_state,
                                        shift_sequence)
from giwc_planner.online.walks import make_walk
import numpy as np
import pytest


@pytest.mark.parametrize('elapsed, expected', [
    (0.0, 0), (-3.0, 0), (0.3, 3), (0.3 + 5e-7, 3), (0.3 - 5e-7, 3), (0.3001, 4),
    (0.2999, 3), (1.05, 11), (7.2, 72)])
def test_start_step_rounds_up_to_the_grid(elapsed, expected):
    """A re-plan starts at the first grid time at or after it (1 us counts as on it)."""
    assert compute_start_step(elapsed, 0.1) == expected


def test_start_step_rejects_a_time_that_is_not_finite():
    """A NaN time is an error, not step 0."""
    with pytest.raises(ContactError, match='finite'):
        compute_start_step(float('nan'), 0.1)


def test_propagation_integrates_a_constant_acceleration_exactly():
    """The carried state is the closed-form solution of p'' = a."""
    p, v, a = np.array([0.1, -0.2, 0.7]), np.array([0.3, 0.0, -0.1]), np.array([1.0, 2.0, 0.5])
    tau = 0.037
    position, velocity = propagate_state(p, v, a, tau)
    # Reference: many tiny exact sub-steps (semi-implicit midpoint is exact for constant a).
    q, w = p.copy(), v.copy()
    for _ in range(1000):
        step = tau / 1000
        q = q + step * (w + 0.5 * step * a)
        w = w + step * a
    np.testing.assert_allclose(position, q, atol=1e-12)
    np.testing.assert_allclose(velocity, w, atol=1e-12)


def test_carry_crosses_each_step_with_its_own_acceleration():
    """From 0.13 s before step 5 (dt 0.1): 0.03 s of step 3's, then 0.1 s of step 4's."""
    p, v = np.array([0.1, -0.2, 0.7]), np.array([0.3, 0.0, -0.1])
    accelerations = {3: np.array([1.0, 0.0, 0.0]), 4: np.array([0.0, -2.0, 0.5])}
    asked = []

    def acceleration_of(j):
        asked.append(j)
        return accelerations[j]

    position, velocity = carry_state(p, v, 0.37, 5, 0.1, acceleration_of)
    assert asked == [3, 4]
    q, w = propagate_state(p, v, accelerations[3], 0.03)
    q, w = propagate_state(q, w, accelerations[4], 0.1)
    np.testing.assert_allclose(position, q, atol=1e-15)
    np.testing.assert_allclose(velocity, w, atol=1e-15)
    # Within one step it is the single propagation; on the grid it is the state itself.
    one = carry_state(p, v, 0.46, 5, 0.1, acceleration_of)
    np.testing.assert_allclose(one[0], propagate_state(p, v, accelerations[4], 0.04)[0],
                               atol=1e-15)
    asked.clear()
    same = carry_state(p, v, 0.5 - 1e-9, 5, 0.1, acceleration_of)
    assert asked == [] and np.array_equal(same[0], p)


def test_carry_from_before_the_stamp_uses_what_the_robot_does_then():
    """Before the stamp: one stretch with step -1's acceleration, however early the state."""
    p, v = np.zeros(3), np.array([0.2, 0.0, 0.0])
    asked = []

    def standing(j):
        asked.append(j)
        return np.zeros(3)

    position, velocity = carry_state(p, v, -0.05, 0, 0.1, standing)
    np.testing.assert_allclose(position, [0.01, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(velocity, v)
    assert asked == [-1]
    asked.clear()
    position, _ = carry_state(p, v, -3600.0, 1, 0.1, standing)  # an hour ahead: O(1)
    np.testing.assert_allclose(position, [720.02, 0.0, 0.0], rtol=1e-12)
    assert asked == [-1, 0]


def test_shifted_sequence_drops_finished_contacts_and_keeps_the_stance():
    """Phases over by the new start go; a foot on the ground stays, from t = 0."""
    sequence = make_walk(4).sequence
    shifted = shift_sequence(sequence, 1.5)
    names = [phase.surface.name for phase in shifted.phases]
    assert names == [p.surface.name for p in sequence.phases if p.t_off > 1.5]
    assert 'right_0' not in names and 'left_0' not in names
    for phase in shifted.phases:
        original = next(p for p in sequence.phases if p.surface.name == phase.surface.name)
        assert phase.t_on == pytest.approx(max(original.t_on - 1.5, 0.0))
        assert phase.t_off == pytest.approx(original.t_off - 1.5)
    np.testing.assert_array_equal(shifted.goal, sequence.goal)
    assert shifted.start is None


def test_shifted_schedule_is_the_tail_of_the_schedule():
    """Sampling the shifted sequence gives the same contacts as the original from k dt."""
    sequence = make_walk(4, 'rough', seed=2).sequence
    full = compute_stance_schedule(sequence, 0.1)
    for step in (1, 7, 13, 30, full.num_steps - 1):
        shifted = shift_sequence(sequence, step * 0.1)
        tail = compute_stance_schedule(shifted, 0.1)
        assert tail.num_steps == full.num_steps - step
        for k in range(tail.num_steps + 1):
            ours = {shifted.phases[i].surface.name
                    for i in tail.stances[tail.stance_of_step[k]]}
            theirs = {sequence.phases[i].surface.name
                      for i in full.stances[full.stance_of_step[step + k]]}
            assert ours == theirs


def test_nothing_left_after_the_end():
    """Shifting to the end of the sequence or beyond is an error."""
    sequence = make_walk(2).sequence
    with pytest.raises(ContactError, match='over'):
        shift_sequence(sequence, sequence.duration)
