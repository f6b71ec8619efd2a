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
Contact wrench cone (CWC) of one rectangular surface, in span and face form.

Notation follows the report (seed sections 2.1-2.2). A wrench is ``w = (f, tau)``: force
[N] then torque [N m], 6 entries. For a surface with half sizes ``X, Y`` and pyramid
friction ``mu``:

- span form (seed eq. 3-4): ``V_surf = A_surf [V_point^1 ... V_point^4]``, where each
  corner ``r_i = (+-X, +-Y, 0)`` carries the pyramid generators ``(+-mu, +-mu, 1)`` and
  ``A_surf`` maps a corner force to the wrench ``(f, r_i x f)`` at the surface center;
- face form (seed Fig. 1a; Caron, Pham and Nakamura, ICRA 2015): the 16 rows ``U_surf``
  with ``U_surf @ w <= 0`` for wrenches at the center, in the surface frame.

Both are in the **surface frame at the surface center**. :func:`compute_surface_to_world`
gives the 6x6 map to the world frame about a reference point.
"""

from functools import lru_cache

import numpy as np

from ..geometry.contact import ContactSurface
from ..geometry.rotations import compute_skew

#: Sign pattern of the four pyramid edges (x, y) of the linearized friction cone.
PYRAMID_SIGNS = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])


def compute_pyramid_span(mu: float) -> np.ndarray:
    """
    Return the four edges of the friction pyramid ``|f_x|, |f_y| <= mu f_z``.

    Returns
    -------
    np.ndarray
        Shape (3, 4), columns ``(+-mu, +-mu, 1)``, surface frame.

    """
    return np.vstack([mu * PYRAMID_SIGNS.T, np.ones(4)])


def compute_surface_span(surface: ContactSurface) -> np.ndarray:
    """
    Compute the span form ``V_surf`` of a surface's contact wrench cone (seed eq. 3-4).

    Returns
    -------
    np.ndarray
        Shape (6, 16), columns are wrenches (f [N], tau [N m]) per unit force, at the
        surface center, surface frame (corner by corner, four pyramid edges each).
        Read-only: the same array is returned for surfaces of one size and friction.

    """
    return _compute_rectangle_span(surface.half_length, surface.half_width,
                                   surface.pyramid_mu)


@lru_cache(maxsize=256)
def _compute_rectangle_span(half_length: float, half_width: float, mu: float) -> np.ndarray:
    pyramid = compute_pyramid_span(mu)
    x, y = half_length, half_width
    columns = []
    for corner in ((x, y, 0.0), (-x, y, 0.0), (-x, -y, 0.0), (x, -y, 0.0)):
        columns.append(np.vstack([pyramid, compute_skew(np.array(corner)) @ pyramid]))
    span = np.hstack(columns)
    span.setflags(write=False)
    return span


def compute_surface_face(surface: ContactSurface) -> np.ndarray:
    """
    Compute the closed-form face form ``U_surf`` of a rectangle's contact wrench cone.

    This is the 16-row matrix of the seed's Fig. 1a (Caron, Pham and Nakamura 2015): exact,
    no double description needed.

    Returns
    -------
    np.ndarray
        Shape (16, 6), rows ``u`` with ``u @ w <= 0``, w at the surface center in the
        surface frame.

    """
    mu = surface.pyramid_mu
    x, y = surface.half_length, surface.half_width
    rows = [
        [-1, 0, -mu, 0, 0, 0],
        [+1, 0, -mu, 0, 0, 0],
        [0, -1, -mu, 0, 0, 0],
        [0, +1, -mu, 0, 0, 0],
        [0, 0, -y, -1, 0, 0],
        [0, 0, -y, +1, 0, 0],
        [0, 0, -x, 0, -1, 0],
        [0, 0, -x, 0, +1, 0],
    ]
    # Yaw torque bounds tau_min <= tau_z <= tau_max, one row per sign pattern (s1, s2):
    # s1 Y f_x + s2 X f_y - mu (X + Y) f_z + sign (s1 mu tau_x + s2 mu tau_y + tau_z) <= 0.
    for sign in (-1.0, 1.0):
        for s1 in (-1.0, 1.0):
            for s2 in (-1.0, 1.0):
                rows.append([s1 * y, s2 * x, -(x + y) * mu,
                             sign * s1 * mu, sign * s2 * mu, sign])
    return np.array(rows, dtype=float)


def compute_wrench_transform(rotation: np.ndarray, position: np.ndarray) -> np.ndarray:
    """
    Return the 6x6 map of a wrench in a frame ``(rotation, position)`` to the parent frame.

    A wrench ``(f, tau)`` expressed in a frame rotated by ``rotation`` and taken about
    ``position`` (both in the parent frame) becomes ``(R f, R tau + position x R f)``
    about the parent origin.

    Parameters
    ----------
    rotation : np.ndarray
        Shape (3, 3), frame-to-parent rotation.
    position : np.ndarray
        Shape (3,), frame origin in the parent frame [m].

    Returns
    -------
    np.ndarray
        Shape (6, 6).

    """
    transform = np.zeros((6, 6))
    transform[:3, :3] = rotation
    transform[3:, 3:] = rotation
    transform[3:, :3] = compute_skew(position) @ rotation
    return transform


def compute_surface_to_world(surface: ContactSurface,
                             reference: np.ndarray = np.zeros(3)) -> np.ndarray:
    """
    Map a wrench at the surface center (surface frame) to the world frame about ``reference``.

    Returns
    -------
    np.ndarray
        Shape (6, 6).

    """
    return compute_wrench_transform(surface.rotation, surface.center - np.asarray(reference))
