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
Independent numerical checks of contact-wrench realizability.

Nothing here uses a face (halfspace) form of a wrench cone: every check works from the
span form directly. Each rectangular contact contributes the friction pyramid at its four
corners, with generators ``R (+-mu', +-mu', 1)`` (``mu' = surface.pyramid_mu``, ``R`` the
surface-to-world rotation). A contact wrench ``w = (f, tau)`` about the world origin
(``tau = sum r x f`` over forces ``f`` applied at points ``r``) is realizable by a stance
iff ``w = sum_k lambda_k (g_k, r_k x g_k)`` for some ``lambda >= 0``. Two measures of how
far a wrench is from that: an L1 linear program (``scipy.optimize.linprog``, HiGHS), the
reference; and a non-negative least-squares distance about the stance centroid, cheap enough
to check every step of every plan before it is published (:func:`check_plan`).

It imports nothing from :mod:`giwc_planner.cones` or :mod:`giwc_planner.ocp`: its generators
are built here from the surfaces' corners and friction, so no change made for the planner
can change the check that is meant to catch it.

Conventions: world z up, gravity e.g. ``(0, 0, -9.81)`` m/s^2. For a CoM at ``p`` with
acceleration ``a`` the gravito-inertial wrench is ``w_gi = (m (g - a), p x m (g - a))`` and
the contact wrench that must be realized is ``w_c = -w_gi``.
"""

from collections import OrderedDict
from dataclasses import dataclass
import threading
import time
from typing import Sequence, Tuple

import numpy as np
from scipy.optimize import linprog, nnls

from ..exceptions import ConeError, ContactError
from ..geometry.contact import ContactSurface
from ..geometry.rotations import cross_rows
from ..geometry.schedule import ContactSequence, stance_surfaces, StanceSchedule

#: A residual at or below this value means "realizable" (see
#: :func:`compute_realizability_residual` for its scale).
REALIZABILITY_TOLERANCE = 1e-6
#: Smallest torque scale of :func:`check_plan` [m]: torques about the stance centroid are
#: divided by the larger of this and the stance radius.
MIN_TORQUE_SCALE = 0.1

#: Stances whose conditioned span :func:`check_plan` keeps (least recently used out): a
#: receding-horizon re-plan checks the same few stances ten times a second.
STANCE_SPAN_CAPACITY = 64

_PYRAMID_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


@dataclass(frozen=True)
class TrajectoryCheck:
    """
    Per-step realizability of a CoM trajectory.

    Attributes
    ----------
    residuals : np.ndarray
        Shape (N + 1,), scaled realizability residual at each step (0 = realizable).
    max_residual : float
        Largest entry of ``residuals``.
    worst_step : int
        Index of the largest residual.
    tolerance : float
        Threshold used by :attr:`passed`.

    """

    residuals: np.ndarray
    max_residual: float
    worst_step: int
    tolerance: float = REALIZABILITY_TOLERANCE

    @property
    def passed(self) -> bool:
        """Return True when every step is realizable within ``tolerance``."""
        return self.max_residual <= self.tolerance


def compute_vertex_force_generators(
        surfaces: Sequence[ContactSurface]) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the corner friction-pyramid generators of the surfaces in the world frame.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.

    Returns
    -------
    points : np.ndarray
        Shape (K, 3), application point of each generator [m]; K = 16 per surface.
    generators : np.ndarray
        Shape (K, 3), force generators ``R (+-mu', +-mu', 1)`` [N per unit multiplier].

    """
    if not surfaces:
        return np.zeros((0, 3)), np.zeros((0, 3))
    parts = [_surface_force_generators(surface) for surface in surfaces]
    return np.vstack([p for p, _ in parts]), np.vstack([g for _, g in parts])


def _surface_force_generators(surface: ContactSurface) -> Tuple[np.ndarray, np.ndarray]:
    """Return one surface's 16 application points and force generators, shapes (16, 3)."""
    local = np.column_stack([surface.pyramid_mu * _PYRAMID_SIGNS, np.ones(4)])
    world = local @ surface.rotation.T  # (4, 3): pyramid edges
    return np.repeat(surface.vertices_in_world(), 4, axis=0), np.tile(world, (4, 1))


