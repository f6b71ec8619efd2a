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
Conservative snapping of nearly parallel contact surfaces.

Two feet a few milliradians apart make the stance cone nearly degenerate: a double
description in floating point then fails, and the exact one is slow. Snapping gives such
surfaces exactly equal orientations, each slightly smaller in size and friction, with a
certificate that every generator of a snapped surface lies in the original surface's exact
cone: the snapped stance's cone is inside the true one (conservative, never unsafe), and
:attr:`giwc_planner.cones.giwc.Giwc.face_residual` measures what it loses.
"""

from typing import Sequence, Tuple

import numpy as np

from .double_description import normalize_rows
from .wrench_cone import compute_surface_face, compute_surface_span, compute_surface_to_world
from ..exceptions import ConeError
from ..geometry.contact import ContactSurface

#: Surfaces whose orientations differ by less than this [rad] may be snapped together.
SNAP_ANGLE = 5e-3
#: Snapped surfaces off the leader's plane by less than this [m] are moved onto it.
SNAP_OFFSET = 1e-6
#: Largest ``u @ g`` of a snapped surface's generator against its original cone.
SNAP_TOLERANCE = 1e-12
#: Shrink attempts (each 1.5 times the previous) before snapping gives up.
SNAP_ATTEMPTS = 12
#: Smallest relative shrink of a snapped surface: a shrink of 1e-8 would leave edges
#: nearly (not exactly) aligned, the degenerate case float arithmetic fails on.
SNAP_MIN_SHRINK = 2e-3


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


def _shrunk(surface: ContactSurface, rotation: np.ndarray, shrink: float,
            plane: Tuple[np.ndarray, np.ndarray], angle: float) -> ContactSurface:
    """
    Return ``surface`` with ``rotation``, size and friction scaled by ``1 - shrink``.

    Its center moves onto the anchor's ``plane`` (a point and the normal) when it is off it
    by less than :data:`SNAP_OFFSET` or than the tilt ``angle`` [rad] makes over their
    distance: parallel surfaces micrometres apart are the nearly degenerate case again.
    """
    point, normal = plane
    offset = float(normal @ (surface.center - point))
    reach = max(SNAP_OFFSET, 2.0 * angle * float(np.linalg.norm(surface.center - point)))
    center = surface.center - offset * normal if abs(offset) < reach else surface.center
    return ContactSurface(center=center, rotation=rotation,
                          length=surface.length * (1.0 - shrink),
                          width=surface.width * (1.0 - shrink), mu=surface.mu * (1.0 - shrink),
                          friction_model=surface.friction_model, name=surface.name)


def snap_surfaces(surfaces: Sequence[ContactSurface],
                  max_angle: float = SNAP_ANGLE) -> Tuple[list, str]:
    """
    Give nearly parallel surfaces exactly equal orientations, conservatively.

    Surfaces within ``max_angle`` of an earlier one (the group's leader) form a group and
    take the rotation of its most axis-aligned member (and that member's plane, if within
    :data:`SNAP_OFFSET` of it). Every surface of the group is shrunk by one common factor in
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
        # The group's most axis-aligned rotation (smallest sum of |R_ij|, 3 for a signed
        # permutation): its exact zeros keep the floating-point proposal well conditioned.
        anchor = min(group, key=lambda i: float(np.sum(np.abs(surfaces[i].rotation))))
        rotation = surfaces[anchor].rotation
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
            plane = (surfaces[anchor].center, rotation[:, 2])
            candidates = {i: _shrunk(surfaces[i], rotation, shrink, plane, angle) for i in group}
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


def compute_closest_gap(surfaces: Sequence[ContactSurface]) -> float:
    """Return the smallest nonzero angle [rad] between two surfaces' orientations (or inf)."""
    gaps = [compute_rotation_angle(a.rotation, b.rotation)
            for i, a in enumerate(surfaces) for b in surfaces[i + 1:]]
    return min((gap for gap in gaps if gap > 0.0), default=float('inf'))
