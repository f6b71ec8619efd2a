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
The default (``formulation: auto``): span weights where pointed, no row at force closure.

A force-closure stance (hands squeezing facing walls) can resist any wrench: its GIWC is
all of R^6, so its steps need no contact row at all, while span weights would be unbounded
along the squeeze and slow IPOPT down. Every other step is the ``span`` formulation's. The
choice is made per stance without any double description: force closure is shown by the
bound of :mod:`giwc_planner.cones.force_closure` (one NNLS and one SVD), pointedness by the
sign test there. A sequence that mixes walking and chimney stances therefore plans on span
weights alone; without force-closure stances this is exactly ``span``.
"""

from typing import Dict, Sequence

import numpy as np

from .base import Fill, Shape
from .span import SpanFormulation
from ...geometry.schedule import ContactSequence, StanceSchedule


class HybridFormulation(SpanFormulation):
    """``span`` rows at the steps whose stance is not force closure (``stance_data``)."""

    name = 'hybrid'

    def compute_stance_data(self, stances: Sequence[Sequence], cones) -> Dict:
        """Return whether each stance is force closure (``'closure'``), without faces."""
        return {'closure': [len(surfaces) > 1 and cones.is_force_closure(surfaces)
                            for surfaces in stances]}

    def compute_shape(self, sequence: ContactSequence, schedule: StanceSchedule,
                      stance_data: Dict) -> Shape:
        """Return the span shape, with rows -1 at force-closure steps and 0 elsewhere."""
        closure = stance_data['closure']
        return Shape(super().compute_shape(sequence, schedule, stance_data).width,
                     tuple(-1 if closure[s] else 0 for s in schedule.stance_of_step))

    def balance_steps(self, shape: Shape, num_steps: int) -> np.ndarray:
        """Return the steps whose stance is not force closure."""
        return np.flatnonzero(np.array(shape.rows) >= 0)

    def reported_name(self, shape: Shape) -> str:
        """Return ``'span'`` when no step is force closure (the problems are the same)."""
        return self.name if min(shape.rows, default=0) < 0 else 'span'

    def fill(self, shape: Shape, sequence: ContactSequence, schedule: StanceSchedule,
             stance_data: Dict, first_contact: int, lbx: np.ndarray, ubx: np.ndarray) -> Fill:
        """Fill as ``span``; fix the weights of force-closure steps at zero (no rows)."""
        fill = super().fill(shape, sequence, schedule, stance_data, first_contact, lbx, ubx)
        per_step = self.variables_per_slot * shape.width
        for k in np.flatnonzero(np.array(shape.rows) < 0):
            index = first_contact + per_step * k
            lbx[index:index + per_step] = ubx[index:index + per_step] = 0.0
            fill.local_spans[k] = []  # margin: inf, the cone is all of R^6
        return fill
