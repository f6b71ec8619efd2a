#!/usr/bin/env python3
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
Soak planner_node: a burst, then a sustained stream, for as long as asked.

::

    .venv/bin/python scripts/soak.py --burst 200 --rate 20 --duration 60 [--out soak.json]

Starts planner_node as its own process (localhost discovery, a random ROS_DOMAIN_ID,
recording into a temporary directory), sends ``--burst`` sequences within one second, then
``--rate`` sequences per second for ``--duration`` seconds, and prints plans completed,
sequences coalesced or superseded, the node's peak and final RSS and the acceptance delay.
It exits non-zero if the newest sequence was not the last one planned or the node died.
The CI test ``test/test_reliability.py`` runs the same driver for 15 s.
"""

import argparse
import json
from pathlib import Path
import sys
import tempfile

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))

from overload import run_overload  # noqa: E402  (the shared driver lives in test/)
from ros_harness import Client, NodeProcess, random_domain_id  # noqa: E402


def main() -> int:
    """Run the soak and print its report; return the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--burst', type=int, default=200, help='sequences in the first second')
    parser.add_argument('--rate', type=float, default=20.0, help='sequences per second after')
    parser.add_argument('--duration', type=float, default=60.0, help='stream duration [s]')
    parser.add_argument('--formulation', default='face', help='planner formulation')
    parser.add_argument('--out', help='write the report as JSON here')
    args = parser.parse_args()
    domain_id = random_domain_id()
    with tempfile.TemporaryDirectory(prefix='giwc_soak_') as work:
        node = NodeProcess(Path(work), domain_id, {'formulation': args.formulation}).start()
        client = Client(domain_id, name='giwc_soak')
        try:
            if not client.wait_for_node():
                print('soak: planner_node was not discovered', file=sys.stderr)
                return 1
            report = run_overload(client, node, burst=args.burst, rate_hz=args.rate,
                                  stream_s=args.duration)
            alive = node.is_running()
        finally:
            client.close()
            node.stop()
    summary = dict(report.summary(), node_alive=alive)
    for key, value in summary.items():
        print(f'{key:>26}: {value}')
    if args.out:
        Path(args.out).write_text(json.dumps(summary, indent=2, default=float))
    ok = alive and report.last_planned_stamp == report.last_stamp
    print('soak: PASS' if ok else 'soak: FAIL (newest sequence not planned last, or node died)')
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
