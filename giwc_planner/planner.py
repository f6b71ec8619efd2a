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
The planner: contact sequence in, checked CoM plan out.

:class:`Planner` ties the pipeline together (schedule, stance data of the formulation, problem
structure, data, solve, margins, independent check) and keeps what is worth keeping between
calls: the per-stance GIWC cache, one CasADi problem per shape, and the last solution of
each shape for warm starts. It holds no ROS state, so the CLI, the benchmark and the node
use it the same way.
"""

from collections import OrderedDict
from dataclasses import replace
import time
from typing import Dict, Optional, Sequence

import numpy as np

from .cones.cache import GiwcCache
from .cones.giwc import compute_cone_distance
from .exceptions import ContactError, InfeasibleStanceError, OcpFailed
from .geometry.schedule import (compute_stance_schedule, ContactSequence, shrink_sequence,
                                stance_surfaces, StanceSchedule)
from .ocp.data import build_ocp_data, compute_default_start, compute_height_floor
from .ocp.force_relaxation import is_reachable_by_forces
from .ocp.formulations import Formulation, make_formulation, Shape
from .ocp.solve import compute_margins, extract_trajectory, solve_ocp
from .ocp.static_balance import compute_height_band, compute_static_wrench, find_static_com
from .ocp.structure import make_structure_key, OcpStructure
from .plan import Plan
from .settings import DEFAULTS, PlannerSettings
from .verify.contact_forces import check_plan

#: Problem structures kept at most (each holds a compiled IPOPT problem).
STRUCTURE_CAPACITY = 8
#: Bound of the structures kept, in estimated bytes (:data:`STRUCTURE_BYTES_PER_ROW` per
#: variable and constraint): the least recently used go first, the one in use stays.
STRUCTURE_BUDGET_BYTES = 512 * 1024 ** 2
#: Memory of a structure per variable and per constraint [bytes]: measured 0.3-6 kB (its
#: CasADi expressions, IPOPT's sparse matrices and the MUMPS factors), 4 kB kept.
STRUCTURE_BYTES_PER_ROW = 4096
#: Largest relative distance of the goal's static wrench to the final stance's cone.
GOAL_TOLERANCE = 1e-6
#: Stances whose static feasibility is remembered.
STATIC_CAPACITY = 1024
#: A start or goal this far [m] outside its height band still counts as inside (rounding).
BAND_TOLERANCE = 1e-9


class Planner:
    """
    Plan CoM trajectories, reusing cones, problem structures and solutions across calls.

    Parameters
    ----------
    settings : PlannerSettings
        Planner parameters; replace with :meth:`set_settings`.

    """

    def __init__(self, settings: PlannerSettings = DEFAULTS):
        self.settings = settings
        self.formulation = make_formulation(settings.formulation)
        self.cones = GiwcCache(arithmetic=settings.cone_arithmetic)
        self._structures: 'OrderedDict[tuple, OcpStructure]' = OrderedDict()
        self._warm: Dict[tuple, Dict[str, np.ndarray]] = {}
        self._static: 'OrderedDict[tuple, bool]' = OrderedDict()

    def set_settings(self, settings: PlannerSettings):
        """Use new settings from the next plan on (solver options rebuild the problems)."""
        if settings.cone_arithmetic != self.settings.cone_arithmetic:
            self.cones = GiwcCache(arithmetic=settings.cone_arithmetic)
        self._structures.clear()
        self._warm.clear()
        self._static.clear()
        self.settings = settings
        self.formulation = make_formulation(settings.formulation)

    def compute_schedule(self, sequence: ContactSequence) -> StanceSchedule:
        """Sample the sequence on the planner's time grid, enforcing the planner's limits."""
        if len(sequence.phases) > self.settings.max_surfaces:
            raise ContactError(f'{len(sequence.phases)} surfaces exceed the limit of '
                               f'{self.settings.max_surfaces} (parameter max_surfaces)')
        return compute_stance_schedule(sequence, self.settings.dt, self.settings.allow_flight,
                                       self.settings.max_steps)

    def check_static(self, sequence: ContactSequence, schedule: StanceSchedule,
                     stances: Optional[Sequence[int]] = None):
        """
        Reject stances that cannot hold the robot statically anywhere in their height band.

        A brief stance may be crossed dynamically even so (the CoM need not stop over it),
        so :meth:`plan` checks before solving only that the robot can stand at the goal
        (:meth:`check_goal`), and every stance only to explain a failed solve.

        Parameters
        ----------
        sequence : ContactSequence
            The sequence.
        schedule : StanceSchedule
            Its schedule.
        stances : sequence of int, optional
            Stance indices to check (default: all).

        Raises
        ------
        InfeasibleStanceError
            Naming the first such stance, its time and its surfaces.

        """
        settings = self.settings
        indices = range(len(schedule.stances)) if stances is None else stances
        for index in indices:
            stance = schedule.stances[index]
            surfaces = stance_surfaces(sequence, stance)
            if not surfaces:
                continue
            z_min, z_max = compute_height_band(surfaces, settings.height_bounds)
            if not self._is_statically_feasible(surfaces, z_min, z_max):
                step = int(np.argmax(schedule.stance_of_step == index))
                names = [s.name or f'surface {i}' for s, i in zip(surfaces, stance)]
                raise InfeasibleStanceError(
                    f'stance {index} (from t = {step * settings.dt:.2f} s, contacts {names}) '
                    f'cannot hold the robot statically at any CoM height in '
                    f'[{z_min:.2f}, {z_max:.2f}] m', index)

    def check_goal(self, sequence: ContactSequence, schedule: StanceSchedule):
        """
        Reject a goal where the final stance cannot hold the robot at rest.

        Raises
        ------
        InfeasibleStanceError
            With reason ``'static_infeasible'`` when the final stance cannot hold the robot
            anywhere in its band, else ``'goal_not_static'``.

        """
        index = len(schedule.stances) - 1
        surfaces = stance_surfaces(sequence, schedule.stances[index])
        wrench = compute_static_wrench(sequence.goal, self.settings.mass, self.settings.gravity)
        residual = compute_cone_distance(surfaces, wrench)
        if residual > GOAL_TOLERANCE:
            self.check_static(sequence, schedule, [index])  # the more basic reason first
            raise InfeasibleStanceError(
                f'the goal {np.round(sequence.goal, 3).tolist()} m is not a static balance '
                f'of the final stance {index} (relative distance to its contact wrench cone '
                f'{residual:.3g}): the robot could not stand there', index, 'goal_not_static')

    def check_start(self, sequence: ContactSequence, schedule: StanceSchedule,
                    start: np.ndarray, start_velocity: np.ndarray):
        """
        Reject a start outside the first step's height band, or a goal outside the last's.

        Raises
        ------
        InfeasibleStanceError
            With reason ``'start_out_of_band'`` or ``'goal_out_of_band'`` and the numbers.

        """
        floors = compute_height_floor(sequence, schedule)
        low, high = self.settings.height_bounds
        for name, point, step in (('start', start, 0), ('goal', sequence.goal,
                                                        schedule.num_steps)):
            z_min, z_max = floors[step] + low, floors[step] + high
            if not z_min - BAND_TOLERANCE <= float(point[2]) <= z_max + BAND_TOLERANCE:
                raise InfeasibleStanceError(
                    f'the {name} height {float(point[2]):.3f} m is outside the CoM height '
                    f'band [{z_min:.3f}, {z_max:.3f}] m of step {step} (height_bounds '
                    f'[{low:g}, {high:g}] m above the lowest contact, at '
                    f'{floors[step]:.3f} m)', int(schedule.stance_of_step[step]),
                    f'{name}_out_of_band')
        if not np.all(np.isfinite(start_velocity)):
            raise ContactError(f'the start velocity {start_velocity.tolist()} is not finite')

    def _explain_failure(self, sequence: ContactSequence, schedule: StanceSchedule,
                         failure: OcpFailed, start: np.ndarray, start_velocity: np.ndarray):
        """
        Name the likely cause of a failed solve.

        A statically impossible stance first; then, for an infeasible problem, the
        torque-free relaxation (:mod:`giwc_planner.ocp.force_relaxation`): if even forces
        alone cannot carry the CoM to the goal in time, the failure is ``'unreachable'``.
        """
        try:
            self.check_static(sequence, schedule)
        except InfeasibleStanceError as culprit:
            raise InfeasibleStanceError(
                f'{culprit}; IPOPT: {failure.return_status}', culprit.stance_index,
                culprit.reason) from failure
        settings = self.settings
        if failure.status == 'infeasible' and not is_reachable_by_forces(
                sequence, schedule, settings.dt, settings.gravity,
                compute_height_floor(sequence, schedule), settings.height_bounds, start,
                start_velocity):
            raise OcpFailed(
                'no trajectory exists: even without torque limits the contact forces '
                '(friction) cannot carry the CoM from the start to the goal in the time the '
                f'schedule gives, at rest at the end ({failure})', 'unreachable',
                failure.return_status, failure.stats, failure.worst) from failure

    def _is_statically_feasible(self, surfaces, z_min: float, z_max: float) -> bool:
        """Run (or recall) the static-equilibrium LP; the answer is translation invariant."""
        centroid = np.mean([s.center for s in surfaces], axis=0)
        key = tuple(sorted((tuple(np.round(s.center - centroid, 9)),) + s.key()[1:]
                           for s in surfaces)) + (round(z_min - centroid[2], 9),
                                                  round(z_max - centroid[2], 9))
        feasible = self._static.get(key)
        if feasible is None:
            feasible = find_static_com(surfaces, self.settings.mass, self.settings.gravity,
                                       z_min, z_max) is not None
            self._static[key] = feasible
            while len(self._static) > STATIC_CAPACITY:
                self._static.popitem(last=False)
        return feasible

    def _get_structure(self, num_steps: int, formulation: Formulation,
                       shape: Shape) -> OcpStructure:
        velocity_axis = self.settings.positive_velocity_axis is not None
        key = make_structure_key(num_steps, formulation, shape, velocity_axis)
        structure = self._structures.get(key)
        if structure is None:
            structure = OcpStructure(num_steps, formulation, shape, velocity_axis,
                                     self.settings)
            self._structures[key] = structure
            while len(self._structures) > 1 and (
                    len(self._structures) > STRUCTURE_CAPACITY
                    or self.structure_bytes() > STRUCTURE_BUDGET_BYTES):
                old_key, _ = self._structures.popitem(last=False)
                self._warm.pop(old_key, None)
        else:
            self._structures.move_to_end(key)
        return structure

    def structure_bytes(self) -> int:
        """Return the estimated memory of the cached structures [bytes]."""
        return sum(STRUCTURE_BYTES_PER_ROW * (structure.num_x + structure.num_g)
                   for structure in self._structures.values())

    def get_structure(self, num_steps: int, formulation: Formulation,
                      shape: Shape) -> OcpStructure:
        """
        Return the problem of a shape from the structure cache, building it on first use.

        The cache holds at most :data:`STRUCTURE_CAPACITY` problems and
        :data:`STRUCTURE_BUDGET_BYTES` of them (least recently used out); the re-planner
        of :mod:`giwc_planner.online` builds its windows through it.
        """
        return self._get_structure(num_steps, formulation, shape)

    def verify(self, sequence: ContactSequence, schedule: StanceSchedule, plan: Plan):
        """
        Check every step of a plan independently on the given (unshrunk) sequence.

        Returns
        -------
        PlanCheck
            The check; see :func:`giwc_planner.verify.contact_forces.check_plan`.

        Raises
        ------
        OcpFailed
            With status ``'verification'``, the step, stance and residual, if a step fails.

        """
        check = check_plan(sequence, schedule, plan.positions, plan.accelerations,
                           self.settings.mass, self.settings.gravity,
                           self.settings.verify_tolerance)
        if not check.passed:
            step = check.worst_step
            raise OcpFailed(
                f'the independent contact-force check fails at step {step} (t = '
                f'{plan.times[step]:.2f} s, stance {check.worst_stance}): '
                f'{check.max_residual:.3g} body weights missing (tolerance '
                f'{check.tolerance:g})', 'verification', plan.return_status, {},
                {'family': 'verification', 'step': step, 'stance': check.worst_stance,
                 'violation': check.max_residual})
        return check

    def plan(self, sequence: ContactSequence, start: Optional[np.ndarray] = None,
             start_velocity: Optional[np.ndarray] = None, warm_start: bool = True) -> Plan:
        """
        Plan a CoM trajectory for a contact sequence.

        Parameters
        ----------
        sequence : ContactSequence
            The contacts and the goal.
        start : np.ndarray, optional
            Shape (3,), CoM start [m]; overrides ``sequence.start`` (for example the
            robot's measured CoM).
        start_velocity : np.ndarray, optional
            Shape (3,), CoM start velocity [m/s]; zero by default.
        warm_start : bool
            Start IPOPT from the previous solution of the same shape (if the settings
            allow it).

        Returns
        -------
        Plan
            The converged trajectory; with ``settings.verify``, checked independently at
            every step (:attr:`Plan.verification` is the largest residual).

        Raises
        ------
        ContactError, InfeasibleStanceError, ConeError, OcpFailed
            With a message saying what and where (``OcpFailed`` with status
            ``'verification'`` when the independent check fails).

        """
        settings = self.settings
        schedule = self.compute_schedule(sequence)
        given = sequence
        # With safety margins every constraint below sees the shrunk contacts.
        sequence = shrink_sequence(sequence, settings.cop_margin, settings.friction_margin)
        self.check_goal(sequence, schedule)
        if start is None:
            start = sequence.start
        if start is None:
            start = compute_default_start(sequence, schedule, settings)
        start = np.asarray(start, dtype=float)
        start_velocity = np.zeros(3) if start_velocity is None \
            else np.asarray(start_velocity, dtype=float)
        self.check_start(sequence, schedule, start, start_velocity)
        formulation = self.formulation
        cone_start = time.perf_counter()
        stance_data = formulation.compute_stance_data(
            [stance_surfaces(sequence, stance) for stance in schedule.stances], self.cones)
        cone_time = time.perf_counter() - cone_start
        shape = formulation.compute_shape(sequence, schedule, stance_data)
        build_start = time.perf_counter()
        structure = self._get_structure(schedule.num_steps, formulation, shape)
        build_time = time.perf_counter() - build_start
        data = build_ocp_data(structure, sequence, schedule, settings, start, start_velocity,
                              stance_data)
        warm = self._warm.get(structure.key()) if warm_start and settings.warm_start else None
        solve_start = time.perf_counter()
        try:
            solution, stats = solve_ocp(structure, data, schedule, settings, warm)
        except OcpFailed as failure:
            self._explain_failure(sequence, schedule, failure, start, start_velocity)
            raise
        solve_time = time.perf_counter() - solve_start
        self._warm[structure.key()] = solution
        positions, velocities, accelerations = extract_trajectory(
            solution, structure.layout, settings.dt)
        margins = compute_margins(structure, data, solution, settings)
        plan = Plan(times=schedule.times, positions=positions, velocities=velocities,
                    accelerations=accelerations, stance_of_step=schedule.stance_of_step,
                    num_contacts=schedule.num_contacts_at_step(), margins=margins,
                    formulation=formulation.reported_name(shape), status='ok',
                    return_status=str(stats.get('return_status', '')),
                    iterations=int(stats.get('iter_count', 0)), cone_time_s=cone_time,
                    build_time_s=build_time, solve_time_s=solve_time,
                    max_violation=float(stats['max_violation']),
                    cone_methods=list(stance_data.get('methods', [])), solution=solution)
        if settings.verify:
            check = self.verify(given, schedule, plan)
            plan = replace(plan, verification=check.max_residual,
                           verify_time_s=check.time_s)
        return plan
