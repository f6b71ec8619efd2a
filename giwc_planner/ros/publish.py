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
``giwc-publish``: publish a scenario as a contact sequence, so a new user can try the node.

::

    ros2 run giwc_planner planner_node          # terminal 1 (or: planner_node)
    giwc-publish flat_straight                  # terminal 2: publish, wait for the plan

The sequence goes out as the two messages of ``msg_defs/ContactSequence.md`` (PoseArray on
``contact_sequence``, dims on ``contact_sequence/dims``), stamped now. The command then
waits (bounded) for ``planner_status`` and ``com_path`` and prints what the node said.
"""

import argparse
import sys
import time
from typing import List, Optional

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
import rclpy
from rclpy.executors import ExternalShutdownException
from std_msgs.msg import Float64MultiArray

from .messages import encode_sequence_messages
from .plan_messages import status_values
from .qos import topic_profile
from ..exceptions import GiwcPlannerError
from ..formats.scenarios import load_scenario

#: Terminal events of a sequence on planner_status.
FINAL_EVENTS = ('planned', 'replanned', 'failed', 'rejected', 'superseded')


def _spin_until(node, condition, timeout_s: float) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if condition():
            return True
        rclpy.spin_once(node, timeout_sec=0.05)
    return condition()


def main(argv: Optional[List[str]] = None) -> int:
    """Publish a scenario and wait for the node's answer; return the exit status."""
    parser = argparse.ArgumentParser(prog='giwc-publish', description=__doc__.split('\n')[1])
    parser.add_argument('scenario', help='built-in scenario name or YAML file')
    parser.add_argument('--frame', default='world', help='planning frame (default: world)')
    parser.add_argument('--discovery-timeout', type=float, default=10.0,
                        help='seconds to wait for planner_node to be discovered')
    parser.add_argument('--timeout', type=float, default=30.0,
                        help='seconds to wait for the plan (0: do not wait)')
    args, ros_args = parser.parse_known_args(argv)
    try:
        scenario = load_scenario(args.scenario)
    except GiwcPlannerError as err:
        print(f'giwc-publish: {err}', file=sys.stderr)
        return 2
    rclpy.init(args=ros_args)
    node = rclpy.create_node('giwc_publish')
    statuses, paths = [], []
    try:
        poses_publisher = node.create_publisher(PoseArray, 'contact_sequence',
                                                topic_profile('contact_sequence'))
        dims_publisher = node.create_publisher(Float64MultiArray, 'contact_sequence/dims',
                                               topic_profile('contact_sequence/dims'))
        node.create_subscription(DiagnosticArray, 'planner_status',
                                 lambda m: statuses.append(status_values(m)),
                                 topic_profile('planner_status'))
        node.create_subscription(Path, 'com_path', paths.append, topic_profile('com_path'))
        if not _spin_until(node, lambda: poses_publisher.get_subscription_count() > 0
                           and dims_publisher.get_subscription_count() > 0,
                           args.discovery_timeout):
            print(f'giwc-publish: no subscriber on contact_sequence after '
                  f'{args.discovery_timeout:.0f} s: is planner_node running (same '
                  'ROS_DOMAIN_ID)?', file=sys.stderr)
            return 1
        _spin_until(node, lambda: False, 0.5)  # let the reverse discovery settle
        stamp_ns = node.get_clock().now().nanoseconds
        poses, dims = encode_sequence_messages(scenario.sequence, stamp_ns, args.frame)
        poses_publisher.publish(poses)
        dims_publisher.publish(dims)
        print(f'published {scenario.name}: {len(scenario.sequence.phases)} surfaces, '
              f'stamp {stamp_ns}')
        if args.timeout <= 0:
            return 0

        def final():
            return [s for s in statuses if s.get('sequence_stamp') == str(stamp_ns)
                    and s.get('event') in FINAL_EVENTS]
        if not _spin_until(node, lambda: bool(final()), args.timeout):
            print(f'giwc-publish: no answer within {args.timeout:.0f} s', file=sys.stderr)
            return 1
        answer = final()[0]
        print(f'planner_status: {answer["event"]}: {answer["message"]}')
        if answer['event'] == 'planned':
            _spin_until(node, lambda: bool(paths), 2.0)
            if paths:
                last = paths[-1].poses[-1].pose.position
                print(f'com_path: {len(paths[-1].poses)} poses, ends at '
                      f'({last.x:.3f}, {last.y:.3f}, {last.z:.3f})')
            return 0
        return 1
    except (KeyboardInterrupt, ExternalShutdownException):
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
