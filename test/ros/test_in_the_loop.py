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
The node in the loop, over real DDS: a simulated robot follows its re-plans and is pushed.

``planner_node`` runs with periodic re-planning at 50 Hz in receding-horizon mode (2 s
window, ``cop_margin`` 0.01 m); ``robot_process.py`` (its own process) publishes
flat_straight stamped 1.5 s ahead, once the node's planning process is ready, streams its
CoM state at 100 Hz, executes the governing plan of every 0.1 s interval exactly and is
pushed sideways once. The test checks, from the robot's record and the node's statuses:
absolute, grid-aligned plan stamps; plans that start at the state the robot is in at their
start (where the plans the node carried the state along reached the robot in time); the
goal reached at rest; every executed interval realizable by the independent contact-force
check (:mod:`giwc_planner.verify.contact_forces`, on the true contacts, not the planner's
cones).
"""

import json
import os
import subprocess
import sys

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.schedule import (compute_stance_schedule, ContactPhase,
                                            ContactSequence, stance_surfaces)
from giwc_planner.ros.plan_messages import status_values
from giwc_planner.settings import DEFAULTS
from giwc_planner.verify.contact_forces import check_plan
import numpy as np
import pytest
from ros_harness import (assert_callbacks_quick, NodeProcess, random_domain_id, read_bag,
                         ros_environment)

ROBOT = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                     'robot_process.py')
#: The push: 1.5 s after the stamp (in the second single support), 0.1 m/s sideways.
PUSH = (1.5, 0.0, 0.1, 0.0)
DT = 0.1


@pytest.fixture(scope='module')
def loop_run(tmp_path_factory):
    """Run the node and the robot once; return (robot record, node log text, node)."""
    work = tmp_path_factory.mktemp('in_the_loop')
    domain = random_domain_id()
    # cop_margin as the README recommends in the loop: a plan that reaches the robot late
    # (a busy CPU) leaves it a few mm off the plan it then executes, inside that margin.
    node = NodeProcess(work, domain, {'replan_rate': 50.0, 'horizon': 2.0,
                                      'com_state_timeout': 0.2, 'replan_lead': 0.03,
                                      'cop_margin': 0.01}).start()
    out = work / 'robot.json'
    try:
        # A robot walks on the node's first plan only once the node can plan (its log says).
        assert node.wait_planning_ready(60.0), node.log_text()
        robot = subprocess.run(
            [sys.executable, ROBOT, '--scenario', 'flat_straight', '--out', str(out),
             '--push', ','.join(str(v) for v in PUSH)],
            env=ros_environment(domain), cwd=str(work), capture_output=True, text=True,
            timeout=120)
        assert robot.returncode == 0, robot.stdout + robot.stderr + node.log_text()
        assert node.is_running(), node.log_text()
        record = json.loads(out.read_text())
    finally:
        code = node.stop()
    assert code == 0, node.log_text()
    return record, node.log_text(), node


def test_goal_reached_at_rest(loop_run):
    """After the push the robot still ends at the goal, at rest."""
    record, log, _ = loop_run
    error = np.linalg.norm(np.subtract(record['final_position'], record['goal']))
    assert error < 0.02, (record['final_position'], record['goal'])
    assert np.linalg.norm(record['final_velocity']) < 0.05, record['final_velocity']


def test_plans_are_stamped_on_the_absolute_grid_and_start_where_the_robot_is(loop_run):
    """Every plan's stamp is the sequence stamp plus whole steps; its start is the robot's."""
    record, _, _ = loop_run
    stamp, plans = record['stamp_ns'], record['plans']
    assert len(plans) > 100, len(plans)  # ~50 Hz over the 7.3 s walk
    executed = {i['k']: i for i in record['intervals']}
    push_step = round(PUSH[0] / DT)
    steps = []
    for plan in plans:
        offset = (plan['stamp_ns'] - stamp) / (DT * 1e9)
        assert offset >= 0 and abs(offset - round(offset)) < 1e-6, plan['stamp_ns']
        steps.append(round(offset))
    gaps, late = [], 0
    for index, (plan, k) in enumerate(zip(plans, steps)):
        if k == 0 or k not in executed or k in (push_step, push_step + 1):
            continue  # the reference (from the start); plans from states before the push
        # The plan started from the state measured before step k, carried to k dt step by
        # step along the plan the node believed the robot was executing over each step j:
        # the last plan it had sent before this one that covers j (started by then). A fresh
        # state crosses k - 1 and, with the lead, part of k - 2; one older than lead + dt
        # (up to com_state_timeout) crosses k - 3 too, which the bounds below allow for.
        # Checking further back would drop most plans where many come late (CI).
        crossed = [j for j in range(k - 2, k) if j >= 0]
        believed = [max((i for i in range(index) if steps[i] <= j), default=None)
                    for j in crossed]
        if [executed[j]['plan_index'] for j in crossed] != believed:
            late += 1  # one of those reached the robot after its step had begun (busy CPU)
            continue
        gaps.append(np.linalg.norm(np.subtract(plan['position'], executed[k]['position'])))
    gaps = np.array(gaps)
    print(f'\nplan start vs robot [mm]: median {1e3 * np.median(gaps):.3f}, '
          f'p90 {1e3 * np.quantile(gaps, 0.9):.3f}, max {1e3 * gaps.max():.3f}, n {len(gaps)}, '
          f'after a late plan {late}')
    # Where the robot executed what the node believed, the plan starts where the robot is.
    assert len(gaps) > 20, (len(gaps), late)
    assert np.median(gaps) < 1e-4 and np.quantile(gaps, 0.95) < 1e-3, gaps
    assert gaps.max() < 1e-2, gaps


def test_every_executed_interval_is_realizable(loop_run):
    """The independent check passes on every interval the robot executed (true contacts)."""
    record, _, _ = loop_run
    sequence = load_scenario('flat_straight').sequence
    schedule = compute_stance_schedule(sequence, DT)
    n = schedule.num_steps
    intervals = [i for i in record['intervals'] if i['k'] >= 0]
    assert all(i['plan_stamp_ns'] is not None for i in intervals if i['k'] < n), \
        [i['k'] for i in intervals if i['plan_stamp_ns'] is None]
    positions = np.array([i['position'] for i in intervals[:n + 1]])
    accelerations = np.array([i['acceleration'] for i in intervals[:n + 1]])
    accelerations[n] = 0.0  # the last row stands (as check_plan asks)
    result = check_plan(sequence, schedule, positions, accelerations, DEFAULTS.mass,
                        DEFAULTS.gravity)
    assert result.passed, (result.max_residual, result.worst_step)
    # After the sequence's end the robot stands in its last stance: check those too.
    last = stance_surfaces(sequence, schedule.stances[-1])
    tail = [i for i in intervals if i['k'] > n]
    if tail:
        standing = ContactSequence(
            phases=tuple(ContactPhase(s, 0.0, DT * len(tail)) for s in last),
            goal=sequence.goal)
        positions = np.array([i['position'] for i in tail] + [record['final_position']])
        accelerations = np.array([i['acceleration'] for i in tail] + [[0.0, 0.0, 0.0]])
        check = check_plan(standing, compute_stance_schedule(standing, DT), positions,
                           accelerations, DEFAULTS.mass, DEFAULTS.gravity)
        assert check.passed, check.max_residual


def test_node_replanned_at_rate_with_quick_callbacks(loop_run):
    """The bag of the sequence holds the re-plans: tens per second, every callback quick."""
    record, log, node = loop_run
    assert 'Traceback' not in log, log
    (bag,) = node.record_dir.glob('seq_*')  # one bag for the sequence and all re-plans
    statuses = [status_values(m) for topic, m, _ in read_bag(bag) if topic == 'planner_status']
    replans = [s for s in statuses if s['event'] == 'replanned']
    assert len(replans) > 150, len(replans)  # 50 Hz over 7.3 s, less the coalesced
    assert all(s['trigger'] == 'timer' and 'from com_state' in s['message'] for s in replans)
    last = statuses[-1]
    assert_callbacks_quick(last)
    assert int(last['states_ignored']) == 0, last
    assert {'reference', 'goal'} <= {s['terminal'] for s in replans}  # window, then the end
    # Plans the node published after their start reached the robot after it, too, or not at
    # all (com_trajectory keeps the last plan only: a busy robot may miss one).
    node_late = sum(float(s['lead_ms']) < 0.0 for s in replans)
    published = sum(s['event'] in ('planned', 'replanned') for s in statuses)
    missed = max(published - len(record['plans']), 0)
    robot_late = sum(p['arrived_ns'] > p['stamp_ns'] for p in record['plans']) + missed
    leads = [float(s['lead_ms']) for s in replans]
    print(f'\nlate plans: {node_late} published late, {robot_late} arrived late or not, of '
          f'{len(replans)}; lead_ms median {np.median(leads):.1f}, min {min(leads):.1f}')
    assert int(last['late_plans']) == node_late <= robot_late, (last['late_plans'], robot_late)
