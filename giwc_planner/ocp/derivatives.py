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

The constraints of :class:`giwc_planner.ocp.structure.OcpStructure` are linear in the decision
vector except through the gravito-inertial wrench of each step,
``w_k = (f_k, p_k x f_k)`` with ``f_k = g_hat - u_k / |g|`` (body weights), and every
constraint depends on ``w_k`` linearly: ``U w_k`` (face), ``w_k + V lambda_k`` (span),
``w_k + A c_k`` (contact wrench). So in the state columns every nonzero of the Jacobian
is a signed entry of a few vectors (1 and ``dt`` for the Euler rows, ``f_k`` and
``p_k / |g|`` for ``dw/dx``); the contact columns are the parameter matrices ``V``, or
``A`` over ``U``. The Hessian of the Lagrangian is the cost's part plus 3x3 cross-product
blocks, weighted by the multipliers seen by the torque part of ``w_k``.
:class:`SparseAssembly` turns such index patterns into one node each. That costs far less
than CasADi's algorithmic differentiation of the sparse MX graph (about 10 ms of a 20 ms
problem build), and evaluates in one pass (``face`` multiplies ``U`` with ``dw/dx``,
bilinear in parameters and states); ``test/test_ocp_derivatives.py`` checks them against
CasADi's own.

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
from typing import Dict, List, Optional, Tuple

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

    def acceleration_terms(self) -> List[Tuple[np.ndarray, float]]:
        """
        Return ``u_{k,i} = scale * sum over terms of sign * x[first[k] + i]``, ``k < N``.

        ``scale`` is :meth:`acceleration_scale`.

        Returns
        -------
        list of (np.ndarray, float)
            ``first`` of shape (N,) and the sign of the term.

        """
        steps = np.arange(self.num_steps)
        _, v0, u0, _ = self.offsets
        if self.explicit_acceleration:
            return [(u0 + 3 * steps, 1.0)]
        return [(v0 + 3 * (steps + 1), 1.0), (v0 + 3 * steps, -1.0)]

    def acceleration_scale(self, dt):
        """Return the factor of :meth:`acceleration_terms`: 1, or ``1 / dt`` if substituted."""
        return 1.0 if self.explicit_acceleration else 1.0 / dt


def compute_sparsity(rows: np.ndarray, cols: np.ndarray, shape: Tuple[int, int]
                     ) -> Tuple[ca.Sparsity, np.ndarray]:
    """
    Return the CasADi pattern of distinct ``(rows, cols)`` entries and their storage order.

    CasADi stores nonzeros column by column, rows increasing within a column: entry
    ``order[i]`` is the ``i``-th stored nonzero. Building the compressed-column form here
    is about twice as fast as ``Sparsity.triplet`` on these patterns (10^4 entries).
    """
    rows, cols = np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64)
    order = np.argsort(cols * shape[0] + rows, kind='stable')
    column_starts = np.concatenate([[0], np.cumsum(np.bincount(cols, minlength=shape[1]))])
    return ca.Sparsity(shape[0], shape[1], column_starts.tolist(), rows[order].tolist()), order


