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

r"""
Online re-planning: time-anchored re-plans from the measured state, receding or full horizon.

:class:`OnlinePlanner` keeps one accepted sequence, its stamp and its **reference** plan (the
full-horizon plan from the sequence's start, computed by :meth:`OnlinePlanner.accept`).
:meth:`OnlinePlanner.replan` plans from the measured CoM state at an absolute time: from the
first grid step ``k`` at or after it (:mod:`giwc_planner.online.timing`), with the finished
contacts dropped and the current stance kept, over a window of ``M`` steps
(:mod:`giwc_planner.online.window`):

- ``horizon = 0`` (full horizon): ``M = N``, the whole rest of the sequence, padded with
  standing at the goal so that every re-plan has the same length ``N`` and one structure;
- ``horizon > 0`` (receding horizon): ``M = round(horizon / dt)`` steps. A window that
  reaches the end of the sequence (``k + M >= N``) ends exactly as the sequence does: at the
  goal, at rest, at time ``N dt`` (steps after it padded). An earlier window ends on the
  reference: its last state is pinned to the reference plan's position and velocity at
  ``k + M``.

**Recursive feasibility.** Let window ``W_k`` (from step ``k``) be solved and the robot
follow it to step ``k' = k + s`` (``s <= M``). Then the window ``W_{k'}`` contains the
shifted solution: steps ``s .. M`` of ``W_k`` (feasible, ending on the reference state
``r_{k + M}``), continued by the reference from ``k + M`` to ``k' + M``. The junction is
consistent (same state, and the reference's own acceleration from there, which satisfies
the contact constraint at ``r_{k + M}``: that is why the structure's static last-step rows
are switched off at a reference terminal), the reference is feasible, and it ends on
``r_{k' + M}``, the new terminal state; past the end of the sequence it stands at the goal,
which the goal terminal asks for. So a feasible window stays feasible along the plan, and
every window's end lies on a feasible path to the goal: the receding plans are consistent
with the goal. (Exactly for the planner's Euler model; the robot's true motion differs a
little, the next window absorbs it.)

**Fallback.** A disturbance (a push) can make the hard terminal equality infeasible within
``M`` steps while the goal is still reachable. Then the same re-plan is solved over the full
horizon (``M = N``, goal terminal, warm-started from the window and the reference), and the
result **becomes the new reference**: later windows track it, so the argument above holds
again from there. Near the end even that can fail: the exact goal at time ``N dt`` leaves a
state error in the last steps (a push, noise, the Euler model against the robot's exact
motion) nothing to be corrected with, and from the last step the state alone fixes where
it ends. The last resort is then a **late goal**: the same window problem with the goal at
rest asked only at the window's end, past the sequence's end, the final stance held
meanwhile (the padded steps get their contact rows back); the plan runs past the end
(``terminal = 'late_goal'``). Only if that fails too does :meth:`replan` raise (with IPOPT's
reason: ``infeasible``, ``max_iterations``, ``start_out_of_band``, ...). A soft terminal cost
was not chosen: it would change the problem's cost (and structure) and lose the guarantee
that each window ends on a feasible path to the goal.

**Cost.** One :class:`~giwc_planner.ocp.structure.OcpStructure` per window length and shape
is built (the planner's cache) and reused; each re-plan fills the window's bounds and
parameters (``O(M)``), warm-starts IPOPT from the previous window shifted by the elapsed
steps and continued by the reference (:func:`~giwc_planner.online.window.compose_warm_start`),
and checks the plan independently (``settings.verify``): nothing grows with the sequence.

The object holds all its state and is built from settings alone, so a worker process can
build it (``OnlinePlanner(settings)``) and be sent sequences, stamps and measured states;
plans come back as picklable :class:`~giwc_planner.plan.Plan` objects.
"""

from collections import OrderedDict
from dataclasses import dataclass, replace
import math
import time
from typing import Dict, Optional

import numpy as np

