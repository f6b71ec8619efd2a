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
  typo for this) about the world origin, in body weights here: ``w_k = (f_k, p_k x f_k)``
  with ``f_k = (g - u_k) / |g|``, ``u_N = 0`` (the robot stands still at the goal);
- the contact constraint of every step, written by a formulation
  (:mod:`giwc_planner.ocp.formulations`: face rows, span weights, contact wrenches or the
  hybrid default);
- height band ``z_floor(k) + low <= p_z <= z_floor(k) + high`` with ``z_floor`` the lowest
  active contact center (eq. 12), start position and velocity, goal position, zero final
  velocity, and optionally ``v_k . axis >= 0``.

Building is separated from solving: :class:`OcpStructure` holds one ``nlpsol`` per problem
shape (horizon, formulation and its :class:`~giwc_planner.ocp.formulations.Shape`), whose
numbers (face matrices, surface maps, bounds) are all parameters, so a new sequence with the
same shape reuses it. :mod:`giwc_planner.ocp.data` fills those numbers for one sequence and
:mod:`giwc_planner.ocp.solve` runs IPOPT and reads the answer.
"""

import time
from typing import Dict, Tuple

import casadi as ca
import numpy as np

from .derivatives import (add_dynamics_jacobian, compute_lagrangian_hessian, DecisionLayout,
                          SparseAssembly)
from .formulations import Formulation, Shape, Symbols
from ..exceptions import OcpFailed
from ..settings import PlannerSettings

#: IPOPT options of warm-started solves: keep the given point and multipliers close to
#: where they are instead of pushing them into the interior.
WARM_START_OPTIONS = {
    'ipopt.warm_start_init_point': 'yes', 'ipopt.mu_init': 1e-5,
    'ipopt.warm_start_bound_push': 1e-6, 'ipopt.warm_start_slack_bound_push': 1e-6,
    'ipopt.warm_start_mult_bound_push': 1e-6,
}


def compute_ipopt_options(settings: PlannerSettings) -> Dict:
    """Return the IPOPT options of cold solves (warm solves add WARM_START_OPTIONS)."""
    options = {
        'print_level': 0, 'max_iter': settings.max_iter, 'tol': settings.tol,
        'max_wall_time': settings.max_wall_time, 'linear_solver': settings.linear_solver,
        'mu_strategy': settings.mu_strategy, 'mu_init': settings.mu_init,
        'min_refinement_steps': settings.min_refinement_steps,
        'alpha_for_y': settings.alpha_for_y,
        'expect_infeasible_problem': 'yes' if settings.expect_infeasible_problem else 'no',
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
    formulation : Formulation
        How the contact constraint is written.
    shape : Shape
        The formulation's structure-fixing numbers (contact slots, rows per step).
    velocity_axis : bool
        Whether ``v . axis >= 0`` rows exist.
    settings : PlannerSettings
        Solver options (iterations, time limit, tolerance, linear solver).

    """

    def __init__(self, num_steps: int, formulation: Formulation, shape: Shape,
                 velocity_axis: bool, settings: PlannerSettings):
        start = time.perf_counter()
        self.num_steps = num_steps
        self.formulation = formulation
        self.shape = shape
        self.velocity_axis = velocity_axis
        n = num_steps
        # Decision vector: p (3, N+1), v (3, N+1), u (3, N) if the formulation keeps it
        # explicit, then the contact variables. Elsewhere the acceleration
        # u_k = (v_{k+1} - v_k) / dt is substituted (see derivatives). Every cone row is
        # linear in the gravito-inertial wrench w_k = (f_k, p_k x f_k), with its
        # coefficients in sparse parameter matrices.
        layout = DecisionLayout(n, formulation.num_contact_variables(shape, n),
                                formulation.explicit_acceleration)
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
        # The Jacobian, written out (derivatives). In the state columns every nonzero is a
        # weighted entry of a few vectors (1, dt, forces, scaled positions): one gather,
        # much cheaper to build and evaluate than differentiating the graph. The contact
        # columns are the parameter matrices themselves.
        assembly = SparseAssembly()
        add_dynamics_jacobian(assembly, layout, dt)
        steps = np.arange(n + 1)
        rows = formulation.build_rows(
            Symbols(layout, parts[3], positions, forces, wrenches, inverse_gravity, dt,
                    assembly, layout.num_dynamics_rows), shape)
        parameters += rows.parameters
        constraints += rows.constraints
        # Constraint families with the step of each of their rows.
        self.families = [('dynamics', np.tile(np.repeat(steps[:-1], 3),
                                              layout.num_dynamics_rows // (3 * n)))]
        self.families += rows.families
        jacobian = [assembly.build((layout.num_dynamics_rows + rows.assembled_rows,
                                    contact_start))]
        if rows.contact_columns:
            jacobian[0] = ca.horzcat(jacobian[0], ca.vertcat(
                ca.MX(layout.num_dynamics_rows, layout.size - contact_start),
                *rows.contact_columns))
        if rows.other_jacobian is not None:
            jacobian.append(rows.other_jacobian)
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
        # the wrench-space multipliers (d rows / d w)^T lambda times d2 (p x f) / dp du,
        # which the formulation maps from its rows' multipliers.
        objective_weight = ca.MX.sym('lam_f')
        multipliers = ca.MX.sym('lam_g', g.shape[0])
        hessian = compute_lagrangian_hessian(
            layout, rows.torque_weights(multipliers[layout.num_dynamics_rows:]),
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
        self._solvers: Dict[str, ca.Function] = {}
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

    def get_solver(self, name: str, options: Dict) -> ca.Function:
        """
        Return an IPOPT instance of this problem with ``options`` over the cold ones.

        Created on first use and kept under ``name`` (for example the re-planner's warm
        starts, :mod:`giwc_planner.online`); ``options`` are CasADi ``nlpsol`` options
        (``'ipopt.<name>'`` for IPOPT's).
        """
        solver = self._solvers.get(name)
        if solver is None:
            solver = _create_solver(f'com_ocp_{name}', self._nlp, dict(self._options, **options))
            self._solvers[name] = solver
        return solver

    def key(self) -> Tuple:
        """Return the shape key under which this structure is cached."""
        return make_structure_key(self.num_steps, self.formulation, self.shape,
                                  self.velocity_axis)


def make_structure_key(num_steps: int, formulation: Formulation, shape: Shape,
                       velocity_axis: bool) -> Tuple:
    """Return the cache key of a problem structure."""
    return (num_steps, formulation.name, shape, velocity_axis)
