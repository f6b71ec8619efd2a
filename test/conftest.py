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

"""Shared fixtures of the ROS 2 integration tests (see ``ros_harness.py``)."""

import fcntl
import os
from pathlib import Path
import shutil
import signal

from domains import random_domain_id
import pytest
from ros2cli_harness import colcon_build, require_ros2, Ros2Cli

# The tests stop the processes they start with SIGINT. A shell without job control starts
# background commands with SIGINT ignored, and an ignored signal stays ignored across exec:
# every child would then ignore it too. Python's own handler is reset to the default at exec.
if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
    signal.signal(signal.SIGINT, signal.default_int_handler)
# Whatever a test starts, ROS 2 discovery stays on this machine.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
# ... and announces itself more often at first (see the file): no 3 s discovery stalls.
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE',
                      str(Path(__file__).resolve().parent / 'fastdds_discovery.xml'))


@pytest.fixture(scope='module')
def domain_id():
    """Return a random ROS domain id for the module, also set in ``os.environ``."""
    value = random_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(value)
    return value


@pytest.fixture(scope='session')
def colcon_install(tmp_path_factory):
    """
    Build the package with colcon once per test run; return the install directory.

    Under pytest-xdist the workers share one build in the run's common temporary
    directory: the first worker to get here builds it, holding a file lock, and the others
    wait for the lock (colcon_build's own timeout bounds the wait) and reuse it.
    """
    if 'PYTEST_XDIST_WORKER' not in os.environ:
        return colcon_build(tmp_path_factory.mktemp('colcon_ws'))
    root = tmp_path_factory.getbasetemp().parent  # one per run, shared by its workers
    workspace = root / 'colcon_ws'
    with open(root / 'colcon_ws.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (workspace / 'built').exists():
            shutil.rmtree(workspace, ignore_errors=True)  # a build that failed before
            workspace.mkdir()
            colcon_build(workspace)
            (workspace / 'built').touch()
    return workspace / 'install'


@pytest.fixture(scope='session')
def ros2_command():
    """Return the ``ros2`` command line; skip the test without one (see ros2cli_harness)."""
    return require_ros2()


@pytest.fixture(scope='module')
def ros2cli(ros2_command, colcon_install, domain_id, tmp_path_factory):
    """Yield a :class:`Ros2Cli` on the colcon install and the module's domain; stop all."""
    cli = Ros2Cli(ros2_command, colcon_install, domain_id, tmp_path_factory.mktemp('ros2cli'))
    yield cli
    cli.close()


#: The longest modules, longest first: wall seconds in a two-worker run (2026-12-24 afternoon,
#: this machine). Only the order of the run depends on them: pytest-xdist hands each worker
#: the next module when it is free, and longest-first keeps one long module from trailing.
LONG_MODULES = {
    'ros/test_ros2_integration.py': 26.0, 'cones/test_certificate.py': 25.0,
    'ros/test_hostile_inputs.py': 23.0, 'ros/test_reliability.py': 20.0,
    'ros/test_node.py': 15.0, 'ros/test_in_the_loop.py': 13.0, 'test_planner.py': 11.0,
    'ros/test_ros2_cli.py': 10.0, 'test_flake8.py': 10.0, 'cones/test_giwc.py': 9.0,
    'tools/test_benchmark.py': 7.0, 'tools/test_sim.py': 6.0,
    'runtime/test_planning_service.py': 5.0, 'formats/test_fuzz.py': 5.0,
    'tools/test_cli.py': 4.5, 'tools/test_plotting.py': 4.5, 'online/test_simulation.py': 4.5,
    'ros/test_bag_replay.py': 4.0,
}


@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config, items):
    """
    Order the modules longest first (for ``pytest -n N --dist loadfile``).

    :data:`LONG_MODULES` first, by their time, then the rest in collection order; within
    a module the order stays. With ``--no-loadscope-reorder`` pytest-xdist keeps this
    order (its own is by number of tests). ``--dist loadfile``, not ``loadgroup``:
    pytest-xdist 3.8 marks groups in ``item._nodeid``, which pytest 9 no longer reads.
    """
    here = Path(__file__).resolve().parent

    def weight(item):
        path = Path(item.path).resolve()
        return -LONG_MODULES.get(path.relative_to(here).as_posix()
                                 if here in path.parents else '', 0.0)

    items.sort(key=weight)