_stance_spans: 'OrderedDict[Tuple[ContactSurface, ...], Tuple]' = OrderedDict()
_stance_spans_lock = threading.Lock()


def _conditioned_stance_span(surfaces: Tuple[ContactSurface, ...]
                             ) -> Tuple[np.ndarray, float, np.ndarray]:
    """
    Return a stance's corner centroid, torque scale and unit generators about the centroid.

    Returns
    -------
    tuple
        ``centroid`` shape (3,) [m], ``scale`` [m] (the stance radius, at least
        :data:`MIN_TORQUE_SCALE`), ``span`` shape (6, 16 k), unit columns ``(g, (r - c) x g
        / scale)``. Kept for the last :data:`STANCE_SPAN_CAPACITY` stances (surfaces are
        immutable and compared by identity).

    """
    with _stance_spans_lock:
        known = _stance_spans.get(surfaces)
        if known is not None:
            _stance_spans.move_to_end(surfaces)
            return known
    parts = [_surface_force_generators(surface) for surface in surfaces]
    points = np.vstack([p for p, _ in parts])
    generators = np.vstack([g for _, g in parts])
    centroid = points.mean(axis=0)  # of the corners (each repeated 4 times)
    scale = max(float(np.max(np.linalg.norm(points - centroid, axis=1))), MIN_TORQUE_SCALE)
    span = np.vstack([generators.T, cross_rows(points - centroid, generators).T / scale])
    span /= np.linalg.norm(span, axis=0)
    for array in (centroid, span):
        array.setflags(write=False)
    with _stance_spans_lock:
        _stance_spans[surfaces] = (centroid, scale, span)
        while len(_stance_spans) > STANCE_SPAN_CAPACITY:
            _stance_spans.popitem(last=False)
    return centroid, scale, span


def compute_wrench_generators(surfaces: Sequence[ContactSurface]) -> np.ndarray:
    """
    Return the span matrix of the contact wrench cone about the world origin.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.

    Returns
    -------
    np.ndarray
        Shape (6, K), columns ``(g_k, r_k x g_k)``.

    """
    points, generators = compute_vertex_force_generators(surfaces)
    return np.vstack([generators.T, np.cross(points, generators).T])


def compute_contact_wrench(position: Sequence[float], acceleration: Sequence[float],
                           mass: float, gravity: Sequence[float]) -> np.ndarray:
    """
    Return the contact wrench ``w_c = -w_gi`` needed by a CoM state.

    Parameters
    ----------
    position : Sequence[float]
        Shape (3,), CoM position [m].
    acceleration : Sequence[float]
        Shape (3,), CoM acceleration [m/s^2].
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].

    Returns
    -------
    np.ndarray
        Shape (6,), ``(f [N], tau [N m])`` about the world origin.

    """
    force = mass * (np.asarray(gravity, dtype=float) - np.asarray(acceleration, dtype=float))
    return -np.concatenate([force, np.cross(np.asarray(position, dtype=float), force)])


def _residual_scale(wrench: np.ndarray, floor: float = 1.0) -> float:
    return max(float(np.sum(np.abs(wrench))), floor)


def _solve_residuals(span: np.ndarray, wrenches: np.ndarray, floor: float = 1.0
                     ) -> np.ndarray:
    num_generators = span.shape[1]
    residuals = np.empty(len(wrenches))
    if num_generators == 0:
        for index, wrench in enumerate(wrenches):
            residuals[index] = np.sum(np.abs(wrench)) / _residual_scale(wrench, floor)
        return residuals
    # Variables (lambda (K), u (6), v (6)) >= 0 with span lambda - u + v = w; min sum(u + v).
    a_eq = np.hstack([span, -np.eye(6), np.eye(6)])
    cost = np.concatenate([np.zeros(num_generators), np.ones(12)])
    for index, wrench in enumerate(wrenches):
        result = linprog(cost, A_eq=a_eq, b_eq=wrench, bounds=(0.0, None), method='highs')
        if result.status != 0:
            raise ConeError(f'realizability LP failed: {result.message}')
        residuals[index] = max(float(result.fun), 0.0) / _residual_scale(wrench, floor)
    return residuals


