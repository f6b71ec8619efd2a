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
The optimizer on the seed's scenarios, checked independently of the constraints it used.

Each plan must converge and meet its boundary conditions and height band, and the contact
wrench of every step must be realizable by friction-pyramid vertex forces, as decided by
the separate LP of :mod:`giwc_planner.verify.contact_forces` (not by the face matrix of
the solve).
"""

import dataclasses
import math
import time

from giwc_planner.cones.giwc import compute_giwc
from giwc_planner.exceptions import ContactError, InfeasibleStanceError, OcpFailed
from giwc_planner.formats.scenarios import list_scenarios, load_scenario
from giwc_planner.geometry.contact import make_surface
from giwc_planner.geometry.schedule import (ContactPhase, ContactSequence, shrink_sequence,
                                            stance_surfaces)
from giwc_planner.ocp.static_balance import compute_height_band
from giwc_planner.planner import Planner
from giwc_planner.settings import DEFAULTS, FORMULATIONS
from giwc_planner.verify.contact_forces import check_trajectory
import numpy as np
import pytest

SCENARIOS = list_scenarios()
_PLANS = {}


def plan_of(name: str, formulation: str):
    """Return (scenario, planner, plan) for a scenario and formulation (computed once)."""
    key = (name, formulation)
    if key not in _PLANS:
        scenario = load_scenario(name)
        settings = DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                formulation=formulation))
        planner = Planner(settings)
        _PLANS[key] = (scenario, planner, planner.plan(scenario.sequence))
    return _PLANS[key]


def test_all_seed_scenarios_are_present():
    """The seven scenarios of the seed's Table 2 and the two harder variants exist."""
    assert set(SCENARIOS) >= {'flat_straight', 'flat_sinusoidal', 'oblique', 'sinusoidal_ground',
                              'stairs', 'stairs_slow', 'wall_climb', 'wall_climb_vertical',
                              'box'}


@pytest.mark.parametrize('formulation', FORMULATIONS)
@pytest.mark.parametrize('name', SCENARIOS)
def test_plan_meets_boundary_conditions(name, formulation):
    """The plan converges, starts and ends where asked and stops with zero velocity."""
    scenario, _, plan = plan_of(name, formulation)
    assert plan.status == 'ok' and plan.return_status == 'Solve_Succeeded'
    assert 0.0 <= plan.max_violation <= plan_of(name, formulation)[1].settings.constraint_tolerance
    np.testing.assert_allclose(plan.positions[0], scenario.sequence.start, atol=1e-9)
    np.testing.assert_allclose(plan.positions[-1], scenario.sequence.goal, atol=1e-9)
    np.testing.assert_allclose(plan.velocities[[0, -1]], 0.0, atol=1e-9)
    assert np.all(np.isfinite(plan.accelerations))


@pytest.mark.parametrize('formulation', FORMULATIONS)
@pytest.mark.parametrize('name', SCENARIOS)
def test_plan_respects_height_band(name, formulation):
    """At every step the CoM height is inside the band above the lowest active contact."""
    scenario, planner, plan = plan_of(name, formulation)
    schedule = planner.compute_schedule(scenario.sequence)
    for k, stance_index in enumerate(schedule.stance_of_step):
        surfaces = stance_surfaces(scenario.sequence, schedule.stances[stance_index])
        z_min, z_max = compute_height_band(surfaces, planner.settings.height_bounds)
        assert z_min - 1e-6 <= plan.positions[k, 2] <= z_max + 1e-6, f'step {k}'


@pytest.mark.parametrize('formulation', FORMULATIONS)
@pytest.mark.parametrize('name', SCENARIOS)
def test_every_step_is_realizable_by_contact_forces(name, formulation):
    """An independent vertex-force LP realizes the contact wrench of every step."""
    scenario, planner, plan = plan_of(name, formulation)
    settings = planner.settings
    check = check_trajectory(scenario.sequence, planner.compute_schedule(scenario.sequence),
                             plan.positions, plan.accelerations[:-1], settings.mass,
                             settings.gravity)
    assert check.passed, f'step {check.worst_step}: residual {check.max_residual:.3g}'


