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
:class:`~giwc_planner.ocp.structure.OcpStructure`'s solver: the common ones here (gravity,
height bands, boundary conditions, the initial guess of :mod:`giwc_planner.ocp.initial_guess`)
and the formulation's own through :meth:`~giwc_planner.ocp.formulations.Formulation.fill`.
"""

from dataclasses import dataclass
from typing import Dict

import numpy as np

from .formulations import Fill
from .initial_guess import compute_initial_guess
from .structure import OcpStructure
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
    fill : Fill
        The formulation's part (its unit faces and local maps, for margins).

    """

    p: np.ndarray
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    x0: np.ndarray
    floors: np.ndarray
    fill: Fill


def build_ocp_data(structure: OcpStructure, sequence: ContactSequence,
                   schedule: StanceSchedule, settings: PlannerSettings, start: np.ndarray,
                   start_velocity: np.ndarray, stance_data: Dict,
                   initial_guess: bool = True) -> OcpData:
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
    stance_data : dict
        What the formulation needs per stance (``'faces'``: face rows (m_s, 6) for
        ``face``; ``'closure'``: whether force closure, for the hybrid).
    initial_guess : bool
        Compute the initial guess (:mod:`giwc_planner.ocp.initial_guess`); without it
        ``x0`` is zero, for a caller that warm-starts from its own point.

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
    first_contact = structure.layout.offsets[3]
    formulation, shape = structure.formulation, structure.shape
    fill = formulation.fill(shape, sequence, schedule, stance_data, first_contact, lbx, ubx)
    parameters += fill.parameters
    lbg += fill.lbg
    ubg += fill.ubg
    if structure.velocity_axis:
        lbg.append(np.zeros(n + 1))
        ubg.append(np.full(n + 1, np.inf))
    if initial_guess:
        x0, forces = compute_initial_guess(structure.layout, structure.num_x, schedule,
                                           settings, start, start_velocity,
                                           np.asarray(sequence.goal), floors)
        formulation.fill_contact_guess(x0, shape, schedule, fill, forces, first_contact, ubx)
    else:
        x0 = np.zeros(structure.num_x)
    return OcpData(p=np.concatenate([np.ravel(v) for v in parameters]), lbx=lbx, ubx=ubx,
                   lbg=np.concatenate(lbg), ubg=np.concatenate(ubg), x0=x0, floors=floors,
                   fill=fill)
