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
``giwc-bench``: time the planner on every scenario against the seed-faithful baseline.

For each scenario and formulation: ``--repeats`` **cold** plans (a new
:class:`~giwc_planner.planner.Planner` each: cones, problem build and solve all included)
and as many **warm** replans (same planner, same sequence: structure reused, warm start);
the seed-faithful :func:`~giwc_planner.tools.baseline.solve_baseline` runs ``--baseline-repeats``
times. Runs are interleaved in rounds (each formulation cold once, the baseline once, per
round) so that the machine's slow phases weigh on every row alike. Medians are reported
with the time split, IPOPT iterations and correctness (IPOPT
succeeded, the independent LP check passed, goal and final-velocity errors < 1e-6).
``--latency`` also measures message-in to ``com_path``-out latency through
``planner_node``. ``--replan`` (or ``--replan-only``) benchmarks re-planning in the closed
loop, receding and full horizon side by side, on the seed's walks and generated walks of
6, 24 and 96 footsteps (:mod:`giwc_planner.tools.benchmark_replan`). Usage::

    giwc-bench [--scenarios a,b] [--formulations face,span] [--repeats N]
               [--baseline-repeats N] [--out PATH] [--latency]
               [--replan | --replan-only] [--horizon S] [--replan-rate HZ]
               [--replan-cop-margin M] [--full-until S] [--walks 6,24,96] [--replan-push]
"""

import argparse
import datetime
from importlib import metadata
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
from typing import Dict, List, Optional, Tuple

import casadi as ca
import numpy as np

from .baseline import solve_baseline
from .benchmark_latency import (format_latency_table, format_ms, format_node_replan_table,
                                LATENCY_OVERHEAD_TARGET_S, run_latency, run_node_replan)
from .benchmark_replan import (format_replan_table, load_benchmark_scenarios,
                               REPLAN_MEDIAN_TARGET_S, REPLAN_P99_TARGET_S, run_replan,
                               SEED_WALKS)
from ..exceptions import failure_status, GiwcPlannerError
from ..formats.scenarios import list_scenarios, load_scenario
from ..ocp import structure as ocp
from ..planner import Planner
from ..settings import DEFAULTS, FORMULATION_CHOICES
from ..verify.contact_forces import check_trajectory, REALIZABILITY_TOLERANCE

#: Seed Table 2: mean solver time over 30 runs on an i7-7700HQ [s].
SEED_TIMES = {
    'flat_straight': 2.4328, 'flat_sinusoidal': 20.2367, 'oblique': 8.3200,
    'sinusoidal_ground': 13.0002, 'stairs': 1.6921, 'wall_climb': 1.3671, 'box': 3.9502,
}
#: Median cold end-to-end target for every seed scenario [s].
COLD_TARGET_S = 0.15
#: Stretch targets [s].
STRETCH_TARGETS_S = {'flat_straight': 0.05}
#: Required baseline / ours ratio of cold medians.
SPEEDUP_TARGET = 10.0
#: Largest accepted goal position [m] and final velocity [m/s] error.
GOAL_TOLERANCE = 1e-6
#: Shift of the shifted geometric mean [s].
GEOMEAN_SHIFT_S = 0.01
#: Name of the baseline in rows.
BASELINE = 'baseline'
DEFAULT_OUT = os.path.join('benchmarks', 'results', 'planner.json')


def read_cpu_model() -> str:
    """Return the CPU model name from /proc/cpuinfo, or platform.processor()."""
    try:
        with open('/proc/cpuinfo', encoding='utf-8') as cpuinfo:
            for line in cpuinfo:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError as err:
        return f'unknown ({err})'
    return platform.processor() or 'unknown'


_IPOPT_PROBE = (
    'import casadi as ca\n'
    'x = ca.MX.sym("x")\n'
    'solver = ca.nlpsol("probe", "ipopt", {"x": x, "f": (x - 1) ** 2},\n'
    '                   {"ipopt.print_level": 5, "print_time": False})\n'
    'solver(x0=0)\n'
)


def read_ipopt_info() -> Dict[str, str]:
    """
    Return IPOPT's version and linear solver, as IPOPT itself prints them.

    A tiny problem is solved at ``print_level`` 5 in a subprocess, whose output holds
    ``Ipopt version X, running with linear solver Y``.
    """
    try:
        probe = subprocess.run([sys.executable, '-c', _IPOPT_PROBE], capture_output=True,
                               text=True, timeout=60, check=False)
    except (OSError, subprocess.TimeoutExpired) as err:
        return {'version': 'unknown', 'linear_solver': 'unknown', 'error': str(err)}
    match = re.search(r'Ipopt version ([^,\s]+), running with linear solver ([^\n]+?)\.?\n',
                      probe.stdout + probe.stderr)
    if match is None:
        return {'version': 'unknown', 'linear_solver': 'unknown',
                'error': f'no version line in the probe output (exit {probe.returncode})'}
    return {'version': match.group(1), 'linear_solver': match.group(2)}


def build_machine_header() -> Dict[str, object]:
    """Return what every benchmark report starts with: date, CPU and library versions."""
    return {
        'date': datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds'),
        'cpu': read_cpu_model(),
        'cpu_count': os.cpu_count(),
        'python': platform.python_version(),
        'numpy': np.__version__,
        'pycddlib': metadata.version('pycddlib'),
    }


def write_report(path: str, report: Dict[str, object]) -> None:
    """Write a benchmark's JSON report to ``path`` (folders created) and say where."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w', encoding='utf-8') as stream:
        json.dump(report, stream, indent=1)
    print(f'wrote {path}')


