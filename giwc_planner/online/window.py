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
One re-planning window: its schedule, its bounds, and a warm start shifted into it.

A window is ``M`` steps of the accepted sequence from absolute step ``k`` (step ``j`` of the
window is step ``k + j`` of the sequence, time ``(k + j) dt`` after its stamp). Its problem is
the planner's problem for ``M`` steps (:class:`~giwc_planner.ocp.structure.OcpStructure`,
cached per shape, so one build serves every window of the same length) with different
bounds:

- the stances of each step are those of the accepted sequence's schedule at ``k + j``
  (:func:`make_window_schedule`); steps past the end ``N`` of the sequence (a window that
  reaches the end) repeat its final stance;
- **goal** terminal (``k + M >= N``): the steps from ``N - k`` to ``M`` are pinned at the goal
  at rest, and the contact rows of the steps after ``N - k`` are off (their contact variables
  fixed at 0): the problem is exactly the planner's problem for the rest of the sequence,
  padded with standing still, so its length, hence its structure, stays ``M``;
- **reference** terminal (``k + M < N``): the last step is pinned to the reference plan's
  position and velocity at ``k + M``, and that step's contact rows are off (its wrench is the
  reference's, checked when the reference was planned, not the static one the structure
  writes for a last step);
- **late goal** (the re-planner's last resort, ``k + M > N``): only the last step is pinned,
  at the goal at rest, and every step keeps its contact rows (the final stance after
  ``N``): the goal is reached up to ``k + M - N`` steps late;
- a measured start slightly outside the height band (:data:`START_BAND_SLACK`) relaxes the
  band of the first :data:`BAND_RELAX_STEPS` steps so the CoM can return into it.

:func:`compose_warm_start` builds ``x0``, ``lam_x0`` and ``lam_g0`` step by step from earlier
solutions (the previous window, shifted; then the reference), through the per-step index
tables of :class:`StepIndex`.
"""

from dataclasses import dataclass
from typing import Dict, List, Sequence, Tuple

import numpy as np

from ..exceptions import InfeasibleStanceError
from ..geometry.schedule import ContactPhase, ContactSequence, StanceSchedule
from ..ocp.data import OcpData
from ..ocp.structure import OcpStructure

#: Largest distance [m] of the measured start (or of the first Euler step from it) outside
#: the height band that is still planned from (band relaxed); beyond, ``start_out_of_band``.
START_BAND_SLACK = 0.05
#: Steps over which a relaxed band returns linearly to the nominal band.
BAND_RELAX_STEPS = 5


@dataclass(frozen=True, eq=False)
class StepIndex:
    """
    Where each step's entries are in one structure's decision vector and constraint rows.

    Attributes
    ----------
    num_steps : int
        ``M``.
    states : np.ndarray
        Shape (M + 1, 6 or 9), indices of ``p``, ``v`` (and ``u`` if explicit; -1 at the
        last step) of step ``j`` in ``x``.
    contact : np.ndarray
        Shape (M + 1, c), indices of step ``j``'s contact variables.
    rows : dict
        ``(position, family)`` -> shape (M + 1, r) row indices of that family at step ``j``
        in the order of ``g``, -1 where a step has fewer rows.
    row_steps : np.ndarray
        Shape (num_g,), step of every row.
    dynamics : np.ndarray
        Shape (num_g,), bool, which rows are Euler rows.

    """

    num_steps: int
    states: np.ndarray
    contact: np.ndarray
    rows: Dict[Tuple[int, str], np.ndarray]
    row_steps: np.ndarray
    dynamics: np.ndarray


def build_step_index(structure: OcpStructure) -> StepIndex:
    """Return the per-step index tables of a structure (once per structure)."""
    layout = structure.layout
    n = layout.num_steps
    p0, v0, u0, c0 = layout.offsets
    steps = np.arange(n + 1)
    columns = [p0 + 3 * steps[:, None] + np.arange(3), v0 + 3 * steps[:, None] + np.arange(3)]
    if layout.explicit_acceleration:
        u = u0 + 3 * steps[:, None] + np.arange(3)
        u[n] = -1
        columns.append(u)
    per_step = layout.num_contact // (n + 1)
    contact = c0 + per_step * steps[:, None] + np.arange(per_step)
    rows = {}
    row_steps = []
    dynamics = []
    offset = 0
    for position, (family, family_steps) in enumerate(structure.families):
        family_steps = np.asarray(family_steps, dtype=int)
        count = np.bincount(family_steps, minlength=n + 1) if len(family_steps) else \
            np.zeros(n + 1, dtype=int)
        table = np.full((n + 1, max(int(count.max()), 1)), -1, dtype=int)
        order = np.argsort(family_steps, kind='stable')
        sorted_steps = family_steps[order]
        firsts = np.searchsorted(sorted_steps, sorted_steps, side='left')
        ordinals = np.arange(len(sorted_steps)) - firsts
        table[sorted_steps, ordinals] = offset + order
        rows[(position, family)] = table
        row_steps.append(family_steps)
        dynamics.append(np.full(len(family_steps), family == 'dynamics'))
        offset += len(family_steps)
    return StepIndex(num_steps=n, states=np.hstack(columns).astype(int), contact=contact,
                     rows=rows, row_steps=np.concatenate(row_steps),
                     dynamics=np.concatenate(dynamics))


@dataclass(frozen=True, eq=False)
class SolvedWindow:
    """
    A solution on the absolute step grid, as a source of warm starts and terminal states.

    Attributes
    ----------
    index : StepIndex
        Its structure's tables.
    offset : int
        Absolute step of its step 0.
    contact_steps : int
        Its steps ``[0, contact_steps)`` have meaningful contact variables and multipliers
        (the last step of a reference-terminal window has its rows off).
    solution : dict
        ``x``, ``lam_x``, ``lam_g``.

    """

    index: StepIndex
    offset: int
    contact_steps: int
    solution: Dict[str, np.ndarray]


def _gather(target: np.ndarray, source: np.ndarray, target_table: np.ndarray,
            source_table: np.ndarray, target_steps: np.ndarray, source_steps: np.ndarray):
    """Copy ``source[source_table[source_steps]]`` into ``target[target_table[...]]``."""
    if not len(target_steps):
        return
    columns = min(target_table.shape[1], source_table.shape[1])
    into = target_table[target_steps, :columns]
    out_of = source_table[source_steps, :columns]
    valid = (into >= 0) & (out_of >= 0)
    target[into[valid]] = source[out_of[valid]]


def compose_warm_start(index: StepIndex, num_x: int, num_g: int, offset: int,
                       sources: Sequence[SolvedWindow], goal: np.ndarray
                       ) -> Dict[str, np.ndarray]:
    """
    Return ``x``, ``lam_x``, ``lam_g`` for a window from earlier solutions, step by step.

    Step ``j`` (absolute ``offset + j``) takes its states from the first source covering that
    step, and its contact variables and row multipliers from the first source whose
    contact part covers it; steps no source covers stand at ``goal`` at rest, with zero
    contact variables and multipliers.

    Parameters
    ----------
    index : StepIndex
        The window's tables.
    num_x, num_g : int
        Sizes of its decision vector and rows.
    offset : int
        Absolute step of its step 0.
    sources : sequence of SolvedWindow
        In priority order (the previous window, then the reference).
    goal : np.ndarray
        Shape (3,), the sequence's goal [m].

    Returns
    -------
    dict
        The warm start of :func:`giwc_planner.ocp.solve.solve_ocp`.

    """
    n = index.num_steps
    absolute = offset + np.arange(n + 1)
    x = np.zeros(num_x)
    x[index.states[:, :3].ravel()] = np.tile(goal, n + 1)
    lam_x = np.zeros(num_x)
    lam_g = np.zeros(num_g)
    state_done = np.zeros(n + 1, dtype=bool)
    contact_done = np.zeros(n + 1, dtype=bool)
    for source in sources:
        local = absolute - source.offset
        covered = (local >= 0) & (local <= source.index.num_steps)
        states = np.flatnonzero(covered & ~state_done)
        contact = np.flatnonzero((local >= 0) & (local < source.contact_steps) & ~contact_done)
        state_done[states] = True
        contact_done[contact] = True
        solution = source.solution
        for target, key in ((x, 'x'), (lam_x, 'lam_x')):
            _gather(target, solution[key], index.states, source.index.states, states,
                    local[states])
            _gather(target, solution[key], index.contact, source.index.contact, contact,
                    local[contact])
        for family, table in index.rows.items():
            source_table = source.index.rows.get(family)
            if source_table is not None:
                _gather(lam_g, solution['lam_g'], table, source_table, contact,
                        local[contact])
    return {'x': x, 'lam_x': lam_x, 'lam_g': lam_g}


def make_window_schedule(schedule: StanceSchedule, offset: int, num_steps: int
                         ) -> Tuple[StanceSchedule, List[int], np.ndarray]:
    """
    Return the schedule of ``num_steps`` steps from absolute step ``offset``.

    Steps past the end of ``schedule`` repeat its final stance.

    Returns
    -------
    tuple
        The window's schedule (stances as phase indices of the whole sequence), the
        absolute indices of its stances, and the absolute step of each window step
        (clipped at the end), shape (num_steps + 1,).

    """
    absolute = np.minimum(offset + np.arange(num_steps + 1), schedule.num_steps)
    stance_ids = schedule.stance_of_step[absolute]
    first = int(stance_ids[0])
    last = int(stance_ids[-1])
    local = (stance_ids - first).astype(int)
    local.setflags(write=False)
    window = StanceSchedule(dt=schedule.dt, num_steps=num_steps,
                            stances=list(schedule.stances[first:last + 1]),
                            stance_of_step=local)
    return window, list(range(first, last + 1)), absolute


def make_window_sequence(sequence: ContactSequence, schedule: StanceSchedule,
                         elapsed_s: float, goal: np.ndarray
                         ) -> Tuple[ContactSequence, StanceSchedule, np.ndarray]:
    """
    Return the window's sequence (its phases only, shifted) and its schedule re-indexed.

    Parameters
    ----------
    sequence : ContactSequence
        The accepted sequence (or its shrunk copy, same phase order).
    schedule : StanceSchedule
        The window's schedule from :func:`make_window_schedule` (whole-sequence indices).
    elapsed_s : float
        Time of the window's step 0 after the sequence's start [s].
    goal : np.ndarray
        Shape (3,), the window's final position [m] (the goal, or the reference's state).

    Returns
    -------
    tuple
        The sequence (phases of the window's stances, times minus ``elapsed_s``, ``t_on``
        clipped at 0), the schedule in its phase indices, and the whole-sequence index of
        each of its phases.

    """
    used = sorted({index for stance in schedule.stances for index in stance})
    position = {index: i for i, index in enumerate(used)}
    phases = []
    for index in used:
        phase = sequence.phases[index]
        t_on = max(phase.t_on - elapsed_s, 0.0)
        t_off = max(phase.t_off - elapsed_s, t_on + schedule.dt)
        phases.append(ContactPhase(surface=phase.surface, t_on=round(t_on, 9),
                                   t_off=round(t_off, 9)))
    window = ContactSequence(phases=tuple(phases), goal=goal, name=sequence.name)
    stances = [tuple(position[i] for i in stance) for stance in schedule.stances]
    return window, StanceSchedule(dt=schedule.dt, num_steps=schedule.num_steps,
                                  stances=stances,
                                  stance_of_step=schedule.stance_of_step), np.array(used)


def relax_start_band(data: OcpData, num_steps: int, dt: float, start: np.ndarray,
                     start_velocity: np.ndarray):
    """
    Widen the first steps' height band to hold a start a little outside it (in place).

    The first Euler step ``p_1 = p_0 + dt v_0`` is fixed by the start; if it is outside
    the band by ``e`` (at most :data:`START_BAND_SLACK`), the band of step ``j`` in
    ``1..R`` (``R`` = :data:`BAND_RELAX_STEPS`) is widened by ``e (R + 1 - j) / R``.

    Raises
    ------
    InfeasibleStanceError
        With reason ``'start_out_of_band'`` beyond the slack.

    """
    if num_steps < 1:
        return
    z_first = float(start[2] + dt * start_velocity[2])
    low, high = data.lbx[5], data.ubx[5]  # z of step 1
    above = max(z_first - high, 0.0)
    below = max(low - z_first, 0.0)
    if max(above, below) > START_BAND_SLACK:
        raise InfeasibleStanceError(
            f'the measured CoM height {float(start[2]):.3f} m (velocity '
            f'{float(start_velocity[2]):.3f} m/s) leaves the height band [{low:.3f}, '
            f'{high:.3f}] m of the next step by more than {START_BAND_SLACK} m', 0,
            'start_out_of_band')
    if above == 0.0 and below == 0.0:
        return
    for j in range(1, min(BAND_RELAX_STEPS, num_steps) + 1):
        weight = (BAND_RELAX_STEPS + 1 - j) / BAND_RELAX_STEPS
        data.ubx[3 * j + 2] += above * weight
        data.lbx[3 * j + 2] -= below * weight


def set_window_terminal(data: OcpData, index: StepIndex, free_from: int, pinned_from: int,
                        position: np.ndarray, velocity: np.ndarray):
    """
    Pin the window's last steps and switch off their contact rows (in place).

    Parameters
    ----------
    data : OcpData
        The window's numbers, from :func:`giwc_planner.ocp.data.build_ocp_data`.
    index : StepIndex
        Its tables.
    free_from : int
        Steps ``j >= free_from`` have no contact rows (contact variables fixed at 0).
    pinned_from : int
        Steps ``j >= pinned_from`` are pinned at ``position`` with ``velocity``.
    position, velocity : np.ndarray
        Shape (3,) [m], [m/s].

    """
    n = index.num_steps
    pinned = np.arange(pinned_from, n + 1)
    for column, values in ((0, position), (3, velocity)):
        entries = index.states[pinned, column:column + 3].ravel()
        data.lbx[entries] = data.ubx[entries] = np.tile(values, len(pinned))
    if free_from <= n:
        entries = index.contact[free_from:].ravel()
        data.lbx[entries] = data.ubx[entries] = 0.0
    # Contact rows of the free steps, and Euler rows between pinned steps (0 = 0 once
    # their ends are fixed), have no bounds.
    rows = np.where(index.dynamics, index.row_steps >= pinned_from,
                    index.row_steps >= free_from)
    data.lbg[rows] = -np.inf
    data.ubg[rows] = np.inf
