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
Reliability figures of planner_node under the worst in-limit inputs (a benchmark, not a test).

::

    .venv/bin/python benchmarks/bench_reliability.py [--horizons 8] [--out PATH]

Starts planner_node (recording on; localhost discovery, a random ROS_DOMAIN_ID) and
measures, printing a table and writing JSON:

1. **Memory:** sequences of 31 surfaces and 586 to 600 steps (a 29-footstep rough walk
   slowed down 2x, ``--horizons`` different lengths: one problem each), planned one after
   the other; the node's own RSS and the planning process's RSS are sampled every 50 ms. The node's
   bound is what matters for the robot's stack; the planning process is bounded by its
   limits (``plan_memory_limit``, resident 1 GiB) and replaced past them.
2. **Callbacks during the worst plan:** while the planning process works on one of those
   sequences, a malformed dims message is sent every 50 ms; the time to its ``rejected``
   status is the callback latency seen from outside, and the node's own ``callback_max_ms``
   is read from its statuses.
3. **Timeout:** with ``plan_timeout`` 0.5 s and the ``face`` formulation, 30 tilted pads
   (about 1.4 s of work) must fail ``timeout``; the delay past ``plan_timeout`` is reported
   (target: within 1 s).
"""

import argparse
from dataclasses import replace
from pathlib import Path
import statistics
import sys
import tempfile
import threading
import time

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'test'))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from giwc_planner.online.walks import make_walk  # noqa: E402
from giwc_planner.ros.messages import encode_sequence_messages  # noqa: E402
from giwc_planner.tools.benchmark import write_report  # noqa: E402
from overload import pads_sequence  # noqa: E402
import psutil  # noqa: E402
from ros_harness import Client, NodeProcess, random_domain_id  # noqa: E402

#: Targets: RSS of the node process [MiB], callback latency [ms], timeout overrun [s].
NODE_RSS_TARGET_MB = 600.0
CALLBACK_TARGET_MS = 50.0
TIMEOUT_OVERRUN_TARGET_S = 1.0


def long_sequences(count: int):
    """Return ``count`` sequences of 31 surfaces and 586 to 600 steps: one slowed-down walk."""
    walk = make_walk(29, 'rough').sequence
    end = 2 * walk.duration
    sequences = []
    for i in range(count):
        extra = 0.1 * (i * 14 // max(count - 1, 1))  # 0 .. 1.4 s longer final stance
        phases = tuple(replace(p, t_on=round(2 * p.t_on, 6), t_off=round(
            2 * p.t_off + (extra if abs(2 * p.t_off - end) < 1e-9 else 0.0), 6))
            for p in walk.phases)
        sequences.append(replace(walk, phases=phases))
    return sequences


class RssSampler:
    """Sample the RSS of a process and of its children every ``period`` seconds."""

    def __init__(self, pid: int, period: float = 0.05):
        self.process = psutil.Process(pid)
        self.node_mb, self.child_mb = [], []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(period,), daemon=True)
        self._thread.start()

    def _run(self, period):
        while not self._stop.wait(period):
            try:
                self.node_mb.append(self.process.memory_info().rss / 2 ** 20)
                self.child_mb.append(sum(c.memory_info().rss for c in self.process.children())
                                     / 2 ** 20)
            except psutil.Error:
                pass

    def stop(self):
        self._stop.set()
        self._thread.join(2.0)


def bad_dims(client):
    """Return a dims message with a bad magic (rejected by its callback), stamped now."""
    _, dims = encode_sequence_messages(pads_sequence(2), client.now_ns(), 'world')
    data = list(dims.data)
    data[0] = 1.0
    dims.data = data
    return dims


def main() -> int:
    """Run the three measurements; print the table; write the JSON."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--horizons', type=int, default=8)
    parser.add_argument('--out', default='benchmarks/results/reliability.json')
    args = parser.parse_args()
    domain_id = random_domain_id()
    report = {}
    with tempfile.TemporaryDirectory(prefix='giwc_reliability_') as work:
        node = NodeProcess(Path(work), domain_id, {'max_steps': 600}).start()
        client = Client(domain_id, name='giwc_bench_reliability')
        sampler = None
        try:
            if not client.wait_for_node():
                print('planner_node was not discovered', file=sys.stderr)
                return 1
            sampler = RssSampler(node.process.pid)
            # 1 and 2: long sequences, one after the other, probing the callbacks meanwhile.
            outcomes, probes = [], []
            for sequence in long_sequences(args.horizons):
                stamp = client.now_ns()
                client.publish_sequence(*encode_sequence_messages(sequence, stamp, 'world'))
                deadline = time.monotonic() + 120.0
                while not client.statuses_of(stamp, ['planned', 'failed', 'rejected']):
                    seen = len(client.statuses)
                    sent = time.monotonic()
                    client.publish('contact_sequence/dims', bad_dims(client))
                    if client.spin_until(lambda: any(
                            s['event'] == 'rejected' and s.get('sequence_stamp') == '0'
                            for s in client.statuses[seen:]), 5.0):
                        probes.append(time.monotonic() - sent)
                    client.spin_for(0.05)
                    if time.monotonic() > deadline:
                        break
                final = client.statuses_of(stamp, ['planned', 'failed', 'rejected'])
                outcomes.append({'steps': int(round(sequence.duration / 0.1)),
                                 'event': final[-1]['event'] if final else 'none',
                                 'reason': final[-1].get('reason', '') if final else '',
                                 'plan_time_s': float(final[-1].get('plan_time_s', 'nan'))
                                 if final else None})
            values = [s for s in client.statuses if 'callback_max_ms' in s][-1]
            report['memory'] = {
                'node_rss_peak_mb': max(sampler.node_mb), 'node_rss_last_mb': sampler.node_mb[-1],
                'planning_process_rss_peak_mb': max(sampler.child_mb),
                'sequences': outcomes, 'target_node_rss_mb': NODE_RSS_TARGET_MB}
            report['callbacks'] = {
                'probes': len(probes),
                'probe_median_ms': 1e3 * statistics.median(probes) if probes else None,
                'probe_max_ms': 1e3 * max(probes) if probes else None,
                'node_callback_max_ms': float(values['callback_max_ms']),
                'slow_callbacks': int(values['slow_callbacks']),
                'target_ms': CALLBACK_TARGET_MS}
            # 3: the whole-plan timeout.
            client.set_parameters({'formulation': 'face', 'plan_timeout': 0.5})
            overruns = []
            for seed in (1, 2, 3):
                stamp = client.now_ns()
                client.publish_sequence(*encode_sequence_messages(pads_sequence(seed=seed),
                                                                  stamp, 'world'))
                accepted = client.wait_status(stamp, ['accepted'], 10.0)
                failed = client.wait_status(stamp, ['failed', 'planned'], 30.0)
                overruns.append({'event': failed['event'], 'reason': failed.get('reason'),
                                 'overrun_s': (failed['stamp_ns'] - accepted['stamp_ns'])
                                 * 1e-9 - 0.5})
            report['timeout'] = {'plan_timeout_s': 0.5, 'runs': overruns,
                                 'target_overrun_s': TIMEOUT_OVERRUN_TARGET_S}
        finally:
            if sampler is not None:
                sampler.stop()
            client.close()
            report['node_exit_code'] = node.stop()
    memory, callbacks, timeout = report['memory'], report['callbacks'], report['timeout']
    ok_memory = memory['node_rss_peak_mb'] <= NODE_RSS_TARGET_MB
    ok_callbacks = (callbacks['probe_max_ms'] or 0.0) <= CALLBACK_TARGET_MS \
        and callbacks['node_callback_max_ms'] <= CALLBACK_TARGET_MS
    ok_timeout = all(r['reason'] == 'timeout' and r['overrun_s'] <= TIMEOUT_OVERRUN_TARGET_S
                     for r in timeout['runs'])
    planned = sum(o['event'] == 'planned' for o in memory['sequences'])
    print(f'{"figure":<46} {"value":>22} {"target":>10}  verdict')
    print(f'{"node RSS peak / last [MiB]":<46} '
          f'{memory["node_rss_peak_mb"]:>10.0f} / {memory["node_rss_last_mb"]:<9.0f} '
          f'{"<= 600":>10}  {"PASS" if ok_memory else "MISS"}')
    print(f'{"planning process RSS peak [MiB]":<46} '
          f'{memory["planning_process_rss_peak_mb"]:>22.0f} {"<= 1024":>10}  (its limit)')
    print(f'{"31-surface sequences planned (of horizons)":<46} '
          f'{planned:>10} / {len(memory["sequences"]):<9} {"":>10}  '
          f'steps {[o["steps"] for o in memory["sequences"]]}')
    print(f'{"reject during worst plan: median / max [ms]":<46} '
          f'{callbacks["probe_median_ms"]:>10.1f} / {callbacks["probe_max_ms"]:<9.1f} '
          f'{"<= 50":>10}  {"PASS" if ok_callbacks else "MISS"}')
    print(f'{"node callback max [ms], slow callbacks":<46} '
          f'{callbacks["node_callback_max_ms"]:>10.1f} / {callbacks["slow_callbacks"]:<9} '
          f'{"<= 50":>10}')
    print(f'{"timeout overrun past plan_timeout 0.5 s [s]":<46} '
          f'{max(r["overrun_s"] for r in timeout["runs"]):>22.3f} {"<= 1":>10}  '
          f'{"PASS" if ok_timeout else "MISS"}')
    write_report(args.out, report)
    return 0


if __name__ == '__main__':
    sys.exit(main())
