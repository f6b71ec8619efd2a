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
Static balance of a stance: where the CoM can rest, and the height band (seed eq. 12).

The planner checks before solving that the final stance can hold the robot at the goal, and
names a stance that cannot hold it anywhere in its band when a solve fails. These are the
planner's own computations, on its own span (:func:`giwc_planner.cones.giwc.
compute_stance_span`); the independent check of a plan is :mod:`giwc_planner.verify`.
"""

from typing import Optional, Sequence, Tuple

import numpy as np
from scipy.optimize import linprog

from ..cones.giwc import compute_stance_span
from ..exceptions import ConeError, ContactError
from ..geometry.contact import ContactSurface
from ..geometry.rotations import compute_skew


def compute_static_wrench(position: Sequence[float], mass: float,
                          gravity: Sequence[float]) -> np.ndarray:
    """
    Return the contact wrench that holds a CoM at rest, ``(-m g, -p x m g)``.

    Parameters
    ----------
    position : Sequence[float]
        Shape (3,), CoM [m].
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].

    Returns
    -------
    np.ndarray
        Shape (6,), ``(f [N], tau [N m])`` about the world origin.

    """
    weight = mass * np.asarray(gravity, dtype=float)
    return -np.concatenate([weight, np.cross(np.asarray(position, dtype=float), weight)])


def _solve_static_com(surfaces: Sequence[ContactSurface], mass: float,
                      gravity: Sequence[float], z_min: float, z_max: float,
                      xy_box: Optional[Sequence[float]],
                      target: Optional[Sequence[float]]) -> Optional[np.ndarray]:
    if not z_min <= z_max:
        return None
    span = compute_stance_span(surfaces)
    num_generators = span.shape[1]
    weight = mass * np.asarray(gravity, dtype=float)
    # Static contact wrench: w_c = (-m g, -p x m g) = (-m g, S(m g) p), linear in p.
    a_position = np.vstack([np.zeros((3, 3)), compute_skew(weight)])
    b_eq = np.concatenate([-weight, np.zeros(3)])
    bounds = [(None, None), (None, None), (float(z_min), float(z_max))]
    if xy_box is not None:
        x_min, x_max, y_min, y_max = (float(v) for v in xy_box)
        bounds[0], bounds[1] = (x_min, x_max), (y_min, y_max)
    bounds += [(0.0, None)] * num_generators
    # Variables (p (3), lambda (K)[, d+ (3), d- (3)]): span lambda - A_p p = b.
    a_eq = np.hstack([-a_position, span])
    cost = np.zeros(3 + num_generators)
    if target is not None:
        # p - d+ + d- = target, min sum(d+ + d-): the L1 distance to the target.
        target = np.asarray(target, dtype=float).reshape(3)
        a_eq = np.vstack([np.hstack([a_eq, np.zeros((6, 6))]),
                          np.hstack([np.eye(3), np.zeros((3, num_generators)),
                                     -np.eye(3), np.eye(3)])])
        b_eq = np.concatenate([b_eq, target])
        bounds += [(0.0, None)] * 6
        cost = np.concatenate([cost, np.ones(6)])
    result = linprog(cost, A_eq=a_eq, b_eq=b_eq, bounds=bounds, method='highs')
    if result.status == 2:
        return None
    if result.status != 0:
        raise ConeError(f'static CoM LP failed: {result.message}')
    return np.array(result.x[:3])


def find_static_com(surfaces: Sequence[ContactSurface], mass: float,
                    gravity: Sequence[float], z_min: float, z_max: float,
                    xy_box: Optional[Sequence[float]] = None) -> Optional[np.ndarray]:
    """
    Find a CoM position where the stance holds the robot at rest (a = 0).

    One LP over ``(p, lambda)``: the static contact wrench ``(-m g, -p x m g)`` is linear
    in ``p``, so ``sum_k lambda_k (g_k, r_k x g_k) = (-m g, -p x m g)``, ``lambda >= 0``,
    ``z_min <= p_z <= z_max`` (and ``p_xy`` in ``xy_box``) is a linear feasibility problem.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    z_min : float
        Lowest allowed CoM height [m].
    z_max : float
        Highest allowed CoM height [m].
    xy_box : Sequence[float], optional
        ``(x_min, x_max, y_min, y_max)`` [m] bounding the CoM horizontally.

    Returns
    -------
    np.ndarray or None
        Shape (3,), a statically feasible CoM [m], or None if none exists.

    Raises
    ------
    ConeError
        If the LP solver fails for another reason than infeasibility.

    """
    return _solve_static_com(surfaces, mass, gravity, z_min, z_max, xy_box, None)


def find_static_com_near(surfaces: Sequence[ContactSurface], mass: float,
                         gravity: Sequence[float], z_min: float, z_max: float,
                         target: Sequence[float],
                         xy_box: Optional[Sequence[float]] = None) -> Optional[np.ndarray]:
    """
    Find the statically feasible CoM closest to a target in the L1 norm.

    Same LP as :func:`find_static_com` with the objective ``||p - target||_1``.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts.
    mass : float
        Robot mass [kg].
    gravity : Sequence[float]
        Shape (3,), gravity vector [m/s^2].
    z_min : float
        Lowest allowed CoM height [m].
    z_max : float
        Highest allowed CoM height [m].
    target : Sequence[float]
        Shape (3,), preferred CoM position [m].
    xy_box : Sequence[float], optional
        ``(x_min, x_max, y_min, y_max)`` [m] bounding the CoM horizontally.

    Returns
    -------
    np.ndarray or None
        Shape (3,), the closest statically feasible CoM [m], or None if none exists.

    Raises
    ------
    ConeError
        If the LP solver fails for another reason than infeasibility.

    """
    return _solve_static_com(surfaces, mass, gravity, z_min, z_max, xy_box, target)


def compute_height_band(surfaces: Sequence[ContactSurface],
                        bounds: Sequence[float]) -> Tuple[float, float]:
    """
    Return the CoM height band of a stance (seed eq. 12).

    ``z_floor`` is the lowest center z of the active contacts; the band is
    ``(z_floor + bounds[0], z_floor + bounds[1])``.

    Parameters
    ----------
    surfaces : Sequence[ContactSurface]
        The active contacts, at least one.
    bounds : Sequence[float]
        ``(lower, upper)`` offsets [m] above ``z_floor``.

    Returns
    -------
    tuple of float
        ``(z_min, z_max)`` [m].

    Raises
    ------
    ContactError
        If there is no surface.

    """
    if not surfaces:
        raise ContactError('height band of an empty stance is undefined')
    z_floor = min(float(surface.center[2]) for surface in surfaces)
    return z_floor + float(bounds[0]), z_floor + float(bounds[1])