@pytest.mark.parametrize('name', SCENARIOS)
def test_formulations_agree(name):
    """The face, contact-wrench and span formulations find the same optimal trajectory."""
    reference = plan_of(name, 'face')[2]
    for formulation in ('contact_wrench', 'span'):
        other = plan_of(name, formulation)[2]
        np.testing.assert_allclose(other.positions, reference.positions, atol=2e-3)


def test_perturbed_plan_fails_the_check():
    """The LP check is not vacuous: the same path with a large sideways push is rejected."""
    scenario, planner, plan = plan_of('flat_straight', 'span')
    pushed = plan.accelerations[:-1] + np.array([6.0, 0.0, 0.0])
    check = check_trajectory(scenario.sequence, planner.compute_schedule(scenario.sequence),
                             plan.positions, pushed, 50.0, (0.0, 0.0, -9.81))
    assert not check.passed


def test_flat_walk_leans_over_the_support_foot():
    """In single support the CoM is on the side of the support foot (seed section 3.1)."""
    scenario, planner, plan = plan_of('flat_straight', 'face')
    schedule = planner.compute_schedule(scenario.sequence)
    single = [i for i, stance in enumerate(schedule.stances) if len(stance) == 1]
    assert len(single) >= 5
    for index in single:
        foot = stance_surfaces(scenario.sequence, schedule.stances[index])[0]
        steps = schedule.stance_of_step == index
        assert np.sign(plan.positions[steps, 0].mean()) == np.sign(foot.center[0])


def test_margins_are_reported_per_step():
    """The plan reports one GIWC margin per step, non-negative up to the solver tolerance."""
    _, _, plan = plan_of('stairs', 'face')
    assert plan.margins.shape == (plan.num_steps + 1,)
    assert plan.min_margin > -1e-5
    assert np.max(plan.margins[np.isfinite(plan.margins)]) > 0.01


def test_structure_is_reused_and_warm_started():
    """A second plan of the same shape reuses the problem and needs fewer iterations."""
    scenario = load_scenario('flat_straight')
    planner = Planner(DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                   formulation='span')))
    first = planner.plan(scenario.sequence)
    second = planner.plan(scenario.sequence)
    assert first.build_time_s > 0.0 and second.build_time_s < first.build_time_s / 10
    assert second.iterations < first.iterations
    np.testing.assert_allclose(second.positions, first.positions, atol=1e-3)


def test_start_override_and_velocity():
    """A given start position and velocity (as from com_state) are the plan's first state."""
    scenario = load_scenario('flat_straight')
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    start = np.array([0.01, 0.02, 0.68])
    plan = planner.plan(scenario.sequence, start=start, start_velocity=[0.0, 0.05, 0.0])
    np.testing.assert_allclose(plan.positions[0], start, atol=1e-9)
    np.testing.assert_allclose(plan.velocities[0], [0.0, 0.05, 0.0], atol=1e-9)


def _one_foot_sequence(goal, duration=1.0, mu=0.65, rpy=(0.0, 0.0, 0.0)):
    foot = make_surface([0.0, 0.0, 0.0], rpy, mu=mu, name='foot')
    return ContactSequence((ContactPhase(foot, 0.0, duration),), goal=goal,
                           start=[0.0, 0.0, 0.65])


def test_statically_infeasible_stance_is_named():
    """A stance that cannot hold the robot anywhere in its band is rejected before solving."""
    sequence = _one_foot_sequence([0.0, 0.0, 0.65], mu=0.1, rpy=(0.8, 0.0, 0.0))
    with pytest.raises(InfeasibleStanceError, match=r'stance 0 .*foot') as info:
        Planner().plan(sequence)
    assert info.value.stance_index == 0 and info.value.reason == 'static_infeasible'


