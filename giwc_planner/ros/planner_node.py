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
planner_node: the GIWC CoM planner on ROS 2 topics.

Subscribes ``contact_sequence`` (``geometry_msgs/PoseArray``) and ``contact_sequence/dims``
(``std_msgs/Float64MultiArray``, layout in ``msg_defs/ContactSequence.md``), paired by
stamp, and optionally ``com_state`` (``nav_msgs/Odometry``: a fresh one sets the start).
Publishes ``com_path``, ``com_trajectory``, ``contact_markers`` (latched) and
``planner_status``; serves ``~/replan`` (``std_srvs/Trigger``). Plans run on one worker
thread, newest sequence first; every run is recorded to its own MCAP bag.

This module holds no math: it converts messages, calls :class:`giwc_planner.Planner` and
publishes.
"""

from dataclasses import dataclass, field, fields
import os
import sys
import threading
import time
from typing import Dict, List, Optional

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from .conversion import message_class
from .messages import decode_dims_message, decode_sequence_messages, dims_stamp_ns, stamp_to_ns
from .plan_messages import make_status, plan_to_messages
from .qos import topic_profile
from .topic_recorder import make_run_directory, TopicRecorder
from ..exceptions import failure_status, GiwcPlannerError, ParameterError, RecordingError
from ..formats import messages
from ..formats.pairing import SequencePairer
from ..formats.topics import TOPICS
from ..geometry.schedule import ContactSequence
from ..planner import Planner
from ..runtime.worker import LatestJobWorker
from ..settings import DEFAULTS, PlannerSettings, settings_from_parameters

#: Node-only parameters and their defaults (planner parameters: settings.DEFAULTS).
NODE_DEFAULTS = {
    'frame_id': 'world',
    'record': True,
    'record_dir': 'giwc_recordings',
    'pairing_timeout': 2.0,
    'com_state_timeout': 0.5,
}

MESSAGE_TYPES = {name: message_class(topic.type_name) for name, topic in TOPICS.items()}
#: Period of the pairing-expiry timer [s].
EXPIRY_PERIOD_S = 0.2


def topic_parameter(topic: str) -> str:
    """Return the parameter holding a topic's name (``topics.contact_sequence_dims``)."""
    return 'topics.' + topic.replace('/', '_')


@dataclass
class PlanJob:
    """A paired, decoded sequence waiting to be planned (and its run recording)."""

    sequence: ContactSequence
    stamp_ns: int
    messages: List = field(default_factory=list)
    recorder: Optional[TopicRecorder] = None
    reason: str = 'new sequence'


