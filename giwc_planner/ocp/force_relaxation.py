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
The CoM problem without its torque limits: a linear program that names unreachable goals.

Dropping the torque part of every step's contact wrench leaves the point mass pushed by
forces in the cone of its contacts' friction pyramids: with ``f_k`` a non-negative
combination of the pyramid edges of stance(k) [body weights], ``v_{k+1} = v_k + dt (g +
|g| f_k)`` and ``p_{k+1} = p_k + dt v_k``, the same start, goal, height band and rest at the
goal. Every plan of the full problem is a plan of this one, so when this linear program is
infeasible no plan exists: friction, or the time the schedule gives, cannot carry the CoM
from start to goal (a flat walk with mu = 0.01 needs 0.128 m/s^2 of horizontal acceleration
where friction gives 0.098). The planner runs it to explain a failed solve, where it costs
tens of milliseconds once.
"""

from typing import Sequence

import numpy as np
from scipy.optimize import linprog
from scipy.sparse import coo_matrix

from ..cones.wrench_cone import compute_pyramid_span
from ..geometry.schedule import ContactSequence, stance_surfaces, StanceSchedule


def _edges(surfaces) -> np.ndarray:
    """Return the world pyramid edges of a stance, shape (3, 4 n), unit columns."""
    if not surfaces:
        return np.zeros((3, 0))
    edges = np.hstack([s.rotation @ compute_pyramid_span(s.pyramid_mu) for s in surfaces])
    return edges / np.linalg.norm(edges, axis=0)


def is_reachable_by_forces(sequence: ContactSequence, schedule: StanceSchedule, dt: float,
                           gravity: Sequence[float], floors: np.ndarray,
                           height_bounds: Sequence[float], start: np.ndarray,
                           start_velocity: np.ndarray) -> bool:
    """
    Return whether the torque-free relaxation of the CoM problem has a solution.

    Parameters
    ----------
    sequence : ContactSequence
        The contacts and the goal.
    schedule : StanceSchedule
        Stances per step (N steps).
    dt : float
        Step [s].
    gravity : Sequence[float]
        Shape (3,), gravity [m/s^2].
    floors : np.ndarray
        Shape (N + 1,), the height band's floor per step [m].
    height_bounds : Sequence[float]
        ``(low, high)`` above the floor [m].
    start, start_velocity : np.ndarray
        Shape (3,), the CoM start [m] and velocity [m/s].

    Returns
    -------
    bool
        False when no force sequence, however the torques come out, reaches the goal.

    """
    n = schedule.num_steps
    gravity = np.asarray(gravity, dtype=float)
    scale = float(np.linalg.norm(gravity))
    stance_edges = [_edges(stance_surfaces(sequence, stance)) for stance in schedule.stances]
    counts = np.array([stance_edges[s].shape[1] for s in schedule.stance_of_step])
    first = 6 * (n + 1) + np.concatenate([[0], np.cumsum(counts)])  # lambda_k offsets
    size = int(first[-1])
    rows, cols, values, rhs = [], [], [], []

    def equation(entries, value):
        row = len(rhs)
        for col, coefficient in entries:
            rows.append(row)
            cols.append(col)
            values.append(coefficient)
        rhs.append(value)

    def p(k, i):
        return 3 * k + i

    def v(k, i):
        return 3 * (n + 1) + 3 * k + i

    for k in range(n + 1):
        edges = stance_edges[schedule.stance_of_step[k]]
        for i in range(3):
            force = [(int(first[k]) + j, scale * edges[i, j]) for j in range(edges.shape[1])]
            if k < n:
                equation([(p(k + 1, i), 1.0), (p(k, i), -1.0), (v(k, i), -dt)], 0.0)
                equation([(v(k + 1, i), 1.0), (v(k, i), -1.0)]
                         + [(col, -dt * c) for col, c in force], dt * gravity[i])
            else:  # at rest at the goal: the forces hold the weight
                equation(force, -gravity[i])
    bounds = [(None, None)] * size
    low, high = height_bounds
    for k in range(n + 1):
        bounds[p(k, 2)] = (floors[k] + low, floors[k] + high)
    for i in range(3):
        bounds[p(0, i)] = (start[i], start[i])
        bounds[v(0, i)] = (start_velocity[i], start_velocity[i])
        bounds[p(n, i)] = (sequence.goal[i], sequence.goal[i])
        bounds[v(n, i)] = (0.0, 0.0)
    for col in range(6 * (n + 1), size):
        bounds[col] = (0.0, None)
    matrix = coo_matrix((values, (rows, cols)), shape=(len(rhs), size)).tocsr()
    result = linprog(np.zeros(size), A_eq=matrix, b_eq=np.array(rhs), bounds=bounds,
                     method='highs')
    return result.status != 2
