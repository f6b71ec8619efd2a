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
A single background worker that always runs the newest job: callbacks never block.

:meth:`LatestJobWorker.submit` replaces any job still waiting (it is *coalesced*: handed to
``on_dropped`` instead of run); the worker thread runs one job at a time. A running job can
ask :meth:`LatestJobWorker.is_superseded` whether a newer job arrived, so an obsolete
result is never published. Pure Python, no ROS.
"""

import threading
from typing import Any, Callable, Optional


class LatestJobWorker:
    """
    Run ``handler(job, generation)`` on a thread, newest job first, one at a time.

    Parameters
    ----------
    handler : callable
        ``handler(job, generation)``; exceptions are passed to ``on_error`` and the worker
        keeps running.
    on_dropped : callable, optional
        ``on_dropped(job, generation)`` for a job replaced before it started.
    on_error : callable, optional
        ``on_error(job, generation, exception)``.
    name : str
        Thread name.

    """

    def __init__(self, handler: Callable[[Any, int], None],
                 on_dropped: Optional[Callable[[Any, int], None]] = None,
                 on_error: Optional[Callable[[Any, int, BaseException], None]] = None,
                 name: str = 'giwc_planner_worker'):
        self._handler = handler
        self._on_dropped = on_dropped
        self._on_error = on_error
        self._condition = threading.Condition()
        self._pending = None  # (job, generation) or None
        self._generation = 0
        self._stopping = False
        self.completed = 0
        self.coalesced = 0
        self.busy = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    @property
    def generation(self) -> int:
        """Return the generation of the newest job submitted."""
        return self._generation

    def submit(self, job: Any) -> int:
        """Queue ``job`` (replacing a waiting one) and return its generation."""
        with self._condition:
            self._generation += 1
            dropped, self._pending = self._pending, (job, self._generation)
            if dropped is not None:
                self.coalesced += 1
            self._condition.notify()
            generation = self._generation
        if dropped is not None and self._on_dropped is not None:
            self._on_dropped(*dropped)
        return generation

    def is_superseded(self, generation: int) -> bool:
        """Return True if a job newer than ``generation`` was submitted."""
        return self._generation > generation

    def is_idle(self) -> bool:
        """Return True when nothing runs and nothing waits."""
        with self._condition:
            return self._pending is None and not self.busy

    def _run(self):
        while True:
            with self._condition:
                while self._pending is None and not self._stopping:
                    self._condition.wait()
                if self._stopping:
                    return
                (job, generation), self._pending = self._pending, None
                self.busy = True
            try:
                self._handler(job, generation)
            except Exception as error:  # noqa: B902 - the worker must survive any handler bug
                if self._on_error is not None:
                    self._on_error(job, generation, error)
            finally:
                with self._condition:
                    self.busy = False
                    self.completed += 1
                    self._condition.notify_all()

    def stop(self, timeout_s: float = 0.0) -> bool:
        """
        Stop after the running job; drop the waiting one. Return True if the thread ended.

        Parameters
        ----------
        timeout_s : float
            How long to wait for the running job [s]; 0 returns at once (the thread is a
            daemon and dies with the process).

        """
        with self._condition:
            self._stopping = True
            self._pending = None
            self._condition.notify_all()
        if timeout_s > 0.0:
            self._thread.join(timeout_s)
        return not self._thread.is_alive()