def compute_realizability_residual(surfaces: Sequence[ContactSurface],
                                   wrench_contact: Sequence[float]) -> float:
    """
    Measure how far a contact wrench is from being realizable by a stance.

    The residual is ``min_{lambda >= 0} || sum_k lambda_k (g_k, r_k x g_k) - w ||_1``
    divided by the scale ``max(||w||_1, 1)`` (forces in N and torques in N m are summed
    as plain numbers). It is 0 when ``w`` is realizable and at most 1 otherwise.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts (an empty stance realizes only the zero wrench).
    wrench_contact : Sequence[float]
        Shape (6,), contact wrench ``(f [N], tau [N m])`` about the world origin.

    Returns
    -------
    float
        Scaled residual [-], >= 0.

    Raises
    ------
    ConeError
        If the LP solver fails.

    """
    wrench = np.asarray(wrench_contact, dtype=float).reshape(1, 6)
    return float(_solve_residuals(compute_wrench_generators(surfaces), wrench)[0])


def compute_realizability_residuals(surfaces: Sequence[ContactSurface],
                                    wrenches_contact: np.ndarray) -> np.ndarray:
    """
    Evaluate :func:`compute_realizability_residual` for many wrenches of one stance.

    The span matrix and LP matrices are built once; one LP is solved per wrench.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.
    wrenches_contact : np.ndarray
        Shape (M, 6), contact wrenches about the world origin.

    Returns
    -------
    np.ndarray
        Shape (M,), scaled residuals [-].

    """
    wrenches = np.asarray(wrenches_contact, dtype=float).reshape(-1, 6)
    return _solve_residuals(compute_wrench_generators(surfaces), wrenches)


def check_trajectory(sequence: ContactSequence, schedule: StanceSchedule,
                     positions: np.ndarray, accelerations: np.ndarray, mass: float,
                     gravity: Sequence[float],
                     tolerance: float = REALIZABILITY_TOLERANCE) -> TrajectoryCheck:
    """
    Check that the contact wrench of every step is realizable by its stance.

    Residuals are those of :func:`compute_realizability_residual`, but relative to the
    larger of ``||w||_1`` and the robot's weight ``m |g|`` (instead of 1 N): a step in
    flight or near it has a wrench of almost 0, and 1e-6 of 1 N would ask for 2e-9 body
    weights (50 kg), below what any solver tolerance delivers; 1e-6 of the weight is
    0.5 mN.

    Parameters
    ----------
    sequence : ContactSequence
        The contact sequence the trajectory was planned for.
    schedule : StanceSchedule
        Its stance schedule (N steps).
    positions : np.ndarray
        Shape (N + 1, 3), CoM positions [m].
    accelerations : np.ndarray
        Shape (N, 3), CoM accelerations [m/s^2]; step N uses zero acceleration (the robot
        must stand at the goal).
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    tolerance : float
        Threshold stored in the result.

    Returns
    -------
    TrajectoryCheck
        Residual of every step.

    Raises
    ------
    ContactError
        If the array shapes do not match the schedule.

    """
    num_steps = schedule.num_steps
    positions = np.asarray(positions, dtype=float)
    accelerations = np.asarray(accelerations, dtype=float)
    if positions.shape != (num_steps + 1, 3):
        raise ContactError(
            f'positions must have shape {(num_steps + 1, 3)}, got {positions.shape}')
    if accelerations.shape != (num_steps, 3):
        raise ContactError(
            f'accelerations must have shape {(num_steps, 3)}, got {accelerations.shape}')
    full_accelerations = np.vstack([accelerations, np.zeros((1, 3))])
    weight = max(mass * float(np.linalg.norm(gravity)), 1.0)  # [N], at least 1 N
    residuals = np.zeros(num_steps + 1)
    for stance_index, stance in enumerate(schedule.stances):
        steps = np.nonzero(schedule.stance_of_step == stance_index)[0]
        wrenches = np.array([
            compute_contact_wrench(positions[k], full_accelerations[k], mass, gravity)
            for k in steps])
        span = compute_wrench_generators(stance_surfaces(sequence, stance))
        residuals[steps] = _solve_residuals(span, wrenches, weight)
    worst = int(np.argmax(residuals))
    residuals.setflags(write=False)
    return TrajectoryCheck(residuals=residuals, max_residual=float(residuals[worst]),
                           worst_step=worst, tolerance=tolerance)


