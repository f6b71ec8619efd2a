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
Seed-faithful reference implementation of the CoM problem, for benchmarks only.

This is the problem of seed section 2.3 (eq. 8-12) written the way the seed's MATLAB
``traj_planning`` script wrote it, translated to CasADi's Python ``Opti`` stack:

- ``Opti`` with MX symbols (no ``expand``), IPOPT with its default options (only the
  output is silenced);
- decision variables: state ``x_k = (p_k, v_k)`` for ``k = 0..N`` and input ``u_k`` for
  ``k = 0..N-1``;
- explicit Euler double integrator through a ``discrete_dynamics`` CasADi function;
- cost ``sum_k u_k^T u_k``;
- ``U_k w_gi(p_k, u_k) <= 0`` per step, with ``U_k`` **recomputed at every step** (no
  cache) the seed's way (section 2.1-2.2, :func:`compute_seed_giwc`): each surface's
  closed-form face form converted to its span by cddlib, the spans mapped to the world and
  stacked, and one float cddlib conversion to the face form, unverified; ``w_gi =
  (m (g - u), p x m (g - u))`` in Newtons and Newton metres (no scaling). The planner's
  verified :func:`giwc_planner.cones.giwc.compute_giwc` is not used, so that neither its checks
  nor its shortcuts (closed form, force closure, cache) change the reference;