def build_header(args: argparse.Namespace) -> Dict[str, object]:
    """Return the report header: date, machine, versions, options and targets."""
    return {
        **build_machine_header(),
        'casadi': ca.__version__,
        'scipy': metadata.version('scipy'),
        'ipopt': read_ipopt_info(),
        'planner_settings': DEFAULTS.to_dict(),
        'planner_ipopt_options': {**ocp.compute_ipopt_options(DEFAULTS),
                                  'warm_start': ocp.WARM_START_OPTIONS},
        'baseline_ipopt_options': {'print_level': 0, 'note': 'all other options IPOPT defaults'},
        'repeats': args.repeats,
        'baseline_repeats': args.baseline_repeats,
        'correctness': {'lp_tolerance': REALIZABILITY_TOLERANCE,
                        'goal_tolerance_m': GOAL_TOLERANCE,
                        'final_velocity_tolerance_m_s': GOAL_TOLERANCE},
        'targets': {'cold_median_s': COLD_TARGET_S, 'stretch_cold_median_s': STRETCH_TARGETS_S,
                    'speedup_vs_baseline': SPEEDUP_TARGET,
                    'latency_overhead_s': LATENCY_OVERHEAD_TARGET_S},
        'seed_table2_s': SEED_TIMES,
        'geomean_shift_s': GEOMEAN_SHIFT_S,
        'timer': 'time.perf_counter',
    }


def verify(sequence, schedule, positions, velocities, accelerations, settings
           ) -> Dict[str, object]:
    """
    Check a trajectory independently of the solver that produced it.

    Parameters
    ----------
    sequence : ContactSequence
        The planned sequence.
    schedule : StanceSchedule
        Its stance schedule.
    positions, velocities : np.ndarray
        Shape (N + 1, 3) [m], [m/s].
    accelerations : np.ndarray
        Shape (N, 3) [m/s^2].
    settings : PlannerSettings
        Mass and gravity.

    Returns
    -------
    dict
        ``lp_max_residual``, ``lp_worst_step``, ``goal_error_m``,
        ``final_velocity_error_m_s`` and ``verified`` (all three checks passed).

    """
    check = check_trajectory(sequence, schedule, positions, accelerations, settings.mass,
                             settings.gravity)
    goal_error = float(np.max(np.abs(positions[-1] - np.asarray(sequence.goal))))
    velocity_error = float(np.max(np.abs(velocities[-1])))
    return {'lp_max_residual': check.max_residual, 'lp_worst_step': check.worst_step,
            'goal_error_m': goal_error, 'final_velocity_error_m_s': velocity_error,
            'verified': bool(check.passed and goal_error < GOAL_TOLERANCE
                             and velocity_error < GOAL_TOLERANCE)}


