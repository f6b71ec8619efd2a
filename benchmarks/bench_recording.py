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
Time a new sequence's bag switch, as the node's executor sees it (a benchmark, not a test).

::

    .venv/bin/python benchmarks/bench_recording.py [--switches 60] [--out PATH]

For recording directories already holding 10, 300 and 1000 bags (1000 is the default
``record_max_bags``), each row times :meth:`SequenceRecorder.begin` of a new sequence (its
two input halves) after one re-plan's path was written to the previous bag:

- ``background``: ``begin`` alone, the node's call. The previous bag is finished and
  retention applied on the recorder's finisher thread.
- ``waited``: ``end()`` then ``begin``, the caller waiting for the finish and the
  retention pass, as every switch did before the finisher thread.

Wall and thread CPU time of the calling thread, median and 90th percentile; the ratio is
waited over background, from the same run. A second table times one retention pass (the
finisher thread's share of a switch, CPU): listing the whole directory, as
:func:`enforce_retention` does, against a :class:`RetentionIndex` pass between two of its
full listings (one new bag read).
"""

import argparse
import os
from pathlib import Path
import statistics
import sys
import tempfile
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from giwc_planner.recording import (InputMessage, new_bag_path,  # noqa: E402
                                    RetentionIndex, SequenceRecorder)
from giwc_planner.recording.recorder import BagRecorder  # noqa: E402
from giwc_planner.tools.benchmark import (build_machine_header,  # noqa: E402
                                          write_report)

#: Bags already in the recording directory, per row.
BAG_COUNTS = (10, 300, 1000)
#: Payload sizes of the recorded messages [bytes]: the two input halves, one com_path.
POSES_BYTES, DIMS_BYTES, PATH_BYTES = 2000, 500, 20000


def _inputs(key: int):
    """Return a sequence's two input halves (random payloads of realistic size)."""
    return [InputMessage('/contact_sequence', 'geometry_msgs/msg/PoseArray',
                         os.urandom(POSES_BYTES), key),
            InputMessage('/contact_sequence/dims', 'std_msgs/msg/Float64MultiArray',
                         os.urandom(DIMS_BYTES), key + 1)]


def _fill(root: str, count: int):
    """Leave ``count`` finished bags in ``root``, as earlier runs would."""
    with SequenceRecorder(root) as recorder:
        for key in range(count):
            recorder.begin(key, f'old{key}', _inputs(key))


def _time_switches(root: str, switches: int, waited: bool):
    """Return wall and CPU times [s] of ``switches`` bag switches in ``root``."""
    walls, cpus = [], []
    with SequenceRecorder(root) as recorder:
        recorder.begin(-1, 'first', _inputs(0))
        for key in range(switches):
            recorder.write('/com_path', 'nav_msgs/msg/Path', os.urandom(PATH_BYTES), key)
            wall, cpu = time.perf_counter(), time.thread_time()
            if waited:
                recorder.end()
            recorder.begin(key, f'seq{key}', _inputs(key))
            walls.append(time.perf_counter() - wall)
            cpus.append(time.thread_time() - cpu)
            recorder.sync()  # the next switch starts from an idle finisher in both modes
    return walls, cpus


def _time_retention(root: str, passes: int, rescan_every: int):
    """Return CPU times [s] of retention passes, each after one more finished bag."""
    index = RetentionIndex(root, max_bytes=0, max_bags=1 << 20, rescan_every=rescan_every)
    index.enforce()
    cpus = []
    for key in range(passes):
        with BagRecorder(new_bag_path(root, f'pass{key}')) as bag:
            bag.add_topic('/com_path', 'nav_msgs/msg/Path')
            bag.write('/com_path', os.urandom(PATH_BYTES), key)
        cpu = time.thread_time()
        index.enforce(finished=[bag.path])
        cpus.append(time.thread_time() - cpu)
    return cpus


def _summary(values):
    """Return median and 90th percentile [ms]."""
    ordered = sorted(values)
    return {'median_ms': 1e3 * statistics.median(ordered),
            'p90_ms': 1e3 * ordered[int(0.9 * (len(ordered) - 1))]}


def main() -> int:
    """Run the benchmark; print the table and write JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--switches', type=int, default=60)
    parser.add_argument('--out', default='benchmarks/results/recording.json')
    args = parser.parse_args()
    rows = []
    for count in BAG_COUNTS:
        with tempfile.TemporaryDirectory(prefix='giwc_bench_recording_') as root:
            _fill(root, count)
            row = {'bags': count}
            # Alternate the modes in blocks so that a slow phase of the machine hits both.
            times = {'background': ([], []), 'waited': ([], [])}
            for block in range(4):
                for mode in ('background', 'waited') if block % 2 == 0 else \
                        ('waited', 'background'):
                    walls, cpus = _time_switches(root, max(1, args.switches // 4),
                                                 mode == 'waited')
                    times[mode][0].extend(walls)
                    times[mode][1].extend(cpus)
            for mode, (walls, cpus) in times.items():
                row[mode] = {'wall': _summary(walls), 'cpu': _summary(cpus)}
            row['ratio_wall_median'] = (row['waited']['wall']['median_ms']
                                        / row['background']['wall']['median_ms'])
            passes = max(1, args.switches // 4)
            row['retention_cpu'] = {
                'full_listing': _summary(_time_retention(root, passes, 1)),
                'index': _summary(_time_retention(root, passes, 1 << 30))}
            rows.append(row)
    print(f'{"bags":>5} {"mode":>10} {"wall med":>9} {"wall p90":>9} {"cpu med":>8} '
          f'{"cpu p90":>8}   (ms)')
    for row in rows:
        for mode in ('background', 'waited'):
            wall, cpu = row[mode]['wall'], row[mode]['cpu']
            print(f'{row["bags"]:5d} {mode:>10} {wall["median_ms"]:9.2f} {wall["p90_ms"]:9.2f} '
                  f'{cpu["median_ms"]:8.2f} {cpu["p90_ms"]:8.2f}')
        print(f'{"":5} {"ratio":>10} {row["ratio_wall_median"]:9.1f}x (waited / background, '
              'wall median)')
    print(f'\n{"bags":>5} {"retention pass":>15} {"cpu med":>8} {"cpu p90":>8}   (ms)')
    for row in rows:
        for mode, label in (('full_listing', 'full listing'), ('index', 'index')):
            cpu = row['retention_cpu'][mode]
            print(f'{row["bags"]:5d} {label:>15} {cpu["median_ms"]:8.2f} {cpu["p90_ms"]:8.2f}')
    report = {'header': {**build_machine_header(), 'switches': args.switches},
              'rows': rows}
    write_report(args.out, report)
    return 0


if __name__ == '__main__':
    sys.exit(main())
