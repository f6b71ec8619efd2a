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
Redundant generators of a stance's span form, found without any LP.

A stance's span stacks, for every corner ``c`` of every surface, the generators
``(e, c x e)`` of its friction pyramid edges ``e`` (world frame, about the origin). Surfaces
with the same orientation and friction share their edges exactly, so many generators have
the same force part ``e``; among those, ``(e, c_i x e)`` is a conic combination of the
others of its group exactly when ``c_i x e`` is a *convex* combination of their ``c_j x e``
(the force parts must add up to ``e``). The torques ``c x e`` lie in the plane normal to
``e``, so this is a 2-D convex-hull test: a generator is kept when its point is a vertex of
the hull of its group (a vertex within :data:`VERTEX_ANGLE_TOLERANCE` of a straight angle
is dropped too, which changes the cone by rounding size only). Two feet side by side on
flat ground keep 16 of their 32 generators, feet on a box with a hand on its top 24 of 48.

Removing a generator that is a combination of others leaves the cone unchanged, so the
pruned span describes the same GIWC; only redundancy within a group of equal force parts
is detected (a sufficient test: the result may keep some redundant generators). The
planner fixes the weights of the pruned generators at zero, so IPOPT solves a smaller
problem with the same solution set.
"""

from typing import List, Sequence

import numpy as np

#: A point whose largest angular gap to the other points of its group exceeds pi by less
#: than this [rad] counts as inside the hull (on an edge, or a vertex this close to a
#: straight angle: dropping it changes the cone by rounding size only).
VERTEX_ANGLE_TOLERANCE = 1e-9
#: Two points of a group closer than this, relative to the larger of the group's largest
#: coordinate and 1, are one.
DUPLICATE_TOLERANCE = 1e-12


def _hull_vertices(points: np.ndarray, present: np.ndarray) -> np.ndarray:
    """
    Return which 2-D points are vertices of the convex hull of their group.

    Parameters
    ----------
    points : np.ndarray
        Shape (g, k, 2), ``g`` groups of up to ``k`` points.
    present : np.ndarray
        Shape (g, k), bool, which points exist (the others are padding).

    Returns
    -------
    np.ndarray
        Shape (g, k), bool; of equal points only the first can be a vertex.

    """
    scale = np.maximum(np.abs(np.where(present[..., None], points, 0.0)).max(axis=(1, 2)), 1.0)
    offsets = points[:, None, :, :] - points[:, :, None, :]  # [g, i, j] = point j - point i
    pairs = present[:, :, None] & present[:, None, :]
    same = pairs & (np.abs(offsets).max(axis=3) <= DUPLICATE_TOLERANCE * scale[:, None, None])
    first = present & ~np.any(np.tril(same, k=-1), axis=2)  # no equal point before it
    # From each point, the directions to the other distinct points; a vertex sees them
    # all within less than half a turn: some angular gap between them exceeds pi.
    seen = pairs & ~same & first[:, None, :]
    angles = np.where(seen, np.arctan2(offsets[..., 1], offsets[..., 0]), np.inf)
    angles.sort(axis=2)
    others = seen.sum(axis=2)
    with np.errstate(invalid='ignore'):
        inner = np.where(np.isfinite(angles[:, :, 1:]), np.diff(angles, axis=2), -np.inf)
    last = np.take_along_axis(angles, np.maximum(others - 1, 0)[..., None], axis=2)[..., 0]
    with np.errstate(invalid='ignore'):  # inf - inf where a point sees no other: others < 2
        wrap = angles[:, :, 0] + 2.0 * np.pi - last
    widest = np.maximum(inner.max(axis=2, initial=-np.inf), wrap)
    return first & ((others < 2) | (widest > np.pi + VERTEX_ANGLE_TOLERANCE))


def compute_redundant_generators(spans: Sequence[np.ndarray]) -> List[np.ndarray]:
    """
    Return, for each stance's span, which generators are combinations of the others.

    All stances are handled in one vectorized pass (a plan has tens of stances).

    Parameters
    ----------
    spans : sequence of np.ndarray
        Shapes (6, m_s): columns ``(f, tau)`` of each stance's span, world frame about the
        origin (any common scaling).

    Returns
    -------
    list of np.ndarray
        Shapes (m_s,), bool: ``True`` for a generator that can be dropped; dropping all of a
        stance's together leaves its cone unchanged.

    """
    sizes = [span.shape[1] for span in spans]
    if not sum(sizes):
        return [np.zeros(0, dtype=bool) for _ in spans]
    generators = np.hstack(spans)
    stance_of = np.repeat(np.arange(len(spans)), sizes)
    forces, torques = generators[:3].T, generators[3:].T
    count = len(forces)
    # Groups: same stance, exactly equal force parts. Sort, then cut where a key changes.
    keys = np.column_stack([stance_of, forces])
    order = np.lexsort(keys.T[::-1])
    starts = np.concatenate([[True], np.any(np.diff(keys[order], axis=0) != 0.0, axis=1)])
    group_of = np.empty(count, dtype=int)
    group_of[order] = np.cumsum(starts) - 1
    group_sizes = np.bincount(group_of)
    large = np.flatnonzero(group_sizes >= 3)  # 1 or 2 points are always hull vertices
    redundant = np.zeros(count, dtype=bool)
    if len(large):
        # Pad the large groups to one array: slot [g, r] is the r-th member of group g.
        members = order[np.isin(group_of[order], large)]
        group_index = np.searchsorted(large, group_of[members])
        rank = np.arange(len(members)) - np.searchsorted(group_index, group_index)
        present = np.zeros((len(large), group_sizes[large].max()), dtype=bool)
        present[group_index, rank] = True
        # c x e lies in the plane normal to e; dropping the coordinate where e is largest
        # maps that plane one-to-one and linearly onto a coordinate plane (hulls included).
        dropped = np.argmax(np.abs(forces[members]), axis=1)
        kept_axes = np.array([[1, 2], [0, 2], [0, 1]])[dropped]
        points = np.zeros(present.shape + (2,))
        points[group_index, rank] = np.take_along_axis(torques[members], kept_axes, axis=1)
        redundant[members] = ~_hull_vertices(points, present)[group_index, rank]
    return np.split(redundant, np.cumsum(sizes)[:-1])
