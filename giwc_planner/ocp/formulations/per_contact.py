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
What the per-contact formulations share: contact slots, balance rows, per-contact margins.

In ``span``, ``contact_wrench`` and the hybrid, every step has ``width`` contact slots (the
largest stance's contact count); slot ``j`` of step ``k`` holds the variables of the
stance's ``j``-th contact, or is fixed at zero. The balance rows
``w_k + sum_j M_kj c_kj = 0`` (body weights, world frame about the origin) tie them to the
gravito-inertial wrench, with ``M_kj`` the map of contact ``j``'s variables to its world
wrench; a step's margin is the smallest, over its contacts, of the distance of that
contact's own wrench to the faces of its closed-form cone.
"""

from typing import Dict, Tuple

import casadi as ca
import numpy as np

from .base import constant_selection, Fill, Formulation, Shape, Symbols
from ..derivatives import add_wrench_jacobian
from ..parameters import compute_blocks_parameter
from ...cones.wrench_cone import compute_surface_face, compute_surface_to_world
from ...geometry.schedule import ContactSequence, StanceSchedule

#: Rows of the closed-form face form of one rectangle.
SURFACE_ROWS = 16
#: Generators of one rectangle's span form (4 corners x 4 pyramid edges).
SURFACE_GENERATORS = 16


def normalize(rows: np.ndarray) -> np.ndarray:
    """Return rows scaled to unit norm (zero rows kept)."""
    norms = np.linalg.norm(rows, axis=1, keepdims=True)
    return rows / np.where(norms > 0.0, norms, 1.0)


class PerContactFormulation(Formulation):
    """
    Base of the formulations with variables per contact and balance rows.

    Subclasses set ``variables_per_slot`` and :meth:`local_map` (a contact's variables to
    its wrench at its center, surface frame), and choose the steps with balance rows
    (:meth:`balance_steps`, every step by default).
    """

    def local_map(self, surface) -> np.ndarray:
        """Return the contact's map from its variables to its wrench at its center."""
        raise NotImplementedError

    def balance_steps(self, shape: Shape, num_steps: int) -> np.ndarray:
        """Return the steps that have balance rows, increasing."""
        return np.arange(num_steps + 1)

    def compute_shape(self, sequence: ContactSequence, schedule: StanceSchedule,
                      stance_data: Dict) -> Shape:
        """Return ``width``, the largest stance's contact count (rows: none)."""
        return Shape(max(len(stance) for stance in schedule.stances))

    def build_balance_rows(self, symbols: Symbols, shape: Shape, name: str
                           ) -> Tuple[ca.MX, ca.MX, ca.MX, np.ndarray]:
        """
        Write ``w_k + M_k c_k`` for the balance steps and their Jacobian's state part.

        Returns
        -------
        tuple
            The rows, the parameter matrix ``M`` (rows of the balance steps, columns of
            every slot of every step), its nonzeros' symbol, and the balance steps.

        """
        n = symbols.layout.num_steps
        steps = self.balance_steps(shape, n)
        slots = shape.width
        per_slot = self.variables_per_slot
        maps, values = compute_blocks_parameter(
            name, np.repeat(np.arange(len(steps)), slots), len(steps), 6, per_slot,
            (steps[:, None] * slots + np.arange(slots)).ravel(), slots * (n + 1))
        if len(steps) == n + 1:
            selected = symbols.wrenches
        else:
            selected = symbols.wrenches[(6 * steps[:, None] + np.arange(6)).ravel().tolist()]
        rows = selected + ca.mtimes(maps, symbols.contact)
        add_wrench_jacobian(symbols.assembly, symbols.layout, symbols.positions,
                            symbols.forces, symbols.inverse_gravity, symbols.dt,
                            symbols.first_row, steps)
        return rows, maps, values, steps

    @staticmethod
    def torque_weights_of(steps: np.ndarray, num_steps: int):
        """Return the map of the balance rows' multipliers to every step's torque weights."""
        torque_rows = (6 * np.arange(len(steps))[:, None] + 3 + np.arange(3)).ravel()
        if len(steps) == num_steps + 1:
            def torque_weights(multipliers: ca.MX) -> ca.MX:
                return multipliers[torque_rows.tolist()]
            return torque_weights
        torque_entries = (3 * steps[:, None] + np.arange(3)).ravel()
        scatter = constant_selection(torque_entries, 3 * (num_steps + 1)).T

        def torque_weights(multipliers: ca.MX) -> ca.MX:
            return ca.mtimes(scatter, multipliers[torque_rows.tolist()])
        return torque_weights

    def fill_slots(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
                   first_contact: int, lbx: np.ndarray, ubx: np.ndarray,
                   nonnegative: bool) -> Fill:
        """
        Fill every slot's map, unit faces and local map; fix empty slots at zero.

        Returns
        -------
        Fill
            ``contact_maps`` (6, variables), ``unit_faces`` per step (16, 6 slots),
            ``local_spans`` per step; parameters and row bounds are left to the caller.

        """
        n = schedule.num_steps
        slots = shape.width
        per_slot = self.variables_per_slot
        blocks = np.zeros((6, per_slot * slots * (n + 1)))
        faces = np.zeros((SURFACE_ROWS, 6 * slots * (n + 1)))
        fill = Fill()
        per_phase = {}  # phase index -> (unit faces, local map, variables-to-world map)
        for k in range(n + 1):
            stance = schedule.stances[schedule.stance_of_step[k]]
            spans = []
            for j in range(slots):
                column = per_slot * (slots * k + j)
                index = first_contact + column
                if j >= len(stance):
                    lbx[index:index + per_slot] = ubx[index:index + per_slot] = 0.0
                    continue
                if stance[j] not in per_phase:
                    surface = sequence.phases[stance[j]].surface
                    local = self.local_map(surface)
                    per_phase[stance[j]] = (normalize(compute_surface_face(surface)), local,
                                            compute_surface_to_world(surface) @ local)
                face, local, block = per_phase[stance[j]]
                faces[:, 6 * (slots * k + j):6 * (slots * k + j + 1)] = face
                blocks[:, column:column + per_slot] = block
                if nonnegative:
                    lbx[index:index + per_slot] = 0.0  # generator weights lambda >= 0
                spans.append(local)
            fill.unit_faces.append(faces[:, 6 * slots * k:6 * slots * (k + 1)])
            fill.local_spans.append(spans)
        fill.contact_maps = blocks
        return fill

    def compute_margins(self, shape: Shape, fill: Fill, contact: np.ndarray,
                        wrenches: np.ndarray) -> np.ndarray:
        """Return the smallest per-contact margin of every step (``inf`` without contact)."""
        n = len(wrenches) - 1
        margins = np.full(n + 1, np.inf)
        contact = contact.reshape(n + 1, shape.width, self.variables_per_slot)
        # Every active (step, contact) pair at once: its wrench at the surface center, then
        # its unit face rows on it.
        pairs = [(k, j) for k in range(n + 1) for j in range(len(fill.local_spans[k]))]
        if pairs:
            steps, slots_used = np.array(pairs).T
            spans = np.stack([fill.local_spans[k][j] for k, j in pairs])  # (P, 6, per_slot)
            # Every step's unit faces (16, 6 slots) as one array, then each pair's block.
            faces = np.stack(fill.unit_faces).reshape(n + 1, -1, shape.width, 6)
            rows = faces[steps, :, slots_used, :]  # (P, 16, 6)
            local = np.einsum('pab,pb->pa', spans, contact[steps, slots_used])
            pair_margins = -np.max(np.einsum('pra,pa->pr', rows, local), axis=1)
            np.minimum.at(margins, steps, pair_margins)
        return margins
