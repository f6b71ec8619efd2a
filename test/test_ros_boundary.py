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

"""Only the ROS layer imports rclpy or message packages: the rest runs without ROS."""

import os
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / 'giwc_planner'
#: Importing any of these (or a submodule) outside giwc_planner/ros/ is a leak.
ROS_MODULES = ('rclpy', 'rosidl_runtime_py', 'builtin_interfaces', 'diagnostic_msgs',
               'geometry_msgs', 'nav_msgs', 'rcl_interfaces', 'std_msgs', 'std_srvs',
               'trajectory_msgs', 'visualization_msgs', 'sensor_msgs')
#: Run by a child Python before anything else: ROS modules cannot be imported.
BLOCKER = f"""
import importlib.abc, sys
BLOCKED = {ROS_MODULES!r}
class Blocker(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ImportError(f'ROS module {{name}} imported outside the ROS layer')
sys.meta_path.insert(0, Blocker())
"""


def _modules_outside_ros():
    """Return the dotted names of every module of the package outside giwc_planner/ros/."""
    names = []
    for path in sorted(PACKAGE.rglob('*.py')):
        relative = path.relative_to(ROOT).with_suffix('')
        parts = list(relative.parts)
        if 'ros' in parts[1:2] or parts[-1] == 'messages' and len(parts) == 2:
            continue  # the ROS layer, and the deprecated re-export of giwc_planner.messages
        if parts[-1] == '__init__':
            parts = parts[:-1]
        names.append('.'.join(parts))
    return names


def _run_blocked(code: str, timeout: float = 120.0):
    """Run Python code in a child with ROS imports blocked; return the completed process."""
    environment = dict(os.environ, MPLBACKEND='Agg')
    return subprocess.run([sys.executable, '-c', BLOCKER + code], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout, env=environment)


def test_every_module_outside_ros_imports_without_ros():
    """With rclpy and every *_msgs package blocked, each non-ROS module still imports."""
    modules = _modules_outside_ros()
    assert 'giwc_planner.cones.giwc' in modules and 'giwc_planner.tools.cli' in modules
    assert not any(name.startswith('giwc_planner.ros') for name in modules)
    code = 'import importlib\n' + ''.join(f'importlib.import_module({name!r})\n'
                                          for name in modules)
    result = _run_blocked(code)
    assert result.returncode == 0, result.stderr[-3000:]


def test_the_blocker_catches_a_leak():
    """The same child refuses a ROS import, so the test above could fail."""
    result = _run_blocked('import giwc_planner.ros.qos\n')
    assert result.returncode != 0 and 'imported outside the ROS layer' in result.stderr


@pytest.mark.parametrize('scenario', ['flat_straight'])
def test_giwc_plan_runs_and_records_without_ros(tmp_path, scenario):
    """giwc-plan plans, checks and writes a readable bag with every ROS module blocked."""
    code = ('import sys\nfrom giwc_planner.tools.cli import main\n'
            f'sys.exit(main([{scenario!r}, "--out", {str(tmp_path)!r}, "--json", '
            '"--no-plots"]))\n')
    result = _run_blocked(code)
    assert result.returncode == 0, result.stderr[-3000:]
    import json
    record = json.loads(result.stdout.strip().splitlines()[-1])
    assert record['status'] == 'ok' and 0.0 <= record['verification'] <= 1e-6
    from rosbags.highlevel import AnyReader
    with AnyReader([Path(record['mcap']).parent]) as reader:
        topics = {connection.topic for connection in reader.connections}
        paths = [reader.deserialize(raw, connection.msgtype)
                 for connection, _, raw in reader.messages()
                 if connection.topic == '/com_path']
    assert topics == {'/contact_sequence', '/contact_sequence/dims', '/com_path',
                      '/com_trajectory', '/contact_markers', '/planner_status'}
    last = paths[-1].poses[-1].pose.position
    assert abs(last.y - 1.7) < 1e-9 and len(paths[-1].poses) == 74


#: What the node process must not import: the planning stack lives in the planning process.
PLANNING_MODULES = ('casadi', 'scipy', 'cdd', 'flint', 'giwc_planner.planner',
                    'giwc_planner.cones', 'giwc_planner.ocp', 'giwc_planner.online.replanner')


@pytest.mark.parametrize('module', ['giwc_planner', 'giwc_planner.ros.planner_node'])
def test_the_node_process_does_not_load_the_planning_stack(module):
    """The package and the node import neither the planner nor CasADi, SciPy or cddlib."""
    code = (f'import sys, importlib\nimportlib.import_module({module!r})\n'
            f'print(sorted(m for m in sys.modules if m.split(".")[0] in {PLANNING_MODULES!r}'
            f' or any(m == p or m.startswith(p + ".") for p in {PLANNING_MODULES!r})))\n')
    result = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                            text=True, timeout=120.0)
    assert result.returncode == 0, result.stderr[-3000:]
    assert result.stdout.strip() == '[]', result.stdout


def test_public_names_still_import_from_the_package():
    """The lazily imported names of giwc_planner and giwc_planner.online resolve."""
    import giwc_planner
    import giwc_planner.online
    for package in (giwc_planner, giwc_planner.online):
        for name in package.__all__:
            assert getattr(package, name) is not None, (package.__name__, name)
        assert set(package.__all__) <= set(dir(package))
        with pytest.raises(AttributeError):
            package.not_a_name  # noqa: B018
