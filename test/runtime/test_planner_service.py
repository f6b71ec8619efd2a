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

"""The planning service around the real Planner: same plans as in process, small overhead."""

import statistics
import time

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.planner import Planner
from giwc_planner.runtime import PlanningService
from giwc_planner.settings import DEFAULTS
import numpy as np
import pytest
from service_harness import Collector

ARRAYS = ('times', 'positions', 'velocities', 'accelerations', 'stance_of_step',
          'num_contacts', 'margins')


@pytest.fixture(scope='module')
def scenario():
    """Return the flat_straight scenario."""
    return load_scenario('flat_straight')


@pytest.fixture(scope='module')
def planner_service(scenario):
    """Yield a ready service around Planner(settings of flat_straight) and its collector."""
    collector = Collector()
    settings = DEFAULTS.with_overrides(scenario.planner_overrides)
    service = PlanningService.for_planner(settings, on_result=collector.on_result)
    assert service.wait_ready(60.0)
    yield service, collector, settings
    assert service.shutdown(5.0)


def _assert_same_plan(plan, expected):
    for name in ARRAYS:
        np.testing.assert_array_equal(getattr(plan, name), getattr(expected, name), name)
    assert (plan.formulation, plan.iterations, plan.return_status) == \
        (expected.formulation, expected.iterations, expected.return_status)


def test_plans_equal_the_in_process_planner(planner_service, scenario):
    """Cold and warm plans through the service equal Planner.plan in this process."""
    service, collector, settings = planner_service
    local = Planner(settings)
    for _ in range(2):  # cold, then warm-started
        expected = local.plan(scenario.sequence)
        result = collector.wait(service.submit_plan(scenario.sequence, key=7), 30.0)
        assert result.ok and result.key == 7, result.message
        _assert_same_plan(result.value, expected)


def test_settings_change_applies_without_a_restart(planner_service, scenario):
    """set_settings reaches the process's Planner; the process stays the same."""
    service, collector, settings = planner_service
    pid = service.stats().child_pid
    face = settings.with_overrides({'formulation': 'face'})
    service.set_settings(face)
    result = collector.wait(service.submit_plan(scenario.sequence), 30.0)
    assert result.ok and result.value.formulation == 'face'
    _assert_same_plan(result.value, Planner(face).plan(scenario.sequence))
    service.set_settings(settings)
    assert service.stats().child_pid == pid and service.stats().restarts == 0


def test_service_overhead_is_a_few_milliseconds(planner_service, scenario):
    """Submit-to-callback time exceeds the plan's own time by a few ms at most (warm)."""
    service, collector, _ = planner_service
    collector.wait(service.submit_plan(scenario.sequence), 30.0)  # warm
    overheads, plan_times = [], []
    for _ in range(10):
        begin = time.perf_counter()
        job = service.submit_plan(scenario.sequence)
        result = collector.wait(job, 30.0)
        total = time.perf_counter() - begin
        assert result.ok
        overheads.append(total - result.child_time_s)
        plan_times.append(result.child_time_s)
    median = statistics.median(overheads)
    print(f'service overhead: median {median * 1e3:.2f} ms, max {max(overheads) * 1e3:.2f} ms'
          f' (plan median {statistics.median(plan_times) * 1e3:.1f} ms); child start-up '
          f'{service.stats().child_startup_s:.3f} s')
    assert median < 5e-3, overheads