class SparseAssembly:
    """
    A sparse MX matrix whose nonzeros are weighted entries of a few MX vectors.

    Entry ``(rows[i], cols[i])`` is ``weight[i] * source[index[i]]``. Each distinct weight
    of a source becomes one scaled copy of it, so :meth:`build` only has to pick entries:
    ``MX(pattern, z[picks])`` with ``z`` the stacked (scaled) sources, a handful of graph
    nodes however many entries, cheap to build and to evaluate. (A constant selection
    matrix would do the same, but converting 10^4 numbers into a CasADi DM costs more than
    the rest of the build.) Entries must be distinct positions.
    """

    def __init__(self):
        self._sources: List[ca.MX] = []
        self._size = 0
        self._first: Dict[Tuple[str, float], int] = {}
        self._vectors: Dict[str, ca.MX] = {}
        self._entries: List[Tuple[np.ndarray, np.ndarray, np.ndarray]] = []

    def add_source(self, name: str, vector):
        """Register a column vector (MX, or a number) under a new name."""
        if name in self._vectors:
            raise ValueError(f'source {name!r} is already registered')
        self._vectors[name] = ca.MX(vector)

    def _first_index(self, name: str, weight: float) -> int:
        key = (name, weight)
        if key not in self._first:
            vector = self._vectors[name]
            self._first[key] = self._size
            self._sources.append(vector if weight == 1.0 else weight * vector)
            self._size += vector.shape[0]
        return self._first[key]

    def add(self, rows: np.ndarray, cols: np.ndarray, name: str, index=0, weights=1.0):
        """Add entries ``(rows, cols) = weights * source[index]`` (broadcast)."""
        rows = np.asarray(rows, dtype=int).ravel()
        index = np.asarray(index, dtype=int)
        weights = np.asarray(weights, dtype=float)
        if weights.ndim == 0:
            picks = self._first_index(name, float(weights)) + index
        else:
            index = np.broadcast_to(index, rows.shape)
            picks = np.empty(len(rows), dtype=int)
            for weight in np.unique(weights):
                chosen = weights == weight
                picks[chosen] = self._first_index(name, float(weight)) + index[chosen]
        self._entries.append((rows, np.asarray(cols, dtype=int).ravel(),
                              np.broadcast_to(picks, rows.shape).ravel()))

    def build(self, shape: Tuple[int, int]) -> ca.MX:
        """Return the matrix, of the given shape (rows, columns)."""
        if not self._entries:
            return ca.MX(*shape)
        rows, cols, picks = (np.concatenate(part) for part in zip(*self._entries))
        sparsity, order = compute_sparsity(rows, cols, shape)
        return ca.MX(sparsity, ca.vertcat(*self._sources)[picks[order].tolist()])


def add_dynamics_jacobian(assembly: SparseAssembly, layout: DecisionLayout, dt: ca.MX):
    """
    Add the Jacobian of the Euler rows (rows 0 .. num_dynamics_rows - 1).

    Rows ``3 k + i``: ``p_{k+1,i} - p_{k,i} - dt v_{k,i}``; if ``u`` is explicit, rows
    ``3 N + 3 k + i``: ``v_{k+1,i} - v_{k,i} - dt u_{k,i}``.
    """
    n = layout.num_steps
    p0, v0, u0, _ = layout.offsets
    index = np.arange(3 * n)  # 3 k + i
    assembly.add_source('one', 1.0)
    assembly.add_source('dt', dt)
    pairs = [(0, p0, v0)]  # (first row, state block, its derivative's block)
    if layout.explicit_acceleration:
        pairs.append((3 * n, v0, u0))
    for first_row, state, derivative in pairs:
        assembly.add(first_row + index, state + index + 3, 'one')
        assembly.add(first_row + index, state + index, 'one', weights=-1.0)
        assembly.add(first_row + index, derivative + index, 'dt', weights=-1.0)


#: Entries of the cross-product matrix ``[a]x`` (``[a]x b = a x b``): (row, column, index
#: of ``a``, sign).
_SKEW_ENTRIES = ((0, 1, 2, -1.0), (0, 2, 1, 1.0), (1, 0, 2, 1.0), (1, 2, 0, -1.0),
                 (2, 0, 1, -1.0), (2, 1, 0, 1.0))


