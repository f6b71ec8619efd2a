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
Rectangular contact surfaces and their friction model.

A :class:`ContactSurface` is a rectangle in the world frame. Its frame has the origin at
the rectangle's center, the z axis along the outward contact normal (pointing from the
environment towards the robot), x along the full ``length`` and y along the full ``width``.
Sizes are **full** sizes in meters; the half sizes ``X = length / 2`` and ``Y = width / 2``
of the report's closed-form face form (seed Fig. 1a) are derived here, in one place.

Friction is the linearized pyramid of the report's eq. 2, ``|f_x| <= mu f_n``,
``|f_y| <= mu f_n``, ``f_n >= 0`` in the surface frame (model ``'outer'``, the seed's), or
the inner pyramid ``|f_x|, |f_y| <= mu / sqrt(2) f_n`` that lies inside the Coulomb cone
(model ``'inner'``, conservative).
"""

import copy
from dataclasses import dataclass
import math
from typing import List, Optional, Sequence

import numpy as np

from .rotations import (compute_skew, quaternion_from_rotation,  # noqa: F401 (re-exported)
                        rotation_from_quaternion, rotation_from_rpy, ROTATION_TOLERANCE)
from ..exceptions import ContactError

#: The report's foot (Table 1): full length and width [m] and friction coefficient [-],
#: the defaults of :func:`make_surface` and of scenario files.
FOOT_LENGTH = 0.24
FOOT_WIDTH = 0.18
FOOT_MU = 0.65

#: Friction pyramid models: name -> factor applied to mu in the pyramid's half-angle.
FRICTION_MODELS = {'outer': 1.0, 'inner': 1.0 / math.sqrt(2.0)}


@dataclass(frozen=True, eq=False)
class ContactSurface:
    """
    A rectangular contact surface in the world frame.

    Attributes
    ----------
    center : np.ndarray
        Shape (3,), rectangle center in the world frame [m].
    rotation : np.ndarray
        Shape (3, 3), ``rotation_surface_to_world``; column 2 is the outward normal.
    length : float
        Full size along the surface x axis [m].
    width : float
        Full size along the surface y axis [m].
    mu : float
        Static friction coefficient [-].
    friction_model : str
        ``'outer'`` (seed eq. 2) or ``'inner'`` (pyramid inside the Coulomb cone).
    name : str
        Optional label (for example ``'left_foot_2'``), used in messages and plots.

    """

    center: np.ndarray
    rotation: np.ndarray
    length: float
    width: float
    mu: float
    friction_model: str = 'outer'
    name: str = ''

    def __post_init__(self):
        """Validate and freeze the fields; raise :class:`ContactError` on bad input."""
        label = f'surface {self.name!r}' if self.name else 'surface'
        center = np.array(self.center, dtype=float).reshape(-1)
        if center.shape != (3,) or not np.all(np.isfinite(center)):
            raise ContactError(f'{label}: center must be 3 finite numbers, got {self.center!r}')
        rotation = np.array(self.rotation, dtype=float)
        if rotation.shape != (3, 3) or not np.all(np.isfinite(rotation)):
            raise ContactError(f'{label}: rotation must be a finite 3x3 matrix')
        orthogonality = float(np.max(np.abs(rotation.T @ rotation - np.eye(3))))
        if orthogonality > ROTATION_TOLERANCE or np.linalg.det(rotation) < 0.0:
            raise ContactError(
                f'{label}: rotation is not a proper rotation (|R^T R - I| = {orthogonality:.3g},'
                f' det = {np.linalg.det(rotation):.6g})')
        for field in ('length', 'width', 'mu'):
            value = getattr(self, field)
            if not isinstance(value, (int, float, np.floating)) or not math.isfinite(value) \
                    or value <= 0.0:
                raise ContactError(f'{label}: {field} must be a finite number > 0, got {value!r}')
        if self.friction_model not in FRICTION_MODELS:
            raise ContactError(
                f'{label}: friction_model must be one of {sorted(FRICTION_MODELS)}, '
                f'got {self.friction_model!r}')
        center.setflags(write=False)
        rotation.setflags(write=False)
        object.__setattr__(self, 'center', center)
        object.__setattr__(self, 'rotation', rotation)
        object.__setattr__(self, 'length', float(self.length))
        object.__setattr__(self, 'width', float(self.width))
        object.__setattr__(self, 'mu', float(self.mu))

    @property
    def normal(self) -> np.ndarray:
        """Outward contact normal in the world frame, shape (3,)."""
        return self.rotation[:, 2]

    @property
    def half_length(self) -> float:
        """Half size ``X`` along the surface x axis [m] (the report's X)."""
        return 0.5 * self.length

    @property
    def half_width(self) -> float:
        """Half size ``Y`` along the surface y axis [m] (the report's Y)."""
        return 0.5 * self.width

    @property
    def pyramid_mu(self) -> float:
        """Friction coefficient of the linearized pyramid actually used [-]."""
        return self.mu * FRICTION_MODELS[self.friction_model]

    def vertices_in_surface(self) -> np.ndarray:
        """
        Return the rectangle corners in the surface frame.

        Returns
        -------
        np.ndarray
            Shape (4, 3), rows ``(+-X, +-Y, 0)`` [m], counter-clockwise.

        """
        x, y = self.half_length, self.half_width
        return np.array([[x, y, 0.0], [-x, y, 0.0], [-x, -y, 0.0], [x, -y, 0.0]])

    def vertices_in_world(self) -> np.ndarray:
        """
        Return the rectangle corners in the world frame.

        Returns
        -------
        np.ndarray
            Shape (4, 3) [m].

        """
        return self.center + self.vertices_in_surface() @ self.rotation.T

    def key(self, decimals: int = 12) -> tuple:
        """
        Return a hashable key identifying the surface geometry and friction.

        Two surfaces with equal keys have the same wrench cone; the GIWC cache uses it.

        Parameters
        ----------
        decimals : int
            Rounding applied to floats before hashing.

        Returns
        -------
        tuple
            Rounded center, rotation, sizes, mu and friction model.

        """
        return self.key_at(self.center, self.rotation, decimals)

    def key_at(self, center: np.ndarray, rotation: np.ndarray, decimals: int = 12) -> tuple:
        """
        Return :meth:`key` of this surface moved to another pose, without building it.

        Parameters
        ----------
        center : np.ndarray
            Shape (3,), the pose's center [m].
        rotation : np.ndarray
            Shape (3, 3), the pose's rotation.
        decimals : int
            Rounding applied to floats before hashing.

        """
        return compute_keys_at([self], np.reshape(center, (1, 3)),
                               np.reshape(rotation, (1, 3, 3)), decimals)[0]

    def moved(self, center: np.ndarray, rotation: np.ndarray) -> 'ContactSurface':
        """
        Return this surface at another pose, without validating it again.

        For rigid motions of this (valid) surface: ``center`` finite, shape (3,) [m], and
        ``rotation`` a product of proper rotations, shape (3, 3). Validation costs more than
        the move, and canonical stances move every surface of every new stance.
        """
        surface = copy.copy(self)
        for name, value in (('center', center), ('rotation', rotation)):
            value = np.array(value, dtype=float)
            value.setflags(write=False)
            object.__setattr__(surface, name, value)
        return surface


def shrink_surface(surface: ContactSurface, cop_margin: float,
                   friction_margin: float) -> ContactSurface:
    """
    Return the surface a planner with safety margins uses in place of ``surface``.

    The rectangle loses ``cop_margin`` [m] on every side (the center of pressure stays that
    far from the edges) and the friction coefficient becomes ``mu (1 - friction_margin)``.
    Pose, friction model and name are kept.

    Raises
    ------
    ContactError
        If the margin leaves no rectangle (``2 cop_margin >= length`` or ``width``).

    """
    if cop_margin == 0.0 and friction_margin == 0.0:
        return surface
    length, width = surface.length - 2.0 * cop_margin, surface.width - 2.0 * cop_margin
    if length <= 0.0 or width <= 0.0:
        label = f'surface {surface.name!r}' if surface.name else 'a surface'
        raise ContactError(f'cop_margin {cop_margin:g} m leaves no support on {label} '
                           f'({surface.length:g} m x {surface.width:g} m)')
    return ContactSurface(center=surface.center, rotation=surface.rotation, length=length,
                          width=width, mu=surface.mu * (1.0 - friction_margin),
                          friction_model=surface.friction_model, name=surface.name)


def compute_keys_at(surfaces: Sequence[ContactSurface], centers: np.ndarray,
                    rotations: np.ndarray, decimals: int = 12) -> List[tuple]:
    """
    Return :meth:`ContactSurface.key` of surfaces moved to other poses, without building them.

    Parameters
    ----------
    surfaces : sequence of ContactSurface
        The surfaces (sizes, friction).
    centers : np.ndarray
        Shape (k, 3), their new centers [m].
    rotations : np.ndarray
        Shape (k, 3, 3), their new rotations.
    decimals : int
        Rounding applied to floats before hashing.

    """
    rounded_centers = np.round(centers, decimals).tolist()
    rounded_rotations = np.round(np.reshape(rotations, (-1, 9)), decimals).tolist()
    return [(tuple(center), tuple(rotation), round(s.length, decimals),
             round(s.width, decimals), round(s.mu, decimals), s.friction_model)
            for s, center, rotation in zip(surfaces, rounded_centers, rounded_rotations)]


def make_surface(center: Sequence[float], rpy: Sequence[float] = (0.0, 0.0, 0.0),
                 length: float = FOOT_LENGTH, width: float = FOOT_WIDTH, mu: float = FOOT_MU,
                 friction_model: str = 'outer', name: str = '',
                 rotation: Optional[np.ndarray] = None) -> ContactSurface:
    """
    Build a :class:`ContactSurface` from a center and roll-pitch-yaw angles [rad].

    Defaults are the foot of the report's Table 1 (0.24 m x 0.18 m, mu = 0.65).

    Returns
    -------
    ContactSurface
        The validated surface.

    """
    if rotation is None:
        if len(rpy) != 3 or not all(math.isfinite(float(a)) for a in rpy):
            raise ContactError(f'rpy must be 3 finite angles in radians, got {rpy!r}')
        rotation = rotation_from_rpy(*[float(a) for a in rpy])
    return ContactSurface(center=center, rotation=rotation, length=length, width=width, mu=mu,
                          friction_model=friction_model, name=name)
