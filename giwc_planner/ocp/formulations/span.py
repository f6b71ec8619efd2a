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
``span``: non-negative weights on every contact's 16 corner pyramid edges.

``sum_j A_j V_surf_j lambda_kj + w_k = 0`` with ``lambda_kj >= 0`` (seed eq. 3-6 without the
double description): exact for any geometry, and the fastest formulation on every walk
measured. Generators that are combinations of their stance's others are fixed at zero
(:mod:`giwc_planner.cones.span_pruning`): IPOPT drops fixed variables, so it solves a smaller
problem with the same cones.
"""

from typing import Dict, Optional, Sequence

import numpy as np
from scipy.optimize import nnls

from .base import Fill, Rows, Shape, Symbols
from .per_contact import PerContactFormulation, SURFACE_GENERATORS
from ...cones.span_pruning import compute_redundant_generators
from ...cones.wrench_cone import compute_surface_span
from ...geometry.schedule import ContactSequence, StanceSchedule


class SpanFormulation(PerContactFormulation):
    """Generator weights per contact and balance rows (at :meth:`balance_steps`)."""

    name = 'span'
    variables_per_slot = SURFACE_GENERATORS

    def local_map(self, surface) -> np.ndarray:
        """Return the surface's span form (6, 16), surface frame at its center."""
        return compute_surface_span(surface)

    def build_rows(self, symbols: Symbols, shape: Shape) -> Rows:
        """Write the balance rows ``w_k + V_k lambda_k``."""
        rows, spans, values, steps = self.build_balance_rows(symbols, shape, 'V')
        return Rows([rows], [values], rows.shape[0], [spans], None,
                    self.torque_weights_of(steps, symbols.layout.num_steps),
                    [('balance', np.repeat(steps, 6))])

    def fill(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
             stance_data: Dict, first_contact: int, lbx: np.ndarray, ubx: np.ndarray) -> Fill:
        """Fill the world spans of the balance steps; weights >= 0, redundant ones 0."""
        n = schedule.num_steps
        fill = self.fill_slots(shape, sequence, schedule, first_contact, lbx, ubx, True)
        self._fix_redundant_generators(shape, schedule, fill.contact_maps, first_contact,
                                       lbx, ubx, stance_data.get('redundant'))
        steps = self.balance_steps(shape, n)
        per_step = SURFACE_GENERATORS * shape.width
        columns = (per_step * steps[:, None] + np.arange(per_step)).ravel()
        fill.parameters.append(fill.contact_maps[:, columns].ravel(order='F'))
        fill.lbg.append(np.zeros(6 * len(steps)))
        fill.ubg.append(np.zeros(6 * len(steps)))
        return fill

    def _fix_redundant_generators(self, shape: Shape, schedule: StanceSchedule,
                                  blocks: np.ndarray, first_contact: int, lbx: np.ndarray,
                                  ubx: np.ndarray, known: Optional[Sequence] = None):
        """
        Fix at zero the weights of generators that are combinations of their stance's others.

        The cone of every stance is unchanged (:mod:`giwc_planner.cones.span_pruning`);
        IPOPT drops fixed variables, so the problem it solves is smaller (box: its 6 stances
        keep 140 of their 240 generators).

        Parameters
        ----------
        shape : Shape
            The problem's shape (slots per step).
        schedule : StanceSchedule
            Stances per step.
        blocks : np.ndarray
            Shape (6, 16 slots (N + 1)), every step's generators in the world frame.
        first_contact : int
            Index of the first contact variable.
        lbx, ubx : np.ndarray
            Bounds of the decision vector, changed in place.
        known : sequence of np.ndarray, optional
            Per stance, the masks :func:`compute_redundant_generators` returns for its span
            (``stance_data['redundant']``, for a caller that computed them once for many
            problems on the same stances); computed here by default.

        """
        slots = shape.width
        per_step = SURFACE_GENERATORS * slots
        if known is None:
            first_steps = [int(np.argmax(schedule.stance_of_step == s))
                           for s in range(len(schedule.stances))]
            counts = [min(len(stance), slots) for stance in schedule.stances]
            spans = [blocks[:, per_step * k:per_step * k + SURFACE_GENERATORS * count]
                     for k, count in zip(first_steps, counts)]
            known = compute_redundant_generators(spans)
        redundant = np.zeros((len(schedule.stances), per_step), dtype=bool)  # padded
        for stance_index, mask in enumerate(known):
            redundant[stance_index, :len(mask)] = mask
        index = first_contact + np.flatnonzero(redundant[schedule.stance_of_step].ravel())
        lbx[index] = ubx[index] = 0.0

    def fill_contact_guess(self, x0: np.ndarray, shape: Shape, schedule: StanceSchedule,
                           fill: Fill, forces: np.ndarray, first_contact: int,
                           upper: np.ndarray):
        """
        Fit each balance step's weights to cancel the guess's wrench (NNLS).

        Weights fixed at zero (empty slots, pruned generators) are left out of the fit.
        """
        n = schedule.num_steps
        slots = shape.width
        per_slot = self.variables_per_slot
        num_state = 3 * (n + 1)
        torques = np.cross(x0[:num_state].reshape(n + 1, 3), forces)
        for k in self.balance_steps(shape, n):
            count = min(len(schedule.stances[schedule.stance_of_step[k]]), slots)
            if count == 0:
                continue
            begin = per_slot * slots * k
            matrix = fill.contact_maps[:, begin:begin + per_slot * count]
            wrench = np.concatenate([forces[k], torques[k]])
            index = first_contact + begin + np.arange(per_slot * count)
            usable = upper[index] > 0.0
            x0[index[usable]], _ = nnls(matrix[:, usable], -wrench)
