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
Certify that a face form lists every facet of the cone it was computed from.

Given generators ``V`` (columns) of a pointed, full-dimensional cone ``C`` in R^n and faces
``U`` with ``U V <= 0`` (so ``C`` is inside ``P = {x : U x <= 0}``),
:func:`compute_ridge_residual` checks ``P = C`` without a second double description:

1. Every face is a facet of ``C``: its tight generators span a hyperplane. No two faces are
   the same facet.
2. Every ridge (an (n-2)-dimensional face) of every listed facet lies in a second listed
   face. In a polyhedral cone each ridge lies in exactly two facets, and the facet-ridge
   graph is connected: if a facet were missing, some listed neighbour would share a ridge
   with it and with no other listed face. So the list is complete and ``P = C``.

A facet's ridges are read off its tight generators (all (n-2)-subsets of a simplicial
facet; the facets of the (n-1)-dimensional cone they span otherwise). The cost is a few
vectorized linear-algebra passes, far below a second double description (0.5-35x faster on
stances of 2 to 4 contacts).
"""

from itertools import combinations
from typing import Optional

import cdd
import numpy as np

#: A generator is tight on a face when ``u . v >= -TIGHT_TOLERANCE`` (unit rows, columns).
TIGHT_TOLERANCE = 1e-9
#: A generator that is not tight must be at least this far inside every face (unit rows,
#: columns): incidences are then unambiguous. Float double description of nearly
#: degenerate stances (orientations 1e-8 to 1e-4 rad apart) leaves generators 1e-9 to 1e-6
#: inside faces, and its faces can be wrong in ways that fool both certificates; genuine
#: stances measured here keep every non-tight generator 6e-6 or more inside.
INCIDENCE_GAP = 1e-6
#: A generator is on a ridge when its distance to the ridge's plane is below this.
RIDGE_TOLERANCE = 1e-8
#: Facets with up to this many tight generators get their ridges by trying every subset;
#: larger ones by a small cddlib conversion.
SUBSET_MAX_MEMBERS = 8


def _pack_masks(incidence: np.ndarray) -> np.ndarray:
    """Pack a boolean (rows, k) incidence matrix into (rows, words) uint64 bit sets."""
    rows, k = incidence.shape
    words = (k + 63) // 64
    padded = np.zeros((rows, words * 64), dtype=bool)
    padded[:, :k] = incidence
    bits = padded.reshape(rows, words, 64).astype(np.uint64)
    return np.sum(bits << np.arange(64, dtype=np.uint64), axis=2, dtype=np.uint64)


#: For each row j of a 5 x 4 matrix, the 4x4 minor without it as a sum over the splits of
#: the remaining rows into pairs: (sign, pair of the first two columns, pair of the last).
_ROW_PAIRS = list(combinations(range(5), 2))
_MINOR_TERMS = []
for _removed in range(5):
    _r = [row for row in range(5) if row != _removed]
    _MINOR_TERMS.append([
        (sign, _ROW_PAIRS.index((_r[a], _r[b])), _ROW_PAIRS.index((_r[c], _r[d])))
        for sign, (a, b), (c, d) in ((1.0, (0, 1), (2, 3)), (-1.0, (0, 2), (1, 3)),
                                     (1.0, (0, 3), (1, 2)), (1.0, (1, 2), (0, 3)),
                                     (-1.0, (1, 3), (0, 2)), (1.0, (2, 3), (0, 1)))])


def _subset_cross_products(local: np.ndarray, subsets: np.ndarray) -> np.ndarray:
    """
    Return the generalized cross products of 4-column subsets of 5-vectors.

    Component ``j`` of the normal of columns ``(a, b, c, d)`` is ``(-1)^j`` times the 4x4
    minor without row ``j``; each minor is a sum of products of 2x2 minors of ``(a, b)``
    and of ``(c, d)`` (Laplace expansion on column pairs), and the 2x2 minors of every pair
    of columns are computed once for all subsets.

    Parameters
    ----------
    local : np.ndarray
        Shape (g, 5, t), columns per facet.
    subsets : np.ndarray
        Shape (c, 4), int, increasing column indices.

    Returns
    -------
    np.ndarray
        Shape (g, c, 5).

    """
    t = local.shape[2]
    first, second = np.triu_indices(t, 1)
    pair_of = np.zeros((t, t), dtype=int)
    pair_of[first, second] = np.arange(len(first))
    rows_a = np.array([a for a, _ in _ROW_PAIRS])
    rows_b = np.array([b for _, b in _ROW_PAIRS])
    # (g, pairs, 10): 2x2 minors of every column pair on every row pair.
    minors2 = (local[:, rows_a][:, :, first] * local[:, rows_b][:, :, second]
               - local[:, rows_b][:, :, first] * local[:, rows_a][:, :, second])
    minors2 = np.transpose(minors2, (0, 2, 1))
    upper = minors2[:, pair_of[subsets[:, 0], subsets[:, 1]]]  # (g, c, 10)
    lower = minors2[:, pair_of[subsets[:, 2], subsets[:, 3]]]
    normals = np.zeros(upper.shape[:2] + (5,))
    for row, terms in enumerate(_MINOR_TERMS):
        for sign, top, bottom in terms:
            normals[..., row] += sign * upper[..., top] * lower[..., bottom]
        if row % 2:
            normals[..., row] = -normals[..., row]
    return normals


def _hyperplane_bases(faces: np.ndarray) -> np.ndarray:
    """
    Return orthonormal bases of the hyperplanes orthogonal to unit rows (Householder).

    Parameters
    ----------
    faces : np.ndarray
        Shape (g, n), unit rows.

    Returns
    -------
    np.ndarray
        Shape (g, n - 1, n): rows 2..n of the reflection taking each face to +-e_1.

    """
    g, n = faces.shape
    sign = np.where(faces[:, 0] >= 0.0, 1.0, -1.0)
    w = faces.copy()
    w[:, 0] += sign
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    reflections = np.eye(n)[None, :, :] - 2.0 * w[:, :, None] * w[:, None, :]
    return reflections[:, 1:, :]


def _group_ridges(faces: np.ndarray, members: np.ndarray,
                  generators: np.ndarray) -> Optional[np.ndarray]:
    """
    Return the ridges of non-simplicial facets with ``t`` tight generators each.

    A facet's face of the cone is spanned by its ``t > n - 1`` tight generators; in
    coordinates of the facet's hyperplane it is an (n-1)-dimensional cone whose facets
    (the ridges) are spanned by n - 2 of them with all others on one side. Every
    (n-2)-subset is tried at once: its normal is the generalized cross product of its
    columns.

    Parameters
    ----------
    faces : np.ndarray
        Shape (g, n), the facets.
    members : np.ndarray
        Shape (g, t), int, their tight generators.
    generators : np.ndarray
        Shape (n, k).

    Returns
    -------
    np.ndarray or None
        Shape (r, k), bool, one row per ridge found; None if a facet's face is not
        (n-1)-dimensional.

    """
    g, t = members.shape
    n = faces.shape[1]
    local = np.einsum('gij,gjt->git', _hyperplane_bases(faces),
                      np.transpose(generators[:, members], (1, 0, 2)))  # (g, n-1, t)
    subsets = np.array(list(combinations(range(t), n - 2)))  # (c, n-2)
    if n == 6:
        minors = _subset_cross_products(local, subsets)  # (g, c, n-1)
    else:
        # Generalized cross product: component j is (-1)^j times the minor without row j.
        spans = np.transpose(local[:, :, subsets], (0, 2, 1, 3))  # (g, c, n-1, n-2)
        keep_rows = np.array([[r for r in range(n - 1) if r != row]
                              for row in range(n - 1)])
        minors = np.linalg.det(spans[:, :, keep_rows, :]) * (-1.0) ** np.arange(n - 1)
    norms = np.linalg.norm(minors, axis=-1)
    independent = norms > 1e-9
    normals = minors / np.where(independent, norms, 1.0)[..., None]
    dots = np.einsum('gcd,gdt->gct', normals, local)  # (g, c, t)
    one_side = (np.all(dots >= -RIDGE_TOLERANCE, axis=-1)
                | np.all(dots <= RIDGE_TOLERANCE, axis=-1))
    on_ridge = np.abs(dots) <= RIDGE_TOLERANCE  # (g, c, t)
    # The members span the facet's hyperplane (rank n - 1) iff some independent subset
    # leaves a member off its (n-2)-plane.
    if not np.all(np.any(independent & ~np.all(on_ridge, axis=-1), axis=1)):
        return None
    keep = independent & one_side  # (g, c)
    if not np.all(keep.any(axis=1)):
        return None
    facet_index, subset_index = np.nonzero(keep)
    ridges = np.zeros((len(facet_index), generators.shape[1]), dtype=bool)
    rows = np.repeat(np.arange(len(facet_index)), t)
    ridges[rows, members[facet_index].ravel()] = on_ridge[facet_index, subset_index].ravel()
    return ridges


def _facet_ridges_cdd(face: np.ndarray, members: np.ndarray,
                      generators: np.ndarray) -> Optional[np.ndarray]:
    """
    Return the ridges of one facet with many tight generators, computed by cddlib.

    Same result as :func:`_group_ridges` for one facet; cheaper when the facet has so many
    tight generators that trying every subset costs more than one small conversion.
    """
    basis = _hyperplane_bases(face.reshape(1, -1))[0]  # (n - 1, n)
    local = basis @ generators[:, members]  # (n - 1, t)
    rows = np.hstack([np.zeros((len(members), 1)), local.T])
    try:
        inequalities = cdd.copy_inequalities(cdd.polyhedron_from_matrix(
            cdd.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR)))
    except RuntimeError:
        return None
    normals = np.array(inequalities.array, dtype=float).reshape(-1, local.shape[0] + 1)[:, 1:]
    normals = normals[np.any(normals != 0.0, axis=1)]
    if inequalities.lin_set or not len(normals):
        return None  # the facet's face is not (n-1)-dimensional
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    ridges = np.zeros((len(normals), generators.shape[1]), dtype=bool)
    ridges[:, members] = np.abs(normals @ local) <= RIDGE_TOLERANCE
    return ridges


def has_ambiguous_incidence(values: np.ndarray) -> bool:
    """
    Return whether some generator is neither tight on a face nor clearly inside it.

    Parameters
    ----------
    values : np.ndarray
        Shape (m, k), ``u . v`` for unit faces ``u`` and unit generators ``v``.

    """
    return bool(np.any((values < -TIGHT_TOLERANCE) & (values > -INCIDENCE_GAP)))


def compute_ridge_residual(faces: np.ndarray, generators: np.ndarray) -> float:
    """
    Certify that ``faces`` lists every facet of the cone of ``generators``, by its ridges.

    Incidences must be unambiguous (:func:`has_ambiguous_incidence`). Each face must be a
    facet (its tight generators span a hyperplane) and no two faces the same facet. Then
    every ridge of every face must lie in a second listed face: a missing
    facet would leave the ridge it shares with a listed neighbour (the facet-ridge graph is
    connected) in one listed face only. Sound for a pointed, full-dimensional cone, and cheap:
    a simplicial facet's ridges are its generator subsets; the others are found by trying
    every (n-2)-subset of their tight generators, vectorized per facet size, or for facets
    with many tight generators by a small cddlib conversion in the facet's hyperplane.

    Parameters
    ----------
    faces : np.ndarray
        Shape (m, n), unit rows, each satisfied by every generator.
    generators : np.ndarray
        Shape (n, k), unit columns.

    Returns
    -------
    float
        0 when certified, ``inf`` when the check fails or cannot decide.

    """
    m, n = faces.shape
    if m < n:
        return float('inf')
    values = faces @ generators  # (m, k)
    if has_ambiguous_incidence(values):
        return float('inf')
    incidence = values >= -TIGHT_TOLERANCE
    counts = incidence.sum(axis=1)
    if np.any(counts < n - 1):
        return float('inf')
    masks = _pack_masks(incidence)
    if len(np.unique(masks, axis=0)) != m:
        return float('inf')  # the same facet twice would vouch for its own ridges
    ridge_blocks = []
    simplicial = np.nonzero(counts == n - 1)[0]
    if len(simplicial):
        members = np.nonzero(incidence[simplicial])[1].reshape(len(simplicial), n - 1)
        # n - 1 tight generators span the hyperplane iff, with the unit normal, they make
        # a nonsingular matrix (|det| is their (n-1)-volume).
        frames = np.concatenate([faces[simplicial][:, :, None],
                                 generators[:, members].transpose(1, 0, 2)], axis=2)
        if np.any(np.abs(np.linalg.det(frames)) <= 1e-9):
            return float('inf')
        # Drop one member at a time: the n - 1 ridges of each simplicial facet.
        ridges = np.repeat(incidence[simplicial], n - 1, axis=0)
        ridges[np.arange(len(ridges)), members.ravel()] = False
        ridge_blocks.append(ridges)
    for t in np.unique(counts[counts > n - 1]):
        group = np.nonzero(counts == t)[0]
        members = np.nonzero(incidence[group])[1].reshape(len(group), t)
        if t <= SUBSET_MAX_MEMBERS:
            blocks = [_group_ridges(faces[group], members, generators)]
        else:
            blocks = [_facet_ridges_cdd(faces[i], row, generators)
                      for i, row in zip(group, members)]
        if any(block is None for block in blocks):
            return float('inf')
        ridge_blocks += blocks
    ridges = np.vstack(ridge_blocks)  # (r, k)
    # A face holds a ridge when it is tight on all of the ridge's generators: count, per
    # ridge and face, the shared generators (exact small integers in float32).
    shared = ridges.astype(np.float32) @ incidence.T.astype(np.float32)  # (r, m)
    holders = np.count_nonzero(shared == ridges.sum(axis=1, dtype=np.float32)[:, None], axis=1)
    return 0.0 if np.all(holders >= 2) else float('inf')
