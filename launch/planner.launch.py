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
Start planner_node with a parameters file, in a namespace, on the wall or simulation clock.

``ros2 launch giwc_planner planner.launch.py [params_file:=FILE] [namespace:=NS]
[use_sim_time:=true|false] [log_level:=debug|info|warn|error|fatal]``; ``--show-args`` lists
the arguments and their defaults. The default parameters file is the installed
``share/giwc_planner/config/planner.yaml``.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description() -> LaunchDescription:
    """Return the launch description: the launch arguments and planner_node."""
    share = get_package_share_directory('giwc_planner')
    params_file = LaunchConfiguration('params_file')
    namespace = LaunchConfiguration('namespace')
    use_sim_time = LaunchConfiguration('use_sim_time')
    log_level = LaunchConfiguration('log_level')

    declare_params_file = DeclareLaunchArgument(
        'params_file', default_value=os.path.join(share, 'config', 'planner.yaml'),
        description='Full path to the parameters file of planner_node')
    declare_namespace = DeclareLaunchArgument(
        'namespace', default_value='', description='Namespace of planner_node and its topics')
    declare_use_sim_time = DeclareLaunchArgument(
        'use_sim_time', default_value='false',
        description='Use the simulation clock (/clock) if true')
    declare_log_level = DeclareLaunchArgument(
        'log_level', default_value='info',
        description='Logging level of planner_node: debug, info, warn, error or fatal')

    planner_node = Node(
        package='giwc_planner',
        executable='planner_node',
        name='planner_node',
        namespace=namespace,
        output='screen',
        parameters=[params_file, {'use_sim_time': use_sim_time}],
        ros_arguments=['--log-level', log_level],
    )

    launch_description = LaunchDescription()
    launch_description.add_action(declare_params_file)
    launch_description.add_action(declare_namespace)
    launch_description.add_action(declare_use_sim_time)
    launch_description.add_action(declare_log_level)
    launch_description.add_action(planner_node)
    return launch_description
