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
The initial guess: the CoM problem without contact rows, checked against SciPy's BVLS.

The active-set solver must find the same minimum as ``scipy.optimize.lsq_linear`` (an
independent bounded least-squares method), the path must meet the Euler steps, the
boundary conditions and the height band exactly, and its cost must bound every plan's
cost from below (it is a relaxation of the planner's problem).
"""

from giwc_planner.formats.scenarios import list_scenarios, load_scenario
from giwc_planner.ocp.data import compute_height_floor
from giwc_planner.ocp.initial_guess import (compute_min_acceleration_path,
                                            solve_bounded_least_squares)
from giwc_planner.planner import Planner
from giwc_planner.settings import DEFAULTS
import numpy as np
import pytest
from scipy.optimize import lsq_linear

DT = 0.1  # [s]


def second_differences(num_free: int) -> np.ndarray:
    """Return a (num_free + 2, num_free) second-difference matrix (full column rank)."""
    rows = np.zeros((num_free + 2, num_free))
    for k in range(num_free):
        rows[k:k + 3, k] = (1.0, -2.0, 1.0)
    return rows


def acceleration_cost(accelerations: np.ndarray, dt: float = DT) -> float:
    """Return the planner's cost ``sum_k |u_k|^2 dt`` [m^2/s^3]."""
    return float(np.sum(accelerations ** 2) * dt)


@pytest.mark.parametrize('seed', range(12))
def test_bounded_least_squares_matches_scipy_bvls(seed):
    """On random banded problems with random bounds, the minimum equals BVLS's."""
    rng = np.random.default_rng(seed)
    size = int(rng.integers(3, 60))
    rows = second_differences(size)
    target = rng.normal(size=size + 2) * 0.1
    center = rng.normal(size=size)
    width = rng.uniform(0.01, 0.5, size=size)
    lower, upper = center - width, center + width
    lower[rng.random(size) < 0.2] = -np.inf
    upper[rng.random(size) < 0.2] = np.inf
    z, converged = solve_bounded_least_squares(rows, target, lower, upper)
    reference = lsq_linear(rows, target, bounds=(lower, upper), method='bvls', tol=1e-12)
    assert converged
    assert np.all(z >= lower) and np.all(z <= upper)
    cost = np.sum((rows @ z - target) ** 2)
    assert cost <= np.sum((rows @ reference.x - target) ** 2) + 1e-10
    np.testing.assert_allclose(z, reference.x, atol=1e-7)


def assert_kkt_optimal(rows, target, lower, upper, z, tolerance=1e-7):
    """
    Check that ``z`` minimizes ``|rows z - target|^2`` on the box: the KKT conditions.

    The problem is convex, so they are sufficient: the gradient vanishes on free entries,
    is >= 0 where ``z`` sits at its lower bound and <= 0 at its upper bound.
    """
    gradient = rows.T @ (rows @ z - target)
    scale = max(1.0, float(np.max(np.abs(rows.T @ target))))
    assert np.all(z >= lower - 1e-9) and np.all(z <= upper + 1e-9)
    at_lower = z <= lower + 1e-9
    at_upper = z >= upper - 1e-9
    free = ~at_lower & ~at_upper
    assert np.all(np.abs(gradient[free]) <= tolerance * scale)
    assert np.all(gradient[at_lower & ~at_upper] >= -tolerance * scale)
    assert np.all(gradient[at_upper & ~at_lower] <= tolerance * scale)
    return int(np.count_nonzero(~free))


@pytest.mark.parametrize('seed', range(3))
def test_long_stepped_floors_converge(seed):
    """400 steps over random floor steps: the result meets the KKT conditions of the box QP."""
    rng = np.random.default_rng(seed)
    n = 400
    floors = np.repeat(rng.choice([0.0, 0.15, 0.3], size=n // 10 + 1), 10)[:n + 1]
    floors[:12], floors[-12:] = floors[0], floors[-1]
    lower, upper = floors[2:n] + 0.4, floors[2:n] + 0.7
    rows = np.zeros((n, n + 1))
    for k in range(n - 1):
        rows[k, k:k + 3] = (1.0, -2.0, 1.0)
    rows[n - 1, n - 1:] = (1.0, -1.0)
    target = -rows[:, [0, 1, n]] @ np.array([floors[0], floors[0], floors[-1]]) - 0.7 * (
        rows[:, [0, 1, n]].sum(axis=1))
    z, converged = solve_bounded_least_squares(rows[:, 2:n], target, lower, upper)
    assert converged
    # Many bounds are active (the floor steps push the path against the band).
    assert assert_kkt_optimal(rows[:, 2:n], target, lower, upper, z) >= 5


def test_unbounded_problem_is_the_linear_solution():
    """With infinite bounds the result solves the normal equations."""
    rows = second_differences(20)
    target = np.linspace(-1.0, 1.0, 22)
    z, converged = solve_bounded_least_squares(rows, target, np.full(20, -np.inf),
                                               np.full(20, np.inf))
    assert converged
    np.testing.assert_allclose(rows.T @ rows @ z, rows.T @ target, atol=1e-9)


def test_path_meets_euler_steps_boundary_conditions_and_band():
    """Positions, velocities and accelerations are one Euler-consistent path in the band."""
    n = 40
    lower = np.full(n + 1, 0.4)
    upper = np.full(n + 1, 0.7)
    lower[23:] += 0.55  # the floor steps up, as when the box is reached
    upper[23:] += 0.55
    start, start_velocity = np.array([0.0, 0.0, 0.7]), np.array([0.1, 0.0, 0.0])
    goal = np.array([0.0, 0.4, 1.2])
    positions, velocities, accelerations = compute_min_acceleration_path(
        start, start_velocity, goal, DT, lower, upper)
    assert positions.shape == velocities.shape == (n + 1, 3)
    assert accelerations.shape == (n, 3)
    np.testing.assert_allclose(positions[0], start)
    np.testing.assert_allclose(velocities[0], start_velocity, atol=1e-12)
    np.testing.assert_allclose(positions[n], goal)
    np.testing.assert_allclose(velocities[n], 0.0)
    np.testing.assert_allclose(positions[1:], positions[:-1] + DT * velocities[:-1], atol=1e-12)
    np.testing.assert_allclose(velocities[1:], velocities[:-1] + DT * accelerations,
                               atol=1e-12)
    z = positions[2:n, 2]
    assert np.all(z >= lower[2:n] - 1e-12) and np.all(z <= upper[2:n] + 1e-12)
    # The band binds: the path must climb 0.25 m within one step at the floor change.
    assert positions[22, 2] == pytest.approx(0.7) and positions[23, 2] == pytest.approx(0.95)


def test_path_is_the_minimum_acceleration_path():
    """No other path through the band (BVLS on the same positions) has a lower cost."""
    n = 30
    lower, upper = np.full(n + 1, 0.4), np.full(n + 1, 0.7)
    lower[15:], upper[15:] = 0.5, 0.8
    start, goal = np.array([0.0, 0.0, 0.7]), np.array([0.3, 1.0, 0.55])
    positions, _, accelerations = compute_min_acceleration_path(start, np.zeros(3), goal, DT,
                                                                lower, upper)
    # Independent formulation: accelerations as the variables' second differences, each
    # axis by BVLS over p_2 .. p_{N-1}; p_0 = p_1 = start (v_0 = 0), p_N = goal, v_N = 0.
    for axis in range(3):
        full = np.zeros((n, n + 1))
        for k in range(n - 1):
            full[k, k:k + 3] = (1.0, -2.0, 1.0)
        full[n - 1, n - 1:n + 1] = (1.0, -1.0)
        fixed = full[:, [0, 1, n]] @ np.array([start[axis], start[axis], goal[axis]])
        bounds = (lower[2:n], upper[2:n]) if axis == 2 else (-np.inf, np.inf)
        reference = lsq_linear(full[:, 2:n], -fixed, bounds=bounds, method='bvls', tol=1e-12)
        np.testing.assert_allclose(positions[2:n, axis], reference.x, atol=1e-7)
        cost = np.sum((full[:, 2:n] @ reference.x + fixed) ** 2) / DT ** 3
        assert acceleration_cost(accelerations[:, axis]) == pytest.approx(cost, rel=1e-6)


def test_short_horizons_have_a_path():
    """Horizons of 1 and 2 steps (no free position) end at the goal, at rest."""
    for n in (1, 2):
        positions, velocities, _ = compute_min_acceleration_path(
            np.zeros(3), np.zeros(3), np.array([0.01, 0.0, 0.0]), DT, np.zeros(n + 1),
            np.ones(n + 1))
        np.testing.assert_allclose(positions[n], [0.01, 0.0, 0.0])
        np.testing.assert_allclose(velocities[n], 0.0)


@pytest.mark.parametrize('name', list_scenarios())
def test_guess_cost_bounds_the_plan_cost_from_below(name):
    """Every plan costs at least its relaxation (the guess), which is finite and in band."""
    scenario = load_scenario(name)
    settings = DEFAULTS.with_overrides(scenario.planner_overrides)
    planner = Planner(settings)
    plan = planner.plan(scenario.sequence)
    schedule = planner.compute_schedule(scenario.sequence)
    floors = compute_height_floor(scenario.sequence, schedule)
    low, high = settings.height_bounds
    positions, _, accelerations = compute_min_acceleration_path(
        plan.positions[0], np.zeros(3), scenario.sequence.goal, settings.dt, floors + low,
        floors + high)
    assert np.all(np.isfinite(positions))
    guess_cost = acceleration_cost(accelerations, settings.dt)
    plan_cost = acceleration_cost(plan.accelerations[:-1], settings.dt)
    assert guess_cost <= plan_cost * (1.0 + 1e-6) + 1e-9
