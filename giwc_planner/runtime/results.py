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
What the planning service reports: one :class:`JobResult` per job, :class:`ServiceStats`.

Status words of a job (``JobResult.status``):

- ``'ok'``: the method returned; ``value`` holds its result.
- a library word (``'infeasible'``, ``'static_infeasible'``, ``'parameter_error'``, ...,
  :func:`giwc_planner.exceptions.failure_status`): a ``GiwcPlannerError`` came back; the
  process keeps running.
- ``'internal_error'``: any other exception (message and child traceback kept); the process
  keeps running.
- ``'timeout'``: the job passed ``plan_timeout``; the process was killed and replaced.
- ``'memory'``: a MemoryError in the process, or its resident memory passed
  ``rss_limit_bytes``; the process was replaced.
- ``'crashed'``: the process died during the job (segfault, ``os._exit``, ``kill -9``);
  ``exit_code`` holds its status (negative: signal number); it was replaced.
- ``'start_failed'``: no process could be started for the job (the factory raised, the
  interpreter died or did not answer within ``startup_timeout``).
- ``'coalesced'`` (only to ``on_coalesced``): a newer job replaced this one before it ran.
"""

from dataclasses import dataclass
import sys
from typing import Any, Optional

from ..exceptions import GiwcPlannerError

#: Status of a job whose method returned.
OK = 'ok'
#: Status words set by the service itself (the others come from the library).
TIMEOUT = 'timeout'
MEMORY = 'memory'
CRASHED = 'crashed'
START_FAILED = 'start_failed'
INTERNAL_ERROR = 'internal_error'
COALESCED = 'coalesced'


class PlanningProcessError(GiwcPlannerError):
    """
    The planning process failed a job itself (timeout, memory, crash, start-up).

    Attributes
    ----------
    status : str
        ``'timeout'``, ``'memory'``, ``'crashed'``, ``'start_failed'`` or
        ``'internal_error'`` (the service's own failure status, see the module docstring).
    exit_code : int or None
        Exit status of the process when it ended (negative: signal number).

    """

    def __init__(self, message: str, status: str, exit_code: Optional[int] = None):
        super().__init__(message)
        self.status = status
        self.exit_code = exit_code


@dataclass(frozen=True)
class JobResult:
    """
    The outcome of one job, handed to ``on_result`` (or ``on_coalesced``).

    Attributes
    ----------
    job_id : int
        Number given by ``submit`` (1, 2, ...; increasing in submission order).
    key : object
        The ``key`` given to ``submit`` (for example a sequence stamp [ns]).
    context : object
        The ``context`` given to ``submit``, never pickled (for example a recorder).
    method : str
        Method called on the process's object.
    status : str
        ``'ok'`` or a failure word (see the module docstring).
    value : object
        Return value of the method (None unless ``ok``).
    message : str
        Human-readable failure reason (``''`` when ok).
    error : BaseException or None
        The exception: a library one rebuilt in the parent with its attributes
        (``OcpFailed.worst``, ``InfeasibleStanceError.stance_index``, ...), or a
        :class:`PlanningProcessError`.
    traceback : str
        Traceback text of an exception raised in the process (``''`` otherwise).
    superseded : bool
        A newer job had been submitted when the result arrived; check again with
        ``PlanningService.is_superseded(job_id)`` just before publishing.
    restarted : bool
        The process was replaced after this job.
    exit_code : int or None
        Exit status of a process that died or was killed during the job.
    child_pid : int or None
        Process that ran the job.
    queue_time_s : float
        Wall time from ``submit`` to the job being sent to the process [s].
    run_time_s : float
        Wall time from sending the job to its result or failure [s] (the timeout clock).
    child_time_s : float
        Time of the call measured inside the process [s] (NaN without a reply).

    """

    job_id: int
    key: Any
    context: Any
    method: str
    status: str
    value: Any = None
    message: str = ''
    error: Optional[BaseException] = None
    traceback: str = ''
    superseded: bool = False
    restarted: bool = False
    exit_code: Optional[int] = None
    child_pid: Optional[int] = None
    queue_time_s: float = 0.0
    run_time_s: float = 0.0
    child_time_s: float = float('nan')

    @property
    def ok(self) -> bool:
        """Return True if the method returned."""
        return self.status == OK


@dataclass(frozen=True)
class ServiceStats:
    """
    Counters and state of a planning service, for a status topic.

    Attributes
    ----------
    submitted : int
        Jobs submitted.
    completed : int
        Jobs that ran and were reported to ``on_result`` (success or failure).
    succeeded, failed : int
        Of those, ``ok`` ones and the others.
    coalesced : int
        Jobs replaced by a newer one before they ran.
    superseded : int
        Results that arrived after a newer job had been submitted.
    timeouts, memory_failures, crashes : int
        Jobs failed with ``'timeout'``, ``'memory'``, ``'crashed'``.
    restarts : int
        Processes started after the first one (any reason).
    last_failure_status, last_failure_message : str
        The last failed job's status word and message (``''`` before any failure).
    last_failure_job_id : int
        Its job id (0 before any failure).
    child_pid : int or None
        Current process (None while none runs).
    child_ready : bool
        The current process has built its object and waits for jobs.
    child_rss_bytes : int or None
        Its resident memory now [bytes] (``/proc/<pid>/statm``).
    child_peak_rss_bytes : int
        Largest resident memory seen in it during jobs [bytes].
    child_startup_s : float
        Start-up time of the current process, interpreter + imports + factory [s].
    busy : bool
        A job runs.
    pending : bool
        A job waits.

    """

    submitted: int
    completed: int
    succeeded: int
    failed: int
    coalesced: int
    superseded: int
    timeouts: int
    memory_failures: int
    crashes: int
    restarts: int
    last_failure_status: str
    last_failure_message: str
    last_failure_job_id: int
    child_pid: Optional[int]
    child_ready: bool
    child_rss_bytes: Optional[int]
    child_peak_rss_bytes: int
    child_startup_s: float
    busy: bool
    pending: bool


def rebuild_error(description: dict) -> BaseException:
    """
    Return the exception described by the process (see ``child.describe_error``).

    The class is rebuilt only if its module is already imported here (no import is
    triggered by what a process sends); its ``__init__`` is not called, its attributes are
    restored. Otherwise a :class:`PlanningProcessError` carries the status and message.
    """
    module = sys.modules.get(description.get('module', ''))
    cls = module
    for part in description.get('qualname', '').split('.'):
        cls = getattr(cls, part, None) if cls is not None else None
    if isinstance(cls, type) and issubclass(cls, BaseException):
        try:
            error = cls.__new__(cls, *description.get('args', ()))
            error.args = tuple(description.get('args', ()))
            error.__dict__.update(description.get('attributes', {}))
            return error
        except Exception:  # noqa: B902 - an odd exception class: fall back below
            pass
    return PlanningProcessError(
        f'{description.get("qualname", "?")}: {description.get("message", "")}',
        description.get('status', INTERNAL_ERROR))
