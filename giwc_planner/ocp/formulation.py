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
Choice of the constraint formulation for a contact sequence (``formulation: auto``).

The three formulations describe the same feasible set; they differ in cost. ``span``
(16 non-negative weights per contact) needs no double description and solves as fast as
``face`` or faster on every walk measured here, so the cone computations ``face`` needs
first make it the slower one. The exception is force closure (hands squeezing facing
walls): the GIWC is all of R^6, ``face`` has no row at all for that stance, while
``span``'s weights are unbounded along the squeeze and IPOPT needs about 5x longer.
``benchmarks/README.md`` has the measurements.
"""

from typing import Callable, Optional, Sequence

import numpy as np

from ..cones.giwc import are_forces_pointed, compute_giwc, compute_stance_span, Giwc
from ..geometry.contact import ContactSurface


def is_force_pointed(surfaces: Sequence[ContactSurface]) -> bool:
    """Return whether the stance's unit contact forces pass :func:`are_forces_pointed`."""
    forces = compute_stance_span(surfaces)[:3]
    return are_forces_pointed(forces / np.linalg.norm(forces, axis=0))


def is_force_closure(surfaces: Sequence[ContactSurface],
                     cone_of: Optional[Callable[[Sequence[ContactSurface]], Giwc]] = None
                     ) -> bool:
    """
    Return whether a stance's GIWC is all of R^6.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance.
    cone_of : callable, optional
        Returns the stance's :class:`Giwc` (for example a planner's cache, so that the cone
        is computed once); default :func:`compute_giwc`. Called only when the cheap test
        :func:`is_force_pointed` cannot decide.

    """
    if len(surfaces) < 2 or is_force_pointed(surfaces):
        return False
    return (cone_of or compute_giwc)(surfaces).num_rows == 0


def choose_formulation(stances: Sequence[Sequence[ContactSurface]],
                       cone_of: Optional[Callable[[Sequence[ContactSurface]], Giwc]] = None
                       ) -> str:
    """
    Return ``'face'`` if some stance is force closure, else ``'span'``.

    Parameters
    ----------
    stances : sequence of sequence of ContactSurface
        The active surfaces of each stance of the sequence.
    cone_of : callable, optional
        See :func:`is_force_closure`.

    Returns
    -------
    str
        A formulation of :data:`giwc_planner.settings.FORMULATIONS`.

    """
    closure = any(is_force_closure(surfaces, cone_of) for surfaces in stances)
    return 'face' if closure else 'span'
