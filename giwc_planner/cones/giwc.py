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
Gravito-inertial wrench cone (GIWC) of a stance, proved (cached by :mod:`.cache`).

For a stance (set of active surfaces ``i``), the contact wrench about the world origin is
``w_c = sum_i A_i w_i`` with ``A_i`` =
:func:`~giwc_planner.cones.wrench_cone.compute_surface_to_world` and ``w_i`` in surface
``i``'s cone. Newton-Euler for the point-mass CoM gives ``w_gi = -w_c`` with
``w_gi = (m (g - a), p x m (g - a))`` (seed eq. 9), so the GIWC span is
``V_GIWC = -[A_1 V_surf^1 ... A_n V_surf^n]`` (seed eq. 5-6) and its face form ``U_giwc``
satisfies ``U_giwc @ w_gi <= 0`` (seed eq. 7).

How the face form is obtained, recorded in :attr:`Giwc.method`:

- ``'closed_form'``: one surface; the closed-form rectangle rows mapped to the world, exact.
- ``'full_space'``: the generators positively span all of R^6 (force closure, e.g. hands
  squeezing facing walls), so the cone has no face (:mod:`.force_closure`).
- ``'float'``: cddlib double description in floating point of the stance's exact span
  (:mod:`.exact_span`: the geometry rounded to about 1e-9, conditioned: torques about the
  stance centroid over the stance radius), **proved** by :mod:`.certificate`: every
  returned row is an exact facet and no facet is missing. Floating point only proposes.
- ``'snapped'``: when the float proposal fails on surfaces whose orientations differ by
  less than :data:`~.snap.SNAP_ANGLE` (nearly coplanar stances), the nearly parallel
  surfaces are snapped to one orientation, slightly smaller, with a certificate that the
  snapped cone is inside the true one (:mod:`.snap`), then proposed in float and proved.
  Conservative: :attr:`Giwc.face_residual` measures the margin it loses.
- ``'exact'``: otherwise, cddlib's double description in GMP rationals of the exact span,
  proved the same way.

A cone that none of these proves raises :class:`~giwc_planner.exceptions.ConeError`; an
unproved face form is never returned.
"""

from dataclasses import dataclass
from fractions import Fraction
import math
import time
from typing import List, Optional, Sequence, Tuple

import cdd
import cdd.gmp
import numpy as np
from scipy.optimize import nnls

from .certificate import certify_face_form, FaceCertificate
from .double_description import compute_face_from_span, normalize_rows
from .exact_span import compute_exact_span, ExactSpan
from .force_closure import are_forces_pointed, compute_full_space_residual, FULL_SPACE_TOLERANCE
from .snap import compute_closest_gap, SNAP_ANGLE, snap_surfaces
from .wrench_cone import compute_surface_face, compute_surface_span, compute_surface_to_world
from ..exceptions import ConeError
from ..geometry.contact import ContactSurface
from ..geometry.rotations import compute_skew

__all__ = ['are_forces_pointed', 'compute_giwc', 'Giwc']

#: Largest ``u @ v`` of a returned unit face row and a unit generator of the stance's true
#: geometry (conditioned frame): the geometry the face form is exact for is within about
#: 1e-9 of it.
FACE_TOLERANCE = 1e-8
#: Largest distance of an extreme ray of the face form (a unit generator of the rounded
#: geometry) to the true generator it was rounded from: a witness that the ray lies within
#: this of the true cone.
RAY_TOLERANCE = 1e-8
#: Grid of the conditioning centroid [m].
CENTROID_GRID = 1e-3
#: cddlib insertion orders tried in turn for the float proposal (each on the rounded span,
#: then on the given one). Measured on pycddlib 3.0.2: the lowest-index-first order
#: proposes a provable face form on most stances and is 1.5-2.5x faster than cddlib's
#: default on 3 and 4 contacts; the highest-index-first order covers most of the rest.
FLOAT_ROW_ORDERS = (cdd.RowOrderType.MIN_INDEX, cdd.RowOrderType.MAX_INDEX)
#: cddlib insertion order of the exact path.
EXACT_ROW_ORDER = cdd.RowOrderType.MIN_INDEX
#: Below this orientation gap [rad] no float proposal is tried (snapping directly): in a
#: sweep of feet 1e-8 to 5e-2 rad apart none was provable below it.
FLOAT_MIN_ANGLE = 1e-3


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
        Rows proposed by the double description, before duplicates were removed.
    face_residual : float
        ``max(u @ v)`` over the unit faces and the unit generators of the stance's given
        geometry (conditioned frame): at most :data:`FACE_TOLERANCE` (the rounding of the
        geometry), except for ``'snapped'``, where it is the margin lost (> 0).
    ray_residual : float
        Largest distance of an extreme ray of the faces (a unit generator of the rounded
        geometry) to the unit generator it was rounded from, which lies in the true cone
        (in the snapped stance's for ``'snapped'``, itself inside the true one); 0 for the
        closed form and for ``'full_space'`` the force-closure residual.
    time_s : float
        Wall time spent computing and proving [s].
    notes : str
        Why a fallback was taken, if one was.
    faces_checked : int
        Faces of every dimension the completeness proof enumerated (0 when not proved by
        :mod:`.certificate`).

    """

    faces: np.ndarray
    span: np.ndarray
    method: str
    rows_raw: int
    face_residual: float
    ray_residual: float
    time_s: float
    notes: str = ''
    faces_checked: int = 0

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
    """
    Return the stance centroid [m] and radius [m] used to condition the conversion.

    The centroid is rounded to :data:`CENTROID_GRID`: any reference point conditions the
    torques, and a round one keeps exact zeros exact (a centroid 1e-6 m off a foot's plane
    turns them into 1e-6 entries, which floating-point double description handles badly).
    """
    vertices = np.vstack([surface.vertices_in_world() for surface in surfaces])
    centroid = np.round(vertices.mean(axis=0) / CENTROID_GRID) * CENTROID_GRID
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