def _run_plan(planner: Planner, sequence, build_s: float = 0.0) -> Dict[str, object]:
    """Time one ``planner.plan`` call and check its result; failures keep their reason."""
    start = time.perf_counter()
    try:
        plan = planner.plan(sequence)
    except GiwcPlannerError as err:
        return {'total_s': build_s + time.perf_counter() - start, 'success': False,
                'correct': False, 'status': failure_status(err),
                'error': f'{type(err).__name__}: {err}'}
    total = build_s + time.perf_counter() - start
    checks = verify(sequence, planner.compute_schedule(sequence), plan.positions,
                    plan.velocities, plan.accelerations[:-1], planner.settings)
    return dict({'total_s': total, 'cone_s': plan.cone_time_s, 'build_s': plan.build_time_s,
                 'solve_s': plan.solve_time_s, 'verify_s': plan.verify_time_s,
                 'iterations': plan.iterations,
                 'return_status': plan.return_status, 'success': True, 'status': 'ok',
                 'formulation': plan.formulation, 'correct': checks['verified']}, **checks)


def run_cold(sequence, settings) -> Tuple[Dict[str, object], Planner]:
    """Run one cold plan (a new planner); return its record and the planner."""
    start = time.perf_counter()
    planner = Planner(settings)
    return _run_plan(planner, sequence, time.perf_counter() - start), planner


def run_baseline_once(sequence, settings) -> Dict[str, object]:
    """Run the seed-faithful baseline once; return its record."""
    start = time.perf_counter()
    try:
        result = solve_baseline(sequence, settings)
    except GiwcPlannerError as err:
        return {'total_s': time.perf_counter() - start, 'success': False,
                'correct': False, 'status': failure_status(err),
                'error': f'{type(err).__name__}: {err}'}
    record = {'total_s': time.perf_counter() - start, 'cone_s': result['cone_time_s'],
              'build_s': result['build_time_s'], 'solve_s': result['solve_time_s'],
              'iterations': result['iterations'],
              'return_status': result['return_status'], 'success': result['success'],
              'status': 'ok' if result['success'] else 'solver_failed'}
    if result['message']:
        record['error'] = result['message']
    record.update(verify(sequence, result['schedule'], result['positions'],
                         result['velocities'], result['accelerations'], settings))
    record['correct'] = bool(result['success'] and record['verified'])
    return record


def summarize(runs: List[Dict[str, object]]) -> Dict[str, object]:
    """
    Return the medians of a list of runs, and whether every run was correct.

    Returns
    -------
    dict
        ``median_s`` (end to end), ``cone_s``, ``build_s``, ``solve_s`` and ``iterations``
        medians over the successful runs, ``runs``, ``correct_runs``, ``correct`` and the
        distinct failure reasons in ``errors``.

    """
    if not runs:
        return {'runs': 0, 'correct_runs': 0, 'correct': False, 'median_s': None}
    ok = [run for run in runs if run['success']]
    summary = {'runs': len(runs), 'correct_runs': sum(bool(run['correct']) for run in runs),
               'median_s': float(np.median([run['total_s'] for run in runs])),
               'min_s': float(np.min([run['total_s'] for run in runs]))}
    for key in ('cone_s', 'build_s', 'solve_s', 'iterations', 'verify_s'):
        values = [run[key] for run in ok if key in run]
        summary[key] = float(np.median(values)) if values else None
    summary['correct'] = summary['correct_runs'] == len(runs)
    summary['max_lp_residual'] = max((run.get('lp_max_residual', math.nan) for run in ok),
                                     default=None)
    errors = sorted({str(run['error']) for run in runs if 'error' in run})
    if errors:
        summary['errors'] = errors
    return summary