@dataclass(frozen=True)
class PlanCheck:
    """
    The independent check of a plan, step by step.

    Attributes
    ----------
    residuals : np.ndarray
        Shape (N + 1,), distance of each step's contact wrench to its stance's cone [body
        weights] (0: realizable).
    max_residual : float
        Largest entry of ``residuals`` [body weights].
    worst_step, worst_stance : int
        Where it is.
    tolerance : float
        Residual up to which a step passes [body weights].
    time_s : float
        Wall time of the check [s].

    """

    residuals: np.ndarray
    max_residual: float
    worst_step: int
    worst_stance: int
    tolerance: float
    time_s: float

    @property
    def passed(self) -> bool:
        """Return True when every step is realizable within ``tolerance``."""
        return self.max_residual <= self.tolerance


def check_plan(sequence: ContactSequence, schedule: StanceSchedule, positions: np.ndarray,
               accelerations: np.ndarray, mass: float, gravity: Sequence[float],
               tolerance: float = REALIZABILITY_TOLERANCE) -> PlanCheck:
    """
    Check every step of a plan: can contact forces on its stance make its wrench.

    For step ``k`` the contact wrench ``w_c = -(m (g - a_k), p_k x m (g - a_k))`` must be a
    non-negative combination of the stance's corner friction-pyramid forces. Both are taken
    about the stance's centroid, torques divided by its radius (at least
    :data:`MIN_TORQUE_SCALE`), and the non-negative least-squares distance of the wrench to
    that cone, divided by the robot's weight ``m |g|``, is the step's residual: 0 when
    realizable, a fraction of the body weight missing otherwise. A step without contact
    must have a zero wrench (free fall).

    Parameters
    ----------
    sequence : ContactSequence
        The contact sequence the plan was made for (the true surfaces, as given).
    schedule : StanceSchedule
        Its stance schedule (N steps).
    positions : np.ndarray
        Shape (N + 1, 3), CoM positions [m].
    accelerations : np.ndarray
        Shape (N + 1, 3), CoM accelerations [m/s^2] applied from each step (the last row 0:
        standing at the goal).
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    tolerance : float
        Residual up to which a step passes [body weights].

    Returns
    -------
    PlanCheck
        Residuals, the worst step and stance, and whether all pass.

    Raises
    ------
    ContactError
        If the array shapes do not match the schedule.

    """
    start = time.perf_counter()
    num_steps = schedule.num_steps
    positions = np.asarray(positions, dtype=float)
    accelerations = np.asarray(accelerations, dtype=float)
    for name, array in (('positions', positions), ('accelerations', accelerations)):
        if array.shape != (num_steps + 1, 3):
            raise ContactError(f'{name} must have shape {(num_steps + 1, 3)}, got '
                               f'{array.shape}')
    weight = mass * float(np.linalg.norm(gravity))  # [N]
    forces = -mass * (np.asarray(gravity, dtype=float) - accelerations)  # contact force [N]
    residuals = np.zeros(num_steps + 1)
    for stance_index, stance in enumerate(schedule.stances):
        steps = np.flatnonzero(schedule.stance_of_step == stance_index)
        if not len(steps):
            continue
        if not len(stance):
            torques = cross_rows(positions[steps], forces[steps])
            residuals[steps] = np.linalg.norm(np.hstack([forces[steps], torques]), axis=1)
            continue
        centroid, scale, span = _conditioned_stance_span(
            tuple(sequence.phases[index].surface for index in stance))
        torques = cross_rows(positions[steps] - centroid, forces[steps]) / scale
        for step, wrench in zip(steps, np.hstack([forces[steps], torques])):
            residuals[step] = nnls(span, wrench)[1]
    residuals /= weight
    worst = int(np.argmax(residuals))
    residuals.setflags(write=False)
    return PlanCheck(residuals, float(residuals[worst]), worst,
                     int(schedule.stance_of_step[worst]), tolerance,
                     time.perf_counter() - start)
