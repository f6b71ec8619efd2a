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
The re-planner: absolute times, measured starts, receding windows, fallback, reuse.

Plans are checked against things computed here, not by the re-planner: the reference
plan's states, the exact propagation of a constant acceleration, and the independent
contact-force check on the true contacts.
"""


from giwc_planner.exceptions import ContactError, OcpFailed
from giwc_planner.geometry.schedule import compute_stance_schedule
from giwc_planner.online import OnlinePlanner
from giwc_planner.online.timing import shift_sequence
from giwc_planner.online.walks import make_walk
from giwc_planner.planner import Planner
from giwc_planner.runtime import PlanningService
from giwc_planner.settings import DEFAULTS
from giwc_planner.verify.contact_forces import check_plan
import numpy as np
import pytest

WALK = make_walk(4)  # 4.3 s, 43 steps
SETTINGS = DEFAULTS.with_overrides(dict(WALK.planner_overrides, horizon=2.0))
STAMP = 100.0  # [s], any clock


def accept_walk():
    """Return a new receding-horizon re-planner that accepted the walk at STAMP; its plan."""
    online = OnlinePlanner(SETTINGS)
    return online, online.accept(WALK.sequence, STAMP)


@pytest.fixture(scope='module')
def receding():
    """Return an accepted receding-horizon re-planner and its reference (shared)."""
    return accept_walk()


def check_on_true_contacts(plan, sequence):
    """Return the independent check of a re-plan on the accepted sequence's contacts."""
    elapsed = plan.start_time_s
    shifted = shift_sequence(sequence, elapsed)
    schedule = compute_stance_schedule(shifted, plan.times[1] - plan.times[0])
    steps = plan.num_steps
    window = type(schedule)(dt=schedule.dt, num_steps=steps,
                            stances=schedule.stances[:schedule.stance_of_step[steps] + 1],
                            stance_of_step=schedule.stance_of_step[:steps + 1])
    return check_plan(shifted, window, plan.positions, plan.accelerations, SETTINGS.mass,
                      SETTINGS.gravity, SETTINGS.verify_tolerance)


def test_plans_say_where_they_start():
    """A one-shot plan starts at the stamp and ends at the goal; fields default so."""
    plan = Planner(SETTINGS).plan(WALK.sequence)
    assert plan.start_time_s == 0.0 and plan.terminal == 'goal'
    assert plan.end_time_s == pytest.approx(WALK.sequence.duration)


def test_replan_between_grid_points_starts_at_the_next_one(receding):
    """From now = stamp + 1.23 s the plan starts at 1.3 s, at the carried measured state."""
    online, reference = receding
    position = reference.positions[12] + np.array([0.004, -0.003, 0.002])
    velocity = reference.velocities[12] + np.array([0.02, 0.01, -0.01])
    plan = online.replan(STAMP + 1.23, position, velocity)
    assert plan.start_time_s == pytest.approx(1.3, abs=1e-12)
    # The robot executes the reference over [1.2, 1.3): exact integration over 0.07 s.
    tau, acceleration = 0.07, reference.accelerations[12]
    np.testing.assert_allclose(plan.positions[0],
                               position + tau * velocity + 0.5 * tau ** 2 * acceleration,
                               atol=1e-9)
    np.testing.assert_allclose(plan.velocities[0], velocity + tau * acceleration, atol=1e-9)
    # Absolute stamps: step k at stamp + start_time_s + k dt.
    np.testing.assert_allclose(STAMP + plan.start_time_s + plan.times,
                               STAMP + 1.3 + 0.1 * np.arange(plan.num_steps + 1), atol=1e-9)
    assert plan.num_steps == 20 and plan.terminal == 'reference'
    assert plan.end_time_s == pytest.approx(3.3)
    assert check_on_true_contacts(plan, WALK.sequence).passed


