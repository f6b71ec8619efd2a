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
The package as a robotics engineer uses it: the real ``ros2`` command line on the colcon build.

``ros2 run`` with the installed parameters file; ``ros2 launch giwc_planner
planner.launch.py`` in a namespace with a parameters file in the shipped format, checked with
``ros2 node list``, ``ros2 param get`` and ``ros2 service call``, and stopped cleanly by
SIGINT. The commands come from ``ros2cli_harness.find_ros2``; without one these tests are
skipped (see ``conftest.ros2_command``). Every process runs on localhost discovery and the
module's random domain id, and is stopped.
"""

import importlib.metadata
from pathlib import Path
import re

from catkin_pkg.package import parse_package
import pytest
from ros2cli_harness import node_listed, Ros2Process, SPIN_TIME

NAMESPACE = 'robot1'
NODE = f'/{NAMESPACE}/planner_node'
#: A mass unlike the default, so that it can only come from the parameters file [kg].
FILE_MASS = 63.25


# ------------------------------------------------------------------ packaging (no ROS graph)
def test_launch_file_and_versions_installed(colcon_install):
    """The colcon install has the launch file; package.xml and setup.py agree on the version."""
    share = colcon_install / 'giwc_planner' / 'share' / 'giwc_planner'
    assert (share / 'launch' / 'planner.launch.py').is_file()
    package = parse_package(str(share / 'package.xml'))
    package.validate()
    assert package.package_format == 3
    site = next((colcon_install / 'giwc_planner' / 'lib').glob('python3*/site-packages'))
    distribution = next(importlib.metadata.distributions(path=[str(site)]))
    assert distribution.version == package.version
    exec_depends = {d.name for d in package.exec_depends}
    assert {'launch', 'launch_ros', 'rcl_interfaces', 'rclpy'} <= exec_depends
    scripts = {e.name: e.value for e in distribution.entry_points}
    assert scripts['giwc-bag-repair'] == 'giwc_planner.recording.bag_repair:main'


@pytest.mark.ros2cli
def test_launch_arguments(ros2cli):
    """``--show-args`` lists the four arguments; params_file defaults to the installed file."""
    result = ros2cli.run(['launch', 'giwc_planner', 'planner.launch.py', '--show-args'])
    assert result.returncode == 0, str(result)
    for name in ('params_file', 'namespace', 'use_sim_time', 'log_level'):
        assert f"'{name}'" in result.output, str(result)
    assert str(ros2cli.share / 'config' / 'planner.yaml') in result.output, str(result)


# ------------------------------------------------------------------ ros2 run
@pytest.mark.ros
@pytest.mark.ros2cli
def test_ros2_run_with_installed_params(ros2cli, tmp_path):
    """``ros2 run giwc_planner planner_node --ros-args --params-file ...`` comes up, stops 0."""
    params = ros2cli.share / 'config' / 'planner.yaml'
    node = ros2cli.start(
        ['run', 'giwc_planner', 'planner_node', '--ros-args', '--params-file', params,
         '-p', f'record_dir:={tmp_path / "recordings"}'],
        name='ros2_run', group_sigint=True, cwd=tmp_path)
    try:
        ros2cli.run_until(['node', 'list', '--no-daemon', '--spin-time', SPIN_TIME],
                          node_listed('/planner_node'), alive=node)
    finally:
        code = node.stop()
    log = node.log_text()
    assert code == 0, log
    assert not node.left_processes, log
    assert 'Traceback' not in log, log


# ------------------------------------------------------------------ ros2 launch
def shipped_format_params(share: Path, out: Path) -> Path:
    """Write the installed planner.yaml with ``mass: FILE_MASS``, its keys untouched."""
    text = (share / 'config' / 'planner.yaml').read_text()
    text, count = re.subn(r'^(\s+mass:\s*)[-+0-9.eE]+', rf'\g<1>{FILE_MASS}', text,
                          flags=re.MULTILINE)
    assert count == 1, 'config/planner.yaml has no single "mass:" line'
    out.write_text(text)
    return out


@pytest.fixture(scope='module')
def launched(ros2cli, tmp_path_factory):
    """
    Yield ``ros2 launch giwc_planner planner.launch.py`` in namespace robot1, once listed.

    It runs on simulation time (``use_sim_time:=true``) with the shipped parameters file,
    changed only in its mass, and is stopped at the end of the module at the latest.
    """
    work = tmp_path_factory.mktemp('launch')
    params = shipped_format_params(ros2cli.share, work / 'params.yaml')
    launch = ros2cli.start(
        ['launch', 'giwc_planner', 'planner.launch.py', f'namespace:={NAMESPACE}',
         f'params_file:={params}', 'use_sim_time:=true'],
        name='ros2_launch', group_sigint=False, cwd=work)
    try:
        ros2cli.run_until(['node', 'list', '--no-daemon', '--spin-time', SPIN_TIME],
                          node_listed(NODE), alive=launch)
        yield launch
    finally:
        launch.stop()


def param_value(ros2cli, launch: Ros2Process, name: str) -> str:
    """Return ``ros2 param get`` of ``NODE``'s ``name``, polled until the node answers."""
    result = ros2cli.run_until(
        ['param', 'get', '--no-daemon', '--spin-time', SPIN_TIME, NODE, name],
        lambda r: r.returncode == 0 and 'value is:' in r.output, alive=launch)
    return result.output.strip()


@pytest.mark.ros
@pytest.mark.ros2cli
def test_launch_starts_node_in_namespace(launched):
    """The launch file starts planner_node in the namespace given (``ros2 node list``)."""
    assert launched.is_running()


@pytest.mark.ros
@pytest.mark.ros2cli
def test_launch_params_file_applies_in_namespace(ros2cli, launched):
    """A parameters file in the shipped format applies to /robot1/planner_node."""
    value = param_value(ros2cli, launched, 'mass')
    assert value == f'Double value is: {FILE_MASS}', (
        f'{value!r}: the parameters file did not apply to {NODE}; config/planner.yaml must '
        'be keyed "/**:" (not "planner_node:") to apply under any namespace')


@pytest.mark.ros
@pytest.mark.ros2cli
def test_launch_use_sim_time(ros2cli, launched):
    """The ``use_sim_time`` launch argument reaches the node."""
    assert param_value(ros2cli, launched, 'use_sim_time') == 'Boolean value is: True'


@pytest.mark.ros
@pytest.mark.ros2cli
def test_launch_replan_service_answers(ros2cli, launched):
    """``ros2 service call /robot1/planner_node/replan std_srvs/srv/Trigger`` is answered."""
    result = ros2cli.run_until(
        ['service', 'call', f'{NODE}/replan', 'std_srvs/srv/Trigger'],
        lambda r: r.returncode == 0 and 'response:' in r.output, alive=launched)
    # Nothing was sent to plan, so there is nothing to re-plan.
    assert 'std_srvs.srv.Trigger_Response(success=False' in result.output, str(result)


@pytest.mark.ros
@pytest.mark.ros2cli
def test_launch_clean_shutdown(launched):
    """SIGINT to ``ros2 launch``: the node finishes cleanly and launch exits 0."""
    code = launched.stop()
    log = launched.log_text()
    assert code == 0, log
    assert not launched.left_processes, log
    assert re.search(r'\[planner_node-\d+\]: process has finished cleanly', log), log
    assert 'Traceback' not in log, log
