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
The rclpy client of ``giwc-bench --latency``: publishes sequences, times ``com_path``.

The benchmark (:mod:`giwc_planner.tools.benchmark_latency`) starts planner_node processes
and imports this only then.
"""

import subprocess
import time
from typing import Dict, List

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Path
import rclpy
from rclpy.executors import SingleThreadedExecutor
from std_msgs.msg import Float64MultiArray

from .messages import encode_sequence_messages
from .plan_messages import status_values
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
            Path, 'com_path', self._path_callback, topic_profile('com_path'))
        self.status_subscription = self.node.create_subscription(
            DiagnosticArray, 'planner_status', self._status_callback,
            topic_profile('planner_status'))

    def _path_callback(self, message):
        self.path_times.append(time.perf_counter())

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

    def close(self):
        """Destroy the client node and shut its context down."""
        self.node.destroy_node()
        self._rclpy.shutdown(context=self.context)
