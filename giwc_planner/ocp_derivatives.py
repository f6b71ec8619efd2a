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
The CoM problem's constraint Jacobian and Lagrangian Hessian, written out.

The constraints of :class:`giwc_planner.ocp.OcpStructure` are linear in the decision
vector except through the gravito-inertial wrench of each step,
``w_k = (f_k, p_k x f_k)`` with ``f_k = g_hat - u_k / |g|`` (body weights), and every
constraint depends on ``w_k`` linearly: ``U w_k`` (face), ``w_k + V lambda_k`` (span),
``w_k + A c_k`` (contact wrench). So the Jacobian is a few index patterns (Euler rows
+-1 and ``-dt``) and one product with ``dw/dx``, and the Hessian of the Lagrangian is the
cost's part plus 3x3 cross-product blocks, weighted by the multipliers seen by the
torque part of ``w_k``. Building them from index patterns costs far less than CasADi's
algorithmic differentiation of the sparse MX graph (about 10 ms of a 20 ms problem
build); ``test/test_ocp_derivatives.py`` checks them against CasADi's own.

The acceleration ``u_k`` is either a variable with its own Euler rows (``explicit``) or
substituted, ``u_k = (v_{k+1} - v_k) / dt``. Substitution removes 6 rows and columns per
step, which pays when few rows touch each step's wrench (6 balance rows of ``span`` and
``contact_wrench``); with ``face``'s tens to hundreds of rows per step, the rows would
then couple consecutive steps' velocities and the factorization fills in, so ``face``
keeps ``u`` explicit.

