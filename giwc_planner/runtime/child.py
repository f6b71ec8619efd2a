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
The planning process: builds one stateful object and runs the jobs the supervisor sends.

:class:`giwc_planner.runtime.service.PlanningService` starts this file as a script in a
fresh interpreter (``python child.py JOB_FD RESULT_FD``: a fork immediately followed by an
exec, as multiprocessing's 'spawn' does, but without re-importing the parent's ``__main__``,
which for the node would import rclpy). It imports nothing beyond the standard library until
the factory is built, so a test object starts in ~30 ms. The parent imports this module only
for the framing helpers and the message kinds.

Protocol (one frame = 8-byte big-endian length + a pickle; one request, one reply):

- parent -> child, first frame: ``{'sys_path', 'factory', 'args', 'kwargs',
  'memory_limit_bytes'}``; child -> parent: ``('ready', info)`` or ``('start_failed', error)``
  (then the child exits with status 3).
- parent -> child: ``('job', job_id, method, args, kwargs, configs, memory_limit_bytes)``
  where ``configs`` are ``(method, args, kwargs)`` calls applied first (settings changes);
  child -> parent: ``('ok', job_id, value, child_time_s)`` or ``('error', job_id, error,
  child_time_s)``; ``error['restart']`` asks the parent to replace the process (after a
  MemoryError or a failed configuration call).
- End of file on the job pipe (the parent closed it or died) ends the process with status 0.

Signals: the process runs in its own session (a Ctrl-C on the terminal does not reach it)
and ignores SIGINT (the parent stops it; a Ctrl-C must not kill a plan before the node has
finished its bags), core dumps are off, and on Linux the process gets SIGKILL when the
supervisor thread that started it ends (``PR_SET_PDEATHSIG``).
"""

import gc
import os
import signal
import struct
import sys

#: Frame header: payload length [bytes], unsigned 64-bit big-endian.
HEADER = struct.Struct('!Q')
#: Exit status of a process whose factory raised.
EXIT_START_FAILED = 3
#: ``prctl`` option number of ``PR_SET_PDEATHSIG`` (linux/prctl.h).
_PR_SET_PDEATHSIG = 1


def write_frame(fd: int, payload: bytes):
    """Write one frame to a blocking file descriptor."""
    data = memoryview(HEADER.pack(len(payload)) + payload)
    while data:
        data = data[os.write(fd, data):]


def read_exactly(fd: int, size: int) -> bytes:
    """Read ``size`` bytes from a blocking descriptor; raise EOFError at end of file."""
    chunks = []
    while size > 0:
        chunk = os.read(fd, min(size, 1 << 20))
        if not chunk:
            raise EOFError('pipe closed')
        chunks.append(chunk)
        size -= len(chunk)
    return b''.join(chunks)


def read_frame(fd: int) -> bytes:
    """Read one frame from a blocking descriptor; raise EOFError at end of file."""
    (size,) = HEADER.unpack(read_exactly(fd, HEADER.size))
    return read_exactly(fd, size)


def describe_error(error: BaseException) -> dict:
    """
    Return what the parent needs to report an exception and rebuild it.

    Returns
    -------
    dict
        ``status`` (``'memory'`` for MemoryError, the library's word for a
        ``GiwcPlannerError``, else ``'internal_error'``), ``message``, ``module`` and
        ``qualname`` of its class, ``args``, ``attributes`` (the picklable ones of its
        ``__dict__``), ``traceback`` (text) and ``restart``.

    """
    import pickle
    import traceback
    status, restart = 'internal_error', False
    if isinstance(error, MemoryError):
        status, restart = 'memory', True
    else:
        # A GiwcPlannerError can only exist if its module was imported: no import here.
        exceptions = sys.modules.get('giwc_planner.exceptions')
        if exceptions is not None and isinstance(error, exceptions.GiwcPlannerError):
            status = exceptions.failure_status(error)
    attributes = {}
    for name, value in vars(error).items():
        try:
            pickle.dumps(value)
        except Exception:  # noqa: B902 - any pickling failure just leaves the attribute out
            continue
        attributes[name] = value
    try:
        args = tuple(error.args)
        pickle.dumps(args)
    except Exception:  # noqa: B902
        args = (str(error),)
    message = str(error) or type(error).__name__
    return {'status': status, 'message': message, 'module': type(error).__module__,
            'qualname': type(error).__qualname__, 'args': args, 'attributes': attributes,
            'traceback': ''.join(traceback.format_exception(error)), 'restart': restart}


def _set_memory_limit(limit_bytes):
    """Set the soft RLIMIT_AS [bytes] (None: the hard limit); the hard limit is kept."""
    import resource
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    wanted = hard if limit_bytes is None else int(limit_bytes)
    if hard != resource.RLIM_INFINITY:
        wanted = min(wanted, hard)
    if wanted != soft:
        resource.setrlimit(resource.RLIMIT_AS, (wanted, hard))


def _prepare_process():
    """Ignore SIGINT, disable core dumps, die with the supervisor thread (Linux)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import faulthandler
    import resource
    faulthandler.enable()  # a segfault prints the Python stack to stderr
    _, hard = resource.getrlimit(resource.RLIMIT_CORE)
    resource.setrlimit(resource.RLIMIT_CORE, (0, hard))
    if sys.platform.startswith('linux'):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass  # end of file on the job pipe still ends an idle process