- the same static final step as the planner: ``U_N w_gi(p_N, 0) <= 0``;
- height band above the lowest active contact center (the settings' ``height_bounds``),
  start position and zero start velocity, goal position and zero final velocity, and
  ``v_k . axis >= 0`` when the settings ask for it.

It is deliberately plain and slow; :mod:`giwc_planner.ocp.structure` is the implementation to use.
"""

import time
from typing import Dict, Optional

import casadi as ca
import numpy as np

from ..cones.double_description import (compute_face_from_span, compute_span_from_face,
                                        normalize_rows)
from ..cones.giwc import (compute_conditioning, compute_giwc, condition_wrenches,
                          map_conditioned_faces)
from ..cones.wrench_cone import compute_surface_face, compute_surface_to_world
from ..exceptions import ConeError
from ..geometry.schedule import compute_stance_schedule, ContactSequence, stance_surfaces
from ..ocp.data import compute_default_start, compute_height_floor
from ..settings import PlannerSettings


def compute_seed_giwc(surfaces) -> np.ndarray:
    """
    Return the GIWC face form of a stance computed the seed's way (seed eq. 3-7).

    Each surface's 16-row closed-form face form becomes a span by cddlib (float), the spans
    are mapped to the world and stacked, and one float cddlib conversion gives the face
    form: a double description for every stance, one contact included, with no
    verification and none of the planner's shortcuts (force closure, cache). The stacked
    span is conditioned as in :func:`giwc_planner.cones.giwc.compute_giwc` (torques about the
    stance centroid, over its radius, unit generators): without that, pycddlib 3 raises
    "numerical inconsistency" on some of the seed's own stances. If cddlib raises even so,
    the planner's verified :func:`~giwc_planner.cones.giwc.compute_giwc` is used for that stance.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance, at least one surface.

    Returns
    -------
    np.ndarray
        Shape (m, 6), unit rows ``u`` with ``u @ w_gi <= 0`` (world origin).

    """
    spans = [compute_surface_to_world(surface)
             @ compute_span_from_face(compute_surface_face(surface), 'float')
             for surface in surfaces]
    centroid, radius = compute_conditioning(surfaces)
    conditioned = condition_wrenches(np.hstack(spans), centroid, radius)
    try:
        faces = compute_face_from_span(normalize_rows(conditioned.T).T, 'float')
    except ConeError:
        return compute_giwc(surfaces).faces
    return map_conditioned_faces(faces, centroid, radius)


def _make_discrete_dynamics(dt: float) -> ca.Function:
    """Return the explicit Euler step of the double integrator (seed eq. 8)."""
    state = ca.MX.sym('x', 6)
    control = ca.MX.sym('u', 3)
    continuous = ca.Function('continuous_dynamics', [state, control],
                             [ca.vertcat(state[3:6], control)])
    return ca.Function('discrete_dynamics', [state, control],
                       [state + dt * continuous(state, control)])


def _gravito_inertial_wrench(position, acceleration, mass: float, gravity: np.ndarray):
    """Return ``w_gi = (m (g - a), p x m (g - a))`` about the world origin (seed eq. 9)."""
    force = mass * (gravity - acceleration)
    return ca.vertcat(force, ca.cross(position, force))


def solve_baseline(sequence: ContactSequence, settings: PlannerSettings,
                   start: Optional[np.ndarray] = None) -> Dict[str, object]:
    """
    Build and solve the seed's problem for one contact sequence.

    Parameters
    ----------
    sequence : ContactSequence
        The contacts and the goal.
    settings : PlannerSettings
        Mass, gravity, ``dt``, height bounds and the optional velocity axis (solver
        options are ignored: IPOPT runs with its defaults).
    start : np.ndarray, optional
        Shape (3,), CoM start [m]; default ``sequence.start`` or the planner's default.

    Returns
    -------
    dict
        ``success`` (bool), ``return_status``, ``message`` (failure reason or ''),
        ``iterations``, ``cone_time_s`` (all per-step :func:`compute_seed_giwc` calls),
        ``build_time_s`` (Opti problem and solver construction), ``solve_time_s``
        (``opti.solve``), ``total_time_s``, ``num_steps``, ``schedule``, ``positions``
        (N + 1, 3), ``velocities`` (N + 1, 3) and ``accelerations`` (N, 3) of the last
        iterate.

    """
    total_start = time.perf_counter()
    schedule = compute_stance_schedule(sequence, settings.dt, settings.allow_flight,
                                       settings.max_steps)
    n = schedule.num_steps
    gravity = np.array(settings.gravity)
    if start is None:
        start = sequence.start
    if start is None:
        start = compute_default_start(sequence, schedule, settings)
    start = np.asarray(start, dtype=float)
    floors = compute_height_floor(sequence, schedule)
    low, high = settings.height_bounds

    # The seed recomputes the cone of the current stance at every time step.
    cone_time = 0.0
    faces = []
    for k in range(n + 1):
        surfaces = stance_surfaces(sequence, schedule.stances[schedule.stance_of_step[k]])
        cone_start = time.perf_counter()
        faces.append(compute_seed_giwc(surfaces) if surfaces else None)
        cone_time += time.perf_counter() - cone_start

    build_start = time.perf_counter()
    opti = ca.Opti()
    states = opti.variable(6, n + 1)
    controls = opti.variable(3, n)
    discrete_dynamics = _make_discrete_dynamics(settings.dt)
    cost = 0
    for k in range(n):
        cost = cost + ca.mtimes(controls[:, k].T, controls[:, k])
    opti.minimize(cost)
    for k in range(n + 1):
        position = states[0:3, k]
        acceleration = controls[:, k] if k < n else ca.DM.zeros(3, 1)
        if k < n:
            opti.subject_to(states[:, k + 1] == discrete_dynamics(states[:, k], controls[:, k]))
        wrench = _gravito_inertial_wrench(position, acceleration, settings.mass, gravity)
        if faces[k] is None:
            opti.subject_to(wrench == 0)  # flight: no contact wrench
        elif len(faces[k]):
            opti.subject_to(ca.mtimes(ca.DM(faces[k]), wrench) <= 0)
        opti.subject_to(opti.bounded(floors[k] + low, states[2, k], floors[k] + high))
        if settings.positive_velocity_axis is not None:
            axis = ca.DM(settings.positive_velocity_axis)
            opti.subject_to(ca.mtimes(axis.T, states[3:6, k]) >= 0)
    opti.subject_to(states[0:3, 0] == start)
    opti.subject_to(states[3:6, 0] == 0)
    opti.subject_to(states[0:3, n] == np.asarray(sequence.goal, dtype=float))
    opti.subject_to(states[3:6, n] == 0)
    opti.solver('ipopt', {'print_time': False, 'ipopt.sb': 'yes'}, {'print_level': 0})
    build_time = time.perf_counter() - build_start

    solve_start = time.perf_counter()
    message = ''
    try:
        solution = opti.solve()
        values = solution.value
    except RuntimeError as err:
        message = f'opti.solve raised: {err}'
        values = opti.debug.value
    solve_time = time.perf_counter() - solve_start
    stats = opti.stats()
    state_values = np.array(values(states)).reshape(6, n + 1)
    control_values = np.array(values(controls)).reshape(3, n)
    return {
        'success': bool(stats.get('success', False)),
        'return_status': str(stats.get('return_status', '')),
        'message': message,
        'iterations': int(stats.get('iter_count', 0)),
        'cone_time_s': cone_time,
        'build_time_s': build_time,
        'solve_time_s': solve_time,
        'total_time_s': time.perf_counter() - total_start,
        'num_steps': n,
        'schedule': schedule,
        'positions': state_values[0:3].T.copy(),
        'velocities': state_values[3:6].T.copy(),
        'accelerations': control_values.T.copy(),
    }
