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
The supervisor's handle on one planning process: start, framed pipes with deadlines, stop.

Every read and write waits with ``select`` against a deadline, so a process that hangs,
stops answering in the middle of a frame or never reads cannot block the supervisor. The
process is a fresh interpreter running :mod:`giwc_planner.runtime.child` (``subprocess``,
i.e. fork + exec at once: safe with rclpy/DDS threads in the parent, whose descriptors are
not inherited). It runs in its own session, so a Ctrl-C on the terminal (SIGINT to the
foreground process group) never reaches it, and it ignores SIGINT sent to it directly.
Linux: resident memory is read from ``/proc/<pid>/statm``.
"""

import os
import pickle
import select
import signal
import subprocess
import sys
import time
from typing import Dict, Mapping, Optional

from . import child as child_module

#: Script run by the planning process.
CHILD_SCRIPT = os.path.abspath(child_module.__file__)
#: Memory page size [bytes] (``/proc/<pid>/statm`` counts pages).
PAGE_SIZE = os.sysconf('SC_PAGE_SIZE') if hasattr(os, 'sysconf') else 4096


class ChannelClosed(Exception):
    """The process closed its pipe (it exited or was killed)."""


class ChannelTimeout(Exception):
    """A deadline passed before a whole frame was read or written."""


class FrameTooLarge(Exception):
    """A frame announced more bytes than the reader accepts."""


def describe_exit(returncode: Optional[int]) -> str:
    """Return ``'exit code 3'``, ``'signal 11 (SIGSEGV)'`` or ``'still running'``."""
    if returncode is None:
        return 'still running'
    if returncode < 0:
        try:
            name = signal.Signals(-returncode).name
        except ValueError:
            name = 'unknown'
        return f'signal {-returncode} ({name})'
    return f'exit code {returncode}'


def read_rss_bytes(pid: int) -> Optional[int]:
    """Return the resident set size [bytes] of ``pid``, or None if it cannot be read."""
    try:
        with open(f'/proc/{pid}/statm', 'rb') as stream:
            return int(stream.read().split()[1]) * PAGE_SIZE
    except (OSError, ValueError, IndexError):
        return None


class ChildProcess:
    """
    One planning process and its two pipes.

    Parameters
    ----------
    spec : dict
        First frame: ``sys_path``, ``factory``, ``args``, ``kwargs``,
        ``memory_limit_bytes`` (see :mod:`giwc_planner.runtime.child`).
    env : dict
        Environment of the process.

    """

    def __init__(self, spec: dict, env: Dict[str, str]):
        job_read, self._job_write = os.pipe()
        self._result_read, result_write = os.pipe()
        self.started = time.monotonic()
        try:
            self.process = subprocess.Popen(
                [sys.executable, CHILD_SCRIPT, str(job_read), str(result_write)],
                stdin=subprocess.DEVNULL, pass_fds=(job_read, result_write), env=env,
                close_fds=True, start_new_session=True)
        except BaseException:
            os.close(self._job_write)
            os.close(self._result_read)
            raise
        finally:
            os.close(job_read)  # the process holds its own copies
            os.close(result_write)
        os.set_blocking(self._job_write, False)
        os.set_blocking(self._result_read, False)
        self.pid = self.process.pid
        self.ready = False
        self.startup_s = float('nan')
        self.applied: Dict[str, int] = {}  # configuration method -> version applied
        self.peak_rss_bytes = 0
        self._buffer = bytearray()
        self._spec = pickle.dumps(spec, protocol=pickle.HIGHEST_PROTOCOL)
        self._spec_sent = False

    # ------------------------------------------------------------------ frames
    def send_spec(self, deadline: float):
        """Send the first frame (the factory) once."""
        if not self._spec_sent:
            self.send(self._spec, deadline)
            self._spec_sent = True

    def send(self, payload: bytes, deadline: float):
        """
        Write one frame before ``deadline`` (``time.monotonic()`` [s]).

        Raises
        ------
        ChannelClosed
            The process closed its end.
        ChannelTimeout
            The process did not read the frame in time.

        """
        data = memoryview(child_module.HEADER.pack(len(payload)) + payload)
        while data:
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                raise ChannelTimeout('the planning process does not read its jobs')
            try:
                _, writable, _ = select.select([], [self._job_write], [], remaining)
                if writable:
                    data = data[os.write(self._job_write, data):]
            except BlockingIOError:
                continue
            except (BrokenPipeError, OSError) as error:
                raise ChannelClosed(str(error)) from error

    def receive(self, timeout: float, max_bytes: int) -> Optional[bytes]:
        """
        Return one whole frame if it arrives within ``timeout`` [s], else None.

        Partial frames are kept for the next call, so a caller can poll in short slices.

        Raises
        ------
        ChannelClosed
            End of file: the process exited or was killed.
        FrameTooLarge
            The frame announces more than ``max_bytes``.

        """
        end = time.monotonic() + max(timeout, 0.0)
        while True:
            frame = self._pop_frame(max_bytes)
            if frame is not None:
                return frame
            remaining = end - time.monotonic()
            readable, _, _ = select.select([self._result_read], [], [], max(remaining, 0.0))
            if not readable:
                return None
            try:
                chunk = os.read(self._result_read, 1 << 20)
            except BlockingIOError:
                continue
            except OSError as error:
                raise ChannelClosed(str(error)) from error
            if not chunk:
                raise ChannelClosed('end of file')
            self._buffer += chunk

    def _pop_frame(self, max_bytes: int) -> Optional[bytes]:
        header = child_module.HEADER.size
        if len(self._buffer) < header:
            return None
        (size,) = child_module.HEADER.unpack_from(self._buffer)
        if size > max_bytes:
            raise FrameTooLarge(f'{size} bytes announced, at most {max_bytes} accepted')
        if len(self._buffer) < header + size:
            return None
        frame = bytes(self._buffer[header:header + size])
        del self._buffer[:header + size]
        return frame

    # ------------------------------------------------------------------ state
    def rss_bytes(self) -> Optional[int]:
        """Return the resident memory [bytes] now (None once it has exited)."""
        if self.process.poll() is not None:
            return None
        rss = read_rss_bytes(self.pid)
        if rss is not None:
            self.peak_rss_bytes = max(self.peak_rss_bytes, rss)
        return rss

    def returncode(self) -> Optional[int]:
        """Return the exit status (negative: signal), None while it runs."""
        return self.process.poll()

    def wait_exit(self, timeout: float) -> Optional[int]:
        """Reap the process within ``timeout`` [s] if it exits; return its status."""
        try:
            return self.process.wait(timeout=max(timeout, 0.0))
        except subprocess.TimeoutExpired:
            return None

    def stop(self, grace: float, polite: bool = False) -> Optional[int]:
        """
        End the process and reap it; return its exit status.

        Parameters
        ----------
        grace : float
            Time [s] allowed after closing the job pipe (``polite``) and after SIGTERM,
            before SIGKILL.
        polite : bool
            Close the job pipe first, so an idle process exits on its own (status 0).

        """
        code = self.returncode()
        if code is None and polite:
            self._close_fd('_job_write')
            code = self.wait_exit(grace)
        if code is None:
            self._signal(signal.SIGTERM)
            code = self.wait_exit(grace)
        if code is None:
            self._signal(signal.SIGKILL)
            code = self.wait_exit(5.0)  # SIGKILL: only a process stuck in the kernel lasts
        self.close()
        return code

    def _signal(self, signum: int):
        try:
            self.process.send_signal(signum)
        except (ProcessLookupError, OSError):
            pass

    def _close_fd(self, name: str):
        fd = getattr(self, name, None)
        if fd is not None:
            setattr(self, name, None)
            try:
                os.close(fd)
            except OSError:
                pass

    def close(self):
        """Close both pipes (the process itself is left alone)."""
        self._close_fd('_job_write')
        self._close_fd('_result_read')


def child_environment(overrides: Optional[Mapping[str, str]]) -> Dict[str, str]:
    """Return ``os.environ`` with ``overrides`` for the names it does not set already."""
    env = dict(os.environ)
    for name, value in (overrides or {}).items():
        env.setdefault(name, str(value))
    return env