class PlannerNode(Node):
    """ROS 2 node wrapping :class:`giwc_planner.Planner`."""

    def __init__(self, **kwargs):
        super().__init__('planner_node', **kwargs)
        for item in fields(PlannerSettings):
            value = getattr(DEFAULTS, item.name)
            if item.name == 'positive_velocity_axis':
                value = [0.0, 0.0, 0.0]
            self.declare_parameter(item.name, list(value) if isinstance(value, tuple)
                                   else value)
        for name, value in NODE_DEFAULTS.items():
            self.declare_parameter(name, value)
        for topic in TOPICS:
            self.declare_parameter(topic_parameter(topic), topic)
        self._lock = threading.Lock()
        self._settings = self._read_settings({})
        self._pending_settings: Optional[PlannerSettings] = None
        self.planner = Planner(self._settings)
        self._pairer = SequencePairer(timeout_s=self._param('pairing_timeout'))
        self._com_state = None  # (Odometry, receive time [s])
        self._last_job: Optional[PlanJob] = None
        self._recording_ok = True
        self._recorders: Dict[int, TopicRecorder] = {}
        self._output_publishers = {}
        for topic in ('com_path', 'com_trajectory', 'contact_markers', 'planner_status'):
            self._output_publishers[topic] = self.create_publisher(
                MESSAGE_TYPES[topic], self._topic(topic), topic_profile(topic))
        self.create_subscription(PoseArray, self._topic('contact_sequence'),
                                 self.poses_callback, topic_profile('contact_sequence'))
        self.create_subscription(Float64MultiArray, self._topic('contact_sequence/dims'),
                                 self.dims_callback, topic_profile('contact_sequence/dims'))
        self.create_subscription(Odometry, self._topic('com_state'), self.com_state_callback,
                                 topic_profile('com_state'))
        self.create_service(Trigger, '~/replan', self.replan_callback)
        self.create_timer(EXPIRY_PERIOD_S, self.expiry_timer_callback)
        self.add_on_set_parameters_callback(self.parameters_callback)
        self.worker = LatestJobWorker(self._plan_job, on_dropped=self._drop_job,
                                      on_error=self._job_crashed)
        self.get_logger().info(
            f'planner_node ready: frame {self._param("frame_id")!r}, formulation '
            f'{self._settings.formulation!r}, recording '
            f'{"to " + self._param("record_dir") if self._param("record") else "off"}')

    # ------------------------------------------------------------------ parameters
    def _param(self, name: str):
        return self.get_parameter(name).value

    def _topic(self, topic: str) -> str:
        return self._param(topic_parameter(topic))

    def _read_settings(self, changes: Dict[str, object]) -> PlannerSettings:
        values = {item.name: self._param(item.name) for item in fields(PlannerSettings)}
        values.update(changes)
        return settings_from_parameters(values)

    def parameters_callback(self, parameters) -> SetParametersResult:
        """Validate changed parameters; planner ones take effect on the next plan."""
        changes = {p.name: p.value for p in parameters}
        try:
            settings = self._read_settings(changes)
            for name in ('pairing_timeout', 'com_state_timeout'):
                if name in changes and not float(changes[name]) > 0.0:
                    raise ParameterError(f'{name} must be > 0 s, got {changes[name]!r}')
        except (GiwcPlannerError, TypeError, ValueError) as err:
            self.get_logger().error(f'rejected parameter change {changes}: {err}')
            return SetParametersResult(successful=False, reason=str(err))
        with self._lock:
            self._pending_settings = settings
            if 'pairing_timeout' in changes:
                self._pairer.timeout_s = float(changes['pairing_timeout'])
        self.get_logger().info(f'parameters changed: {changes} (used from the next plan)')
        return SetParametersResult(successful=True)

    def _limits(self) -> PlannerSettings:
        """Return the settings the next plan will use (limits apply to inputs at once)."""
        with self._lock:
            return self._pending_settings or self._settings

    # ------------------------------------------------------------------ status
    def publish_status(self, level: str, event: str, message: str, stamp_ns: int = 0,
                       recorder: Optional[TopicRecorder] = None, flush: bool = False,
                       **values):
        """
        Record, then publish a ``planner_status`` message; log it at a matching level.

        With ``flush``, the run's bag is pushed to disk before the status goes out, so a
        subscriber that saw the status can rely on the bag holding everything up to it.
        """
        now_ns = self.get_clock().now().nanoseconds
        values = dict({'event': event, 'sequence_stamp': stamp_ns}, **values)
        status = make_status(level, message, values, now_ns)
        self._record(recorder, 'planner_status', status, now_ns, flush)
        self._output_publishers['planner_status'].publish(status)
        # One call site per severity: rclpy refuses a call site changing its severity.
        text = f'[{event}] {message}'
        if level == 'ok':
            self.get_logger().info(text)
        elif level == 'warn':
            self.get_logger().warning(text)
        else:
            self.get_logger().error(text)

    # ------------------------------------------------------------------ recording
    def _open_run(self, label: str) -> Optional[TopicRecorder]:
        if not self._param('record'):
            return None
        try:
            root = self._param('record_dir')
            os.makedirs(root, exist_ok=True)
            recorder = TopicRecorder(make_run_directory(root, label))
        except (OSError, RecordingError) as err:
            self._recording_failed(err)
            return None
        with self._lock:
            self._recorders[id(recorder)] = recorder
        return recorder

    def _record(self, recorder: Optional[TopicRecorder], topic: str, message, log_ns: int,
                flush: bool = False):
        if recorder is None:
            return
        try:
            with self._lock:
                if id(recorder) in self._recorders:
                    recorder.record(topic, message, log_ns)
                    if flush:
                        recorder.flush()
        except RecordingError as err:
            self._recording_failed(err)

    def _close_run(self, recorder: Optional[TopicRecorder]):
        if recorder is None:
            return
        with self._lock:
            self._recorders.pop(id(recorder), None)
            try:
                recorder.close()
            except RecordingError as err:
                self._recording_failed(err)

    def _recording_failed(self, error: Exception):
        self._recording_ok = False
        now_ns = self.get_clock().now().nanoseconds
        self._output_publishers['planner_status'].publish(make_status(
            'warn', f'recording failed, planning continues without it: {error}',
            {'event': 'recording_error'}, now_ns))
        self.get_logger().warning(f'recording failed, planning continues without it: {error}')

    def close_recordings(self):
        """Finish every open bag (called on shutdown)."""
        with self._lock:
            recorders = list(self._recorders.values())
            self._recorders.clear()
        for recorder in recorders:
            try:
                recorder.close()
            except RecordingError as err:
                self.get_logger().error(f'could not finish {recorder.path}: {err}')

    # ------------------------------------------------------------------ inputs
    def poses_callback(self, message: PoseArray):
        """Pair a PoseArray half with its dims by stamp."""
        stamp_ns = stamp_to_ns(message.header.stamp)
        receive_ns = self.get_clock().now().nanoseconds
        pair = self._pairer.add_poses(stamp_ns, (message, receive_ns), time.monotonic())
        if pair is not None:
            self._accept(stamp_ns, *pair)

    def dims_callback(self, message: Float64MultiArray):
        """Pair a dims half with its PoseArray by the stamp in its header slots."""
        receive_ns = self.get_clock().now().nanoseconds
        stamp_ns = dims_stamp_ns(message)
        if stamp_ns is None:
            try:  # unpairable: say what is wrong with it
                decode_dims_message(message, self._limits().max_surfaces)
                reason = 'no valid stamp in its header slots'
            except GiwcPlannerError as err:
                reason = str(err)
            self.publish_status('error', 'rejected',
                                f'contact_sequence/dims rejected before pairing: {reason} '
                                '(see msg_defs/ContactSequence.md)', reason='bad_input')
            return
        pair = self._pairer.add_dims(stamp_ns, (message, receive_ns), time.monotonic())
        if pair is not None:
            self._accept(stamp_ns, *pair)

    def com_state_callback(self, message: Odometry):
        """Keep the latest CoM state (used as start when fresh)."""
        self._com_state = (message, time.monotonic())

    def expiry_timer_callback(self):
        """Warn about unpaired halves that expired."""
        for kind, stamp_ns in self._pairer.expire(time.monotonic()):
            partner = 'dims' if kind == 'poses' else 'poses'
            self.publish_status('warn', 'expired',
                                f'{kind} half of sequence {stamp_ns} expired without its '
                                f'{partner} half', stamp_ns, reason='unpaired')

    def _accept(self, stamp_ns: int, poses_item, dims_item):
        (poses, poses_ns), (dims, dims_ns) = poses_item, dims_item
        messages = [('contact_sequence', poses, poses_ns),
                    ('contact_sequence/dims', dims, dims_ns)]
        recorder = self._open_run(f'seq_{stamp_ns}')
        for topic, message, log_ns in messages:
            self._record(recorder, topic, message, log_ns)
        try:
            sequence = decode_sequence_messages(
                poses, dims, max_surfaces=self._limits().max_surfaces,
                expected_frame=self._param('frame_id'), name=f'seq_{stamp_ns}')
        except GiwcPlannerError as err:
            self.publish_status('error', 'rejected', f'sequence {stamp_ns} rejected: {err}',
                                stamp_ns, recorder, reason=failure_status(err))
            self._close_run(recorder)
            return
        job = PlanJob(sequence, stamp_ns, messages, recorder)
        self.publish_status('ok', 'accepted',
                            f'sequence {stamp_ns} accepted: {len(sequence.phases)} surfaces, '
                            f'{sequence.duration:.2f} s', stamp_ns, recorder, flush=True,
                            surfaces=len(sequence.phases))
        self.worker.submit(job)

    def replan_callback(self, request, response):
        """Re-plan the last accepted sequence (``~/replan``)."""
        job = self._last_job
        if job is None:
            response.success = False
            response.message = 'no sequence has been accepted yet'
            return response
        recorder = self._open_run(f'replan_{job.stamp_ns}')
        for topic, message, log_ns in job.messages:
            self._record(recorder, topic, message, log_ns)
        self.worker.submit(PlanJob(job.sequence, job.stamp_ns, job.messages, recorder,
                                   reason='replan request'))
        response.success = True
        response.message = f'replanning sequence {job.stamp_ns}'
        return response

    # ------------------------------------------------------------------ planning
    def _fresh_start(self, recorder: Optional[TopicRecorder]):
        state = self._com_state
        if state is None:
            return None, None
        message, received = state
        if time.monotonic() - received > self._param('com_state_timeout'):
            return None, None
        if message.header.frame_id not in ('', self._param('frame_id')):
            self.get_logger().warning(
                f'com_state in frame {message.header.frame_id!r}, not the planning frame '
                f'{self._param("frame_id")!r}: ignored')
            return None, None
        position = message.pose.pose.position
        velocity = message.twist.twist.linear
        self._record(recorder, 'com_state', message, self.get_clock().now().nanoseconds)
        return (np.array([position.x, position.y, position.z]),
                np.array([velocity.x, velocity.y, velocity.z]))

    def _plan_job(self, job: PlanJob, generation: int):
        with self._lock:
            if self._pending_settings is not None:
                self._settings, self._pending_settings = self._pending_settings, None
                self.planner.set_settings(self._settings)
        self._last_job = job
        start, start_velocity = self._fresh_start(job.recorder)
        begin = time.perf_counter()
        try:
            plan = self.planner.plan(job.sequence, start=start, start_velocity=start_velocity)
        except GiwcPlannerError as err:
            self.publish_status('error', 'failed', f'sequence {job.stamp_ns}: no plan: {err}',
                                job.stamp_ns, job.recorder, reason=failure_status(err),
                                **_failure_values(err))
            self._close_run(job.recorder)
            return
        if self.worker.is_superseded(generation):
            self.publish_status('warn', 'superseded',
                                f'sequence {job.stamp_ns}: plan dropped, a newer sequence '
                                'arrived during the solve', job.stamp_ns, job.recorder)
            self._close_run(job.recorder)
            return
        now_ns = self.get_clock().now().nanoseconds
        frame = self._param('frame_id')
        outputs = dict(plan_to_messages(plan, job.sequence, frame, now_ns))
        for topic, message in outputs.items():
            self._output_publishers[topic].publish(message)
            self._record(job.recorder, topic, message, now_ns)
        self.publish_status(
            'ok', 'planned', f'sequence {job.stamp_ns}: planned {plan.num_steps} steps in '
            f'{time.perf_counter() - begin:.3f} s ({job.reason}'
            f'{", from com_state" if start is not None else ""})', job.stamp_ns, job.recorder,
            plan_time_s=f'{time.perf_counter() - begin:.6f}', **messages.plan_summary(plan))
        self._close_run(job.recorder)

    def _drop_job(self, job: PlanJob, generation: int):
        self.publish_status('warn', 'coalesced', f'sequence {job.stamp_ns} replaced by a '
                            'newer one before planning', job.stamp_ns, job.recorder)
        self._close_run(job.recorder)

    def _job_crashed(self, job: PlanJob, generation: int, error: BaseException):
        self.publish_status('error', 'failed', f'sequence {job.stamp_ns}: internal error '
                            f'{type(error).__name__}: {error}', job.stamp_ns, job.recorder,
                            reason='internal_error')
        self._close_run(job.recorder)


def _failure_values(error: GiwcPlannerError) -> Dict[str, object]:
    """Return status key/values locating a failure (stance, step, constraint family)."""
    values = {}
    if hasattr(error, 'stance_index'):
        values['stance'] = error.stance_index
    worst = getattr(error, 'worst', None)
    if worst:
        values.update(family=worst.get('family'), step=worst.get('step'),
                      stance=worst.get('stance'))
    if getattr(error, 'return_status', ''):
        values['return_status'] = error.return_status
    return values


def main(args=None):
    """Run planner_node until Ctrl-C or SIGTERM; always finish the recordings."""
    rclpy.init(args=args)
    node = None
    try:
        node = PlannerNode()
        # Callbacks only convert and queue (plans run on the node's worker thread), so one
        # executor thread suffices; with rclpy's MultiThreadedExecutor, messages arriving
        # back to back waited up to a second for their callback.
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        executor.spin()
    except KeyboardInterrupt:
        pass
    except ExternalShutdownException:
        sys.exit(1)
    finally:
        if node is not None:
            node.worker.stop()
            node.close_recordings()
            node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
