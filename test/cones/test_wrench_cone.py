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

"""Tests of giwc_planner.cones.wrench_cone: span and face forms of one rectangle's wrench cone."""

import math

from giwc_planner.cones.double_description import compute_face_from_span, normalize_rows
from giwc_planner.cones.wrench_cone import (compute_surface_face, compute_surface_span,
                                            compute_surface_to_world)
from giwc_planner.geometry.contact import make_surface
import numpy as np
import pytest

SEED = 42
#: Wrenches closer than this (unit rows, unit wrenches) to a face are not classified.
BAND = 1e-6

#: (length [m], width [m], mu [-]) of the rectangles tested.
SIZES = [(0.24, 0.18, 0.65), (0.1, 0.1, 0.3), (0.3, 0.05, 1.2), (0.02, 0.4, 0.1)]
MODELS = ['outer', 'inner']


def _size_id(size):
    """Return a readable pytest id for a (length, width, mu) triple."""
    return 'L{:g}_W{:g}_mu{:g}'.format(*size)


def _surface(size, model, center=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    """Return a rectangle of the given size, friction and model."""
    length, width, mu = size
    return make_surface(center, rpy, length=length, width=width, mu=mu, friction_model=model)


def _same_rows(rows_a, rows_b, tolerance):
    """Return True when every unit row of each matrix is within tolerance of a row of the other."""
    distance = np.max(np.abs(rows_a[:, None, :] - rows_b[None, :, :]), axis=2)
    return bool(np.all(distance.min(axis=1) <= tolerance)
                and np.all(distance.min(axis=0) <= tolerance))


def _random_wrenches(surface, rng, count):
    """
    Return unit wrenches (surface frame) spread around the boundary of the surface's cone.

    Half are random combinations of one to four generators with a perturbation of random
    relative size in [1e-5, 1]; the other half are random directions.
    """
    span = normalize_rows(compute_surface_span(surface).T).T
    half = count // 2
    wrenches = np.empty((count, 6))
    for index in range(half):
        chosen = rng.choice(span.shape[1], size=rng.integers(1, 5), replace=False)
        point = span[:, chosen] @ rng.exponential(size=len(chosen))
        point /= np.linalg.norm(point)
        wrenches[index] = point + rng.normal(size=6) * 10.0 ** rng.uniform(-5.0, 0.0)
    wrenches[half:] = rng.normal(size=(count - half, 6))
    return wrenches / np.linalg.norm(wrenches, axis=1)[:, None]


def remove_duplicate_rows(matrix: np.ndarray, decimals: int = 10):
    """Return a unit-row matrix without rows repeating an earlier one (to ``decimals``)."""
    if len(matrix) == 0:
        return matrix, 0
    _, first = np.unique(np.round(matrix, decimals), axis=0, return_index=True)
    kept = np.sort(first)
    return matrix[kept], len(matrix) - len(kept)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('size', SIZES, ids=_size_id)
def test_closed_form_matches_cdd_rows(size, model):
    """The closed-form rectangle face form (seed Fig. 1a) has the same rows as cdd's."""
    surface = _surface(size, model)
    closed, _ = remove_duplicate_rows(normalize_rows(compute_surface_face(surface)))
    cdd_rows = normalize_rows(compute_face_from_span(compute_surface_span(surface), 'float'))
    cdd_rows, _ = remove_duplicate_rows(cdd_rows)
    assert len(closed) == len(cdd_rows) == 16
    assert _same_rows(closed, cdd_rows, 1e-9)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('size', SIZES, ids=_size_id)
def test_closed_form_and_cdd_classify_wrenches_alike(size, model):
    """Random wrenches are inside the closed-form cone exactly when inside cdd's cone."""
    surface = _surface(size, model)
    rng = np.random.default_rng(SEED)
    wrenches = _random_wrenches(surface, rng, 4000)
    closed = normalize_rows(compute_surface_face(surface))
    cdd_rows = normalize_rows(compute_face_from_span(compute_surface_span(surface), 'float'))
    closed_max = np.max(wrenches @ closed.T, axis=1)
    cdd_max = np.max(wrenches @ cdd_rows.T, axis=1)
    clear = (np.abs(closed_max) > BAND) & (np.abs(cdd_max) > BAND)
    assert np.count_nonzero(clear) > 3000
    inside = np.count_nonzero(closed_max[clear] <= 0.0)
    assert 100 < inside < np.count_nonzero(clear) - 100
    np.testing.assert_array_equal(closed_max[clear] <= 0.0, cdd_max[clear] <= 0.0)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('size', SIZES, ids=_size_id)
def test_span_generators_satisfy_closed_form(size, model):
    """Every unit span generator satisfies every unit closed-form face: U @ V <= eps."""
    surface = _surface(size, model)
    faces = normalize_rows(compute_surface_face(surface))
    generators = normalize_rows(compute_surface_span(surface).T).T
    assert generators.shape == (6, 16)
    assert np.max(faces @ generators) <= 1e-12
    # Each face is tight on some generator, so no row is slack everywhere.
    assert np.all(np.max(faces @ generators, axis=1) >= -1e-12)


@pytest.mark.parametrize('model', MODELS)
@pytest.mark.parametrize('size', SIZES, ids=_size_id)
def test_standing_wrench_is_strictly_inside(size, model):
    """A pure normal force at the surface center is strictly inside the cone."""
    faces = normalize_rows(compute_surface_face(_surface(size, model)))
    wrench = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
    assert np.max(faces @ wrench) < -1e-3


@pytest.mark.parametrize('cop_scale, inside', [(0.9, True), (1.1, False)],
                         ids=['cop_inside', 'cop_outside'])
@pytest.mark.parametrize('direction', [(1.0, 0.0), (0.0, 1.0), (-1.0, -1.0), (1.0, -0.5)],
                         ids=['x', 'y', 'corner', 'oblique'])
@pytest.mark.parametrize('size', SIZES, ids=_size_id)
def test_center_of_pressure_decides_membership(size, direction, cop_scale, inside):
    """A normal force is inside iff its center of pressure lies on the rectangle."""
    surface = _surface(size, 'outer')
    faces = normalize_rows(compute_surface_face(surface))
    # Scale the direction so that cop_scale = 1 puts the CoP exactly on the edge.
    dx, dy = direction
    edge = 1.0 / max(abs(dx) / surface.half_length, abs(dy) / surface.half_width)
    cop = cop_scale * edge * np.array([dx, dy, 0.0])
    force = np.array([0.0, 0.0, 10.0])
    wrench = np.concatenate([force, np.cross(cop, force)])
    worst = np.max(faces @ wrench)
    assert (worst < 0.0) == inside
    assert abs(worst) > 1e-6


@pytest.mark.parametrize('rpy, center, reference', [
    ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)),
    ((0.3, -0.2, 1.1), (0.4, -0.3, 0.2), (0.0, 0.0, 0.0)),
    ((math.pi / 2, 0.0, 0.0), (0.1, 0.5, 1.0), (0.2, 0.0, 0.9)),
    ((2.1, 0.4, -2.5), (-1.0, 2.0, 0.5), (3.0, -1.0, -2.0)),
], ids=['identity', 'tilted', 'wall_about_com', 'overhang_far_reference'])
def test_surface_to_world_moves_wrenches(rpy, center, reference):
    """The 6x6 map equals summing world forces and r x f about the reference point."""
    surface = make_surface(center, rpy)
    transform = compute_surface_to_world(surface, np.array(reference))
    rng = np.random.default_rng(SEED)
    corners_surface = surface.vertices_in_surface()
    corners_world = surface.vertices_in_world()
    for _ in range(20):
        forces_surface = rng.normal(size=(4, 3))
        wrench_surface = np.concatenate([forces_surface.sum(axis=0),
                                         np.cross(corners_surface, forces_surface).sum(axis=0)])
        forces_world = forces_surface @ surface.rotation.T
        lever = corners_world - np.asarray(reference)
        expected = np.concatenate([forces_world.sum(axis=0),
                                   np.cross(lever, forces_world).sum(axis=0)])
        np.testing.assert_allclose(transform @ wrench_surface, expected, atol=1e-12)


def test_surface_to_world_default_reference_is_origin():
    """Without a reference point, torques are taken about the world origin."""
    surface = make_surface([0.3, -0.2, 0.1], [0.2, 0.1, -0.4])
    np.testing.assert_allclose(compute_surface_to_world(surface),
                               compute_surface_to_world(surface, np.zeros(3)))
