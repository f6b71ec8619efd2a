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


"""cddlib conversions keep lines and equalities (lin_set) as pairs of opposite vectors."""

from giwc_planner.cones.double_description import compute_face_from_span, compute_span_from_face
import numpy as np
import pytest


@pytest.mark.parametrize('arithmetic', ['float', 'exact'])
def test_half_plane_has_a_ray_and_a_line(arithmetic):
    """{x : x_0 <= 0} in R^2 is spanned by (-1, 0) and the line through (0, 1)."""
    generators = compute_span_from_face(np.array([[1.0, 0.0]]), arithmetic)
    columns = {tuple(np.round(column, 12) + 0.0) for column in generators.T}
    assert columns == {(-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)}


def test_equalities_come_back_as_opposite_rows():
    """A cone inside the plane x_2 = 0 has the equality as two opposite face rows."""
    faces = compute_face_from_span(np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]), 'float')
    rows = {tuple(np.round(row / np.max(np.abs(row)), 12) + 0.0) for row in faces}
    assert {(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)} <= rows
    assert {(-1.0, 0.0, 0.0), (0.0, -1.0, 0.0)} <= rows
    assert len(rows) == 4
