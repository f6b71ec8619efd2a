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

"""Tests of the independent check: span-form realizability by LP and by NNLS, per plan."""

import math

from giwc_planner.cones.giwc import compute_cone_distance
from giwc_planner.exceptions import ContactError
from giwc_planner.geometry.contact import make_surface
from giwc_planner.geometry.schedule import compute_stance_schedule, ContactPhase, ContactSequence
from giwc_planner.verify import contact_forces
from giwc_planner.verify.contact_forces import (check_plan, check_trajectory,
                                                compute_contact_wrench,
                                                compute_realizability_residual,
                                                compute_realizability_residuals,
                                                compute_vertex_force_generators,
                                                REALIZABILITY_TOLERANCE)
import numpy as np
import pytest
from scipy.optimize import linprog

MASS = 50.0
GRAVITY = np.array([0.0, 0.0, -9.81])
MU = 0.65


def _flat_feet():
    """Return a flat double-support stance, feet along y at x = +-0.12 m."""
    return [make_surface([0.12, 0.0, 0.0], [0.0, 0.0, math.pi / 2], name='right'),
            make_surface([-0.12, 0.0, 0.0], [0.0, 0.0, math.pi / 2], name='left')]


def _brute_force_feasible(surfaces, wrench):
    """Decide realizability with per-corner 3D forces and explicit pyramid inequalities."""
    corners = [(s, v) for s in surfaces for v in s.vertices_in_world()]
    count = len(corners)
    a_eq = np.zeros((6, 3 * count))
    a_ub = []
    for index, (surface, vertex) in enumerate(corners):
        cols = slice(3 * index, 3 * index + 3)
        a_eq[:3, cols] = np.eye(3)
        a_eq[3:, cols] = np.array([[0.0, -vertex[2], vertex[1]], [vertex[2], 0.0, -vertex[0]],
                                   [-vertex[1], vertex[0], 0.0]])
        local = surface.rotation.T
        mu = surface.pyramid_mu
        for axis in (0, 1):
            for sign in (1.0, -1.0):
                row = np.zeros(3 * count)
                row[cols] = sign * local[axis] - mu * local[2]
                a_ub.append(row)
        row = np.zeros(3 * count)
        row[cols] = -local[2]
        a_ub.append(row)
    result = linprog(np.zeros(3 * count), A_ub=np.array(a_ub), b_ub=np.zeros(len(a_ub)),
                     A_eq=a_eq, b_eq=wrench, bounds=(None, None), method='highs')
    assert result.status in (0, 2)
    return result.status == 0


def test_generators_shape_and_normal_component():
    """Each surface gives 16 generators whose normal component is 1 and tangent mu'."""
    surfaces = _flat_feet() + [make_surface([0.0, 0.5, 0.3], [0.3, -0.4, 0.2], mu=0.5,
                                            friction_model='inner')]
    points, generators = compute_vertex_force_generators(surfaces)
    assert points.shape == (48, 3) and generators.shape == (48, 3)
    for index, surface in enumerate(surfaces):
        local = generators[16 * index:16 * index + 16] @ surface.rotation
        np.testing.assert_allclose(local[:, 2], 1.0)
        np.testing.assert_allclose(np.abs(local[:, :2]), surface.pyramid_mu)


def test_static_standing_wrench_is_realizable():
    """A CoM at rest above a flat double-support stance needs a realizable wrench."""
    wrench = compute_contact_wrench([0.0, 0.0, 0.7], [0.0, 0.0, 0.0], MASS, GRAVITY)
    assert compute_realizability_residual(_flat_feet(), wrench) <= REALIZABILITY_TOLERANCE


def test_sideways_pull_beyond_friction_is_not_realizable():
    """A horizontal acceleration above mu g cannot be produced by flat feet."""
    # The pull also shifts the CoP by z a / g; a CoM 0.1 m high keeps it on the feet.
    within = compute_contact_wrench([0.0, 0.0, 0.1], [0.6 * 9.81, 0.0, 0.0], MASS, GRAVITY)
    sliding = compute_contact_wrench([0.0, 0.0, 0.1], [0.7 * 9.81, 0.0, 0.0], MASS, GRAVITY)
    tipping = compute_contact_wrench([0.0, 0.0, 0.7], [0.6 * 9.81, 0.0, 0.0], MASS, GRAVITY)
    assert compute_realizability_residual(_flat_feet(), within) <= REALIZABILITY_TOLERANCE
    assert compute_realizability_residual(_flat_feet(), sliding) > 1e-3
    assert compute_realizability_residual(_flat_feet(), tipping) > 1e-3


def test_empty_stance_realizes_only_zero():
    """With no contact only the zero wrench is realizable."""
    assert compute_realizability_residual([], np.zeros(6)) == 0.0
    assert compute_realizability_residual([], [0.0, 0.0, 10.0, 0.0, 0.0, 0.0]) == 1.0


