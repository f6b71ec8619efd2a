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
CoM trajectory optimization with CasADi and IPOPT (seed section 2.3, eq. 8-12).

Notation (seed eq. 8-12), one step ``k = 0..N`` every ``dt`` seconds:

- state ``x_k = (p_com_k, v_com_k)`` [m, m/s], input ``u_k`` = CoM acceleration [m/s^2];
- explicit Euler double integrator: ``p_{k+1} = p_k + dt v_k``, ``v_{k+1} = v_k + dt u_k``;
- cost ``dt sum_k u_k^T u_k`` [m^2/s^3];
- ``w_gi(p, u) = (m (g - u), p x m (g - u))`` (eq. 9; eq. 12's ``v_dot x m (g - v_dot)`` is a
  typo for this) about the world origin;
- ``'face'`` formulation: ``U_giwc(stance(k)) w_gi(p_k, u_k) <= 0`` (eq. 11), for
  ``k < N``, and at ``k = N`` with ``u = 0`` (the robot must stand still at the goal);
- ``'contact_wrench'`` formulation: per active contact ``j`` a wrench ``w_kj`` (surface
  frame, at its center) with ``U_surf_j w_kj <= 0`` (closed form, exact for any geometry)
  and ``sum_j A_j w_kj + w_gi(p_k, u_k) = 0``; no double description at all;
- ``'span'`` formulation: per active contact non-negative weights ``lambda_kj`` on its 16
  corner pyramid edges, ``sum_j A_j V_surf_j lambda_kj + w_gi(p_k, u_k) = 0``; no double
  description either;
- height band ``z_floor(k) + low <= p_z <= z_floor(k) + high`` with ``z_floor`` the lowest
  active contact center (eq. 12), start position and velocity, goal position, zero final
  velocity, and optionally ``v_k . axis >= 0``.

Wrench rows are divided by ``m |g|`` (body weight), so constraint values are in units of
body weight. ``face`` keeps ``u`` as variables with its Euler rows; the other two
substitute ``u_k = (v_{k+1} - v_k) / dt`` (see :mod:`giwc_planner.ocp.derivatives`).
Building is separated from solving: :class:`OcpStructure` holds one ``nlpsol``
per problem shape (horizon, row counts, contact slots), whose numbers (face matrices,
surface maps, bounds) are all parameters, so a new sequence with the same shape reuses it.
:mod:`giwc_planner.ocp.data` fills those numbers for one sequence and
:mod:`giwc_planner.ocp.solve` runs IPOPT and reads the answer.
"""

from dataclasses import dataclass, field
import time
from typing import Dict, List, Optional, Tuple

import casadi as ca
import numpy as np

from .derivatives import (add_dynamics_jacobian, add_wrench_jacobian, compute_lagrangian_hessian,
                          compute_wrench_jacobian, DecisionLayout, SparseAssembly)
from ..exceptions import OcpFailed
from ..settings import PlannerSettings

#: Rows of the closed-form face form of one rectangle.
SURFACE_ROWS = 16
#: Generators of one rectangle's span form (4 corners x 4 pyramid edges).
SURFACE_GENERATORS = 16
#: IPOPT options of warm-started solves: keep the given point and multipliers close to
#: where they are instead of pushing them into the interior.
WARM_START_OPTIONS = {
    'ipopt.warm_start_init_point': 'yes', 'ipopt.mu_init': 1e-5,
    'ipopt.warm_start_bound_push': 1e-6, 'ipopt.warm_start_slack_bound_push': 1e-6,
    'ipopt.warm_start_mult_bound_push': 1e-6,
}
#: Decision variables per contact slot and step, by formulation.
CONTACT_VARIABLES = {'face': 0, 'contact_wrench': 6, 'span': SURFACE_GENERATORS}


@dataclass(frozen=True, eq=False)
class Plan:
    """
    A converged CoM trajectory.

    Attributes
    ----------
    times : np.ndarray
        Shape (N + 1,), time of each step from the plan start [s].
    positions : np.ndarray
        Shape (N + 1, 3), CoM position, planning frame [m].
    velocities : np.ndarray
        Shape (N + 1, 3), CoM velocity [m/s].
    accelerations : np.ndarray
        Shape (N + 1, 3), CoM acceleration applied from step k to k + 1 [m/s^2]; the last
        row is 0 (standing at the goal).
    stance_of_step : np.ndarray
        Shape (N + 1,), int, stance index of each step.
    num_contacts : np.ndarray
        Shape (N + 1,), int, active contacts of each step.
    margins : np.ndarray
        Shape (N + 1,), GIWC margin of each step, in body weights (> 0 inside).
    formulation : str
        Constraint formulation used.
    status : str
        ``'ok'``.
    return_status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    cone_time_s, build_time_s, solve_time_s : float
        Wall times of cone construction, problem build (0 when reused) and IPOPT [s].
    max_violation : float
        Largest constraint violation of the returned iterate (scaled units).
    cone_methods : list of str
        How each stance's cone was obtained (face formulation).

    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    stance_of_step: np.ndarray
    num_contacts: np.ndarray
    margins: np.ndarray
    formulation: str
    status: str
    return_status: str
    iterations: int
    cone_time_s: float
    build_time_s: float
    solve_time_s: float
    max_violation: float
    cone_methods: List[str] = field(default_factory=list)
    solution: Dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    @property
    def min_margin(self) -> float:
        """Return the smallest per-step GIWC margin [body weights]."""
        return float(np.min(self.margins))

    @property
    def num_steps(self) -> int:
        """Return ``N``."""
        return len(self.times) - 1


