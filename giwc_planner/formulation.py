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

The three formulations describe the same feasible set; they differ in cost. ``face`` pays
a double description per new stance and then one row per GIWC face at every step, which
is cheap when the face forms are small: one contact (16 closed-form rows), two surfaces
that share one orientation (16-38 rows), or force closure (no row at all). With a third
contact or differently oriented surfaces the face forms grow to 50-300 rows and
``span`` (16 non-negative weights per contact, no double description) is 1.3-3x faster.
On force closure the reverse holds: ``span`` has unbounded weights (the squeeze) and takes
4-5x longer than ``face``. ``benchmarks/README.md`` has the measurements.
"""

from typing import Sequence

import numpy as np

from .contact import ContactSurface
from .giwc import is_force_closure

#: Surfaces whose rotation matrices differ by less than this (entrywise) share one
#: orientation.
SAME_ORIENTATION_TOLERANCE = 1e-9
#: Most contacts in a stance of one orientation whose face form counts as small.
SMALL_FACE_CONTACTS = 2


def _has_one_orientation(surfaces: Sequence[ContactSurface]) -> bool:
    first = surfaces[0].rotation
    return all(np.max(np.abs(surface.rotation - first)) <= SAME_ORIENTATION_TOLERANCE
               for surface in surfaces[1:])


def has_small_face_form(surfaces: Sequence[ContactSurface]) -> bool:
    """Return whether a stance's GIWC face form is cheap: see the module docstring."""
    if len(surfaces) <= 1:
        return True
    if len(surfaces) <= SMALL_FACE_CONTACTS and _has_one_orientation(surfaces):
        return True
    return is_force_closure(surfaces)


def choose_formulation(stances: Sequence[Sequence[ContactSurface]]) -> str:
    """
    Return ``'face'`` if every stance has a small face form, else ``'span'``.

    Parameters
    ----------
    stances : sequence of sequence of ContactSurface
        The active surfaces of each stance of the sequence.

    Returns
    -------
    str
        A formulation of :data:`giwc_planner.settings.FORMULATIONS`.

    """
    return 'face' if all(has_small_face_form(surfaces) for surfaces in stances) else 'span'
