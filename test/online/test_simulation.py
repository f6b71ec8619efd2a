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

"""The closed loop: pushes recovered, executed steps checked, modes compared."""

from giwc_planner.online import OnlinePlanner
from giwc_planner.online.simulation import (compute_default_push_time, Disturbances,
                                            find_largest_push, NOMINAL, Push,
                                            recommend_margins, simulate)
from giwc_planner.online.walks import make_walk
from giwc_planner.settings import DEFAULTS
from giwc_planner.verify.contact_forces import check_plan
import numpy as np
import pytest

WALK = make_walk(4)
SETTINGS = DEFAULTS.with_overrides(dict(WALK.planner_overrides, cop_margin=0.01))


@pytest.fixture(scope='module')
def online():
    """Return one re-planner for the module (structures stay cached between runs)."""
    return OnlinePlanner(SETTINGS)


def test_receding_replans_recover_a_push_with_every_step_realizable(online):
    """After a 0.2 m/s sideways push the CoM reaches the goal; every step passes the check."""
    push = Push(1.6, (0.2, 0.0, 0.0))
    result = simulate(WALK.sequence, SETTINGS, 'receding', pushes=[push], online=online)
    assert result.status == 'ok', result.failures
    assert result.goal_error_m <= 0.02 and result.infeasible_steps == 0
    # The check, redone here on the executed trajectory (acceleration robot: a = commanded).
    schedule = online.planner.compute_schedule(WALK.sequence)
    accelerations = np.vstack([result.commanded, np.zeros((1, 3))])
    check = check_plan(WALK.sequence, schedule, result.positions, accelerations,
                       SETTINGS.mass, SETTINGS.gravity, SETTINGS.verify_tolerance)
    assert np.all(check.residuals[:-1] <= SETTINGS.verify_tolerance)
    # The push is in the executed motion: the velocity jumps by it at 1.6 s (the end of
    # the interval from 1.5 s).
    k = 15
    kick = result.velocities[k + 1] - result.velocities[k] - 0.1 * result.commanded[k]
    np.testing.assert_allclose(kick, push.velocity, atol=1e-9)
    assert min(result.margins) > 0.0  # inside the true cones: the margin held


def test_open_loop_does_not_recover_the_same_push(online):
    """Without re-planning, the push carries the CoM away from the goal."""
    result = simulate(WALK.sequence, SETTINGS, 'open_loop',
                      pushes=[Push(1.6, (0.2, 0.0, 0.0))], online=online)
    assert result.status != 'ok' and result.goal_error_m > 0.1
    assert len(result.replan_times_s) == 0


def test_noise_breaks_plans_that_ride_the_cone_boundary(online):
    """With no margin, measurement noise makes executed steps unrealizable."""
    bare = SETTINGS.with_overrides({'cop_margin': 0.0})
    noisy = simulate(WALK.sequence, bare, 'receding', online=online,
                     disturbances=Disturbances(0.0, 0.001, 0.01))
    assert noisy.status == 'unrealizable_step' and noisy.infeasible_steps > 0
    exact = simulate(WALK.sequence, bare, 'receding', online=online, disturbances=NOMINAL)
    assert exact.status == 'ok' and exact.infeasible_steps == 0


def test_a_mass_error_changes_no_realizability_when_the_robot_tracks_accelerations():
    """A cone is a cone: 10 % more mass, same motion, same residuals."""
    # Each run on a planner of its own: a shared one would warm-start the second run's
    # plans from the first's, and IPOPT's iterates (within its tolerance) then differ by
    # up to 1e-5 m with the machine's BLAS; from the same start the runs agree to rounding
    # (bit for bit with single-threaded BLAS, as scripts/test.sh runs them).
    light = simulate(WALK.sequence, SETTINGS, 'receding', online=OnlinePlanner(SETTINGS),
                     disturbances=Disturbances(0.0, 0.0, 0.0))
    heavy = simulate(WALK.sequence, SETTINGS, 'receding', online=OnlinePlanner(SETTINGS),
                     disturbances=Disturbances(0.1, 0.0, 0.0))
    np.testing.assert_allclose(heavy.positions, light.positions, rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(heavy.residuals, light.residuals, rtol=0.0, atol=1e-9)


def test_a_force_controlled_robot_feels_the_mass_error(online):
    """Applying the planner's forces to 10 % more mass sinks the CoM."""
    result = simulate(WALK.sequence, SETTINGS, 'receding', online=online,
                      disturbances=Disturbances(0.1, 0.0, 0.0, robot_model='force'))
    reference = result.reference.positions[:, 2]
    assert np.min(result.positions[:, 2] - reference) < -0.01


def test_replans_between_grid_points_give_the_same_closed_loop(online):
    """At 25 Hz (off the grid) the re-plans hand over on the grid and the run is ok."""
    result = simulate(WALK.sequence, SETTINGS, 'receding', rate_hz=25.0, online=online,
                      disturbances=NOMINAL)
    assert result.status == 'ok'
    # Every 0.04 s up to 4.1 s: a re-plan after that would start at the last step.
    assert len(result.replan_times_s) == 102 and not result.failures


def test_the_bisection_brackets_the_largest_push(online):
    """The answer recovers; 1.5 resolutions more does not (monotone in the push)."""
    when = compute_default_push_time(WALK.sequence, SETTINGS)
    largest, runs = find_largest_push(WALK.sequence, SETTINGS, 'receding', (1.0, 0.0, 0.0),
                                      when, max_speed=0.8, resolution=0.1, online=online,
                                      disturbances=NOMINAL)
    statuses = {run['speed_m_s']: run['status'] for run in runs}
    assert statuses[0.0] == 'ok' and statuses[round(largest, 6)] == 'ok'
    assert 0.1 <= largest < 0.8
    failed = [speed for speed, status in statuses.items() if status != 'ok']
    assert min(failed) - largest <= 0.1 + 1e-9


def test_recommended_margins_maximize_the_weakest_direction():
    """The pair whose worst direction recovers most wins; ties go to smaller margins."""
    rows = [{'mode': 'receding', 'cop_margin': c, 'friction_margin': 0.0,
             'largest_push_m_s': pushes}
            for c, pushes in ((0.0, {'+x': 0.0, '+y': 0.5}), (0.01, {'+x': 0.3, '+y': 0.4}),
                              (0.02, {'+x': 0.3, '+y': 0.4}))]
    assert recommend_margins(rows)['cop_margin'] == 0.01
