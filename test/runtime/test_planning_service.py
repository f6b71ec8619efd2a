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
The planning service with real child processes and a fault-injecting test object.

The object is ``runtime_targets.Target`` (this folder, passed to the child as ``sys_path``);
nothing of the process machinery is mocked.
"""

import os
from pathlib import Path
import signal
import statistics
import subprocess
import sys
import time

from giwc_planner.exceptions import InfeasibleStanceError, ParameterError
from giwc_planner.runtime import PlanningProcessError, PlanningService
import pytest
from service_harness import (child_pids, Collector, HERE, is_reaped, is_running,
                             make_target_service, TARGET)


@pytest.fixture
def collector():
    """Return a fresh result collector."""
    return Collector()


@pytest.fixture
def services():
    """Yield a list to put services in; shut every one down afterwards."""
    started = []
    yield started
    for service in started:
        assert service.shutdown(5.0)


def _service(services, collector, **options) -> PlanningService:
    service = make_target_service(collector, **options)
    services.append(service)
    assert service.wait_ready(10.0)
    return service


def test_state_survives_between_jobs(services, collector):
    """Jobs run on one object in one process: its state carries over."""
    service = _service(services, collector)
    values = [collector.wait(service.submit('echo', (k,))).value for k in range(3)]
    assert [value for value, _, _ in values] == [0, 1, 2]
    assert [calls for _, calls, _ in values] == [1, 2, 3]
    stats = service.stats()
    assert {pid for _, _, pid in values} == {stats.child_pid} and stats.child_pid != os.getpid()
    assert stats.child_ready and 1 << 20 < stats.child_rss_bytes < 1 << 30
    assert (stats.completed, stats.succeeded, stats.restarts, stats.busy) == (3, 3, 0, False)


def test_start_up_objects_are_frozen(services, collector):
    """What the process built before its first job is out of the collector's reach."""
    service = _service(services, collector)
    frozen = collector.wait(service.submit('frozen_objects', ())).value
    assert frozen > 1000  # the modules, the target and what it imported


def test_newest_job_wins_and_superseded_is_flagged(services, collector):
    """A waiting job is replaced by a newer one (coalesced); an older result is superseded."""
    service = _service(services, collector)
    first = service.submit('echo', ('first', 0.4), key='a')
    time.sleep(0.1)  # first is running
    waiting = [service.submit('echo', (name,), key=name) for name in ('b', 'c', 'd')]
    last = collector.wait(waiting[-1])
    running = collector.wait(first)
    assert running.ok and running.superseded and running.key == 'a'
    assert last.ok and not last.superseded and last.value[0] == 'd'
    assert [r.job_id for r in collector.coalesced] == waiting[:2]
    assert all(r.status == 'coalesced' and r.superseded for r in collector.coalesced)
    assert collector.order == [first, waiting[-1]]
    assert service.is_superseded(first) and not service.is_superseded(waiting[-1])
    assert service.wait_idle(2.0)
    stats = service.stats()
    assert (stats.submitted, stats.completed, stats.coalesced, stats.superseded) == (4, 2, 2, 1)


def test_callback_may_submit(services, collector):
    """on_result runs without the service's locks: it can submit the next job."""
    results = []

    def on_result(result):
        results.append(result)
        if len(results) == 1:
            service.submit('echo', ('from callback',))

    service = PlanningService(TARGET, sys_path=[HERE], on_result=on_result)
    services.append(service)
    service.submit('echo', ('first',))
    assert service.wait_idle(10.0)
    assert [r.value[0] for r in results] == ['first', 'from callback']


def test_timeout_kills_the_job_and_the_next_succeeds(services, collector):
    """A job past plan_timeout is reported 'timeout' within plan_timeout + 1 s, then served."""
    service = _service(services, collector, plan_timeout=0.5)
    old_pid = service.stats().child_pid
    begin = time.monotonic()
    result = collector.wait(service.submit('sleep', (30.0,)))
    elapsed = time.monotonic() - begin
    assert result.status == 'timeout' and result.restarted
    assert isinstance(result.error, PlanningProcessError) and result.error.status == 'timeout'
    assert 0.5 <= elapsed <= 1.5, elapsed
    assert is_reaped(old_pid)
    after = collector.wait(service.submit('echo', ('next',)))
    assert after.ok and after.child_pid != old_pid
    assert after.value[1] == 1  # a fresh object
    stats = service.stats()
    assert (stats.timeouts, stats.restarts, stats.last_failure_status) == (1, 1, 'timeout')


def test_timeout_escalates_to_sigkill(services, collector):
    """A job that ignores SIGTERM is killed with SIGKILL, still within plan_timeout + 1 s."""
    service = _service(services, collector, plan_timeout=0.3, kill_grace=0.2)
    begin = time.monotonic()
    result = collector.wait(service.submit('sleep_ignoring_sigterm', (30.0,)))
    assert time.monotonic() - begin <= 1.3
    assert result.status == 'timeout' and result.exit_code == -signal.SIGKILL
    assert collector.wait(service.submit('echo', (1,))).ok