def compute_conditioned_span(surfaces: Sequence[ContactSurface], centroid: np.ndarray,
                             radius: float) -> np.ndarray:
    """
    Return the stance's unit generators in the conditioned frame.

    Wrenches are taken about ``centroid`` [m], torques divided by ``radius`` [m] and each
    generator scaled to unit norm: shape (6, 16 n).
    """
    conditioned = compute_stance_span(surfaces, centroid)
    conditioned[3:] /= radius
    return normalize_rows(conditioned.T).T


def _compute_conditioned_span(surfaces: Sequence[ContactSurface]):
    """Return the stance's conditioned unit generators, its centroid [m] and radius [m]."""
    centroid, radius = compute_conditioning(surfaces)
    return compute_conditioned_span(surfaces, centroid, radius), centroid, radius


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


def _compute_residuals(certificate: FaceCertificate, span: ExactSpan, reference: np.ndarray,
                       rounded_from: np.ndarray) -> Tuple[float, float]:
    """
    Return ``(face_residual, ray_residual)`` of a proved conditioned face form.

    Parameters
    ----------
    certificate : FaceCertificate
        The proved faces of ``span``.
    span : ExactSpan
        The exact span they were proved for.
    reference : np.ndarray
        Shape (6, k), unit generators of the stance as given (conditioned).
    rounded_from : np.ndarray
        Shape (6, k), the unit generators ``span`` was rounded from (``reference``, or the
        snapped stance's).

    """
    face_residual = float(np.max(certificate.normals @ reference))
    extreme = certificate.extreme
    gaps = np.linalg.norm(span.unit[:, extreme] - rounded_from[:, extreme], axis=0)
    return face_residual, float(np.max(gaps)) if gaps.size else 0.0


def _propose_float(span: ExactSpan, row_orders, given: Optional[np.ndarray] = None
                   ) -> Tuple[FaceCertificate, int]:
    """
    Propose faces by float double description and prove them; raise if none proves.

    The proposals are double descriptions, in each of ``row_orders`` in turn, of the exact
    span's unit generators, then of ``given`` (the stance's unrounded unit generators, whose
    floating-point conversion sometimes succeeds where the rounded one does not). Order by
    order: in the stances measured where the first order failed on the rounded span (4
    overhangs, of about 400 random double supports and the benchmark's), it proved on the
    given span and the second order on the rounded span did not.
    """
    errors = []
    sources = [('', span.unit)] + ([('given span, ', given)] if given is not None else [])
    for row_order in row_orders:
        for label, generators in sources:
            try:
                proposal = normalize_rows(compute_face_from_span(generators, 'float', row_order))
                return certify_face_form(proposal.reshape(-1, 6), span), len(proposal)
            except ConeError as err:
                errors.append(f'{label}{row_order.name.lower()} order: {err}')
    raise ConeError('; '.join(errors))