def _blocks_parameter(name: str, block_rows: np.ndarray, num_row_blocks: int, rows,
                      cols: int, block_cols: Optional[np.ndarray] = None,
                      num_col_blocks: Optional[int] = None):
    """
    Return a sparse MX of dense blocks and the symbol of its nonzeros.

    Block ``b`` (``rows[b] x cols``, or ``rows x cols`` for an int) sits in block row
    ``block_rows[b]`` and block column ``block_cols[b]`` (default ``b``; increasing); block
    rows are stacked in order. In CasADi's column-major nonzero order every column belongs
    to one block, so the nonzeros are block by block, each block column-major
    (``np.ravel(order='F')``).
    """
    block_rows = np.asarray(block_rows, dtype=int)
    block_cols = np.arange(len(block_rows)) if block_cols is None \
        else np.asarray(block_cols, dtype=int)
    num_col_blocks = len(block_rows) if num_col_blocks is None else num_col_blocks
    heights = np.broadcast_to(np.asarray(rows), (num_row_blocks,)).astype(int)
    starts = np.concatenate([[0], np.cumsum(heights)])
    # Every block column-major: for block b, column c of cols, rows 0..h_b - 1.
    block_heights = heights[block_rows]
    per_column = np.repeat(block_heights, cols)  # (sum_b cols,) heights
    first_row = np.repeat(starts[block_rows], cols)
    column = (block_cols[:, None] * cols + np.arange(cols)).ravel()
    offsets = np.concatenate([[0], np.cumsum(per_column)])[:-1]
    within = np.arange(int(per_column.sum())) - np.repeat(offsets, per_column)
    row_index = np.repeat(first_row, per_column) + within
    # Compressed columns directly: the nonzeros above are already in CasADi's order.
    column_heights = np.zeros(num_col_blocks * cols, dtype=int)
    column_heights[column] = per_column
    column_starts = np.concatenate([[0], np.cumsum(column_heights)])
    sparsity = ca.Sparsity(int(starts[-1]), num_col_blocks * cols, column_starts.tolist(),
                           row_index.tolist())
    values = ca.MX.sym(name, sparsity.nnz())
    return ca.MX(sparsity, values), values


def active_slots(slot_counts: Tuple[int, ...], slots: int) -> np.ndarray:
    """Return the indices ``slots k + j`` of the slots in contact (``j < slot_counts[k]``)."""
    return np.array([slots * k + j for k, count in enumerate(slot_counts)
                     for j in range(min(count, slots))], dtype=int)