def _slippery_step_sequence(duration: float) -> ContactSequence:
    """Return a walk whose middle single support, ``duration`` long, cannot hold statically."""
    right = make_surface([0.12, 0.0, 0.0], name='right')
    left = make_surface([-0.12, 0.0, 0.0], name='left')
    slippery = make_surface([0.12, 0.3, 0.0], rpy=(0.8, 0.0, 0.0), mu=0.1, name='slippery')
    end_left = make_surface([-0.12, 0.6, 0.0], name='end_left')
    end_right = make_surface([0.12, 0.6, 0.0], name='end_right')
    land = 1.0 + duration
    return ContactSequence((ContactPhase(right, 0.0, 0.3), ContactPhase(left, 0.0, 1.0),
                            ContactPhase(slippery, 0.6, land),
                            ContactPhase(end_left, land - 0.3, land + 2.0),
                            ContactPhase(end_right, land, land + 2.0)),
                           goal=[0.0, 0.6, 0.7], start=[0.0, 0.0, 0.7])


def test_statically_infeasible_stance_can_be_crossed_but_not_held():
    """
    A stance that cannot hold the robot at rest is crossed dynamically, or named if held.

    This is why intermediate stances are not rejected before solving: 0.7 s on the slippery
    tilted foot is a valid plan (checked by the independent LP); 2 s on it is not, and the
    failure names that stance.
    """
    quick = _slippery_step_sequence(0.7)
    planner = Planner()
    with pytest.raises(InfeasibleStanceError, match='slippery'):
        planner.check_static(quick, planner.compute_schedule(quick))
    plan = planner.plan(quick)
    check = check_trajectory(quick, planner.compute_schedule(quick), plan.positions,
                             plan.accelerations[:-1], DEFAULTS.mass, DEFAULTS.gravity)
    assert check.passed, f'step {check.worst_step}: residual {check.max_residual:.3g}'
    with pytest.raises(InfeasibleStanceError, match=r"stance \d+ .*'slippery'") as info:
        Planner().plan(_slippery_step_sequence(2.0))
    assert info.value.reason == 'static_infeasible'


def test_margins_keep_the_plan_inside_shrunk_contacts():
    """With cop_margin and friction_margin the plan holds on the shrunk contacts too."""
    scenario = load_scenario('flat_straight')
    base = DEFAULTS.with_overrides(scenario.planner_overrides)
    margins = {'cop_margin': 0.02, 'friction_margin': 0.2}
    shrunk = shrink_sequence(scenario.sequence, margins['cop_margin'],
                             margins['friction_margin'])
    plain = Planner(base).plan(scenario.sequence)
    safe = Planner(base.with_overrides(margins)).plan(scenario.sequence)

    def realizable(plan, sequence) -> bool:
        schedule = Planner(base).compute_schedule(sequence)
        return check_trajectory(sequence, schedule, plan.positions, plan.accelerations[:-1],
                                base.mass, base.gravity).passed

    assert realizable(safe, shrunk) and realizable(safe, scenario.sequence)
    assert not realizable(plain, shrunk), 'the plain plan should use the foot edges'
    assert np.sum(safe.accelerations ** 2) > np.sum(plain.accelerations ** 2)


def test_too_large_cop_margin_is_named():
    """A margin that leaves no support area is a ContactError naming the surface."""
    sequence = _one_foot_sequence([0.0, 0.0, 0.65])
    with pytest.raises(ContactError, match="cop_margin 0.1 m leaves no support on surface 'foot'"):
        Planner(DEFAULTS.with_overrides({'cop_margin': 0.1})).plan(sequence)


def test_goal_outside_support_is_rejected_before_solving():
    """A goal the final stance cannot hold at rest is rejected with 'goal_not_static'."""
    sequence = _one_foot_sequence([0.5, 0.0, 0.65])
    with pytest.raises(InfeasibleStanceError, match='not a static balance') as info:
        Planner().plan(sequence)
    assert info.value.reason == 'goal_not_static' and info.value.stance_index == 0


def test_too_fast_schedule_fails_with_a_location():
    """A 1 m jump between feet in 0.1 s fails with a status word, a family and a step."""
    near = make_surface([0.0, 0.0, 0.0], name='near')
    far = make_surface([0.0, 1.0, 0.0], name='far')
    sequence = ContactSequence((ContactPhase(near, 0.0, 0.5), ContactPhase(far, 0.5, 1.0)),
                               goal=[0.0, 1.0, 0.65], start=[0.0, 0.0, 0.65])
    with pytest.raises(OcpFailed) as info:
        Planner(DEFAULTS.with_overrides({'max_iter': 200})).plan(sequence)
    assert info.value.status in ('infeasible', 'unreachable', 'max_iterations', 'solver_error')
    worst = info.value.worst
    assert worst['family'] != 'none' and worst['step'] >= 0 and worst['stance'] in (0, 1)
    assert f'step {worst["step"]}' in str(info.value)


