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
``giwc-bench --replan``: re-plan latency in the closed loop, receding and full horizon.

Every scenario (the seed's walks and the generated flat and rough walks of 6, 24 and 96
footsteps, :mod:`giwc_planner.online.walks`) runs through
:func:`giwc_planner.online.simulation.simulate`: the point-mass robot with the simulation's
default disturbances (state noise; a mass error, which changes nothing for the default
acceleration-tracking robot), re-planning at ``--replan-rate`` from the measured state.
Each re-plan call (:meth:`~giwc_planner.online.OnlinePlanner.replan`: window bounds, IPOPT,
margins and the independent check of the plan) is timed with ``time.perf_counter`` and,
apart, ``time.thread_time`` (its CPU time, which other processes on a shared machine do not
inflate). The receding mode (``--horizon``, 2 s) runs the whole walk; the full-horizon mode
runs side by side, re-planning for the first ``--full-until`` seconds only (every one of its
re-plans covers the whole rest of the walk: on 96 footsteps, each is a 963-step problem).
``--replan-push`` adds the largest recoverable push per direction for the receding, full and
open-loop modes (:func:`~giwc_planner.online.simulation.run_sweep`). The targets are
:data:`REPLAN_MEDIAN_TARGET_S` and :data:`REPLAN_P99_TARGET_S`, flat in the walk's length.
"""

import sys
import time
from typing import Dict, List, Optional, Sequence

import numpy as np

from ..exceptions import GiwcPlannerError
from ..formats.scenarios import load_scenario
from ..online.simulation import DIRECTIONS, Disturbances, run_sweep, simulate
from ..online.walks import BENCHMARK_FOOTSTEPS, make_walk, TERRAINS
from ..settings import DEFAULTS

#: Seed scenarios that are walks (re-planned in the benchmark).
SEED_WALKS = ('flat_straight', 'flat_sinusoidal', 'oblique', 'sinusoidal_ground', 'stairs',
              'stairs_slow')
#: Receding-horizon targets inside the planner [s].
REPLAN_MEDIAN_TARGET_S = 0.005
REPLAN_P99_TARGET_S = 0.015
#: Largest ratio of the receding medians of the longest and shortest generated walks for
#: "flat in the walk's length".
FLAT_RATIO = 1.5


def load_benchmark_scenarios(seed_walks: Sequence[str] = SEED_WALKS,
                             footsteps: Sequence[int] = BENCHMARK_FOOTSTEPS):
    """Return the seed walks and the generated flat and rough walks."""
    scenarios = [load_scenario(name) for name in seed_walks]
    scenarios += [make_walk(count, terrain) for terrain in TERRAINS for count in footsteps]
    return scenarios


def _statistics(values: List[float]) -> Dict[str, Optional[float]]:
    """Return the median, p99 and max of times [s]."""
    if not values:
        return {'median_s': None, 'p99_s': None, 'max_s': None}
    array = np.array(values)
    return {'median_s': float(np.median(array)), 'p99_s': float(np.percentile(array, 99)),
            'max_s': float(np.max(array))}


def run_replan_case(scenario, mode: str, horizon_s: float, rate_hz: float,
                    cop_margin: float, until_s: Optional[float] = None) -> Dict[str, object]:
    """Run one scenario in one mode; return its benchmark row."""
    sequence = scenario.sequence
    steps = int(round(sequence.duration / 0.1))
    settings = DEFAULTS.with_overrides(dict(scenario.planner_overrides, cop_margin=cop_margin,
                                            max_steps=max(DEFAULTS.max_steps, steps + 1),
                                            max_surfaces=max(DEFAULTS.max_surfaces,
                                                             len(sequence.phases))))
    start = time.perf_counter()
    try:
        result = simulate(sequence, settings, mode=mode, rate_hz=rate_hz, horizon_s=horizon_s,
                          disturbances=Disturbances(), replan_until_s=until_s)
    except GiwcPlannerError as err:
        return {'scenario': scenario.name, 'mode': mode, 'status': 'reference_failed',
                'error': str(err)}
    summary = result.summary()
    row = {'scenario': scenario.name, 'mode': mode, 'steps': steps,
           'settle_time_s': summary['settle_time_s'],
           'footsteps': len(sequence.phases) - 2, 'status': result.status,
           'replans': len(result.replan_times_s),
           'wall': _statistics(result.replan_times_s),
           'cpu': _statistics(result.replan_cpu_times_s),
           'iterations_median': float(np.median(result.replan_iterations))
           if result.replan_iterations else None,
           'iterations_max': max(result.replan_iterations, default=None),
           'window_steps': min(int(round(horizon_s / 0.1)), steps) if mode == 'receding'
           else steps,
           'fallbacks': summary['fallbacks'], 'failures': len(result.failures),
           'failure_statuses': sorted({f['status'] for f in result.failures}),
           'infeasible_steps': result.infeasible_steps, 'goal_error_m': result.goal_error_m,
           'accept_s': result.accept_time_s, 'run_s': time.perf_counter() - start,
           'replan_until_s': until_s}
    return row


def run_replan(scenarios, horizon_s: float = 2.0, rate_hz: float = 10.0,
               cop_margin: float = 0.0, full_until_s: float = 10.0,
               pushes: bool = False, push_scenarios: Sequence[str] = ('flat_straight',),
               push_directions: Sequence[str] = tuple(DIRECTIONS), push_max: float = 1.0,
               push_resolution: float = 0.01) -> Dict[str, object]:
    """
    Benchmark re-planning on every scenario, receding and full horizon side by side.

    Returns
    -------
    dict
        ``rows`` (one per scenario and mode), ``flat`` (the receding medians of the
        generated walks by footsteps, and whether the longest is within
        :data:`FLAT_RATIO` of the shortest), ``pushes`` (the sweep rows, if asked).

    """
    rows = []
    for scenario in scenarios:
        for mode, until in (('receding', None), ('full', full_until_s)):
            row = run_replan_case(scenario, mode, horizon_s, rate_hz, cop_margin, until)
            row['verdicts'] = judge_replan(row)
            rows.append(row)
            print(f'  {scenario.name} {mode}: {_ms(row.get("wall", {}).get("median_s"))} ms '
                  f'median ({row.get("replans", 0)} re-plans, {row["status"]})',
                  file=sys.stderr, flush=True)
    report = {'rows': rows, 'flat': judge_flatness(rows)}
    if pushes:
        report['pushes'] = []
        for name in push_scenarios:
            scenario = next((s for s in scenarios if s.name == name), None) \
                or load_scenario(name)
            settings = DEFAULTS.with_overrides(dict(scenario.planner_overrides,
                                                    cop_margin=cop_margin))
            for row in run_sweep(scenario.sequence, settings, push_directions,
                                 margins=[(cop_margin, 0.0)], max_speed=push_max,
                                 resolution=push_resolution, rate_hz=rate_hz,
                                 horizon_s=horizon_s, disturbances=Disturbances()):
                report['pushes'].append(dict(row, scenario=name))
    return report


def judge_replan(row: Dict[str, object]) -> Dict[str, str]:
    """Return PASS / MISS of a receding row against the targets ('-' for full horizon)."""
    if row['mode'] != 'receding' or 'wall' not in row:
        return {'median': '-', 'p99': '-'}
    wall = row['wall']
    return {'median': 'PASS' if wall['median_s'] <= REPLAN_MEDIAN_TARGET_S else 'MISS',
            'p99': 'PASS' if wall['p99_s'] <= REPLAN_P99_TARGET_S else 'MISS'}


def judge_flatness(rows: Sequence[Dict[str, object]]) -> Dict[str, object]:
    """Return the receding medians of the generated walks per terrain and footsteps."""
    result = {}
    for terrain in TERRAINS:
        medians = {row['footsteps']: row['wall']['median_s'] for row in rows
                   if row['mode'] == 'receding' and row['scenario'].startswith(
                       f'walk_{terrain}_') and 'wall' in row}
        if len(medians) >= 2:
            ratio = medians[max(medians)] / medians[min(medians)]
            result[terrain] = {'median_s_by_footsteps': medians, 'ratio': ratio,
                               'flat': bool(ratio <= FLAT_RATIO)}
    return result


def _ms(value: Optional[float]) -> str:
    return '-' if value is None else f'{1e3 * value:.2f}'


def format_replan_table(report: Dict[str, object]) -> str:
    """Return the re-planning rows (and pushes) as fixed-width text."""
    lines = [f'{"scenario":18s} {"mode":9s} {"N":>4s} {"M":>4s} {"replans":>7s} '
             f'{"median":>7s} {"p99":>7s} {"max":>7s} {"cpu med":>7s} {"cpu p99":>7s} '
             f'{"it":>5s} {"fb":>3s} {"fail":>4s} {"status":>18s} {"<=5ms":>5s} '
             f'{"<=15ms":>6s}']
    for row in report['rows']:
        if 'wall' not in row:
            lines.append(f'{row["scenario"]:18s} {row["mode"]:9s} {row["status"]}: '
                         f'{row.get("error", "")[:100]}')
            continue
        wall, cpu = row['wall'], row['cpu']
        iterations = '-' if row['iterations_median'] is None \
            else f'{row["iterations_median"]:.0f}/{row["iterations_max"]}'
        lines.append(
            f'{row["scenario"]:18s} {row["mode"]:9s} {row["steps"]:4d} '
            f'{row["window_steps"] or "-":>4} {row["replans"]:7d} {_ms(wall["median_s"]):>7s} '
            f'{_ms(wall["p99_s"]):>7s} {_ms(wall["max_s"]):>7s} {_ms(cpu["median_s"]):>7s} '
            f'{_ms(cpu["p99_s"]):>7s} {iterations:>5s} {row["fallbacks"]:3d} '
            f'{row["failures"]:4d} {row["status"]:>18s} {row["verdicts"]["median"]:>5s} '
            f'{row["verdicts"]["p99"]:>6s}')
    for terrain, item in report.get('flat', {}).items():
        medians = ', '.join(f'{count}: {_ms(value)} ms'
                            for count, value in sorted(item['median_s_by_footsteps'].items()))
        lines.append(f'receding median vs footsteps, {terrain}: {medians} (ratio '
                     f'{item["ratio"]:.2f}: {"flat" if item["flat"] else "NOT flat"})')
    for row in report.get('pushes', []):
        pushes = ', '.join(f'{d} {v:.3f}' for d, v in row['largest_push_m_s'].items())
        lines.append(f'largest recovered push, {row["scenario"]} {row["mode"]} (cop_margin '
                     f'{row["cop_margin"]:g} m, at {row["push_time_s"]:g} s): {pushes} m/s')
    return '\n'.join(lines)
