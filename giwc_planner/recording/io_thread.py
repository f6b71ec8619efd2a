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
A daemon thread that runs the file operations of one bag, one at a time, in order.

Python raises ``KeyboardInterrupt`` (and any exception of a signal handler) in the main
thread only, between any two bytecodes. Run in the main thread, a write interrupted inside
the MCAP writer leaves its chunk buffer half updated: a later ``close()`` then loses or
duplicates a chunk. The recorder therefore hands every file operation to an
:class:`IoThread`: an interrupt can only stop the caller's wait, never the operation, and a
``close()`` from a signal handler is queued behind the write it interrupted.
:class:`queue.SimpleQueue` is used because its ``put`` is reentrant (safe in a signal
handler).
"""

import queue
import threading
from typing import Callable, Optional

_STOP = object()


class IoThreadStopped(RuntimeError):
    """The I/O thread had stopped before it could run the call."""


class Call:
    """
    A queued call: wait for its end, then read its result or re-raise its exception.

    Completion is a plain lock released by the I/O thread (no condition variable), so a
    signal handler that interrupts a wait and waits for another call cannot deadlock with
    the I/O thread.
    """

    def __init__(self, function: Callable, args: tuple):
        self.function = function
        self.args = args
        self.result = None
        self.error: Optional[BaseException] = None
        self._done = False
        self._latch = threading.Lock()
        self._latch.acquire()

    @property
    def done(self) -> bool:
        """Return True once the call ran (or was cancelled)."""
        return self._done

    def run(self) -> None:
        """Run the call, keeping its result or exception."""
        try:
            self.result = self.function(*self.args)
        except BaseException as error:  # handed to the caller, never lost in the thread
            self.error = error
        finally:
            self._complete()

    def cancel(self) -> None:
        """End the call without running it: waiting raises :class:`IoThreadStopped`."""
        self.error = IoThreadStopped('the I/O thread stopped before running this call')
        self._complete()

    def _complete(self) -> None:
        """Mark the call done and wake its waiters."""
        self._done = True
        self._latch.release()

    def wait(self, timeout_s: Optional[float] = None):
        """
        Return the call's result, waiting at most ``timeout_s`` seconds (None: no limit).

        Raises
        ------
        TimeoutError
            The call has not ended in time (it still runs later).
        BaseException
            Whatever the call raised (:class:`IoThreadStopped` when it was cancelled).

        """
        if not self._done:
            if not self._latch.acquire(timeout=-1 if timeout_s is None else timeout_s):
                raise TimeoutError('the queued call has not finished yet')
            self._latch.release()
        if self.error is not None:
            raise self.error
        return self.result


class IoThread:
    """
    Run submitted calls on one daemon thread, first in, first out, until :meth:`stop`.

    Parameters
    ----------
    name : str
        Thread name (for debugging).

    """

    def __init__(self, name: str):
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._stopped = False
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    @property
    def is_current(self) -> bool:
        """Return True when called from the I/O thread itself."""
        return threading.current_thread() is self._thread

    def submit(self, function: Callable, *args) -> Call:
        """
        Queue ``function(*args)`` and return its :class:`Call` (safe in a signal handler).

        A call queued after :meth:`stop` took effect is cancelled.

        Raises
        ------
        RuntimeError
            Called from the I/O thread itself (waiting there would never end).

        """
        if self.is_current:
            raise RuntimeError('a queued call cannot queue another and wait (deadlock)')
        call = Call(function, args)
        self._queue.put(call)
        if self._stopped:   # the thread may have ended before taking it
            self._cancel_queued()
        return call

    def call(self, function: Callable, *args):
        """Run ``function(*args)`` on the thread and return its result (re-raise its error)."""
        return self.submit(function, *args).wait()

    def stop(self) -> None:
        """Let the thread end after the calls already queued; later calls are cancelled."""
        self._queue.put(_STOP)

    def _loop(self) -> None:
        """Run queued calls until :meth:`stop`, then cancel what is left."""
        while True:
            call = self._queue.get()
            if call is _STOP:
                break
            call.run()
        self._stopped = True
        self._cancel_queued()

    def _cancel_queued(self) -> None:
        """Cancel every call still queued (run by whichever thread takes it first)."""
        while True:
            try:
                call = self._queue.get_nowait()
            except queue.Empty:
                return
            if call is not _STOP:
                call.cancel()
