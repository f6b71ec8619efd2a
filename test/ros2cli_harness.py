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
Helpers of the tests that use the real ``ros2`` command line on the colcon-built package.

:func:`find_ros2` finds the command: the venv's own (the wheels of ``shared/ros2cli``,
installed by ``scripts/setup_env.sh --test``), else one on ``PATH`` (ROS 2 from apt).
:func:`require_ros2` skips the calling test where there is none (fails instead with
``GIWC_REQUIRE_ROS2CLI=1``, as CI sets). :func:`colcon_build` builds the package into a
workspace. :class:`Ros2Cli` holds the environment of one test module (localhost discovery,
its domain id, logs in a temporary directory, the colcon install first on the ament prefix
path), runs short ``ros2`` commands with a bounded time and polls them until a predicate
holds (discovery takes seconds on a loaded machine), and starts ``ros2 run`` and
``ros2 launch`` as :class:`Ros2Process`, which is always stopped. This module imports no
ROS package: the tests talk to ROS only through the command line.
"""

from dataclasses import dataclass
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import time
from typing import Callable, Dict, List, Optional, Sequence

import pytest

#: Repository root.
REPO_ROOT = Path(__file__).resolve().parents[1]
#: Name of the package under test.
PACKAGE = 'giwc_planner'
#: Set to 1 to fail, not skip, the tests that need ``ros2`` where it is missing (CI).
REQUIRE_VARIABLE = 'GIWC_REQUIRE_ROS2CLI'
#: colcon of this environment (the installed scripts then use this interpreter).
COLCON = Path(sys.executable).parent / 'colcon'
#: Discovery of a node just started can take seconds on a loaded 2-core machine [s].
POLL_TIMEOUT_S = 45.0
#: Bound of one short ``ros2`` command [s].
CALL_TIMEOUT_S = 20.0
#: ``--spin-time`` of the commands with ``--no-daemon`` [s]. Each spins a fresh node this long
#: to see the graph, whether or not it found the target earlier (``ros2 param set`` twice),
#: then waits up to its own timeouts for the node (1 s) and its services (5 s); a command
#: that still missed it is run again by :meth:`Ros2Cli.run_until`, up to
#: :data:`POLL_TIMEOUT_S`.
SPIN_TIME = '0.5'


def find_ros2() -> Optional[Path]:
    """Return the ``ros2`` command: the venv's own, else one on ``PATH``, else None."""
    own = Path(sys.executable).parent / 'ros2'
    if own.is_file() and os.access(own, os.X_OK):
        return own
    found = shutil.which('ros2')
    return Path(found) if found else None


def require_ros2() -> Path:
    """
    Return the ``ros2`` command, or skip the test (fail it if ``GIWC_REQUIRE_ROS2CLI=1``).

    Returns
    -------
    Path
        The ``ros2`` executable.

    """
    ros2 = find_ros2()
    if ros2 is None:
        reason = ('ros2 command line not found: not in this venv (bash scripts/setup_env.sh '
                  '--test installs it from shared/ros2cli/wheels beside the repository, '
                  '/work/shared/ros2cli/wheels or $GIWC_ROS2CLI_WHEELS) nor on PATH (ROS 2 '
                  'from apt: source /opt/ros/jazzy/setup.bash)')
        if os.environ.get(REQUIRE_VARIABLE) == '1':
            pytest.fail(f'{reason}; {REQUIRE_VARIABLE}=1 requires it')
        pytest.skip(reason)
    return ros2


