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
iff ``w = sum_k lambda_k (g_k, r_k x g_k)`` for some ``lambda >= 0``. Every question is
answered with one linear program solved by ``scipy.optimize.linprog(method='highs')``.

Conventions: world z up, gravity e.g. ``(0, 0, -9.81)`` m/s^2. For a CoM at ``p`` with
acceleration ``a`` the gravito-inertial wrench is ``w_gi = (m (g - a), p x m (g - a))`` and
the contact wrench that must be realized is ``w_c = -w_gi``.
"""

from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import linprog

from ..exceptions import ConeError, ContactError
from ..geometry.contact import compute_skew, ContactSurface
from ..geometry.schedule import ContactSequence, stance_surfaces, StanceSchedule

#: A residual at or below this value means "realizable" (see
#: :func:`compute_realizability_residual` for its scale).
REALIZABILITY_TOLERANCE = 1e-6

#: Default CoM height bounds [m] above the lowest active contact center (seed eq. 12).
DEFAULT_HEIGHT_BOUNDS = (0.4, 0.7)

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
    points, generators = [], []
    for surface in surfaces:
        mu = surface.pyramid_mu
        local = np.column_stack([mu * _PYRAMID_SIGNS, np.ones(4)])
        world = local @ surface.rotation.T
        for vertex in surface.vertices_in_world():
            points.append(np.repeat(vertex[None, :], 4, axis=0))
            generators.append(world)
    if not points:
        return np.zeros((0, 3)), np.zeros((0, 3))
    return np.vstack(points), np.vstack(generators)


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


def _solve_static_com(surfaces: Sequence[ContactSurface], mass: float,
                      gravity: Sequence[float], z_min: float, z_max: float,
                      xy_box: Optional[Sequence[float]],
                      target: Optional[Sequence[float]]) -> Optional[np.ndarray]:
    if not z_min <= z_max:
        return None
    span = compute_wrench_generators(surfaces)
    num_generators = span.shape[1]
    weight = mass * np.asarray(gravity, dtype=float)
    # Static contact wrench: w_c = (-m g, -p x m g) = (-m g, S(m g) p), linear in p.
    a_position = np.vstack([np.zeros((3, 3)), compute_skew(weight)])
    b_eq = np.concatenate([-weight, np.zeros(3)])
    bounds = [(None, None), (None, None), (float(z_min), float(z_max))]
    if xy_box is not None:
        x_min, x_max, y_min, y_max = (float(v) for v in xy_box)
        bounds[0], bounds[1] = (x_min, x_max), (y_min, y_max)
    bounds += [(0.0, None)] * num_generators
    # Variables (p (3), lambda (K)[, d+ (3), d- (3)]): span lambda - A_p p = b.
    a_eq = np.hstack([-a_position, span])
    cost = np.zeros(3 + num_generators)
    if target is not None:
        # p - d+ + d- = target, min sum(d+ + d-): the L1 distance to the target.
        target = np.asarray(target, dtype=float).reshape(3)
        a_eq = np.vstack([np.hstack([a_eq, np.zeros((6, 6))]),
                          np.hstack([np.eye(3), np.zeros((3, num_generators)),
                                     -np.eye(3), np.eye(3)])])
        b_eq = np.concatenate([b_eq, target])
        bounds += [(0.0, None)] * 6
        cost = np.concatenate([cost, np.ones(6)])
    result = linprog(cost, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method='highs')
    if result.status == 2:
        return None
    if result.status != 0:
        raise ConeError(f'static CoM LP failed: {result.message}')
    return np.array(result.x[:3])


def find_static_com(surfaces: Sequence[ContactSurface], mass: float,
                    gravity: Sequence[float], z_min: float, z_max: float,
                    xy_box: Optional[Sequence[float]] = None) -> Optional[np.ndarray]:
    """
    Find a CoM position where the stance holds the robot at rest (a = 0).

    One LP over ``(p, lambda)``: the static contact wrench ``(-m g, -p x m g)`` is linear
    in ``p``, so ``sum_k lambda_k (g_k, r_k x g_k) = (-m g, -p x m g)``, ``lambda >= 0``,
    ``z_min <= p_z <= z_max`` (and ``p_xy`` in ``xy_box``) is a linear feasibility problem.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    z_min : float
        Lowest allowed CoM height [m].
    z_max : float
        Highest allowed CoM height [m].
    xy_box : Sequence[float], optional
        ``(x_min, x_max, y_min, y_max)`` [m] bounding the CoM horizontally.

    Returns
    -------
    np.ndarray or None
        Shape (3,), a statically feasible CoM [m], or None if none exists.

    Raises
    ------
    ConeError
        If the LP solver fails for another reason than infeasibility.

    """
    return _solve_static_com(surfaces, mass, gravity, z_min, z_max, xy_box, None)


def find_static_com_near(surfaces: Sequence[ContactSurface], mass: float,
                         gravity: Sequence[float], z_min: float, z_max: float,
                         target: Sequence[float],
                         xy_box: Optional[Sequence[float]] = None) -> Optional[np.ndarray]:
    """
    Find the statically feasible CoM closest to a target in the L1 norm.

    Same LP as :func:`find_static_com` with the objective ``||p - target||_1``.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    z_min : float
        Lowest allowed CoM height [m].
    z_max : float
        Highest allowed CoM height [m].
    target : Sequence[float]
        Shape (3,), preferred CoM position [m].
    xy_box : Sequence[float], optional
        ``(x_min, x_max, y_min, y_max)`` [m] bounding the CoM horizontally.

    Returns
    -------
    np.ndarray or None
        Shape (3,), the closest statically feasible CoM [m], or None if none exists.

    Raises
    ------
    ConeError
        If the LP solver fails for another reason than infeasibility.

    """
    return _solve_static_com(surfaces, mass, gravity, z_min, z_max, xy_box, target)


def compute_height_band(surfaces: Sequence[ContactSurface],
                        bounds: Sequence[float] = DEFAULT_HEIGHT_BOUNDS
                        ) -> Tuple[float, float]:
    """
    Return the CoM height band of a stance (seed eq. 12).

    ``z_floor`` is the lowest center z of the active contacts; the band is
    ``(z_floor + bounds[0], z_floor + bounds[1])``.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts, at least one.
    bounds : Sequence[float]
        ``(lower, upper)`` offsets [m] above ``z_floor``.

    Returns
    -------
    tuple of float
        ``(z_min, z_max)`` [m].

    Raises
    ------
    ContactError
        If there is no surface.

    """
    if not surfaces:
        raise ContactError('height band of an empty stance is undefined')
    z_floor = min(float(surface.center[2]) for surface in surfaces)
    return z_floor + float(bounds[0]), z_floor + float(bounds[1])
