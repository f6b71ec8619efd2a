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
cost's diagonal plus one 3x3 cross-product block per step, weighted by the multipliers
seen by the torque part of ``w_k``. Building them from index patterns costs far less
than CasADi's algorithmic differentiation of the sparse MX graph (about 10 ms of a
20 ms problem build); ``test/test_ocp_derivatives.py`` checks them against CasADi's own.

Decision vector layout (see :class:`DecisionLayout`): ``p`` (3, N+1), ``v`` (3, N+1),
``u`` (3, N), then the contact variables; each block step by step.
"""

from dataclasses import dataclass
from typing import Tuple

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

    """

    num_steps: int
    num_contact: int

    @property
    def sizes(self) -> Tuple[int, int, int, int]:
        """Return the sizes of the p, v, u and contact blocks."""
        n = self.num_steps
        return (3 * (n + 1), 3 * (n + 1), 3 * n, self.num_contact)

    @property
    def offsets(self) -> Tuple[int, int, int, int]:
        """Return the first index of the p, v, u and contact blocks."""
        return tuple(int(o) for o in np.cumsum((0,) + self.sizes[:-1]))

    @property
    def size(self) -> int:
        """Return the length of the decision vector."""
        return int(sum(self.sizes))


def _sparse(rows: np.ndarray, cols: np.ndarray, values: np.ndarray,
            shape: Tuple[int, int]) -> ca.DM:
    return ca.DM.triplet(rows.astype(int).tolist(), cols.astype(int).tolist(),
                         ca.DM(values.astype(float)), shape[0], shape[1])


def compute_dynamics_jacobian(layout: DecisionLayout) -> Tuple[ca.DM, ca.DM]:
    """
    Return the Jacobian of the explicit Euler rows as ``constant + dt * slope``.

    Rows ``3 k + i``: ``p_{k+1,i} - p_{k,i} - dt v_{k,i}``; rows ``3 N + 3 k + i``:
    ``v_{k+1,i} - v_{k,i} - dt u_{k,i}``.

    Returns
    -------
    tuple of ca.DM
        Both of shape (6 N, size).

    """
    n = layout.num_steps
    p0, v0, u0, _ = layout.offsets
    index = np.arange(3 * n)  # 3 k + i
    rows = np.concatenate([index, index, index + 3 * n, index + 3 * n])
    cols = np.concatenate([p0 + index + 3, p0 + index, v0 + index + 3, v0 + index])
    values = np.concatenate([np.ones(3 * n), -np.ones(3 * n), np.ones(3 * n),
                             -np.ones(3 * n)])
    shape = (6 * n, layout.size)
    constant = _sparse(rows, cols, values, shape)
    slope = _sparse(np.concatenate([index, index + 3 * n]),
                    np.concatenate([v0 + index, u0 + index]), -np.ones(6 * n), shape)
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
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    sparsity = ca.Sparsity.triplet(shape[0], shape[1], rows.tolist(), cols.tolist())
    order = np.lexsort((rows, cols))  # CasADi stores nonzeros column by column
    return ca.MX(sparsity, values[order.tolist()])


def compute_wrench_jacobian(layout: DecisionLayout, positions: ca.MX, forces: ca.MX,
                            inverse_gravity: ca.MX) -> ca.MX:
    """
    Return the Jacobian of the stacked wrenches ``w_k = (f_k, p_k x f_k)``.

    ``df/du = -I / |g|``, ``d(p x f)/dp = -[f]x`` and ``d(p x f)/du = -[p]x / |g|`` (from
    ``f = g_hat - u / |g|``; ``u_N = 0``).

    Parameters
    ----------
    layout : DecisionLayout
        The decision vector.
    positions, forces : ca.MX
        Shape (3, N + 1), ``p_k`` [m] and ``f_k`` [body weights].
    inverse_gravity : ca.MX
        ``1 / |g|`` [s^2/m].

    Returns
    -------
    ca.MX
        Shape (6 (N + 1), size); row ``6 k + j`` is component ``j`` of ``w_k``.

    """
    n = layout.num_steps
    p0, _, u0, _ = layout.offsets
    all_steps, some_steps = np.arange(n + 1), np.arange(n)
    force_rows = (6 * some_steps[:, None] + np.arange(3)).ravel()
    rows = [force_rows]
    cols = [u0 + np.arange(3 * n)]
    force_entries, position_entries = [], []
    for i, j, index, sign in _SKEW_ENTRIES:
        rows.append(6 * all_steps + 3 + i)
        cols.append(p0 + 3 * all_steps + j)
        force_entries.append((3 * all_steps + index, -sign))
    for i, j, index, sign in _SKEW_ENTRIES:
        rows.append(6 * some_steps + 3 + i)
        cols.append(u0 + 3 * some_steps + j)
        position_entries.append((3 * some_steps + index, -sign))
    values = ca.vertcat(
        ca.repmat(-inverse_gravity, 3 * n, 1),
        ca.mtimes(ca.MX(_signed_selection(force_entries, 3 * (n + 1))), ca.vec(forces)),
        inverse_gravity * ca.mtimes(ca.MX(_signed_selection(position_entries, 3 * (n + 1))),
                                    ca.vec(positions)))
    return _assemble(rows, cols, values, (6 * (n + 1), layout.size))


def compute_lagrangian_hessian(layout: DecisionLayout, torque_weights: ca.MX,
                               objective_weight: ca.MX, dt: ca.MX,
                               inverse_gravity: ca.MX) -> ca.MX:
    """
    Return the upper triangle of the Hessian of the Lagrangian.

    The cost ``dt |u|^2`` gives ``2 dt lam_f`` on the ``u`` diagonal. The constraints
    enter through ``sum_k omega_k . (p_k x f_k)``, with ``omega_k`` the multipliers seen
    by the torque part of ``w_k``, and ``d2/dp_k du_k (omega_k . (p_k x f_k)) =
    [omega_k]x / |g|``; everything else is linear.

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
        Shape (size, size), upper triangular (``p`` comes before ``u``).

    """
    n = layout.num_steps
    p0, _, u0, _ = layout.offsets
    steps = np.arange(n)
    rows = [u0 + np.arange(3 * n)]
    cols = [u0 + np.arange(3 * n)]
    entries = []
    for i, j, index, sign in _SKEW_ENTRIES:
        rows.append(p0 + 3 * steps + i)
        cols.append(u0 + 3 * steps + j)
        entries.append((3 * steps + index, sign))
    values = ca.vertcat(
        ca.repmat(2.0 * dt * objective_weight, 3 * n, 1),
        inverse_gravity * ca.mtimes(ca.MX(_signed_selection(entries, 3 * (n + 1))),
                                    torque_weights))
    return _assemble(rows, cols, values, (layout.size, layout.size))
