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
A supervised planning process: plans cannot crash, stall or bloat the process that asks.

:class:`PlanningService` keeps one child process (:mod:`giwc_planner.runtime.child`) holding
a stateful object built by a picklable factory, by default
``giwc_planner.planner.Planner(settings)``, so cone caches, CasADi problems and warm starts
survive between jobs. A job is a method name and picklable arguments called on that object.

Threads (pure Python, no ROS):

- the caller's: :meth:`PlanningService.submit` only swaps the waiting slot under a lock and
  returns (a few microseconds); arguments are pickled later, by the supervisor;
- the supervisor: starts the process (eagerly, at construction), sends one job at a time,
  enforces ``plan_timeout`` and ``rss_limit_bytes`` every ``poll_interval``, kills and
  replaces a process that failed, and never runs caller code;
- the delivery thread: calls ``on_result`` and ``on_coalesced`` in order, one at a time,
  with no lock of the service held, so a callback may publish, call ``submit`` or
  ``stats``; a slow callback delays later callbacks, never the supervision.

At most one job runs and at most one waits; a newer submission replaces the waiting one,
which goes to ``on_coalesced``. Every submitted job is reported exactly once (``on_result``
or ``on_coalesced``), unless :meth:`PlanningService.shutdown` drops it. A result whose job
was followed by a newer submission has ``superseded`` set;
:meth:`PlanningService.is_superseded` tells the same just before publishing. Settings go
through :meth:`PlanningService.set_settings` (applied in the process before its next job,
never coalesced, and used to build a replacement process); a replacement starts cold (no
warm start, empty cone cache).

The process is a fresh interpreter (``subprocess``: fork and exec at once in C, what
multiprocessing's 'spawn' does, so no rclpy/DDS thread state is forked and no descriptor is
inherited), not multiprocessing itself: 'spawn' re-imports the parent's ``__main__``, which
for the node's entry point imports rclpy in every child. The child runs in its own session
and ignores SIGINT, so Ctrl-C never kills a plan (the node stops the child); it has core
dumps off and dies with the supervisor thread (Linux). Its environment gets
``OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=MKL_NUM_THREADS=1`` unless set: BLAS threads add
64 MB or more of address space each and nothing to these small problems.

