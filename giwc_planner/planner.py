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
The planner: contact sequence in, verified CoM plan out.

:class:`Planner` ties the pieces together and keeps what is worth keeping between calls:
the per-stance GIWC cache, one CasADi problem per shape, and the last solution of each
shape for warm starts. It holds no ROS state, so the CLI, the benchmark and the node use it
the same way.
"""

from collections import OrderedDict
import time
from typing import Dict, Optional, Sequence, Tuple

import numpy as np

from .cones.cache import GiwcCache
from .cones.giwc import compute_cone_distance
from .exceptions import ContactError, InfeasibleStanceError, OcpFailed
from .geometry.schedule import (compute_stance_schedule, ContactSequence, shrink_sequence,
                                stance_surfaces, StanceSchedule)
from .ocp.data import build_ocp_data, compute_default_start
from .ocp.formulation import choose_formulation
from .ocp.solve import compute_margins, extract_trajectory, solve_ocp
from .ocp.structure import OcpStructure, Plan
from .settings import DEFAULTS, PlannerSettings
from .verify.contact_forces import compute_contact_wrench, compute_height_band, find_static_com

#: Problem structures kept (each holds a compiled IPOPT problem).
STRUCTURE_CAPACITY = 8
#: Largest relative distance of the goal's static wrench to the final stance's cone.
GOAL_TOLERANCE = 1e-6
#: Stances whose static feasibility is remembered.
STATIC_CAPACITY = 1024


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
        wrench = compute_contact_wrench(sequence.goal, np.zeros(3), self.settings.mass,
                                        self.settings.gravity)
        residual = compute_cone_distance(surfaces, wrench)
        if residual > GOAL_TOLERANCE:
            self.check_static(sequence, schedule, [index])  # the more basic reason first
            raise InfeasibleStanceError(
                f'the goal {np.round(sequence.goal, 3).tolist()} m is not a static balance '
                f'of the final stance {index} (relative distance to its contact wrench cone '
                f'{residual:.3g}): the robot could not stand there', index, 'goal_not_static')

    def _explain_failure(self, sequence: ContactSequence, schedule: StanceSchedule,
                         failure: OcpFailed):
        """Name a statically impossible stance as the likely cause of a failed solve."""
        try:
            self.check_static(sequence, schedule)
        except InfeasibleStanceError as culprit:
            raise InfeasibleStanceError(
                f'{culprit}; IPOPT: {failure.return_status}', culprit.stance_index,
                culprit.reason) from failure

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

    def resolve_formulation(self, sequence: ContactSequence, schedule: StanceSchedule) -> str:
        """Return the formulation to use: the setting, or the choice for ``'auto'``."""
        if self.settings.formulation != 'auto':
            return self.settings.formulation
        return choose_formulation([stance_surfaces(sequence, stance)
                                   for stance in schedule.stances], self.cones.get)

    def _get_structure(self, num_steps: int, formulation: str, width: int,
                       face_rows: Tuple[int, ...] = (),
                       slot_counts: Tuple[int, ...] = ()) -> OcpStructure:
        settings = self.settings
        velocity_axis = settings.positive_velocity_axis is not None
        key = (num_steps, formulation, width, face_rows, slot_counts, velocity_axis)
        structure = self._structures.get(key)
        if structure is None:
            structure = OcpStructure(num_steps, formulation, width, velocity_axis,
                                     settings, face_rows, slot_counts or None)
            self._structures[key] = structure
            while len(self._structures) > STRUCTURE_CAPACITY:
                old_key, _ = self._structures.popitem(last=False)
                self._warm.pop(old_key, None)
        else:
            self._structures.move_to_end(key)
        return structure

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
            The converged, checked trajectory.

        Raises
        ------
        ContactError, InfeasibleStanceError, ConeError, OcpFailed
            With a message saying what and where.

        """
        settings = self.settings
        schedule = self.compute_schedule(sequence)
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
        formulation = self.resolve_formulation(sequence, schedule)
        cone_start = time.perf_counter()
        stance_faces, methods = None, []
        if formulation == 'face':
            cones = [self.cones.get(stance_surfaces(sequence, stance))
                     for stance in schedule.stances]
            stance_faces = [cone.faces for cone in cones]
            methods = [cone.method for cone in cones]
            face_rows = tuple(len(stance_faces[s]) for s in schedule.stance_of_step)
            width = 0
        else:
            face_rows = ()
            width = max(len(stance) for stance in schedule.stances)
        slot_counts = tuple(schedule.num_contacts_at_step()) \
            if formulation == 'contact_wrench' else ()
        cone_time = time.perf_counter() - cone_start
        build_start = time.perf_counter()
        structure = self._get_structure(schedule.num_steps, formulation, width, face_rows,
                                        slot_counts)
        build_time = time.perf_counter() - build_start
        data = build_ocp_data(structure, sequence, schedule, settings, start, start_velocity,
                              stance_faces)
        warm = self._warm.get(structure.key()) if warm_start and settings.warm_start else None
        solve_start = time.perf_counter()
        try:
            solution, stats = solve_ocp(structure, data, schedule, settings, warm)
        except OcpFailed as failure:
            self._explain_failure(sequence, schedule, failure)
            raise
        solve_time = time.perf_counter() - solve_start
        self._warm[structure.key()] = solution
        positions, velocities, accelerations = extract_trajectory(
            solution, structure.layout, settings.dt)
        margins = compute_margins(structure, data, solution, schedule, settings)
        return Plan(times=schedule.times, positions=positions, velocities=velocities,
                    accelerations=accelerations, stance_of_step=schedule.stance_of_step,
                    num_contacts=schedule.num_contacts_at_step(), margins=margins,
                    formulation=formulation, status='ok',
                    return_status=str(stats.get('return_status', '')),
                    iterations=int(stats.get('iter_count', 0)), cone_time_s=cone_time,
                    build_time_s=build_time, solve_time_s=solve_time,
                    max_violation=float(stats['max_violation']), cone_methods=methods,
                    solution=solution)