def _build(spec: dict):
    import importlib
    module_name, qualname = spec['factory']
    factory = importlib.import_module(module_name)
    for part in qualname.split('.'):
        factory = getattr(factory, part)
    return factory(*spec['args'], **spec['kwargs'])


def _error_frame(job_id, error: BaseException, child_time_s: float, prefix: str = '',
                 restart: bool = False) -> bytes:
    import pickle
    description = describe_error(error)
    description['message'] = prefix + description['message']
    description['restart'] = description['restart'] or restart
    return pickle.dumps(('error', job_id, description, child_time_s),
                        protocol=pickle.HIGHEST_PROTOCOL)


def run_job(target, message: tuple) -> bytes:
    """Apply the job's configuration calls, call its method; return the reply frame."""
    import pickle
    import time
    _, job_id, method, args, kwargs, configs, memory_limit = message
    begin = time.perf_counter()
    try:
        _set_memory_limit(memory_limit)
        for config_method, config_args, config_kwargs in configs:
            try:
                getattr(target, config_method)(*config_args, **config_kwargs)
            except BaseException as error:  # noqa: B902 - report everything, keep serving
                # The object may be half reconfigured: the parent replaces the process.
                return _error_frame(job_id, error, time.perf_counter() - begin,
                                    f'{config_method} failed: ', restart=True)
        value = getattr(target, method)(*args, **kwargs)
    except BaseException as error:  # noqa: B902 - SystemExit included: the process serves on
        return _error_frame(job_id, error, time.perf_counter() - begin)
    elapsed = time.perf_counter() - begin
    try:
        return pickle.dumps(('ok', job_id, value, elapsed), protocol=pickle.HIGHEST_PROTOCOL)
    except BaseException as error:  # noqa: B902 - MemoryError, PicklingError, any __reduce__
        return _error_frame(job_id, error, elapsed, 'result not picklable: ')


def serve(job_fd: int, result_fd: int) -> int:
    """Build the object from the first frame, then answer jobs until end of file."""
    import pickle
    import time
    begin = time.perf_counter()
    try:
        spec = pickle.loads(read_frame(job_fd))
    except EOFError:
        return 0
    sys.path[:] = list(spec['sys_path'])
    try:
        _set_memory_limit(spec['memory_limit_bytes'])
        target = _build(spec)
    except BaseException as error:  # noqa: B902 - a failed start is reported, not raised
        write_frame(result_fd, pickle.dumps(('start_failed', describe_error(error))))
        return EXIT_START_FAILED
    # What start-up built (modules, the planner, its caches) lives as long as the process:
    # out of the collector's reach, a full collection during a re-plan scans only what
    # came after (13-18 ms -> about 0 for the start-up objects alone).
    gc.freeze()
    # CLOCK_MONOTONIC is system-wide: the parent subtracts its own start time from it.
    info = {'pid': os.getpid(), 'build_s': time.perf_counter() - begin,
            'ready_at': time.monotonic()}
    write_frame(result_fd, pickle.dumps(('ready', info)))
    while True:
        try:
            message = pickle.loads(read_frame(job_fd))
        except EOFError:
            return 0
        write_frame(result_fd, run_job(target, message))
        del message


def main(argv=None) -> int:
    """Run the planning process on the descriptors named in ``argv`` (job, result)."""
    argv = sys.argv[1:] if argv is None else argv
    _prepare_process()
    return serve(int(argv[0]), int(argv[1]))


if __name__ == '__main__':
    # Started as a script: drop this file's folder from the path before anything is imported
    # from it (the parent's sys.path replaces the rest).
    if sys.path and os.path.abspath(sys.path[0]) == os.path.dirname(os.path.abspath(__file__)):
        del sys.path[0]
    sys.exit(main())