def test_single_foot_matches_analytic_condition():
    """A pure force at c on a flat foot is realizable iff c is on the foot and in friction."""
    foot = make_surface([0.1, -0.2, 0.0], length=0.24, width=0.18, mu=MU)
    rng = np.random.default_rng(1)
    checked = 0
    for _ in range(300):
        point = np.array([0.1 + rng.uniform(-0.2, 0.2), -0.2 + rng.uniform(-0.15, 0.15), 0.0])
        force = np.array([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.2, 1.0)]) * 400
        inside = max(abs(point[0] - 0.1) / 0.12, abs(point[1] + 0.2) / 0.09)
        friction = max(abs(force[0]), abs(force[1])) / (MU * force[2])
        if abs(inside - 1.0) < 0.02 or abs(friction - 1.0) < 0.02:
            continue
        expected = inside < 1.0 and friction < 1.0
        wrench = np.concatenate([force, np.cross(point, force)])
        residual = compute_realizability_residual([foot], wrench)
        assert (residual <= REALIZABILITY_TOLERANCE) == expected, (point, force, residual)
        checked += 1
    assert checked > 200


def test_residual_agrees_with_brute_force_lp():
    """The span-form residual is zero exactly when the per-force LP is feasible."""
    surfaces = [make_surface([0.15, 0.0, 0.05], [-0.3, 0.1, 1.5], name='a'),
                make_surface([-0.15, 0.25, 0.0], [0.2, 0.0, 1.6], name='b'),
                make_surface([0.0, 0.6, 0.5], [0.0, -0.8, 0.0], length=0.18, name='hand')]
    rng = np.random.default_rng(7)
    positions = np.column_stack([rng.uniform(-0.3, 0.3, 200), rng.uniform(-0.2, 0.8, 200),
                                 rng.uniform(0.4, 0.9, 200)])
    accelerations = rng.normal(0.0, 4.0, (200, 3))
    wrenches = np.array([compute_contact_wrench(p, a, MASS, GRAVITY)
                         for p, a in zip(positions, accelerations)])
    residuals = compute_realizability_residuals(surfaces, wrenches)
    outcomes = set()
    for wrench, residual in zip(wrenches, residuals):
        if 1e-9 < residual < 1e-4:
            continue  # too close to the cone boundary to compare two solvers
        feasible = residual <= 1e-9
        assert _brute_force_feasible(surfaces, wrench) == feasible
        outcomes.add(feasible)
    assert outcomes == {True, False}


def test_batched_residuals_match_single_calls():
    """The batched residual equals the one-wrench residual for each wrench."""
    rng = np.random.default_rng(3)
    wrenches = rng.normal(0.0, 200.0, (20, 6))
    batched = compute_realizability_residuals(_flat_feet(), wrenches)
    single = [compute_realizability_residual(_flat_feet(), w) for w in wrenches]
    np.testing.assert_allclose(batched, single, atol=1e-9)


def test_check_trajectory_finds_worst_step():
    """Standing still passes; one large sideways acceleration fails at that step."""
    feet = _flat_feet()
    sequence = ContactSequence(phases=tuple(ContactPhase(s, 0.0, 1.0) for s in feet),
                               goal=[0.0, 0.0, 0.7])
    schedule = compute_stance_schedule(sequence, 0.1)
    positions = np.tile([0.0, 0.0, 0.7], (11, 1))
    accelerations = np.zeros((10, 3))
    result = check_trajectory(sequence, schedule, positions, accelerations, MASS, GRAVITY)
    assert result.passed and result.residuals.shape == (11,)
    accelerations[3] = [8.0, 0.0, 0.0]
    result = check_trajectory(sequence, schedule, positions, accelerations, MASS, GRAVITY)
    assert not result.passed and result.worst_step == 3
    assert result.max_residual == pytest.approx(result.residuals[3])


def test_check_trajectory_final_step_is_static():
    """The last step uses zero acceleration, so a CoM beside the feet fails there."""
    feet = _flat_feet()
    sequence = ContactSequence(phases=tuple(ContactPhase(s, 0.0, 0.2) for s in feet),
                               goal=[0.5, 0.0, 0.7])
    schedule = compute_stance_schedule(sequence, 0.1)
    positions = np.array([[0.0, 0.0, 0.7], [0.0, 0.0, 0.7], [0.5, 0.0, 0.7]])
    result = check_trajectory(sequence, schedule, positions, np.zeros((2, 3)), MASS, GRAVITY)
    assert result.worst_step == 2 and not result.passed


def test_cone_distance_agrees_with_the_lp():
    """compute_cone_distance (NNLS, used by the planner) classifies wrenches as the LP does."""
    surfaces = [make_surface([0.0, 0.1, 0.0]), make_surface([0.3, -0.1, 0.1], [0.0, 0.2, 0.3])]
    rng = np.random.default_rng(11)
    agree = 0
    for _ in range(200):
        position = rng.uniform([-0.4, -0.5, 0.3], [0.7, 0.5, 1.0])
        acceleration = rng.normal(scale=3.0, size=3)
        wrench = compute_contact_wrench(position, acceleration, 50.0, (0.0, 0.0, -9.81))
        distance = compute_cone_distance(surfaces, wrench)
        residual = compute_realizability_residual(surfaces, wrench)
        if min(distance, residual) > 1e-4 or max(distance, residual) <= 1e-9:
            agree += 1
        else:
            assert (distance <= 1e-6) == (residual <= 1e-6), (distance, residual)
    assert agree >= 190


