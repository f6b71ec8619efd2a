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
planner_node: the GIWC CoM planner on ROS 2 topics, re-planning in the loop.

Topics (relative names: they follow the namespace and remaps; QoS in
:mod:`giwc_planner.formats.topics`, each overridable with ``qos_overrides.<topic>.*``):

- in: ``contact_sequence`` (``geometry_msgs/PoseArray``) and ``contact_sequence/dims``
  (``std_msgs/Float64MultiArray``), paired by stamp (``msg_defs/ContactSequence.md``);
  ``com_state`` (``nav_msgs/Odometry``, best effort: the measured CoM state,
  :mod:`giwc_planner.formats.com_state`);
- out (latched): ``com_path``, ``com_trajectory``, ``contact_markers``, stamped in absolute
  time (the sequence's stamp plus the plan's start); ``planner_status`` and
  ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``);
- service ``~/replan`` (``std_srvs/Trigger``): re-plan the last accepted sequence from now.

Plans run in a supervised planning process (:class:`giwc_planner.runtime.PlanningService`
around :class:`giwc_planner.online.session.OnlineSession`): at most one runs and one waits,
the newest request wins, a plan that crashes, runs past ``plan_timeout`` or takes too much
memory is reported ``failed`` and the process is replaced. Callbacks only check, convert and
queue. Every sequence is recorded to its own MCAP bag with its re-plans
(:mod:`giwc_planner.ros.run_recording`). Parameters: :mod:`giwc_planner.ros.parameters`.

This module holds no math.
"""

from dataclasses import dataclass
import functools
import gc
import math
import signal
import sys
import threading
import time
import traceback
from typing import Dict, Hashable, Optional, Tuple
import zlib

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException,
                              ParameterException)
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger

from .conversion import message_class
from .messages import (decode_dims_message, decode_sequence_messages, dims_stamp_ns,
                       stamp_to_ns)
from .parameters import check_node_parameter, declarations, NODE_PARAMETERS
from .plan_messages import make_status, plan_to_messages
from .qos import to_profile, topic_profile
from .run_recording import RunRecording
from ..exceptions import EncodingError, failure_status, GiwcPlannerError, ParameterError
from ..formats import messages
from ..formats.com_state import ComState, make_com_state, MAX_ODOMETRY_BYTES, staleness
from ..formats.encoding import DIMS_TOPIC, max_serialized_bytes, POSES_TOPIC
from ..formats.pairing import PAIRED, SequencePairer, SUPERSEDED
from ..formats.plan_cdr import SERIALIZERS
from ..formats.topics import DIAGNOSTICS_TOPIC, PLAN_TOPICS, RELIABLE, TOPICS
from ..geometry.schedule import compute_stance_schedule, ContactSequence
from ..online.requests import PlanRequest
from ..recording import InputMessage, qos_profiles_yaml_from_endpoints, RecordingLimits
from ..runtime import JobResult, PlanningService
from ..settings import settings_from_parameters

#: The planning process's object: :class:`giwc_planner.online.session.OnlineSession`.
SESSION_FACTORY = ('giwc_planner.online.session', 'OnlineSession')
#: Period of the housekeeping timer (pairing expiry, diagnostics summary) [s], steady clock.
HOUSEKEEPING_PERIOD_S = 0.1
#: Shortest interval between two warnings of one kind (stale or bad com_state) [s].
WARNING_THROTTLE_S = 1.0
#: A callback slower than this is counted as slow [s].
SLOW_CALLBACK_S = 0.05
#: Re-plans publish ``contact_markers`` at most this often [s] (plans of new sequences
#: always): markers are for people and cost more than the trajectory a controller tracks.
MARKER_PERIOD_S = 0.5
#: Callbacks of the planning service's delivery thread (not executor callbacks: they may
#: take longer than SLOW_CALLBACK_S without delaying any input).
DELIVERY_CALLBACKS = ('result', 'coalesced')
#: Unpaired halves reported one by one per housekeeping pass; the rest in one status.
EXPIRED_REPORTS = 4
#: Halves of different sequences waiting at once (per kind).
PAIRING_CAPACITY = 8
#: A sequence's bag is finished once no plan of it has been queued or running for this
#: long [s] (also when a new sequence comes, and at shutdown); a later re-plan opens a new
#: bag of that sequence, with its inputs again.
BAG_IDLE_S = 1.0


@dataclass(frozen=True, eq=False)
class AcceptedSequence:
    """The sequence being planned: its key, stamp [ns] and contents."""

    key: Hashable
    stamp_ns: int
    sequence: ContactSequence
    inputs: Tuple[InputMessage, ...] = ()

    @property
    def end_ns(self) -> int:
        """Return the absolute time of the sequence's end [ns]."""
        return self.stamp_ns + int(round(self.sequence.duration * 1e9))


