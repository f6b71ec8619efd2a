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

"""Tests of the planner's static balance: static CoM search and height band."""

import math

from giwc_planner.geometry.contact import make_surface
from giwc_planner.ocp.static_balance import (compute_height_band, compute_static_wrench,
                                             find_static_com, find_static_com_near)
from giwc_planner.verify.contact_forces import (compute_contact_wrench,
                                                compute_realizability_residual,
                                                REALIZABILITY_TOLERANCE)
import numpy as np
import pytest

MASS = 50.0
GRAVITY = np.array([0.0, 0.0, -9.81])


def _flat_feet():
    """Return a flat double-support stance, feet along y at x = +-0.12 m."""
    return [make_surface([0.12, 0.0, 0.0], [0.0, 0.0, math.pi / 2], name='right'),
            make_surface([-0.12, 0.0, 0.0], [0.0, 0.0, math.pi / 2], name='left')]


def test_find_static_com_is_above_support():
    """A flat stance has a static CoM inside the band whose xy lies over the feet."""
    com = find_static_com(_flat_feet(), MASS, GRAVITY, 0.4, 0.7)
    assert com is not None
    assert 0.4 - 1e-9 <= com[2] <= 0.7 + 1e-9
    assert abs(com[0]) <= 0.21 + 1e-9 and abs(com[1]) <= 0.12 + 1e-9
    wrench = compute_contact_wrench(com, np.zeros(3), MASS, GRAVITY)
    assert compute_realizability_residual(_flat_feet(), wrench) <= REALIZABILITY_TOLERANCE


def test_find_static_com_impossible_returns_none():
    """An empty band, or an xy box away from the feet, admits no static CoM."""
    assert find_static_com(_flat_feet(), MASS, GRAVITY, 0.7, 0.4) is None
    assert find_static_com(_flat_feet(), MASS, GRAVITY, 0.4, 0.7,
                           xy_box=(0.5, 1.0, 0.0, 0.1)) is None


def test_find_static_com_near_projects_target():
    """A feasible target is returned as is; an outside one moves to the support edge."""
    feet = _flat_feet()
    com = find_static_com_near(feet, MASS, GRAVITY, 0.4, 0.7, [0.05, 0.02, 0.6])
    np.testing.assert_allclose(com, [0.05, 0.02, 0.6], atol=1e-7)
    com = find_static_com_near(feet, MASS, GRAVITY, 0.4, 0.7, [0.0, 0.5, 1.0])
    np.testing.assert_allclose(com, [0.0, 0.12, 0.7], atol=1e-7)


def test_height_band_uses_lowest_center():
    """The band is offset from the lowest active contact center."""
    surfaces = [make_surface([0.0, 0.0, 0.3]), make_surface([0.0, 0.3, 0.1])]
    assert compute_height_band(surfaces, (0.4, 0.7)) == pytest.approx((0.5, 0.8))
    assert compute_height_band(surfaces, (0.6, 0.7)) == pytest.approx((0.7, 0.8))


def test_static_wrench_is_the_independent_contact_wrench_at_rest():
    """The planner's static wrench equals the check's contact wrench with a = 0."""
    position = np.array([0.1, -0.2, 0.8])
    np.testing.assert_allclose(compute_static_wrench(position, MASS, GRAVITY),
                               compute_contact_wrench(position, np.zeros(3), MASS, GRAVITY))
