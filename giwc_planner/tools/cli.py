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
``giwc-plan``: solve a scenario offline, record it to MCAP, draw it.

::

    giwc-plan flat_straight --out out/            # a built-in scenario
    giwc-plan my_scenario.yaml --json              # a user file, one JSON line on stdout

Exit status: 0 when a feasible, converged trajectory was found; 1 when the planner found
none (infeasible stance, IPOPT failure); 2 for bad input (unknown scenario, malformed file,
bad parameters, contacts the settings cannot take: ``contact_error``).
"""

import argparse
import json
import math
import os
import sys
import time
from typing import Dict, List, Optional

from ..exceptions import failure_status, GiwcPlannerError
from ..formats import messages
from ..formats.cdr import serialize
from ..formats.scenarios import list_scenarios, load_scenario
from ..formats.topics import offered_qos_yaml, TOPICS
from ..planner import Planner
from ..recording.recorder import BagRecorder
from ..settings import FORMULATION_CHOICES, load_parameters_file, settings_from_parameters
from ..verify.contact_forces import check_trajectory

#: Default scenario of the README's demo.
DEFAULT_SCENARIO = 'flat_straight'
#: Planning frame of offline runs.
FRAME_ID = 'world'


def _finite(value: float) -> Optional[float]:
    return value if isinstance(value, (int, float)) and math.isfinite(value) else None


def _record(path: str, sequence, plan, status_message: Dict, stamp_ns: int) -> str:
    """
    Write the input and output messages of one run; return the .mcap path.

    The messages are the node's (same topics, types and QoS), serialized without ROS.
    """
    poses, dims = messages.encode_sequence(sequence, stamp_ns, FRAME_ID)
    written = [('contact_sequence', poses, stamp_ns), ('contact_sequence/dims', dims, stamp_ns)]
    out_ns = stamp_ns + 1
    if plan is not None:
        written += [(topic, message, out_ns) for topic, message
                    in messages.plan_messages(plan, sequence, FRAME_ID, stamp_ns)]
    written.append(('planner_status', status_message, out_ns))
    with BagRecorder(path) as bag:
        for topic, message, log_time_ns in written:
            type_name = TOPICS[topic].type_name
            if bag.topic_record('/' + topic) is None:
                bag.add_topic('/' + topic, type_name, offered_qos_yaml(topic))
            bag.write('/' + topic, serialize(type_name, message), log_time_ns)
        return bag.mcap_path


def run(argv: Optional[List[str]] = None) -> Dict[str, object]:
    """
    Run ``giwc-plan`` and return its result record (also printed).

    Returns
    -------
    dict
        The JSON record; ``exit_code`` tells the process exit status.

    """
    parser = argparse.ArgumentParser(
        prog='giwc-plan', description='Plan a CoM trajectory for a contact scenario.')
    parser.add_argument('scenario', nargs='?', default=DEFAULT_SCENARIO,
                        help=f'built-in name ({", ".join(list_scenarios())}) or YAML file')
    parser.add_argument('--out', default='giwc_out',
                        help='output directory (default: %(default)s)')
    parser.add_argument('--params', help='ROS 2 parameters file (default: built-in defaults)')
    parser.add_argument('--formulation', choices=FORMULATION_CHOICES,
                        help='override the formulation (auto: chosen per sequence)')
    parser.add_argument('--json', action='store_true', help='print one JSON line')
    parser.add_argument('--no-plots', action='store_true', help='do not draw PNG figures')
    parser.add_argument('--verify', action='store_true',
                        help='also check every step with the reference LP (slower) and report '
                             "its residual beside the planner's own independent check")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    record: Dict[str, object] = {'scenario': args.scenario, 'status': 'ok', 'message': ''}
    plan = sequence = None
    try:
        scenario = load_scenario(args.scenario)
        record['scenario'] = scenario.name
        sequence = scenario.sequence
        parameters = load_parameters_file(args.params) if args.params else {}
        settings = settings_from_parameters(parameters).with_overrides(
            scenario.planner_overrides)
        if args.formulation:
            settings = settings.with_overrides({'formulation': args.formulation})
        planner = Planner(settings)
        plan = planner.plan(sequence)
        record['message'] = f'{plan.return_status} in {plan.iterations} iterations'
        if args.verify:
            check = check_trajectory(sequence, planner.compute_schedule(sequence),
                                     plan.positions, plan.accelerations[:-1], settings.mass,
                                     settings.gravity)
            record['lp_max_residual'] = check.max_residual
            if not check.passed:
                record['status'] = 'verification'
                record['message'] = (f'reference LP check failed at step {check.worst_step}'
                                     f' (residual {check.max_residual:.3g} body weights)')
    except GiwcPlannerError as err:
        record.update(status=failure_status(err), message=str(err))
        plan = None
    record['plan_time_s'] = time.perf_counter() - start
    if plan is not None:
        record.update(cone_time_s=plan.cone_time_s, build_time_s=plan.build_time_s,
                      solve_time_s=plan.solve_time_s, iterations=plan.iterations,
                      steps=plan.num_steps, min_margin=_finite(plan.min_margin),
                      formulation=plan.formulation,
                      verification=_finite(plan.verification),
                      verify_time_s=plan.verify_time_s)
    if sequence is not None:
        out_dir = os.path.abspath(args.out)
        stamp_ns = time.time_ns()
        values = messages.plan_summary(plan) if plan is not None \
            else {'status': record['status']}
        level = 'ok' if record['status'] == 'ok' else 'error'
        status_message = messages.status(level, str(record['message']), values, stamp_ns)
        try:
            os.makedirs(out_dir, exist_ok=True)
            bag = os.path.join(out_dir, f'{record["scenario"]}_{stamp_ns}')
            record['mcap'] = _record(bag, sequence, plan, status_message, stamp_ns)
            if plan is not None and not args.no_plots:
                from .plotting import save_plan_figures  # matplotlib only when drawing
                record['figures'] = save_plan_figures(plan, sequence, out_dir,
                                                      str(record['scenario']))
        except (OSError, GiwcPlannerError) as err:
            record['output_error'] = str(err)
    # The input is wrong: the file, the parameters, or contacts these settings cannot take.
    failed_input = record['status'] in ('scenario_error', 'parameter_error', 'contact_error')
    record['exit_code'] = 0 if record['status'] == 'ok' else (2 if failed_input else 1)
    return record


def _print_summary(record: Dict[str, object]):
    if record['status'] != 'ok':
        print(f'giwc-plan: {record["scenario"]}: {record["status"]}: {record["message"]}',
              file=sys.stderr)
        if 'mcap' in record:
            print(f'  recorded: {record["mcap"]}')
        return
    print(f'{record["scenario"]}: planned {record["steps"]} steps in '
          f'{record["plan_time_s"]:.3f} s (cones {record["cone_time_s"]:.3f} s, build '
          f'{record["build_time_s"]:.3f} s, IPOPT {record["solve_time_s"]:.3f} s, '
          f'{record["iterations"]} iterations, {record["formulation"]} formulation)')
    print(f'  min GIWC margin: {record["min_margin"]} body weights; {record["message"]}')
    if record.get('verification') is not None:
        print(f'  independent contact-force check, every step: max residual '
              f'{record["verification"]:.2e} body weights ({1e3 * record["verify_time_s"]:.1f} '
              'ms)')
    else:
        print('  independent contact-force check: off (parameter verify)')
    if 'lp_max_residual' in record:
        print(f'  reference LP check, every step: max residual '
              f'{record["lp_max_residual"]:.2e} body weights')
    for key in ('mcap', 'output_error'):
        if key in record:
            print(f'  {key}: {record[key]}')
    for figure in record.get('figures', []):
        print(f'  figure: {figure}')


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line; return the exit status."""
    record = run(argv)
    if '--json' in (sys.argv[1:] if argv is None else argv):
        print(json.dumps({k: v for k, v in record.items() if k != 'exit_code'}))
    else:
        _print_summary(record)
    return int(record['exit_code'])


if __name__ == '__main__':
    sys.exit(main())
