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
Span pruning drops only generators inside the cone of the kept ones.

Checked independently of the hull test: every dropped generator must be a non-negative
combination of the kept generators (SciPy's NNLS residual ~ 0), and on stances where the
redundancy is known (feet side by side, a repeated surface) the counts are exact.
"""

from giwc_planner.cones.giwc import compute_stance_span
from giwc_planner.cones.span_pruning import compute_redundant_generators
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.contact import make_surface
from giwc_planner.ocp.formulations import SpanFormulation
from giwc_planner.planner import Planner
from giwc_planner.settings import DEFAULTS
import numpy as np
import pytest
from scipy.optimize import nnls


def residual_in_cone(kept: np.ndarray, generator: np.ndarray) -> float:
    """Return the distance of a unit generator to the cone of the kept ones (NNLS)."""
    unit = kept / np.linalg.norm(kept, axis=0)
    return nnls(unit, generator / np.linalg.norm(generator))[1]


def assert_dropped_are_in_cone(span: np.ndarray, redundant: np.ndarray):
    """Every dropped generator lies in the cone of the kept generators."""
    kept = span[:, ~redundant]
    for index in np.flatnonzero(redundant):
        assert residual_in_cone(kept, span[:, index]) < 1e-9


def test_feet_side_by_side_keep_the_outer_corners():
    """Two parallel feet on flat ground: only the 4 outer corners' 16 generators remain."""
    feet = [make_surface([0.12, 0.0, 0.0]), make_surface([-0.12, 0.0, 0.0])]
    span = compute_stance_span(feet)
    redundant = compute_redundant_generators([span])[0]
    assert redundant.sum() == 16
    assert_dropped_are_in_cone(span, redundant)


def test_repeated_surface_keeps_one_copy():
    """The same surface twice: the second copy is dropped, the first kept whole."""
    foot = make_surface([0.3, -0.2, 0.1], rpy=(0.1, -0.2, 0.5))
    redundant = compute_redundant_generators([compute_stance_span([foot, foot])])[0]
    assert not redundant[:16].any() and redundant[16:].all()


def test_differently_oriented_surfaces_keep_everything():
    """Without shared edge directions nothing is detected (the test is within groups)."""
    surfaces = [make_surface([0.0, 0.0, 0.0], rpy=(0.0, 0.0, 0.0)),
                make_surface([0.3, 0.0, 0.0], rpy=(0.0, 0.2, 0.0))]
    assert not compute_redundant_generators([compute_stance_span(surfaces)])[0].any()


@pytest.mark.parametrize('seed', range(10))
def test_random_parallel_surfaces_drop_only_combinations(seed):
    """Random same-orientation surfaces at random places: dropped ones are in the cone."""
    rng = np.random.default_rng(seed)
    rpy = rng.uniform(-0.5, 0.5, size=3)
    stances = []
    for _ in range(3):
        count = int(rng.integers(2, 5))
        stances.append([make_surface(rng.uniform(-0.4, 0.4, size=3), rpy=rpy,
                                     length=float(rng.uniform(0.1, 0.3)),
                                     width=float(rng.uniform(0.1, 0.3)))
                        for _ in range(count)])
    spans = [compute_stance_span(surfaces) for surfaces in stances]
    results = compute_redundant_generators(spans)
    for span, redundant in zip(spans, results):
        assert redundant.shape == (span.shape[1],)
        assert_dropped_are_in_cone(span, redundant)
    # Stances are pruned independently: alone, each gives the same answer.
    for span, redundant in zip(spans, results):
        np.testing.assert_array_equal(compute_redundant_generators([span])[0], redundant)


def test_empty_input():
    """No stance, or stances without generators, give empty masks."""
    assert compute_redundant_generators([]) == []
    masks = compute_redundant_generators([np.zeros((6, 0))])
    assert len(masks) == 1 and masks[0].shape == (0,)


@pytest.mark.parametrize('name', ['box', 'flat_straight', 'stairs_slow'])
def test_pruned_plan_has_the_unpruned_optimum(name, monkeypatch):
    """The span plan with pruning has the optimal cost of the plan without it."""
    scenario = load_scenario(name)
    settings = DEFAULTS.with_overrides(dict(scenario.planner_overrides, formulation='span'))
    pruned = Planner(settings).plan(scenario.sequence)
    monkeypatch.setattr(SpanFormulation, '_fix_redundant_generators',
                        lambda *arguments: None)
    full = Planner(settings).plan(scenario.sequence)
    cost = [float(np.sum(p.accelerations ** 2)) * settings.dt for p in (pruned, full)]
    assert cost[0] == pytest.approx(cost[1], rel=1e-5, abs=1e-7)
    np.testing.assert_allclose(pruned.positions, full.positions, atol=2e-3)
