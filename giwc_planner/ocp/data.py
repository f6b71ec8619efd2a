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
The numbers of one CoM problem instance: parameters, bounds and initial guess.

:func:`build_ocp_data` turns a contact sequence and its schedule into the arguments of an
:class:`~giwc_planner.ocp.structure.OcpStructure`'s solver: face matrices or surface maps, height
bands, boundary conditions, and the initial guess of :mod:`giwc_planner.ocp.initial_guess`.
"""

from dataclasses import dataclass
from typing import List, Optional

import numpy as np

from .initial_guess import compute_initial_guess, fill_contact_guess
from .structure import (active_slots, CONTACT_VARIABLES, OcpStructure, SURFACE_GENERATORS,
                        SURFACE_ROWS)
from ..cones.span_pruning import compute_redundant_generators
from ..cones.wrench_cone import (compute_surface_face, compute_surface_span,
                                 compute_surface_to_world)
from ..geometry.schedule import ContactSequence, stance_surfaces, StanceSchedule
from ..settings import PlannerSettings


def compute_height_floor(sequence: ContactSequence, schedule: StanceSchedule) -> np.ndarray:
    """
    Return ``z_floor`` at each step: the lowest active contact center [m], shape (N + 1,).

    Steps without contact (flight) take the previous step's floor.
    """
    floors = []
    for stance in schedule.stances:
        surfaces = stance_surfaces(sequence, stance)
        floors.append(min(s.center[2] for s in surfaces) if surfaces else np.nan)
    floors = np.array(floors)[schedule.stance_of_step]
    for k in range(1, len(floors)):
        if np.isnan(floors[k]):
            floors[k] = floors[k - 1]
    return floors


def compute_default_start(sequence: ContactSequence, schedule: StanceSchedule,
                          settings: PlannerSettings) -> np.ndarray:
    """
    Return the start used when a sequence gives none [m], shape (3,).

    The CoM starts above the centroid of the initial stance's centers, ``nominal_height``
    above the lowest of them (clipped into the height band).
    """
    surfaces = stance_surfaces(sequence, schedule.stances[0])
    centers = np.array([s.center for s in surfaces])
    floor = float(np.min(centers[:, 2]))
    low, high = settings.height_bounds
    height = min(max(settings.nominal_height, low), high)
    return np.array([centers[:, 0].mean(), centers[:, 1].mean(), floor + height])


@dataclass(frozen=True, eq=False)
class OcpData:
    """
    Numbers of one problem instance: parameters, bounds and initial guess of an OcpStructure.

    Attributes
    ----------
    p, lbx, ubx, lbg, ubg, x0 : np.ndarray
        CasADi ``nlpsol`` arguments.
    floors : np.ndarray
        Shape (N + 1,), ``z_floor`` per step [m].
    unit_faces : list of np.ndarray
        Per step, the unit face rows used for margins: shape (m_k, 6) for ``'face'``,
        (16, 6 slots) closed-form rows of each contact otherwise.
    local_spans : list of list of np.ndarray
        Per step and active contact, the map from its variables to its wrench at the
        surface center (identity for ``'contact_wrench'``, the span for ``'span'``).

    """

    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    floors: np.ndarray
    unit_faces: list
    local_spans: list


def _normalize(rows: np.ndarray) -> np.ndarray:
    norms = np.linalg.norm(rows, axis=1, keepdims=True)
    return rows / np.where(norms > 0.0, norms, 1.0)


def build_ocp_data(structure: OcpStructure, sequence: ContactSequence,
                   schedule: StanceSchedule, settings: PlannerSettings, start: np.ndarray,
                   start_velocity: np.ndarray, stance_faces: Optional[List[np.ndarray]] = None
                   ) -> OcpData:
    """
    Fill an :class:`OcpStructure`'s parameters, bounds and initial guess.

    Parameters
    ----------
    structure : OcpStructure
        Problem shape matching ``schedule`` and the formulation.
    sequence : ContactSequence
        The contacts.
    schedule : StanceSchedule
        Stances per step.
    settings : PlannerSettings
        Physical parameters.
    start, start_velocity : np.ndarray
        Shape (3,), initial CoM position [m] and velocity [m/s].
    stance_faces : list of np.ndarray, optional
        Per stance, GIWC face rows (m_s, 6) (``'face'`` formulation only).

    Returns
    -------
    OcpData
        Everything ``nlpsol`` needs for this instance.

    """
    n = schedule.num_steps
    gravity = np.array(settings.gravity)
    gravity_norm = settings.gravity_norm
    axis = np.array(settings.positive_velocity_axis or (0.0, 0.0, 0.0))
    floors = compute_height_floor(sequence, schedule)
    parameters = [gravity / gravity_norm, axis, [settings.dt], [1.0 / gravity_norm]]
    num_state = 3 * (n + 1)
    lbx = np.full(structure.num_x, -np.inf)
    ubx = np.full(structure.num_x, np.inf)
    low, high = settings.height_bounds
    z_index = 3 * np.arange(n + 1) + 2
    lbx[z_index] = floors + low
    ubx[z_index] = floors + high
    lbx[0:3] = ubx[0:3] = start
    lbx[3 * n:3 * n + 3] = ubx[3 * n:3 * n + 3] = sequence.goal
    lbx[num_state:num_state + 3] = ubx[num_state:num_state + 3] = start_velocity
    lbx[2 * num_state - 3:2 * num_state] = ubx[2 * num_state - 3:2 * num_state] = 0.0
    dynamics_rows = structure.layout.num_dynamics_rows
    lbg, ubg = [np.zeros(dynamics_rows)], [np.zeros(dynamics_rows)]
    unit_faces, local_spans = [], []
    if structure.formulation == 'face':
        for k in range(n + 1):
            rows = stance_faces[schedule.stance_of_step[k]]
            parameters.append(rows.ravel(order='F'))
            unit_faces.append(_normalize(rows))
            lbg.append(np.full(len(rows), -np.inf))
            ubg.append(np.zeros(len(rows)))
    else:
        blocks = _fill_contact_data(structure, sequence, schedule, parameters, lbx, ubx, lbg,
                                    ubg, unit_faces, local_spans)
    if structure.velocity_axis:
        lbg.append(np.zeros(n + 1))
        ubg.append(np.full(n + 1, np.inf))
    x0, forces = compute_initial_guess(structure, schedule, settings, start, start_velocity,
                                       np.asarray(sequence.goal), floors)
    if structure.formulation != 'face':
        fill_contact_guess(x0, structure, schedule, blocks, forces, ubx)
    return OcpData(p=np.concatenate([np.ravel(v) for v in parameters]), lbx=lbx, ubx=ubx,
                   lbg=np.concatenate(lbg), ubg=np.concatenate(ubg), x0=x0, floors=floors,
                   unit_faces=unit_faces, local_spans=local_spans)


def _fill_contact_data(structure: OcpStructure, sequence: ContactSequence,
                       schedule: StanceSchedule, parameters: list, lbx: np.ndarray,
                       ubx: np.ndarray, lbg: list, ubg: list, unit_faces: list,
                       local_spans: list):
    """Fill parameters and bounds of the per-contact formulations (in place); return the maps."""
    n = schedule.num_steps
    slots = structure.width
    per_slot = CONTACT_VARIABLES[structure.formulation]
    blocks = np.zeros((6, per_slot * slots * (n + 1)))
    faces = np.zeros((SURFACE_ROWS, 6 * slots * (n + 1)))
    first_contact = structure.layout.offsets[3]
    per_phase = {}  # phase index -> (unit faces, local span, variables-to-world map)
    for k in range(n + 1):
        stance = schedule.stances[schedule.stance_of_step[k]]
        spans = []
        for j in range(slots):
            column = per_slot * (slots * k + j)
            index = first_contact + column
            if j >= len(stance):
                lbx[index:index + per_slot] = ubx[index:index + per_slot] = 0.0
                continue
            if stance[j] not in per_phase:
                surface = sequence.phases[stance[j]].surface
                to_world = compute_surface_to_world(surface)
                span = compute_surface_span(surface) if structure.formulation == 'span' \
                    else np.eye(6)
                per_phase[stance[j]] = (_normalize(compute_surface_face(surface)), span,
                                        to_world @ span)
            face, span, block = per_phase[stance[j]]
            faces[:, 6 * (slots * k + j):6 * (slots * k + j + 1)] = face
            blocks[:, column:column + per_slot] = block
            if structure.formulation == 'span':
                lbx[index:index + per_slot] = 0.0  # generator weights lambda >= 0
            spans.append(span)
        unit_faces.append(faces[:, 6 * slots * k:6 * slots * (k + 1)])
        local_spans.append(spans)
    if structure.formulation == 'span':
        _fix_redundant_generators(structure, schedule, blocks, lbx, ubx)
    parameters.append(blocks.ravel(order='F'))
    lbg.append(np.zeros(6 * (n + 1)))
    ubg.append(np.zeros(6 * (n + 1)))
    if structure.formulation == 'contact_wrench':
        active = active_slots(structure.slot_counts, slots)
        rows = SURFACE_ROWS * len(active)
        parameters.append(faces.reshape(SURFACE_ROWS, -1, 6)[:, active, :]
                          .transpose(0, 2, 1).ravel(order='F'))
        lbg.append(np.full(rows, -np.inf))
        ubg.append(np.zeros(rows))
    return blocks


def _fix_redundant_generators(structure: OcpStructure, schedule: StanceSchedule,
                              blocks: np.ndarray, lbx: np.ndarray, ubx: np.ndarray):
    """
    Fix at zero the weights of generators that are combinations of their stance's others.

    The cone of every stance is unchanged (:mod:`giwc_planner.cones.span_pruning`); IPOPT drops
    fixed variables, so the problem it solves is smaller (box: its 6 stances keep 140 of
    their 240 generators, and IPOPT 916 of the 1584 weights over the 41 steps).

    Parameters
    ----------
    structure : OcpStructure
        The ``'span'`` problem.
    schedule : StanceSchedule
        Stances per step.
    blocks : np.ndarray
        Shape (6, 16 slots (N + 1)), every step's generators in the world frame.
    lbx, ubx : np.ndarray
        Bounds of the decision vector, changed in place.

    """
    slots = structure.width
    per_step = SURFACE_GENERATORS * slots
    first_contact = structure.layout.offsets[3]
    first_steps = [int(np.argmax(schedule.stance_of_step == s))
                   for s in range(len(schedule.stances))]
    counts = [min(len(stance), slots) for stance in schedule.stances]
    spans = [blocks[:, per_step * k:per_step * k + SURFACE_GENERATORS * count]
             for k, count in zip(first_steps, counts)]
    redundant = np.zeros((len(spans), per_step), dtype=bool)  # per stance, padded
    for stance_index, mask in enumerate(compute_redundant_generators(spans)):
        redundant[stance_index, :len(mask)] = mask
    index = first_contact + np.flatnonzero(redundant[schedule.stance_of_step].ravel())
    lbx[index] = ubx[index] = 0.0
