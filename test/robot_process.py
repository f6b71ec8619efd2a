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
A simulated robot for the in-the-loop test: a point-mass CoM following ``com_trajectory``.

Run as its own process (``python robot_process.py --out run.json ...``). It publishes a
scenario's contact sequence stamped ``--start-delay`` seconds ahead, then, on the ROS clock
(system time), executes the plans it receives: over every 10 ms sub-step of every ``dt``
grid interval ``k`` of the sequence it applies the acceleration of the plan governing ``k``
(chosen when the interval begins: the latest received plan that covers ``k``), integrated
exactly, and publishes its state on ``com_state`` (``nav_msgs/Odometry``, best effort) at
100 Hz stamped with the time it holds for. ``--push T,VX,VY,VZ`` adds a velocity jump at
``T`` s after the stamp (on a grid time). Before the stamp and after the last plan it stands
still. At the end it writes what it did as JSON: the sequence stamp, the executed intervals
(start time, position, velocity, acceleration, governing plan: stamp and arrival index) and
the first state and arrival time of every plan received.
"""

import argparse
import json
import math
import sys
import time

from geometry_msgs.msg import PoseArray
from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.ros.messages import encode_sequence_messages, ns_to_stamp, stamp_to_ns
from giwc_planner.ros.plan_messages import trajectory_to_arrays
from giwc_planner.ros.qos import topic_profile
from nav_msgs.msg import Odometry
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64MultiArray
from trajectory_msgs.msg import MultiDOFJointTrajectory

#: Sub-steps of one grid interval (10 ms for dt = 0.1 s).
SUBSTEPS = 10


def main(argv=None) -> int:
    """Run the robot until the sequence and its settling time are over; write the JSON."""
    parser = argparse.ArgumentParser()
    parser.add_argument('--scenario', default='flat_straight')
    parser.add_argument('--out', required=True)
    parser.add_argument('--dt', type=float, default=0.1)
    parser.add_argument('--start-delay', type=float, default=1.5)
    parser.add_argument('--settle', type=float, default=1.5)
    parser.add_argument('--push', action='append', default=[])
    parser.add_argument('--discovery-timeout', type=float, default=30.0)
    args = parser.parse_args(argv)
    sequence = load_scenario(args.scenario).sequence
    dt, sub = args.dt, args.dt / SUBSTEPS
    pushes = {}
    for text in args.push:
        t, vx, vy, vz = (float(v) for v in text.split(','))
        pushes[int(round(t / sub))] = np.array([vx, vy, vz])

    rclpy.init()
    node = rclpy.create_node('robot_sim')
    plans = []  # (stamp_ns, arrays, arrival time on the ROS clock [ns]), in arrival order
    clock = node.get_clock()
    node.create_subscription(
        MultiDOFJointTrajectory, 'com_trajectory',
        lambda m: plans.append((stamp_to_ns(m.header.stamp), trajectory_to_arrays(m),
                                clock.now().nanoseconds)),
        topic_profile('com_trajectory'))
    poses_pub = node.create_publisher(PoseArray, 'contact_sequence',
                                      topic_profile('contact_sequence'))
    dims_pub = node.create_publisher(Float64MultiArray, 'contact_sequence/dims',
                                     topic_profile('contact_sequence/dims'))
    state_pub = node.create_publisher(Odometry, 'com_state', topic_profile('com_state'))
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + args.discovery_timeout
    while min(poses_pub.get_subscription_count(), dims_pub.get_subscription_count(),
              state_pub.get_subscription_count()) == 0:
        if time.monotonic() > deadline:
            print('robot_sim: planner_node not found', file=sys.stderr)
            return 2
        executor.spin_once(timeout_sec=0.1)
    for _ in range(10):
        executor.spin_once(timeout_sec=0.05)

    stamp_ns = clock.now().nanoseconds + int(args.start_delay * 1e9)
    stamp_ns -= stamp_ns % 1_000_000  # a round millisecond
    poses, dims = encode_sequence_messages(sequence, stamp_ns, 'world')
    poses_pub.publish(poses)
    dims_pub.publish(dims)

    position = np.array(sequence.start, dtype=float)
    velocity = np.zeros(3)
    end_s = sequence.duration + args.settle
    intervals, seen = [], 0
    firsts = []
    governing = None  # (stamp_ns, arrival index) of the plan governing the current interval
    acceleration = np.zeros(3)
    j = int(math.floor((clock.now().nanoseconds - stamp_ns) * 1e-9 / sub))

    def publish_state(t_ns):
        message = Odometry()
        message.header.frame_id = 'world'
        message.header.stamp = ns_to_stamp(t_ns)
        message.child_frame_id = 'com'
        p = message.pose.pose.position
        p.x, p.y, p.z = (float(v) for v in position)
        message.pose.pose.orientation.w = 1.0
        v = message.twist.twist.linear
        v.x, v.y, v.z = (float(x) for x in velocity)
        state_pub.publish(message)

    while j * sub < end_s:
        t_ns = stamp_ns + int(round(j * sub * 1e9))
        while clock.now().nanoseconds < t_ns:  # real time: wait for the sub-step
            executor.spin_once(timeout_sec=max(0.0, min(0.002, (t_ns - clock.now().nanoseconds)
                                                        * 1e-9)))
        while seen < len(plans):
            plan_stamp, arrays, arrived_ns = plans[seen]
            firsts.append({'stamp_ns': plan_stamp, 'position': arrays['positions'][0].tolist(),
                           'velocity': arrays['velocities'][0].tolist(),
                           'arrived_ns': arrived_ns})
            seen += 1
        if j in pushes:
            velocity = velocity + pushes[j]
        publish_state(t_ns)  # the state at t_j, at t_j
        if j >= 0 and j % SUBSTEPS == 0:  # a grid interval begins: pick its plan
            k = j // SUBSTEPS
            governing, acceleration = None, np.zeros(3)
            for index in range(len(plans) - 1, -1, -1):
                plan_stamp, arrays, _ = plans[index]
                offset = (plan_stamp - stamp_ns) / (dt * 1e9)
                step = k - int(round(offset))
                if 0 <= step < len(arrays['times']) - 1 and abs(offset - round(offset)) < 1e-6:
                    governing = (plan_stamp, index)
                    acceleration = arrays['accelerations'][step]
                    break
            intervals.append({'k': k, 'position': position.tolist(),
                              'velocity': velocity.tolist(),
                              'acceleration': acceleration.tolist(),
                              'plan_stamp_ns': governing[0] if governing else None,
                              'plan_index': governing[1] if governing else None})
        if j >= 0:
            position = position + sub * velocity + 0.5 * sub * sub * acceleration
            velocity = velocity + sub * acceleration
        j += 1
    with open(args.out, 'w') as stream:
        json.dump({'stamp_ns': stamp_ns, 'dt': dt, 'intervals': intervals,
                   'plans': firsts, 'pushes': {str(k): v.tolist() for k, v in pushes.items()},
                   'final_position': position.tolist(), 'final_velocity': velocity.tolist(),
                   'goal': np.asarray(sequence.goal).tolist()}, stream)
    node.destroy_node()
    rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
