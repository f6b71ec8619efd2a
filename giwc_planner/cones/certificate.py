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
Proof that a face form is exactly the cone of a set of exact generators.

Let ``C = cone(G)`` be spanned by the exact integer generators ``G`` of
:mod:`giwc_planner.cones.exact_span` and let a double description (floating point, or anything
else) propose face rows. :func:`certify_face_form` either proves that the rows it returns
describe ``C`` exactly, ``P = {w : U w <= 0} = C``, or raises. Both directions:

(i) ``C`` inside ``P``: every returned row is an exact facet of ``C``. Its generators on the
    facet (its *members*) span a hyperplane exactly: five of them (the *pivots*, picked by
    pivoted Gram-Schmidt) are linearly independent, by a 5-volume far above its rounding
    error (or, below :data:`MIN_VOLUME`, by an exact null space of dimension 1 in FLINT),
    and where there are more than five members each other member is an exact integer
    combination of the pivots (at the generators' common scale, guessed in floating point
    and checked in exact integer arithmetic) or else FLINT's exact integer rank of all of
    them is 5. Every other generator lies strictly on one side of the hyperplane, and the row
    is oriented so that they satisfy ``u . g < 0``. Signs are decided in floating point
    only where the value is further from 0 than a bound on its rounding error: the row is
    the unit normal of the pivots computed in floating point, whose error is at most
    ``eps / sigma_5`` of the pivots (Wedin's theorem; the pivots span the same hyperplane
    as all members), or the exact normal rounded; closer values are settled in exact
    integer arithmetic (the exact normal of the pivots, FLINT).
