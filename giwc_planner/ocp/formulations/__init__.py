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
Constraint formulations of the CoM problem, one class per file.

All describe the same feasible set, the GIWC of every step's stance; they differ in cost:

- :class:`~.face.FaceFormulation` (``face``): the report's ``U_giwc w_k <= 0`` from the
  stance's proved face form (double description, :mod:`giwc_planner.cones.giwc`);
- :class:`~.span.SpanFormulation` (``span``): non-negative weights on every corner's
  pyramid edges, no double description;
- :class:`~.contact_wrench.ContactWrenchFormulation` (``contact_wrench``): one wrench per
  contact in its closed-form cone, no double description;
- :class:`~.hybrid.HybridFormulation` (``auto``, the default): ``span`` where the stance
  is pointed and no row where it is force closure (its GIWC is all of R^6), decided per
  stance without any double description. ``span`` was the fastest on every walk measured
  (``benchmarks/README.md``); on force-closure stances span weights are unbounded and
  IPOPT is several times slower, and no row at all is the exact constraint there.

Every plan is checked afterwards on the true geometry, independently of the formulation
(:mod:`giwc_planner.verify`).
"""

from typing import Dict, Type

from .base import Fill, Formulation, Rows, Shape, Symbols
from .contact_wrench import ContactWrenchFormulation
from .face import FaceFormulation
from .hybrid import HybridFormulation
from .span import SpanFormulation

__all__ = [
    'ContactWrenchFormulation',
    'FaceFormulation',
    'Fill',
    'Formulation',
    'FORMULATION_CLASSES',
    'HybridFormulation',
    'make_formulation',
    'Rows',
    'Shape',
    'SpanFormulation',
    'Symbols',
]

#: The class of each value of the ``formulation`` parameter.
FORMULATION_CLASSES: Dict[str, Type[Formulation]] = {
    'auto': HybridFormulation,
    'contact_wrench': ContactWrenchFormulation,
    'face': FaceFormulation,
    'span': SpanFormulation,
}


def make_formulation(name: str) -> Formulation:
    """Return the formulation of a ``formulation`` parameter value (``'auto'``: hybrid)."""
    return FORMULATION_CLASSES[name]()
