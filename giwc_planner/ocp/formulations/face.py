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
``face``: the report's formulation, ``U_giwc(stance(k)) w_k <= 0`` at every step (seed eq. 11).

Every stance's GIWC face form comes from :mod:`giwc_planner.cones` (double description,
proved exactly), and each step gets exactly its stance's rows, no padding (a padded row with
infinite bounds costs IPOPT as much as a real one); a force-closure stance has none. The
acceleration stays an explicit variable: with tens to hundreds of rows on each ``w_k``,
substituting it would couple consecutive velocities in every row and fill in the
factorization (see :mod:`giwc_planner.ocp.derivatives`).
"""

from typing import Dict, Sequence

import casadi as ca
import numpy as np

from .base import Fill, Formulation, Rows, Shape, Symbols
from .per_contact import normalize
from ..derivatives import compute_wrench_jacobian
from ..parameters import compute_block_diagonal_parameter
from ...geometry.schedule import ContactSequence, StanceSchedule


class FaceFormulation(Formulation):
    """GIWC face rows ``U w_k <= 0`` per step (``stance_data['faces']``: rows per stance)."""

    name = 'face'
    explicit_acceleration = True

    def compute_stance_data(self, stances: Sequence[Sequence], cones) -> Dict:
        """Return every stance's proved face rows (``'faces'``) and how it got them."""
        giwcs = [cones.get(surfaces) for surfaces in stances]
        return {'faces': [cone.faces for cone in giwcs],
                'methods': [cone.method for cone in giwcs]}

    def compute_shape(self, sequence: ContactSequence, schedule: StanceSchedule,
                      stance_data: Dict) -> Shape:
        """Return the face rows of every step."""
        faces = stance_data['faces']
        return Shape(0, tuple(len(faces[s]) for s in schedule.stance_of_step))

    def build_rows(self, symbols: Symbols, shape: Shape) -> Rows:
        """Write ``U w`` with ``U`` block diagonal, one block per step."""
        n = symbols.layout.num_steps
        faces, values = compute_block_diagonal_parameter('U', n + 1, np.array(shape.rows), 6)
        jacobian = ca.mtimes(faces, compute_wrench_jacobian(
            symbols.layout, symbols.positions, symbols.forces, symbols.inverse_gravity,
            symbols.dt))
        torque_index = (6 * np.arange(n + 1)[:, None] + 3 + np.arange(3)).ravel().tolist()

        def torque_weights(multipliers: ca.MX) -> ca.MX:
            return ca.mtimes(faces.T, multipliers[:faces.shape[0]])[torque_index]
        return Rows([ca.mtimes(faces, symbols.wrenches)], [values], 0, [], jacobian,
                    torque_weights, [('giwc', np.repeat(np.arange(n + 1), shape.rows))])

    def fill(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
             stance_data: Dict, first_contact: int, lbx: np.ndarray, ubx: np.ndarray) -> Fill:
        """Fill every step's face rows, ``-inf <= U w <= 0``."""
        fill = Fill()
        for k in range(schedule.num_steps + 1):
            rows = stance_data['faces'][schedule.stance_of_step[k]]
            fill.parameters.append(rows.ravel(order='F'))
            fill.unit_faces.append(normalize(rows))
            fill.lbg.append(np.full(len(rows), -np.inf))
            fill.ubg.append(np.zeros(len(rows)))
        return fill

    def compute_margins(self, shape: Shape, fill: Fill, contact: np.ndarray,
                        wrenches: np.ndarray) -> np.ndarray:
        """Return ``-max_i u_i . w_k`` over each step's unit rows (``inf`` without rows)."""
        margins = np.full(len(wrenches), np.inf)
        for k, rows in enumerate(fill.unit_faces):
            if len(rows):
                margins[k] = -np.max(rows @ wrenches[k])
        return margins
