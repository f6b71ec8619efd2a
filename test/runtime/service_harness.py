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

"""Helpers of the planning-service tests: a result collector, process checks."""

import os
from pathlib import Path
import threading
from typing import Dict, List

from giwc_planner.runtime import JobResult, PlanningService

#: This folder: the child imports ``runtime_targets`` from it.
HERE = str(Path(__file__).resolve().parent)
#: Factory of the test object.
TARGET = ('runtime_targets', 'Target')


class Collector:
    """Record every result and coalesced job; wait for one by job id."""

    def __init__(self):
        self.results: Dict[int, JobResult] = {}
        self.coalesced: List[JobResult] = []
        self.order: List[int] = []
        self._condition = threading.Condition()

    def on_result(self, result: JobResult):
        """Store a result (``on_result``)."""
        with self._condition:
            self.results[result.job_id] = result
            self.order.append(result.job_id)
            self._condition.notify_all()

    def on_coalesced(self, result: JobResult):
        """Store a coalesced job (``on_coalesced``)."""
        with self._condition:
            self.coalesced.append(result)
            self._condition.notify_all()

    def wait(self, job_id: int, timeout: float = 10.0) -> JobResult:
        """Return the result of ``job_id``; fail after ``timeout`` [s]."""
        with self._condition:
            if not self._condition.wait_for(lambda: job_id in self.results, timeout):
                raise AssertionError(f'no result for job {job_id} within {timeout} s')
            return self.results[job_id]


def make_target_service(collector: Collector, **options) -> PlanningService:
    """Return a ready service around ``runtime_targets.Target``."""
    options.setdefault('plan_timeout', 5.0)
    service = PlanningService(TARGET, options.pop('factory_args', ()), sys_path=[HERE],
                              on_result=collector.on_result,
                              on_coalesced=collector.on_coalesced, **options)
    return service


def child_pids() -> List[int]:
    """Return the processes whose parent is this process (zombies included), from /proc."""
    pids = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat', 'rb') as stream:
                fields = stream.read().rsplit(b')', 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == os.getpid():
            pids.append(int(entry))
    return pids


def is_reaped(pid: int) -> bool:
    """Return True if ``pid`` is no longer a child of this process (exited and reaped)."""
    try:
        os.waitpid(pid, os.WNOHANG)
    except ChildProcessError:
        return pid not in child_pids()
    return False


def is_running(pid: int) -> bool:
    """Return True if ``pid`` exists and is neither a zombie nor dead (from /proc)."""
    try:
        with open(f'/proc/{pid}/stat', 'rb') as stream:
            state = stream.read().rsplit(b')', 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state not in (b'Z', b'X')
