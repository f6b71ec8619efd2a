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
Solving one CoM problem instance with IPOPT, and reading the answer.

:func:`solve_ocp` runs the solver (cold or warm-started), turns IPOPT's failures into an
:class:`~giwc_planner.exceptions.OcpFailed` naming the worst-violated constraint family,
step and stance, and never returns an iterate that violates a constraint beyond the
accepted tolerance; :func:`extract_trajectory` and :func:`compute_margins` read the plan.
"""

from typing import Dict, Optional, Tuple

import numpy as np

from .data import OcpData
from .derivatives import DecisionLayout
from .structure import OcpStructure
from ..exceptions import OcpFailed
from ..geometry.rotations import cross_rows
from ..geometry.schedule import StanceSchedule
from ..settings import PlannerSettings


def _classify_failure(return_status: str) -> str:
    """Map IPOPT's return status to one word."""
    if 'Infeasible' in return_status:
        return 'infeasible'
    if 'Time' in return_status:
        return 'time_limit'
    if 'Iterations' in return_status:
        return 'max_iterations'
    return 'solver_error'


def _locate_worst(structure: OcpStructure, data: OcpData, x: np.ndarray, g: np.ndarray,
                  schedule: StanceSchedule) -> Dict:
    """Return the worst-violated constraint family, step and stance of an iterate."""
    worst = {'family': 'none', 'step': -1, 'stance': -1, 'violation': 0.0}
    bound_violation = np.maximum(data.lbx - x, x - data.ubx)
    index = int(np.argmax(bound_violation))
    if bound_violation[index] > 0.0:
        num_state = 3 * (schedule.num_steps + 1)
        step = (index % num_state) // 3 if index < 2 * num_state else -1
        boundary = step in (0, schedule.num_steps)
        worst.update(family='boundary' if boundary else 'height', step=step,
                     violation=float(bound_violation[index]))
    row_violation = np.maximum(data.lbg - g, g - data.ubg)
    offset = 0
    for family, row_steps in structure.families:
        block = row_violation[offset:offset + len(row_steps)]
        if len(block) and block.max() > worst['violation']:
            local = int(np.argmax(block))
            worst.update(family=family, step=int(row_steps[local]),
                         violation=float(block[local]))
        offset += len(row_steps)
    if worst['step'] >= 0:
        worst['stance'] = int(schedule.stance_of_step[min(worst['step'], schedule.num_steps)])
    return worst


def solve_ocp(structure: OcpStructure, data: OcpData, schedule: StanceSchedule,
              settings: PlannerSettings, warm_start: Optional[Dict[str, np.ndarray]] = None,
              solver=None) -> Tuple[Dict[str, np.ndarray], Dict]:
    """
    Run IPOPT on one instance and check its answer.

    Parameters
    ----------
    structure : OcpStructure
        The problem.
    data : OcpData
        Its numbers.
    schedule : StanceSchedule
        The stance schedule (for failure reports).
    settings : PlannerSettings
        For the accepted constraint violation.
    warm_start : dict, optional
        ``x``, ``lam_x``, ``lam_g`` of a previous solve of the same structure.
    solver : casadi.Function, optional
        The IPOPT instance to run (default: the structure's cold one, or its warm one
        with ``warm_start``), for example one of
        :meth:`~giwc_planner.ocp.structure.OcpStructure.get_solver`.

    Returns
    -------
    tuple
        The solution (``x``, ``g``, ``lam_x``, ``lam_g``) and CasADi's stats.

    Raises
    ------
    OcpFailed
        If IPOPT did not succeed or the iterate violates a constraint by more than
        ``settings.constraint_tolerance``.

    """
    arguments = {'p': data.p, 'lbx': data.lbx, 'ubx': data.ubx, 'lbg': data.lbg,
                 'ubg': data.ubg, 'x0': data.x0}
    chosen = structure.solver
    if warm_start is not None and len(warm_start['x']) == structure.num_x:
        arguments.update(x0=warm_start['x'], lam_x0=warm_start['lam_x'],
                         lam_g0=warm_start['lam_g'])
        chosen = structure.warm_solver if solver is None else solver
    elif solver is not None:
        chosen = solver
    solver = chosen
    try:
        result = solver(**arguments)
    except RuntimeError as err:
        raise OcpFailed(f'IPOPT raised: {err}', 'solver_error') from err
    stats = dict(solver.stats())
    solution = {key: np.array(result[key]).ravel() for key in ('x', 'g', 'lam_x', 'lam_g')}
    return_status = str(stats.get('return_status', ''))
    worst = _locate_worst(structure, data, solution['x'], solution['g'], schedule)
    if not stats.get('success', False):
        status = _classify_failure(return_status)
        raise OcpFailed(
            f'IPOPT failed ({return_status}) after {stats.get("iter_count", 0)} iterations; '
            f'worst constraint: {worst["family"]} at step {worst["step"]} '
            f'(stance {worst["stance"]}), violation {worst["violation"]:.3g}',
            status, return_status, stats, worst)
    if worst['violation'] > settings.constraint_tolerance:
        raise OcpFailed(
            f'IPOPT reported {return_status} but {worst["family"]} is violated by '
            f'{worst["violation"]:.3g} at step {worst["step"]}', 'not_verified',
            return_status, stats, worst)
    stats['max_violation'] = max(worst['violation'], 0.0)
    return solution, stats


def compute_margins(structure: OcpStructure, data: OcpData, solution: Dict[str, np.ndarray],
                    settings: PlannerSettings) -> np.ndarray:
    """
    Return the GIWC margin of each step, in body weights, shape (N + 1,).

    The formulation measures it (:meth:`~giwc_planner.ocp.formulations.Formulation.
    compute_margins`): the distance of the normalized wrench to the nearest face (``face``),
    or the smallest such margin over the active contacts' own wrenches; ``inf`` where the
    cone is all of R^6.
    """
    positions, _, accelerations = extract_trajectory(solution, structure.layout, settings.dt)
    forces = (np.array(settings.gravity) - accelerations) / settings.gravity_norm
    wrenches = np.hstack([forces, cross_rows(positions, forces)])
    contact = solution['x'][structure.layout.offsets[3]:]
    return structure.formulation.compute_margins(structure.shape, data.fill, contact, wrenches)


def extract_trajectory(solution: Dict[str, np.ndarray], layout: DecisionLayout, dt: float
                       ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Split a solution vector into positions, velocities and accelerations.

    Parameters
    ----------
    solution : dict
        ``x`` of the solve.
    layout : DecisionLayout
        The structure's decision vector.
    dt : float
        Time step [s]: with ``u`` substituted, the accelerations are
        ``(v_{k+1} - v_k) / dt``.

    Returns
    -------
    tuple of np.ndarray
        Each shape (N + 1, 3); the last acceleration is 0.

    """
    n = layout.num_steps
    x = solution['x']
    p0, v0, u0, _ = layout.offsets
    positions = x[p0:v0].reshape(n + 1, 3)
    velocities = x[v0:v0 + 3 * (n + 1)].reshape(n + 1, 3)
    accelerations = x[u0:u0 + 3 * n].reshape(n, 3) if layout.explicit_acceleration \
        else np.diff(velocities, axis=0) / dt
    accelerations = np.vstack([accelerations, np.zeros((1, 3))])
    return positions, velocities, accelerations
