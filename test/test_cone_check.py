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

"""The ridge check certifies complete face forms and catches every incomplete one."""

import cdd
from giwc_planner.cone_check import compute_ridge_residual, has_ambiguous_incidence
from giwc_planner.contact import make_surface
from giwc_planner.double_description import (compute_face_from_span, compute_span_from_face,
                                             normalize_rows)
from giwc_planner.giwc import compute_stance_span
import numpy as np
import pytest
from scipy.optimize import nnls

STANCES = {
    'yawed_double': [make_surface([0.1, 0.0, 0.0]),
                     make_surface([-0.1, 0.2, 0.0], [0.0, 0.0, 0.2])],
    'tilted_double': [make_surface([0.0, -0.1, 0.0]),
                      make_surface([0.0, 0.1, 0.0], [np.pi / 6, 0.0, 0.0])],
    'flat_double': [make_surface([0.1, 0.0, 0.0]), make_surface([-0.1, 0.3, 0.0])],
    'feet_and_wall_hands': [
        make_surface([0.1, 0.0, 0.0]), make_surface([-0.1, 0.2, 0.1], [0.0, 0.0, 0.2]),
        make_surface([0.2, 0.5, 1.0], [np.pi / 2, 0.0, 0.0], 0.18, 0.18),
        make_surface([-0.25, 0.5, 1.2], [np.pi / 2, 0.0, 0.1], 0.18, 0.18)],
}


def conditioned(name):
    """Return unit faces (cddlib) and unit generators of a stance about its centroid."""
    surfaces = STANCES[name]
    centroid = np.mean([s.center for s in surfaces], axis=0)
    span = compute_stance_span(surfaces, centroid)
    span[3:] /= 0.5
    span = normalize_rows(span.T).T
    return normalize_rows(compute_face_from_span(span)), span


@pytest.mark.parametrize('name', list(STANCES))
def test_complete_face_form_is_certified(name):
    """The cddlib face form of a non-degenerate stance passes the ridge check."""
    faces, span = conditioned(name)
    assert compute_ridge_residual(faces, span) == 0.0


@pytest.mark.parametrize('name', list(STANCES))
def test_every_dropped_face_is_caught(name):
    """Removing any single face (a cone too large: unsafe) fails the ridge check."""
    faces, span = conditioned(name)
    for index in range(len(faces)):
        assert compute_ridge_residual(np.delete(faces, index, axis=0), span) == np.inf, index


def test_duplicated_face_cannot_vouch_for_itself():
    """A face listed twice, instead of its missing neighbour, fails the check."""
    faces, span = conditioned('tilted_double')
    faces = np.vstack([faces[1:], faces[-1]])
    assert compute_ridge_residual(faces, span) == np.inf


def test_non_facet_row_fails():
    """A valid but non-facet inequality (touching one generator) fails the check."""
    faces, span = conditioned('flat_double')
    weak = -span.sum(axis=1)
    weak /= np.linalg.norm(weak)
    assert compute_ridge_residual(np.vstack([faces, weak]), span) == np.inf


def test_nearly_degenerate_float_output_is_not_certified():
    """
    A wrong float face form of feet 1e-6 rad apart is rejected for ambiguous incidences.

    With cddlib's lowest-index-first order this stance comes out as faces that every
    generator satisfies and that pass the ridge bookkeeping within tolerance, yet miss part
    of the cone: some wrench deep inside them (1e-2) is not realizable by contact forces.
    """
    surfaces = [make_surface([0.0, 0.1, 0.0]), make_surface([0.0, -0.1, 0.0], [1e-6, 0.0, 0.0])]
    span = compute_stance_span(surfaces, np.mean([s.center for s in surfaces], axis=0))
    generators = normalize_rows(span.T).T
    faces = normalize_rows(compute_face_from_span(generators, 'float',
                                                  cdd.RowOrderType.MIN_INDEX))
    values = faces @ generators
    assert np.max(values) <= 1e-9  # the generators satisfy every face ...
    assert has_ambiguous_incidence(values)  # ... but some sit 1e-9..1e-6 inside one
    assert compute_ridge_residual(faces, generators) == np.inf
    # The face form is indeed wrong: one of its extreme rays (exact arithmetic on the
    # float faces) is far from every nonnegative combination of the generators.
    worst = 0.0
    rays = compute_span_from_face(faces, 'exact')
    for ray in rays.T:
        worst = max(worst, nnls(generators, ray / np.linalg.norm(ray))[1])
    assert worst > 1e-4
