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
A stance's contact-wrench generators in exact integer arithmetic, structure preserved.

The face-form certificate (:mod:`giwc_planner.cones.certificate`) decides incidences exactly,
so it needs generators that are exact numbers. Rounding each generator on its own would
break the exact coincidences of a stance (the four corner forces of one friction edge are
coplanar, two parallel feet share their edge directions) into slivers 1e-16 thin, which no
floating-point double description resolves. Here the *geometry* is rounded instead, to a
grid of ``2**-GEOMETRY_BITS``:

- each rotation becomes the exactly orthogonal rational rotation of its integer-rounded
  quaternion ``q``: ``R_q = M(q) / |q|^2`` with ``M`` the quaternion's integer matrix, so
  tangents and normal are exactly orthonormal and equal rotations stay equal;
- centers (relative to the stance centroid, over the stance radius), half sizes and ``mu``
  are rounded to the same grid.

The generators ``(f, c x f)`` of the corners ``c = p +- X t_1 +- Y t_2`` and pyramid edges
``f = n +- mu t_1 +- mu t_2`` are then computed exactly, as Python integers, and each is
divided by the greatest common divisor of its entries (a positive scaling of each
generator, which leaves the cone and every linear relation's support unchanged, and
shortens the integers the certificate's exact arithmetic works with from about 180 to
about 60-120 bits). Every exact relation of the real geometry that follows from
rectangles, orthonormal frames and shared rotations holds exactly; the rounded geometry is
within about ``2**-GEOMETRY_BITS`` (1e-9) of the given one, in metres over the stance
radius and in radians.
"""

from dataclasses import dataclass
import math
from typing import List, Optional, Sequence, Tuple

import flint
import numpy as np

from ..geometry.contact import ContactSurface
from ..geometry.rotations import quaternion_from_rotation

#: Resolution of the rounded geometry: quaternions, relative positions, half sizes and mu
#: are rounded to multiples of ``2**-GEOMETRY_BITS``.
GEOMETRY_BITS = 30
#: Corner signs ``(s_x, s_y)`` and pyramid edge signs, in the order of
#: :func:`giwc_planner.cones.wrench_cone.compute_surface_span` (corner by corner, 4 edges each).
SIGNS = ((1, 1), (-1, 1), (-1, -1), (1, -1))


@dataclass(frozen=True, eq=False)
class ExactSpan:
    """
    A stance's contact-wrench generators, exact and as unit floats.

    Attributes
    ----------
    columns : list of list of flint.fmpz
        ``16 n`` generators, 6 exact integers each: ``(f, tau)`` in the conditioned frame
        (torques about the stance centroid, divided by the stance radius), each scaled by
        a positive rational to a primitive integer vector (entries without a common
        divisor). Their cone is the certified one.
    unit : np.ndarray
        Shape (6, 16 n), the same generators as unit float columns (rounded), for the
        floating-point double description and the sign filters.
    scales : list of int, optional
        The positive integer each column was divided by: ``scales[j] * columns[j]`` are
        the generators at one common scale, where the exact relations of a rectangle's
        corners and edges have small integer coefficients (the certificate tries those
        before exact ranks); None when unknown.
    norms : np.ndarray, optional
        Shape (16 n,), float norms of the generators at that common scale,
        ``scales[j] * |columns[j]|`` (the certificate's relation guesses); None when
        unknown.

    """

    columns: List[list]
    unit: np.ndarray
    scales: Optional[List[int]] = None
    norms: Optional[np.ndarray] = None

    @property
    def num_generators(self) -> int:
        """Return the number of generators ``16 n``."""
        return len(self.columns)


def _cross(a: Sequence[int], b: Sequence[int]) -> List[int]:
    """Return the exact cross product of two integer 3-vectors."""
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _primitive(column: List[int]) -> Tuple[List[int], int]:
    """Return an integer vector divided by the greatest common divisor of its entries, and it."""
    divisor = math.gcd(*column)
    return ([v // divisor for v in column] if divisor > 1 else column), divisor


def compute_rational_rotation(rotation: np.ndarray, bits: int = GEOMETRY_BITS):
    """
    Return an exactly orthogonal rational rotation near ``rotation``.

    Parameters
    ----------
    rotation : np.ndarray
        Shape (3, 3), a proper rotation.
    bits : int
        The quaternion is rounded to integers after scaling by ``2**bits``.

    Returns
    -------
    tuple
        ``(M, D)``: ``M`` a 3x3 list of integers and ``D = |q|^2`` an integer with
        ``M M^T = D^2 I`` exactly; the rotation is ``M / D``.

    """
    x, y, z, w = (int(v) for v in np.round(quaternion_from_rotation(rotation) * 2.0 ** bits))
    matrix = [[w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)],
              [2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)],
              [2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z]]
    return matrix, w * w + x * x + y * y + z * z


def compute_exact_span(surfaces: Sequence[ContactSurface], centroid: np.ndarray,
                       radius: float, bits: int = GEOMETRY_BITS) -> ExactSpan:
    """
    Compute a stance's generators exactly on its rounded geometry (conditioned frame).

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The stance.
    centroid : np.ndarray
        Shape (3,), reference point of the torques [m] (world frame).
    radius : float
        Torque scale [m]: positions are divided by it.
    bits : int
        Resolution of the rounded geometry (see the module docstring).

    Returns
    -------
    ExactSpan
        ``16 n`` generators, surface by surface in the order of ``surfaces``.

    """
    scale = 1 << bits
    columns = []
    for surface in surfaces:
        matrix, denominator = compute_rational_rotation(surface.rotation, bits)
        tangent_x = [row[0] for row in matrix]  # all three at scale D
        tangent_y = [row[1] for row in matrix]
        normal = [row[2] for row in matrix]
        half_x = int(round(surface.half_length / radius * scale))  # at scale 2^bits
        half_y = int(round(surface.half_width / radius * scale))
        mu = int(round(surface.pyramid_mu * scale))
        center = [int(v) * denominator
                  for v in np.round((surface.center - centroid) / radius * scale)]
        common = scale * denominator  # corners and forces below are at this scale
        forces = [[normal[i] * scale + mu * (edge_x * tangent_x[i] + edge_y * tangent_y[i])
                   for i in range(3)] for edge_x, edge_y in SIGNS]
        scaled = [[f * common for f in force] for force in forces]
        for corner_x, corner_y in SIGNS:
            corner = [center[i] + corner_x * half_x * tangent_x[i]
                      + corner_y * half_y * tangent_y[i] for i in range(3)]
            for force, linear in zip(forces, scaled):
                columns.append(_primitive(linear + _cross(corner, force)))
    unit = np.array([[float(v) for v in column] for column, _ in columns]).T
    norms = np.linalg.norm(unit, axis=0)
    unit /= norms
    scales = [divisor for _, divisor in columns]
    return ExactSpan([[flint.fmpz(v) for v in column] for column, _ in columns], unit, scales,
                     norms * np.array([float(v) for v in scales]))
