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
Certify that a face form is not larger than the cone it was computed from.

Given generators ``V`` (columns) of a cone ``C`` and faces ``U`` with ``U V <= 0`` (so
``C`` is inside ``P = {x : U x <= 0}``), :func:`compute_vertex_residual` checks the reverse
inclusion ``P`` inside ``C`` without a second double description:

1. Cut both cones with the hyperplane ``c . x = 1``, ``c = -mean(U rows)``, which meets
   every ray of a pointed ``P`` once. ``P`` becomes a polytope ``Q``.
2. From every generator that is a vertex of ``Q``, follow each edge of ``Q`` (directions
   from the tangent cone of the tight faces) to the neighbouring vertex by a ratio test;
   the neighbour must lie in ``C`` (it is then a generator too, since a vertex of ``Q``
   inside ``C`` is a vertex of ``C``'s cut).
3. The generator vertices are then closed under adjacency; ``Q``'s vertex-edge graph is
   connected, so they are all of ``Q``'s vertices, ``Q`` is inside ``C`` and ``P = C``.

The residual is the largest relative distance of a neighbour to the generators (to the
nearest generator, or its NNLS distance to the cone when no generator is that close), in
cut-plane coordinates; ``inf`` means the walk met an unbounded edge, had no start, or the
cone is not pointed, and callers must fall back to another check. The cost is a few small
linear solves per generator, far below a second double description.
"""

from typing import List

import cdd
import numpy as np
from scipy.optimize import nnls

#: A face is tight at a point when its slack is above ``-TIGHT_TOLERANCE`` (cut coordinates).
TIGHT_TOLERANCE = 1e-9
#: Smallest ratio-test denominator considered moving along an edge.
RATE_TOLERANCE = 1e-12
#: A reached vertex this close to a generator (relative) needs no NNLS confirmation.
MATCH_TOLERANCE = 1e-9


def _compute_tangent_edges(tight_faces: np.ndarray, cut: np.ndarray) -> List[np.ndarray]:
    """
    Return the edge directions of ``{d : tight_faces d <= 0, cut . d = 0}``.

    Parameters
    ----------
    tight_faces : np.ndarray
        Shape (t, n), faces tight at a vertex (``t >= n - 1``, rank ``n - 1``).
    cut : np.ndarray
        Shape (n,), normal of the cut plane.

    Returns
    -------
    list of np.ndarray
        Edge directions, each shape (n,); an empty list if the tangent cone has a line or
        cddlib cannot compute it.

    """
    n = cut.shape[0]
    if tight_faces.shape[0] == n - 1:
        inverse = np.linalg.inv(np.vstack([tight_faces, cut]))
        return [-inverse[:, i] for i in range(n - 1)]
    rows = np.vstack([np.hstack([np.zeros((len(tight_faces), 1)), -tight_faces]),
                      np.hstack([[0.0], cut])])
    matrix = cdd.matrix_from_array(rows, lin_set=[len(tight_faces)],
                                   rep_type=cdd.RepType.INEQUALITY)
    try:
        generators = cdd.copy_generators(cdd.polyhedron_from_matrix(matrix))
    except RuntimeError:  # numerical inconsistency on a nearly degenerate vertex
        return []
    if generators.lin_set:
        return []
    return [np.array(row[1:], dtype=float) for row in generators.array if row[0] == 0.0]


def compute_vertex_residual(faces: np.ndarray, generators: np.ndarray) -> float:
    """
    Certify ``{x : faces x <= 0}`` is inside the cone spanned by ``generators``.

    Parameters
    ----------
    faces : np.ndarray
        Shape (m, n), rows already satisfied by every generator.
    generators : np.ndarray
        Shape (n, k), columns spanning the cone.

    Returns
    -------
    float
        Largest relative distance between a vertex of the cut face form and the nearest
        generator; ``inf`` if the walk cannot certify (see the module docstring).

    """
    m, n = faces.shape
    if m < n or np.linalg.matrix_rank(faces) < n:
        return float('inf')
    cut = -faces.mean(axis=0)
    cut /= np.linalg.norm(cut)
    heights = cut @ generators
    if np.min(heights) <= 1e-9 * np.max(np.abs(heights)):
        return float('inf')
    points = generators / heights  # (n, k), on the cut plane c . x = 1
    slacks = faces @ points  # (m, k), <= 0
    tight = slacks >= -TIGHT_TOLERANCE
    ranks = [np.linalg.matrix_rank(faces[tight[:, j]], tol=1e-9) if tight[:, j].sum() >= n - 1
             else 0 for j in range(points.shape[1])]
    queue = [j for j in range(points.shape[1]) if ranks[j] == n - 1]
    if not queue:
        return float('inf')
    worst = 0.0
    for j in queue:
        edges = _compute_tangent_edges(faces[tight[:, j]], cut)
        if not edges:
            return float('inf')
        for direction in edges:
            rates = faces @ direction
            moving = rates > RATE_TOLERANCE * np.linalg.norm(direction)
            if not np.any(moving):
                return float('inf')
            step = np.min(np.maximum(-slacks[moving, j], 0.0) / rates[moving])
            neighbour = points[:, j] + step * direction
            scale = max(1.0, float(np.max(np.abs(neighbour))))
            distance = float(np.min(np.max(np.abs(points - neighbour[:, None]), axis=0))) / scale
            if distance > MATCH_TOLERANCE:
                # Not a generator up to round-off: it must still lie in the cone.
                _, residual = nnls(points, neighbour)
                distance = min(distance, float(residual) / scale)
            worst = max(worst, distance)
    return worst