def judge(row: Dict[str, object], baseline_median: Optional[float]) -> Dict[str, str]:
    """Return the PASS / MISS / '-' verdicts of one row of ours."""
    cold = row['cold']['median_s']
    verdicts = {'cold_target': '-', 'stretch': '-', 'speedup': '-'}
    if row['scenario'] in SEED_TIMES:
        verdicts['cold_target'] = 'PASS' if row['cold']['correct'] and cold < COLD_TARGET_S \
            else 'MISS'
    stretch = STRETCH_TARGETS_S.get(row['scenario'])
    if stretch is not None:
        verdicts['stretch'] = 'PASS' if row['cold']['correct'] and cold < stretch else 'MISS'
    if baseline_median is not None:
        verdicts['speedup'] = 'PASS' if row['cold']['correct'] \
            and baseline_median / cold >= SPEEDUP_TARGET else 'MISS'
    return verdicts


def shifted_geometric_mean(times: List[float], shift: float = GEOMEAN_SHIFT_S) -> float:
    """Return ``exp(mean(log(t + shift))) - shift`` [s]."""
    return float(math.exp(np.mean([math.log(t + shift) for t in times])) - shift)


def _label(row: Dict[str, object]) -> str:
    """Return a row's formulation, with what ``auto`` chose (``'auto:span'``)."""
    chosen = row.get('chosen')
    return f'{row["formulation"]}:{",".join(chosen)}' if chosen else str(row['formulation'])


def format_table(rows: List[Dict[str, object]]) -> str:
    """Return the offline results as a fixed-width text table."""
    lines = [f'{"scenario":19s} {"formulation":14s} {"N":>4s} {"cold ms":>8s} '
             f'{"warm ms":>8s} {"cone/build/solve ms (cold)":>26s} {"it c/w":>7s} '
             f'{"correct":>7s} {"base/ours":>9s} {"seed s":>7s} {"<150ms":>6s} '
             f'{"stretch":>7s} {">=10x":>5s}']
    for row in rows:
        cold, warm = row['cold'], row.get('warm') or {}
        split = '/'.join(format_ms(cold[key]) for key in ('cone_s', 'build_s', 'solve_s'))
        iters = '-' if cold['iterations'] is None else f'{cold["iterations"]:.0f}'
        if warm.get('iterations') is not None:
            iters += f'/{warm["iterations"]:.0f}'
        correct = f'{cold["correct_runs"] + warm.get("correct_runs", 0)}/' \
                  f'{cold["runs"] + warm.get("runs", 0)}'
        ratio = '-' if row.get('ratio') is None else f'{row["ratio"]:.1f}x'
        seed = SEED_TIMES.get(row['scenario'])
        verdicts = row.get('verdicts', {})
        lines.append(
            f'{row["scenario"]:19s} {_label(row):14s} {row.get("steps") or "-":>4} '
            f'{format_ms(cold["median_s"]):>8s} {format_ms(warm.get("median_s")):>8s} '
            f'{split:>26s} '
            f'{iters:>7s} {correct:>7s} {ratio:>9s} '
            f'{"-" if seed is None else f"{seed:.4f}":>7s} '
            f'{verdicts.get("cold_target", "-"):>6s} {verdicts.get("stretch", "-"):>7s} '
            f'{verdicts.get("speedup", "-"):>5s}')
        for error in cold.get('errors', []) + warm.get('errors', []):
            lines.append(f'    failure: {error[:150]}')
    return '\n'.join(lines)


def _warm_up():
    """Load the IPOPT plugin once, so the first timed run does not pay for it."""
    x = ca.MX.sym('x')
    solver = ca.nlpsol('warm_up', 'ipopt', {'x': x, 'f': x ** 2},
                       {'ipopt.print_level': 0, 'print_time': False, 'ipopt.sb': 'yes'})
    solver(x0=1.0)


