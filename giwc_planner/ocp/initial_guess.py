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

r"""
Initial guess of the CoM problem: the same problem without its contact constraints.

Dropping the GIWC rows leaves a convex QP, one per axis: minimize ``sum_k |u_k|^2 dt``
under the explicit Euler double integrator, the start position and velocity, the goal
position, zero final velocity and (on ``z``) the height band. Written in positions,

.. math::

    u_k = (p_{k+2} - 2 p_{k+1} + p_k) / dt^2 \quad (k \le N - 2), \qquad
    u_{N-1} = -(p_N - p_{N-1}) / dt^2 \quad (v_N = 0),

with ``p_0`` (start), ``p_1 = p_0 + dt v_0`` and ``p_N`` (goal) fixed, it is a least-squares
problem in ``p_2 .. p_{N-1}``: ``x`` and ``y`` in closed form, ``z`` under bounds by a primal
active-set method on its pentadiagonal normal equations. Velocities and accelerations are
differences of the positions, so the guess satisfies the Euler rows and every boundary
condition exactly (for N >= 2; with a single step ``p_1`` is the goal and ``v_0`` follows).

Its cost bounds the problem's from below, and where the height band rather than the
contacts shapes the motion (the seed's box jump) the guess is close to the optimum: IPOPT
then mostly has the contact rows left to satisfy. The optional ``v . axis >= 0`` rows are
not part of the guess. The contact variables are fitted afterwards, step by step, by the
formulation (:meth:`~giwc_planner.ocp.formulations.Formulation.fill_contact_guess`).
"""

from typing import Tuple

import numpy as np
from scipy.linalg import solveh_banded
from scipy.linalg.lapack import dpbsv

from .derivatives import DecisionLayout
from ..geometry.schedule import StanceSchedule
from ..settings import PlannerSettings

#: Iterations of the active-set method allowed per variable (each iteration activates one
#: bound or releases some; random stepped floors over 600 steps need about 1.5 per
#: variable), plus :data:`EXTRA_ACTIVE_SET_ITERATIONS`. An unfinished run still gives a
#: feasible guess, but not the minimum.
ACTIVE_SET_ITERATIONS_PER_VARIABLE = 4
EXTRA_ACTIVE_SET_ITERATIONS = 50
#: A multiplier of the wrong sign smaller than this (gradient units; second differences
#: give ``Q`` entries 1, -4, 6) counts as zero, so rounding cannot release a bound forever.
MULTIPLIER_TOLERANCE = 1e-10
#: An unconstrained minimum this far [m] outside a bound is taken as within it (and
#: clipped): rounding of the solve, whose condition number grows like N^4.
FEASIBILITY_TOLERANCE = 1e-9
#: Bandwidth of the normal equations of second differences.
BANDWIDTH = 2


def _difference_matrix(num_steps: int) -> np.ndarray:
    """
    Return ``R``, shape (N, N + 1): row ``k`` of ``R p`` is ``u_k dt^2`` (see module doc).

    Entries are 0 and +-1, +-2, so the normal equations are well scaled for any ``dt``.
    """
    n = num_steps
    rows = np.zeros((n, n + 1))
    k = np.arange(n - 1)
    rows[k, k], rows[k, k + 1], rows[k, k + 2] = 1.0, -2.0, 1.0
    rows[n - 1, n - 1], rows[n - 1, n] = 1.0, -1.0
    return rows


def compute_normal_bands(rows: np.ndarray) -> np.ndarray:
    """
    Return ``A^T A`` in upper banded storage (``scipy.linalg.solveh_banded``).

    Parameters
    ----------
    rows : np.ndarray
        Shape (k, m), ``A``, whose normal matrix has bandwidth :data:`BANDWIDTH` (columns
        more than 2 apart share no row).

    Returns
    -------
    np.ndarray
        Shape (3, m): entry ``[2 - d, j]`` is ``(A^T A)[j - d, j]``.

    """
    size = rows.shape[1]
    bands = np.zeros((BANDWIDTH + 1, size))
    for offset in range(min(BANDWIDTH, size - 1) + 1):
        bands[BANDWIDTH - offset, offset:] = np.einsum('ki,ki->i', rows[:, :size - offset],
                                                       rows[:, offset:])
    return bands