Costs (start-up of a process, overhead of a job, memory of a planning process, and the
measurements behind the memory defaults) are in ``benchmarks/README.md``.
"""

from dataclasses import dataclass
import logging
import math
import pickle
import queue
import sys
import threading
import time
from typing import Any, Callable, Dict, Mapping, Optional, Sequence, Tuple

from .process import (ChannelClosed, ChannelTimeout, child_environment, ChildProcess,
                      describe_exit, read_rss_bytes)
from .results import (COALESCED, CRASHED, INTERNAL_ERROR, JobResult, MEMORY, OK,
                      PlanningProcessError, ServiceStats, START_FAILED, TIMEOUT)
from .supervision import await_ready, execute, Limits, Outcome
from ..exceptions import ParameterError

#: Factory of the default object: ``giwc_planner.planner.Planner(*factory_args)``.
DEFAULT_FACTORY = ('giwc_planner.planner', 'Planner')
#: Whole-job wall-time limit [s]: above IPOPT's default ``max_wall_time`` (10 s) plus cones
#: and checks; the largest plans measured take 0.5 s.
DEFAULT_PLAN_TIMEOUT_S = 30.0
#: Address-space limit of the process (RLIMIT_AS) [bytes]: 2 GiB, 3x the most a planning
#: process took (0.63 GB at 584 steps, one BLAS thread; benchmarks/README.md). A tight
#: limit does not fail cleanly: with 250-560 MiB a 584-step plan ended in an OpenBLAS abort
#: ('crashed'), an IPOPT 'solver_error' or a stall until plan_timeout; 700 MiB passed.
DEFAULT_MEMORY_LIMIT_BYTES = 2 << 30
#: Resident memory limit, polled [bytes]: 1 GiB (6x the largest measured).
DEFAULT_RSS_LIMIT_BYTES = 1 << 30
#: Smallest memory limit accepted [bytes] (an interpreter alone needs ~20 MB).
MIN_MEMORY_LIMIT_BYTES = 64 << 20
#: Largest reply accepted [bytes]: 64 MiB (a plan is 50-150 kB pickled, 0.5 MB at 584 steps).
DEFAULT_MAX_RESULT_BYTES = 64 << 20
#: Environment defaults of the process (kept where the environment sets them already): the
#: problems are small, so BLAS threads only add address space and contention.
DEFAULT_CHILD_ENV = {'OPENBLAS_NUM_THREADS': '1', 'OMP_NUM_THREADS': '1',
                     'MKL_NUM_THREADS': '1'}
#: How often the idle supervisor checks that its process is alive [s].
IDLE_TICK_S = 0.1

_LOGGER = logging.getLogger(__name__)
_DELIVERY_STOP = object()


@dataclass
class _Job:
    job_id: int
    method: str
    args: tuple
    kwargs: dict
    key: Any
    context: Any
    submitted_at: float


def _check_limit(name: str, value: Optional[int]) -> Optional[int]:
    if value is None or value == 0:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < MIN_MEMORY_LIMIT_BYTES:
        raise ParameterError(f'{name} must be None, 0 (off) or an integer >= '
                             f'{MIN_MEMORY_LIMIT_BYTES} bytes, got {value!r}')
    return value


def _check_seconds(name: str, value: float, low: float = 0.0, high: float = math.inf,
                   closed: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value) \
            or not (low <= value if closed else low < value) or value > high:
        raise ParameterError(f'{name} must be a number in {"[" if closed else "("}{low}, '
                             f'{high}] s, got {value!r}')
    return float(value)


def _check_picklable(name: str, value: Any):
    try:
        pickle.dumps(value)
    except Exception as error:  # noqa: B902 - PicklingError, AttributeError, TypeError, ...
        raise ParameterError(f'{name} must be picklable: {error}') from error


class PlanningService:
    """
    Run jobs on a stateful object in a supervised child process, newest job first.

    Parameters
    ----------
    factory : tuple of str
        ``(module, qualified name)`` of a callable building the object in the process; the
        module must be importable there (the process gets ``sys_path`` and this process's
        ``sys.path``).
    factory_args, factory_kwargs : tuple, dict
        Its picklable arguments (for the default, ``(PlannerSettings,)``).
    on_result : callable, optional
        ``on_result(result: JobResult)`` for every job that ran, success or failure.
    on_coalesced : callable, optional
        ``on_coalesced(result: JobResult)`` (status ``'coalesced'``) for a job replaced
        before it ran.
    plan_timeout : float
        Wall-time limit of one job (configuration calls, cones, build, solve, check), from
        sending it to its reply [s]; past it the process gets SIGTERM, SIGKILL after
        ``kill_grace``, and the job is reported within ``poll_interval + kill_grace``.
    memory_limit_bytes : int or None
        RLIMIT_AS of the process [bytes] (address space: allocations beyond it raise
        MemoryError there, reported ``'memory'``); None or 0: the inherited hard limit.
    rss_limit_bytes : int or None
        Resident memory limit, checked every ``poll_interval`` during a job [bytes]; None
        or 0: not checked.
    startup_timeout : float
        Longest start-up of a process (interpreter, imports, factory) [s].
    kill_grace : float
        Time between SIGTERM and SIGKILL (and after closing the pipe of an idle process at
        shutdown) [s].
    poll_interval : float
        Period of the timeout, memory and shutdown checks during a job [s], at most 0.5.
    sys_path : sequence of str, optional
        Folders put first on the process's ``sys.path`` (for example a test helper's).
    child_env : mapping, optional
        Environment defaults of the process, used where ``os.environ`` lacks the name
        (default: one BLAS/OpenMP thread, see the module docstring).
    max_result_bytes : int
        Largest pickled reply accepted [bytes]; a larger one fails the job
        (``'internal_error'``) and replaces the process.
    name : str
        Prefix of the thread names.

    """

    def __init__(self, factory: Tuple[str, str] = DEFAULT_FACTORY,
                 factory_args: Sequence = (), factory_kwargs: Optional[Mapping] = None, *,
                 on_result: Optional[Callable[[JobResult], None]] = None,
                 on_coalesced: Optional[Callable[[JobResult], None]] = None,
                 plan_timeout: float = DEFAULT_PLAN_TIMEOUT_S,
                 memory_limit_bytes: Optional[int] = DEFAULT_MEMORY_LIMIT_BYTES,
                 rss_limit_bytes: Optional[int] = DEFAULT_RSS_LIMIT_BYTES,
                 startup_timeout: float = 60.0, kill_grace: float = 0.2,
                 poll_interval: float = 0.05, sys_path: Optional[Sequence[str]] = None,
                 child_env: Optional[Mapping[str, str]] = None,
                 max_result_bytes: int = DEFAULT_MAX_RESULT_BYTES,
                 name: str = 'giwc_planning'):
        if not (isinstance(factory, (tuple, list)) and len(factory) == 2
                and all(isinstance(part, str) and part for part in factory)):
            raise ParameterError(f'factory must be (module, qualified name), got {factory!r}')
        self._factory = tuple(factory)
        self._factory_call = (tuple(factory_args), dict(factory_kwargs or {}))
        _check_picklable('factory arguments', self._factory_call)
        self._on_result = on_result
        self._on_coalesced = on_coalesced
        self.plan_timeout = plan_timeout
        self.memory_limit_bytes = memory_limit_bytes
        self.rss_limit_bytes = rss_limit_bytes
        self._startup_timeout = _check_seconds('startup_timeout', startup_timeout)
        self._kill_grace = _check_seconds('kill_grace', kill_grace, 0.0, 5.0, closed=True)
        self._poll_interval = _check_seconds('poll_interval', poll_interval, 0.0, 0.5)
        self._sys_path = [str(path) for path in (sys_path or ())]
        self._child_env = dict(DEFAULT_CHILD_ENV if child_env is None else child_env)
        if isinstance(max_result_bytes, bool) or not isinstance(max_result_bytes, int) \
                or max_result_bytes < 1 << 16:
            raise ParameterError(f'max_result_bytes must be an integer >= 65536, got '
                                 f'{max_result_bytes!r}')
        self._max_result_bytes = max_result_bytes
        self._lock = threading.RLock()
        self._changed = threading.Condition(self._lock)
        self._pending: Optional[_Job] = None
        self._running: Optional[_Job] = None
        self._latest_id = 0
        self._latest_key = None
        self._stopping = False
        self._child: Optional[ChildProcess] = None
        self._start_error = ''
        self._started_children = 0
        self._configs: Dict[str, Tuple[int, tuple, dict]] = {}
        self._config_version = 0
        self._factory_version = 0
        self._outstanding = 0  # jobs submitted and not yet reported (or dropped)
        self._counts = dict.fromkeys(
            ('submitted', 'completed', 'succeeded', 'failed', 'coalesced', 'superseded',
             'timeouts', 'memory_failures', 'crashes'), 0)
        self._last_failure = ('', '', 0)
        self._deliveries: 'queue.SimpleQueue' = queue.SimpleQueue()
        self._delivery_thread = threading.Thread(target=self._deliver, daemon=True,
                                                 name=f'{name}_delivery')
        self._supervisor = threading.Thread(target=self._supervise, daemon=True,
                                            name=f'{name}_supervisor')
        self._delivery_thread.start()
        self._supervisor.start()

    @classmethod
    def for_planner(cls, settings=None, **options) -> 'PlanningService':
        """Return a service around ``giwc_planner.planner.Planner(settings)``."""
        return cls(DEFAULT_FACTORY, () if settings is None else (settings,), **options)

    def __enter__(self) -> 'PlanningService':
        """Return the service (``with PlanningService(...) as service:``)."""
        return self

    def __exit__(self, *exc_info):
        """Shut the service down."""
        self.shutdown()

    # ------------------------------------------------------------------ limits
    @property
    def plan_timeout(self) -> float:
        """Wall-time limit of one job [s]; a change applies from the next job."""
        return self._plan_timeout

    @plan_timeout.setter
    def plan_timeout(self, value: float):
        self._plan_timeout = _check_seconds('plan_timeout', value)

    @property
    def memory_limit_bytes(self) -> Optional[int]:
        """RLIMIT_AS of the process [bytes], None: off; applied before the next job."""
        return self._memory_limit

    @memory_limit_bytes.setter
    def memory_limit_bytes(self, value: Optional[int]):
        self._memory_limit = _check_limit('memory_limit_bytes', value)

    @property
    def rss_limit_bytes(self) -> Optional[int]:
        """Resident memory limit of the process during a job [bytes], None: off."""
        return self._rss_limit

    @rss_limit_bytes.setter
    def rss_limit_bytes(self, value: Optional[int]):
        self._rss_limit = _check_limit('rss_limit_bytes', value)

    # ------------------------------------------------------------------ caller API
    def submit(self, method: str, args: Sequence = (), kwargs: Optional[Mapping] = None,
               key: Any = None, context: Any = None) -> int:
        """
        Queue ``object.method(*args, **kwargs)``, replacing a job still waiting.

        Never blocks: the arguments are pickled when the job is sent, so do not mutate them
        afterwards. ``key`` and ``context`` come back in the :class:`JobResult`;
        ``context`` stays in this process.

        Returns
        -------
        int
            The job id (increasing).

        Raises
        ------
        ValueError
            ``method`` is not a public method name.
        RuntimeError
            After :meth:`shutdown`.

        """
        if not isinstance(method, str) or not method.isidentifier() or method.startswith('_'):
            raise ValueError(f'method must be a public method name, got {method!r}')
        now = time.monotonic()
        with self._lock:
            if self._stopping:
                raise RuntimeError('the planning service is shut down')
            self._latest_id += 1
            job = _Job(self._latest_id, method, tuple(args), dict(kwargs or {}), key, context,
                       now)
            replaced, self._pending = self._pending, job
            self._latest_key = key
            self._counts['submitted'] += 1
            self._outstanding += 1
            if replaced is not None:
                self._counts['coalesced'] += 1
            self._changed.notify_all()
        if replaced is not None:
            self._deliveries.put((self._on_coalesced, JobResult(
                replaced.job_id, replaced.key, replaced.context, replaced.method, COALESCED,
                message=f'replaced by job {job.job_id} before it ran', superseded=True)))
        return job.job_id

    def submit_plan(self, sequence, start=None, start_velocity=None, key: Any = None,
                    context: Any = None) -> int:
        """Queue ``Planner.plan(sequence, start=start, start_velocity=start_velocity)``."""
        return self.submit('plan', (sequence,), {'start': start,
                                                 'start_velocity': start_velocity},
                           key=key, context=context)

    def reconfigure(self, method: str, args: Sequence = (), kwargs: Optional[Mapping] = None,
                    factory_args: Optional[Sequence] = None,
                    factory_kwargs: Optional[Mapping] = None):
        """
        Call ``object.method(*args, **kwargs)`` in the process before its next job.

        Not a job: it is never coalesced; a newer call of the same method replaces one not
        yet applied. With ``factory_args`` (or ``factory_kwargs``), a process started later
        is built with them and counts as having every call up to this one applied.
        """
        if not isinstance(method, str) or not method.isidentifier() or method.startswith('_'):
            raise ValueError(f'method must be a public method name, got {method!r}')
        call = (tuple(args), dict(kwargs or {}))
        _check_picklable(f'{method} arguments', call)
        factory_call = None
        if factory_args is not None or factory_kwargs is not None:
            factory_call = (tuple(factory_args or ()), dict(factory_kwargs or {}))
            _check_picklable('factory arguments', factory_call)
        with self._lock:
            self._config_version += 1
            self._configs[method] = (self._config_version,) + call
            if factory_call is not None:
                self._factory_call = factory_call
                self._factory_version = self._config_version

    def set_settings(self, settings):
        """Use ``settings`` from the next job on (``Planner.set_settings``; restarts too)."""
        self.reconfigure('set_settings', (settings,), factory_args=(settings,))

    @property
    def latest_job_id(self) -> int:
        """Return the id of the newest job submitted (0 before any)."""
        return self._latest_id

    @property
    def latest_key(self) -> Any:
        """Return the key of the newest job submitted (None before any)."""
        return self._latest_key

    def is_superseded(self, job_id: int) -> bool:
        """Return True if a job newer than ``job_id`` was submitted."""
        return self._latest_id > job_id

    def wait_ready(self, timeout: float) -> bool:
        """Wait until a process has built its object [s]; return True if one has."""
        with self._changed:
            return self._changed.wait_for(
                lambda: self._stopping or (self._child is not None and self._child.ready),
                timeout) and not self._stopping

    def ready_process(self) -> Optional[Tuple[int, float]]:
        """
        Return (pid, start-up time [s]) of the current process once ready, else None.

        Reads no ``/proc`` file (unlike :meth:`stats`): cheap enough for a 10 Hz timer.
        """
        with self._lock:
            child = self._child
            if child is None or not child.ready:
                return None
            return child.pid, child.startup_s

    def wait_idle(self, timeout: float) -> bool:
        """Wait until every submitted job has been reported [s]; return True if so."""
        with self._changed:
            self._changed.wait_for(lambda: self._outstanding == 0 or self._stopping, timeout)
            return self._outstanding == 0

    def stats(self) -> ServiceStats:
        """Return the counters and the process's state (reads ``/proc``, no waiting)."""
        with self._lock:
            child = self._child
            counts = dict(self._counts)
            status, message, job_id = self._last_failure
            busy, pending = self._running is not None, self._pending is not None
            restarts = max(self._started_children - 1, 0)
        pid = child.pid if child is not None else None
        return ServiceStats(
            restarts=restarts, last_failure_status=status, last_failure_message=message,
            last_failure_job_id=job_id, child_pid=pid,
            child_ready=child is not None and child.ready,
            child_rss_bytes=read_rss_bytes(pid) if pid is not None else None,
            child_peak_rss_bytes=child.peak_rss_bytes if child is not None else 0,
            child_startup_s=child.startup_s if child is not None else float('nan'),
            busy=busy, pending=pending, **counts)

    def shutdown(self, timeout: float = 2.0) -> bool:
        """
        Stop the process and both threads within about ``timeout`` [s]; idempotent.

        The running job (its process is killed) and the waiting one are dropped without a
        callback; no callback starts after this call. Safe from any thread, a callback
        included, and after a KeyboardInterrupt.

        Returns
        -------
        bool
            True if the process is reaped and the threads ended.

        """
        deadline = time.monotonic() + max(timeout, 0.0)
        locked = self._lock.acquire(timeout=min(0.5, max(timeout, 0.0)))
        try:
            self._stopping = True
            if locked:
                if self._pending is not None:
                    self._pending = None
                    self._outstanding -= 1
                self._changed.notify_all()
        finally:
            if locked:
                self._lock.release()
        current = threading.current_thread()
        if current is not self._supervisor:
            self._supervisor.join(max(deadline - time.monotonic(), 0.0))
        child = self._child
        if self._supervisor.is_alive() and child is not None:
            child.stop(0.0)  # the supervisor is stuck: kill and reap here
        self._deliveries.put(_DELIVERY_STOP)
        if current is not self._delivery_thread:
            self._delivery_thread.join(max(deadline - time.monotonic(), 0.0))
        child = self._child
        return (not self._supervisor.is_alive()
                and (current is self._delivery_thread or not self._delivery_thread.is_alive())
                and (child is None or child.returncode() is not None))

    # ------------------------------------------------------------------ delivery thread
    def _deliver(self):
        while True:
            item = self._deliveries.get()
            if item is _DELIVERY_STOP:
                return
            callback, result = item
            if callback is not None and not self._stopping:
                try:
                    callback(result)
                except Exception:  # noqa: B902 - a callback bug must not end the delivery
                    _LOGGER.exception('planning service callback failed on job %d',
                                      result.job_id)
            with self._changed:
                self._outstanding -= 1
                self._changed.notify_all()

    # ------------------------------------------------------------------ supervisor thread
    def _limits(self) -> Limits:
        return Limits(self._plan_timeout, self._rss_limit, self._memory_limit,
                      self._startup_timeout, self._poll_interval, self._kill_grace,
                      self._max_result_bytes)

    def _is_stopping(self) -> bool:
        return self._stopping

    def _supervise(self):
        try:
            self._start_child()
            while True:
                job = self._next_job()
                if job is None:
                    return
                self._run(job)
        except BaseException:  # noqa: B902 - never expected: logged, and the service stops
            _LOGGER.exception('planning service supervisor failed')
            self._stopping = True
        finally:
            with self._lock:
                child, self._child = self._child, None
            if child is not None:
                child.stop(self._kill_grace, polite=child.ready)
            with self._changed:
                self._changed.notify_all()

    def _start_child(self):
        """Start a process and send its spec; ``self._child`` is None if that failed."""
        with self._lock:
            spec = {'sys_path': self._sys_path + [p for p in sys.path
                                                  if p not in self._sys_path],
                    'factory': self._factory, 'args': self._factory_call[0],
                    'kwargs': self._factory_call[1], 'memory_limit_bytes': self._memory_limit}
            applied = {method: version for method, (version, _, _) in self._configs.items()
                       if version <= self._factory_version}
        child = None
        try:
            child = ChildProcess(spec, child_environment(self._child_env))
            child.applied = applied
            child.send_spec(time.monotonic() + self._startup_timeout)
        except (OSError, ValueError, ChannelClosed, ChannelTimeout) as error:
            self._start_error = f'cannot start a planning process: {error}'
            _LOGGER.error(self._start_error)
            if child is not None:
                child.stop(0.0)
            child = None
        with self._lock:
            self._child = child
            self._started_children += child is not None

    def _next_job(self) -> Optional[_Job]:
        """Wait for a job and a ready process; report a failed start-up to the job."""
        while True:
            with self._changed:
                child = self._child
                if self._pending is None and not self._stopping \
                        and (child is None or child.ready):
                    self._changed.wait(IDLE_TICK_S)
                if self._stopping:
                    return None
                has_job = self._pending is not None
            if child is not None and child.ready and child.returncode() is not None:
                code = child.stop(self._kill_grace)  # died while idle: replace it now
                _LOGGER.warning('idle planning process %d ended (%s); starting another',
                                child.pid, describe_exit(code))
                self._start_child()
            elif child is None and has_job:
                self._start_child()
            child = self._child
            failure = None
            if child is None:
                if not has_job:
                    continue  # a failed start is retried when a job comes
                failure = Outcome(START_FAILED, self._start_error)
            elif not child.ready:
                failure = await_ready(child, self._limits(), self._is_stopping)
                with self._changed:
                    if failure is not None:
                        self._child = None
                    self._changed.notify_all()  # wait_ready
                if failure is None and not child.ready:
                    continue  # shutting down
            with self._lock:
                job, self._pending = self._pending, None
                self._running = job
            if job is None:
                if failure is not None:
                    _LOGGER.error('planning process start-up failed: %s', failure.message)
                continue
            if failure is None:
                return job
            self._report(job, failure, time.monotonic(), None)

    def _run(self, job: _Job):
        """Send ``job`` to the ready process, supervise it, report the outcome."""
        child = self._child
        with self._lock:
            configs = sorted((version, method, args, kwargs)
                             for method, (version, args, kwargs) in self._configs.items()
                             if child.applied.get(method, 0) < version)
            limits = self._limits()
        sent_at = time.monotonic()
        try:
            payload = pickle.dumps(
                ('job', job.job_id, job.method, job.args, job.kwargs,
                 [(method, args, kwargs) for _, method, args, kwargs in configs],
                 limits.memory_limit_bytes), protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as error:  # noqa: B902 - whatever pickling raises
            self._report(job, Outcome(INTERNAL_ERROR, f'job arguments not picklable: {error}',
                                      error=error), sent_at, child.pid)
            return
        outcome = execute(child, job.method, payload, limits, self._is_stopping)
        del payload
        if outcome.restart:
            with self._lock:
                self._child = None
        else:  # every configuration call succeeded
            child.applied.update((method, version) for version, method, _, _ in configs)
        if outcome.dropped:
            with self._changed:
                self._running = None
                self._outstanding -= 1
                self._changed.notify_all()
            return
        self._report(job, outcome, sent_at, child.pid)

    def _report(self, job: _Job, outcome: Outcome, sent_at: float, pid: Optional[int]):
        """Count the outcome, start a replacement process if needed, queue the result."""
        finished = time.monotonic()
        status, error = outcome.status, outcome.error
        if error is None and status != OK:
            error = PlanningProcessError(outcome.message, status, outcome.exit_code)
        with self._lock:
            superseded = self._latest_id > job.job_id
            counts = self._counts
            counts['completed'] += 1
            counts['succeeded' if status == OK else 'failed'] += 1
            counts['superseded'] += superseded
            counts['timeouts'] += status == TIMEOUT
            counts['memory_failures'] += status == MEMORY
            counts['crashes'] += status == CRASHED
            if status != OK:
                self._last_failure = (status, outcome.message, job.job_id)
            self._running = None
        result = JobResult(
            job.job_id, job.key, job.context, job.method, status, value=outcome.value,
            message=outcome.message, error=error, traceback=outcome.traceback,
            superseded=superseded, restarted=outcome.restart, exit_code=outcome.exit_code,
            child_pid=pid, queue_time_s=max(sent_at - job.submitted_at, 0.0),
            run_time_s=max(finished - sent_at, 0.0), child_time_s=outcome.child_time_s)
        if outcome.restart and status != START_FAILED and not self._stopping:
            self._start_child()  # first (a few ms), so the callback sees the new process
        self._deliveries.put((self._on_result, result))
