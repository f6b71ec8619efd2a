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
``contact_wrench``: one wrench per contact in its closed-form cone.

Per active contact ``j`` a wrench ``w_kj`` (surface frame, at its center) with
``U_surf_j w_kj <= 0`` (the 16 closed-form rows, exact for any geometry) and
``sum_j A_j w_kj + w_k = 0``: no double description either. Cone rows exist only for the
slots in contact (a fixed-at-zero slot's rows would still cost IPOPT).
"""

from typing import Dict

import casadi as ca
import numpy as np

from .base import Fill, Rows, Shape, Symbols
from .per_contact import PerContactFormulation, SURFACE_ROWS
from ..parameters import compute_blocks_parameter
from ...geometry.schedule import ContactSequence, StanceSchedule


def active_slots(slot_counts, slots: int) -> np.ndarray:
    """Return the indices ``slots k + j`` of the slots in contact (``j < slot_counts[k]``)."""
    return np.array([slots * k + j for k, count in enumerate(slot_counts)
                     for j in range(min(count, slots))], dtype=int)


class ContactWrenchFormulation(PerContactFormulation):
    """Per-contact wrenches, their closed-form cone rows and balance rows."""

    name = 'contact_wrench'
    variables_per_slot = 6

    def local_map(self, surface) -> np.ndarray:
        """Return the identity: the variables are the wrench at the surface center."""
        return np.eye(6)

    def compute_shape(self, sequence: ContactSequence, schedule: StanceSchedule,
                      stance_data: Dict) -> Shape:
        """Return ``width`` and the contacts of each step (cone rows exist for those)."""
        width = max(len(stance) for stance in schedule.stances)
        return Shape(width, tuple(int(c) for c in schedule.num_contacts_at_step()))

    def build_rows(self, symbols: Symbols, shape: Shape) -> Rows:
        """Write the balance rows and ``U_surf w_kj`` for the active slots."""
        n = symbols.layout.num_steps
        slots = shape.width
        balance, maps, map_values, steps = self.build_balance_rows(symbols, shape, 'A')
        # Block b of U is active pair b, in step-then-slot order.
        active = active_slots(shape.rows, slots)
        faces, face_values = compute_blocks_parameter(
            'U', np.arange(len(active)), len(active), SURFACE_ROWS, 6, active, slots * (n + 1))
        cone = ca.mtimes(faces, symbols.contact)  # body weights, surface frames
        return Rows([balance, cone], [map_values, face_values],
                    balance.shape[0] + cone.shape[0], [maps, faces], None,
                    self.torque_weights_of(steps, n),
                    [('balance', np.repeat(steps, 6)),
                     ('giwc', np.repeat(active // slots, SURFACE_ROWS))])

    def fill(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
             stance_data: Dict, first_contact: int, lbx: np.ndarray, ubx: np.ndarray) -> Fill:
        """Fill the surface maps and the active slots' unit cone rows."""
        fill = self.fill_slots(shape, sequence, schedule, first_contact, lbx, ubx, False)
        n = schedule.num_steps
        fill.parameters.append(fill.contact_maps.ravel(order='F'))
        fill.lbg.append(np.zeros(6 * (n + 1)))
        fill.ubg.append(np.zeros(6 * (n + 1)))
        active = active_slots(shape.rows, shape.width)
        faces = np.hstack(fill.unit_faces) if fill.unit_faces else np.zeros((SURFACE_ROWS, 0))
        rows = SURFACE_ROWS * len(active)
        fill.parameters.append(faces.reshape(SURFACE_ROWS, -1, 6)[:, active, :]
                               .transpose(0, 2, 1).ravel(order='F'))
        fill.lbg.append(np.full(rows, -np.inf))
        fill.ubg.append(np.zeros(rows))
        return fill

    def fill_contact_guess(self, x0: np.ndarray, shape: Shape, schedule: StanceSchedule,
                           fill: Fill, forces: np.ndarray, first_contact: int,
                           upper: np.ndarray):
        """Fit each step's contact wrenches to cancel the guess's wrench (least squares)."""
        n = schedule.num_steps
        slots = shape.width
        num_state = 3 * (n + 1)
        torques = np.cross(x0[:num_state].reshape(n + 1, 3), forces)
        for k in range(n + 1):
            count = min(len(schedule.stances[schedule.stance_of_step[k]]), slots)
            if count == 0:
                continue
            begin = 6 * slots * k
            matrix = fill.contact_maps[:, begin:begin + 6 * count]
            wrench = np.concatenate([forces[k], torques[k]])
            x0[first_contact + begin + np.arange(6 * count)] = \
                np.linalg.lstsq(matrix, -wrench, rcond=None)[0]
