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

"""Round trips and edge cases of the rotation conversions (geometry/rotations.py)."""

import math

from giwc_planner.exceptions import ContactError
from giwc_planner.geometry.rotations import (compute_skew, cross_rows, quaternion_from_rotation,
                                             rotation_from_quaternion, rotation_from_rpy,
                                             rpy_from_rotation)
import numpy as np
import pytest


def _random_rotations(count: int, seed: int = 3):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        q = rng.normal(size=4)
        yield rotation_from_quaternion(q / np.linalg.norm(q))


def test_skew_is_the_cross_product():
    rng = np.random.default_rng(0)
    r, f = rng.normal(size=3), rng.normal(size=3)
    np.testing.assert_allclose(compute_skew(r) @ f, np.cross(r, f), atol=1e-15)


@pytest.mark.parametrize('index', range(50))
def test_quaternion_round_trip(index):
    rotation = list(_random_rotations(50))[index]
    assert np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-12)
    assert math.isclose(np.linalg.det(rotation), 1.0, abs_tol=1e-12)
    back = rotation_from_quaternion(quaternion_from_rotation(rotation))
    np.testing.assert_allclose(back, rotation, atol=1e-12)


@pytest.mark.parametrize('angles', [(0.1, -0.4, 2.0), (math.pi, 0.3, -1.0),
                                    (0.0, math.pi / 2, 0.7), (0.5, -math.pi / 2, 0.0)])
def test_rpy_round_trip_including_gimbal_lock(angles):
    rotation = rotation_from_rpy(*angles)
    back = rotation_from_rpy(*rpy_from_rotation(rotation))
    np.testing.assert_allclose(back, rotation, atol=1e-9)


def test_rpy_matches_its_documented_order():
    roll, pitch, yaw = 0.2, -0.3, 1.1
    rx = np.array([[1, 0, 0], [0, math.cos(roll), -math.sin(roll)],
                   [0, math.sin(roll), math.cos(roll)]])
    ry = np.array([[math.cos(pitch), 0, math.sin(pitch)], [0, 1, 0],
                   [-math.sin(pitch), 0, math.cos(pitch)]])
    rz = np.array([[math.cos(yaw), -math.sin(yaw), 0], [math.sin(yaw), math.cos(yaw), 0],
                   [0, 0, 1]])
    np.testing.assert_allclose(rotation_from_rpy(roll, pitch, yaw), rz @ ry @ rx, atol=1e-15)


@pytest.mark.parametrize('quaternion', [(0.0, 0.0, 0.0, 2.0), (0.0, 0.0, 0.0, 0.0),
                                        (float('nan'), 0.0, 0.0, 1.0)])
def test_non_unit_quaternions_are_rejected(quaternion):
    with pytest.raises(ContactError):
        rotation_from_quaternion(quaternion)


def test_cross_rows_matches_numpy_for_every_shape():
    """Row-wise cross products equal np.cross for single vectors, rows and broadcasts."""
    rng = np.random.default_rng(3)
    rows, other = rng.normal(size=(7, 3)), rng.normal(size=(7, 3))
    single = rng.normal(size=3)
    for first, second in ((rows, other), (single, other), (rows, single), (single, single)):
        expected = np.cross(first, second)
        result = cross_rows(first, second)
        assert result.shape == expected.shape
        np.testing.assert_allclose(result, expected, rtol=0.0, atol=1e-14)
    assert np.allclose(cross_rows(np.eye(3)[0], np.eye(3)[1]), np.eye(3)[2])  # x cross y = z