def test_a_lead_past_a_grid_point_carries_each_step_with_its_own_acceleration():
    """From 1.23 s with a 0.1 s lead: start at 1.4 s, 0.07 s carried on step 12, 0.1 s on 13."""
    online, reference = accept_walk()  # its own: no other test's plans
    position = reference.positions[12] + np.array([0.004, -0.003, 0.002])
    velocity = reference.velocities[12]
    plan = online.replan(STAMP + 1.23, position, velocity, lead_s=0.1)
    assert plan.start_time_s == pytest.approx(1.4, abs=1e-12)
    a12, a13 = reference.accelerations[12], reference.accelerations[13]
    assert np.linalg.norm(a12 - a13) > 1e-3  # one acceleration for both would be off
    p = position + 0.07 * velocity + 0.5 * 0.07 ** 2 * a12
    v = velocity + 0.07 * a12
    np.testing.assert_allclose(plan.positions[0], p + 0.1 * v + 0.5 * 0.1 ** 2 * a13,
                               atol=1e-9)
    np.testing.assert_allclose(plan.velocities[0], v + 0.1 * a13, atol=1e-9)


def test_past_a_window_plan_the_robot_goes_on_with_the_reference():
    """A window plan's last row continues the reference: past the window, the reference."""
    online, reference = accept_walk()  # its own: no other test's plans
    plan = online.replan(STAMP + 1.23, reference.positions[12], reference.velocities[12])
    start, n = 13, plan.num_steps
    assert plan.terminal == 'reference' and np.linalg.norm(reference.accelerations[start + n]) > 0
    np.testing.assert_array_equal(online.executed_acceleration(start + n - 1),
                                  plan.accelerations[n - 1])
    np.testing.assert_array_equal(online.executed_acceleration(start + n),
                                  reference.accelerations[start + n])
    np.testing.assert_array_equal(online.executed_acceleration(10**6), np.zeros(3))


def test_replan_on_a_grid_point_starts_there(receding):
    """A re-plan within 1 us of a grid time starts at it, from the measured state."""
    online, reference = receding
    plan = online.replan(STAMP + 2.0 + 4e-7, reference.positions[20],
                         reference.velocities[20])
    assert plan.start_time_s == pytest.approx(2.0, abs=1e-12)
    np.testing.assert_allclose(plan.positions[0], reference.positions[20], atol=1e-6)


def test_receding_windows_along_the_reference_stay_feasible():
    """Re-planned along its own plan, every window is feasible and ends on the reference."""
    online = OnlinePlanner(SETTINGS)
    reference = online.accept(WALK.sequence)
    structures = list(online.planner._structures.values())
    assert len(structures) == 2  # the reference's N and the window's M, built by accept
    n = reference.num_steps
    plan = reference
    for step in range(1, n - 1):
        # The robot is where the previous plan said (the planner's model, exactly).
        local = step - int(round(plan.start_time_s / 0.1))
        plan = online.replan(step * 0.1, plan.positions[local], plan.velocities[local])
        end = step + plan.num_steps
        assert plan.start_time_s == pytest.approx(step * 0.1)
        if step + 20 < n:
            assert plan.terminal == 'reference' and plan.num_steps == 20
            np.testing.assert_allclose(plan.positions[-1], reference.positions[end], atol=1e-9)
            np.testing.assert_allclose(plan.velocities[-1], reference.velocities[end],
                                       atol=1e-9)
        else:
            assert plan.terminal == 'goal' and end == n
            np.testing.assert_allclose(plan.positions[-1], WALK.sequence.goal, atol=1e-9)
            np.testing.assert_allclose(plan.velocities[-1], 0.0, atol=1e-9)
        assert plan.verification <= SETTINGS.verify_tolerance
        assert check_on_true_contacts(plan, WALK.sequence).passed
    assert online.counters['fallbacks'] == 0 and online.counters['failures'] == 0
    # The window structure built by accept serves every re-plan: no build after it (the
    # same objects, not a time bound: 2 ms against a 10 ms build failed on a loaded machine).
    assert list(online.planner._structures.values()) == structures
    assert online.counters['warm'] == n - 2