def _block_diagonal_parameter(name: str, blocks: int, rows, cols: int):
    """Return a block-diagonal MX of dense ``rows x cols`` blocks (rows: int or per block)."""
    return _blocks_parameter(name, np.arange(blocks), blocks, rows, cols)


def _block_parameter(name: str, steps: int, slots: int, cols: int):
    """
    Return a sparse MX mapping per-slot contact variables to per-step wrenches.

    Shape ``(6 steps, cols slots steps)``: block ``(k, slots k + j)`` is the dense
    ``6 x cols`` map of slot ``j`` at step ``k``.
    """
    return _blocks_parameter(name, np.repeat(np.arange(steps), slots), steps, 6, cols)


def compute_ipopt_options(settings: PlannerSettings) -> Dict:
    """Return the IPOPT options of cold solves (warm solves add WARM_START_OPTIONS)."""
    options = {
        'print_level': 0, 'max_iter': settings.max_iter, 'tol': settings.tol,
        'max_wall_time': settings.max_wall_time, 'linear_solver': settings.linear_solver,
        'mu_strategy': settings.mu_strategy, 'mu_init': settings.mu_init,
        'min_refinement_steps': settings.min_refinement_steps,
        'alpha_for_y': settings.alpha_for_y,
    }
    if settings.linear_solver == 'mumps':
        options.update(mumps_pivot_order=settings.mumps_pivot_order,
                       mumps_scaling=settings.mumps_scaling,
                       mumps_permuting_scaling=settings.mumps_permuting_scaling)
    return options


def _create_solver(name: str, nlp: Dict, options: Dict):
    """Create the IPOPT solver; bad options (an unknown linear solver) become OcpFailed."""
    try:
        return ca.nlpsol(name, 'ipopt', nlp, options)
    except RuntimeError as err:
        raise OcpFailed(f'cannot create the IPOPT solver (check the solver options): '
                        f'{str(err).strip().splitlines()[-1]}', 'solver_error') from err


