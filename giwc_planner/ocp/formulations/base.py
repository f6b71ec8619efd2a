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
The interface of a constraint formulation, and what the problem shares with it.

A :class:`Formulation` decides how the contact constraint of every step is written: which
variables each step's contact slots have, which rows constrain the gravito-inertial wrench
``w_k``, how their numbers are filled for one sequence, how the initial guess fits the
contact variables and how the plan's margins are measured. The rest of the problem (states,
Euler rows, cost, height band, boundary conditions, derivatives of ``w_k``) is common and
lives in :mod:`giwc_planner.ocp.structure` and :mod:`giwc_planner.ocp.data`.
"""

from dataclasses import dataclass, field
from typing import Dict, List, Optional, Sequence, Tuple

import casadi as ca
import numpy as np

from ..derivatives import DecisionLayout, SparseAssembly
from ...geometry.schedule import ContactSequence, StanceSchedule


@dataclass(frozen=True)
class Shape:
    """
    What fixes a problem's structure besides the horizon (hashable, the cache key).

    Attributes
    ----------
    width : int
        Contact slots per step (0 when the formulation has no contact variables).
    rows : tuple of int
        Per step, the formulation's own row count parameter (face rows, or contacts in the
        step), as the formulation defines it.

    """

    width: int = 0
    rows: Tuple[int, ...] = ()


@dataclass
class Symbols:
    """
    The symbols of one problem that a formulation writes its rows with.

    Attributes
    ----------
    layout : DecisionLayout
        The decision vector.
    contact : ca.MX
        The contact-variable block of the decision vector.
    positions, forces : ca.MX
        Shape (3, N + 1), ``p_k`` [m] and ``f_k = g_hat - u_k / |g|`` [body weights].
    wrenches : ca.MX
        Shape (6 (N + 1),), ``w_k = (f_k, p_k x f_k)`` step by step [body weights].
    inverse_gravity, dt : ca.MX
        ``1 / |g|`` [s^2/m] and the step [s].
    assembly : SparseAssembly
        The written-out Jacobian of the rows whose wrench part is the identity, in the
        state columns (see :mod:`giwc_planner.ocp.derivatives`).
    first_row : int
        Index of the formulation's first row (right after the Euler rows).

    """

    layout: DecisionLayout
    contact: ca.MX
    positions: ca.MX
    forces: ca.MX
    wrenches: ca.MX
    inverse_gravity: ca.MX
    dt: ca.MX
    assembly: SparseAssembly
    first_row: int


@dataclass
class Rows:
    """
    A formulation's part of the problem.

    Attributes
    ----------
    constraints : list of ca.MX
        Row blocks, in order, right after the Euler rows.
    parameters : list of ca.MX
        Parameter symbols, in the order :meth:`Formulation.fill` appends their values.
    assembled_rows : int
        Leading rows of ``constraints`` whose state columns are in ``Symbols.assembly``.
    contact_columns : list of ca.MX
        Their contact-variable columns, stacked below each other (empty: none).
    other_jacobian : ca.MX or None
        Jacobian of the remaining rows (all columns), or None.
    torque_weights : callable
        Maps the multipliers of these rows to the multipliers seen by the torques of every
        ``w_k`` (shape (3 (N + 1),)), for the Lagrangian's Hessian.
    families : list of (str, np.ndarray)
        Constraint families with the step of each row, for failure reports.

    """

    constraints: List[ca.MX]
    parameters: List[ca.MX]
    assembled_rows: int
    contact_columns: List[ca.MX]
    other_jacobian: Optional[ca.MX]
    torque_weights: object
    families: List[Tuple[str, np.ndarray]] = field(default_factory=list)


@dataclass
class Fill:
    """
    A formulation's numbers for one sequence, appended to the problem's.

    Attributes
    ----------
    parameters : list of np.ndarray
        Values of :attr:`Rows.parameters`, in order (each raveled column-major).
    lbg, ubg : list of np.ndarray
        Bounds of the formulation's rows, in order.
    unit_faces : list of np.ndarray
        Per step, unit face rows used for margins (formulation-specific layout).
    local_spans : list of list of np.ndarray
        Per step and active contact, the map from its variables to its wrench at the
        surface center (per-contact formulations).
    contact_maps : np.ndarray or None
        Shape (6, contact variables), every contact variable's world wrench (per-contact
        formulations), for the initial guess.

    """

    parameters: List[np.ndarray] = field(default_factory=list)
    lbg: List[np.ndarray] = field(default_factory=list)
    ubg: List[np.ndarray] = field(default_factory=list)
    unit_faces: list = field(default_factory=list)
    local_spans: list = field(default_factory=list)
    contact_maps: Optional[np.ndarray] = None


class Formulation:
    """
    Base of the constraint formulations; one subclass per file in this package.

    Class attributes: ``name`` (the ``formulation`` parameter's value),
    ``explicit_acceleration`` (whether ``u`` is a block of variables with its own Euler
    rows) and ``variables_per_slot`` (contact variables of one contact at one step).
    """

    name = ''
    explicit_acceleration = False
    variables_per_slot = 0

    def compute_shape(self, sequence: ContactSequence, schedule: StanceSchedule,
                      stance_data: Dict) -> Shape:
        """Return the structure-fixing shape of this sequence's problem."""
        raise NotImplementedError

    def compute_stance_data(self, stances: Sequence[Sequence], cones) -> Dict:
        """
        Return what the formulation needs per stance (default: nothing).

        Parameters
        ----------
        stances : sequence of sequence of ContactSurface
            The active surfaces of every stance of the sequence.
        cones : GiwcCache
            The planner's cone cache.

        """
        return {}

    def reported_name(self, shape: Shape) -> str:
        """Return the name plans and statuses report for a problem of this shape."""
        return self.name

    def num_contact_variables(self, shape: Shape, num_steps: int) -> int:
        """Return the length of the contact-variable block."""
        return self.variables_per_slot * shape.width * (num_steps + 1)

    def build_rows(self, symbols: Symbols, shape: Shape) -> Rows:
        """Write the formulation's rows (once per problem structure)."""
        raise NotImplementedError

    def fill(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
             stance_data: Dict, first_contact: int, lbx: np.ndarray, ubx: np.ndarray) -> Fill:
        """Compute the rows' numbers for one sequence; set contact-variable bounds in place."""
        raise NotImplementedError

    def fill_contact_guess(self, x0: np.ndarray, shape: Shape, schedule: StanceSchedule,
                           fill: Fill, forces: np.ndarray, first_contact: int,
                           upper: np.ndarray):
        """Fit the contact variables of the initial guess in place (default: none)."""

    def compute_margins(self, shape: Shape, fill: Fill, contact: np.ndarray,
                        wrenches: np.ndarray) -> np.ndarray:
        """
        Return every step's GIWC margin in body weights, shape (N + 1,).

        Parameters
        ----------
        shape : Shape
            The problem's shape.
        fill : Fill
            The sequence's numbers.
        contact : np.ndarray
            The solution's contact-variable block.
        wrenches : np.ndarray
            Shape (N + 1, 6), the plan's ``w_k`` [body weights].

        """
        raise NotImplementedError


def constant_selection(rows: Sequence[int], size: int) -> ca.DM:
    """Return the sparse 0/1 matrix picking entries ``rows`` of a vector of ``size``."""
    rows = np.asarray(rows, dtype=int)
    return ca.DM(ca.Sparsity.triplet(len(rows), size, list(range(len(rows))), rows.tolist()),
                 1.0)