def _propose_exact(span: ExactSpan) -> Tuple[FaceCertificate, int]:
    """Compute the faces by exact (GMP) double description and prove them."""
    rows = [[0] + [int(v) for v in column] for column in span.columns]
    try:
        inequalities = cdd.gmp.copy_inequalities(cdd.gmp.polyhedron_from_matrix(
            cdd.gmp.matrix_from_array(rows, rep_type=cdd.RepType.GENERATOR),
            row_order=EXACT_ROW_ORDER))
    except RuntimeError as err:
        raise ConeError(f'cddlib (exact) failed: {err}') from err
    if inequalities.lin_set or not len(inequalities.array):
        raise ConeError('the exact cone is not pointed and full-dimensional')
    # cdd row [0, h] means h @ x >= 0: faces -h; incidences read exactly, on integer rows
    # (each rational row times the lcm of its denominators: the same direction) and the
    # integer generators, in Python integers (Fraction sums took 0.37 s a cone).
    exact_rows = [[-Fraction(value) for value in row[1:]] for row in inequalities.array
                  if any(value != 0 for value in row[1:])]
    if not exact_rows:
        raise ConeError('the exact cone has no face: it is all of R^6')
    integer_rows = []
    for row in exact_rows:
        scale = math.lcm(*(value.denominator for value in row))
        integer_rows.append([value.numerator * (scale // value.denominator) for value in row])
    columns = np.array([[int(v) for v in column] for column in span.columns], dtype=object)
    incidence = (np.array(integer_rows, dtype=object) @ columns.T) == 0
    proposal = normalize_rows(np.array(exact_rows, dtype=float))
    return certify_face_form(proposal, span, incidence, dependent_volume=0.0), len(proposal)


def _finish(certificate: FaceCertificate, rows_raw: int, span: ExactSpan, method: str,
            surfaces: Sequence[ContactSurface], reference: np.ndarray, centroid: np.ndarray,
            radius: float, start: float, notes: List[str]) -> Giwc:
    """
    Package a proved conditioned face form as the world-frame GIWC of ``surfaces``.

    ``surfaces`` is the stance the face form stands for (the snapped one for
    ``'snapped'``); ``reference`` the given stance's conditioned unit generators.
    """
    faces = certificate.normals
    rounded_from = reference if method != 'snapped' \
        else compute_conditioned_span(surfaces, centroid, radius)
    face_residual, ray_residual = _compute_residuals(certificate, span, reference, rounded_from)
    if method != 'snapped' and face_residual > FACE_TOLERANCE:
        raise ConeError(f'proved faces are violated by a generator of the true geometry by '
                        f'{face_residual:.3g}')
    if ray_residual > RAY_TOLERANCE:
        raise ConeError(f'an extreme ray of the proved faces is {ray_residual:.3g} from the '
                        'true cone')
    # The certificate's facets are distinct hyperplanes, so are their images under the
    # invertible conditioning map: no duplicate row to remove.
    return Giwc(map_conditioned_faces(faces, centroid, radius), -compute_stance_span(surfaces),
                method, rows_raw, face_residual, ray_residual, time.perf_counter() - start,
                '; '.join(notes), certificate.faces_checked)


def compute_giwc(surfaces: Sequence[ContactSurface], arithmetic: str = 'auto') -> Giwc:
    """
    Compute the proved face form of a stance's GIWC.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        Active contacts of the stance, at least one.
    arithmetic : str
        ``'auto'`` (closed form for one contact; else float proposal, snap, exact),
        ``'float'`` (float proposal only: raise if it cannot be proved) or ``'exact'``.

    Returns
    -------
    Giwc
        The face form and its provenance.

    Raises
    ------
    ConeError
        If no method produced a proved cone.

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
    reference, centroid, radius = _compute_conditioned_span(surfaces)
    full_residual = compute_full_space_residual(reference)
    if full_residual <= FULL_SPACE_TOLERANCE:
        return Giwc(np.zeros((0, 6)), span_world, 'full_space', 0, 0.0, full_residual,
                    time.perf_counter() - start)
    span = None  # the exact span, where first needed (a snapped stance never needs it)
    notes = []
    if arithmetic != 'exact':
        # Surfaces a hair apart: fewer float attempts before snapping, none at all below
        # FLOAT_MIN_ANGLE (where they would only delay it).
        gap = compute_closest_gap(surfaces) if arithmetic == 'auto' else float('inf')
        row_orders = () if gap < FLOAT_MIN_ANGLE else \
            FLOAT_ROW_ORDERS[:1] if gap < SNAP_ANGLE else FLOAT_ROW_ORDERS
        if row_orders:
            span = compute_exact_span(surfaces, centroid, radius)
            try:
                certificate, rows_raw = _propose_float(span, row_orders, reference)
                return _finish(certificate, rows_raw, span, 'float', surfaces, reference,
                               centroid, radius, start, notes)
            except ConeError as err:
                notes.append(f'float proposal failed: {err}')
        else:
            notes.append(f'float proposal skipped: surfaces {gap:.2g} rad apart (below '
                         f'{FLOAT_MIN_ANGLE:g} rad none proves)')
        if arithmetic == 'float':
            raise ConeError(f'{len(surfaces)}-contact stance: {"; ".join(notes)}')
        try:
            snapped, snap_notes = snap_surfaces(surfaces)
            if snap_notes:
                notes.append(snap_notes)
                snapped_centroid, snapped_radius = compute_conditioning(snapped)
                snapped_span = compute_exact_span(snapped, snapped_centroid, snapped_radius)
                certificate, rows_raw = _propose_float(snapped_span, FLOAT_ROW_ORDERS)
                return _finish(certificate, rows_raw, snapped_span, 'snapped', snapped,
                               compute_conditioned_span(surfaces, snapped_centroid,
                                                        snapped_radius),
                               snapped_centroid, snapped_radius, start, notes)
        except ConeError as err:
            notes.append(f'snapped proposal failed: {err}')
    if span is None:
        span = compute_exact_span(surfaces, centroid, radius)
    try:
        certificate, rows_raw = _propose_exact(span)
    except ConeError as err:
        raise ConeError(f'{len(surfaces)}-contact stance: exact double description not '
                        f'proved: {err} ({"; ".join(notes)})') from err
    return _finish(certificate, rows_raw, span, 'exact', surfaces, reference, centroid,
                   radius, start, notes)