from .timing import carry_state, compute_start_step
from .window import (build_step_index, compose_warm_start, make_window_schedule,
                     make_window_sequence, relax_start_band, set_window_terminal,
                     SolvedWindow, StepIndex)
from ..cones.span_pruning import compute_redundant_generators
from ..cones.wrench_cone import compute_surface_to_world
from ..exceptions import ContactError, GiwcPlannerError, OcpFailed
from ..geometry.schedule import (ContactSequence, shrink_sequence, stance_surfaces,
                                 StanceSchedule)
from ..ocp.data import build_ocp_data
from ..ocp.formulations import SpanFormulation
from ..ocp.solve import compute_margins, extract_trajectory, solve_ocp
from ..ocp.structure import WARM_START_OPTIONS
from ..plan import Plan
from ..planner import Planner
from ..settings import DEFAULTS, PlannerSettings

#: IPOPT options of the re-plans (over the cold ones): warm start from the shifted
#: solution (:data:`giwc_planner.ocp.structure.WARM_START_OPTIONS`); optimality to 1e-4
#: (``tol``: the next re-plan refines it, and an interior point is farther from the cone
#: boundary) but feasibility to 1e-8 (``constr_viol_tol``: the independent check allows
#: 1e-6 body weights); at most 100 iterations, so a hopeless window fails fast and falls
#: back. Measured on the seed walks: 2-4 iterations instead of 6-9 with the planner's
#: ``tol`` 1e-6 (see benchmarks/README.md).
ONLINE_SOLVER_OPTIONS = dict(WARM_START_OPTIONS, **{
    'ipopt.tol': 1e-4, 'ipopt.constr_viol_tol': 1e-8, 'ipopt.max_iter': 100})
#: The fallback's options: those of the re-plans with the planner's iteration limit.
FALLBACK_SOLVER_OPTIONS = {key: value for key, value in ONLINE_SOLVER_OPTIONS.items()
                           if key != 'ipopt.max_iter'}
#: Distinct plan start steps remembered, to know which acceleration the robot executes.
PLAN_HISTORY = 8

#: Step index tables kept (one per structure in use).
INDEX_CAPACITY = 16


@dataclass(frozen=True, eq=False)
class Track:
    """
    A plan on the absolute step grid: the reference, or a plan the robot may be executing.

    Attributes
    ----------
    offset : int
        Absolute step of its step 0.
    plan : Plan
        The plan.
    solved : SolvedWindow or None
        Its solution, as a warm-start source (None if not of the online layout).

    """

    offset: int
    plan: Plan
    solved: Optional[SolvedWindow] = None

    def covers(self, step: int) -> bool:
        """Return whether absolute ``step`` is one of the plan's steps."""
        return self.offset <= step <= self.offset + self.plan.num_steps


