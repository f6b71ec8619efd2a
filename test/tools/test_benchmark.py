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

"""Smoke tests of giwc_planner.tools.benchmark and the seed-faithful baseline."""

import json
import os

from domains import random_domain_id
from giwc_planner.cones.giwc import compute_giwc
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.schedule import compute_stance_schedule, stance_surfaces
from giwc_planner.settings import DEFAULTS
from giwc_planner.tools import benchmark
from giwc_planner.tools.baseline import compute_seed_giwc, solve_baseline
from giwc_planner.verify.contact_forces import check_trajectory
import numpy as np
import pytest

HEADER_KEYS = ('date', 'cpu', 'cpu_count', 'python', 'numpy', 'casadi', 'ipopt',
               'planner_settings', 'planner_ipopt_options', 'repeats', 'baseline_repeats')


def test_benchmark_writes_report(tmp_path):
    """Run one scenario with one formulation and check the report's header and rows."""
    out = tmp_path / 'planner.json'
    assert benchmark.main(['--scenarios', 'flat_straight', '--repeats', '1',
                           '--baseline-repeats', '1', '--formulations', 'span',
                           '--out', str(out)]) == 0
    report = json.loads(out.read_text(encoding='utf-8'))
    for key in HEADER_KEYS:
        assert key in report['header'], key
    assert report['header']['ipopt']['version'] != 'unknown'
    rows = {row['formulation']: row for row in report['rows']}
    assert set(rows) == {'span', benchmark.BASELINE}
    ours = rows['span']
    assert ours['scenario'] == 'flat_straight'
    assert ours['cold']['correct'] and ours['warm']['correct']
    assert ours['cold']['median_s'] > 0.0
    assert ours['ratio'] is not None and ours['ratio'] > 0.0
    assert rows[benchmark.BASELINE]['cold']['correct']
    assert 'span' in report['aggregate']


def test_baseline_solves_the_same_problem():
    """Check the baseline's flat_straight trajectory with the independent LP check."""
    scenario = load_scenario('flat_straight')
    settings = DEFAULTS.with_overrides(scenario.planner_overrides)
    result = solve_baseline(scenario.sequence, settings)
    assert result['success'], result['return_status']
    check = check_trajectory(scenario.sequence, result['schedule'], result['positions'],
                             result['accelerations'], settings.mass, settings.gravity)
    assert check.passed, check.max_residual
    np.testing.assert_allclose(result['positions'][-1], scenario.sequence.goal, atol=1e-6)
    np.testing.assert_allclose(result['velocities'][-1], 0.0, atol=1e-6)
    low, high = settings.height_bounds
    assert np.all(result['positions'][:, 2] >= low - 1e-6)
    assert np.all(result['positions'][:, 2] <= high + 1e-6)


def test_seed_cone_matches_the_verified_cone():
    """The baseline's seed-style cone and compute_giwc describe the same cone on scenarios."""
    rng = np.random.default_rng(3)
    for name in ('flat_sinusoidal', 'box', 'wall_climb'):
        sequence = load_scenario(name).sequence
        schedule = compute_stance_schedule(sequence, 0.1, False, 1000)
        for stance in schedule.stances[:4]:
            surfaces = stance_surfaces(sequence, stance)
            seed = compute_seed_giwc(surfaces)
            cone = compute_giwc(surfaces)
            # Random conic combinations of the generators (inside), and random wrenches.
            span = cone.span / np.linalg.norm(cone.span, axis=0)
            inside = span @ rng.exponential(size=(span.shape[1], 200))
            scale = np.array([1.0, 1.0, 1.0, 0.3, 0.3, 0.3])[:, None]
            anywhere = rng.normal(size=(6, 200)) * scale
            for wrenches in (inside, anywhere):
                wrenches = wrenches / np.linalg.norm(wrenches, axis=0)
                ours = np.all(cone.faces @ wrenches <= 1e-7, axis=0) if cone.num_rows \
                    else np.ones(wrenches.shape[1], dtype=bool)
                theirs = np.all(seed @ wrenches <= 1e-7, axis=0) if len(seed) \
                    else np.ones(wrenches.shape[1], dtype=bool)
                agree = np.mean(ours == theirs)
                assert agree >= 0.99, (name, stance, agree)


@pytest.mark.ros
def test_latency_mode_runs_the_node(tmp_path, monkeypatch):
    """--latency-only starts planner_node, answers every message and reports the overhead."""
    # run_latency sets ROS_DOMAIN_ID to GIWC_BENCH_DOMAIN_ID (this test's own share of the
    # domains, see random_domain_id); monkeypatch restores the environment after.
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    monkeypatch.setenv('ROS_DOMAIN_ID', '0')
    domain = random_domain_id()
    monkeypatch.setenv('GIWC_BENCH_DOMAIN_ID', str(domain))
    out = tmp_path / 'latency.json'
    assert benchmark.main(['--latency-only', '--scenarios', 'flat_straight', '--formulations',
                           'span', '--latency-repeats', '1', '--out', str(out)]) == 0
    assert os.environ['ROS_DOMAIN_ID'] == str(domain)
    rows = json.loads(out.read_text(encoding='utf-8'))['latency']
    assert sorted(row['record'] for row in rows) == [False, True]
    for row in rows:
        assert row['scenario'] == 'flat_straight' and row['formulation'] == 'span'
        assert row['ok_runs'] == 1, row.get('errors')
        assert 0.0 < row['plan_time_s'] < row['latency_s']
        assert row['overhead_s'] > 0.0 and row['verdict'] in ('PASS', 'MISS')
