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
The exit safety net: bags not finished by their owner are finished at interpreter exit.

Every :class:`~giwc_planner.recording.recorder.BagRecorder` registers here while open (a
strong reference: a bag its owner lost is still finished). The first registration installs
:func:`finish_open_bags` with :mod:`atexit`, which runs on a normal exit, after
``sys.exit`` and after an uncaught KeyboardInterrupt (Ctrl-C), but not when the process is
killed by a signal whose default action ends it (SIGTERM, SIGKILL): a SIGTERM handler
should call :func:`finish_open_bags` itself. Single dict operations are atomic, so no lock
is taken (a signal handler may run this at any point).
"""

import atexit
import time
from typing import Dict, List
import warnings

from .errors import RecordingError, RecordingWarning

#: How long :func:`finish_open_bags` waits for all bags together [s].
FINISH_TIMEOUT_S = 5.0

_OPEN: Dict[int, object] = {}
_ATEXIT_REGISTERED: List[bool] = []


def register(recorder) -> None:
    """Track an open recorder; install the exit safety net on first use."""
    _OPEN[id(recorder)] = recorder
    if not _ATEXIT_REGISTERED:
        _ATEXIT_REGISTERED.append(True)
        atexit.register(finish_open_bags)


def unregister(recorder) -> None:
    """Forget a finished recorder."""
    _OPEN.pop(id(recorder), None)


def open_bag_paths() -> List[str]:
    """Return the bag directories of this process not finished yet."""
    return [recorder.path for recorder in list(_OPEN.values())]


def finish_open_bags(timeout_s: float = FINISH_TIMEOUT_S) -> List[str]:
    """
    Finish every bag of this process that is still open.

    Safe to call from a signal handler. The finishes are queued on every bag first, then
    waited for together; a bag that cannot be finished (or not in time) is reported with a
    :class:`~giwc_planner.recording.errors.RecordingWarning` and the others are finished.

    Parameters
    ----------
    timeout_s : float
        Longest wait for all the bags [s].

    Returns
    -------
    list of str
        The bag directories finished by this call.

    """
    recorders = list(_OPEN.values())
    deadline = time.monotonic() + timeout_s
    finished = []
    for wait in (False, True):
        for recorder in recorders:
            try:
                done = recorder.close(max(0.0, deadline - time.monotonic()) if wait else 0.0)
            except RecordingError as error:
                warnings.warn(f'could not finish bag {recorder.path}: {error}',
                              RecordingWarning)
                continue
            if wait and done:
                finished.append(recorder.path)
            elif wait:
                warnings.warn(f'bag {recorder.path} was not finished within {timeout_s} s',
                              RecordingWarning)
    return finished
