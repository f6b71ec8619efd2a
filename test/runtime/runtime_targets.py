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
Objects the planning service's tests run in its child process (faults on demand).

The tests pass this folder as ``sys_path`` and ``('runtime_targets', 'Target')`` as the
factory, so the child imports this module, which imports only the standard library at the
top (a child starts in ~30 ms).
"""

import os
import signal
import time


class Target:
    """
    A stateful object with well-behaved and misbehaving methods.

    Parameters
    ----------
    settings : object
        Anything picklable; :meth:`get_settings` returns it.

    """

    def __init__(self, settings=None):
        if settings == 'refuse':
            raise ValueError('refusing to start')
        self.settings = settings
        self.calls = 0

    def set_settings(self, settings):
        """Replace the settings (what ``PlanningService.set_settings`` calls)."""
        if settings == 'reject':
            raise ValueError('settings rejected')
        self.settings = settings

    def get_settings(self):
        """Return the settings and the process id."""
        return self.settings, os.getpid()

    def echo(self, value, delay_s: float = 0.0):
        """Return ``value`` after ``delay_s`` [s]; count the calls (state between jobs)."""
        self.calls += 1
        if delay_s:
            time.sleep(delay_s)
        return value, self.calls, os.getpid()

    def sleep(self, seconds: float):
        """Sleep ``seconds`` [s] (past any timeout)."""
        time.sleep(seconds)
        return seconds

    def sleep_ignoring_sigterm(self, seconds: float):
        """Sleep with SIGTERM ignored: only SIGKILL ends it."""
        signal.signal(signal.SIGTERM, signal.SIG_IGN)
        time.sleep(seconds)
        return seconds

    def exit_now(self, code: int):
        """End the process at once with ``code`` (no cleanup)."""
        os._exit(code)

    def segfault(self):
        """Kill the process with SIGSEGV, as a crash in C code would."""
        os.kill(os.getpid(), signal.SIGSEGV)
        time.sleep(5.0)

    def allocate(self, num_bytes: int):
        """Allocate and touch ``num_bytes`` at once (above RLIMIT_AS: MemoryError)."""
        block = bytearray(num_bytes)
        return len(block)

    def grow(self, num_bytes: int, hold_s: float):
        """Touch ``num_bytes`` in 16 MiB chunks, then hold them ``hold_s`` [s]."""
        chunks = []
        for _ in range(num_bytes // (16 << 20)):
            chunks.append(bytearray(16 << 20))  # bytearray zero-fills: resident pages
        time.sleep(hold_s)
        return len(chunks)

    def fail_library(self, message: str):
        """Raise the library's InfeasibleStanceError (imports giwc_planner here only)."""
        from giwc_planner.exceptions import InfeasibleStanceError
        raise InfeasibleStanceError(message, stance_index=3)

    def fail_internal(self, message: str):
        """Raise a plain ValueError."""
        raise ValueError(message)

    def unpicklable(self):
        """Return something pickle refuses."""
        return lambda: None

    def pid(self):
        """Return the process id."""
        return os.getpid()

    def frozen_objects(self):
        """Return how many objects the process moved out of the collector's reach."""
        import gc
        return gc.get_freeze_count()
