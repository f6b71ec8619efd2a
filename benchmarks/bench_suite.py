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
Time the whole test suite of two or more commits, side by side in one run (a benchmark).

::

    .venv/bin/python benchmarks/bench_suite.py --base d5a21cf [--base REV ...]
        [--rounds 2] [--out PATH]

Each commit (the ``--base`` ones and ``HEAD``) is checked out in a temporary git worktree
and its suite is run the way its own ``scripts/test.sh`` runs it (workers, options and
environment of that commit), with this venv and without the set-up step: the line that
calls ``setup_env.sh`` is left out, ``GIWC_VENV`` is this interpreter's prefix and the
worktree is first on ``PYTHONPATH`` (the venv's editable install points at this checkout).
The runs alternate (base, HEAD, base, HEAD, ...), so a drift of the machine's speed, which
reaches 2x within an hour here, falls on every commit alike.

Per run: wall time, CPU time (user + system of the run and every process it waited for),
and pytest's counts. The ratio is HEAD's median wall time over each base's, from the same
run. Needs the repository's git history; takes a few minutes per suite and round.
"""

import argparse
import os
from pathlib import Path
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from giwc_planner.tools.benchmark import (build_machine_header,  # noqa: E402
                                          write_report)

ROOT = Path(__file__).resolve().parents[1]
#: Bound of one suite run [s] (CI allows 90 min for the whole job).
RUN_TIMEOUT_S = 1800.0
#: pytest's summary words counted per run.
OUTCOMES = ('passed', 'failed', 'skipped', 'error', 'errors', 'xfailed', 'xpassed')


def resolve(rev: str) -> str:
    """Return the full commit hash of ``rev``."""
    return subprocess.run(['git', 'rev-parse', '--verify', f'{rev}^{{commit}}'], cwd=ROOT,
                          check=True, capture_output=True, text=True).stdout.strip()


def add_worktree(commit: str, parent: Path) -> Path:
    """Check ``commit`` out in a detached worktree below ``parent``; return its path."""
    tree = parent / commit[:12]
    subprocess.run(['git', 'worktree', 'add', '--detach', '--force', str(tree), commit],
                   cwd=ROOT, check=True, capture_output=True, text=True)
    return tree


def remove_worktree(tree: Path):
    """Remove a worktree made by :func:`add_worktree` (its files too)."""
    subprocess.run(['git', 'worktree', 'remove', '--force', str(tree)], cwd=ROOT,
                   capture_output=True, text=True)


def write_runner(tree: Path) -> Path:
    """Write ``scripts/.bench_test.sh``: the commit's ``test.sh`` without its set-up line."""
    script = (tree / 'scripts' / 'test.sh').read_text()
    lines = [line for line in script.splitlines() if 'setup_env.sh' not in line]
    runner = tree / 'scripts' / '.bench_test.sh'
    runner.write_text('\n'.join(lines) + '\n')
    return runner


def children_cpu_s() -> float:
    """Return the user + system CPU time of the processes waited for so far [s]."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def parse_counts(output: str) -> dict:
    """Return pytest's final counts (``{'passed': 1579, ...}``) from its output."""
    lines = [line for line in output.splitlines() if re.search(r'\d+ (passed|failed)', line)]
    if not lines:
        return {}
    return {word: int(count) for count, word in re.findall(r'(\d+) (\w+)', lines[-1])
            if word in OUTCOMES}


def run_suite(tree: Path, log: Path) -> dict:
    """Run one commit's suite in its worktree; return wall, CPU, exit status, counts, tail."""
    runner = write_runner(tree)
    env = dict(os.environ, GIWC_VENV=sys.prefix, GIWC_REQUIRE_ROS2CLI='1',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env['PYTHONPATH'] = os.pathsep.join([str(tree)] + [p for p in env.get('PYTHONPATH', '')
                                                       .split(os.pathsep) if p])
    cpu0, wall0 = children_cpu_s(), time.perf_counter()
    with open(log, 'w') as stream:
        try:
            code = subprocess.run(['bash', str(runner)], cwd=tree, env=env, stdout=stream,
                                  stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                  timeout=RUN_TIMEOUT_S, start_new_session=True).returncode
        except subprocess.TimeoutExpired:
            code = None
    wall, cpu = time.perf_counter() - wall0, children_cpu_s() - cpu0
    output = log.read_text(errors='replace')
    return {'wall_s': wall, 'cpu_s': cpu, 'exit_code': code, 'counts': parse_counts(output),
            'log_tail': output.splitlines()[-3:]}


def main(argv=None) -> int:
    """Run the suites, print the table and write the JSON report."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--base', action='append', required=True,
                        help='commit to compare HEAD with (repeatable)')
    parser.add_argument('--rounds', type=int, default=2, help='runs of each suite (>= 1)')
    parser.add_argument('--out', default=str(ROOT / 'benchmarks' / 'results' / 'suite.json'))
    args = parser.parse_args(argv)
    if args.rounds < 1:
        parser.error('--rounds must be at least 1')
    commits = [(rev, resolve(rev)) for rev in args.base] + [('HEAD', resolve('HEAD'))]
    runs = []
    with tempfile.TemporaryDirectory(prefix='giwc_bench_suite_') as scratch:
        trees = {}
        try:
            for _, commit in commits:
                trees[commit] = add_worktree(commit, Path(scratch))
            for round_index in range(args.rounds):
                for rev, commit in commits:
                    log = Path(scratch) / f'{commit[:12]}_{round_index}.log'
                    result = run_suite(trees[commit], log)
                    result.update(rev=rev, commit=commit, round=round_index)
                    runs.append(result)
                    counts = ', '.join(f'{v} {k}' for k, v in result['counts'].items())
                    print(f'{rev:>10} round {round_index}: {result["wall_s"]:7.1f} s wall, '
                          f'{result["cpu_s"]:7.1f} s CPU, exit {result["exit_code"]}, '
                          f'{counts}', flush=True)
        finally:
            for tree in trees.values():
                remove_worktree(tree)
    head = commits[-1][1]
    summary = {}
    for rev, commit in commits:
        mine = [r for r in runs if r['commit'] == commit]
        summary[rev] = {'commit': commit,
                        'median_wall_s': statistics.median(r['wall_s'] for r in mine),
                        'median_cpu_s': statistics.median(r['cpu_s'] for r in mine),
                        'tests': max((sum(r['counts'].values()) for r in mine), default=0)}
    print(f'\n{"suite":>10} {"commit":>12} {"tests":>6} {"wall s":>8} {"CPU s":>8} '
          f'{"HEAD/this":>10}')
    for rev, commit in commits:
        row = summary[rev]
        ratio = summary['HEAD']['median_wall_s'] / row['median_wall_s']
        row['head_wall_ratio'] = ratio
        print(f'{rev:>10} {commit[:12]:>12} {row["tests"]:>6} {row["median_wall_s"]:8.1f} '
              f'{row["median_cpu_s"]:8.1f} {ratio:10.2f}')
    write_report(args.out, {**build_machine_header(), 'head': head, 'rounds': args.rounds,
                            'summary': summary, 'runs': runs})
    return 0


if __name__ == '__main__':
    sys.exit(main())