def colcon_build(base: Path) -> Path:
    """
    Copy the repository to ``base/src`` and ``colcon build`` it there.

    Parameters
    ----------
    base : Path
        An empty workspace directory.

    Returns
    -------
    Path
        The install directory (``base/install``; the package's prefix is
        ``base/install/giwc_planner``).

    """
    if not COLCON.exists():
        pytest.fail(f'colcon not found next to {sys.executable}: install requirements-test.txt')
    source = Path(base) / 'src' / PACKAGE
    # Not what tests of the other worker may be writing meanwhile (a file that goes
    # away during the copy fails it): Hypothesis's database, recordings, caches.
    shutil.copytree(REPO_ROOT, source, ignore=shutil.ignore_patterns(
        '.venv', '.git', 'build', 'install', 'log', 'out', '*.egg-info', '__pycache__',
        '.hypothesis', '.pytest_cache', 'giwc_recordings'))
    result = subprocess.run([str(COLCON), 'build', '--packages-select', PACKAGE],
                            cwd=base, capture_output=True, text=True, timeout=600,
                            stdin=subprocess.DEVNULL)
    assert result.returncode == 0, result.stdout + result.stderr
    return Path(base) / 'install'


def installed_site_packages(install: Path) -> Path:
    """Return the site-packages directory of the colcon-installed package."""
    return next((Path(install) / PACKAGE / 'lib').glob('python3*/site-packages'))


