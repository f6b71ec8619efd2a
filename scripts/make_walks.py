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
Generate the long walks of the re-planning benchmarks, reproducibly.

The walks are made in memory by :func:`giwc_planner.online.walks.make_walk` (``giwc-bench
--replan`` and ``giwc-sim walk_rough_24`` call it directly); this script lists them, and
writes them as scenario files (the format of ``config/scenarios/README.md``) only when
asked::

    python scripts/make_walks.py                       # list the benchmark walks
    python scripts/make_walks.py --out DIR             # write DIR/walk_flat_6.yaml, ...
    python scripts/make_walks.py --out DIR --footsteps 12 --terrain rough --seed 3

The same arguments give byte-identical files on every machine (numpy's ``default_rng``).
Files for 96 footsteps exceed the default ``max_surfaces`` (32) and ``max_steps`` (600) of
the node; ``giwc-sim`` raises both to fit.
"""

import argparse
from pathlib import Path
import sys
from typing import List, Optional

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from giwc_planner.formats.scenarios import dump_scenario  # noqa: E402
from giwc_planner.online.walks import (BENCHMARK_FOOTSTEPS, make_walk, TERRAINS,  # noqa: E402
                                       walk_name)


def main(argv: Optional[List[str]] = None) -> int:
    """List the walks, or write them to ``--out``; return 0."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--out', help='directory to write the YAML files to (default: none)')
    parser.add_argument('--footsteps', type=int, nargs='*', default=list(BENCHMARK_FOOTSTEPS),
                        help='footstep counts (default: %(default)s)')
    parser.add_argument('--terrain', choices=TERRAINS, nargs='*', default=list(TERRAINS))
    parser.add_argument('--seed', type=int, default=0, help='rough terrain seed')
    args = parser.parse_args(argv)
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
    for terrain in args.terrain:
        for count in args.footsteps:
            scenario = make_walk(count, terrain, args.seed)
            sequence = scenario.sequence
            line = (f'{walk_name(terrain, count, args.seed)}: {len(sequence.phases)} contacts, '
                    f'{sequence.duration:g} s')
            if args.out:
                path = Path(args.out) / f'{scenario.name}.yaml'
                dump_scenario(scenario, str(path), decimals=4)
                line += f' -> {path}'
            print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