@pytest.mark.parametrize('method, args, exit_code', [
    ('exit_now', (7,), 7),
    ('segfault', (), -signal.SIGSEGV),
    ('sleep', (30.0,), -signal.SIGKILL),  # killed from outside (kill -9) below
])
def test_dead_process_is_reported_crashed_and_replaced(services, collector, method, args,
                                                       exit_code):
    """A process that dies during a job is 'crashed' with its exit status; a new one serves."""
    service = _service(services, collector)
    old_pid = service.stats().child_pid
    job = service.submit(method, args)
    if method == 'sleep':
        time.sleep(0.2)
        os.kill(old_pid, signal.SIGKILL)
    result = collector.wait(job)
    assert result.status == 'crashed' and result.exit_code == exit_code
    assert str(abs(exit_code)) in result.message and result.restarted
    assert is_reaped(old_pid)
    after = collector.wait(service.submit('echo', ('next',)))
    assert after.ok and after.child_pid not in (None, old_pid)
    assert service.stats().crashes == 1


def test_allocation_beyond_the_address_limit_is_memory(services, collector):
    """A MemoryError under RLIMIT_AS is reported 'memory' and the process is replaced."""
    service = _service(services, collector, memory_limit_bytes=256 << 20)
    old_pid = service.stats().child_pid
    result = collector.wait(service.submit('allocate', (1 << 30,)))
    assert result.status == 'memory' and result.restarted and 'MemoryError' in result.message
    assert isinstance(result.error, MemoryError)
    after = collector.wait(service.submit('allocate', (16 << 20,)))
    assert after.ok and after.value == 16 << 20 and after.child_pid != old_pid
    assert service.stats().memory_failures == 1


def test_resident_memory_beyond_the_limit_is_memory(services, collector):
    """A job whose resident memory passes rss_limit_bytes is killed and reported 'memory'."""
    service = _service(services, collector, memory_limit_bytes=None, rss_limit_bytes=96 << 20)
    begin = time.monotonic()
    result = collector.wait(service.submit('grow', (256 << 20, 5.0)))
    assert result.status == 'memory' and 'rss_limit_bytes' in result.message
    assert time.monotonic() - begin < 2.0
    assert collector.wait(service.submit('echo', (1,))).ok


def test_large_frames_pass_and_oversized_replies_fail(services, collector):
    """Frames larger than a pipe buffer go both ways; a reply over max_result_bytes fails."""
    service = _service(services, collector, max_result_bytes=4 << 20)
    payload = b'x' * (3 << 20)
    result = collector.wait(service.submit('echo', (payload,)))
    assert result.ok and result.value[0] == payload
    pid = result.child_pid
    too_large = collector.wait(service.submit('echo', (payload + payload,)))
    assert too_large.status == 'internal_error' and 'too large' in too_large.message
    assert too_large.restarted and is_reaped(pid)
    assert collector.wait(service.submit('echo', (1,))).ok