def _standing(feet, horizon=1.0):
    """Return a sequence standing on ``feet`` and its schedule at 0.1 s."""
    sequence = ContactSequence(phases=tuple(ContactPhase(s, 0.0, horizon) for s in feet),
                               goal=[0.0, 0.0, 0.7])
    return sequence, compute_stance_schedule(sequence, 0.1)


def test_check_plan_agrees_with_the_lp():
    """The NNLS check and the reference LP classify the same steps as realizable."""
    sequence, schedule = _standing(_flat_feet())
    rng = np.random.default_rng(11)
    positions = np.tile([0.0, 0.0, 0.7], (11, 1)) + rng.normal(0.0, 0.1, (11, 3))
    accelerations = rng.normal(0.0, 4.0, (11, 3))
    accelerations[-1] = 0.0
    check = check_plan(sequence, schedule, positions, accelerations, MASS, GRAVITY)
    lp = check_trajectory(sequence, schedule, positions, accelerations[:-1], MASS, GRAVITY)
    inside_nnls = check.residuals <= 1e-9
    inside_lp = lp.residuals <= 1e-9
    assert np.array_equal(inside_nnls, inside_lp)
    assert inside_nnls.any() and not inside_nnls.all(), 'both kinds of steps are sampled'
    assert check.max_residual == pytest.approx(check.residuals.max())
    assert check.worst_step == int(np.argmax(check.residuals)) and check.time_s > 0.0


def test_check_plan_residual_is_the_missing_body_weight():
    """A CoM 1 m beside the feet at rest fails; a small excess fails by a small residual."""
    sequence, schedule = _standing(_flat_feet(), 0.1)
    positions = np.array([[0.0, 0.0, 0.7], [1.0, 0.0, 0.7]])
    check = check_plan(sequence, schedule, positions, np.zeros((2, 3)), MASS, GRAVITY)
    assert check.residuals[0] <= 1e-12 and not check.passed
    # Torques are divided by the stance radius (0.21 m): 0.8 m of lever arm is several
    # body weights of edge force missing.
    assert check.worst_step == 1 and check.max_residual > 1.0
    just_out = np.array([[0.0, 0.0, 0.7], [0.213, 0.0, 0.7]])  # 3 mm past the outer edge
    check = check_plan(sequence, schedule, just_out, np.zeros((2, 3)), MASS, GRAVITY)
    assert check.worst_step == 1 and 1e-3 < check.max_residual < 0.05
    # Accelerating sideways faster than friction allows fails too.
    sideways = np.array([[0.0, 0.0, 0.7], [0.0, 0.0, 0.7]])
    accelerations = np.array([[9.81 * 1.65, 0.0, 0.0], [0.0, 0.0, 0.0]])
    check = check_plan(sequence, schedule, sideways, accelerations, MASS, GRAVITY)
    assert check.worst_step == 0 and check.max_residual > 0.3


def test_check_plan_rejects_wrong_shapes():
    """Arrays that do not match the schedule raise ContactError."""
    sequence, schedule = _standing(_flat_feet())
    with pytest.raises(ContactError):
        check_plan(sequence, schedule, np.zeros((3, 3)), np.zeros((11, 3)), MASS, GRAVITY)


def test_check_plan_spans_follow_the_surfaces_not_their_indices():
    """A new surface at the same phase index is checked on its own span; the cache is bounded."""
    positions = np.tile([0.0, 0.0, 0.7], (11, 1))
    positions[:, 0] = np.linspace(0.0, 0.5, 11)  # walks over the second stance's feet
    accelerations = np.zeros((11, 3))
    near, _ = _standing(_flat_feet())
    ahead = [make_surface([0.5 + x, 0.0, 0.0], [0.0, 0.0, math.pi / 2]) for x in (0.12, -0.12)]
    far, schedule = _standing(ahead)
    for sequence in (near, far, near):
        check = check_plan(sequence, schedule, positions, accelerations, MASS, GRAVITY)
        lp = check_trajectory(sequence, schedule, positions, accelerations[:-1], MASS, GRAVITY)
        assert np.array_equal(check.residuals <= 1e-9, lp.residuals <= 1e-9)
        assert not (check.residuals <= 1e-9).all() and (check.residuals <= 1e-9).any()
    for offset in range(contact_forces.STANCE_SPAN_CAPACITY + 5):
        moved = [make_surface([offset + 0.12, 0.0, 0.0]), make_surface([offset - 0.12, 0.0, 0.0])]
        sequence, schedule = _standing(moved, 0.1)
        check_plan(sequence, schedule, np.tile([offset, 0.0, 0.7], (2, 1)), np.zeros((2, 3)),
                   MASS, GRAVITY)
    assert len(contact_forces._stance_spans) <= contact_forces.STANCE_SPAN_CAPACITY