def test_iteration_limit_is_reported():
    """Hitting IPOPT's iteration limit is a clear 'max_iterations' failure, not a plan."""
    scenario = load_scenario('stairs')
    planner = Planner(DEFAULTS.with_overrides(dict(scenario.planner_overrides, max_iter=2)))
    with pytest.raises(OcpFailed) as info:
        planner.plan(scenario.sequence)
    assert info.value.status == 'max_iterations'
    assert 'Maximum_Iterations_Exceeded' in info.value.return_status


def test_time_limit_is_reported():
    """Hitting the wall-time limit is a clear 'time_limit' failure."""
    scenario = load_scenario('oblique')
    planner = Planner(DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                   max_wall_time=0.005)))
    with pytest.raises(OcpFailed) as info:
        planner.plan(scenario.sequence)
    assert info.value.status == 'time_limit'


def test_planner_limits_reject_hostile_sizes():
    """Too many surfaces or too long a horizon is refused before any work."""
    scenario = load_scenario('flat_straight')
    with pytest.raises(ContactError, match='max_surfaces'):
        Planner(DEFAULTS.with_overrides({'max_surfaces': 3})).plan(scenario.sequence)
    with pytest.raises(ContactError, match='exceeds the limit'):
        Planner(DEFAULTS.with_overrides({'max_steps': 10})).plan(scenario.sequence)


@pytest.mark.parametrize('name', SCENARIOS)
def test_auto_needs_no_double_description(name, monkeypatch):
    """'auto' plans every scenario without one double description (hybrid or plain span)."""
    def forbidden(*args, **kwargs):
        raise AssertionError('auto computed a face form')
    monkeypatch.setattr('giwc_planner.cones.cache.compute_giwc', forbidden)
    monkeypatch.setattr('giwc_planner.cones.giwc.compute_face_from_span', forbidden)
    scenario = load_scenario(name)
    planner = Planner(DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                   formulation='auto')))
    plan = planner.plan(scenario.sequence)
    schedule = planner.compute_schedule(scenario.sequence)
    closure = [len(stance) > 1 and planner.cones.is_force_closure(
        stance_surfaces(scenario.sequence, stance)) for stance in schedule.stances]
    assert plan.formulation == ('hybrid' if any(closure) else 'span')
    assert plan.cone_methods == []
    # Force-closure steps have no contact row: their margin is that of all of R^6.
    closed_steps = np.array(closure)[schedule.stance_of_step]
    assert np.all(np.isinf(plan.margins[closed_steps]))
    assert np.all(np.isfinite(plan.margins[~closed_steps]))


@pytest.mark.parametrize('name', ['wall_climb', 'chimney', 'box'])
def test_force_closure_test_agrees_with_the_face_form(name):
    """A stance is found force closure exactly when its proved face form has no row."""
    scenario = load_scenario(name)
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    schedule = planner.compute_schedule(scenario.sequence)
    for stance in schedule.stances:
        surfaces = stance_surfaces(scenario.sequence, stance)
        closed = len(surfaces) > 1 and planner.cones.is_force_closure(surfaces)
        assert closed == (compute_giwc(surfaces).num_rows == 0)


def test_auto_plan_matches_the_face_formulation():
    """The hybrid reaches the face formulation's optimum, mixed sequences included."""
    for name in ('wall_climb', 'chimney', 'box'):
        auto, face = plan_of(name, 'auto')[2], plan_of(name, 'face')[2]
        dt = auto.times[1] - auto.times[0]
        costs = [float(np.sum(plan.accelerations ** 2) * dt) for plan in (auto, face)]
        # Both stop at IPOPT's tol 1e-6 (scaled), which leaves the cost within 1e-3 of the
        # common optimum (with tol 1e-9 they agree to 1e-7 on chimney).
        assert costs[0] == pytest.approx(costs[1], rel=1e-3), name
        np.testing.assert_allclose(auto.positions, face.positions, atol=1e-3)


