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
``giwc-plan`` as a user runs it: its exit status and its outputs.

The full run (a plan, its figures and its bag) is a process of its own, as a user starts it;
the runs that end at a check of the input or the plan call the same ``main`` in this
process (what they test is the status, the message and the exit code, not the start-up,
and each process would cost about a second of CPU).
"""

from dataclasses import dataclass
import json
from pathlib import Path
import subprocess
import sys

from giwc_planner.tools import cli
from mcap_ros2.reader import read_ros2_messages
import pytest

ROOT = Path(__file__).resolve().parents[2]


def run_cli(*args, cwd=None):
    """Run ``python -m giwc_planner.tools.cli`` and return the completed process."""
    return subprocess.run([sys.executable, '-m', 'giwc_planner.tools.cli', *args], cwd=cwd or ROOT,
                          capture_output=True, text=True, timeout=300)


@dataclass
class Outcome:
    """What a call of ``cli.main`` returned and printed."""

    returncode: int
    stdout: str
    stderr: str


def call_cli(capsys, *args):
    """Call ``cli.main(args)`` in this process; return its exit status and output."""
    capsys.readouterr()
    code = cli.main(list(args))
    captured = capsys.readouterr()
    return Outcome(code, captured.out, captured.err)


def test_plan_writes_bag_figures_and_json(tmp_path):
    """A built-in scenario plans, and the JSON names a bag holding inputs and outputs."""
    result = run_cli('flat_straight', '--out', str(tmp_path), '--json', '--verify')
    assert result.returncode == 0, result.stderr
    record = json.loads(result.stdout.strip().splitlines()[-1])
    for key in ('scenario', 'status', 'plan_time_s', 'cone_time_s', 'solve_time_s',
                'iterations', 'steps', 'min_margin', 'mcap'):
        assert key in record
    assert record['status'] == 'ok' and record['steps'] == 73
    assert record['lp_max_residual'] <= 1e-6
    # The planner's own independent check ran on every step, and says by how much.
    assert 0.0 <= record['verification'] <= 1e-6 and record['verify_time_s'] > 0.0
    topics = {}
    for message in read_ros2_messages(record['mcap']):
        topics[message.channel.topic] = message.ros_msg
    assert set(topics) == {'/contact_sequence', '/contact_sequence/dims', '/com_path',
                           '/com_trajectory', '/contact_markers', '/planner_status'}
    last = topics['/com_path'].poses[-1].pose.position
    assert (last.x, last.y, last.z) == pytest.approx((0.0, 1.7, 0.7), abs=1e-6)
    for figure in record['figures']:
        assert Path(figure).read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_user_scenario_file_plans(tmp_path, capsys):
    """A scenario file written by a user in the documented format plans."""
    scenario = tmp_path / 'two_feet.yaml'
    scenario.write_text(
        'name: two_feet\n'
        'goal: [0.05, 0.0, 0.65]\n'
        'start: [0.0, 0.0, 0.65]\n'
        'contacts:\n'
        '  - {name: left, center: [0.0, 0.1, 0.0], t_on: 0.0, t_off: 2.0}\n'
        '  - {name: right, center: [0.0, -0.1, 0.0], t_on: 0.0, t_off: 2.0}\n')
    result = call_cli(capsys, str(scenario), '--out', str(tmp_path), '--no-plots')
    assert result.returncode == 0, result.stderr
    assert 'two_feet: planned 20 steps' in result.stdout


def test_contacts_off_the_params_files_grid_are_bad_input(tmp_path, capsys):
    """A params file whose dt the scenario's contact times miss: contact_error, exit 2."""
    scenario = tmp_path / 'two_feet.yaml'
    scenario.write_text(
        'name: two_feet\ngoal: [0.05, 0.0, 0.65]\nstart: [0.0, 0.0, 0.65]\ncontacts:\n'
        '  - {name: left, center: [0.0, 0.1, 0.0], t_on: 0.0, t_off: 2.0}\n'
        '  - {name: right, center: [0.0, -0.1, 0.0], t_on: 0.0, t_off: 2.0}\n')
    params = tmp_path / 'params.yaml'
    params.write_text('/**:\n  ros__parameters:\n    dt: 0.3\n')
    result = call_cli(capsys, str(scenario), '--params', str(params), '--out', str(tmp_path),
                      '--json', '--no-plots')
    record = json.loads(result.stdout.strip().splitlines()[-1])
    assert record['status'] == 'contact_error' and 'dt = 0.3 s' in record['message'], record
    assert result.returncode == 2, 'bad input (exit 2), not a planning failure (exit 1)'


@pytest.mark.parametrize('content, status, fragment', [
    (None, 'scenario_error', 'unknown scenario'),
    ('goal: [0, 0, 0.7]\ncontacts: [ {name: a, center: [0, 0', 'scenario_error', 'line'),
    ('goal: [0, 0, 0.7]\nbogus: 1\ncontacts: []\n', 'scenario_error', 'bogus'),
    ('goal: [0, 0, 0.65]\ncontacts:\n  - {name: a, center: [0, 0, 0], t_on: 0.0, t_off: 1.0}\n'
     '  - {name: b, center: [0, 0.3, 0], t_on: 1.5, t_off: 2.0}\n', 'scenario_error', 'flight'),
    ('goal: [0, 0, 0.65]\nstart: [0, 0, 0.65]\ncontacts:\n  - {name: steep, center: [0, 0, 0],'
     ' rpy_deg: [50, 0, 0], mu: 0.1, t_on: 0.0, t_off: 1.0}\n', 'static_infeasible', 'steep'),
])
def test_bad_scenarios_fail_cleanly(tmp_path, capsys, content, status, fragment):
    """Bad scenarios give a specific message, a non-zero exit status and no traceback."""
    if content is None:
        target = 'no_such_scenario'
    else:
        target = str(tmp_path / 'bad.yaml')
        Path(target).write_text(content)
    result = call_cli(capsys, target, '--out', str(tmp_path), '--json', '--no-plots')
    assert result.returncode in (1, 2)
    assert 'Traceback' not in result.stderr + result.stdout
    record = json.loads(result.stdout.strip().splitlines()[-1])
    assert record['status'] == status
    assert fragment in record['message']
    assert result.returncode == (2 if status == 'scenario_error' else 1)
