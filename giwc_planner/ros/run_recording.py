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
The node's recording: one bag per sequence, resolved topic names, publishers' QoS.

A thin layer over :class:`giwc_planner.recording.SequenceRecorder` for
:mod:`giwc_planner.ros.planner_node`: it records raw CDR bytes under the topics' resolved
names (``/robot1/com_path`` under a namespace or a remap), takes the offered QoS of an
input's publishers from the ROS graph (cached per topic for :data:`QOS_CACHE_S`), and turns
every recording failure into one call of ``on_error``: planning never stops for it.
"""

import threading
import time
from typing import Callable, Dict, Hashable, Iterable, List, Optional, Tuple

from ..recording import (InputMessage, qos_profiles_yaml_from_endpoints, RecordingError,
                         RecordingLimits, REJECTED_KEY, SequenceRecorder)

#: How long the offered QoS of an input topic's publishers is reused [s].
QOS_CACHE_S = 1.0
#: Excerpts of rejected inputs recorded per second at most [1/s], after a burst of
#: ``EXCERPT_BURST``: the rest of a flood is counted, not recorded (recorded, a sustained
#: flood would fill ``record_max_bytes`` and retention would remove earlier bags for it).
EXCERPT_RATE, EXCERPT_BURST = 50.0, 100
#: Excerpts of rejected inputs recorded in one run at most (about 10 MB): a flood that goes
#: on for hours is counted past it, and cannot fill ``record_max_bytes`` with excerpts.
EXCERPT_BUDGET = 10_000


class RunRecording:
    """
    Record sequences, their re-plans and rejected inputs (thread safe).

    Parameters
    ----------
    node : rclpy.node.Node
        For ``get_publishers_info_by_topic``.
    root : str
        Recording directory.
    limits : RecordingLimits
        Size bounds and retention.
    on_error : callable
        ``on_error(text)`` for a recording failure.
    on_dropped : callable, optional
        ``on_dropped(count)`` for rejected inputs not recorded, past the excerpt rate
        (:data:`EXCERPT_RATE`, :data:`EXCERPT_BURST`) or the run's :data:`EXCERPT_BUDGET`.

    Raises
    ------
    RecordingError
        The directory cannot be created.

    """

    def __init__(self, node, root: str, limits: RecordingLimits,
                 on_error: Callable[[str], None],
                 on_dropped: Optional[Callable[[int], None]] = None):
        self._node = node
        self._on_error = on_error
        self._on_dropped = on_dropped
        self._recorder = SequenceRecorder(root, limits)
        self._qos: Dict[str, Tuple[float, Optional[str]]] = {}
        self._lock = threading.Lock()
        self.enabled = True
        #: time.monotonic() of the latest record into the bag of rejected inputs (the node
        #: finishes it 1 s after; a sequence's bag 1 s after its last plan).
        self.last_write_s = time.monotonic()
        #: Rejected inputs recorded, and not recorded (past the rate or the budget).
        self.excerpts_recorded = self.excerpts_dropped = 0
        self._tokens, self._tokens_at = float(EXCERPT_BURST), time.monotonic()

    @property
    def key(self) -> Optional[Hashable]:
        """Return the open bag's key: its sequence's, ``REJECTED_KEY`` or None."""
        return self._recorder.key

    def offered_qos(self, topic: str) -> Optional[str]:
        """Return the offered QoS YAML of ``topic``'s publishers (None: none known)."""
        now = time.monotonic()
        with self._lock:
            cached = self._qos.get(topic)
            if cached is not None and now - cached[0] < QOS_CACHE_S:
                return cached[1]
        try:
            infos = self._node.get_publishers_info_by_topic(topic)
            text = qos_profiles_yaml_from_endpoints([info.qos_profile for info in infos]) \
                or None
        except Exception:  # noqa: B902 - a graph query failing must not stop the input
            text = None
        with self._lock:
            self._qos[topic] = (now, text)
        return text

    def begin(self, key: Hashable, label: str, inputs: Iterable[InputMessage]) -> bool:
        """Open the bag of a new sequence with its inputs (see SequenceRecorder.begin)."""
        if not self.enabled:
            return False
        return self._guard(lambda: self._recorder.begin(key, label, sorted(
            inputs, key=lambda item: item.log_time_ns)), False)

    def write(self, key: Hashable, topic: str, type_name: str, data: bytes, log_time_ns: int,
              qos_yaml: Optional[str] = None) -> bool:
        """Record one message into ``key``'s bag; False when that bag is not open."""
        if not self.enabled:
            return False
        return self._guard(lambda: self._recorder.write(
            topic, type_name, data, log_time_ns, qos_profiles_yaml=qos_yaml, key=key), False)

    def write_batch(self, key: Hashable, items: List[Tuple[str, str, bytes, int,
                                                           Optional[str]]]) -> bool:
        """Record ``(topic, type, data, log time, qos)`` items into ``key``'s bag."""
        written = True
        for item in items:
            written = self.write(key, *item) and written
        return written

    def write_rejected(self, topic: str, type_name: str, data: bytes, log_time_ns: int,
                       reason: str, stamp_ns: Optional[int] = None) -> Optional[str]:
        """Record a rejected input as a bounded excerpt; return the bag it went to."""
        return self.write_rejected_inputs([(topic, type_name, data, log_time_ns)], reason,
                                          stamp_ns)

    def write_rejected_inputs(self, items, reason: str, stamp_ns: Optional[int] = None
                              ) -> Optional[str]:
        """Record inputs rejected together (``(topic, type, data, log time)``) in one bag."""
        if not self.enabled or not self._allow_excerpts(len(items)):
            return None
        path = self._guard(lambda: self._recorder.write_rejected_inputs(
            items, reason, stamp_ns), None)
        if self._recorder.key is REJECTED_KEY:  # a sequence's bag is not kept open by these
            self.last_write_s = time.monotonic()
        return path

    def flush(self):
        """Push the open bag to disk."""
        self._guard(self._recorder.flush, None)

    def end(self, wait: bool = True):
        """Finish the open bag (retention then runs); ``wait=False`` only queues that."""
        self._guard(lambda: self._recorder.end(wait), None)

    def close(self):
        """Finish the open bag and stop recording (idempotent)."""
        self.enabled = False
        self._guard(self._recorder.close, None)

    def _allow_excerpts(self, count: int) -> bool:
        """Take ``count`` excerpts from the rate's bucket; count them as dropped if empty."""
        now = time.monotonic()
        with self._lock:
            self._tokens = min(float(EXCERPT_BURST),
                               self._tokens + (now - self._tokens_at) * EXCERPT_RATE)
            self._tokens_at = now
            if self._tokens >= count and self.excerpts_recorded + count <= EXCERPT_BUDGET:
                self._tokens -= count
                self.excerpts_recorded += count
                return True
            self.excerpts_dropped += count
        if self._on_dropped is not None:
            self._on_dropped(count)
        return False

    def report_errors(self):
        """Report the failures of bags finished in the background since the last call."""
        for text in self._recorder.take_errors():
            self._on_error(text)

    def _guard(self, action, failed):
        try:
            return action()
        except RecordingError as error:
            self._on_error(str(error))
            return failed
        except OSError as error:
            self._on_error(f'{type(error).__name__}: {error}')
            return failed
        finally:
            self.report_errors()
