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
Force closure: whether a stance's contact wrenches positively span all of R^6.

Hands squeezing facing walls can resist any wrench: the stance's GIWC is all of R^6 and has
no face at all. This is recognised before any double description, numerically but with a
bound: see :func:`compute_full_space_residual`.
"""

import numpy as np
from scipy.optimize import nnls

#: Largest distance of a unit vector to the cone (bound, or NNLS residual of ``+-e_i``) for
#: a stance to be declared force closure.
FULL_SPACE_TOLERANCE = 1e-9
#: Smallest ratio of the smallest to the largest singular value of the generators for the
#: one-NNLS force-closure bound (a rank-deficient set gives a ratio of rounding size).
FULL_SPACE_RANK_TOLERANCE = 1e-8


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


def compute_full_space_residual(generators: np.ndarray) -> float:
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


def is_force_closure(generators: np.ndarray) -> bool:
    """
    Return whether conditioned unit generators positively span R^6 (within the tolerance).

    Parameters
    ----------
    generators : np.ndarray
        Shape (6, k), conditioned unit generators of a stance.

    """
    return compute_full_space_residual(generators) <= FULL_SPACE_TOLERANCE
