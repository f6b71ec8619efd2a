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
The standard ROS 2 build: ``colcon build`` lays out what ``ros2 run`` needs, and it runs.

colcon comes from the same environment as rclpy (as on a machine with ROS from apt, the
installed scripts use that interpreter). The installed ``lib/giwc_planner/planner_node`` is
started as its own process, on localhost discovery and a random domain, and must plan a
sequence sent by ``giwc-publish``.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys

from domains import random_domain_id
import pytest

pytestmark = pytest.mark.ros


@pytest.fixture(scope='module')
def workspace(colcon_install):
    """Return the install dir of the session's colcon build (conftest.colcon_install)."""
    return colcon_install


def test_install_layout_for_ros2_run(workspace):
    """The executables, the ament index entry, package.xml and the config are installed."""
    package = workspace / 'giwc_planner'
    executable = package / 'lib' / 'giwc_planner' / 'planner_node'
    assert executable.is_file() and os.access(executable, os.X_OK)
    assert (package / 'lib' / 'giwc_planner' / 'giwc-publish').is_file()
    index = package / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'giwc_planner'
    assert index.is_file()
    share = package / 'share' / 'giwc_planner'
    for name in ('package.xml', 'config/planner.yaml', 'config/scenarios/stairs.yaml',
                 'msg_defs/ContactSequence.md'):
        assert (share / name).is_file(), name
    interpreter = Path(executable.read_text().splitlines()[0][2:])
    assert interpreter.parent == Path(sys.executable).parent  # colcon's (this) environment


def test_installed_node_plans(workspace, tmp_path):
    """The colcon-installed planner_node starts with its params file and plans a scenario."""
    package = workspace / 'giwc_planner'
    site = next((package / 'lib').glob('python3*/site-packages'))
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_DOMAIN_ID=str(random_domain_id()),
               AMENT_PREFIX_PATH=os.pathsep.join([str(package), sys.prefix]),
               PYTHONPATH=str(site))
    params = package / 'share' / 'giwc_planner' / 'config' / 'planner.yaml'
    node = subprocess.Popen(
        [str(package / 'lib' / 'giwc_planner' / 'planner_node'), '--ros-args',
         '--params-file', str(params), '-p', f'record_dir:={tmp_path / "rec"}'],
        cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True)
    try:
        client = subprocess.run(
            [sys.executable, '-m', 'giwc_planner.ros.publish', 'stairs', '--timeout', '60',
             '--discovery-timeout', '30'], cwd=tmp_path, env=env, capture_output=True,
            text=True, timeout=120)
        assert client.returncode == 0, client.stdout + client.stderr
        assert 'planner_status: planned' in client.stdout
        assert 'ends at (0.000, 1.700, 1.300)' in client.stdout
    finally:
        os.killpg(node.pid, signal.SIGINT)
        try:
            output, _ = node.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(node.pid, signal.SIGKILL)
            output, _ = node.communicate()
    assert node.returncode == 0, output
    assert 'planner_node ready' in output
    bags = list((tmp_path / 'rec').glob('seq_*/metadata.yaml'))
    assert len(bags) == 1, output