def add_wrench_jacobian(assembly: SparseAssembly, layout: DecisionLayout, positions: ca.MX,
                        forces: ca.MX, inverse_gravity: ca.MX, dt: ca.MX, first_row: int,
                        steps: Optional[np.ndarray] = None):
    """
    Add the Jacobian of the stacked wrenches ``w_k = (f_k, p_k x f_k)``.

    ``df/du = -I / |g|``, ``d(p x f)/dp = -[f]x`` and ``d(p x f)/du = -[p]x / |g|`` (from
    ``f = g_hat - u / |g|``; ``u_N = 0``), with ``u`` through
    :meth:`DecisionLayout.acceleration_terms`. Row ``first_row + 6 i + j`` is component
    ``j`` of ``w_k`` for ``k = steps[i]`` (every step by default).

    Parameters
    ----------
    assembly : SparseAssembly
        The Jacobian being assembled.
    layout : DecisionLayout
        The decision vector.
    positions, forces : ca.MX
        Shape (3, N + 1), ``p_k`` [m] and ``f_k`` [body weights].
    inverse_gravity, dt : ca.MX
        ``1 / |g|`` [s^2/m] and the step [s].
    first_row : int
        Row of the first listed step's first component.
    steps : np.ndarray, optional
        Shape (s,), increasing steps whose wrenches are stacked (default: all, 0..N).

    """
    n = layout.num_steps
    p0 = layout.offsets[0]
    all_steps = np.arange(n + 1) if steps is None else np.asarray(steps, dtype=int)
    position = np.arange(len(all_steps))  # row block of each listed step
    moving = all_steps < n  # u_N = 0: no acceleration terms at the last step
    some_steps, some_rows = all_steps[moving], position[moving]
    scale = inverse_gravity * layout.acceleration_scale(dt)  # |d f / d x| per term
    assembly.add_source('forces', ca.vec(forces))
    assembly.add_source('scaled_positions', scale * ca.vec(positions))
    assembly.add_source('force_scale', scale)
    for i, j, index, sign in _SKEW_ENTRIES:
        assembly.add(first_row + 6 * position + 3 + i, p0 + 3 * all_steps + j, 'forces',
                     3 * all_steps + index, -sign)
    force_rows = first_row + (6 * some_rows[:, None] + np.arange(3)).ravel()
    for first, term_sign in layout.acceleration_terms():
        first = first[some_steps]
        assembly.add(force_rows, (first[:, None] + np.arange(3)).ravel(), 'force_scale',
                     weights=-term_sign)
        for i, j, index, sign in _SKEW_ENTRIES:
            assembly.add(first_row + 6 * some_rows + 3 + i, first + j, 'scaled_positions',
                         3 * some_steps + index, -term_sign * sign)


def compute_wrench_jacobian(layout: DecisionLayout, positions: ca.MX, forces: ca.MX,
                            inverse_gravity: ca.MX, dt: ca.MX) -> ca.MX:
    """Return the wrench Jacobian of :func:`add_wrench_jacobian`, shape (6 (N + 1), size)."""
    assembly = SparseAssembly()
    add_wrench_jacobian(assembly, layout, positions, forces, inverse_gravity, dt, 0)
    return assembly.build((6 * (layout.num_steps + 1), layout.size))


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
    assembly = SparseAssembly()
    if layout.explicit_acceleration:
        assembly.add_source('cost', 2.0 * dt * objective_weight)
        assembly.add(u0 + np.arange(3 * n), u0 + np.arange(3 * n), 'cost')
    else:
        # Diagonal 1, 2, ..., 2, 1 and -1 between v_k and v_{k+1}, times 2 lam_f / dt.
        assembly.add_source('cost', 2.0 * objective_weight / dt)
        diagonal = np.full(n + 1, 2.0)
        diagonal[[0, -1]] = 1.0
        assembly.add(v0 + np.arange(3 * (n + 1)), v0 + np.arange(3 * (n + 1)), 'cost',
                     weights=np.repeat(diagonal, 3))
        assembly.add(v0 + np.arange(3 * n), v0 + np.arange(3 * n) + 3, 'cost', weights=-1.0)
    # -[omega]x times d f / d x = -scale * term sign.
    assembly.add_source('torque_weights', inverse_gravity * layout.acceleration_scale(dt)
                        * torque_weights)
    for first, term_sign in layout.acceleration_terms():
        for i, j, index, sign in _SKEW_ENTRIES:
            assembly.add(p0 + 3 * steps + i, first + j, 'torque_weights', 3 * steps + index,
                         term_sign * sign)
    return assembly.build((layout.size, layout.size))