def run_offline(scenarios: List[str], formulations: List[str], repeats: int,
                baseline_repeats: int) -> List[Dict[str, object]]:
    """
    Benchmark every scenario with every formulation and the baseline; return the rows.

    Runs are interleaved in rounds (per scenario, each round runs every formulation cold
    once and the baseline once), so that a slow phase of the machine weighs on every row
    alike and the ratios stay side by side. Warm replans follow, also in rounds.
    """
    _warm_up()
    rows = []
    for name in scenarios:
        scenario = load_scenario(name)
        base_settings = DEFAULTS.with_overrides(scenario.planner_overrides)
        settings = {f: base_settings.with_overrides({'formulation': f}) for f in formulations}
        cold = {f: [] for f in formulations}
        planners = {}
        baseline_runs = []
        for round_index in range(max(repeats, baseline_repeats)):
            for formulation in formulations if round_index < repeats else ():
                record, planners[formulation] = run_cold(scenario.sequence,
                                                         settings[formulation])
                cold[formulation].append(record)
            if round_index < baseline_repeats:
                baseline_runs.append(run_baseline_once(scenario.sequence, base_settings))
        warm = {f: [] for f in formulations}
        for _ in range(repeats):
            for formulation in formulations:
                warm[formulation].append(_run_plan(planners[formulation], scenario.sequence))
        steps = Planner(base_settings).compute_schedule(scenario.sequence).num_steps
        scenario_rows = []
        for formulation in formulations:
            chosen = sorted({run['formulation'] for run in cold[formulation]
                             if run['success']}) if formulation == 'auto' else []
            runs = {'cold': cold[formulation], 'warm': warm[formulation]}
            scenario_rows.append({'scenario': name, 'formulation': formulation,
                                  'chosen': chosen, 'steps': steps,
                                  'cold': summarize(runs['cold']),
                                  'warm': summarize(runs['warm']), 'runs': runs})
            cold_median = format_ms(scenario_rows[-1]['cold']['median_s'])
            print(f'  {name} {formulation}: cold {cold_median} ms', file=sys.stderr,
                  flush=True)
        baseline_median = None
        if baseline_repeats > 0:
            summary = summarize(baseline_runs)
            baseline_median = summary['median_s'] if summary['correct'] else None
            baseline_row = {'scenario': name, 'formulation': BASELINE, 'steps': steps,
                            'cold': summary, 'warm': None, 'runs': {'cold': baseline_runs}}
            print(f'  {name} baseline: {format_ms(summary["median_s"])} ms', file=sys.stderr,
                  flush=True)
        for row in scenario_rows:
            row['baseline_median_s'] = baseline_median
            row['ratio'] = None if baseline_median is None \
                else baseline_median / row['cold']['median_s']
            row['verdicts'] = judge(row, baseline_median)
        rows += scenario_rows
        if baseline_repeats > 0:
            rows.append(baseline_row)
    return rows


def aggregate(rows: List[Dict[str, object]]) -> Dict[str, Dict[str, object]]:
    """Return per formulation the shifted geometric mean of the cold medians."""
    result = {}
    for formulation in sorted({_label(row) for row in rows}):
        selected = [row for row in rows if _label(row) == formulation]
        times = [row['cold']['median_s'] for row in selected]
        shares = [row['cold']['verify_s'] / row['cold']['median_s'] for row in selected
                  if row['cold'].get('verify_s') is not None and row['cold']['median_s']]
        result[formulation] = {
            'cold_shifted_geomean_s': shifted_geometric_mean(times),
            'verify_share_median': float(np.median(shares)) if shares else None,
            'verify_share_max': max(shares, default=None),
            'scenarios': len(selected),
            'all_correct': all(row['cold']['correct'] for row in selected),
        }
    return result


# ---------------------------------------------------------------------- command line


def _split(text: str) -> List[str]:
    return [item.strip() for item in text.split(',') if item.strip()]