Decision vector layout (see :class:`DecisionLayout`): ``p`` (3, N+1), ``v`` (3, N+1),
``u`` (3, N) if explicit, then the contact variables; each block step by step.
"""

from dataclasses import dataclass
from typing import List, Tuple

import casadi as ca
import numpy as np


@dataclass(frozen=True)
class DecisionLayout:
    """
    Offsets of the blocks of the decision vector.

    Attributes
    ----------
    num_steps : int
        Horizon ``N``.
    num_contact : int
        Length of the contact-variable block.
    explicit_acceleration : bool
        Whether ``u`` is a block of variables (else ``u_k = (v_{k+1} - v_k) / dt``).

    """

    num_steps: int
    num_contact: int
    explicit_acceleration: bool

    @property
    def sizes(self) -> Tuple[int, int, int, int]:
        """Return the sizes of the p, v, u (0 if substituted) and contact blocks."""
        n = self.num_steps
        return (3 * (n + 1), 3 * (n + 1), 3 * n if self.explicit_acceleration else 0,
                self.num_contact)

    @property
    def offsets(self) -> Tuple[int, int, int, int]:
        """Return the first index of the p, v, u and contact blocks."""
        return tuple(int(o) for o in np.cumsum((0,) + self.sizes[:-1]))

    @property
    def size(self) -> int:
        """Return the length of the decision vector."""
        return int(sum(self.sizes))

    @property
    def num_dynamics_rows(self) -> int:
        """Return the number of Euler rows (positions, and velocities if explicit)."""
        return (6 if self.explicit_acceleration else 3) * self.num_steps

    def acceleration_terms(self, dt) -> List[Tuple[np.ndarray, object]]:
        """
        Return ``u_{k,i} = sum over terms of coefficient * x[first[k] + i]``, ``k < N``.

        Returns
        -------
        list of (np.ndarray, coefficient)
            ``first`` of shape (N,) and a scalar (or CasADi expression) coefficient.

        """
        steps = np.arange(self.num_steps)
        _, v0, u0, _ = self.offsets
        if self.explicit_acceleration:
            return [(u0 + 3 * steps, 1.0)]
        return [(v0 + 3 * (steps + 1), 1.0 / dt), (v0 + 3 * steps, -1.0 / dt)]


def compute_sparsity(rows: np.ndarray, cols: np.ndarray, shape: Tuple[int, int]
                     ) -> Tuple[ca.Sparsity, np.ndarray]:
    """
    Return the CasADi pattern of distinct ``(rows, cols)`` entries and their storage order.

    CasADi stores nonzeros column by column, rows increasing within a column: entry
    ``order[i]`` is the ``i``-th stored nonzero. Building the compressed-column form here
    is about twice as fast as ``Sparsity.triplet`` on these patterns (10^4 entries).
    """
    rows, cols = np.asarray(rows, dtype=int), np.asarray(cols, dtype=int)
    order = np.lexsort((rows, cols))
    column_starts = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=shape[1]))])
    return ca.Sparsity(shape[0], shape[1], column_starts.tolist(), rows[order].tolist()), order


def _sparse(rows: np.ndarray, cols: np.ndarray, values: np.ndarray,
            shape: Tuple[int, int]) -> ca.DM:
    sparsity, order = compute_sparsity(rows, cols, shape)
    return ca.DM(sparsity, np.asarray(values, dtype=float)[order])


def compute_dynamics_jacobian(layout: DecisionLayout) -> Tuple[ca.DM, ca.DM]:
    """
    Return the Jacobian of the Euler rows as ``constant + dt * slope``.

    Rows ``3 k + i``: ``p_{k+1,i} - p_{k,i} - dt v_{k,i}``; if ``u`` is explicit, rows
    ``3 N + 3 k + i``: ``v_{k+1,i} - v_{k,i} - dt u_{k,i}``.

    Returns
    -------
    tuple of ca.DM
        Both of shape (num_dynamics_rows, size).

    """
    n = layout.num_steps
    p0, v0, u0, _ = layout.offsets
    index = np.arange(3 * n)  # 3 k + i
    pairs = [(0, p0, v0)]  # (first row, state block, its derivative's block)
    if layout.explicit_acceleration:
        pairs.append((3 * n, v0, u0))
    rows, cols, values, slope_rows, slope_cols = [], [], [], [], []
    for first_row, state, derivative in pairs:
        rows += [first_row + index, first_row + index]
        cols += [state + index + 3, state + index]
        values += [np.ones(3 * n), -np.ones(3 * n)]
        slope_rows.append(first_row + index)
        slope_cols.append(derivative + index)
    shape = (layout.num_dynamics_rows, layout.size)
    constant = _sparse(np.concatenate(rows), np.concatenate(cols), np.concatenate(values),
                       shape)
    slope = _sparse(np.concatenate(slope_rows), np.concatenate(slope_cols),
                    -np.ones(3 * n * len(pairs)), shape)
    return constant, slope


def pad_columns(block: ca.MX, first_column: int, total_columns: int) -> ca.MX:
    """Return ``block`` placed at column ``first_column`` of a wider all-zero MX."""
    rows = block.shape[0]
    parts = [ca.MX(rows, first_column), block]
    rest = total_columns - first_column - block.shape[1]
    if rest:
        parts.append(ca.MX(rows, rest))
    return ca.horzcat(*parts)


#: Entries of the cross-product matrix ``[a]x`` (``[a]x b = a x b``): (row, column, index
#: of ``a``, sign).
_SKEW_ENTRIES = ((0, 1, 2, -1.0), (0, 2, 1, 1.0), (1, 0, 2, 1.0), (1, 2, 0, -1.0),
                 (2, 0, 1, -1.0), (2, 1, 0, 1.0))


def _signed_selection(entries: list, source_rows: int) -> ca.DM:
    """
    Return the sparse matrix picking ``sign * source[index]`` for each ``(index, sign)``.

    Parameters
    ----------
    entries : list of (np.ndarray, float)
        Source indices and the sign applied to them, block by block.
    source_rows : int
        Length of the source vector.

    """
    indices = np.concatenate([index for index, _ in entries])
    signs = np.concatenate([np.full(len(index), sign) for index, sign in entries])
    return _sparse(np.arange(len(indices)), indices, signs, (len(indices), source_rows))


def _assemble(rows: list, cols: list, values: ca.MX, shape: Tuple[int, int]) -> ca.MX:
    """Return the sparse MX with nonzeros ``values`` (one MX column) at the triplets."""
    sparsity, order = compute_sparsity(np.concatenate(rows), np.concatenate(cols), shape)
    return ca.MX(sparsity, values[order.tolist()])


def compute_wrench_jacobian(layout: DecisionLayout, positions: ca.MX, forces: ca.MX,
                            inverse_gravity: ca.MX, dt: ca.MX) -> ca.MX:
    """
    Return the Jacobian of the stacked wrenches ``w_k = (f_k, p_k x f_k)``.

    ``df/du = -I / |g|``, ``d(p x f)/dp = -[f]x`` and ``d(p x f)/du = -[p]x / |g|`` (from
    ``f = g_hat - u / |g|``; ``u_N = 0``), with ``u`` through
    :meth:`DecisionLayout.acceleration_terms`.

    Parameters
    ----------
    layout : DecisionLayout
        The decision vector.
    positions, forces : ca.MX
        Shape (3, N + 1), ``p_k`` [m] and ``f_k`` [body weights].
    inverse_gravity, dt : ca.MX
        ``1 / |g|`` [s^2/m] and the step [s].

    Returns
    -------
    ca.MX
        Shape (6 (N + 1), size); row ``6 k + j`` is component ``j`` of ``w_k``.

    """
    n = layout.num_steps
    p0 = layout.offsets[0]
    all_steps, some_steps = np.arange(n + 1), np.arange(n)
    force_rows = (6 * some_steps[:, None] + np.arange(3)).ravel()
    rows, cols, values = [], [], []
    force_entries = []
    for i, j, index, sign in _SKEW_ENTRIES:
        rows.append(6 * all_steps + 3 + i)
        cols.append(p0 + 3 * all_steps + j)
        force_entries.append((3 * all_steps + index, -sign))
    values.append(ca.mtimes(ca.MX(_signed_selection(force_entries, 3 * (n + 1))),
                            ca.vec(forces)))
    for first, coefficient in layout.acceleration_terms(dt):
        scale = -inverse_gravity * coefficient  # d f_k / d x for this term
        rows.append(force_rows)
        cols.append((first[:, None] + np.arange(3)).ravel())
        values.append(ca.repmat(scale, 3 * n, 1))
        position_entries = []
        for i, j, index, sign in _SKEW_ENTRIES:
            rows.append(6 * some_steps + 3 + i)
            cols.append(first + j)
            position_entries.append((3 * some_steps + index, sign))
        values.append(scale * ca.mtimes(
            ca.MX(_signed_selection(position_entries, 3 * (n + 1))), ca.vec(positions)))
    return _assemble(rows, cols, ca.vertcat(*values), (6 * (n + 1), layout.size))


def compute_lagrangian_hessian(layout: DecisionLayout, torque_weights: ca.MX,
                               objective_weight: ca.MX, dt: ca.MX,
                               inverse_gravity: ca.MX) -> ca.MX:
    """
    Return the upper triangle of the Hessian of the Lagrangian.

    The cost ``dt sum |u_k|^2`` gives ``2 dt lam_f`` on the ``u`` diagonal (explicit) or
    ``2 lam_f / dt`` times the second-difference band on ``v`` (substituted). The
    constraints enter through ``sum_k omega_k . (p_k x f_k)``, with ``omega_k`` the
    multipliers seen by the torque part of ``w_k``: ``d2/dp df (omega . (p x f)) =
    -[omega]x`` and ``df/du = -I / |g|``. Everything else is linear.

    Parameters
    ----------
    layout : DecisionLayout
        The decision vector.
    torque_weights : ca.MX
        Shape (3 (N + 1),), ``omega_k`` step by step.
    objective_weight, dt, inverse_gravity : ca.MX
        ``lam_f``, the step [s] and ``1 / |g|`` [s^2/m].

    Returns
    -------
    ca.MX
        Shape (size, size), upper triangular (``p`` comes before ``v`` and ``u``).

    """
    n = layout.num_steps
    p0, v0, u0, _ = layout.offsets
    steps = np.arange(n)
    if layout.explicit_acceleration:
        rows = [u0 + np.arange(3 * n)]
        cols = [u0 + np.arange(3 * n)]
        values = [ca.repmat(2.0 * dt * objective_weight, 3 * n, 1)]
    else:
        # Diagonal 1, 2, ..., 2, 1 and -1 between v_k and v_{k+1}, times 2 lam_f / dt.
        diagonal = np.full(n + 1, 2.0)
        diagonal[[0, -1]] = 1.0
        band = np.concatenate([np.repeat(diagonal, 3), -np.ones(3 * n)])
        rows = [v0 + np.arange(3 * (n + 1)), v0 + np.arange(3 * n)]
        cols = [v0 + np.arange(3 * (n + 1)), v0 + np.arange(3 * n) + 3]
        values = [(2.0 * objective_weight / dt) * ca.DM(band)]
    for first, coefficient in layout.acceleration_terms(dt):
        entries = []
        for i, j, index, sign in _SKEW_ENTRIES:
            rows.append(p0 + 3 * steps + i)
            cols.append(first + j)
            entries.append((3 * steps + index, sign))
        # -[omega]x (-1 / |g|) coefficient
        values.append((inverse_gravity * coefficient) * ca.mtimes(
            ca.MX(_signed_selection(entries, 3 * (n + 1))), torque_weights))
    return _assemble(rows, cols, ca.vertcat(*values), (layout.size, layout.size))