@dataclass(frozen=True, eq=False)
class JobContext:
    """What the node remembers about a submitted plan job (stays in this process)."""

    trigger: str
    key: Hashable
    stamp_ns: int
    sequence: ContactSequence
    submitted: float
    from_state: bool


def timed(name: str):
    """Decorate a callback: its wall and thread CPU time go into the callback statistics."""
    def decorate(callback):
        @functools.wraps(callback)
        def wrapper(self, *args):
            begin, begin_cpu = time.perf_counter(), time.thread_time()
            try:
                return callback(self, *args)
            except Exception as error:  # noqa: B902 - no input may stop the executor
                self._callback_failed(name, error)
                return args[-1] if name == 'replan_service' else None
            finally:
                self._callback_done(name, time.perf_counter() - begin,
                                    time.thread_time() - begin_cpu)
        return wrapper
    return decorate


class PlannerNode(Node):
    """ROS 2 node around the planning process; see the module docstring."""

    def __init__(self, **kwargs):
        super().__init__('planner_node', **kwargs)
        self._declare()
        values = {name: self.get_parameter(name).value for name in declarations()}
        for name in NODE_PARAMETERS:
            check_node_parameter(name, values[name])
        self._values = values
        self._settings = settings_from_parameters(values)
        self._lock = threading.Lock()
        self._counts: Dict[str, float] = dict.fromkeys((
            'halves_received', 'sequences_accepted', 'sequences_rejected', 'inputs_rejected',
            'plans',
            'replans', 'failures', 'superseded', 'coalesced', 'message_gaps',
            'states_ignored', 'states_stale', 'slow_callbacks', 'callback_errors',
            'recording_errors', 'excerpts_dropped', 'late_plans'), 0)
        self._callback_max_s: Dict[str, float] = {}  # wall time [s], by callback name
        self._callback_cpu_max_s: Dict[str, float] = {}  # its thread's CPU time [s]
        self._last_sequence_number: Dict[str, int] = {}
        self._warned: Dict[str, float] = {}
        self._last_outcome = ('ok', 'no plan yet')
        self._sequence: Optional[AcceptedSequence] = None
        self._state: Optional[ComState] = None
        self._state_input: Optional[InputMessage] = None
        self._pairer = SequencePairer(values['pairing_timeout'], PAIRING_CAPACITY)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)
        self._next_summary = 0.0
        self._outstanding = 0
        self._last_activity = time.monotonic()
        self._markers_at = -math.inf
        self._ready_pid: Optional[int] = None  # the planning process last logged as ready

        overrides = QoSOverridingOptions.with_default_policies()
        self._outputs = {
            name: self.create_publisher(message_class(TOPICS[name].type_name), name,
                                        topic_profile(name), qos_overriding_options=overrides)
            for name in PLAN_TOPICS + ('planner_status',)}
        self._diagnostics = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC,
                                                  to_profile(RELIABLE))
        self._inputs = {
            POSES_TOPIC: self.create_subscription(
                PoseArray, POSES_TOPIC, self._poses_callback, topic_profile(POSES_TOPIC),
                qos_overriding_options=overrides, raw=True),
            DIMS_TOPIC: self.create_subscription(
                Float64MultiArray, DIMS_TOPIC, self._dims_callback, topic_profile(DIMS_TOPIC),
                qos_overriding_options=overrides, raw=True),
            'com_state': self.create_subscription(
                Odometry, 'com_state', self._com_state_callback, topic_profile('com_state'),
                qos_overriding_options=overrides, raw=True),
        }
        self._names = {name: sub.topic_name for name, sub in self._inputs.items()}
        self._names.update({name: pub.topic_name for name, pub in self._outputs.items()})
        # What each output offers (after QoS overrides), as its bag topic records it.
        self._output_qos = {name: qos_profiles_yaml_from_endpoints([pub.qos_profile])
                            for name, pub in self._outputs.items()}
        self.create_service(Trigger, '~/replan', self._replan_service)
        self.create_timer(HOUSEKEEPING_PERIOD_S, self._housekeeping, clock=self._steady)
        self._replan_timer = None
        self._set_replan_rate(values['replan_rate'])

        self._recording: Optional[RunRecording] = None
        if values['record']:
            self._recording = self._open_recording()
        self._service = PlanningService(
            SESSION_FACTORY, (self._settings,), on_result=self._on_result,
            on_coalesced=self._on_coalesced, plan_timeout=values['plan_timeout'],
            memory_limit_bytes=values['plan_memory_limit'] or None,
            name='giwc_planner')
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.get_logger().info(
            f'planner_node ready: frame {values["frame_id"]!r}, formulation '
            f'{self._settings.formulation!r}, horizon {self._settings.horizon:g} s, '
            f'replan_rate {values["replan_rate"]:g} Hz, inputs '
            f'{self._names[POSES_TOPIC]} + {self._names[DIMS_TOPIC]}, recording '
            f'{"to " + values["record_dir"] if values["record"] else "off"}')

    # ------------------------------------------------------------------ parameters
    def _declare(self):
        for name, (default, descriptor) in declarations().items():
            if isinstance(default, float) or (isinstance(default, list) and default
                                              and isinstance(default[0], float)):
                descriptor.dynamic_typing = True  # 50 as well as 50.0 in a params file
            self.declare_parameter(name, default, descriptor)

    def _check_parameters(self, parameters) -> SetParametersResult:
        """Validate a change of our parameters before it is applied (reason if not)."""
        changes = {p.name: p.value for p in parameters if p.name in self._values}
        if not changes:
            return SetParametersResult(successful=True)
        try:
            for name, value in changes.items():
                if name in NODE_PARAMETERS:
                    check_node_parameter(name, value)
            settings_from_parameters(dict(self._values, **changes))
        except (GiwcPlannerError, TypeError, ValueError) as error:
            self.get_logger().error(f'rejected parameter change {changes}: {error}')
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters):
        """Apply accepted changes: planner settings from the next plan, node ones at once."""
        changes = {p.name: p.value for p in parameters if p.name in self._values}
        if not changes:
            return
        self._values.update(changes)
        settings = settings_from_parameters(self._values)
        if settings != self._settings:
            self._settings = settings
            self._service.set_settings(settings)
        if 'pairing_timeout' in changes:
            self._pairer.timeout_s = float(changes['pairing_timeout'])
        if 'plan_timeout' in changes:
            self._service.plan_timeout = float(changes['plan_timeout'])
        if 'replan_rate' in changes:
            self._set_replan_rate(changes['replan_rate'])
        if 'record' in changes:
            if changes['record'] and self._recording is None:
                self._recording = self._open_recording()
            elif self._recording is not None:
                if not changes['record']:
                    self._recording.end()
                self._recording.enabled = bool(changes['record'])
        self.publish_status('ok', 'parameters', f'parameters changed: {changes} (planner '
                            'settings apply from the next plan)')

    def _open_recording(self, key: Hashable = None) -> Optional[RunRecording]:
        """Start recording to ``record_dir``; on failure report it and plan without."""
        try:
            return RunRecording(self, self._values['record_dir'],
                                RecordingLimits.from_parameters(self._values),
                                self._recording_failed,
                                lambda count: self._count('excerpts_dropped', count))
        except (GiwcPlannerError, OSError) as error:
            self._count('recording_errors')
            self.publish_status('warn', 'recording_error', f'recording failed, planning '
                                f'continues without it: {error}', key)
            return None

    def _set_replan_rate(self, rate: float):
        if self._replan_timer is not None:
            self.destroy_timer(self._replan_timer)
            self._replan_timer = None
        if rate > 0.0:
            self._replan_timer = self.create_timer(1.0 / rate, self._replan_tick)

    # ------------------------------------------------------------------ status
    def _now_ns(self) -> int:
        return self.get_clock().now().nanoseconds

    def _count(self, name: str, amount: float = 1):
        with self._lock:
            self._counts[name] = self._counts.get(name, 0) + amount

    def _callback_done(self, name: str, seconds: float, cpu_seconds: float):
        """Count a callback's wall time [s] and its thread's CPU time [s] in it."""
        with self._lock:
            if seconds > self._callback_max_s.get(name, 0.0):
                self._callback_max_s[name] = seconds
            if cpu_seconds > self._callback_cpu_max_s.get(name, 0.0):
                self._callback_cpu_max_s[name] = cpu_seconds
            slow = seconds > SLOW_CALLBACK_S and name not in DELIVERY_CALLBACKS
            if slow:
                self._counts['slow_callbacks'] += 1
        if slow:
            self.get_logger().warning(f'{name} callback took {seconds * 1e3:.1f} ms',
                                      throttle_duration_sec=WARNING_THROTTLE_S)

    def _callback_failed(self, name: str, error: Exception):
        """Report a callback's unexpected exception; the node goes on."""
        self._count('callback_errors')
        self.get_logger().error(f'{name} callback failed (node continues): '
                                f'{traceback.format_exc()}')
        try:
            self.publish_status('error', 'internal_error', f'{name} callback failed: '
                                f'{type(error).__name__}: {error}', reason='internal_error')
        except Exception:  # noqa: B902 - reporting must not raise either
            pass

    def _load_values(self) -> Dict[str, object]:
        """Return the load counters for status values (coalesced, gaps, pairing, ...)."""
        with self._lock:
            values = {key: int(value) for key, value in self._counts.items()}
            executor = {k: v for k, v in self._callback_max_s.items()
                        if k not in DELIVERY_CALLBACKS}
            slowest = max(executor, key=executor.__getitem__, default='')
            values['callback_max_ms'] = round(1e3 * executor.get(slowest, 0.0), 3)
            values['callback_slowest'] = slowest
            values['callback_cpu_max_ms'] = round(1e3 * max(
                (v for k, v in self._callback_cpu_max_s.items() if k not in DELIVERY_CALLBACKS),
                default=0.0), 3)
            values['publish_max_ms'] = round(1e3 * max(
                (v for k, v in self._callback_max_s.items() if k in DELIVERY_CALLBACKS),
                default=0.0), 3)
        pairing = self._pairer.counts
        values.update({f'pairing_{key}': value for key, value in pairing.items()})
        return values

    def publish_status(self, level: str, event: str, message: str, key: Hashable = None,
                       stamp_ns: int = 0, log: str = 'info', flush: bool = False,
                       **values):
        """
        Publish a status on ``planner_status`` and ``/diagnostics``; record and log it.

        ``key`` names the sequence bag the status goes into (None: not recorded). With
        ``flush``, the bag is pushed to disk before the status goes out, so whoever saw the
        status can rely on the bag holding everything up to it.
        """
        now_ns = self._now_ns()
        values = dict({'event': event, 'sequence_stamp': stamp_ns}, **values)
        status = make_status(level, message, values, now_ns, hardware_id='giwc_planner',
                             name=self.get_fully_qualified_name())
        data = serialize_message(status)
        if key is not None and self._recording is not None:
            self._recording.write(key, self._names['planner_status'],
                                  TOPICS['planner_status'].type_name, data, now_ns,
                                  self._output_qos['planner_status'])
            if flush:
                self._recording.flush()
        self._outputs['planner_status'].publish(data)
        self._diagnostics.publish(data)
        text = f'[{event}] {message}'
        # One call site per severity: rclpy refuses a call site changing its severity.
        if level == 'error':
            self.get_logger().error(text)
        elif level == 'warn':
            self.get_logger().warning(text)
        elif log == 'debug':
            self.get_logger().debug(text)
        else:
            self.get_logger().info(text)

    def _throttled(self, kind: str) -> bool:
        """Return True if a warning of ``kind`` was given less than the throttle ago."""
        now = time.monotonic()
        with self._lock:
            if now - self._warned.get(kind, -1e9) < WARNING_THROTTLE_S:
                return True
            self._warned[kind] = now
            return False

    def _recording_failed(self, text: str):
        self._count('recording_errors')
        if not self._throttled('recording'):
            self.publish_status('warn', 'recording_error',
                                f'recording failed, planning continues: {text}')

    # ------------------------------------------------------------------ inputs
    def _count_gaps(self, topic: str, info) -> None:
        """
        Count messages lost before the callback: gaps in the publisher's sequence numbers.

        rclpy passes the message info because the callbacks take two arguments. With
        several publishers on a topic the numbers interleave; a number going back starts
        the count again, so the count is a lower bound of what one publisher lost.
        """
        number = info.get('publication_sequence_number', 0) if isinstance(info, dict) else 0
        if not number:
            return
        last = self._last_sequence_number.get(topic)
        self._last_sequence_number[topic] = number
        if last is not None and number > last + 1:
            self._count('message_gaps', number - last - 1)

    def _reject(self, topic: str, data: bytes, log_ns: int, reason: str,
                stamp_ns: int = 0, event: str = 'rejected'):
        """Report a rejected input (status, log) and record a bounded excerpt of it."""
        self._count('inputs_rejected')
        word = reason.split(':', 1)[0]
        if self._recording is not None:
            self._recording.write_rejected(self._names[topic], TOPICS[topic].type_name, data,
                                           log_ns, reason, stamp_ns or None)
        self.publish_status('error', event, f'{topic} rejected: {reason} (see '
                            'msg_defs/ContactSequence.md)', stamp_ns=stamp_ns, reason=word,
                            topic=self._names[topic], size_bytes=len(data))

    def _read_half(self, topic: str, data: bytes, info, now_ns: int):
        """Size-check and deserialize a sequence half; return (message, stamp) or None."""
        self._count_gaps(topic, info)
        limit = max_serialized_bytes(topic, self._settings.max_surfaces)
        if len(data) > limit:
            self._reject(topic, data, now_ns, f'message_too_large: {len(data)} bytes, more '
                         f'than the {limit} bytes a sequence of max_surfaces '
                         f'{self._settings.max_surfaces} can take')
            return None
        try:
            message = deserialize_message(data, PoseArray if topic == POSES_TOPIC
                                          else Float64MultiArray)
            stamp_ns = stamp_to_ns(message.header.stamp) if topic == POSES_TOPIC \
                else dims_stamp_ns(message)
            if stamp_ns is None:  # unpairable: say what is wrong with it
                decode_dims_message(message, self._settings.max_surfaces)
                raise EncodingError('bad_input: no valid stamp in the dims header slots')
        except EncodingError as error:
            text = str(error)
            self._reject(topic, data, now_ns, text if ':' in text.split(' ')[0]
                         else f'bad_input: {text}')
            return None
        except Exception as error:  # noqa: B902 - a malformed CDR buffer
            self._reject(topic, data, now_ns, f'bad_input: not a valid CDR message: {error}')
            return None
        return message, stamp_ns

    @timed('contact_sequence')
    def _poses_callback(self, data: bytes, info: dict):
        self._on_half('poses', POSES_TOPIC, data, info)

    @timed('contact_sequence/dims')
    def _dims_callback(self, data: bytes, info: dict):
        self._on_half('dims', DIMS_TOPIC, data, info)

    def _on_half(self, kind: str, topic: str, data: bytes, info):
        now_ns = self._now_ns()
        self._count('halves_received')
        read = self._read_half(topic, data, info, now_ns)
        if read is None:
            return
        message, stamp_ns = read
        item = InputMessage(self._names[topic], TOPICS[topic].type_name, data, now_ns,
                            self._recording.offered_qos(self._names[topic])
                            if self._recording is not None else None)
        result = self._pairer.offer(kind, stamp_ns, (item, message), now_ns * 1e-9)
        if result.outcome == PAIRED:
            self._accept(stamp_ns, result.poses, result.dims)
        elif result.outcome == SUPERSEDED:
            self._count('superseded')
            if self._recording is not None:  # both halves or neither (the excerpt rate)
                self._recording.write_rejected_inputs(
                    [(half.topic, half.type_name, half.data, half.log_time_ns)
                     for half, _ in sorted((result.poses, result.dims),
                                           key=lambda pair: pair[0].log_time_ns)],
                    f'superseded: sequence {stamp_ns} completed after the newer '
                    f'{result.newer_stamp_ns}', stamp_ns)
            self.publish_status('warn', 'superseded', f'sequence {stamp_ns} completed after '
                                f'the newer sequence {result.newer_stamp_ns}: not planned',
                                stamp_ns=stamp_ns, reason='superseded')

    def _accept(self, stamp_ns: int, poses_item, dims_item):
        (poses, poses_message), (dims, dims_message) = poses_item, dims_item
        settings = self._settings
        if self._values['record'] and self._recording is None:
            self._recording = self._open_recording()  # retried: the disk may be back
        try:
            sequence = decode_sequence_messages(
                poses_message, dims_message, max_surfaces=settings.max_surfaces,
                expected_frame=self._values['frame_id'], name=f'seq_{stamp_ns}')
            compute_stance_schedule(sequence, settings.dt, settings.allow_flight,
                                    settings.max_steps)
        except GiwcPlannerError as error:
            self._count('sequences_rejected')
            reason = failure_status(error)
            if self._recording is not None:  # both halves in one bag
                self._recording.write_rejected_inputs(
                    [(item.topic, item.type_name, item.data, item.log_time_ns)
                     for item in sorted((poses, dims), key=lambda m: m.log_time_ns)],
                    f'{reason}: {error}', stamp_ns)
            self.publish_status('error', 'rejected', f'sequence {stamp_ns} rejected: {error}',
                                stamp_ns=stamp_ns, reason=reason)
            return
        key = (stamp_ns, zlib.crc32(dims.data, zlib.crc32(poses.data)))
        self._sequence = AcceptedSequence(key, stamp_ns, sequence, (poses, dims))
        self._count('sequences_accepted')
        self._submit('sequence')  # first: the plan runs while the bag is written
        self.publish_status('ok', 'accepted', f'sequence {stamp_ns} accepted: '
                            f'{len(sequence.phases)} surfaces, {sequence.duration:.2f} s',
                            key, stamp_ns, flush=True, surfaces=len(sequence.phases))

    @timed('com_state')
    def _com_state_callback(self, data: bytes, info: dict):
        now_ns = self._now_ns()
        self._count_gaps('com_state', info)
        try:
            if len(data) > MAX_ODOMETRY_BYTES:
                raise EncodingError(f'message_too_large: {len(data)} bytes > '
                                    f'{MAX_ODOMETRY_BYTES}')
            try:
                odometry = deserialize_message(data, Odometry)
            except Exception as error:  # noqa: B902 - a malformed CDR buffer
                raise EncodingError(f'bad_input: not a valid CDR message: {error}')
            pose, twist = odometry.pose.pose, odometry.twist.twist.linear
            state = make_com_state(
                stamp_to_ns(odometry.header.stamp), now_ns, odometry.header.frame_id,
                odometry.child_frame_id,
                (pose.position.x, pose.position.y, pose.position.z),
                (pose.orientation.x, pose.orientation.y, pose.orientation.z,
                 pose.orientation.w), (twist.x, twist.y, twist.z),
                self._values['frame_id'])
        except EncodingError as error:
            self._count('states_ignored')
            if not self._throttled('bad_state'):
                text = str(error)
                word = text.split(':', 1)[0] if ':' in text.split(' ')[0] else 'bad_state'
                if self._recording is not None:
                    self._recording.write_rejected(self._names['com_state'],
                                                   TOPICS['com_state'].type_name, data,
                                                   now_ns, text)
                self.publish_status('warn', 'state_ignored', f'com_state ignored: {text}',
                                    reason=word)
            return
        self._state = state
        self._state_input = InputMessage(self._names['com_state'],
                                         TOPICS['com_state'].type_name, data, now_ns)

    # ------------------------------------------------------------------ triggers
    def _fresh_state(self, now_ns: int):
        """Return ``(state, input)`` if the latest com_state is fresh, else a reason."""
        state, item = self._state, self._state_input
        reason = staleness(state, now_ns, self._values['com_state_timeout'])
        if reason is not None:
            return None, reason
        return (state, item), None

    def _submit(self, trigger: str) -> Optional[str]:
        """Queue a plan of the current sequence; return a description of its start."""
        accepted = self._sequence
        if accepted is None:
            return None
        now_ns = self._now_ns()
        fresh, reason = self._fresh_state(now_ns)
        lead = self._values['replan_lead']
        stamp_s = accepted.stamp_ns * 1e-9
        if fresh is not None:
            state, item = fresh
            request = PlanRequest(accepted.key, accepted.sequence, stamp_s,
                                  state.stamp_ns * 1e-9, state.position, state.velocity,
                                  lead + max(now_ns - state.stamp_ns, 0) * 1e-9,
                                  carry_max_s=self._values['com_state_timeout'])
            start = f'com_state at {state.stamp_ns * 1e-9 - stamp_s:.3f} s'
        elif trigger == 'sequence':
            request = PlanRequest(accepted.key, accepted.sequence, stamp_s)
            start = 'the sequence start'
        else:
            request = PlanRequest(accepted.key, accepted.sequence, stamp_s, now_ns * 1e-9,
                                  lead_s=lead)
            start = f'the current plan at {now_ns * 1e-9 - stamp_s:.3f} s ({reason})'
        context = JobContext(trigger, accepted.key, accepted.stamp_ns, accepted.sequence,
                             time.monotonic(), fresh is not None)
        with self._lock:
            self._outstanding += 1
            self._last_activity = time.monotonic()
        self._service.submit('run', (request,), key=accepted.key, context=context)
        # Recording after the submission, off the plan's path: the sequence's bag (opened,
        # or reopened once finished, with its inputs) and the state used.
        self._open_bag(accepted)
        if fresh is not None and self._recording is not None:
            item = fresh[1]
            self._recording.write(accepted.key, item.topic, item.type_name, item.data,
                                  item.log_time_ns, self._recording.offered_qos(item.topic))
        return start

    def _open_bag(self, accepted: AcceptedSequence):
        """Make ``accepted``'s bag the open one (a no-op when it is; thread safe)."""
        if self._recording is not None:
            self._recording.begin(accepted.key, f'seq_{accepted.stamp_ns}', accepted.inputs)

    def _job_done(self):
        with self._lock:
            self._outstanding -= 1
            self._last_activity = time.monotonic()

    @timed('replan_timer')
    def _replan_tick(self):
        accepted = self._sequence
        if accepted is None:
            return
        now_ns = self._now_ns()
        if now_ns >= accepted.end_ns:
            return
        fresh, reason = self._fresh_state(now_ns)
        if fresh is None:
            self._count('states_stale')
            if not self._throttled('stale_state'):
                self.publish_status('warn', 'state_stale', f'periodic re-plan skipped: '
                                    f'{reason}', stamp_ns=accepted.stamp_ns,
                                    reason='stale_state')
            return
        self._submit('timer')

    @timed('replan_service')
    def _replan_service(self, request, response):
        """``~/replan``: re-plan the last accepted sequence from now."""
        accepted = self._sequence
        if accepted is None:
            response.success = False
            response.message = 'no sequence has been accepted yet'
            return response
        start = self._submit('service')
        response.success = True
        response.message = f'replanning sequence {accepted.stamp_ns} from {start}'
        return response

    # ------------------------------------------------------------------ results
    @timed('coalesced')
    def _on_coalesced(self, result: JobResult):
        """Count a waiting job replaced by a newer one (the service's delivery thread)."""
        self._job_done()
        self._count('coalesced')
        context: JobContext = result.context
        current = self._sequence
        if context.trigger == 'sequence' and (current is None or current.key != context.key):
            self.publish_status('warn', 'superseded', f'sequence {context.stamp_ns} replaced '
                                'by a newer one before it was planned', context.key,
                                context.stamp_ns, reason='superseded')

    @timed('result')
    def _on_result(self, result: JobResult):
        """Publish a plan or report its failure (the service's delivery thread)."""
        self._job_done()
        context: JobContext = result.context
        latency_ms = round(1e3 * (time.monotonic() - context.submitted), 3)
        if not result.ok:
            self._count('failures')
            word = result.status
            values = _failure_values(result.error) if result.error is not None else {}
            self._last_outcome = ('error', f'{word}: {result.message}')
            if context.trigger == 'timer' and self._throttled('replan_failed'):
                return
            self.publish_status('error', 'failed', f'sequence {context.stamp_ns}: no plan '
                                f'({context.trigger}): {word}: {result.message}', context.key,
                                context.stamp_ns, reason=word, trigger=context.trigger,
                                latency_ms=latency_ms, **values, **self._load_values())
            return
        reply = result.value
        current = self._sequence
        if current is None or current.key != reply.key:
            self._count('superseded')
            self.publish_status('warn', 'superseded', f'sequence {context.stamp_ns}: plan '
                                'dropped, a newer sequence was accepted meanwhile',
                                context.key, context.stamp_ns, reason='superseded')
            return
        plan = reply.plan
        start_ns = context.stamp_ns + int(round(plan.start_time_s * 1e9))
        frame = self._values['frame_id']
        now_ns = self._now_ns()
        replan = reply.kind == 'replan'
        topics = PLAN_TOPICS
        now = time.monotonic()
        if replan and now - self._markers_at < MARKER_PERIOD_S:
            topics = tuple(t for t in PLAN_TOPICS if t != 'contact_markers')
        else:
            self._markers_at = now
        # The trajectory and path written straight to CDR, the markers through messages.
        outputs = [(topic, SERIALIZERS[topic](plan, frame, start_ns)) for topic in topics
                   if topic in SERIALIZERS]
        others = [topic for topic in topics if topic not in SERIALIZERS]
        if others:
            outputs += [(topic, serialize_message(message)) for topic, message
                        in plan_to_messages(plan, context.sequence, frame, start_ns, others)]
        for topic, data in outputs:  # all out first, then recorded
            self._outputs[topic].publish(data)
        # Ahead of its first step (>= 0), or late: the robot has begun that step on another
        # plan, and the next re-plans carry the state along one it did not execute.
        lead_ms = (start_ns - self._now_ns()) * 1e-6
        if replan and lead_ms < 0.0:
            self._count('late_plans')
            if not self._throttled('late_plan'):
                self.get_logger().warning(
                    f'sequence {context.stamp_ns}: re-plan published {-lead_ms:.1f} ms after '
                    f'its start (t = {plan.start_time_s:.3f} s; planned in '
                    f'{result.run_time_s * 1e3:.1f} ms): raise replan_lead (now '
                    f'{self._values["replan_lead"]:g} s) or lower replan_rate (late_plans '
                    'counts them)')
        if self._recording is not None:
            self._open_bag(current)  # in case the result came before the executor opened it
            for topic, data in outputs:
                self._recording.write(context.key, self._names[topic], TOPICS[topic].type_name,
                                      data, now_ns, self._output_qos[topic])
        self._count('replans' if replan else 'plans')
        self._last_outcome = ('ok', f'{reply.kind} of sequence {context.stamp_ns}')
        event = 'replanned' if replan else 'planned'
        self.publish_status(
            'ok', event, f'sequence {context.stamp_ns}: {reply.kind} of {plan.num_steps} '
            f'steps from t = {plan.start_time_s:.3f} s ({context.trigger}'
            f'{", from com_state" if context.from_state else ""}) in '
            f'{result.run_time_s * 1e3:.1f} ms', context.key, context.stamp_ns,
            log='debug' if replan else 'info', kind=reply.kind, trigger=context.trigger,
            start_time_s=f'{plan.start_time_s:.6f}', plan_stamp=start_ns,
            terminal=plan.terminal, plan_time_s=f'{result.run_time_s:.6f}',
            planner_time_s=f'{result.child_time_s:.6f}',
            latency_ms=latency_ms, lead_ms=f'{lead_ms:.3f}', **messages.plan_summary(plan),
            **self._load_values())

    # ------------------------------------------------------------------ housekeeping
    @timed('housekeeping')
    def _housekeeping(self):
        now_ns = self._now_ns()
        ready = self._service.ready_process()
        if ready is not None and ready[0] != self._ready_pid:
            self._ready_pid = ready[0]
            self.get_logger().info(f'planning process {ready[0]} ready: its start-up took '
                                   f'{ready[1]:.2f} s (interpreter, imports, planner)')
        dropped = self._pairer.expire(now_ns * 1e-9)
        for kind, stamp_ns in dropped[:EXPIRED_REPORTS]:
            partner = 'dims' if kind == 'poses' else 'poses'
            self.publish_status('warn', 'expired', f'{kind} half of sequence {stamp_ns} '
                                f'expired without its {partner} half within pairing_timeout '
                                f'{self._pairer.timeout_s:g} s (or was dropped for newer '
                                'ones)', stamp_ns=stamp_ns, reason='unpaired')
        if len(dropped) > EXPIRED_REPORTS:
            self.publish_status('warn', 'expired', f'{len(dropped) - EXPIRED_REPORTS} more '
                                'unpaired halves expired or were dropped (see pairing_* '
                                'counts)', reason='unpaired', count=len(dropped) - EXPIRED_REPORTS)
        now = time.monotonic()
        recording = self._recording
        if recording is not None and recording.key is not None:
            with self._lock:
                idle = self._outstanding == 0 and now - max(
                    self._last_activity, recording.last_write_s) > BAG_IDLE_S
            if idle:
                recording.end(wait=False)  # finished on the recorder's thread
        if recording is not None:
            recording.report_errors()  # failures of bags finished in the background
        period = self._values['diagnostics_period']
        if period > 0.0 and now >= self._next_summary:
            self._next_summary = now + period
            self._publish_summary(now_ns)

    def _publish_summary(self, now_ns: int):
        """Publish the periodic summary on ``/diagnostics`` (not recorded)."""
        level, text = self._last_outcome
        stats = self._service.stats()
        values = self._load_values()
        values.update(planning_process_pid=stats.child_pid or '',
                      planning_process_restarts=stats.restarts,
                      planning_process_rss_bytes=stats.child_rss_bytes or 0,
                      busy=stats.busy, pending=stats.pending,
                      sequence_stamp=self._sequence.stamp_ns if self._sequence else 0)
        self._diagnostics.publish(make_status(level, f'summary: {text}', values, now_ns,
                                              hardware_id='giwc_planner',
                                              name=self.get_fully_qualified_name()))

    def shutdown(self, timeout: float = 2.0):
        """Stop the planning process and finish the open bag."""
        self._service.shutdown(timeout)
        if self._recording is not None:
            self._recording.close()