def parse_args(argv: Optional[List[str]] = None) -> argparse.Namespace:
    """Parse and check the command line."""
    parser = argparse.ArgumentParser(
        prog='giwc-bench', description='Benchmark the GIWC planner against the seed baseline.')
    parser.add_argument('--scenarios', help='comma-separated names (default: all)')
    parser.add_argument('--formulations', default=','.join(FORMULATION_CHOICES),
                        help='comma-separated formulations (default: %(default)s)')
    parser.add_argument('--repeats', type=int, default=5,
                        help='cold plans and warm replans per row (default: %(default)s)')
    parser.add_argument('--baseline-repeats', type=int, default=3,
                        help='baseline runs per scenario, 0 to skip (default: %(default)s)')
    parser.add_argument('--out', default=DEFAULT_OUT, help='JSON report (default: %(default)s)')
    parser.add_argument('--latency', action='store_true',
                        help='also measure end-to-end latency through planner_node')
    parser.add_argument('--latency-only', action='store_true',
                        help='measure latency only (no offline runs)')
    parser.add_argument('--latency-repeats', type=int, default=5,
                        help='messages per scenario in latency mode (default: %(default)s)')
    parser.add_argument('--discovery-timeout', type=float, default=30.0,
                        help='bound on the node discovery wait [s] (default: %(default)s)')
    parser.add_argument('--plan-timeout', type=float, default=60.0,
                        help='bound on the wait for one com_path [s] (default: %(default)s)')
    parser.add_argument('--replan', action='store_true',
                        help='also benchmark closed-loop re-planning (receding and full)')
    parser.add_argument('--replan-only', action='store_true',
                        help='benchmark re-planning only (no offline runs)')
    parser.add_argument('--horizon', type=float, default=2.0,
                        help='receding window [s] (default: %(default)s)')
    parser.add_argument('--replan-rate', type=float, default=10.0,
                        help='re-plans per second (default: %(default)s)')
    parser.add_argument('--replan-cop-margin', type=float, default=0.01,
                        help='cop_margin of the re-planning runs [m] (default: %(default)s)')
    parser.add_argument('--full-until', type=float, default=10.0,
                        help='full-horizon re-plans during the first S seconds of each walk '
                             '(default: %(default)s)')
    parser.add_argument('--walks', default='6,24,96',
                        help='footsteps of the generated walks (default: %(default)s)')
    parser.add_argument('--replan-scenarios', default=','.join(SEED_WALKS),
                        help='seed walks re-planned (default: %(default)s; empty: none)')
    parser.add_argument('--replan-push', action='store_true',
                        help='also find the largest recoverable push per mode (minutes)')
    parser.add_argument('--node-replan', action='store_true',
                        help='also time re-plans through planner_node (com_state in, '
                             'com_trajectory out, receding horizon, recording on)')
    parser.add_argument('--node-replan-only', action='store_true',
                        help='time re-plans through planner_node only')
    args = parser.parse_args(argv)
    known = list_scenarios()
    args.scenarios = _split(args.scenarios) if args.scenarios else known
    unknown = [name for name in args.scenarios if name not in known]
    if unknown:
        parser.error(f'unknown scenario(s) {unknown}; available: {", ".join(known)}')
    args.formulations = _split(args.formulations)
    bad = [name for name in args.formulations if name not in FORMULATION_CHOICES]
    if bad:
        parser.error(f'unknown formulation(s) {bad}; choose from '
                     f'{", ".join(FORMULATION_CHOICES)}')
    if args.repeats < 1 or args.baseline_repeats < 0 or args.latency_repeats < 1:
        parser.error('--repeats and --latency-repeats must be >= 1, --baseline-repeats >= 0')
    if args.discovery_timeout < 3.0:
        parser.error('--discovery-timeout must be at least 3 s')
    try:
        args.walks = [int(item) for item in _split(args.walks)]
    except ValueError:
        parser.error('--walks must be comma-separated footstep counts')
    if any(count < 2 for count in args.walks) or args.horizon <= 0.0 \
            or args.replan_rate <= 0.0 or args.full_until < 0.0:
        parser.error('--walks >= 2, --horizon and --replan-rate > 0, --full-until >= 0')
    args.replan_scenarios = _split(args.replan_scenarios)
    bad = [name for name in args.replan_scenarios if name not in known]
    if bad:
        parser.error(f'unknown re-planning scenario(s) {bad}')
    return args


def _strip_runs(rows: List[Dict[str, object]]) -> List[Dict[str, object]]:
    """Return JSON-ready rows (per-run records kept, NaN turned into None)."""
    def clean(value):
        if isinstance(value, float) and not math.isfinite(value):
            return None
        if isinstance(value, dict):
            return {key: clean(item) for key, item in value.items()}
        if isinstance(value, list):
            return [clean(item) for item in value]
        if isinstance(value, (np.floating, np.integer)):
            return clean(value.item())
        return value
    return [clean(row) for row in rows]


