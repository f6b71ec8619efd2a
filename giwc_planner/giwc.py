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
Gravito-inertial wrench cone (GIWC) of a stance, verified (cached by :mod:`giwc_cache`).

For a stance (set of active surfaces ``i``), the contact wrench about the world origin is
``w_c = sum_i A_i w_i`` with ``A_i`` = :func:`~giwc_planner.wrench_cone.compute_surface_to_world`
and ``w_i`` in surface ``i``'s cone. Newton-Euler for the point-mass CoM gives
``w_gi = -w_c`` with ``w_gi = (m (g - a), p x m (g - a))`` (seed eq. 9), so the GIWC span is
``V_GIWC = -[A_1 V_surf^1 ... A_n V_surf^n]`` (seed eq. 5-6) and its face form ``U_giwc``
satisfies ``U_giwc @ w_gi <= 0`` (seed eq. 7).

How the face form is obtained, recorded in :attr:`Giwc.method`:

- ``'closed_form'``: one surface; the closed-form rectangle rows mapped to the world, exact.
- ``'full_space'``: the generators positively span all of R^6 (force closure, e.g. hands
  squeezing facing walls), so the cone has no face. Shown without double description: a
  strictly positive combination of the generators is (nearly) zero and they have rank 6,
  which bounds the distance of every unit vector to the cone below
  :data:`FULL_SPACE_TOLERANCE` (one NNLS and one SVD); else every ``+-e_i`` must be a
  nonnegative combination of the generators (NNLS residual below the same tolerance).