class OnlinePlanner:
    """
    Re-plan an accepted contact sequence from measured states, at absolute times.

    Parameters
    ----------
    settings : PlannerSettings
        Planner parameters; ``horizon`` [s] picks receding (> 0) or full (0) re-planning.

    Attributes
    ----------
    planner : Planner
        The planner (cones, structures) used for the reference and every re-plan.
    counters : dict
        ``replans``, ``windows`` (receding windows solved), ``full`` (full-horizon re-plans
        asked for), ``fallbacks`` (full-horizon re-plans after a failed window),
        ``late_goals`` (late-goal re-plans tried), ``failures`` (re-plans that raised) and
        ``warm`` (solves warm-started).

    """

    def __init__(self, settings: PlannerSettings = DEFAULTS):
        self.planner = Planner(settings)
        self._indexes: 'OrderedDict[tuple, StepIndex]' = OrderedDict()
        self.reset()

    @property
    def settings(self) -> PlannerSettings:
        """Return the planner settings."""
        return self.planner.settings

    def set_settings(self, settings: PlannerSettings):
        """Use new settings; forgets the accepted sequence (accept it again)."""
        self.planner.set_settings(settings)
        self._indexes.clear()
        self.reset()

    def reset(self):
        """Forget the accepted sequence, its reference and the previous plans."""
        self._sequence: Optional[ContactSequence] = None
        self._shrunk: Optional[ContactSequence] = None
        self._schedule: Optional[StanceSchedule] = None
        self._stance_data: Dict = {}
        self._width = 0
        self._stamp_s = 0.0
        self._reference: Optional[Track] = None
        self._previous: Optional[SolvedWindow] = None
        self._plans: 'OrderedDict[int, Track]' = OrderedDict()
        self._end = 0  # step by which the goal is reached at rest (N, later after a late goal)
        self.counters = {'replans': 0, 'windows': 0, 'full': 0, 'fallbacks': 0,
                         'late_goals': 0, 'failures': 0, 'warm': 0}

    @property
    def accepted(self) -> bool:
        """Return whether a sequence is accepted."""
        return self._sequence is not None

    @property
    def sequence(self) -> Optional[ContactSequence]:
        """Return the accepted contact sequence, its times from its stamp."""
        return self._sequence

    @property
    def stamp_s(self) -> float:
        """Return the accepted sequence's stamp [s]: the absolute time of its ``t = 0``."""
        return self._stamp_s

    @property
    def reference(self) -> Optional[Plan]:
        """Return the current reference plan (``start_time_s`` > 0 after a fallback)."""
        return None if self._reference is None else self._reference.plan

    @property
    def num_steps(self) -> int:
        """Return ``N``, the accepted sequence's steps."""
        return 0 if self._schedule is None else self._schedule.num_steps

    @property
    def end_step(self) -> int:
        """
        Return the step at which the plans reach the goal at rest.

        ``N`` (the sequence's end), or later once a late-goal re-plan was returned (see
        the module docstring); re-plans start before ``end_step - 1``.
        """
        return self._end

    def window_steps(self) -> int:
        """Return ``M``, the steps of every re-plan's window (``N`` for full horizon)."""
        n = self.num_steps
        horizon = self.settings.horizon
        if horizon <= 0.0:
            return n
        return min(max(int(round(horizon / self.settings.dt)), 1), n)

    def accept(self, sequence: ContactSequence, stamp_s: float = 0.0,
               position: Optional[np.ndarray] = None,
               velocity: Optional[np.ndarray] = None) -> Plan:
        """
        Accept a sequence and plan its reference, the full horizon from its start.

        Parameters
        ----------
        sequence : ContactSequence
            Contacts (times from the stamp) and goal.
        stamp_s : float
            Absolute time [s] of the sequence's ``t = 0`` (any clock, the one of
            :meth:`replan`'s ``now_s``).
        position, velocity : np.ndarray, optional
            Shape (3,), CoM state [m], [m/s] at the stamp; defaults: the sequence's start
            (or the planner's default) at rest.

        Returns
        -------
        Plan
            The reference plan, ``start_time_s = 0``.

        Raises
        ------
        GiwcPlannerError
            As :meth:`giwc_planner.planner.Planner.plan`; nothing is accepted then.

        """
        self.reset()
        if not math.isfinite(stamp_s):
            raise ContactError(f'the sequence stamp must be finite, got {stamp_s!r} s')
        planner = self.planner
        settings = self.settings
        plan = planner.plan(sequence, position, velocity)
        schedule = planner.compute_schedule(sequence)
        shrunk = shrink_sequence(sequence, settings.cop_margin, settings.friction_margin)
        formulation = planner.formulation
        stance_data = formulation.compute_stance_data(
            [stance_surfaces(shrunk, stance) for stance in schedule.stances], planner.cones)
        shape = formulation.compute_shape(shrunk, schedule, stance_data)
        structure = planner.get_structure(schedule.num_steps, formulation, shape)
        self._sequence, self._shrunk, self._schedule = sequence, shrunk, schedule
        self._stance_data = {key: list(value) for key, value in stance_data.items()
                             if isinstance(value, (list, tuple))}
        if isinstance(formulation, SpanFormulation):
            # Pruned generators per stance, once (the windows' fills reuse them).
            self._stance_data['redundant'] = compute_redundant_generators([
                np.hstack([compute_surface_to_world(surface) @ formulation.local_map(surface)
                           for surface in stance_surfaces(shrunk, stance)])
                if stance else np.zeros((6, 0)) for stance in schedule.stances])
        self._width = shape.width
        self._stamp_s = float(stamp_s)
        solved = SolvedWindow(self._index_of(structure), 0, schedule.num_steps + 1,
                              plan.solution)
        self._reference = Track(0, plan, solved)
        self._end = schedule.num_steps
        if settings.warm_start:
            # Build the first window's problem and the re-plans' IPOPT instances now, so
            # that no re-plan pays for them (later windows of a walk have the same shape).
            window = self.window_steps()
            first = self._window_problem(0, window, plan.positions[min(window, self.num_steps)])
            first[5].get_solver('online', ONLINE_SOLVER_OPTIONS)
            if window < self.num_steps:
                structure.get_solver('online_fallback', FALLBACK_SOLVER_OPTIONS)
        return plan

    def _window_problem(self, step: int, window: int, target: np.ndarray):
        """
        Return the window's schedule, sequences, stance data, shape and structure.

        Returns
        -------
        tuple
            ``(schedule, shrunk, given, stance_data, shape, structure, build_time_s)``: the
            window's schedule in the phase indices of its sequences (shifted, the shrunk one
            that the problem sees and the given one that the check sees), the formulation's
            per-stance data, the shape (slot width fixed to the sequence's widest stance),
            the cached structure and the time spent getting it [s] (building it, or
            microseconds from the cache).

        """
        planner, dt = self.planner, self.settings.dt
        absolute_schedule, stance_ids, _ = make_window_schedule(self._schedule, step, window)
        shrunk, schedule, _ = make_window_sequence(self._shrunk, absolute_schedule, step * dt,
                                                   target)
        given = shrunk if self._shrunk is self._sequence else make_window_sequence(
            self._sequence, absolute_schedule, step * dt, target)[0]
        stance_data = {key: [values[s] for s in stance_ids]
                       for key, values in self._stance_data.items()}
        formulation = planner.formulation
        shape = formulation.compute_shape(shrunk, schedule, stance_data)
        if shape.width:
            shape = replace(shape, width=self._width)
        build_start = time.perf_counter()  # as Planner.plan: microseconds when cached
        structure = planner.get_structure(window, formulation, shape)
        build_time = time.perf_counter() - build_start
        return schedule, shrunk, given, stance_data, shape, structure, build_time

    def compute_start_step(self, now_s: float, lead_s: float = 0.0) -> int:
        """Return the absolute grid step a re-plan at ``now_s`` starts at."""
        return compute_start_step(now_s - self._stamp_s + lead_s, self.settings.dt)

    def executed_acceleration(self, step: int) -> np.ndarray:
        """
        Return the acceleration [m/s^2] the robot executes over absolute ``step``.

        That of the latest plan returned that has started by then and covers it, else the
        reference's (0 past the end).
        """
        for start in reversed(self._plans):
            track = self._plans[start]
            if start <= step and track.covers(step):
                return track.plan.accelerations[step - start]
        reference = self._reference
        if reference is not None and reference.covers(step):
            return reference.plan.accelerations[step - reference.offset]
        return np.zeros(3)

    def replan(self, now_s: float, position: np.ndarray, velocity: np.ndarray,
               lead_s: float = 0.0) -> Plan:
        """
        Plan from the CoM state measured at absolute time ``now_s``.

        Parameters
        ----------
        now_s : float
            Absolute time [s] of the measurement (same clock as the stamp).
        position, velocity : np.ndarray
            Shape (3,), measured CoM position [m] and velocity [m/s].
        lead_s : float
            Start the plan at the first grid time at or after ``now_s + lead_s`` [s]
            (expected planning time, so the plan is not late when it arrives).

        Returns
        -------
        Plan
            Step 0 at ``start_time_s = k dt`` after the stamp, the measured state carried
            there (see :mod:`giwc_planner.online.timing`); ``terminal`` ``'goal'``,
            ``'reference'`` (then the reference continues from :attr:`Plan.end_time_s`) or
            ``'late_goal'`` (the goal reached after the sequence's end, in its final
            stance).

        Raises
        ------
        GiwcPlannerError
            ``ContactError`` without an accepted sequence, after its end, or for a state
            that is not finite; the planner's errors if even the full horizon fails.

        """
        self.counters['replans'] += 1
        try:
            return self._replan(now_s, position, velocity, lead_s)
        except GiwcPlannerError:
            self.counters['failures'] += 1
            raise

    def _replan(self, now_s: float, position: np.ndarray, velocity: np.ndarray,
                lead_s: float) -> Plan:
        """Do :meth:`replan` (which counts)."""
        if not self.accepted:
            raise ContactError('no sequence accepted: call accept() first')
        position = np.asarray(position, dtype=float).reshape(-1)
        velocity = np.asarray(velocity, dtype=float).reshape(-1)
        if position.shape != (3,) or velocity.shape != (3,) \
                or not np.all(np.isfinite(position)) or not np.all(np.isfinite(velocity)):
            raise ContactError(f'the measured CoM state must be 2 x 3 finite numbers, got '
                               f'{position.tolist()} m, {velocity.tolist()} m/s')
        dt = self.settings.dt
        n = self._end
        step = self.compute_start_step(now_s, lead_s)
        if step >= n:
            raise ContactError(f'the sequence is over: {now_s - self._stamp_s:.3f} s after its '
                               f'stamp, its {n * dt:.3f} s have elapsed')
        if step == n - 1:
            raise OcpFailed(f'too late to re-plan: {now_s - self._stamp_s:.3f} s after the '
                            'stamp only the last step is left, and the state at its start '
                            'fixes where it ends (explicit Euler)', 'too_late')
        position, velocity = carry_state(position, velocity, now_s - self._stamp_s, step, dt,
                                         self.executed_acceleration)
        window = self.window_steps()
        full = self.num_steps
        if window >= full:
            self.counters['full'] += 1
        try:
            return self._keep(step, self._plan_window(step, window, position, velocity))
        except OcpFailed as err:
            failure = err
        if step + window < n:
            self.counters['fallbacks'] += 1
            try:
                return self._keep(step, self._plan_window(step, full, position, velocity,
                                                          fallback=True))
            except OcpFailed as err:
                failure = err
        # The late goal: once, at most one window after the sequence's end.
        late = window if step + window > n else full
        if n > full or step + late <= n or step + late > full + window:
            raise failure
        self.counters['late_goals'] += 1
        plan = self._plan_window(step, late, position, velocity,
                                 fallback=late == full and window < full, late=True)
        self._end = step + late
        return self._keep(step, plan)

    def _keep(self, step: int, plan: Plan) -> Plan:
        """Remember a returned plan (the robot executes it from its start) and return it."""
        self._plans[step] = Track(step, plan)
        self._plans.move_to_end(step)
        while len(self._plans) > PLAN_HISTORY:
            self._plans.popitem(last=False)
        return plan

    def _index_of(self, structure) -> StepIndex:
        """Return (and remember) a structure's step index tables."""
        key = structure.key()
        index = self._indexes.get(key)
        if index is None:
            index = build_step_index(structure)
            self._indexes[key] = index
            while len(self._indexes) > INDEX_CAPACITY:
                self._indexes.popitem(last=False)
        else:
            self._indexes.move_to_end(key)
        return index

    def _plan_window(self, step: int, window: int, position: np.ndarray,
                     velocity: np.ndarray, fallback: bool = False, late: bool = False
                     ) -> Plan:
        """
        Solve the window of ``window`` steps from absolute ``step`` (see the module doc).

        With ``fallback`` (after a shorter window failed) the result becomes the
        reference. With ``late`` (the window must reach past the end) the goal at rest is
        asked at the window's end only, the final stance held after the sequence's end.
        Failures are IPOPT's (status word, worst constraint, step): the planner's slower
        explanations (static LPs, force relaxation) are left out of the loop.
        """
        planner, settings = self.planner, self.settings
        dt, n = settings.dt, self._end
        remaining = n - step
        reaches_goal = step + window >= n
        reference = self._reference
        if reaches_goal:
            target = np.asarray(self._sequence.goal, dtype=float)
            target_velocity = np.zeros(3)
        else:
            local = step + window - reference.offset
            target = reference.plan.positions[local]
            target_velocity = reference.plan.velocities[local]
        schedule, shrunk, given, stance_data, shape, structure, build_time = \
            self._window_problem(step, window, target)
        formulation = planner.formulation
        index = self._index_of(structure)
        warm = settings.warm_start
        data = build_ocp_data(structure, shrunk, schedule, settings, position, velocity,
                              stance_data, initial_guess=not warm)
        relax_start_band(data, window, dt, position, velocity)
        if late:
            set_window_terminal(data, index, window + 1, window, target, target_velocity)
        elif reaches_goal:
            set_window_terminal(data, index, remaining + 1, remaining, target, target_velocity)
        else:
            set_window_terminal(data, index, window, window, target, target_velocity)
        start = None
        if warm:
            sources = [source for source in (self._previous, reference.solved) if source]
            start = compose_warm_start(index, structure.num_x, structure.num_g, step, sources,
                                       np.asarray(self._sequence.goal, dtype=float))
            self.counters['warm'] += 1
        solve_start = time.perf_counter()
        solver = None
        if warm:
            solver = structure.get_solver('online_fallback', FALLBACK_SOLVER_OPTIONS) \
                if fallback or late else structure.get_solver('online', ONLINE_SOLVER_OPTIONS)
        solution, stats = solve_ocp(structure, data, schedule, settings, start, solver)
        solve_time = time.perf_counter() - solve_start
        if not reaches_goal:
            self.counters['windows'] += 1
        positions, velocities, accelerations = extract_trajectory(solution, structure.layout,
                                                                  dt)
        margins = compute_margins(structure, data, solution, settings)
        kept = window if late else min(window, remaining)
        accelerations = accelerations[:kept + 1].copy()
        margins = margins[:kept + 1].copy()
        if not reaches_goal:
            local = step + window - reference.offset
            accelerations[kept] = reference.plan.accelerations[local]
            margins[kept] = reference.plan.margins[local]
        schedule = _truncate(schedule, kept)
        plan = Plan(times=dt * np.arange(kept + 1), positions=positions[:kept + 1],
                    velocities=velocities[:kept + 1], accelerations=accelerations,
                    stance_of_step=schedule.stance_of_step,
                    num_contacts=schedule.num_contacts_at_step(), margins=margins,
                    formulation=formulation.reported_name(shape), status='ok',
                    return_status=str(stats.get('return_status', '')),
                    iterations=int(stats.get('iter_count', 0)), cone_time_s=0.0,
                    build_time_s=build_time, solve_time_s=solve_time,
                    max_violation=float(stats['max_violation']), solution=solution,
                    start_time_s=step * dt, terminal='late_goal' if late
                    else 'goal' if reaches_goal else 'reference')
        if settings.verify:
            check = planner.verify(given, schedule, plan)
            plan = replace(plan, verification=check.max_residual, verify_time_s=check.time_s)
        solved = SolvedWindow(index, step, window + 1 if reaches_goal else window, solution)
        self._previous = solved
        if fallback:
            self._reference = Track(step, plan, solved)
        return plan


def _truncate(schedule: StanceSchedule, num_steps: int) -> StanceSchedule:
    """Return the first ``num_steps`` steps of a schedule."""
    if num_steps == schedule.num_steps:
        return schedule
    stance_of_step = schedule.stance_of_step[:num_steps + 1]
    return StanceSchedule(dt=schedule.dt, num_steps=num_steps,
                          stances=schedule.stances[:int(stance_of_step[-1]) + 1],
                          stance_of_step=stance_of_step)