def main(argv: Optional[List[str]] = None) -> int:
    """Run the benchmark, print the tables and write the JSON report; return 0."""
    args = parse_args(argv)
    header = build_header(args)
    print(f'{header["date"]}  {header["cpu"]} ({header["cpu_count"]} cores)  python '
          f'{header["python"]}  numpy {header["numpy"]}  casadi {header["casadi"]}  IPOPT '
          f'{header["ipopt"]["version"]} ({header["ipopt"]["linear_solver"]})')
    offline = not (args.latency_only or args.replan_only or args.node_replan_only)
    rows = run_offline(args.scenarios, args.formulations, args.repeats,
                       args.baseline_repeats) if offline else []
    report = {'header': header, 'rows': _strip_runs(rows), 'aggregate': aggregate(rows)}
    if rows:
        print(f'cold: {args.repeats} fresh planners; warm: {args.repeats} replans; baseline: '
              f'{args.baseline_repeats} runs; medians')
        print(format_table(rows))
        for formulation, item in report['aggregate'].items():
            print(f'shifted geomean (shift {1e3 * GEOMEAN_SHIFT_S:.0f} ms) of cold medians, '
                  f'{formulation}: {format_ms(item["cold_shifted_geomean_s"])} ms over '
                  f'{item["scenarios"]} scenarios'
                  f'{"" if item["all_correct"] else " (NOT all correct)"}'
                  + (f'; independent check {100 * item["verify_share_median"]:.1f} % of the '
                     f'cold plan (max {100 * item["verify_share_max"]:.1f} %)'
                     if item.get('verify_share_median') is not None else ''))
        verdicts = [value for row in rows for value in row.get('verdicts', {}).values()]
        print(f'targets: {verdicts.count("PASS")} PASS, {verdicts.count("MISS")} MISS')
    if args.latency or args.latency_only:
        latency = run_latency(args.scenarios, args.formulations, args.latency_repeats,
                              args.discovery_timeout, args.plan_timeout, rows)
        report['latency'] = _strip_runs(latency)
        print(f'latency: message in -> com_path out, {args.latency_repeats} messages per row, '
              f'medians; overhead = latency - node plan_time_s')
        print(format_latency_table(latency))
    if args.replan or args.replan_only:
        _warm_up()
        replan = run_replan(load_benchmark_scenarios(args.replan_scenarios, args.walks),
                            args.horizon, args.replan_rate, args.replan_cop_margin,
                            args.full_until, args.replan_push)
        replan['options'] = {'horizon_s': args.horizon, 'rate_hz': args.replan_rate,
                             'cop_margin': args.replan_cop_margin,
                             'full_until_s': args.full_until,
                             'targets_s': {'median': REPLAN_MEDIAN_TARGET_S,
                                           'p99': REPLAN_P99_TARGET_S}}
        report['replan'] = _strip_runs([replan])[0]
        print(f're-planning: closed loop at {args.replan_rate:g} Hz, receding window '
              f'{args.horizon:g} s, cop_margin {args.replan_cop_margin:g} m; times per '
              f're-plan call [ms] (wall, and CPU of the calling thread); full horizon: '
              f're-plans in the first {args.full_until:g} s')
        print(format_replan_table(replan))
    if args.node_replan or args.node_replan_only:
        seed_walks = [name for name in args.replan_scenarios if name in args.scenarios]
        node_rows = run_node_replan(seed_walks, args.replan_rate, args.horizon,
                                    args.replan_cop_margin, args.discovery_timeout)
        report['node_replan'] = _strip_runs(node_rows)
        print(f'node re-planning: com_state in -> ~/replan -> com_trajectory out at '
              f'{args.replan_rate:g} Hz, receding window {args.horizon:g} s, recording on; '
              f'planner = time in the planning process, overhead = latency - planner [ms]')
        print(format_node_replan_table(node_rows))
    write_report(args.out, report)
    return 0


if __name__ == '__main__':
    sys.exit(main())