def _failure_values(error: BaseException) -> Dict[str, object]:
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
    """Run planner_node until Ctrl-C or SIGTERM (exit 0); bad parameters exit 2."""
    if signal.getsignal(signal.SIGINT) is signal.SIG_IGN:
        # Inherited ignored (a background job of a script): a ROS node stops on SIGINT,
        # which is what ros2 launch sends it.
        signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        rclpy.init(args=args)
    except Exception as error:  # noqa: B902 - rcl's parse errors (params file, arguments)
        print(f'planner_node: error: {str(error).splitlines()[0] if str(error) else error}',
              file=sys.stderr)
        sys.exit(2)
    node = None
    code = 0
    try:
        node = PlannerNode()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        # The modules and the node live as long as the process: out of the collector's
        # reach, a full collection pauses the callbacks for what came after only (a full
        # collection of the start-up objects alone takes 13-18 ms on this machine).
        gc.freeze()
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, ParameterException, InvalidParameterTypeException,
            InvalidParameterValueException) as error:
        print(f'planner_node: error: bad parameter: {error}', file=sys.stderr)
        code = 2
    except Exception:  # noqa: B902 - rcl raises from the wait set once SIGTERM shut it down
        if rclpy.ok():
            raise
    finally:
        if node is not None:
            node.shutdown()
            node.destroy_node()
        rclpy.try_shutdown()
    sys.exit(code)


if __name__ == '__main__':
    main()
