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
The rclpy client of ``giwc-bench --latency`` and ``--node-replan``.

``--latency`` publishes sequences and times ``com_path``; ``--node-replan`` plays a robot that
tracks ``com_trajectory`` perfectly: it publishes its state (the latest plan's, at now) on
``com_state``, asks ``~/replan`` and times the re-planned ``com_trajectory``. Arrivals are
timed when the client has taken the message's bytes, before its own Python deserialization
(0.45 ms for a 21-point trajectory on this machine: the client's cost, not the node's).

The benchmark (:mod:`giwc_planner.tools.benchmark_latency`) starts planner_node processes
and imports this only then.
"""

import subprocess
import time
from typing import Dict, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry, Path
import numpy as np
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

from .messages import encode_sequence_messages, ns_to_stamp, stamp_to_ns
from .plan_messages import status_values, trajectory_to_arrays
from .qos import topic_profile


class LatencyClient:
    """An in-process rclpy client: publishes sequences, times ``com_path`` arrivals."""

    def __init__(self):
        self._rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('giwc_bench_client', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.poses = self.node.create_publisher(PoseArray, 'contact_sequence',
                                                topic_profile('contact_sequence'))
        self.dims = self.node.create_publisher(Float64MultiArray, 'contact_sequence/dims',
                                               topic_profile('contact_sequence/dims'))
        self.path_times: List[float] = []
        self.statuses: List[Dict[str, str]] = []
        self.path_subscription = self.node.create_subscription(
            Path, 'com_path', self._path_callback, topic_profile('com_path'), raw=True)
        self.status_subscription = self.node.create_subscription(
            DiagnosticArray, 'planner_status', self._status_callback,
            topic_profile('planner_status'))
        self.state = self.node.create_publisher(Odometry, 'com_state',
                                                topic_profile('com_state'))
        self.trajectories: List = []  # (arrival [perf_counter s], stamp [ns], arrays)
        self.node.create_subscription(MultiDOFJointTrajectory, 'com_trajectory',
                                      self._trajectory_callback,
                                      topic_profile('com_trajectory'), raw=True)
        self.replan = self.node.create_client(Trigger, 'planner_node/replan')

    def _path_callback(self, data: bytes):
        self.path_times.append(time.perf_counter())

    def _trajectory_callback(self, data: bytes):
        arrival = time.perf_counter()
        message = deserialize_message(data, MultiDOFJointTrajectory)
        self.trajectories.append((arrival, stamp_to_ns(message.header.stamp),
                                  trajectory_to_arrays(message)))

    def _status_callback(self, message):
        self.statuses.append(status_values(message))

    def spin(self, seconds: float):
        """Process callbacks for ``seconds``."""
        end = time.perf_counter() + seconds
        while time.perf_counter() < end:
            self.executor.spin_once(timeout_sec=min(0.01, max(end - time.perf_counter(), 0)))

    def wait_for_node(self, process: subprocess.Popen, timeout_s: float) -> float:
        """
        Wait until the node's inputs and outputs are matched; return the time it took.

        Raises
        ------
        RuntimeError
            If the node exits or is not discovered within ``timeout_s``.

        """
        start = time.perf_counter()
        while time.perf_counter() - start < timeout_s:
            if process.poll() is not None:
                raise RuntimeError(f'planner_node exited with {process.returncode} before '
                                   'it was discovered')
            # Matched endpoints on both sides (not just graph entries): until the node's
            # com_path writer matched our reader, a plan arrives only later, as latched data.
            if self.poses.get_subscription_count() >= 1 \
                    and self.dims.get_subscription_count() >= 1 \
                    and self.path_subscription.get_publisher_count() >= 1 \
                    and self.status_subscription.get_publisher_count() >= 1:
                self.spin(0.5)  # let the reverse direction match as well
                return time.perf_counter() - start
            self.spin(0.05)
        raise RuntimeError(f'planner_node not discovered within {timeout_s:.0f} s')

    def measure(self, sequence, timeout_s: float, frame_id: str = 'world') -> Dict[str, object]:
        """Publish one sequence with a fresh stamp; time until its ``com_path`` arrives."""
        stamp_ns = time.time_ns()
        poses, dims = encode_sequence_messages(sequence, stamp_ns, frame_id)
        paths_before = len(self.path_times)
        statuses_before = len(self.statuses)
        sent = time.perf_counter()
        self.poses.publish(poses)
        self.dims.publish(dims)
        while time.perf_counter() - sent < timeout_s:
            self.executor.spin_once(timeout_sec=0.01)
            for values in self.statuses[statuses_before:]:
                if values.get('sequence_stamp') != str(stamp_ns):
                    continue
                event = values.get('event')
                if event in ('failed', 'rejected', 'superseded', 'coalesced'):
                    return {'ok': False, 'error': f'{event}: {values.get("message", "")}'}
                if event == 'planned' and len(self.path_times) > paths_before:
                    latency = self.path_times[paths_before] - sent
                    plan_time = float(values['plan_time_s'])
                    return {'ok': True, 'latency_s': latency, 'plan_time_s': plan_time,
                            'overhead_s': latency - plan_time,
                            'solve_time_s': float(values.get('solve_time_s', 'nan')),
                            'iterations': int(values.get('iterations', 0))}
        return {'ok': False, 'error': f'no com_path within {timeout_s:.0f} s'}

    def start_sequence(self, sequence, timeout_s: float, frame_id: str = 'world') -> int:
        """Publish a sequence stamped now and wait for its plan; return its stamp [ns]."""
        stamp_ns = time.time_ns()
        poses, dims = encode_sequence_messages(sequence, stamp_ns, frame_id)
        count = len(self.trajectories)
        self.poses.publish(poses)
        self.dims.publish(dims)
        end = time.perf_counter() + timeout_s
        while time.perf_counter() < end and len(self.trajectories) == count:
            self.executor.spin_once(timeout_sec=0.01)
        if len(self.trajectories) == count:
            raise RuntimeError(f'no com_trajectory within {timeout_s:.0f} s')
        return stamp_ns

    def tracked_state(self, now_ns: int, dt: float):
        """Return the state the latest plan puts the CoM in at ``now_ns`` (perfect tracking)."""
        _, stamp_ns, arrays = self.trajectories[-1]
        n = len(arrays['times']) - 1
        elapsed = min(max((now_ns - stamp_ns) * 1e-9, 0.0), n * dt)
        k = min(int(np.floor(elapsed / dt + 1e-9)), n)
        tau = elapsed - k * dt
        a = arrays['accelerations'][k]
        v = arrays['velocities'][k] - 0.5 * dt * a
        return arrays['positions'][k] + v * tau + 0.5 * a * tau * tau, v + a * tau

    def measure_replan(self, dt: float, timeout_s: float,
                       frame_id: str = 'world') -> Dict[str, object]:
        """
        Publish the tracked state, call ``~/replan``, time the re-planned trajectory.

        Returns the latency (state published to trajectory received), the planner's time
        in the planning process and their difference, the node's overhead.
        """
        now_ns = time.time_ns()
        position, velocity = self.tracked_state(now_ns, dt)
        message = Odometry()
        message.header.frame_id = frame_id
        message.header.stamp = ns_to_stamp(now_ns)
        message.pose.pose.position.x, message.pose.pose.position.y, \
            message.pose.pose.position.z = (float(x) for x in position)
        message.pose.pose.orientation.w = 1.0
        message.twist.twist.linear.x, message.twist.twist.linear.y, \
            message.twist.twist.linear.z = (float(x) for x in velocity)
        statuses, count = len(self.statuses), len(self.trajectories)
        sent = time.perf_counter()
        self.state.publish(message)
        self.replan.call_async(Trigger.Request())
        while time.perf_counter() - sent < timeout_s:
            self.executor.spin_once(timeout_sec=0.005)
            for values in self.statuses[statuses:]:
                if values.get('trigger') != 'service':
                    continue
                if values.get('event') == 'failed':
                    return {'ok': False, 'error': values.get('message', '')}
                arrived = [t for t in self.trajectories[count:]
                           if str(t[1]) == values.get('plan_stamp')]
                if values.get('event') == 'replanned' and arrived:
                    latency = arrived[0][0] - sent
                    planner = float(values['planner_time_s'])
                    return {'ok': True, 'latency_s': latency, 'planner_time_s': planner,
                            'overhead_s': latency - planner,
                            'service_s': 1e-3 * float(values['latency_ms']),
                            'from_state': 'from com_state' in values.get('message', ''),
                            'steps': int(values.get('steps', 0))}
        return {'ok': False, 'error': f'no re-planned com_trajectory within {timeout_s:.0f} s'}

    def close(self):
        """Destroy the client node and shut its context down."""
        self.node.destroy_node()
        self._rclpy.shutdown(context=self.context)
