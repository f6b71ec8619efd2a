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
``giwc-bench --latency`` and ``--node-replan``: latency through ``planner_node``.

``--latency``: message-in to ``com_path``-out latency of new sequences.
``--node-replan``: ``com_state``-in to ``com_trajectory``-out latency of re-plans in the
receding-horizon mode, with recording on, the client tracking the plans perfectly.

One ``planner_node`` subprocess per formulation, recording setting and set of scenario
planner overrides, on a random ``ROS_DOMAIN_ID`` in 100-199 (or ``GIWC_BENCH_DOMAIN_ID``
where it is set: a test runner gives each of its workers domains of their own) with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` (discovery wait bounded, every node stopped by
process group). An in-process rclpy client publishes each scenario's sequence with fresh
stamps, one at a time, and times the ``com_path`` arrivals against the ``plan_time_s`` the
node reports: the overhead is transport, pairing, decoding and, with recording on, MCAP.
rclpy and the message packages are imported only when the client starts.
"""

import json
import os
import random
import signal
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional

import numpy as np

from ..formats.scenarios import load_scenario
from ..settings import DEFAULTS, settings_from_parameters

#: Latency overhead target (latency - node plan time) [s].
LATENCY_OVERHEAD_TARGET_S = 0.03
#: Re-plan overhead target of the node (latency - time in the planning process) [s].
REPLAN_OVERHEAD_TARGET_S = 0.005
#: Planning frame of the latency messages (the node's default ``frame_id``).
FRAME_ID = 'world'
PACKAGE_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
#: Environment variable that fixes the benchmark's ROS domain id.
DOMAIN_VARIABLE = 'GIWC_BENCH_DOMAIN_ID'


def choose_domain_id() -> int:
    """Return ``GIWC_BENCH_DOMAIN_ID`` (0-232) where it is set, else a random id in 100-199."""
    text = os.environ.get(DOMAIN_VARIABLE, '').strip()
    if not text:
        return random.randint(100, 199)
    if not text.isdigit() or int(text) > 232:
        raise ValueError(f'{DOMAIN_VARIABLE} must be a ROS domain id in 0-232, got {text!r}')
    return int(text)


def format_ms(value: Optional[float]) -> str:
    """Return seconds as milliseconds with one decimal, ``'-'`` for None."""
    return '-' if value is None else f'{1e3 * value:.1f}'


def _ros_value(value) -> str:
    """Return a planner override as a ``-p name:=value`` value string."""
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_ros_value(v) for v in value) + ']'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, float):
        return repr(value)
    return str(value)


def make_latency_client():
    """Return a started :class:`giwc_planner.ros.latency_client.LatencyClient` (imports rclpy)."""
    from ..ros.latency_client import LatencyClient
    return LatencyClient()


def _start_node(formulation: str, record: bool, overrides: Dict[str, object],
                record_dir: str, log_path: str) -> subprocess.Popen:
    """Start planner_node in its own session with the given parameters."""
    arguments = [sys.executable, '-m', 'giwc_planner.ros.planner_node', '--ros-args',
                 '-p', f'formulation:={formulation}', '-p', f'record:={_ros_value(record)}',
                 '-p', f'record_dir:={record_dir}']
    for name, value in sorted(overrides.items()):
        arguments += ['-p', f'{name}:={_ros_value(value)}']
    environment = dict(os.environ)
    environment['PYTHONPATH'] = os.pathsep.join(
        [PACKAGE_ROOT] + ([environment['PYTHONPATH']] if environment.get('PYTHONPATH') else []))
    with open(log_path, 'w', encoding='utf-8') as log:
        return subprocess.Popen(arguments, env=environment, stdout=log,
                                stderr=subprocess.STDOUT, start_new_session=True)


def _stop_node(process: subprocess.Popen) -> Optional[int]:
    """Stop planner_node with SIGINT to its process group, SIGKILL after 10 s."""
    if process.poll() is None:
        try:
            os.killpg(process.pid, signal.SIGINT)
            return process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return process.wait()


def _tail(path: str, lines: int = 5) -> str:
    try:
        with open(path, encoding='utf-8', errors='replace') as log:
            return ' | '.join(log.read().strip().splitlines()[-lines:])
    except OSError as err:
        return f'(no log: {err})'


def run_latency(scenarios: List[str], formulations: List[str], repeats: int,
                discovery_timeout_s: float, plan_timeout_s: float,
                offline_rows: List[Dict[str, object]]) -> List[Dict[str, object]]:
    """
    Measure message-in to ``com_path``-out latency through a planner_node subprocess.

    One node runs per formulation, recording setting and set of scenario planner
    overrides; each scenario's sequence is published ``repeats`` times with fresh stamps.

    Returns
    -------
    list of dict
        One row per scenario, formulation and recording setting.

    """
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = str(choose_domain_id())
    offline = {(row['scenario'], row['formulation']): row for row in offline_rows}
    groups: Dict[str, List] = {}
    for name in scenarios:
        scenario = load_scenario(name)
        key = json.dumps(scenario.planner_overrides, sort_keys=True)
        groups.setdefault(key, []).append(scenario)
    client = make_latency_client()
    rows = []
    work_dir = tempfile.mkdtemp(prefix='giwc_bench_latency_')
    try:
        for formulation in formulations:
            for record in (False, True):
                for key, members in groups.items():
                    rows += _run_latency_group(client, formulation, record, json.loads(key),
                                               members, repeats, discovery_timeout_s,
                                               plan_timeout_s, work_dir, offline)
    finally:
        client.close()
    return rows


def _run_latency_group(client, formulation, record, overrides, members, repeats,
                       discovery_timeout_s, plan_timeout_s, work_dir, offline):
    """Run one node and measure every scenario of one override group."""
    label = f'{formulation}_{"rec" if record else "norec"}_{len(os.listdir(work_dir))}'
    log_path = os.path.join(work_dir, label + '.log')
    process = _start_node(formulation, record, overrides, os.path.join(work_dir, label),
                          log_path)
    rows = []
    try:
        discovery = client.wait_for_node(process, discovery_timeout_s)
        for scenario in members:
            runs = [client.measure(scenario.sequence, plan_timeout_s) for _ in range(repeats)]
            ok = [run for run in runs if run['ok']]
            row = {'scenario': scenario.name, 'formulation': formulation, 'record': record,
                   'discovery_s': discovery, 'runs': runs, 'ok_runs': len(ok)}
            for key in ('latency_s', 'plan_time_s', 'overhead_s', 'solve_time_s'):
                row[key] = float(np.median([run[key] for run in ok])) if ok else None
            row['first_latency_s'] = ok[0]['latency_s'] if ok and runs[0]['ok'] else None
            row['max_overhead_s'] = max((run['overhead_s'] for run in ok), default=None)
            errors = sorted({run['error'] for run in runs if not run['ok']})
            if errors:
                row['errors'] = errors
            reference = offline.get((scenario.name, formulation))
            if reference is not None:
                row['offline_cold_s'] = reference['cold']['median_s']
                row['offline_warm_s'] = reference['warm']['median_s']
            row['verdict'] = 'PASS' if ok and len(ok) == len(runs) \
                and row['overhead_s'] < LATENCY_OVERHEAD_TARGET_S else 'MISS'
            rows.append(row)
    except RuntimeError as err:
        for scenario in members:
            rows.append({'scenario': scenario.name, 'formulation': formulation,
                         'record': record, 'ok_runs': 0, 'verdict': 'MISS',
                         'errors': [f'{err}; node log: {_tail(log_path)}']})
    finally:
        code = _stop_node(process)
        for row in rows:
            row['node_exit_code'] = code
    return rows


def format_latency_table(rows: List[Dict[str, object]]) -> str:
    """Return the latency results as a fixed-width text table."""
    lines = [f'{"scenario":19s} {"formulation":14s} {"rec":>3s} {"ok":>5s} '
             f'{"first ms":>8s} {"latency ms":>10s} {"node plan ms":>12s} '
             f'{"overhead ms":>11s} {"max ovh ms":>10s} {"offline warm":>12s} '
             f'{"<30ms":>5s}']
    for row in rows:
        runs = len(row.get('runs', [])) or '-'
        lines.append(
            f'{row["scenario"]:19s} {row["formulation"]:14s} '
            f'{"on" if row["record"] else "off":>3s} {row["ok_runs"]}/{runs!s:<3s} '
            f'{format_ms(row.get("first_latency_s")):>8s} {format_ms(row.get("latency_s")):>10s} '
            f'{format_ms(row.get("plan_time_s")):>12s} {format_ms(row.get("overhead_s")):>11s} '
            f'{format_ms(row.get("max_overhead_s")):>10s} '
            f'{format_ms(row.get("offline_warm_s")):>12s} '
            f'{row["verdict"]:>5s}')
        for error in row.get('errors', []):
            lines.append(f'    failure: {error[:200]}')
    return '\n'.join(lines)


def run_node_replan(scenarios: List[str], rate_hz: float, horizon_s: float, cop_margin: float,
                    discovery_timeout_s: float) -> List[Dict[str, object]]:
    """
    Measure re-plans through planner_node: com_state in, ~/replan, com_trajectory out.

    One node (receding horizon ``horizon_s``, ``cop_margin``, recording on) for all
    scenarios; each sequence is published stamped now and re-planned at ``rate_hz`` from the
    state of its latest plan until it ends.

    Returns
    -------
    list of dict
        One row per scenario: medians and p99 of latency, planner time and overhead.

    """
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ['ROS_DOMAIN_ID'] = str(choose_domain_id())
    work_dir = tempfile.mkdtemp(prefix='giwc_bench_node_replan_')
    log_path = os.path.join(work_dir, 'node.log')
    client = make_latency_client()
    process = _start_node('auto', True, {'horizon': horizon_s, 'cop_margin': cop_margin},
                          os.path.join(work_dir, 'recordings'), log_path)
    rows = []
    try:
        client.wait_for_node(process, discovery_timeout_s)
        for name in scenarios:
            scenario = load_scenario(name)
            dt = float(scenario.planner_overrides.get('dt', 0.1))
            different = {key: value for key, value in scenario.planner_overrides.items()
                         if settings_from_parameters({key: value}).to_dict()[key]
                         != DEFAULTS.to_dict()[key]}
            if different:  # one node, default settings: such scenarios need their own
                rows.append({'scenario': name, 'ok_runs': 0, 'verdict': 'SKIP',
                             'errors': [f'planner overrides {different}']})
                continue
            stamp_ns = client.start_sequence(scenario.sequence, 30.0)
            end_ns = stamp_ns + int((scenario.sequence.duration - 3 * dt) * 1e9)
            runs = []
            while time.time_ns() < end_ns:
                begin = time.perf_counter()
                runs.append(client.measure_replan(dt, 5.0))
                client.spin(max(1.0 / rate_hz - (time.perf_counter() - begin), 0.0))
            ok = [run for run in runs if run['ok']]
            row = {'scenario': name, 'runs': len(runs), 'ok_runs': len(ok),
                   'from_state': sum(run['from_state'] for run in ok)}
            for key in ('latency_s', 'planner_time_s', 'overhead_s', 'service_s'):
                values = [run[key] for run in ok]
                row[key] = float(np.median(values)) if values else None
                row[key.replace('_s', '_p99_s')] = float(np.quantile(values, 0.99)) \
                    if values else None
            errors = sorted({run['error'] for run in runs if not run['ok']})
            if errors:
                row['errors'] = errors[:5]
            row['verdict'] = 'PASS' if ok and row['overhead_s'] <= REPLAN_OVERHEAD_TARGET_S \
                else 'MISS'
            rows.append(row)
            client.spin(1.0)
    except RuntimeError as err:
        rows.append({'scenario': '-', 'ok_runs': 0, 'verdict': 'MISS',
                     'errors': [f'{err}; node log: {_tail(log_path)}']})
    finally:
        code = _stop_node(process)
        client.close()
        for row in rows:
            row['node_exit_code'] = code
    return rows


def format_node_replan_table(rows: List[Dict[str, object]]) -> str:
    """Return the ``--node-replan`` table (times in ms)."""
    lines = [f'{"scenario":<20} {"ok/runs":>8} {"latency":>8} {"p99":>7} {"planner":>8} '
             f'{"p99":>7} {"overhead":>9} {"p99":>7}  verdict (overhead <= '
             f'{1e3 * REPLAN_OVERHEAD_TARGET_S:.0f} ms)']
    for row in rows:
        lines.append(
            f'{row["scenario"]:<20} {row.get("ok_runs", 0):>3}/{row.get("runs", 0):<4} '
            f'{format_ms(row.get("latency_s")):>8} {format_ms(row.get("latency_p99_s")):>7} '
            f'{format_ms(row.get("planner_time_s")):>8} '
            f'{format_ms(row.get("planner_time_p99_s")):>7} '
            f'{format_ms(row.get("overhead_s")):>9} {format_ms(row.get("overhead_p99_s")):>7}  '
            f'{row["verdict"]}' + (f'  {row["errors"]}' if row.get('errors') else ''))
    return '\n'.join(lines)