def _multiply_banded(bands: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Return ``Q z`` for ``Q`` in upper banded storage."""
    product = bands[BANDWIDTH] * z
    for offset in range(1, min(BANDWIDTH, len(z) - 1) + 1):
        band = bands[BANDWIDTH - offset, offset:]
        product[:-offset] += band * z[offset:]
        product[offset:] += band * z[:-offset]
    return product


def _sub_bands(bands: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Return ``Q[index][:, index]`` (index increasing) in upper banded storage."""
    sub = np.zeros((BANDWIDTH + 1, len(index)))
    sub[BANDWIDTH] = bands[BANDWIDTH, index]
    for offset in range(1, min(BANDWIDTH, len(index) - 1) + 1):
        gap = index[offset:] - index[:-offset]  # >= offset
        near = gap <= BANDWIDTH
        sub[BANDWIDTH - offset, offset:][near] = bands[BANDWIDTH - gap[near],
                                                       index[offset:][near]]
    return sub


def _solve_free(bands: np.ndarray, rhs: np.ndarray, z: np.ndarray,
                free: np.ndarray) -> np.ndarray:
    """Return ``z`` with its free entries solving their rows of ``Q z = q`` (others kept)."""
    z = z.copy()
    index = np.flatnonzero(free)
    if len(index):
        z[index] = 0.0
        right = (rhs - _multiply_banded(bands, z))[index]
        # LAPACK's banded Cholesky directly: solveh_banded's checks cost 4x the solve here.
        _, z[index], info = dpbsv(_sub_bands(bands, index), right)
        if info != 0:  # a principal submatrix of a positive definite Q is positive definite
            raise np.linalg.LinAlgError(f'banded Cholesky failed (LAPACK info {info})')
    return z


def solve_bounded_least_squares(rows: np.ndarray, target: np.ndarray, lower: np.ndarray,
                                upper: np.ndarray) -> Tuple[np.ndarray, bool]:
    """
    Minimize ``|A z - b|^2`` subject to ``lower <= z <= upper``, for a banded ``A^T A``.

    A primal active-set method (Nocedal and Wright, Numerical Optimization, section 16.5)
    on ``Q = A^T A``, ``q = A^T b``. If the unconstrained minimum is within the bounds (up
    to :data:`FEASIBILITY_TOLERANCE`), it is the answer. Otherwise the method starts from
    the middle of the bounds (or the unconstrained minimum clipped into a one-sided bound)
    with no bound active: starting from the clipped minimum with the clipped entries
    active takes 2 to 6 times more iterations on the scenarios' height bands. Each
    iteration solves the free rows of ``Q z = q`` with the active entries at their bounds
    and steps toward that point up to the first bound in the way, which becomes active;
    at the point itself, it releases every active bound whose multiplier has the wrong
    sign (the gradient ``Q z - q`` pulling the variable into the box). When there is none,
    the point is a KKT point, hence the minimum (``Q`` is positive definite). Every
    iterate is within the bounds.

    Parameters
    ----------
    rows : np.ndarray
        Shape (k, m), ``A``, of full column rank; columns more than 2 apart share no row.
    target : np.ndarray
        Shape (k,), ``b``.
    lower, upper : np.ndarray
        Shape (m,), bounds (``-inf`` / ``inf`` allowed), ``lower <= upper``.

    Returns
    -------
    tuple
        ``z`` (shape (m,), within the bounds) and whether the method converged within
        :data:`ACTIVE_SET_ITERATIONS_PER_VARIABLE` ``m +``
        :data:`EXTRA_ACTIVE_SET_ITERATIONS` iterations (if not, ``z`` is its last, feasible,
        iterate).

    """
    bands = compute_normal_bands(rows)
    rhs = rows.T @ target
    minimum = solveh_banded(bands, rhs, check_finite=False)
    if np.all(minimum >= lower - FEASIBILITY_TOLERANCE) \
            and np.all(minimum <= upper + FEASIBILITY_TOLERANCE):
        return np.clip(minimum, lower, upper), True
    finite = np.isfinite(lower) & np.isfinite(upper)
    z = np.clip(minimum, lower, upper)
    z[finite] = 0.5 * (lower[finite] + upper[finite])
    at_upper = np.zeros(len(z), dtype=bool)
    at_lower = np.zeros(len(z), dtype=bool)
    limit = ACTIVE_SET_ITERATIONS_PER_VARIABLE * len(z) + EXTRA_ACTIVE_SET_ITERATIONS
    for _ in range(limit):
        free = ~(at_upper | at_lower)
        step = _solve_free(bands, rhs, z, free) - z
        with np.errstate(divide='ignore', invalid='ignore'):
            room = np.where(step > 0.0, (upper - z) / step,
                            np.where(step < 0.0, (lower - z) / step, np.inf))
        room[~free] = np.inf
        blocking = int(np.argmin(room))
        if room[blocking] < 1.0:
            z = np.clip(z + max(room[blocking], 0.0) * step, lower, upper)
            if step[blocking] > 0.0:
                z[blocking], at_upper[blocking] = upper[blocking], True
            else:
                z[blocking], at_lower[blocking] = lower[blocking], True
            continue
        z = z + step
        gradient = _multiply_banded(bands, z) - rhs
        wrong_sign = np.where(at_upper, gradient, np.where(at_lower, -gradient, 0.0))
        release = wrong_sign > MULTIPLIER_TOLERANCE
        if not release.any():
            return np.clip(z, lower, upper), True
        at_upper &= ~release
        at_lower &= ~release
    return np.clip(z, lower, upper), False


def compute_min_acceleration_path(start: np.ndarray, start_velocity: np.ndarray,
                                  goal: np.ndarray, dt: float, lower: np.ndarray,
                                  upper: np.ndarray
                                  ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the minimum-acceleration Euler path from start to goal under a height band.

    Parameters
    ----------
    start, start_velocity, goal : np.ndarray
        Shape (3,), ``p_0`` [m], ``v_0`` [m/s] and ``p_N`` [m].
    dt : float
        Euler step [s].
    lower, upper : np.ndarray
        Shape (N + 1,), bounds on ``p_z`` per step [m] (``nan`` means unbounded); they
        bind ``p_2 .. p_{N-1}`` only (the others are fixed by the boundary conditions).

    Returns
    -------
    tuple of np.ndarray
        Positions (N + 1, 3) [m], velocities (N + 1, 3) [m/s] with ``v_N = 0``, and
        accelerations (N, 3) [m/s^2], consistent with the Euler steps. The minimum, unless
        the active-set method ran out of iterations (not seen up to N = 600, where it
        needs about 1.5 per step): then its last iterate, in the band but not optimal.

    """
    n = len(lower) - 1
    positions = np.zeros((n + 1, 3))
    positions[0] = start
    positions[min(1, n)] = np.asarray(start) + dt * np.asarray(start_velocity)
    positions[n] = goal
    if n >= 3:
        rows = _difference_matrix(n)
        free, fixed = np.arange(2, n), np.array([0, 1, n])
        rows_free = rows[:, free]
        target = -rows[:, fixed] @ positions[fixed]  # (n, 3)
        positions[free, :2] = solveh_banded(compute_normal_bands(rows_free),
                                            rows_free.T @ target[:, :2], check_finite=False)
        low = np.where(np.isnan(lower[free]), -np.inf, lower[free])
        high = np.where(np.isnan(upper[free]), np.inf, upper[free])
        positions[free, 2], _ = solve_bounded_least_squares(rows_free, target[:, 2], low, high)
    velocities = np.zeros((n + 1, 3))
    velocities[:n] = np.diff(positions, axis=0) / dt
    accelerations = np.diff(velocities, axis=0) / dt
    return positions, velocities, accelerations


def compute_initial_guess(layout: DecisionLayout, size: int, schedule: StanceSchedule,
                          settings: PlannerSettings, start: np.ndarray,
                          start_velocity: np.ndarray, goal: np.ndarray,
                          floors: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the initial guess of the states (contact variables 0) and its forces.

    Parameters
    ----------
    layout : DecisionLayout
        The problem's decision vector.
    size : int
        Its length.
    schedule : StanceSchedule
        Stances per step.
    settings : PlannerSettings
        ``dt``, gravity and the height band.
    start, start_velocity, goal : np.ndarray
        Shape (3,), boundary conditions [m], [m/s], [m].
    floors : np.ndarray
        Shape (N + 1,), ``z_floor`` per step [m].

    Returns
    -------
    tuple of np.ndarray
        ``x0`` (the decision vector) and ``f = (g - u) / |g|`` per step, shape (N + 1, 3)
        [body weights], with ``u_N = 0``.

    """
    n = schedule.num_steps
    low, high = settings.height_bounds
    positions, velocities, accelerations = compute_min_acceleration_path(
        start, start_velocity, goal, settings.dt, floors + low, floors + high)
    gravity = np.array(settings.gravity)
    forces = (gravity - np.vstack([accelerations, np.zeros((1, 3))])) / settings.gravity_norm
    x0 = np.zeros(size)
    num_state = 3 * (n + 1)
    x0[:num_state] = positions.ravel()
    x0[num_state:2 * num_state] = velocities.ravel()
    if layout.explicit_acceleration:
        x0[2 * num_state:2 * num_state + 3 * n] = accelerations.ravel()
    return x0, forces
