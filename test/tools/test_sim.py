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

"""``giwc-sim`` as a user runs it: JSON line, exit status, MCAP, figures, sweep."""

import json
from pathlib import Path
import subprocess
import sys

from giwc_planner.tools.sim import run
from mcap.reader import make_reader
import pytest

ROOT = Path(__file__).resolve().parents[2]
#: Keys the issue asks of ``--json``.
KEYS = ('scenario', 'status', 'goal_error_m', 'executed_steps', 'infeasible_steps', 'replans',
        'replan_median_ms', 'replan_p99_ms', 'worst_margin', 'mode')


def test_json_line_of_a_short_walk_is_ok():
    """A process run prints one JSON line with the documented keys, status ok, exit 0."""
    result = subprocess.run([sys.executable, '-m', 'giwc_planner.tools.sim', 'walk_flat_4',
                             '--json', '--cop-margin', '0.01', '--rate', '10'], cwd=ROOT,
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout.strip().splitlines()[-1])
    assert set(KEYS) <= set(record)
    assert record['status'] == 'ok' and record['mode'] == 'receding'
    assert record['executed_steps'] == 43 and record['infeasible_steps'] == 0
    assert record['replans'] == 41 and record['goal_error_m'] <= 0.02
    assert 0.0 < record['replan_median_ms'] <= record['replan_p99_ms']
    assert record['worst_margin'] > 0.0


def test_too_large_a_push_fails_with_a_named_reason():
    """A 1.5 m/s sideways push cannot be recovered: exit 1 and a failure word."""
    record, code = run(['walk_flat_4', '--cop-margin', '0.01', '--push', '1.6,1.5,0,0'])
    assert code == 1
    assert record['status'] in ('infeasible', 'unreachable', 'max_iterations',
                                'start_out_of_band', 'unrealizable_step', 'goal_missed')
    assert record['failures'] and all(f['status'] and f['message']
                                      for f in record['failures'])


def test_out_writes_an_mcap_and_a_figure(tmp_path):
    """--out records the run (reference, plans, executed steps, pushes) and draws it."""
    record, code = run(['walk_flat_2', '--mode', 'full', '--cop-margin', '0.01', '--push',
                        '0.9,0.05,0,0', '--out', str(tmp_path)])
    assert code == 0, record
    with open(record['mcap'], 'rb') as stream:
        messages = [(channel.topic, json.loads(message.data))
                    for _, channel, message in make_reader(stream).iter_messages()]
    topics = [topic for topic, _ in messages]
    assert topics.count('/giwc_sim/executed') == 23
    assert topics.count('/giwc_sim/plan') == record['replans']
    assert topics.count('/giwc_sim/push') == 1 and topics[-1] == '/giwc_sim/summary'
    assert messages[-1][1]['status'] == 'ok'
    assert Path(record['figure']).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_bad_input_exits_2():
    """An unknown scenario or a malformed push is bad input."""
    record, code = run(['no_such_scenario'])
    assert code == 2 and record['status'] == 'scenario_error'
    with pytest.raises(SystemExit) as exit_info:
        run(['walk_flat_2', '--push', '1,2'])
    assert exit_info.value.code == 2


def test_sweep_compares_modes_and_recommends_margins(tmp_path):
    """A coarse sweep finds pushes per mode and margins, and draws them."""
    record, code = run(['walk_flat_3', '--sweep', '--nominal', '--sweep-directions', '+x',
                        '--sweep-modes', 'receding,open_loop', '--sweep-margins', '0:0,0.02:0',
                        '--sweep-max', '0.4', '--sweep-resolution', '0.2', '--out',
                        str(tmp_path), '--cop-margin', '0.01'])
    assert code == 0
    rows = {(row['mode'], row['cop_margin']): row['largest_push_m_s']['+x']
            for row in record['sweep']}
    assert set(rows) == {('receding', 0.01), ('open_loop', 0.01), ('receding', 0.0),
                         ('receding', 0.02)}
    assert rows[('receding', 0.01)] > rows[('open_loop', 0.01)] == 0.0
    assert record['recommended']['mode'] == 'receding'
    assert Path(record['figure']).read_bytes()[:4] == b'\x89PNG'
