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

import os
from pathlib import Path

from domains import random_domain_id
import pytest
from ros2cli_harness import colcon_build, require_ros2, Ros2Cli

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
    """Build the package with colcon once per session; return the install directory."""
    return colcon_build(tmp_path_factory.mktemp('colcon_ws'))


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
