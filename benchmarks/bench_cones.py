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
Time compute_giwc on 1- to 4-contact stances and compare with the planner's targets.

Each row is one stance geometry; every repeat is a fresh :func:`compute_giwc` call (no
cache), interleaved in rounds over all stances, with one BLAS thread as in the planning
process (unless the environment sets the thread counts). Targets: double support < 5 ms
median, 4-contact < 50 ms median. Usage::

    python benchmarks/bench_cones.py [--repeats N] [--out PATH]
"""

import argparse
import math
import os
import sys
import time

import numpy as np

# Run from a source checkout without installing: the package root is this file's parent.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from giwc_planner.cones.giwc import compute_giwc, Giwc  # noqa: E402, I100
from giwc_planner.exceptions import ConeError  # noqa: E402
from giwc_planner.geometry.contact import make_surface  # noqa: E402
from giwc_planner.runtime.process import child_environment  # noqa: E402
from giwc_planner.runtime.service import DEFAULT_CHILD_ENV  # noqa: E402
from giwc_planner.tools.benchmark import (build_machine_header,  # noqa: E402
                                          write_report)

DEG = math.pi / 180.0
#: Median time targets [s] by number of contacts.
TARGETS = {2: 5e-3, 4: 50e-3}
DEFAULT_OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'results', 'cones.json')


def _foot(center, rpy=(0.0, 0.0, 0.0)):
    """Return a 0.24 m x 0.18 m, mu = 0.65 foot (seed Table 1)."""
    return make_surface(center, rpy)


def _hand(center, rpy):
    """Return a 0.1 m x 0.1 m, mu = 0.8 hand contact."""
    return make_surface(center, rpy, length=0.1, width=0.1, mu=0.8)


def build_stances():
    """
    Return the benchmarked stances.

    Returns
    -------
    dict
        Readable name -> list of ContactSurface.

    """
    wall = (0.0, -90 * DEG, 0.0)  # normal -x: a wall in front of the robot
    stances = {
        'single_flat': [_foot((0.0, 0.0, 0.0))],
        'single_tilted_60': [_foot((0.2, 0.4, 0.3), (60 * DEG, 0.0, 0.0))],
        'double_flat': [_foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0))],
        'double_flat_step': [_foot((0.0, 0.1, 0.0)), _foot((0.3, -0.1, 0.0), (0.0, 0.0, 0.2))],
        'double_stairs': [_foot((0.0, 0.1, 0.0)), _foot((0.3, -0.1, 0.15))],
        'double_tilted_30': [_foot((0.0, -0.1, 0.0)),
                             _foot((0.2, 0.4, 0.3), (30 * DEG, 0.0, 0.2))],
        'double_wall_90': [_foot((0.0, -0.1, 0.0)),
                           _foot((0.2, 0.4, 0.3), (90 * DEG, 0.0, 0.2))],
        'double_overhang_120': [_foot((0.0, -0.1, 0.0)),
                                _foot((0.2, 0.4, 0.3), (120 * DEG, 0.0, 0.2))],
    }
    for delta in (1e-8, 1e-6, 1e-4, 1e-2):
        for height in (0.0, 0.1):
            stances[f'double_delta{delta:g}_h{height:g}'] = [
                _foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, height), (delta, 0.0, 0.0))]
    stances['triple_feet_hand_wall'] = [_foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0)),
                                        _hand((0.45, 0.2, 1.0), wall)]
    stances['triple_stairs_hand_wall'] = [_foot((0.0, 0.1, 0.0)), _foot((0.3, -0.1, 0.15)),
                                          _hand((0.45, 0.2, 1.1), wall)]
    stances['quad_feet_hands_front_wall'] = [
        _foot((0.0, 0.1, 0.0)), _foot((0.1, -0.1, 0.05)),
        _hand((0.45, 0.25, 1.0), wall), _hand((0.45, -0.25, 1.2), (0.0, -90 * DEG, 0.3))]
    # Hands squeezing opposite walls: force closure, the GIWC is all of R^6 (no face).
    stances['quad_feet_hands_side_walls'] = [
        _foot((0.0, 0.1, 0.0)), _foot((0.0, -0.1, 0.0)),
        _hand((0.1, 0.4, 1.0), (90 * DEG, 0.0, 0.0)),
        _hand((0.1, -0.4, 1.0), (-90 * DEG, 0.0, 0.0))]
    stances['quad_stairs_hands_tilted'] = [
        _foot((0.0, 0.1, 0.0)), _foot((0.3, -0.1, 0.15), (0.0, -10 * DEG, 0.0)),
        _hand((0.5, 0.3, 1.0), (0.0, -70 * DEG, 0.4)),
        _hand((0.5, -0.3, 0.9), (0.0, -80 * DEG, 0.1))]
    return stances


def time_once(surfaces):
    """Time one fresh compute_giwc call; return (seconds, cone) or (None, error text)."""
    start = time.perf_counter()
    try:
        cone = compute_giwc(surfaces)
    except ConeError as err:
        return None, str(err)
    return time.perf_counter() - start, cone


def summarize(surfaces, times, cone):
    """
    Return the result row of one stance.

    Returns
    -------
    dict
        Median and p90 wall time [s], rows before and after duplicate removal, method,
        residuals, notes of the last call; or the error if the call raised.

    """
    if not isinstance(cone, Giwc):
        return {'contacts': len(surfaces), 'error': str(cone)}
    return {
        'contacts': len(surfaces),
        'median_s': float(np.median(times)),
        'p90_s': float(np.percentile(times, 90)),
        'min_s': float(np.min(times)),
        'rows_raw': int(cone.rows_raw),
        'rows': int(cone.num_rows),
        'method': cone.method,
        'face_residual': float(cone.face_residual),
        'ray_residual': float(cone.ray_residual),
        'notes': cone.notes,
    }


def time_stances(stances, repeats):
    """
    Time ``repeats`` fresh compute_giwc calls per stance, in rounds over all stances.

    Interleaving (one call of every stance per round) spreads the slow phases of a shared
    virtual machine over every stance instead of a few.

    Returns
    -------
    dict
        Name -> result row (see :func:`summarize`).

    """
    for surfaces in stances.values():
        time_once(surfaces)  # warm up imports and lazy initialization
    times = {name: [] for name in stances}
    cones = {}
    for _ in range(repeats):
        for name, surfaces in stances.items():
            if isinstance(cones.get(name), str):
                continue  # raised before: reported as an error
            seconds, cones[name] = time_once(surfaces)
            if seconds is not None:
                times[name].append(seconds)
    return {name: summarize(stances[name], times[name], cones[name]) for name in stances}


def build_header(repeats):
    """Return the report header: date, CPU, versions and settings."""
    return {
        **build_machine_header(),
        'repeats': repeats,
        'blas_threads': {name: os.environ.get(name) for name in DEFAULT_CHILD_ENV},
        'targets_median_s': {str(k): v for k, v in TARGETS.items()},
    }


def judge(row):
    """Return 'PASS', 'MISS' or '-' (no target) for a result row."""
    target = TARGETS.get(row['contacts'])
    if 'error' in row:
        return 'MISS'
    if target is None:
        return '-'
    return 'PASS' if row['median_s'] < target else 'MISS'


def format_table(results):
    """Return the results as a fixed-width text table."""
    lines = [f'{"stance":30s} {"n":>2s} {"median ms":>10s} {"p90 ms":>8s} {"rows raw":>8s} '
             f'{"rows":>5s} {"method":>11s} {"target":>7s} verdict']
    for name, row in results.items():
        target = TARGETS.get(row['contacts'])
        target_text = f'{1e3 * target:.0f} ms' if target else '-'
        if 'error' in row:
            lines.append(f'{name:30s} {row["contacts"]:2d} ERROR {row["error"][:60]} '
                         f'{target_text:>7s} {row["verdict"]}')
            continue
        lines.append(f'{name:30s} {row["contacts"]:2d} {1e3 * row["median_s"]:10.2f} '
                     f'{1e3 * row["p90_s"]:8.2f} {row["rows_raw"]:8d} {row["rows"]:5d} '
                     f'{row["method"]:>11s} {target_text:>7s} {row["verdict"]}')
    return '\n'.join(lines)


def main(argv=None):
    """Run the benchmark, print the table and write the JSON report."""
    parser = argparse.ArgumentParser(description=__doc__.strip().splitlines()[0])
    parser.add_argument('--repeats', type=int, default=20, help='fresh calls per stance')
    parser.add_argument('--out', default=DEFAULT_OUT, help='JSON report path')
    args = parser.parse_args(argv)
    if args.repeats < 1:
        parser.error('--repeats must be at least 1')
    header = build_header(args.repeats)
    results = time_stances(build_stances(), args.repeats)
    for row in results.values():
        row['verdict'] = judge(row)
    print(f'{header["date"]}  {header["cpu"]}  python {header["python"]}  '
          f'numpy {header["numpy"]}  pycddlib {header["pycddlib"]}  '
          f'repeats {header["repeats"]}  OPENBLAS_NUM_THREADS '
          f'{header["blas_threads"]["OPENBLAS_NUM_THREADS"]}')
    print(format_table(results))
    misses = [name for name, row in results.items() if row['verdict'] == 'MISS']
    print(f'{len(misses)} target(s) missed' + (f': {", ".join(misses)}' if misses else ''))
    write_report(args.out, {'header': header, 'results': results})
    return 0


if __name__ == '__main__':
    # Time the cones as the planning process computes them, with its environment's one BLAS
    # thread (multi-threaded OpenBLAS made every stance 1.5-1.7x slower on 2 cores). numpy
    # reads the setting when it loads, hence the exec.
    # Interpreter options (-X, -m cProfile, ...) are kept: the exec runs sys.orig_argv.
    if any(name not in os.environ for name in DEFAULT_CHILD_ENV):
        os.execve(sys.executable, [sys.executable, *sys.orig_argv[1:]],
                  child_environment(DEFAULT_CHILD_ENV))
    sys.exit(main())