(ii) ``P`` inside ``C``, that is every extreme ray of ``P`` is in ``C``: the list of facets is
    complete. In a pointed, full-dimensional polyhedral cone every ridge (face of dimension
    4) lies in exactly two facets and the facet-ridge graph is connected, so a list of true
    facets in which each ridge of each facet lies in a second listed facet contains every
    facet (a missing facet would have a listed neighbour whose shared ridge lies in one
    listed facet only). Then ``P`` has exactly the facets of ``C``, ``P = C``, and the
    extreme rays of ``P`` are generators of ``C``. The ridges of a facet with five members
    are its 4-subsets; those of a facet with more members (the rectangle's own facets are
    such) are its intersections with the other listed facets that have rank 4, and that
    this list of ridges is complete is proved by the same argument one dimension lower,
    down to 2-dimensional faces (which have exactly two rays, so two distinct listed rays
    are both): the closure is checked at every level, the last one being that each ray of
    each listed 2-face of a 3-face lies in a second listed 2-face of it (the 3-face's
    polygon closes up). That a facet of a face lies in a second listed face of the same
    parent is checked in a stronger form: the same member set is enumerated again among
    the facets of a second face of that parent (an enumerated facet is a subset of its
    face), counted by sorting. An intersection strictly inside another intersection of the
    same face is a face of that one, not a facet, and is dropped (dropping can only make
    the proof fail). A rank of at least ``d - 1`` of a ``d - 1``-face is read off
    ``d - 1`` of its members already known to be linearly independent where there are
    such (a subset of the pivots of a facet, of the members of a simplex face, or of the
    pivots of an earlier rank test); otherwise it is tested (``d - 1`` of its members with
    a float Gram determinant far above its rounding error, else FLINT's exact rank). A level
    whose faces are all simplices is checked on their subsets alone, and nothing below it
    is enumerated. Incidences are exact, so no tolerance enters (ii).

Pointedness is checked (the facet normals have rank 6); force-closure stances, whose cone
is all of R^6, are recognised earlier (:func:`giwc_planner.cones.giwc.compute_giwc`) and never
reach here. The only numbers not exact are the returned rows themselves: the unit normal
of a facet's pivots in floating point, within ``SIGN_FILTER / V`` of the exact one for
pivots of 5-volume ``V`` (in practice about ``1e-16 / V``), or the exact normal rounded to
a unit double row (relative error 1e-16 per entry).

What this means in the units of the planner: the certified cone is the exact cone of the
stance with its geometry rounded to about 1e-9 (see :mod:`giwc_planner.cones.exact_span`); in
the conditioned frame (forces, and torques over the stance radius) every ray of ``P`` is
within about 1e-9 of the true cone relative to its norm, that is 1e-9 body weights for the
gravito-inertial wrench of a robot at rest, four orders of magnitude below the solver's
constraint tolerance. A plan is then checked again on the true geometry by
:mod:`giwc_planner.verify.contact_forces`.
"""

from dataclasses import dataclass
import itertools
from typing import List, Optional, Tuple

import flint
import numpy as np

from .exact_span import ExactSpan
from ..exceptions import ConeError

#: A generator is a candidate member of a proposed face when ``u . g >= -CANDIDATE``
#: (unit row, unit generator). Only seeds the exact incidences: a wrong candidate set fails
#: the exact rank test, it is never accepted.
CANDIDATE_TOLERANCE = 1e-7
#: Gram determinant of exactly ``r`` unit columns above which they surely have rank ``r``
#: (then their smallest singular value is at least ``sqrt(1e-8 / r^(r-1))``, 1e-5 for 4).
GRAM_TOLERANCE = 1e-8
#: Volume of ``r`` unit columns below which they are taken as dependent (rounding level;
#: the exact geometry's near-degenerate faces have volumes orders of magnitude larger).
DEPENDENT_VOLUME = 1e-12
#: Five members of smaller 5-volume get their normal exactly (FLINT) instead.
MIN_VOLUME = 1e-6
#: Bound on the rounding error of ``u . g`` (unit ``g``) for ``u`` the exact normal rounded
#: to unit floating point (each entry within 1e-16 relative).
EXACT_SIGN_FILTER = 1e-14
#: Bound on the rounding error of ``u . g`` (unit ``g``) for the unit normal ``u`` of five
#: unit members of 5-volume ``V``: ``SIGN_FILTER / V``. Their smallest singular value is at
#: least ``V / 25``, and the computed normal is within about ``10 eps`` over it of the exact
#: one (Wedin); this is 20 times that.
SIGN_FILTER = 1e-12
#: Largest integer coefficient of the exact linear relations tried to prove a member on the
#: hyperplane of its face's pivots (:func:`_prove_by_relations`).
RELATION_COEFFICIENT = 1 << 20
#: Float coefficients of such a relation within this of integers are tried as those integers
#: (the integers are then checked exactly: a wrong guess only falls back to FLINT).
RELATION_ROUNDING = 1e-6
#: Faces of at most this many members try relations first (speed only: the large faces of
#: coplanar contacts rarely have integer ones, and FLINT's rank proves them at once).
RELATION_MEMBERS = 8
#: Fewest such faces for which relations are tried (speed only: fewer do not repay the
#: relations' fixed cost, about ten FLINT ranks).
RELATION_FACES = 10
#: Row pairs compared at once by :func:`_known_inside` (speed only: bounds its memory).
BLOCK_PAIRS = 1 << 16
#: Largest distance of two unit generators counted as the same ray (by
#: :func:`_compute_extreme`, when exactly parallel generators share their smallest face).
PARALLEL_TOLERANCE = 1e-9


class CertificateError(ConeError):
    """A proposed face form could not be proved to be the exact cone of the generators."""


@dataclass(frozen=True, eq=False)
class FaceCertificate:
    """
    A proved face form.

    Attributes
    ----------
    normals : np.ndarray
        Shape (m, 6), unit rows ``u`` of the exact facets, ``u @ g <= 0`` for every
        generator (same frame as the generators).
    incidence : np.ndarray
        Shape (m, k), bool, the generators on each facet (exact).
    extreme : np.ndarray
        Shape (k,), bool, the generators that are extreme rays of the cone (the facets
        holding them meet in their ray alone, by the exact incidences): the extreme rays of
        ``{U w <= 0}``.
    faces_checked : int
        Faces of every dimension whose facets were enumerated by the proof.

    """

    normals: np.ndarray
    incidence: np.ndarray
    extreme: np.ndarray
    faces_checked: int


def _to_unit(normal: List[int]) -> np.ndarray:
    """Return an exact integer vector as a unit float vector (no overflow)."""
    normal = [int(v) for v in normal]
    shift = max(max(abs(v) for v in normal).bit_length() - 60, 0)
    rounded = np.array([float(v >> shift) if v >= 0 else -float((-v) >> shift)
                        for v in normal])
    return rounded / np.linalg.norm(rounded)


def _exact_normal(columns: List[list], members: np.ndarray) -> Optional[list]:
    """Return the exact integer normal (fmpz) of the hyperplane spanned by ``members``."""
    basis, nullity = flint.fmpz_mat([columns[j] for j in members]).nullspace()
    if nullity != 1:
        return None
    return [basis[row, 0] for row in range(6)]


def _exact_dot(normal: list, column: list) -> flint.fmpz:
    """Return the exact dot product of two integer 6-vectors."""
    return sum(a * b for a, b in zip(normal, column))


def _pivoted_basis(stacked: np.ndarray, steps: int
                   ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Orthonormalize ``steps`` columns of each matrix, largest residual first (vectorized).

    Parameters
    ----------
    stacked : np.ndarray
        Shape (n, 6, t), columns per matrix (zero columns are padding).
    steps : int
        Columns to pick, at most ``t``.

    Returns
    -------
    tuple
        ``(basis, volume, pivots)``: shape (n, 6, steps) orthonormal columns spanning the
        picked ones, shape (n,) the product of the residual norms, that is the
        ``steps``-volume of the picked columns (the square root of their Gram
        determinant), and shape (n, steps) the picked column positions.

    """
    residual = stacked.copy()
    basis = np.zeros((len(stacked), 6, steps))
    volume = np.ones(len(stacked))
    rows = np.arange(len(stacked))
    pivots = np.zeros((len(stacked), steps), dtype=int)
    for step in range(steps):
        norms = np.sqrt(np.einsum('nit,nit->nt', residual, residual))  # (n, t)
        pivot = norms.argmax(axis=1)
        pivots[:, step] = pivot
        norm = norms[rows, pivot]
        volume *= norm
        direction = residual[rows, :, pivot] / np.where(norm > 0.0, norm, 1.0)[:, None]
        basis[:, :, step] = direction
        if step + 1 < steps:
            residual -= direction[:, :, None] * np.einsum('ni,nit->nt', direction,
                                                          residual)[:, None]
    return basis, volume, pivots


def _member_table(members: np.ndarray, width: int) -> np.ndarray:
    """Return each bool row's first ``width`` member indices (n, width), padded with -1."""
    rows, cols = members.nonzero()
    sizes = np.count_nonzero(members, axis=1)
    if len(members) and sizes.min() == width == sizes.max():  # rows of ``width`` each
        return cols.reshape(-1, width)
    table = np.full((len(members), width), -1)
    slots = np.arange(len(rows)) - (sizes.cumsum() - sizes).repeat(sizes)
    kept = slots < width
    table[rows[kept], slots[kept]] = cols[kept]
    return table


def _stack_members(table: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """Return the unit columns of a member table (n, t), shape (n, 6, t), zero padded."""
    padded = np.zeros((unit.shape[1] + 1, 6))  # padding (-1) picks the zero row
    padded[:-1] = unit.T
    return padded[table].transpose(0, 2, 1)


def _prove_exact_normals(rows: np.ndarray, table: np.ndarray, pivots: np.ndarray,
                         counts: np.ndarray, span: ExactSpan) -> dict:
    """
    Prove in FLINT that the members of faces ``rows`` span a hyperplane exactly.

    The exact null space of a face's five pivots must be 1-dimensional and every other
    member orthogonal to it.

    Returns
    -------
    dict
        ``{face: exact integer normal}``.

    """
    exact = {}
    for row in rows:
        members = table[row, :counts[row]]
        normal = _exact_normal(span.columns, pivots[row])
        if normal is None or any(_exact_dot(normal, span.columns[j]) != 0
                                 for j in np.setdiff1d(members, pivots[row])):
            raise CertificateError(f'the {counts[row]} generators of a proposed face do not '
                                   'lie on one hyperplane exactly')
        exact[row] = normal
    return exact


def _prove_rank_five(rows: np.ndarray, table: np.ndarray, counts: np.ndarray,
                     span: ExactSpan):
    """
    Prove by FLINT's exact integer rank that the members of faces ``rows`` have rank 5.

    Raises
    ------
    CertificateError
        If some face's members do not.

    """
    columns = span.columns
    for members, count in zip(table[rows].tolist(), counts[rows].tolist()):
        if flint.fmpz_mat([columns[j] for j in members[:count]]).rank() != 5:
            raise CertificateError(f'the {count} generators of a proposed face do not '
                                   'lie on one hyperplane exactly')


def _pack_integers(columns: List[list], slot: int, scales: List[int]) -> np.ndarray:
    """
    Return each integer 6-vector times its scale as one integer, entry ``e`` at ``slot * e``.

    A sum of such integers is 0 exactly when the same sum of the vectors is, provided its
    entries are below ``2**(slot - 1)`` in magnitude (balanced digits in base ``2**slot``
    are unique). Shape (n,), Python integers (dtype object).
    """
    packed = np.empty(len(columns), dtype=object)
    one, two, three, four, five = (slot * entry for entry in range(1, 6))
    integers = [[int(v) for v in column] for column in columns]  # faster than fmpz
    packed[:] = [(a + (b << one) + (c << two) + (d << three) + (e << four) + (f << five))
                 * int(scale) for (a, b, c, d, e, f), scale in zip(integers, scales)]
    return packed


def _solve_upper(upper: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve upper triangular systems (p, r, r) for right sides (p, r) by back substitution."""
    solution = np.zeros_like(rhs)
    for row in range(rhs.shape[1] - 1, -1, -1):
        solution[:, row] = (rhs[:, row] - np.einsum('pt,pt->p', upper[:, row, row + 1:],
                                                    solution[:, row + 1:])) / upper[:, row, row]
    return solution


def _relation_guesses(rows: np.ndarray, table: np.ndarray, pivots: np.ndarray,
                      basis: np.ndarray, span: ExactSpan, norms: np.ndarray):
    """
    Guess integer coefficients expressing each extra member of faces ``rows`` by its pivots.

    Solves ``g_j = sum_i c_i g_i`` (generators at the common scale, norms ``norms``, (k,))
    in floating point, in the face's orthonormal pivot basis ``basis`` (m, 6, 5), and
    rounds.

    Returns
    -------
    tuple
        ``(face, extra, coefficients, integral)``: per (face, extra member) pair, the face
        (p,), the member (p,), the rounded coefficients (p, 5) and whether they are
        integers within :data:`RELATION_ROUNDING` and :data:`RELATION_COEFFICIENT`.

    """
    members = table[rows]
    extra = (members >= 0) & ~(members[:, :, None] == pivots[rows][:, None, :]).any(axis=2)
    index, slot = extra.nonzero()
    face, member = rows[index], members[index, slot]
    # The pivots in their own orthonormal basis: upper triangular (r, 5, 5) in pivot order.
    upper = np.matmul(basis[rows].transpose(0, 2, 1), span.unit.T[pivots[rows]].transpose(0, 2, 1))
    rhs = np.einsum('pis,ip->ps', basis[face], span.unit[:, member])
    scaled = _solve_upper(upper[index], rhs)
    pivot = pivots[face]  # (p, 5)
    coefficients = scaled * norms[member][:, None] / norms[pivot]
    rounded = coefficients.round()
    integral = np.all((np.abs(coefficients - rounded) <= RELATION_ROUNDING)
                      & (np.abs(rounded) <= RELATION_COEFFICIENT), axis=1)
    return face, member, rounded.astype(np.int64), integral


def _scaled_norms(span: ExactSpan) -> np.ndarray:
    """Return the float norms (k,) of the generators at their common scale."""
    return np.linalg.norm(np.array(span.columns, dtype=float), axis=1) \
        * np.array([float(scale) for scale in span.scales])


def _prove_by_relations(rows: np.ndarray, table: np.ndarray, pivots: np.ndarray,
                        basis: np.ndarray, span: ExactSpan) -> np.ndarray:
    """
    Return which faces ``rows`` have every member in the span of their pivots, exactly.

    A member ``g_j`` is proved there by an exact integer relation ``g_j = sum_i c_i g_i``
    over the pivots at the common scale of ``span.scales`` (the rectangle's corners and
    edges satisfy such relations with coefficients 0 and +-1): the coefficients are
    guessed in floating point, rounded, and the relation is checked in exact integer
    arithmetic, all six entries at once as one integer (:func:`_pack_integers`, entries
    below ``2**(slot - 1)`` as ``|c_i| <= RELATION_COEFFICIENT``).

    Returns
    -------
    np.ndarray
        Shape (len(rows),), bool; False where some relation is not integral or not exact
        (left to FLINT's rank).

    """
    proved = np.zeros(len(table), dtype=bool)
    if span.scales is None or not len(rows):
        return proved[rows]
    norms = span.norms if span.norms is not None else _scaled_norms(span)
    face, member, coefficients, integral = _relation_guesses(rows, table, pivots, basis, span,
                                                             norms)
    proved[rows] = True
    proved[face[~integral]] = False
    pairs = proved[face].nonzero()[0]
    if not len(pairs):
        return proved[rows]
    # Entries are at most the columns' norms (float, within 1e-15 relative: 2 bits spare).
    bits = int(np.ceil(np.log2(norms.max()))) + 2
    packed = _pack_integers(span.columns, bits + RELATION_COEFFICIENT.bit_length() + 4,
                            span.scales)
    totals = (coefficients[pairs].astype(object) * packed[pivots[face[pairs]]]).sum(axis=1)
    proved[face[pairs][totals != packed[member[pairs]]]] = False
    return proved[rows]


def _compute_normals(candidates: np.ndarray, span: ExactSpan):
    """
    Return each face's unit normal, the error bound of its signs, exact normals, pivots.

    Five members (the pivots, picked by pivoted Gram-Schmidt) of 5-volume above
    :data:`MIN_VOLUME` give the normal in floating point, with sign bound
    ``SIGN_FILTER / volume``; where there are more members, they must span the pivots'
    hyperplane: each one by an exact integer relation with the pivots
    (:func:`_prove_by_relations`, faces of at most :data:`RELATION_MEMBERS`, if
    :data:`RELATION_FACES` or more), or else FLINT's exact rank of all of them is 5. Pivots
    of smaller volume get their exact normal from FLINT (a 1-dimensional exact null
    space, which also proves them independent), every other member checked exactly
    against it, rounded to floating point, with sign bound :data:`EXACT_SIGN_FILTER`.

    Returns
    -------
    tuple
        Unit normals (m, 6), sign bounds (m,), ``{face: exact integer normal}`` and the
        pivots' generator indices (m, 5), linearly independent.

    Raises
    ------
    CertificateError
        If a face has fewer than five members or they do not span a hyperplane exactly.

    """
    counts = candidates.sum(axis=1)
    if (counts < 5).any():
        raise CertificateError('a proposed face holds fewer than 5 generators')
    table = _member_table(candidates, int(counts.max()))
    basis, volume, positions = _pivoted_basis(_stack_members(table, span.unit), 5)
    pivots = np.take_along_axis(table, positions, axis=1)
    # The normal: the coordinate axis e_a with the largest part off the basis (the smallest
    # row norm |B_a|, as |e_a - B B_a|^2 = 1 - |B_a|^2), projected off it.
    rows = np.arange(len(candidates))
    axis = np.einsum('nas,nas->na', basis, basis).argmin(axis=1)
    normals = -np.einsum('nis,ns->ni', basis, basis[rows, axis])
    normals[rows, axis] += 1.0
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    bounds = SIGN_FILTER / np.maximum(volume, MIN_VOLUME)
    small = volume <= MIN_VOLUME
    exact = _prove_exact_normals(small.nonzero()[0], table, pivots, counts, span)
    for row, normal in exact.items():
        normals[row] = _to_unit(normal)
        bounds[row] = EXACT_SIGN_FILTER
    larger = (~small & (counts > 5)).nonzero()[0]
    tried = larger[counts[larger] <= RELATION_MEMBERS]
    proved = np.zeros(len(candidates), dtype=bool)
    if len(tried) >= RELATION_FACES:
        proved[tried] = _prove_by_relations(tried, table, pivots, basis, span)
    _prove_rank_five(larger[~proved[larger]], table, counts, span)
    return normals, bounds, exact, pivots


def _orient(candidates: np.ndarray, normals: np.ndarray, bounds: np.ndarray, exact: dict,
            pivots: np.ndarray, span: ExactSpan) -> np.ndarray:
    """
    Decide every generator's side of every face exactly; orient the normals in place.

    Values within a face's sign bound are decided by the exact normal of its pivots
    (computed here where ``exact`` lacks it).

    Returns
    -------
    np.ndarray
        Shape (m, k), bool, the exact incidences.

    Raises
    ------
    CertificateError
        If a face has generators on both sides or none off it.

    """
    values = normals @ span.unit
    incidence = candidates.copy()
    undecided = ~candidates & (np.abs(values) <= bounds[:, None])
    for face, generator in zip(*undecided.nonzero()):
        if face not in exact:
            exact[face] = _exact_normal(span.columns, pivots[face])
        normal = exact[face]
        value = _exact_dot(normal, span.columns[generator])
        if value == 0:
            incidence[face, generator] = True
        else:
            direction = float(normals[face] @ _to_unit(normal))
            values[face, generator] = float(np.sign(value) * np.sign(direction))
    off = np.where(incidence, 0.0, values)
    positive = (off > 0.0).any(axis=1)
    negative = (off < 0.0).any(axis=1)
    if (positive & negative).any():
        raise CertificateError('a proposed face has generators on both of its sides')
    if not (positive | negative).all():
        raise CertificateError('every generator lies on a proposed face: the cone is flat')
    normals[positive] *= -1.0
    return incidence


def _pack(members: np.ndarray) -> np.ndarray:
    """Pack bool rows (n, k) into uint64 words (n, W): generator j is bit j % 64 of j // 64."""
    words = max(1, (members.shape[1] + 63) // 64)
    padded = np.zeros((len(members), 64 * words), dtype=bool)
    padded[:, :members.shape[1]] = members
    return np.packbits(padded, axis=1, bitorder='little').view(np.uint64)


def _unpack(words: np.ndarray, k: int) -> np.ndarray:
    """Return the bool rows (n, k) of packed words."""
    return np.unpackbits(words.view(np.uint8), axis=1, bitorder='little')[:, :k].astype(bool)


def _count(words: np.ndarray) -> np.ndarray:
    """Return the number of members of each packed row."""
    if words.shape[1] == 1:
        return np.bitwise_count(words[:, 0]).astype(np.int64)
    return np.bitwise_count(words).sum(axis=1, dtype=np.int64)


def _known_inside(words: np.ndarray, known: np.ndarray, size: int
                  ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Find, for each packed row of ``words`` (r, W), a row of ``known`` (n, W) sharing ``size``+.

    Returns
    -------
    tuple
        Shape (r,) bool, whether there is one, and shape (r,) int, the first such row.
        Rows are compared in blocks of at most :data:`BLOCK_PAIRS` pairs (bounded memory).

    """
    hit = np.zeros(len(words), dtype=bool)
    which = np.zeros(len(words), dtype=int)
    step = max(1, BLOCK_PAIRS // max(len(known), 1))
    for start in range(0, len(words), step):
        common = np.bitwise_count(words[start:start + step, None, :] & known[None, :, :])
        inside = common.sum(axis=2, dtype=np.int64) >= size  # (block, n)
        hit[start:start + step] = inside.any(axis=1)
        which[start:start + step] = inside.argmax(axis=1)
    return hit, which


def _stable_order(keys: np.ndarray) -> np.ndarray:
    """Return a stable sorting permutation of int keys (n,), without sorting sorted keys."""
    if len(keys) < 2 or (keys[1:] >= keys[:-1]).all():
        return np.arange(len(keys))
    return np.argsort(keys, kind='stable')


def _sort_rows(keys: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Sort the rows of a uint64 array (n, c), stably.

    Returns
    -------
    tuple
        ``(order, starts)``: the sorting permutation (n,) and a bool mask (n,) of the
        sorted positions that start a run of equal rows.

    """
    starts = np.ones(len(keys), dtype=bool)
    if keys.shape[1] > 1:
        order = np.lexsort(keys.T[::-1])
        ordered = keys[order]
        starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    else:
        order = np.argsort(keys[:, 0], kind='stable')
        ordered = keys[order, 0]
        np.not_equal(ordered[1:], ordered[:-1], out=starts[1:])
    return order, starts


def _prefixed(prefix: np.ndarray, words: np.ndarray, k: int) -> np.ndarray:
    """
    Return rows keyed by a non-negative int ``prefix`` (n,) and packed words (n, W).

    One uint64 column ``prefix << k | word`` where that fits (one word, ``prefix`` below
    ``2**(64 - k)``), else the prefix as a leading column: shape (n, 1) or (n, 1 + W).
    """
    if words.shape[1] == 1 and k < 64 and (not len(prefix) or int(prefix.max()) < 1 << (64 - k)):
        return (prefix[:, None].astype(np.uint64) << np.uint64(k)) | words
    return np.concatenate([prefix[:, None].astype(np.uint64), words], axis=1)


def _first_rows(words: np.ndarray) -> np.ndarray:
    """Return, for each packed row, the index of the first row equal to it."""
    if not len(words):
        return np.zeros(0, dtype=int)
    order, starts = _sort_rows(words)
    first = np.empty(len(words), dtype=int)
    first[order] = order[starts][starts.cumsum() - 1]
    return first


def _first_mask(words: np.ndarray) -> np.ndarray:
    """Return whether each packed row is the first row equal to it (n,), bool."""
    mask = np.zeros(len(words), dtype=bool)
    if len(words):
        order, starts = _sort_rows(words)  # stable: a run starts at its first row
        mask[order[starts]] = True
    return mask


def _all_repeated(keys: np.ndarray) -> bool:
    """Return whether every row of a uint64 array (n, c) occurs at least twice."""
    if not len(keys):
        return True
    if keys.shape[1] == 1:  # sorted values: each equals its left or its right neighbour
        ordered = np.sort(keys[:, 0])
        same = ordered[1:] == ordered[:-1]
        return len(keys) > 1 and bool(same[0] & same[-1] & (same[1:] | same[:-1]).all())
    _, starts = _sort_rows(keys)
    return bool(np.diff(np.append(starts.nonzero()[0], len(keys))).min() >= 2)


def _bits(indices: np.ndarray, words: int) -> np.ndarray:
    """Return packed rows (n, words) holding the distinct generator indices of each row (n, r)."""
    if words == 1:  # padding (-1) adds no bit
        bits = np.left_shift(np.uint64(1), np.maximum(indices, 0).astype(np.uint64))
        return np.bitwise_or.reduce(np.where(indices >= 0, bits, np.uint64(0)), axis=1,
                                    keepdims=True)
    packed = np.zeros((len(indices), words), dtype=np.uint64)
    bits = np.left_shift(np.uint64(1), (indices % 64).astype(np.uint64))
    for word in range(words):
        packed[:, word] = np.sum(np.where(indices // 64 == word, bits, np.uint64(0)), axis=1,
                                 dtype=np.uint64)  # distinct bits: the sum is their union
    return packed


def _has_rank(words: np.ndarray, rank: int, span: ExactSpan,
              dependent_volume: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return, per packed row of members, whether their generators have rank >= ``rank``.

    True in floating point when ``rank`` of them have a Gram determinant above
    :data:`GRAM_TOLERANCE` (far above its rounding error): first every ``rank``-subset of
    a row of at most ``rank + 1`` members (one batched determinant), then for the other
    rows ``rank`` picked by pivoted Gram-Schmidt. False when the volume of the picked ones
    is below ``dependent_volume`` (rounding level), which at worst drops a true face and
    makes the proof fail; FLINT's exact rank in between.

    Returns
    -------
    tuple
        Shape (n,) bool, the answers, and shape (n, W) packed, members proved linearly
        independent: the ``rank`` picked ones where floating point decided, none otherwise.

    """
    independent = np.zeros_like(words)
    counts = _count(words)
    result = np.zeros(len(words), dtype=bool)
    if not (counts >= rank).any():
        return result, independent
    members = _unpack(words, span.num_generators)
    small = ((counts >= rank) & (counts <= rank + 1)).nonzero()[0]
    if len(small):
        k = span.num_generators
        gram = np.zeros((k + 1, k + 1))  # padding (-1) is a zero column: determinant 0
        gram[:k, :k] = span.unit.T @ span.unit
        subsets = _member_table(members[small], rank + 1)[:, _subsets(rank + 1, rank)]
        dets = np.linalg.det(gram[subsets[..., :, None], subsets[..., None, :]])  # (s, r+1)
        best = dets.argmax(axis=1)
        surely = dets[np.arange(len(small)), best] > GRAM_TOLERANCE
        result[small[surely]] = True
        independent[small[surely]] = _bits(subsets[surely, best[surely]], words.shape[1])
    rows = ((counts >= rank) & ~result).nonzero()[0]
    if not len(rows):
        return result, independent
    members = members[rows]
    table = _member_table(members, int(counts[rows].max()))
    _, volume, positions = _pivoted_basis(_stack_members(table, span.unit), rank)
    surely = volume ** 2 > GRAM_TOLERANCE
    result[rows] = surely
    independent[rows[surely]] = _bits(np.take_along_axis(table[surely], positions[surely],
                                                         axis=1), words.shape[1])
    for row in (~surely & (volume > dependent_volume)).nonzero()[0]:
        columns = [span.columns[j] for j in members[row].nonzero()[0]]
        result[rows[row]] = flint.fmpz_mat(columns).rank() >= rank
    return result, independent


def _subsets(count: int, size: int) -> np.ndarray:
    """Return the ``size``-subsets of ``range(count)`` as rows (C(count, size), size)."""
    if (count, size) not in _SUBSETS:
        _SUBSETS[count, size] = np.array(list(itertools.combinations(range(count), size)),
                                         dtype=int).reshape(-1, size)
    return _SUBSETS[count, size]


_SUBSETS = {}


def _pairs_within(group: np.ndarray, rows: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Pair each of ``rows`` with every other row of equal ``group`` (n,).

    Returns
    -------
    tuple
        ``(index, partner)``: positions into ``rows`` and the partner row of each pair.

    """
    order = _stable_order(group)
    starts = group[order].searchsorted(group[rows])
    sizes = group[order].searchsorted(group[rows], side='right') - starts
    index = np.arange(len(rows)).repeat(sizes)
    offsets = np.arange(len(index)) - (sizes.cumsum() - sizes).repeat(sizes)
    partner = order[starts.repeat(sizes) + offsets]
    keep = partner != rows[index]
    return index[keep], partner[keep]


def _sibling_intersections(faces: np.ndarray, group: np.ndarray, rows: np.ndarray,
                           size: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Intersect each of ``rows`` with every other face of its group; keep those of ``size``+.

    Returns
    -------
    tuple
        ``(owner, sibling, intersections)``: the face of ``rows`` (p,), the other face
        (p,) and their packed common members (p, W), pair by pair, owners in the order of
        ``rows``.

    """
    if not (group != group[0]).any():  # one group: every face is a sibling, as a table
        common = faces[rows][:, None, :] & faces[None, :, :]  # (r, n, W)
        keep = np.bitwise_count(common).sum(axis=2, dtype=np.int64) >= size
        keep[np.arange(len(rows)), rows] = False
        index, sibling = keep.nonzero()
        return rows[index], sibling, common[index, sibling]
    index, sibling = _pairs_within(group, rows)
    owner = rows[index]
    common = faces[owner] & faces[sibling]
    keep = _count(common) >= size
    return owner[keep], sibling[keep], common[keep]


def _are_maximal(words: np.ndarray, owner: np.ndarray, rows: np.ndarray) -> np.ndarray:
    """
    Return whether each of ``rows`` lies strictly inside no other row of the same owner.

    Parameters
    ----------
    words : np.ndarray
        Shape (p, W), packed member sets.
    owner : np.ndarray
        Shape (p,), int, the face each belongs to.
    rows : np.ndarray
        Shape (r,), int, the rows asked about.

    Returns
    -------
    np.ndarray
        Shape (r,), bool.

    """
    index, partner = _pairs_within(owner, rows)
    inner, outer = words[rows[index]], words[partner]
    inside = ((inner & outer) == inner).all(axis=1) & (inner != outer).any(axis=1)
    maximal = np.ones(len(rows), dtype=bool)
    maximal[index[inside]] = False
    return maximal


def _drop_each_member(faces: np.ndarray, dim: int, k: int) -> np.ndarray:
    """Return the packed subsets (n dim, W) of ``dim``-member faces missing one member each."""
    if faces.shape[1] == 1:  # drop the lowest remaining member, dim times
        rest, subsets = faces[:, 0].copy(), np.empty((len(faces), dim), dtype=np.uint64)
        for slot in range(dim):
            lowest = rest & (~rest + np.uint64(1))
            subsets[:, slot] = faces[:, 0] ^ lowest
            rest ^= lowest
        return subsets.reshape(-1, 1)
    _, cols = _unpack(faces, k).nonzero()  # dim members per face, row by row
    subsets = faces.repeat(dim, axis=0)
    rows = np.arange(len(subsets))
    subsets[rows, cols // 64] ^= np.left_shift(np.uint64(1), (cols % 64).astype(np.uint64))
    return subsets


def _intersection_facets(faces: np.ndarray, independent: np.ndarray, group: np.ndarray,
                         dim: int, other: np.ndarray, span: ExactSpan,
                         dependent_volume: float
                         ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Return the facets of faces ``other``: intersections with their siblings of rank dim - 1.

    The rank is read off ``dim - 1`` members known to be independent in either face, or
    else in any face of the level, where there are such; an intersection strictly inside
    another one of the same face is not a facet of it (it is a face of that smaller face)
    and is dropped; the rest are tested by :func:`_has_rank`.

    Returns
    -------
    tuple
        ``(facets, owner, independent)``, as :func:`_enumerate_facets`.

    """
    owner, sibling, intersections = _sibling_intersections(faces, group, other, dim - 1)
    keyed = _prefixed(owner, intersections, span.num_generators)
    distinct = _first_mask(keyed).nonzero()[0]
    owner, sibling, intersections = owner[distinct], sibling[distinct], intersections[distinct]
    known = intersections & independent[owner]
    ranked = _count(known) >= dim - 1
    known_sibling = intersections & independent[sibling]
    by_sibling = ~ranked & (_count(known_sibling) >= dim - 1)
    known[by_sibling] = known_sibling[by_sibling]
    ranked |= by_sibling
    rest = (~ranked).nonzero()[0]
    if len(rest):  # dim - 1 members known independent in any face of the level
        hit, which = _known_inside(intersections[rest], independent, dim - 1)
        if hit.any():
            found = rest[hit]
            known[found] = intersections[found] & independent[which[hit]]
            ranked[found] = True
            rest = rest[~hit]
    # Inside another intersection of the same face: a face of that one, not of rank dim - 1.
    if len(rest):
        rest = rest[_are_maximal(intersections, owner, rest)]
        ranked[rest], known[rest] = _has_rank(intersections[rest], dim - 1, span,
                                              dependent_volume)
    return intersections[ranked], owner[ranked], known[ranked]


def _enumerate_facets(faces: np.ndarray, independent: np.ndarray, group: np.ndarray,
                      dim: int, unique: np.ndarray, span: ExactSpan,
                      dependent_volume: float
                      ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """
    Enumerate the facets of the faces of one level (dimension ``dim``).

    A face whose members are as many as its dimension is a simplex: its facets are its
    subsets of one member fewer. Otherwise its facets are its intersections with the
    other faces of its group (the other facets of its parent) that have rank ``dim - 1``:
    all of them when the group is complete, which the caller proves.

    Parameters
    ----------
    faces : np.ndarray
        Shape (n, W), packed members of each face.
    independent : np.ndarray
        Shape (n, W), packed members of each face known to be linearly independent.
    group : np.ndarray
        Shape (n,), int, the parent of each face.
    dim : int
        Dimension of the faces.
    unique : np.ndarray
        Shape (n,), bool, the first row of each distinct face (only those are expanded).
    span : ExactSpan
        The generators.
    dependent_volume : float
        See :func:`_has_rank`.

    Returns
    -------
    tuple
        ``(facets, owner, independent)``: packed members of each facet found, shape
        (f, W), the row of ``faces`` it belongs to, shape (f,), int, sorted, and packed
        members of each facet known to be linearly independent, shape (f, W).

    """
    counts = _count(faces)
    blocks, owners, knowns = [], [], []
    simplex = (unique & (counts == dim)).nonzero()[0]
    if len(simplex):
        # A simplex's members are independent, so are those of each of its facets.
        subsets = _drop_each_member(faces[simplex], dim, span.num_generators)
        blocks += [subsets]
        owners.append(simplex.repeat(dim))
        knowns.append(subsets)
    other = (unique & (counts > dim)).nonzero()[0]
    if len(other):
        facets, owner, known = _intersection_facets(faces, independent, group, dim, other,
                                                    span, dependent_volume)
        blocks.append(facets)
        owners.append(owner)
        knowns.append(known)
    if not blocks:
        empty = np.zeros((0, faces.shape[1]), dtype=np.uint64)
        return empty, np.zeros(0, dtype=int), empty
    owner = np.concatenate(owners)
    order = _stable_order(owner)  # by owner: the next level's groups come sorted
    facets, known = (blocks[0], knowns[0]) if len(blocks) == 1 \
        else (np.concatenate(blocks), np.concatenate(knowns))
    return facets[order], owner[order], known[order]


def _check_closed(group: np.ndarray, representative: np.ndarray, facets: np.ndarray,
                  owner: np.ndarray, k: int):
    """
    Check that each facet of each face is a facet of a second face of the same group.

    Each (group, facet) pair must occur at least twice over the faces of the level (the
    faces of a group are distinct and so are the facets listed for one face).

    Parameters
    ----------
    group : np.ndarray
        Shape (n,), the parent of each face of the level.
    representative : np.ndarray
        Shape (n,), the row whose facets stand for each face's (equal members).
    facets, owner : np.ndarray
        The facets found (f, W) and the representative each belongs to (f,), sorted.
    k : int
        Number of generators.

    Raises
    ------
    CertificateError
        If one is not.

    """
    if np.array_equal(representative, np.arange(len(representative))):
        face, facet = owner, np.arange(len(owner))
    else:  # owner is sorted: the facets of face i are a run of rows
        sizes = np.bincount(owner, minlength=len(representative))
        lengths = sizes[representative]
        starts = (sizes.cumsum() - sizes)[representative]
        face = np.arange(len(representative)).repeat(lengths)
        ends = lengths.cumsum()
        facet = np.arange(len(face)) + (starts - (ends - lengths)).repeat(lengths)
    if not _all_repeated(_prefixed(group[face], facets[facet], k)):
        raise CertificateError('a facet of a face lies in no second face: the face form '
                               'misses a facet')


def _prove_complete(incidence: np.ndarray, independent: np.ndarray, span: ExactSpan,
                    dependent_volume: float) -> int:
    """
    Prove (ii): the exact facets (bool incidences, (m, k)) are all facets of the cone.

    ``independent`` (bool, (m, k)) holds linearly independent members of each facet.

    Returns
    -------
    int
        Number of faces whose facets were enumerated.

    Raises
    ------
    CertificateError
        If some face's facets do not close up.

    """
    faces, known = _pack(incidence), _pack(independent)
    group, dim, checked = np.zeros(len(incidence), dtype=int), 5, 0
    representative = np.arange(len(faces))  # the facets are distinct
    while len(faces) and dim >= 2:
        counts = _count(faces)
        if (counts == dim).all():  # all simplices: their facets are their subsets
            checked += int(np.count_nonzero(_first_mask(faces)))
            subsets = _drop_each_member(faces, dim, span.num_generators)
            if not _all_repeated(_prefixed(group.repeat(dim), subsets, span.num_generators)):
                raise CertificateError('a facet of a face lies in no second face: the face '
                                       'form misses a facet')
            break
        if dim < 5:
            representative = _first_rows(faces)
        unique = representative == np.arange(len(faces))
        found, owner, found_known = _enumerate_facets(faces, known, group, dim, unique, span,
                                                      dependent_volume)
        checked += int(unique.sum())
        per_face = np.bincount(owner, minlength=len(faces))[representative]
        if (per_face < 2).any():
            raise CertificateError(f'a {dim}-dimensional face has fewer than two facets')
        # Down to the rays of the 2-faces: they close up each 3-face's polygon of 2-faces.
        _check_closed(group, representative, found, owner, span.num_generators)
        expand = unique & (counts > dim)
        rows = expand[owner]
        faces, known, group, dim = found[rows], found_known[rows], owner[rows], dim - 1
    return checked


def _compute_extreme(incidence: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """
    Return which generators are extreme rays, from the exact incidences (m, k).

    A generator's smallest face is the intersection of the facets holding it (the whole
    cone if none does); it is a ray when it holds that generator alone, or only
    generators parallel to it (unit columns ``unit``, (6, k), within
    :data:`PARALLEL_TOLERANCE`).
    """
    words = _pack(incidence)  # (m, W)
    held = np.where(incidence.T[:, :, None], words[None], ~np.uint64(0))  # (k, m, W)
    smallest = _unpack(np.bitwise_and.reduce(held, axis=1), incidence.shape[1])  # (k, k)
    extreme = smallest.sum(axis=1) == 1
    shared = (~extreme & incidence.any(axis=0)).nonzero()[0]
    if len(shared):
        gaps = np.linalg.norm(unit[:, None, :] - unit[:, shared, None], axis=0)  # (s, k)
        extreme[shared] = (~smallest[shared] | (gaps <= PARALLEL_TOLERANCE)).all(axis=1)
    return extreme


def _has_full_rank(normals: np.ndarray) -> bool:
    """Return whether unit rows (m, 6) have rank 6: singular values above 1e-9 of the largest."""
    # The eigenvalues of the Gram matrix (squared singular values) are within about 1e-15 m
    # of exact: a smallest one above 1e-12 of the largest decides at once.
    squares = np.linalg.eigvalsh(normals.T @ normals)
    if squares[0] > 1e-12 * squares[-1]:
        return True
    singular = np.linalg.svd(normals, compute_uv=False)
    return len(singular) == 6 and singular[-1] > 1e-9 * singular[0]


def certify_face_form(faces: np.ndarray, span: ExactSpan,
                      incidence: Optional[np.ndarray] = None,
                      dependent_volume: float = DEPENDENT_VOLUME) -> FaceCertificate:
    """
    Prove that proposed face rows describe the cone of ``span`` exactly, or raise.

    Parameters
    ----------
    faces : np.ndarray
        Shape (m, 6), proposed unit rows ``u`` with ``u @ g <= 0`` for the generators,
        same frame as ``span`` (for example a floating-point double description of
        ``span.unit``). Only their incidences are used: the returned rows are recomputed.
    span : ExactSpan
        The exact generators.
    incidence : np.ndarray, optional
        Shape (m, k), bool, the generators on each proposed face when known exactly (an
        exact double description); by default read off ``faces`` with
        :data:`CANDIDATE_TOLERANCE`. Either way it is proved, not trusted.
    dependent_volume : float
        Member sets of smaller float volume are taken as rank deficient without an exact
        rank (fast; can only make the proof fail, on nearly degenerate cones). 0 decides
        every such set exactly.

    Returns
    -------
    FaceCertificate
        The exact facets (duplicates removed), their incidences and the extreme rays.

    Raises
    ------
    CertificateError
        If (i) or (ii) of the module docstring cannot be proved, saying which.

    """
    if not len(faces):
        raise CertificateError('no face proposed')
    candidates = (faces @ span.unit) >= -CANDIDATE_TOLERANCE if incidence is None \
        else np.asarray(incidence, dtype=bool)
    normals, bounds, exact, pivots = _compute_normals(candidates, span)
    incidence = _orient(candidates, normals, bounds, exact, pivots, span)
    first = _first_mask(_pack(incidence)).nonzero()[0]
    normals, incidence, pivots = normals[first], incidence[first], pivots[first]
    if not _has_full_rank(normals):
        raise CertificateError('the facet normals do not have rank 6: the cone is not pointed')
    independent = np.zeros_like(incidence)
    independent[np.arange(len(first))[:, None], pivots] = True
    checked = _prove_complete(incidence, independent, span, dependent_volume)
    return FaceCertificate(normals, incidence, _compute_extreme(incidence, span.unit), checked)