class OcpStructure:
    """
    One CasADi/IPOPT problem for a fixed shape, reusable across sequences.

    Parameters
    ----------
    num_steps : int
        Horizon ``N``.
    formulation : str
        ``'face'``, ``'contact_wrench'`` or ``'span'``.
    width : int
        Contact slots per step (per-contact formulations); 0 for ``'face'``.
    velocity_axis : bool
        Whether ``v . axis >= 0`` rows exist.
    settings : PlannerSettings
        Solver options (iterations, time limit, tolerance, linear solver).
    face_rows : tuple of int, optional
        GIWC face rows of each step (``'face'``): exactly the stance's rows, no padding (a
        padded row with infinite bounds still costs IPOPT as much as a real one).
    slot_counts : tuple of int, optional
        Contacts in each step (``'contact_wrench'``): cone rows exist only for those.

    """

    def __init__(self, num_steps: int, formulation: str, width: int, velocity_axis: bool,
                 settings: PlannerSettings, face_rows: Optional[Tuple[int, ...]] = None,
                 slot_counts: Optional[Tuple[int, ...]] = None):
        start = time.perf_counter()
        self.num_steps = num_steps
        self.formulation = formulation
        self.width = width
        self.face_rows = tuple(face_rows) if face_rows is not None else ()
        self.slot_counts = tuple(slot_counts) if slot_counts is not None \
            else (width,) * (num_steps + 1)
        self.velocity_axis = velocity_axis
        n = num_steps
        slots = 0 if formulation == 'face' else width
        per_slot = CONTACT_VARIABLES[formulation]
        # Decision vector: p (3, N+1), v (3, N+1), u (3, N) for 'face' only, then the
        # contact variables (generator weights or per-contact wrenches). Elsewhere the
        # acceleration u_k = (v_{k+1} - v_k) / dt is substituted (see ocp_derivatives).
        # Every cone row is linear in the gravito-inertial wrench w_k = (f_k, p_k x f_k),
        # with its coefficients in one sparse parameter matrix.
        layout = DecisionLayout(n, per_slot * slots * (n + 1), formulation == 'face')
        self.layout = layout
        x = ca.MX.sym('x', layout.size)
        parts = ca.vertsplit(x, list(layout.offsets) + [layout.size])
        contact_start = layout.offsets[3]
        positions = ca.reshape(parts[0], 3, n + 1)  # [m]
        velocities = ca.reshape(parts[1], 3, n + 1)  # [m/s]
        gravity_unit = ca.MX.sym('g_hat', 3)  # g / |g| [-]
        axis = ca.MX.sym('axis', 3)
        dt = ca.MX.sym('dt', 1)  # [s]
        inverse_gravity = ca.MX.sym('inv_g', 1)  # 1 / |g| [s^2/m]
        parameters = [gravity_unit, axis, dt, inverse_gravity]
        constraints = [
            ca.vec(positions[:, 1:] - positions[:, :-1] - dt * velocities[:, :-1]),
        ]
        if layout.explicit_acceleration:
            accelerations = ca.reshape(parts[2], 3, n)  # [m/s^2]
            constraints.append(
                ca.vec(velocities[:, 1:] - velocities[:, :-1] - dt * accelerations))
        else:
            accelerations = (velocities[:, 1:] - velocities[:, :-1]) / dt
        # Gravito-inertial wrench in body weights: f = (g - u) / |g|, tau = p x f; u_N = 0.
        forces = ca.repmat(gravity_unit, 1, n + 1) - ca.horzcat(
            accelerations * inverse_gravity, ca.MX.zeros(3, 1))
        wrenches = ca.vec(ca.vertcat(forces, ca.cross(positions, forces)))  # (6 (N + 1),)
        # The Jacobian, written out (ocp_derivatives). In the state columns every nonzero is
        # a weighted entry of a few vectors (1, dt, forces, scaled positions): one gather,
        # much cheaper to build and evaluate than differentiating the graph. The contact
        # columns are the parameter matrices themselves (V, or A over U).
        assembly = SparseAssembly()  # state columns of all rows but face and axis rows
        contact_blocks = []
        add_dynamics_jacobian(assembly, layout, dt)
        balance_row = layout.num_dynamics_rows
        steps = np.arange(n + 1)
        # Constraint families with the step of each of their rows.
        self.families = [('dynamics', np.tile(np.repeat(steps[:-1], 3),
                                              layout.num_dynamics_rows // (3 * n)))]
        # Rows that see w_k through a matrix (face), not directly (balance rows); see below.
        wrench_rows = None
        face_jacobian = None
        if formulation == 'face':
            faces, values = _block_diagonal_parameter('U', n + 1, np.array(self.face_rows), 6)
            parameters.append(values)
            constraints.append(ca.mtimes(faces, wrenches))
            face_jacobian = ca.mtimes(faces, compute_wrench_jacobian(
                layout, positions, forces, inverse_gravity, dt))
            wrench_rows = faces
            self.families.append(('giwc', np.repeat(steps, self.face_rows)))
        elif formulation == 'span':
            spans, span_values = _block_parameter('V', n + 1, slots, per_slot)
            parameters.append(span_values)
            constraints.append(wrenches + ca.mtimes(spans, parts[3]))
            add_wrench_jacobian(assembly, layout, positions, forces, inverse_gravity, dt,
                                balance_row)
            contact_blocks = [spans]
            self.families.append(('balance', np.repeat(steps, 6)))
        else:
            maps, map_values = _block_parameter('A', n + 1, slots, 6)
            # Cone rows only for the slots in contact (a fixed-at-zero slot's rows would
            # still cost IPOPT): block b is active pair b, in step-then-slot order.
            active = active_slots(self.slot_counts, slots)
            faces, face_values = _blocks_parameter(
                'U', np.arange(len(active)), len(active), SURFACE_ROWS, 6, active,
                slots * (n + 1))
            parameters += [map_values, face_values]
            contact = parts[3]  # body weights, surface frames, step by step then slot
            constraints += [wrenches + ca.mtimes(maps, contact), ca.mtimes(faces, contact)]
            add_wrench_jacobian(assembly, layout, positions, forces, inverse_gravity, dt,
                                balance_row)
            contact_blocks = [maps, faces]
            self.families += [('balance', np.repeat(steps, 6)),
                              ('giwc', np.repeat(active // slots, SURFACE_ROWS))]
        assembled_rows = sum(block.shape[0] for block in constraints) \
            - (0 if face_jacobian is None else face_jacobian.shape[0])
        jacobian = [assembly.build((assembled_rows, contact_start))]
        if contact_blocks:
            jacobian[0] = ca.horzcat(jacobian[0], ca.vertcat(
                ca.MX(layout.num_dynamics_rows, layout.size - contact_start), *contact_blocks))
        if face_jacobian is not None:
            jacobian.append(face_jacobian)  # face has no contact columns
        if velocity_axis:
            axis_rows = ca.mtimes(axis.T, velocities).T
            constraints.append(axis_rows)
            jacobian.append(ca.jacobian(axis_rows, x))
            self.families.append(('velocity_axis', steps))
        g = ca.vertcat(*constraints)
        p = ca.vertcat(*parameters)
        cost = ca.sumsqr(accelerations) * dt  # [m^2/s^3]
        self._nlp = {'x': x, 'p': p, 'f': cost, 'g': g}
        # The Lagrangian's Hessian, written out too: the cost's part plus the torque part of
        # the wrench-space multipliers (d rows / d w)^T lambda times d2 (p x f) / dp du. The
        # rows right after the dynamics are the face rows (U w) or the balance rows (w + ...).
        objective_weight = ca.MX.sym('lam_f')
        multipliers = ca.MX.sym('lam_g', g.shape[0])
        after_dynamics = multipliers[layout.num_dynamics_rows:]
        wrench_weights = after_dynamics[:6 * (n + 1)] if wrench_rows is None else \
            ca.mtimes(wrench_rows.T, after_dynamics[:wrench_rows.shape[0]])
        torque_index = (6 * steps[:, None] + 3 + np.arange(3)).ravel().tolist()
        hessian = compute_lagrangian_hessian(layout, wrench_weights[torque_index],
                                             objective_weight, dt, inverse_gravity)
        derivatives = {
            'grad_f': ca.Function('nlp_grad_f', [x, p], [cost, ca.gradient(cost, x)],
                                  ['x', 'p'], ['f', 'grad_f_x']),
            'jac_g': ca.Function('nlp_jac_g', [x, p], [g, ca.vertcat(*jacobian)], ['x', 'p'],
                                 ['g', 'jac_g_x']),
            'hess_lag': ca.Function('nlp_hess_l', [x, p, objective_weight, multipliers],
                                    [hessian],
                                    ['x', 'p', 'lam_f', 'lam_g'], ['triu_hess_gamma_x_x']),
        }
        self._options = {**derivatives, 'print_time': False, 'ipopt.sb': 'yes',
                         **{f'ipopt.{key}': value
                            for key, value in compute_ipopt_options(settings).items()}}
        self.solver = _create_solver('com_ocp', self._nlp, self._options)
        self._warm_solver = None
        self.num_x = x.shape[0]
        self.num_g = g.shape[0]
        self.build_time_s = time.perf_counter() - start

    @property
    def warm_solver(self):
        """Return the IPOPT instance that starts from given primal and dual values (lazy)."""
        if self._warm_solver is None:
            options = dict(self._options, **WARM_START_OPTIONS)
            self._warm_solver = _create_solver('com_ocp_warm', self._nlp, options)
        return self._warm_solver

    def key(self) -> Tuple:
        """Return the shape key under which this structure is cached."""
        return (self.num_steps, self.formulation, self.width, self.face_rows,
                self.slot_counts, self.velocity_axis)