- ``'float'``: cddlib double description in floating point on a well-conditioned copy of the
  span (wrenches taken about the stance centroid, torques divided by the stance radius,
  generators of unit norm), then **verified both ways**: every generator satisfies every
  face, and no facet is missing (by the ridge check of :mod:`giwc_planner.cone_check`:
  every ridge of every face lies in a second face; or by recomputing the faces' extreme
  rays with cddlib and checking each is in the generators' cone by NNLS).
- ``'snapped'``: when float conversion fails on surfaces whose orientations differ by less
  than :data:`SNAP_ANGLE` (nearly coplanar stances, where float double description is known
  to fail), each such surface is replaced by a slightly smaller one (reduced friction and
  size) in its neighbour's exact orientation. A certificate checks that every generator of
  the replacement satisfies the original surface's exact closed-form face form, so the
  snapped cone is a subset of the true one (conservative, never unsafe); it is then
  converted in float and verified as above.
- ``'exact'``: when float conversion raises or fails verification, the same span is rounded
  to integers (:data:`~giwc_planner.double_description.EXACT_BITS` bits per generator) and
  converted with GMP rationals; only the rounding, of relative size ``2**-EXACT_BITS``,
  separates the result from the true cone and the generator residual is checked again.

A cone that passes neither path raises :class:`~giwc_planner.exceptions.ConeError`; an
unverified cone is never returned.
"""

from dataclasses import dataclass
import time
from typing import Sequence, Tuple

import cdd
import numpy as np
from scipy.optimize import nnls

from .cone_check import compute_ridge_residual, has_ambiguous_incidence, INCIDENCE_GAP
from .contact import compute_skew, ContactSurface
from .double_description import (compute_face_from_span, compute_integer_generators,
                                 compute_span_from_face, normalize_rows,
                                 remove_duplicate_rows)
from .exceptions import ConeError
from .wrench_cone import compute_surface_face, compute_surface_span, compute_surface_to_world

#: Largest ``u @ v`` allowed for unit face rows and unit generators (float path).
FACE_TOLERANCE = 1e-9
#: Largest relative distance of a face-form extreme ray to the generators' cone. Float
#: double description can drop sliver faces that enlarge the cone by about this much.
RAY_TOLERANCE = 1e-6
#: Face forms with more rows than this are certified by the ridge check first (below it,
#: converting the faces back to rays is as fast).
RIDGE_MIN_ROWS = 64
#: cddlib insertion orders tried in turn by the float path. Measured on pycddlib 3.0.2:
#: cddlib's default (lexicographic) order fails verification on two feet whose
#: orientations differ by less than about 2e-2 rad, the lowest-index-first order only
#: below about 5e-3 rad (where snapping takes over), and it is also 1.5-2.5x faster on
#: stances of 3 and 4 contacts. The highest-index-first order covers most of the rest.
FLOAT_ROW_ORDERS = (cdd.RowOrderType.MIN_INDEX, cdd.RowOrderType.MAX_INDEX)
#: cddlib insertion order of the exact path (15-45 % faster than the default here).
EXACT_ROW_ORDER = cdd.RowOrderType.MIN_INDEX
#: Largest ``u @ v`` allowed after exact conversion of rounded generators.
EXACT_FACE_TOLERANCE = 1e-6
#: Largest distance of a unit vector to the cone (bound, or NNLS residual of ``+-e_i``) for
#: a stance to be declared force closure.
FULL_SPACE_TOLERANCE = 1e-9
#: Smallest ratio of the smallest to the largest singular value of the generators for the
#: one-NNLS force-closure bound (a rank-deficient set gives a ratio of rounding size).
FULL_SPACE_RANK_TOLERANCE = 1e-8
#: Surfaces whose orientations differ by less than this [rad] may be snapped together.
SNAP_ANGLE = 5e-3
#: Below this orientation gap [rad] the float path is not tried (snapping directly): in a
#: sweep of feet 1e-8 to 5e-2 rad apart in roll, pitch and yaw, with and without a 0.1 m
#: step, no insertion order gave a verified cone below 1e-3 rad.
FLOAT_MIN_ANGLE = 1e-3
#: Largest ``u @ g`` of a snapped surface's generator against its original cone.
SNAP_TOLERANCE = 1e-12
#: Shrink attempts (each 1.5 times the previous) before snapping gives up.
SNAP_ATTEMPTS = 12
#: Smallest relative shrink of a snapped surface: a shrink of 1e-8 would leave edges
#: nearly (not exactly) aligned, the degenerate case float arithmetic fails on.
SNAP_MIN_SHRINK = 2e-3


@dataclass(frozen=True, eq=False)
class Giwc:
    """
    Face form of a stance's gravito-inertial wrench cone, with how it was obtained.

    Attributes
    ----------
    faces : np.ndarray
        Shape (m, 6), unit rows ``u`` with ``u @ w_gi <= 0``; ``w_gi = (f [N], tau [N m])``
        about the world origin, world frame.
    span : np.ndarray
        Shape (6, 16 n), generators of the same cone (world frame, origin).
    method : str
        ``'closed_form'``, ``'full_space'``, ``'float'``, ``'snapped'`` or ``'exact'``.
    rows_raw : int
        Rows returned by the conversion, before duplicate removal.
    face_residual : float
        ``max(u @ v)`` over unit faces and unit generators (conditioned frame).
    ray_residual : float
        Largest relative NNLS residual of an extreme ray of the faces (float path), 0 for
        closed form, NaN when not computed (exact path).
    time_s : float
        Wall time spent computing and verifying [s].
    notes : str
        Why a fallback was taken, if one was.

    """

    faces: np.ndarray
    span: np.ndarray
    method: str
    rows_raw: int
    face_residual: float
    ray_residual: float
    time_s: float
    notes: str = ''

    @property
    def num_rows(self) -> int:
        """Return the number of face rows ``m``."""
        return int(self.faces.shape[0])

    def compute_margin(self, wrench_gi: np.ndarray) -> float:
        """
        Return ``-max(u @ w_gi)`` normalized by ``|w_gi|``: > 0 inside, < 0 outside.

        Parameters
        ----------
        wrench_gi : np.ndarray
            Shape (6,), gravito-inertial wrench about the world origin.

        Returns
        -------
        float
            Distance-like margin to the cone boundary (unit rows), relative to the wrench.

        """
        norm = max(float(np.linalg.norm(wrench_gi)), 1e-12)
        return float(-np.max(self.faces @ wrench_gi) / norm)


def compute_stance_span(surfaces: Sequence[ContactSurface],
                        reference: np.ndarray = np.zeros(3)) -> np.ndarray:
    """
    Stack the surfaces' contact wrench generators in the world frame (seed eq. 5-6).

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance.
    reference : np.ndarray
        Shape (3,), point about which torques are taken [m].

    Returns
    -------
    np.ndarray
        Shape (6, 16 n), contact-wrench generators (not yet negated into GIWC).

    """
    return np.hstack([compute_surface_to_world(surface, reference) @ compute_surface_span(surface)
                      for surface in surfaces])


def compute_conditioning(surfaces: Sequence[ContactSurface]) -> Tuple[np.ndarray, float]:
    """Return the stance centroid [m] and radius [m] used to condition the conversion."""
    vertices = np.vstack([surface.vertices_in_world() for surface in surfaces])
    centroid = vertices.mean(axis=0)
    radius = max(float(np.max(np.linalg.norm(vertices - centroid, axis=1))), 0.05)
    return centroid, radius


def condition_wrenches(wrenches: np.ndarray, centroid: np.ndarray,
                       radius: float) -> np.ndarray:
    """
    Return wrenches about the world origin taken about ``centroid``, torques over ``radius``.

    Parameters
    ----------
    wrenches : np.ndarray
        Shape (6,) or (6, k), ``(f, tau)`` about the world origin.
    centroid : np.ndarray
        Shape (3,), new reference point [m].
    radius : float
        Torque scale [m].

    Returns
    -------
    np.ndarray
        Same shape, ``(f, (tau - centroid x f) / radius)``; the inverse of
        :func:`map_conditioned_faces` on the face side.

    """
    conditioned = np.array(wrenches, dtype=float)
    forces = conditioned[:3]
    conditioned[3:] = (conditioned[3:] - np.cross(centroid, forces, axis=0)) / radius
    return conditioned


def _compute_conditioned_span(surfaces: Sequence[ContactSurface]):
    """
    Return the stance's generators conditioned for double description, and the conditioning.

    Wrenches are taken about the stance centroid, torques divided by the stance radius and
    each generator scaled to unit norm: shape (6, 16 n), centroid [m] and radius [m].
    """
    centroid, radius = compute_conditioning(surfaces)
    conditioned = compute_stance_span(surfaces, centroid)
    conditioned[3:] /= radius
    return normalize_rows(conditioned.T).T, centroid, radius


def compute_cone_distance(surfaces: Sequence[ContactSurface],
                          wrench_contact: np.ndarray) -> float:
    """
    Return the relative distance of a contact wrench to the stance's contact wrench cone.

    Non-negative least squares on the conditioned unit generators (wrenches about the
    stance centroid, torques over its radius): 0 inside the cone, at most 1.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance, at least one surface.
    wrench_contact : np.ndarray
        Shape (6,), contact wrench ``(f, tau)`` about the world origin (any unit).

    """
    generators, centroid, radius = _compute_conditioned_span(surfaces)
    wrench = condition_wrenches(wrench_contact, centroid, radius)
    norm = float(np.linalg.norm(wrench))
    if norm == 0.0:
        return 0.0
    return float(nnls(generators, wrench / norm)[1])


def compute_face_residual(faces: np.ndarray, generators: np.ndarray) -> float:
    """Return ``max(u @ v)`` over unit rows and unit columns (<= 0 when all hold)."""
    if faces.size == 0:
        return 0.0
    return float(np.max(faces @ generators))


def _compute_ray_residual(faces: np.ndarray, generators: np.ndarray) -> float:
    """
    Return how far the cone of ``faces`` reaches outside the cone of ``generators``.

    Large face forms are certified by the ridge check of :mod:`giwc_planner.cone_check`
    (every ridge of every face lies in a second face). Small ones, and any the ridge check
    cannot certify, are converted back to rays by cddlib and each ray is checked by NNLS.
    """
    if faces.size and len(faces) > RIDGE_MIN_ROWS:
        residual = compute_ridge_residual(faces, generators)
        if residual <= RAY_TOLERANCE:
            return residual
    return _compute_nnls_ray_residual(faces, generators)


def _compute_nnls_ray_residual(faces: np.ndarray, generators: np.ndarray) -> float:
    """Return the worst relative NNLS residual of the faces' extreme rays on the generators."""
    if faces.size == 0:
        # No face: the cone claims to be all of R^n; check +-e_i are in the span.
        rays = np.hstack([np.eye(generators.shape[0]), -np.eye(generators.shape[0])])
    else:
        rays = compute_span_from_face(faces, 'float')
    worst = 0.0
    for ray in rays.T:
        norm = float(np.linalg.norm(ray))
        if norm == 0.0:
            continue
        _, residual = nnls(generators, ray / norm)
        worst = max(worst, float(residual))
    return worst


def are_forces_pointed(forces: np.ndarray) -> bool:
    """
    Return whether the sum of the force columns has a positive product with each of them.

    Then no positive combination of the forces is zero, so a cone with these force parts
    is not all of R^6 (not force closure). Cheap and sufficient; true for every stance on
    floors, steps and slopes.

    Parameters
    ----------
    forces : np.ndarray
        Shape (3, k), force parts of the generators (any positive scaling per column).

    """
    direction = forces.sum(axis=1)
    return bool(np.linalg.norm(direction) > 0.0 and float(np.min(direction @ forces)) > 0.0)


def _compute_full_space_residual(generators: np.ndarray) -> float:
    """
    Return how far the generators are from positively spanning R^6 (0: they do).

    A cheap test runs first: when :func:`are_forces_pointed`, the cone is certainly not
    R^6 and ``inf`` is returned. Then one NNLS finds ``lambda = 1 + mu``, ``mu >= 0``, with
    ``r = |V lambda|`` least; with ``s`` the smallest singular value of ``V`` (at least 6
    columns), any unit ``e = V alpha`` (``|alpha| <= 1 / s``) equals
    ``V (alpha + t lambda) - t V lambda`` with ``alpha + t lambda >= 0`` for
    ``t = max(0, max_i(-alpha_i)) <= 1 / s`` (as ``lambda >= 1``), so its distance to the
    cone is at most ``r / s``, which is returned when small. Rank is judged relative to the
    largest singular value (:data:`FULL_SPACE_RANK_TOLERANCE`): a rank-5 set has ``s`` of
    rounding size, not 0. Otherwise the 12 unit vectors ``+-e_i`` are tested one by one and
    their worst NNLS residual is returned (any unit vector is then within ``sqrt(6)``
    times that of the cone).

    Parameters
    ----------
    generators : np.ndarray
        Shape (6, k), conditioned unit generators.

    Returns
    -------
    float
        0 (up to rounding) when the generators positively span R^6.

    """
    if are_forces_pointed(generators[:3]):
        return float('inf')
    singular = np.linalg.svd(generators, compute_uv=False)
    if generators.shape[1] >= 6 and singular[-1] > FULL_SPACE_RANK_TOLERANCE * singular[0]:
        _, null_residual = nnls(generators, -generators.sum(axis=1))
        bound = float(null_residual) / float(singular[-1])
        if bound <= FULL_SPACE_TOLERANCE:
            return bound
    worst = 0.0
    for axis in np.vstack([np.eye(6), -np.eye(6)]):
        _, residual = nnls(generators, axis)
        worst = max(worst, float(residual))
        if worst > FULL_SPACE_TOLERANCE:
            break
    return worst


def map_conditioned_faces(faces: np.ndarray, centroid: np.ndarray, radius: float) -> np.ndarray:
    """
    Map conditioned contact-wrench faces to GIWC faces about the world origin.

    The conditioned wrench is ``w' = D T w_c`` with ``T`` moving torques from the origin to
    the centroid (``tau_q = tau_o - q x f``) and ``D = diag(1, 1, 1, 1/r, 1/r, 1/r)``, and
    ``w_gi = -w_c``, so ``U_giwc = -U' D T``.
    """
    transform = np.eye(6)
    transform[3:, :3] = -compute_skew(centroid)
    transform[3:, :] /= radius
    return normalize_rows(-faces @ transform).reshape(-1, 6)


def compute_rotation_angle(rotation_a: np.ndarray, rotation_b: np.ndarray) -> float:
    """Return the angle [rad] of the relative rotation ``R_a^T R_b``."""
    chord = float(np.linalg.norm(rotation_a - rotation_b)) / (2.0 * np.sqrt(2.0))
    return 2.0 * float(np.arcsin(min(chord, 1.0)))


def _certify_inside(original: ContactSurface, candidate: ContactSurface) -> float:
    """Return ``max(u @ g)``: candidate's unit generators against original's exact faces."""
    faces = normalize_rows(compute_surface_face(original)
                           @ np.linalg.inv(compute_surface_to_world(original)))
    generators = normalize_rows(
        (compute_surface_to_world(candidate) @ compute_surface_span(candidate)).T).T
    return float(np.max(faces @ generators))


def _shrunk(surface: ContactSurface, rotation: np.ndarray, shrink: float) -> ContactSurface:
    """Return ``surface`` with ``rotation`` and size and friction scaled by ``1 - shrink``."""
    return ContactSurface(center=surface.center, rotation=rotation,
                          length=surface.length * (1.0 - shrink),
                          width=surface.width * (1.0 - shrink), mu=surface.mu * (1.0 - shrink),
                          friction_model=surface.friction_model, name=surface.name)


def snap_surfaces(surfaces: Sequence[ContactSurface],
                  max_angle: float = SNAP_ANGLE) -> Tuple[list, str]:
    """
    Give nearly parallel surfaces exactly equal orientations, conservatively.

    Surfaces within ``max_angle`` of an earlier one (the group's leader) take the leader's
    rotation. Every surface of the group, the leader too, is shrunk by one common factor in
    size and friction, grown until each new cone's generators satisfy the surface's original
    exact face form (the certificate). The common factor keeps edges that were aligned
    exactly aligned: a slightly smaller copy beside an aligned one would be the nearly
    degenerate case again.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance.
    max_angle : float
        Largest orientation difference snapped [rad].

    Returns
    -------
    tuple
        The new surfaces (same order) and a description of what was snapped ('' if
        nothing).

    Raises
    ------
    ConeError
        If no shrink factor yields a certificate.

    """
    leaders = list(range(len(surfaces)))
    for index, surface in enumerate(surfaces):
        for earlier in range(index):
            angle = compute_rotation_angle(surfaces[earlier].rotation, surface.rotation)
            if leaders[earlier] == earlier and 0.0 < angle < max_angle:
                leaders[index] = earlier
                break
    result = list(surfaces)
    notes = []
    for leader in sorted(set(leaders)):
        group = [i for i, lead in enumerate(leaders) if lead == leader]
        if len(group) == 1:
            continue
        rotation = surfaces[leader].rotation
        angle = max(compute_rotation_angle(rotation, surfaces[i].rotation) for i in group)
        # First guess: a quarter of a first-order bound on how far friction edges and
        # corners move; the certificates decide, growing the shrink until all hold.
        bound = max(2.0 * angle * (1.0 + s.pyramid_mu ** 2) / s.pyramid_mu
                    + 2.0 * angle * np.hypot(s.half_length, s.half_width)
                    / min(s.half_length, s.half_width) for s in (surfaces[i] for i in group))
        shrink = max(SNAP_MIN_SHRINK, 0.25 * bound)
        for _ in range(SNAP_ATTEMPTS):
            if shrink >= 1.0:
                break
            candidates = {i: _shrunk(surfaces[i], rotation, shrink) for i in group}
            certificate = max(_certify_inside(surfaces[i], candidates[i]) for i in group)
            if certificate <= SNAP_TOLERANCE:
                for i in group:
                    result[i] = candidates[i]
                notes.append(f'surfaces {group} snapped by up to {angle:.2e} rad, shrunk by '
                             f'{shrink:.2e} (certificate {certificate:.1e})')
                break
            shrink *= 1.5
        else:
            raise ConeError(f'surfaces {group}: no certified snap for {angle:.3g} rad')
    return result, '; '.join(notes)


def _closest_orientation_gap(surfaces: Sequence[ContactSurface]) -> float:
    """Return the smallest nonzero angle [rad] between two surfaces' orientations (or inf)."""
    gaps = [compute_rotation_angle(a.rotation, b.rotation)
            for i, a in enumerate(surfaces) for b in surfaces[i + 1:]]
    return min((gap for gap in gaps if gap > 0.0), default=float('inf'))


def _convert_float_once(conditioned: np.ndarray, row_order: cdd.RowOrderType):
    """Convert conditioned generators in float with one insertion order and verify."""
    faces = normalize_rows(compute_face_from_span(conditioned, 'float', row_order))
    faces = faces.reshape(-1, 6)
    face_residual = compute_face_residual(faces, conditioned)
    if face_residual > FACE_TOLERANCE:
        raise ConeError(f'faces violated by a generator by {face_residual:.3g}')
    if has_ambiguous_incidence(faces @ conditioned):
        # Nearly degenerate: neither certificate below is reliable on such output.
        raise ConeError(f'a generator lies within {INCIDENCE_GAP:g} of a face without '
                        'being on it (nearly degenerate stance)')
    ray_residual = _compute_ray_residual(faces, conditioned)
    if ray_residual > RAY_TOLERANCE:
        raise ConeError(f'faces admit a ray outside the span (residual {ray_residual:.3g})')
    return faces, face_residual, ray_residual


def _convert_float(surfaces: Sequence[ContactSurface], conditioning=None,
                   row_orders: Sequence[cdd.RowOrderType] = FLOAT_ROW_ORDERS):
    """
    Run the conditioned, verified float conversion; return (faces, residuals) or raise.

    Each of ``row_orders`` is tried until one gives a verified cone. ``conditioning`` is
    the surfaces' :func:`_compute_conditioned_span`, if already computed.
    """
    conditioned, centroid, radius = conditioning or _compute_conditioned_span(surfaces)
    errors = []
    for row_order in row_orders:
        try:
            faces, face_residual, ray_residual = _convert_float_once(conditioned, row_order)
        except ConeError as err:
            errors.append(f'{row_order.name.lower()} order: {err}')
            continue
        unique, _ = remove_duplicate_rows(faces)
        return (map_conditioned_faces(unique, centroid, radius), len(faces), face_residual,
                ray_residual)
    raise ConeError('; '.join(errors))


def compute_giwc(surfaces: Sequence[ContactSurface], arithmetic: str = 'auto') -> Giwc:
    """
    Compute the verified face form of a stance's GIWC.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        Active contacts of the stance, at least one.
    arithmetic : str
        ``'auto'`` (closed form for one contact, float with verification, exact fallback),
        ``'float'`` (no fallback: raise if verification fails) or ``'exact'``.

    Returns
    -------
    Giwc
        The face form and its provenance.

    Raises
    ------
    ConeError
        If no method produced a verified cone.

    """
    start = time.perf_counter()
    surfaces = list(surfaces)
    if not surfaces:
        raise ConeError('a stance needs at least one contact surface')
    if arithmetic not in ('auto', 'float', 'exact'):
        raise ConeError(f"arithmetic must be 'auto', 'float' or 'exact', got {arithmetic!r}")
    span_world = -compute_stance_span(surfaces)
    if len(surfaces) == 1:
        # The closed form is exact whatever the arithmetic asked for.
        surface = surfaces[0]
        # U_surf w_s <= 0 with w_s = A^-1 w_c = -A^-1 w_gi.
        inverse = np.linalg.inv(compute_surface_to_world(surface))
        faces = normalize_rows(-compute_surface_face(surface) @ inverse)
        residual = compute_face_residual(faces, normalize_rows(span_world.T).T)
        return Giwc(faces, span_world, 'closed_form', len(faces), residual, 0.0,
                    time.perf_counter() - start)
    notes = []
    conditioning = _compute_conditioned_span(surfaces)
    if arithmetic in ('auto', 'float'):
        full_residual = _compute_full_space_residual(conditioning[0])
        if full_residual <= FULL_SPACE_TOLERANCE:
            return Giwc(np.zeros((0, 6)), span_world, 'full_space', 0, 0.0, full_residual,
                        time.perf_counter() - start)
        # Surfaces a hair apart: fewer float attempts before snapping, none at all below
        # FLOAT_MIN_ANGLE (where they would only delay it).
        gap = _closest_orientation_gap(surfaces) if arithmetic == 'auto' else float('inf')
        row_orders = () if gap < FLOAT_MIN_ANGLE else \
            FLOAT_ROW_ORDERS[:1] if gap < SNAP_ANGLE else FLOAT_ROW_ORDERS
        if not row_orders:
            notes.append(f'float conversion skipped: surfaces {gap:.2g} rad apart (below '
                         f'{FLOAT_MIN_ANGLE:g} rad float conversion does not verify)')
        else:
            try:
                faces, rows_raw, face_residual, ray_residual = _convert_float(
                    surfaces, conditioning, row_orders)
                return Giwc(faces, span_world, 'float', rows_raw, face_residual,
                            ray_residual, time.perf_counter() - start)
            except ConeError as err:
                notes.append(f'float conversion failed: {err}')
        if arithmetic == 'float':
            raise ConeError(f'{len(surfaces)}-contact stance: {"; ".join(notes)}')
        try:
            snapped, snap_notes = snap_surfaces(surfaces)
            if snap_notes:
                notes.append(snap_notes)
                faces, rows_raw, face_residual, ray_residual = _convert_float(snapped)
                # The cone is the snapped stance's (a certified subset): report its span.
                return Giwc(faces, -compute_stance_span(snapped), 'snapped', rows_raw,
                            face_residual, ray_residual, time.perf_counter() - start,
                            '; '.join(notes))
        except ConeError as err:
            notes.append(f'snapped conversion failed: {err}')
    conditioned, centroid, radius = conditioning
    integer = compute_integer_generators(conditioned)
    faces = normalize_rows(compute_face_from_span(integer, 'exact', EXACT_ROW_ORDER))
    faces = faces.reshape(-1, 6)
    face_residual = compute_face_residual(faces, conditioned)
    if face_residual > EXACT_FACE_TOLERANCE:
        raise ConeError(
            f'{len(surfaces)}-contact stance: exact conversion residual {face_residual:.3g} '
            f'exceeds {EXACT_FACE_TOLERANCE:g} ({"; ".join(notes)})')
    unique, _ = remove_duplicate_rows(faces)
    return Giwc(map_conditioned_faces(unique, centroid, radius), span_world, 'exact', len(faces),
                face_residual, float('nan'), time.perf_counter() - start, '; '.join(notes))