def _with_friction(sequence, mu):
    """Return the sequence with every surface's friction coefficient set to ``mu``."""
    return dataclasses.replace(sequence, phases=tuple(
        dataclasses.replace(phase, surface=dataclasses.replace(phase.surface, mu=mu))
        for phase in sequence.phases))


def test_start_outside_the_band_is_named_before_solving():
    """A start (or goal) outside its step's height band is rejected with the numbers."""
    scenario = load_scenario('flat_straight')
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    with pytest.raises(InfeasibleStanceError, match=r'start height 0\.200 m .* \[0\.400, '
                                                    r'0\.700\]') as info:
        planner.plan(scenario.sequence, start=np.array([0.0, 0.0, 0.2]))
    assert info.value.reason == 'start_out_of_band' and info.value.stance_index == 0
    high_goal = dataclasses.replace(scenario.sequence, goal=[0.0, 1.7, 0.95])
    with pytest.raises(InfeasibleStanceError, match='goal height') as info:
        planner.plan(high_goal)
    assert info.value.reason == 'goal_out_of_band'


def test_friction_too_low_for_the_schedule_is_unreachable_and_quick():
    """Friction 0.01 cannot carry the CoM 1.7 m in 7.3 s: "unreachable", found quickly."""
    scenario = load_scenario('flat_straight')
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    start = time.process_time()  # CPU time: beside other work, wall time says little
    with pytest.raises(OcpFailed) as info:
        planner.plan(_with_friction(scenario.sequence, 0.01))
    assert info.value.status == 'unreachable' and 'friction' in str(info.value)
    # 0.4-0.8 s of CPU (190 IPOPT iterations); 5.5 s (321) without expect_infeasible_problem.
    assert time.process_time() - start < 3.0
    # Friction that suffices: planned, checked, as usual.
    plan = planner.plan(_with_friction(scenario.sequence, 0.05))
    assert plan.verification <= DEFAULTS.verify_tolerance


def test_every_plan_is_checked_and_a_failing_one_is_not_returned(monkeypatch):
    """A plan the independent check rejects raises 'verification' with step and stance."""
    scenario = load_scenario('flat_straight')
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    plan = planner.plan(scenario.sequence)
    assert 0.0 <= plan.verification <= DEFAULTS.verify_tolerance and plan.verify_time_s > 0
    # A planner bug that plans with the scenario's friction (0.65) on contacts of 0.02:
    # its plan accelerates harder than the real contacts allow, and the check (on the
    # given sequence) must catch it.
    tight = _with_friction(scenario.sequence, 0.02)
    monkeypatch.setattr('giwc_planner.planner.shrink_sequence',
                        lambda sequence, *margins: _with_friction(sequence, 0.65))
    with pytest.raises(OcpFailed) as info:
        planner.plan(tight)
    assert info.value.status == 'verification'
    assert info.value.worst['family'] == 'verification' and info.value.worst['step'] >= 0
    assert info.value.worst['violation'] > DEFAULTS.verify_tolerance
    unchecked = Planner(DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                     verify=False)))
    assert math.isnan(unchecked.plan(tight).verification)


def test_structure_cache_is_bounded_in_bytes(monkeypatch):
    """Past the byte budget the least recently used problems go; the one in use stays."""
    import giwc_planner.planner as planner_module
    planner = Planner(DEFAULTS)
    first = planner.plan(load_scenario('flat_straight').sequence)
    planner.plan(load_scenario('box').sequence)
    assert len(planner._structures) == 2 and planner.structure_bytes() > 0
    monkeypatch.setattr(planner_module, 'STRUCTURE_BUDGET_BYTES', 0)
    planner.plan(load_scenario('wall_climb').sequence)  # a new shape: the others go
    (kept,) = planner._structures.values()
    assert planner.structure_bytes() == planner_module.STRUCTURE_BYTES_PER_ROW * (
        kept.num_x + kept.num_g)
    again = planner.plan(load_scenario('flat_straight').sequence)  # rebuilt: the same plan
    np.testing.assert_allclose(again.positions, first.positions, atol=1e-6)
