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
Supervising one process through its start-up and one job: limits, failures, outcomes.

:func:`await_ready` reads a process's start-up reply; :func:`execute` sends one job and
waits for its reply in ``poll_interval`` slices, checking the wall-time limit, the resident
memory and shutdown at each. Whenever the process has to go (timeout, memory, death, a reply
that asks for it), both stop and reap it before returning, so a caller only has to start a
new one when ``Outcome.restart`` is set.
"""

from dataclasses import dataclass
import pickle
import time
from typing import Any, Callable, Optional

from .process import ChannelClosed, ChannelTimeout, ChildProcess, describe_exit, FrameTooLarge
from .results import CRASHED, INTERNAL_ERROR, MEMORY, OK, rebuild_error, START_FAILED, TIMEOUT


@dataclass(frozen=True)
class Limits:
    """
    What a job and a start-up may take.

    Attributes
    ----------
    plan_timeout : float
        Wall time of a job, from sending it to its reply [s].
    rss_limit_bytes : int or None
        Resident memory during a job [bytes] (None: not checked).
    memory_limit_bytes : int or None
        RLIMIT_AS of the process [bytes], reported with a MemoryError.
    startup_timeout : float
        Start-up of a process [s].
    poll_interval : float
        Period of the checks [s].
    kill_grace : float
        Time between SIGTERM and SIGKILL [s].
    max_result_bytes : int
        Largest reply accepted [bytes].

    """

    plan_timeout: float
    rss_limit_bytes: Optional[int]
    memory_limit_bytes: Optional[int]
    startup_timeout: float
    poll_interval: float
    kill_grace: float
    max_result_bytes: int


@dataclass(frozen=True)
class Outcome:
    """
    How a start-up or a job ended (the fields of :class:`JobResult` it sets).

    ``restart``: the process was stopped and must be replaced. ``dropped``: shutdown
    interrupted the job (nothing to report).
    """

    status: str
    message: str = ''
    value: Any = None
    error: Optional[BaseException] = None
    traceback: str = ''
    exit_code: Optional[int] = None
    child_time_s: float = float('nan')
    restart: bool = False
    dropped: bool = False


def _mib(num_bytes: int) -> str:
    return f'{num_bytes / 2**20:.0f} MiB'


def await_ready(child: ChildProcess, limits: Limits,
                stopping: Callable[[], bool]) -> Optional[Outcome]:
    """
    Wait for the start-up reply of ``child``; set ``child.ready`` when it has built its object.

    Parameters
    ----------
    child : ChildProcess
        A process started with its spec sent.
    limits : Limits
        Start-up limit and poll period.
    stopping : callable
        Returns True when the service shuts down (checked every ``poll_interval``).

    Returns
    -------
    Outcome or None
        A ``'start_failed'`` outcome (the process is stopped and reaped), or None: ready, or
        ``stopping()``.

    """
    deadline = child.started + limits.startup_timeout
    while not child.ready:
        remaining = max(deadline - time.monotonic(), 0.0)
        try:
            frame = child.receive(min(limits.poll_interval, remaining),
                                  limits.max_result_bytes)
            reply = pickle.loads(frame) if frame is not None else None
        except (ChannelClosed, FrameTooLarge, pickle.UnpicklingError, EOFError) as error:
            code = child.stop(limits.kill_grace)
            return Outcome(START_FAILED, f'planning process {child.pid} ended during start-up '
                           f'({describe_exit(code)}: {error})', exit_code=code, restart=True)
        if reply is not None and reply[0] == 'ready':
            child.startup_s = float(reply[1]['ready_at']) - child.started
            child.ready = True
            return None
        if reply is not None:
            code = child.stop(limits.kill_grace)
            return Outcome(START_FAILED, f'the planning object could not be built: '
                           f'{reply[1]["message"]}', error=rebuild_error(reply[1]),
                           traceback=reply[1].get('traceback', ''), exit_code=code,
                           restart=True)
        if time.monotonic() >= deadline:
            code = child.stop(limits.kill_grace)
            return Outcome(START_FAILED, f'planning process {child.pid} did not start within '
                           f'startup_timeout ({limits.startup_timeout:g} s)', exit_code=code,
                           restart=True)
        if stopping():
            return None
    return None


def execute(child: ChildProcess, method: str, payload: bytes, limits: Limits,
            stopping: Callable[[], bool]) -> Outcome:
    """
    Send one job frame to the ready ``child`` and supervise it until its reply.

    Parameters
    ----------
    child : ChildProcess
        A ready, idle process.
    method : str
        The job's method (for messages).
    payload : bytes
        The pickled job frame.
    limits : Limits
        Wall-time, memory and poll limits.
    stopping : callable
        Returns True when the service shuts down (the job is then dropped).

    Returns
    -------
    Outcome
        ``'ok'``, the reply's failure, or ``'timeout'``, ``'memory'``, ``'crashed'``,
        ``'internal_error'`` (unreadable or too large reply) with the process stopped.

    """
    sent_at = time.monotonic()
    deadline = sent_at + limits.plan_timeout
    try:
        child.send(payload, deadline)
        while True:
            frame = child.receive(min(limits.poll_interval, deadline - time.monotonic()),
                                  limits.max_result_bytes)
            if frame is not None:
                break
            if stopping():
                child.stop(limits.kill_grace)
                return Outcome('shutdown', restart=True, dropped=True)
            if time.monotonic() >= deadline:
                raise ChannelTimeout()
            rss = child.rss_bytes()
            if limits.rss_limit_bytes is not None and rss is not None \
                    and rss > limits.rss_limit_bytes:
                code = child.stop(limits.kill_grace)
                return Outcome(MEMORY, f'planning process {child.pid} used {_mib(rss)} '
                               f'resident during {method!r}, above rss_limit_bytes '
                               f'({_mib(limits.rss_limit_bytes)}); killed', exit_code=code,
                               restart=True)
    except ChannelTimeout:
        code = child.stop(limits.kill_grace)
        return Outcome(TIMEOUT, f'{method!r} ran past plan_timeout ({limits.plan_timeout:g} '
                       f's); planning process {child.pid} killed ({describe_exit(code)})',
                       exit_code=code, restart=True)
    except ChannelClosed:
        code = child.wait_exit(1.0)
        code = child.stop(limits.kill_grace) if code is None else code
        child.close()
        return Outcome(CRASHED, f'planning process {child.pid} died during {method!r}: '
                       f'{describe_exit(code)}', exit_code=code, restart=True)
    except FrameTooLarge as error:
        code = child.stop(limits.kill_grace)
        return Outcome(INTERNAL_ERROR, f'reply of {method!r} too large: {error}',
                       exit_code=code, restart=True)
    child.rss_bytes()  # the peak, also for jobs shorter than poll_interval
    return _read_reply(child, method, frame, limits)


def _read_reply(child: ChildProcess, method: str, frame: bytes, limits: Limits) -> Outcome:
    try:
        kind, _, body, child_time_s = pickle.loads(frame)
    except Exception as error:  # noqa: B902 - a reply that does not unpickle here
        code = child.stop(limits.kill_grace)
        return Outcome(INTERNAL_ERROR, f'reply of {method!r} not readable: {error}',
                       error=error, exit_code=code, restart=True)
    if kind == 'ok':
        return Outcome(OK, value=body, child_time_s=child_time_s)
    status = body.get('status', INTERNAL_ERROR)
    message = body.get('message', '')
    if status == MEMORY:
        limit = limits.memory_limit_bytes
        message = (f'{message} in planning process {child.pid} during {method!r} '
                   f'(memory_limit_bytes {_mib(limit) if limit else "off"})')
    restart = bool(body.get('restart'))
    code = child.stop(limits.kill_grace, polite=True) if restart else None
    return Outcome(status, message, error=rebuild_error(body),
                   traceback=body.get('traceback', ''), exit_code=code,
                   child_time_s=child_time_s, restart=restart)