def ros2_environment(install: Path, domain_id: int, work_dir: Path,
                     base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """
    Return the environment of real ``ros2`` commands on the colcon-installed package.

    Parameters
    ----------
    install : Path
        colcon install directory.
    domain_id : int
        ROS domain id (one per test module).
    work_dir : Path
        ``ROS_LOG_DIR`` and ``ROS_HOME`` go below it.
    base : dict, optional
        Environment to start from; defaults to ``os.environ``.

    Returns
    -------
    dict
        The venv's ``bin`` first on ``PATH``; ``AMENT_PREFIX_PATH`` with the package's
        install prefix, then the venv (where the PyPI ROS wheels put their ament index), then
        what was set (``/opt/ros/jazzy`` with ROS from apt); the installed package first on
        ``PYTHONPATH`` (not the source tree); localhost-only discovery on ``domain_id``.

    """
    env = dict(os.environ if base is None else base)

    def prepend(name: str, entries: Sequence[str]):
        old = [p for p in env.get(name, '').split(os.pathsep) if p and p not in entries]
        env[name] = os.pathsep.join(list(entries) + old)

    prepend('PATH', [str(Path(sys.executable).parent)])
    prepend('AMENT_PREFIX_PATH', [str(Path(install) / PACKAGE), sys.prefix])
    prepend('PYTHONPATH', [str(installed_site_packages(install))])
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['ROS_LOG_DIR'] = str(Path(work_dir) / 'ros_log')
    env['ROS_HOME'] = str(Path(work_dir) / 'ros_home')
    env['PYTHONUNBUFFERED'] = '1'
    return env


@dataclass
class Ros2Result:
    """The outcome of one short ``ros2`` command."""

    args: List[str]
    returncode: Optional[int]  # None: killed at the timeout
    output: str  # stdout and stderr
    seconds: float

    @property
    def lines(self) -> List[str]:
        """Return the output's lines, stripped."""
        return [line.strip() for line in self.output.splitlines()]

    def __str__(self) -> str:
        """Describe the command and what it printed."""
        code = 'timed out' if self.returncode is None else f'exit {self.returncode}'
        return (f'ros2 {" ".join(self.args)} ({code}, {self.seconds:.1f} s):\n'
                f'{self.output.rstrip()}')


def kill_group(pgid: int, signum: int = signal.SIGKILL) -> bool:
    """Send ``signum`` to process group ``pgid``; return False if it has no process left."""
    try:
        os.killpg(pgid, signum)
        return True
    except ProcessLookupError:
        return False
    except PermissionError:  # only zombies left, being reaped
        return False


def group_alive(pgid: int) -> bool:
    """Return True while a process of group ``pgid`` exists."""
    return kill_group(pgid, 0)


class Ros2Process:
    """
    A long-running ``ros2 run`` or ``ros2 launch`` in its own process group.

    Stopped as ``shared/ros2cli/README.md`` says: ``ros2 run`` does not forward SIGINT, so
    SIGINT goes to its whole group (``group_sigint=True``); ``ros2 launch`` forwards SIGINT to
    its processes itself, so it goes to the launch process only (a second SIGINT would hit a
    node while it shuts down). Then SIGKILL to the group if anything is left after the
    timeout.

    Parameters
    ----------
    command : list of str
        The full command line.
    env : dict
        Its environment.
    cwd : Path
        Working directory.
    log_path : Path
        stdout and stderr go there.
    group_sigint : bool
        SIGINT the whole group (``ros2 run``) or the process only (``ros2 launch``).

    """

    def __init__(self, command: Sequence[str], env: Dict[str, str], cwd: Path, log_path: Path,
                 group_sigint: bool):
        self.command = [str(c) for c in command]
        self.env = env
        self.cwd = Path(cwd)
        self.log_path = Path(log_path)
        self.group_sigint = group_sigint
        self.process: Optional[subprocess.Popen] = None
        self.returncode: Optional[int] = None
        #: True if processes of the group outlived the main one (then killed).
        self.left_processes = False
        self._log = None
        self._stopped = False

    def start(self) -> 'Ros2Process':
        """Start the process (its own session and process group)."""
        self.cwd.mkdir(parents=True, exist_ok=True)
        self._log = open(self.log_path, 'ab')
        self.process = subprocess.Popen(
            self.command, cwd=str(self.cwd), env=self.env, stdin=subprocess.DEVNULL,
            stdout=self._log, stderr=subprocess.STDOUT, start_new_session=True)
        return self

    def is_running(self) -> bool:
        """Return True while the main process lives."""
        return self.process is not None and self.process.poll() is None

    def log_text(self) -> str:
        """Return what the process printed so far."""
        try:
            return self.log_path.read_text(errors='replace')
        except OSError:
            return ''

    def stop(self, timeout_s: float = 30.0) -> Optional[int]:
        """
        Stop the process with SIGINT, wait up to ``timeout_s``, then SIGKILL its group.

        Returns
        -------
        int or None
            The exit code after SIGINT (or of an earlier exit; the same on a second call),
            or None if it had to be killed.

        """
        if self.process is None or self._stopped:
            return self.returncode
        self._stopped = True
        pgid = self.process.pid  # start_new_session: the group id is the pid
        if self.process.poll() is None:
            try:
                if self.group_sigint:
                    os.killpg(pgid, signal.SIGINT)
                else:
                    os.kill(self.process.pid, signal.SIGINT)
            except ProcessLookupError:
                pass
            try:
                self.returncode = self.process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                self.returncode = None
        else:
            self.returncode = self.process.returncode
        # Processes of the group that outlive the main one (or all of them, if it is stuck):
        # a moment to finish, then SIGKILL.
        deadline = time.monotonic() + 5.0
        while group_alive(pgid) and time.monotonic() < deadline:
            time.sleep(0.1)
        if group_alive(pgid):
            self.left_processes = True
            kill_group(pgid)
        if self.process.poll() is None:
            self.process.wait(timeout=10.0)
        self._log.close()
        return self.returncode

    def __enter__(self) -> 'Ros2Process':
        """Start the process."""
        return self.start()

    def __exit__(self, *exc_info):
        """Stop the process, also when the block raised."""
        self.stop()


class Ros2Cli:
    """
    Run ``ros2`` commands in the environment of :func:`ros2_environment`.

    Parameters
    ----------
    ros2 : Path
        The ``ros2`` executable.
    install : Path
        colcon install directory of the package.
    domain_id : int
        ROS domain id.
    work_dir : Path
        Logs, ROS home and the output of started processes go here.

    """

    def __init__(self, ros2: Path, install: Path, domain_id: int, work_dir: Path):
        self.ros2 = Path(ros2)
        self.install = Path(install)
        self.domain_id = domain_id
        self.work_dir = Path(work_dir)
        self.work_dir.mkdir(parents=True, exist_ok=True)
        self.env = ros2_environment(install, domain_id, work_dir)
        #: The installed ``share/giwc_planner``.
        self.share = self.install / PACKAGE / 'share' / PACKAGE
        self._started: List[Ros2Process] = []

    def run(self, args: Sequence[str], timeout_s: float = CALL_TIMEOUT_S) -> Ros2Result:
        """Run ``ros2 ARGS`` (own process group) for at most ``timeout_s``; return its result."""
        args = [str(a) for a in args]
        start = time.monotonic()
        process = subprocess.Popen(
            [str(self.ros2)] + args, cwd=str(self.work_dir), env=self.env,
            stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            start_new_session=True)
        try:
            output, _ = process.communicate(timeout=timeout_s)
            code = process.returncode
        except subprocess.TimeoutExpired:
            kill_group(process.pid)
            output, _ = process.communicate(timeout=10.0)
            code = None
        return Ros2Result(args, code, output.decode(errors='replace'),
                          time.monotonic() - start)

    def run_until(self, args: Sequence[str], predicate: Callable[[Ros2Result], bool],
                  timeout_s: float = POLL_TIMEOUT_S, call_timeout_s: float = CALL_TIMEOUT_S,
                  interval_s: float = 0.5,
                  alive: Optional[Ros2Process] = None) -> Ros2Result:
        """
        Run ``ros2 ARGS`` again until ``predicate(result)`` holds; return that result.

        Parameters
        ----------
        args : sequence of str
            The command, without ``ros2``.
        predicate : callable
            Success test of a :class:`Ros2Result`.
        timeout_s : float
            Deadline of the whole poll.
        call_timeout_s : float
            Bound of each call (cut to what is left of the deadline, at least 5 s).
        interval_s : float
            Pause between calls.
        alive : Ros2Process, optional
            Stop polling as soon as this process has died.

        Raises
        ------
        AssertionError
            At the deadline, or when ``alive`` died, with the last result and the log of
            ``alive``.

        """
        deadline = time.monotonic() + timeout_s
        attempts = 0
        while True:
            left = deadline - time.monotonic()
            result = self.run(args, timeout_s=max(5.0, min(call_timeout_s, left)))
            attempts += 1
            if predicate(result):
                return result
            died = alive is not None and not alive.is_running()
            if died or time.monotonic() + interval_s >= deadline:
                why = 'the process under test exited' if died else f'{timeout_s:.0f} s passed'
                log = f'\n--- {alive.log_path.name}:\n{alive.log_text()}' if alive else ''
                raise AssertionError(f'{why} after {attempts} attempts; last: {result}{log}')
            time.sleep(interval_s)

    def start(self, args: Sequence[str], name: str, group_sigint: bool,
              cwd: Optional[Path] = None) -> Ros2Process:
        """
        Start ``ros2 ARGS`` (``run`` or ``launch``) in the background; return it.

        It is stopped by :meth:`close` at the latest.

        Parameters
        ----------
        args : sequence of str
            The command, without ``ros2``.
        name : str
            Its output goes to ``work_dir / (name + '.log')``.
        group_sigint : bool
            See :class:`Ros2Process`: True for ``ros2 run``, False for ``ros2 launch``.
        cwd : Path, optional
            Working directory (default ``work_dir``).

        """
        process = Ros2Process([self.ros2] + list(args), self.env, cwd or self.work_dir,
                              self.work_dir / f'{name}.log', group_sigint)
        self._started.append(process)
        return process.start()

    def close(self):
        """Stop every process started here and the ``ros2`` daemon of the domain, if any."""
        for process in self._started:
            process.stop()
        self.run(['daemon', 'stop'], timeout_s=10.0)


def node_listed(name: str) -> Callable[[Ros2Result], bool]:
    """Return a predicate: ``ros2 node list`` succeeded and lists node ``name``."""
    return lambda result: result.returncode == 0 and name in result.lines
