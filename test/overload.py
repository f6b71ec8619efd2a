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
Drive ``planner_node`` with a burst and a sustained stream of sequences and measure it.

Shared by ``test/test_reliability.py`` (short, in CI) and ``scripts/soak.py`` (long). The
sequences are small two-foot stances whose goals differ, so the last plan published tells
which sequence was planned last. :func:`pads_sequence` is the costly stance of the hostile
input tests and of ``benchmarks/bench_reliability.py``.
"""

from dataclasses import asdict, dataclass, field
import time
from typing import Dict, List

from giwc_planner.geometry.contact import make_surface
from giwc_planner.geometry.schedule import ContactPhase, ContactSequence
from giwc_planner.ros.messages import encode_sequence_messages
import numpy as np
import psutil
from ros_harness import Client, NodeProcess


def pads_sequence(count: int = 30, seed: int = 1) -> ContactSequence:
    """Return one 1 s stance on ``count`` small tilted pads: its face form takes about 1 s."""
    rng = np.random.default_rng(seed)
    surfaces = [make_surface([rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.0],
                             np.radians([rng.uniform(-20, 20), rng.uniform(-20, 20),
                                         rng.uniform(-180, 180)]), 0.1, 0.08, 0.6,
                             name=f'pad{i}') for i in range(count)]
    return ContactSequence(phases=tuple(ContactPhase(s, 0.0, 1.0) for s in surfaces),
                           goal=np.array([0.0, 0.0, 0.6]), start=np.array([0.0, 0.0, 0.6]))


@dataclass
class OverloadReport:
    """What an overload run measured."""

    sent: int = 0
    planned: int = 0
    coalesced: int = 0
    superseded: int = 0
    failed: int = 0
    accepted: int = 0
    last_stamp: int = 0
    last_planned_stamp: int = 0
    last_path_end: List[float] = field(default_factory=list)
    last_goal: List[float] = field(default_factory=list)
    accept_latency_s: List[float] = field(default_factory=list)
    rss_mb: List[float] = field(default_factory=list)
    duration_s: float = 0.0

    @property
    def peak_rss_mb(self) -> float:
        """Return the largest node RSS sampled [MiB]."""
        return max(self.rss_mb, default=0.0)

    def summary(self) -> Dict[str, object]:
        """Return the report as plain values, with derived numbers."""
        values = asdict(self)
        values.pop('accept_latency_s')
        values.pop('rss_mb')
        latencies = sorted(self.accept_latency_s)
        values.update(
            peak_rss_mb=self.peak_rss_mb,
            rss_first_mb=self.rss_mb[0] if self.rss_mb else 0.0,
            rss_last_mb=self.rss_mb[-1] if self.rss_mb else 0.0,
            rss_quartiles_mb=[self.rss_mb[int(q * (len(self.rss_mb) - 1))]
                              for q in (0.25, 0.5, 0.75)] if self.rss_mb else [],
            accept_latency_median_s=latencies[len(latencies) // 2] if latencies else None,
            accept_latency_max_s=latencies[-1] if latencies else None)
        return values


def make_sequence(index: int) -> ContactSequence:
    """Return sequence number ``index``: two flat feet, 1 s, a goal that depends on it."""
    left = make_surface([0.0, 0.1, 0.0], name='left')
    right = make_surface([0.0, -0.1, 0.0], name='right')
    goal = [0.02 * ((index % 5) - 2), 0.01 * ((index % 3) - 1), 0.65]
    return ContactSequence((ContactPhase(left, 0.0, 1.0), ContactPhase(right, 0.0, 1.0)),
                           goal=goal, start=[0.0, 0.0, 0.65])


def run_overload(client: Client, node: NodeProcess, burst: int = 200, burst_s: float = 1.0,
                 rate_hz: float = 20.0, stream_s: float = 15.0,
                 settle_timeout_s: float = 60.0) -> OverloadReport:
    """
    Send ``burst`` sequences in ``burst_s`` seconds, then ``rate_hz`` for ``stream_s``.

    Samples the node's RSS and the delay from each publication to its ``accepted`` status
    (the node answering while it solves), then waits (bounded) until the last sequence is
    planned.
    """
    report = OverloadReport()
    process = psutil.Process(node.process.pid)
    sent_at: Dict[str, float] = {}
    goals: Dict[str, List[float]] = {}
    start = time.monotonic()

    def send(index: int):
        stamp_ns = client.now_ns()
        sequence = make_sequence(index)
        poses, dims = encode_sequence_messages(sequence, stamp_ns, 'world')
        client.publish_sequence(poses, dims)
        sent_at[str(stamp_ns)] = time.monotonic()
        goals[str(stamp_ns)] = [float(v) for v in sequence.goal]
        report.sent += 1
        report.last_stamp = stamp_ns

    def pace(count: int, seconds: float):
        begin = time.monotonic()
        for i in range(count):
            send(report.sent)
            target = begin + (i + 1) * seconds / count
            client.spin_until(lambda: False, max(0.0, target - time.monotonic()))
            if i % 10 == 0:
                report.rss_mb.append(process.memory_info().rss / 2 ** 20)

    pace(burst, burst_s)
    pace(int(rate_hz * stream_s), stream_s)
    last = str(report.last_stamp)
    client.spin_until(lambda: any(s.get('sequence_stamp') == last and s.get('event') in
                                  ('planned', 'failed') for s in client.statuses),
                      settle_timeout_s)
    client.spin_for(1.0)
    report.rss_mb.append(process.memory_info().rss / 2 ** 20)
    report.duration_s = time.monotonic() - start
    for status in client.statuses:
        stamp, event = status.get('sequence_stamp'), status.get('event')
        if stamp not in sent_at:
            continue
        if event == 'accepted':
            # Both stamps are this machine's system clock: the sequence stamp is the
            # client's now at publication, the status stamp the node's now at acceptance.
            report.accepted += 1
            report.accept_latency_s.append((status['stamp_ns'] - int(stamp)) * 1e-9)
        elif event in ('planned', 'coalesced', 'superseded', 'failed'):
            setattr(report, event, getattr(report, event) + 1)
        if event == 'planned':
            report.last_planned_stamp = max(report.last_planned_stamp, int(stamp))
    if client.outputs['com_path']:
        end = client.outputs['com_path'][-1].poses[-1].pose.position
        report.last_path_end = [end.x, end.y, end.z]
    report.last_goal = goals[last]
    return report
