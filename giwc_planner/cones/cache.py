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
Per-stance cache of GIWCs, reusing a cone across stances equal up to a rigid motion.

A regular walk repeats the same double support at every step, moved and turned: the
cache keys stances by their shape relative to one of their surfaces
(:func:`compute_canonical_stance`), computes the cone once in that frame and moves it
(:func:`transform_giwc`), re-checking the moved faces against the stance's own
generators.
"""

from collections import OrderedDict
import time
from typing import Dict, Sequence, Tuple

import numpy as np

from .double_description import normalize_rows
from .force_closure import is_force_closure
from .giwc import (compute_conditioned_span, compute_conditioning, compute_face_residual,
                   compute_giwc, compute_stance_span, FACE_TOLERANCE, Giwc)
from .wrench_cone import compute_wrench_transform
from ..exceptions import ConeError
from ..geometry.contact import compute_keys_at, ContactSurface

#: Surfaces whose normal's vertical component is within this of the largest are candidate
#: references of the canonical stance.
REFERENCE_TOLERANCE = 1e-9


def compute_canonical_stance(surfaces: Sequence[ContactSurface],
                             decimals: int = 9) -> Tuple[tuple, ContactSurface, list]:
    """
    Express a stance relative to one of its surfaces, chosen so the result is canonical.

    Two stances that differ by a rigid motion (every double support of a regular walk)
    get the same key, so their GIWC is computed once and moved.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance.
    decimals : int
        Rounding of relative poses in the key [m, -].

    Returns
    -------
    tuple
        The key, the reference surface, and the surfaces in the reference frame (sorted
        by key).

    """
    best = None
    centers = np.array([s.center for s in surfaces])  # (k, 3) [m], world
    rotations = np.array([s.rotation for s in surfaces])  # (k, 3, 3), surface to world
    # References: the surfaces with the most upward normal. The choice is invariant under
    # the motions a walk repeats stances by (translations, turns about the vertical), and
    # it keeps the world's horizontal plane exact in the local frame, where the cone is
    # proved on rounded geometry (feet side by side at one height stay exactly so).
    heights = rotations[:, 2, 2]
    candidates = np.flatnonzero(heights >= np.max(heights) - REFERENCE_TOLERANCE)
    for index in candidates:
        reference = surfaces[index]
        # Every surface in this reference's frame at once: R_r^T (c - c_r), R_r^T R.
        local_centers = (centers - centers[index]) @ rotations[index]
        local_rotations = np.einsum('ji,kjl->kil', rotations[index], rotations)
        # Keys first (cheap, no validation); surfaces are built for the winner only.
        keys = compute_keys_at(surfaces, local_centers, local_rotations, decimals)
        keyed = sorted((k, i) for i, k in enumerate(keys))
        key = tuple(k for k, _ in keyed)
        if best is None or key < best[0]:
            best = (key, reference, local_centers, local_rotations, [i for _, i in keyed])
    key, reference, local_centers, local_rotations, order = best
    local = [surfaces[i].moved(local_centers[i], local_rotations[i]) for i in order]
    return key, reference, local


def transform_giwc(cone: Giwc, rotation: np.ndarray, position: np.ndarray,
                   surfaces: Sequence[ContactSurface]) -> Giwc:
    """
    Move a GIWC computed in a local frame to the world frame, re-checking its faces.

    Parameters
    ----------
    cone : Giwc
        Cone of the stance expressed in the local frame (``rotation``, ``position``).
    rotation, position : np.ndarray
        Local-to-world rotation (3, 3) and local origin in the world [m] (3,).
    surfaces : sequence of ContactSurface
        The world-frame stance, to re-check the moved faces against its own generators.

    Returns
    -------
    Giwc
        The world-frame cone; same method and provenance, plus the re-check residual.

    Raises
    ------
    ConeError
        If the moved faces are violated by a world-frame generator.

    """
    start = time.perf_counter()
    local_to_world = compute_wrench_transform(rotation, position)
    faces = normalize_rows(cone.faces @ np.linalg.inv(local_to_world)).reshape(-1, 6)
    # A snapped cone describes its smaller snapped stance: check against that, moved.
    span = local_to_world @ cone.span if cone.method == 'snapped' \
        else -compute_stance_span(surfaces)
    residual = compute_face_residual(faces, normalize_rows(span.T).T)
    if residual > FACE_TOLERANCE:
        raise ConeError(f'moved GIWC violated by a generator by {residual:.3g}')
    return Giwc(faces, span, cone.method, cone.rows_raw, max(cone.face_residual, residual),
                cone.ray_residual, cone.time_s + time.perf_counter() - start, cone.notes,
                cone.faces_checked)


class GiwcCache:
    """
    Bounded least-recently-used cache of stance GIWCs.

    Two levels: the exact stance (same :meth:`ContactSurface.key` in any order) returns the
    same :class:`Giwc` object; a stance equal to a cached one up to a rigid motion reuses
    its cone, moved by :func:`transform_giwc`, so no double description runs again.

    Parameters
    ----------
    capacity : int
        Maximum number of stances kept at each level.
    arithmetic : str
        Passed to :func:`compute_giwc`.

    """

    def __init__(self, capacity: int = 256, arithmetic: str = 'auto'):
        self.capacity = int(capacity)
        self.arithmetic = arithmetic
        self._entries: 'OrderedDict[tuple, Giwc]' = OrderedDict()
        self._relative: 'OrderedDict[tuple, Giwc]' = OrderedDict()
        self._closure: 'OrderedDict[tuple, bool]' = OrderedDict()
        self.hits = 0
        self.relative_hits = 0
        self.misses = 0

    @staticmethod
    def _remember(entries: OrderedDict, key: tuple, cone: Giwc, capacity: int):
        entries[key] = cone
        while len(entries) > capacity:
            entries.popitem(last=False)

    def is_force_closure(self, surfaces: Sequence[ContactSurface]) -> bool:
        """
        Return whether a stance's contact wrenches positively span R^6 (no double description).

        The pointedness sign test decides most stances at once, the force-closure bound of
        :mod:`.force_closure` the others; answers are remembered per stance.
        """
        key = tuple(sorted(surface.key() for surface in surfaces))
        closure = self._closure.get(key)
        if closure is None:
            generators = compute_conditioned_span(surfaces, *compute_conditioning(surfaces))
            closure = is_force_closure(generators)
            self._remember(self._closure, key, closure, self.capacity)
        else:
            self._closure.move_to_end(key)
        return closure

    def get(self, surfaces: Sequence[ContactSurface]) -> Giwc:
        """Return the GIWC of ``surfaces``, computing a double description only if new."""
        key = tuple(sorted(surface.key() for surface in surfaces))
        cone = self._entries.get(key)
        if cone is not None:
            self._entries.move_to_end(key)
            self.hits += 1
            return cone
        relative_key, reference, local = compute_canonical_stance(surfaces)
        local_cone = self._relative.get(relative_key)
        if local_cone is None:
            self.misses += 1
            local_cone = compute_giwc(local, self.arithmetic)
            self._remember(self._relative, relative_key, local_cone, self.capacity)
        else:
            self._relative.move_to_end(relative_key)
            self.relative_hits += 1
        cone = transform_giwc(local_cone, reference.rotation, reference.center, surfaces)
        self._remember(self._entries, key, cone, self.capacity)
        return cone

    def __len__(self) -> int:
        """Return the number of cached stances."""
        return len(self._entries)

    def stats(self) -> Dict[str, int]:
        """Return hits (exact and up to a rigid motion), misses and size."""
        return {'hits': self.hits, 'relative_hits': self.relative_hits,
                'misses': self.misses, 'size': len(self)}
