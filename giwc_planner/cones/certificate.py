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
    facet (its *members*) span a hyperplane exactly (integer rank 5, by an exact null space
    in FLINT where there are more than five, by five linearly independent columns where
    there are five), every other generator lies strictly on one side of it, and the row is
    oriented so that they satisfy ``u . g < 0``. Signs are decided in floating point only
    where the value is further from 0 than a bound on its rounding error (the error of the
    computed unit normal is at most ``eps / sigma_5`` of its members, Wedin's theorem);
    closer values are settled in exact integer arithmetic.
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
    down to 2-dimensional faces (which have exactly two rays). Incidences are exact, so
    no tolerance enters (ii).

Pointedness is checked (the facet normals have rank 6); force-closure stances, whose cone
is all of R^6, are recognised earlier (:func:`giwc_planner.cones.giwc.compute_giwc`) and never
reach here. The only numbers not exact are the returned rows themselves, the exact facet
normals rounded to unit double rows (relative error 1e-16 per entry).

What this means in the units of the planner: the certified cone is the exact cone of the
stance with its geometry rounded to about 1e-9 (see :mod:`giwc_planner.cones.exact_span`); in
the conditioned frame (forces, and torques over the stance radius) every ray of ``P`` is
within about 1e-9 of the true cone relative to its norm, that is 1e-9 body weights for the
gravito-inertial wrench of a robot at rest, four orders of magnitude below the solver's
constraint tolerance. A plan is then checked again on the true geometry by
:mod:`giwc_planner.verify.contact_forces`.
"""

from dataclasses import dataclass
from typing import List, Optional, Tuple

import flint
import numpy as np

from .exact_span import ExactSpan
from ..exceptions import ConeError

#: A generator is a candidate member of a proposed face when ``u . g >= -CANDIDATE``
#: (unit row, unit generator). Only seeds the exact incidences: a wrong candidate set fails
#: the exact rank test, it is never accepted.
CANDIDATE_TOLERANCE = 1e-7
#: Singular values of unit columns below this count as rank deficient. Only used to keep
#: or drop candidates; dropping a true face makes the proof fail, never pass.
RANK_TOLERANCE = 1e-10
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
        Shape (k,), bool, the generators that are extreme rays of the cone (their facets'
        normals have rank 5): the extreme rays of ``{U w <= 0}``.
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


def _pivoted_basis(stacked: np.ndarray, steps: int) -> Tuple[np.ndarray, np.ndarray]:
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
        norms = np.linalg.norm(residual, axis=1)  # (n, t)
        pivot = np.argmax(norms, axis=1)
        pivots[:, step] = pivot
        norm = norms[rows, pivot]
        volume *= norm
        direction = residual[rows, :, pivot] / np.where(norm > 0.0, norm, 1.0)[:, None]
        basis[:, :, step] = direction
        residual -= direction[:, :, None] * np.einsum('ni,nit->nt', direction, residual)[:, None]
    return basis, volume, pivots


def _stack_members(members: np.ndarray, unit: np.ndarray, width: int) -> np.ndarray:
    """Return the members' unit columns of each bool row, shape (n, 6, width), zero padded."""
    stacked = np.zeros((len(members), 6, width))
    rows, cols = np.nonzero(members)
    slots = np.cumsum(members, axis=1)[rows, cols] - 1
    stacked[rows, :, slots] = unit[:, cols].T
    return stacked


def _compute_normals(candidates: np.ndarray, span: ExactSpan):
    """
    Return each proposed face's unit normal, the error bound of its signs, exact normals.

    Five members of 5-volume above :data:`MIN_VOLUME` (picked by pivoted Gram-Schmidt)
    give the normal in floating point, with sign bound ``SIGN_FILTER / volume``. A face
    with more members, or a smaller volume, gets its exact normal from FLINT (which proves
    that all its members span one hyperplane exactly), rounded to floating point, with
    sign bound :data:`EXACT_SIGN_FILTER`.

    Returns
    -------
    tuple
        Unit normals (m, 6), sign bounds (m,), and ``{face: exact integer normal}``.

    Raises
    ------
    CertificateError
        If a face has fewer than five members or they do not span a hyperplane exactly.

    """
    counts = candidates.sum(axis=1)
    if np.any(counts < 5):
        raise CertificateError('a proposed face holds fewer than 5 generators')
    basis, volume, pivots = _pivoted_basis(
        _stack_members(candidates, span.unit, int(counts.max())), 5)
    # The normal: the coordinate axis with the largest part off the basis, projected.
    complement = np.eye(6)[None] - np.einsum('nis,njs->nij', basis, basis)
    axis = np.argmax(np.linalg.norm(complement, axis=1), axis=1)
    normals = complement[np.arange(len(candidates)), :, axis]
    normals /= np.linalg.norm(normals, axis=1, keepdims=True)
    bounds = SIGN_FILTER / np.maximum(volume, MIN_VOLUME)
    exact = {}
    for row in np.flatnonzero((counts > 5) | (volume <= MIN_VOLUME)):
        members = np.flatnonzero(candidates[row])
        normal = _exact_normal(span.columns, members[pivots[row]])
        if normal is None or any(sum(a * b for a, b in zip(normal, span.columns[j])) != 0
                                 for j in np.delete(members, pivots[row])):
            raise CertificateError(f'the {counts[row]} generators of a proposed face do not '
                                   'lie on one hyperplane exactly')
        exact[row] = normal
        normals[row] = _to_unit(normal)
        bounds[row] = EXACT_SIGN_FILTER
    return normals, bounds, exact


def _orient(candidates: np.ndarray, normals: np.ndarray, bounds: np.ndarray, exact: dict,
            span: ExactSpan) -> np.ndarray:
    """
    Decide every generator's side of every face exactly; orient the normals in place.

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
    for face, generator in zip(*np.nonzero(undecided)):
        if face not in exact:
            exact[face] = _exact_normal(span.columns, np.flatnonzero(candidates[face]))
        normal = exact[face]
        value = sum(a * b for a, b in zip(normal, span.columns[generator]))
        if value == 0:
            incidence[face, generator] = True
        else:
            direction = float(normals[face] @ _to_unit(normal))
            values[face, generator] = float(np.sign(value) * np.sign(direction))
    off = np.where(incidence, 0.0, values)
    positive = np.any(off > 0.0, axis=1)
    negative = np.any(off < 0.0, axis=1)
    if np.any(positive & negative):
        raise CertificateError('a proposed face has generators on both of its sides')
    if not np.all(positive | negative):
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
    return np.bitwise_count(words).sum(axis=1, dtype=np.int64)


def _first_rows(words: np.ndarray) -> np.ndarray:
    """Return, for each packed row, the index of the first row equal to it."""
    width = words.dtype.itemsize * words.shape[1]
    keys = np.ascontiguousarray(words).view(np.dtype((np.void, width))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    return first[inverse.ravel()]


def _has_rank(words: np.ndarray, rank: int, span: ExactSpan,
              dependent_volume: float) -> np.ndarray:
    """
    Return, per packed row of members, whether their generators have rank >= ``rank``.

    True in floating point when ``rank`` of them, picked by pivoted Gram-Schmidt, have a
    Gram determinant above :data:`GRAM_TOLERANCE` (far above its rounding error); False
    when their volume is below ``dependent_volume`` (rounding level), which at worst drops
    a true face and makes the proof fail; FLINT's exact rank in between.
    """
    if not len(words):
        return np.zeros(0, dtype=bool)
    members = _unpack(words, span.num_generators)
    counts = members.sum(axis=1)
    result = counts >= rank
    if np.any(result):
        width = max(int(counts.max()), rank)
        _, volume, _ = _pivoted_basis(_stack_members(members[result], span.unit, width), rank)
        undecided = np.flatnonzero(result)[(volume ** 2 <= GRAM_TOLERANCE)
                                           & (volume > dependent_volume)]
        result[result] = volume ** 2 > GRAM_TOLERANCE
        for row in undecided:
            columns = [span.columns[j] for j in np.flatnonzero(members[row])]
            result[row] = flint.fmpz_mat(columns).rank() >= rank
    return result


def _expand_groups(group: np.ndarray, rows: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Pair each of ``rows`` with every other face of its group.

    Returns
    -------
    tuple
        ``(index, sibling)``: positions into ``rows`` and the sibling face of each pair.

    """
    if not np.any(group != group[0]):  # one group: every face is a sibling
        index, sibling = np.divmod(np.arange(len(rows) * len(group)), len(group))
        keep = sibling != rows[index]
        return index[keep], sibling[keep]
    order = np.argsort(group, kind='stable')
    starts = np.searchsorted(group[order], group[rows])
    sizes = np.searchsorted(group[order], group[rows], side='right') - starts
    index = np.repeat(np.arange(len(rows)), sizes)
    offsets = np.arange(len(index)) - np.repeat(np.cumsum(sizes) - sizes, sizes)
    sibling = order[np.repeat(starts, sizes) + offsets]
    keep = sibling != rows[index]
    return index[keep], sibling[keep]


def _enumerate_facets(faces: np.ndarray, group: np.ndarray, dim: int, unique: np.ndarray,
                      span: ExactSpan, dependent_volume: float
                      ) -> Tuple[np.ndarray, np.ndarray]:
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
        ``(facets, owner)``: packed members of each facet found, shape (f, W), and the
        row of ``faces`` it belongs to, shape (f,), int.

    """
    counts = _count(faces)
    blocks, owners = [], []
    simplex = np.flatnonzero(unique & (counts == dim))
    if len(simplex):
        members = _unpack(faces[simplex], span.num_generators)
        _, cols = np.nonzero(members)  # dim members per face, row by row
        subsets = np.repeat(members, dim, axis=0)
        subsets[np.arange(len(subsets)), cols] = False
        blocks.append(_pack(subsets))
        owners.append(np.repeat(simplex, dim))
    other = np.flatnonzero(unique & (counts > dim))
    if len(other):
        index, sibling = _expand_groups(group, other)
        owner = other[index]
        intersections = faces[owner] & faces[sibling]
        keep = _count(intersections) >= dim - 1
        owner, intersections = owner[keep], intersections[keep]
        keyed = np.hstack([owner[:, None].astype(np.uint64), intersections])
        distinct = np.flatnonzero(_first_rows(keyed) == np.arange(len(keyed)))
        owner, intersections = owner[distinct], intersections[distinct]
        keep = _has_rank(intersections, dim - 1, span, dependent_volume)
        blocks.append(intersections[keep])
        owners.append(owner[keep])
    if not blocks:
        return np.zeros((0, faces.shape[1]), dtype=np.uint64), np.zeros(0, dtype=int)
    return np.vstack(blocks), np.concatenate(owners)


def _check_closed(faces: np.ndarray, group: np.ndarray, representative: np.ndarray,
                  facets: np.ndarray, owner: np.ndarray):
    """
    Check that each facet of each face lies in a second face of the same group.

    Parameters
    ----------
    faces, group : np.ndarray
        The level's packed faces (n, W) and their groups (n,).
    representative : np.ndarray
        Shape (n,), the row whose facets stand for each face's (equal members).
    facets, owner : np.ndarray
        The facets found (f, W) and the representative each belongs to (f,).

    Raises
    ------
    CertificateError
        If one does not.

    """
    order = np.argsort(owner, kind='stable')
    starts = np.searchsorted(owner[order], representative)
    lengths = np.searchsorted(owner[order], representative, side='right') - starts
    face = np.repeat(np.arange(len(faces)), lengths)
    offsets = np.arange(len(face)) - np.repeat(np.cumsum(lengths) - lengths, lengths)
    facet = order[np.repeat(starts, lengths) + offsets]
    if not np.any(group != group[0]):
        # One group (the cone's facets): containment of all pairs at once, as a product.
        k = 64 * faces.shape[1]
        members = _unpack(facets[facet], k).astype(np.float32)
        shared = members @ _unpack(faces, k).T.astype(np.float32)  # (pairs, n)
        held = shared == members.sum(axis=1)[:, None]
        held[np.arange(len(face)), face] = False
        covered = np.any(held, axis=1)
    else:
        # Every (face, one of its facets) pair against every other face of its group.
        index, sibling = _expand_groups(group, face)
        members = facets[facet[index]]
        held = np.all((members & faces[sibling]) == members, axis=1)
        covered = np.zeros(len(face), dtype=bool)
        covered[index[held]] = True
    if not np.all(covered):
        raise CertificateError('a facet of a face lies in no second face: the face form '
                               'misses a facet')


def _prove_complete(incidence: np.ndarray, span: ExactSpan, dependent_volume: float) -> int:
    """
    Prove (ii): the exact facets (bool incidences, (m, k)) are all facets of the cone.

    Returns
    -------
    int
        Number of faces whose facets were enumerated.

    Raises
    ------
    CertificateError
        If some face's facets do not close up.

    """
    faces, group, dim, checked = _pack(incidence), np.zeros(len(incidence), dtype=int), 5, 0
    while len(faces) and dim >= 2:
        representative = _first_rows(faces)
        unique = representative == np.arange(len(faces))
        found, owner = _enumerate_facets(faces, group, dim, unique, span, dependent_volume)
        checked += int(unique.sum())
        per_face = np.bincount(owner, minlength=len(faces))[representative]
        if np.any(per_face < 2):
            raise CertificateError(f'a {dim}-dimensional face has fewer than two facets')
        if dim > 2:  # the facets of a ray (the apex) lie in every other ray
            _check_closed(faces, group, representative, found, owner)
        expand = unique & (_count(faces) > dim)
        rows = expand[owner]
        faces, group, dim = found[rows], owner[rows], dim - 1
    return checked


def _compute_extreme(normals: np.ndarray, incidence: np.ndarray) -> np.ndarray:
    """Return which generators are extreme rays: the normals of their facets have rank 5."""
    counts = incidence.sum(axis=0)
    stacked = np.zeros((incidence.shape[1], max(int(counts.max()), 5), 6))
    rows, cols = np.nonzero(incidence.T)
    slots = np.cumsum(incidence.T, axis=1)[rows, cols] - 1
    stacked[rows, slots, :] = normals[cols]
    singular = np.linalg.svd(stacked, compute_uv=False)
    return singular[:, 4] > 1e-9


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
    normals, bounds, exact = _compute_normals(candidates, span)
    incidence = _orient(candidates, normals, bounds, exact, span)
    first = np.flatnonzero(_first_rows(incidence) == np.arange(len(incidence)))
    normals, incidence = normals[first], incidence[first]
    singular = np.linalg.svd(normals, compute_uv=False)
    if len(singular) < 6 or singular[-1] <= 1e-9 * singular[0]:
        raise CertificateError('the facet normals do not have rank 6: the cone is not pointed')
    checked = _prove_complete(incidence, span, dependent_volume)
    return FaceCertificate(normals, incidence, _compute_extreme(normals, incidence), checked)