def test_an_idle_process_that_dies_is_replaced(services, collector):
    """An idle process killed with SIGKILL is replaced at once; no job fails."""
    service = _service(services, collector)
    pid = service.stats().child_pid
    ready_pid, startup_s = service.ready_process()
    assert ready_pid == pid and 0.0 < startup_s < 10.0
    os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 5.0
    while service.stats().child_pid in (None, pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert service.wait_ready(5.0)
    stats = service.stats()
    assert stats.child_pid != pid and stats.restarts == 1 and stats.failed == 0
    assert service.ready_process()[0] == stats.child_pid
    assert is_reaped(pid)
    assert collector.wait(service.submit('echo', (1,))).ok


@pytest.mark.parametrize('options', [
    {'plan_timeout': 0.0}, {'plan_timeout': float('nan')}, {'memory_limit_bytes': 1 << 20},
    {'rss_limit_bytes': -1}, {'poll_interval': 2.0}, {'factory': ('only_module',)},
    {'factory_args': (lambda: None,)},
])
def test_bad_options_are_rejected_at_construction(options):
    """Out-of-range limits, a malformed factory or unpicklable arguments raise at once."""
    factory = options.pop('factory', TARGET)
    with pytest.raises(ParameterError):
        PlanningService(factory, sys_path=[HERE], **options)


def test_errors_come_back_without_a_restart(services, collector):
    """Library errors keep their status word and attributes, others are 'internal_error'."""
    service = _service(services, collector)
    pid = service.stats().child_pid
    library = collector.wait(service.submit('fail_library', ('stance 3 cannot stand',)))
    assert library.status == 'static_infeasible' and not library.restarted
    assert isinstance(library.error, InfeasibleStanceError)
    assert library.error.stance_index == 3 and library.message == 'stance 3 cannot stand'
    internal = collector.wait(service.submit('fail_internal', ('bad value',)))
    assert internal.status == 'internal_error' and internal.message == 'bad value'
    assert isinstance(internal.error, ValueError) and 'fail_internal' in internal.traceback
    unpicklable = collector.wait(service.submit('unpicklable'))
    assert unpicklable.status == 'internal_error' and 'not picklable' in unpicklable.message
    assert collector.wait(service.submit('pid')).value == pid
    assert service.stats().restarts == 0


def test_settings_apply_in_the_process_and_survive_a_restart(services, collector):
    """set_settings reaches the running object and the one built after a crash."""
    service = _service(services, collector, factory_args=('initial',))
    pid = service.stats().child_pid
    service.set_settings('changed')
    assert collector.wait(service.submit('get_settings')).value == ('changed', pid)
    collector.wait(service.submit('exit_now', (1,)))
    settings, new_pid = collector.wait(service.submit('get_settings')).value
    assert (settings, new_pid != pid) == ('changed', True)
    service.reconfigure('set_settings', ('not in the factory',))  # applied after each start
    collector.wait(service.submit('segfault'))
    assert collector.wait(service.submit('get_settings')).value[0] == 'not in the factory'


def test_a_failed_start_is_reported_and_recovers(services, collector):
    """A factory that raises fails the job 'start_failed'; fixed settings start a process."""
    service = make_target_service(collector, factory_args=('refuse',))
    services.append(service)
    result = collector.wait(service.submit('echo', (1,)))
    assert result.status == 'start_failed' and 'refusing to start' in result.message
    assert isinstance(result.error, ValueError)
    service.set_settings('accepted')
    assert collector.wait(service.submit('get_settings')).value[0] == 'accepted'


def test_sigint_does_not_reach_the_plan(services, collector):
    """The process is outside the terminal's process group and ignores SIGINT: jobs finish."""
    service = _service(services, collector)
    pid = service.stats().child_pid
    assert os.getpgid(pid) != os.getpgid(0)
    job = service.submit('echo', ('survives', 0.4))
    time.sleep(0.1)
    os.kill(pid, signal.SIGINT)
    assert collector.wait(job).ok and collector.wait(job).child_pid == pid


def test_submit_never_blocks_while_a_job_runs(services, collector):
    """
    submit() takes well under 1 ms (median) during a 1 s job, and never waits for the job.

    The worst call is bounded at 100 ms, ten times below the job it must not wait for: a
    bound of a few ms failed when the two cores had three busy processes (one time slice).
    """
    service = _service(services, collector)
    service.submit('sleep', (1.0,))
    time.sleep(0.05)
    latencies = []
    for k in range(300):
        begin = time.perf_counter()
        service.submit('echo', (k,))
        latencies.append(time.perf_counter() - begin)
    median, worst = statistics.median(latencies), max(latencies)
    print(f'submit latency: median {median * 1e6:.1f} us, max {worst * 1e6:.1f} us')
    assert median < 1e-4 and worst < 0.1, (median, worst)
    assert service.wait_idle(5.0)
    assert service.stats().coalesced == 299


def test_shutdown_leaves_no_process(collector):
    """shutdown() during a job ends it in bounded time, reaps the process, and is idempotent."""
    service = make_target_service(collector)
    assert service.wait_ready(10.0)
    pid = service.stats().child_pid
    job = service.submit('sleep', (30.0,))
    time.sleep(0.1)  # running
    service.submit('echo', ('waiting',))
    begin = time.monotonic()
    assert service.shutdown(2.0)
    assert time.monotonic() - begin < 1.0
    assert is_reaped(pid)
    assert service.shutdown(1.0)
    with pytest.raises(RuntimeError):
        service.submit('echo', (1,))
    time.sleep(0.1)
    assert not collector.results and not collector.coalesced  # both dropped, no callback
    assert job == 1
    assert pid not in child_pids()


PARENT_SCRIPT = """
import time
from giwc_planner.runtime import PlanningService
service = PlanningService({factory!r}, sys_path=[{folder!r}])
assert service.wait_ready(10.0)
service.submit('sleep', (30.0,))
time.sleep(0.2)
print(service.stats().child_pid, flush=True)
time.sleep(30.0)
"""


def test_process_dies_with_its_parent():
    """A planning process whose parent is killed with SIGKILL mid-job ends within 1 s."""
    parent = subprocess.Popen(
        [sys.executable, '-c', PARENT_SCRIPT.format(factory=TARGET, folder=HERE)],
        stdout=subprocess.PIPE, text=True)
    try:
        pid = int(parent.stdout.readline())
        assert is_running(pid)
    finally:
        parent.kill()
        parent.wait()
        parent.stdout.close()
    deadline = time.monotonic() + 1.0
    while is_running(pid) and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not is_running(pid)


def test_no_process_outlives_the_tests():
    """After the tests above, this process has no child process left, zombie or alive."""
    deadline = time.monotonic() + 2.0
    while child_pids() and time.monotonic() < deadline:
        time.sleep(0.05)
    left = {pid: Path(f'/proc/{pid}/cmdline').read_bytes().replace(b'\0', b' ')[:200]
            for pid in child_pids()}
    assert left == {}