def test_warm_start_from_the_shifted_window_converges_in_few_iterations():
    """Along the reference the shifted solution is nearly optimal: a few iterations."""
    online = OnlinePlanner(SETTINGS)
    reference = online.accept(WALK.sequence)
    iterations = [online.replan(k * 0.1, reference.positions[k],
                                reference.velocities[k]).iterations for k in range(1, 30)]
    assert np.median(iterations) <= 4, iterations


def test_full_horizon_replans_end_at_the_goal():
    """With horizon 0 every re-plan runs to the end of the sequence, at rest at the goal."""
    online = OnlinePlanner(SETTINGS.with_overrides({'horizon': 0.0}))
    reference = online.accept(WALK.sequence)
    for step in (3, 17, 35):
        plan = online.replan(step * 0.1, reference.positions[step] + 0.002,
                             reference.velocities[step])
        assert plan.terminal == 'goal'
        assert plan.end_time_s == pytest.approx(WALK.sequence.duration)
        np.testing.assert_allclose(plan.positions[-1], WALK.sequence.goal, atol=1e-9)
    assert len(online.planner._structures) == 1  # the padded window is the reference's


def test_a_push_the_window_cannot_absorb_falls_back_to_the_full_horizon():
    """A 2-step window cannot return to the reference after a push; the full horizon can."""
    online = OnlinePlanner(SETTINGS.with_overrides({'horizon': 0.2}))
    reference = online.accept(WALK.sequence)
    velocity = reference.velocities[9] + np.array([0.0, 0.15, 0.0])
    plan = online.replan(0.9, reference.positions[9], velocity)
    assert online.counters['fallbacks'] == 1
    assert plan.terminal == 'goal' and plan.start_time_s == pytest.approx(0.9)
    np.testing.assert_allclose(plan.velocities[0], velocity, atol=1e-9)
    # The fallback is the new reference: the next windows track it, without falling back.
    assert online.reference is plan
    for step in range(10, 16):
        local = step - 9
        window = online.replan(step * 0.1, plan.positions[local], plan.velocities[local])
        assert window.terminal == 'reference'
        np.testing.assert_allclose(window.positions[-1], plan.positions[local + 2], atol=1e-9)
    assert online.counters['fallbacks'] == 1


def test_errors_are_named():
    """No sequence, after the end, the last step, a NaN state: each says what is wrong."""
    online = OnlinePlanner(SETTINGS)
    with pytest.raises(ContactError, match='accept'):
        online.replan(0.0, np.zeros(3), np.zeros(3))
    reference = online.accept(WALK.sequence)
    with pytest.raises(ContactError, match='over'):
        online.replan(5.0, reference.positions[-1], np.zeros(3))
    with pytest.raises(OcpFailed) as failure:
        online.replan(4.2, reference.positions[42], reference.velocities[42])
    assert failure.value.status == 'too_late'
    with pytest.raises(ContactError, match='finite'):
        online.replan(1.0, [np.nan, 0.0, 0.7], np.zeros(3))
    assert online.counters['failures'] == 3 and online.counters['replans'] == 3  # since accept


def test_the_replanner_is_built_from_settings_in_a_child_process():
    """The node's planning process builds it from plain settings; its plans come back."""
    results = []
    service = PlanningService(('giwc_planner.online.replanner', 'OnlinePlanner'), (SETTINGS,),
                              on_result=results.append)
    try:
        sequence = make_walk(2).sequence
        service.submit('accept', (sequence, 5.0))
        assert service.wait_idle(120.0) and results[-1].ok, results[-1].message
        reference = results[-1].value
        service.submit('replan', (5.31, reference.positions[3], reference.velocities[3]))
        assert service.wait_idle(60.0) and results[-1].ok, results[-1].message
        plan = results[-1].value
    finally:
        service.shutdown()
    assert plan.start_time_s == pytest.approx(0.4) and plan.terminal == 'goal'
    assert plan.end_time_s == pytest.approx(2.3)
