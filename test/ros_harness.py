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
Helpers of the ROS 2 integration tests: run ``planner_node``, talk to it, replay bags.

:class:`NodeProcess` starts the node as a separate process (its own session, localhost-only
discovery, the test's domain id) and always stops it. :class:`Client` is an rclpy node in
the test process with its own context: it publishes the planner's inputs and collects its
outputs, and every wait it offers is bounded. :func:`replay_bag` publishes the messages of a
contact-sequence bag (``test/data/<scenario>/``), optionally re-stamped.
"""

from contextlib import contextmanager
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time
from typing import Callable, Dict, Iterable, List, Optional, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray
from domains import other_domain_id, random_domain_id  # noqa: F401 (re-exported for the tests)
from geometry_msgs.msg import PoseArray
from giwc_planner.formats.encoding import SLOT_STAMP_NANOSEC, SLOT_STAMP_SEC
from giwc_planner.formats.stamps import split_stamp
from giwc_planner.formats.topics import TOPICS
from giwc_planner.ros.conversion import message_class
from giwc_planner.ros.messages import ns_to_stamp, stamp_to_ns
from giwc_planner.ros.plan_messages import status_values
from giwc_planner.ros.planner_node import SLOW_CALLBACK_S
from giwc_planner.ros.qos import topic_profile
from mcap.reader import make_reader
from nav_msgs.msg import Odometry, Path as PathMsg
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient
from rclpy.serialization import deserialize_message
from std_msgs.msg import Float64MultiArray
from std_srvs.srv import Trigger
from trajectory_msgs.msg import MultiDOFJointTrajectory

#: Repository root (holds the ``giwc_planner`` package when run from the source tree).
REPO_ROOT = Path(__file__).resolve().parents[1]
#: Bags replayed by the tests.
DATA_DIR = Path(__file__).resolve().parent / 'data'
#: Name of the node under test.
NODE_NAME = 'planner_node'
#: Events that end the processing of a sequence.
FINAL_EVENTS = ('planned', 'replanned', 'failed', 'rejected', 'superseded')
#: Discovery may take seconds on a loaded machine.
DISCOVERY_TIMEOUT_S = 30.0
#: Settle time after discovery, so the node's writers also matched us [s].
SETTLE_S = 0.5

#: Wall time no executor callback may take even on a loaded machine [ms]: five times the
#: worst seen beside two busy loops (53 ms, a dims callback of 9 ms of CPU), far less than a
#: wait on the disk, a pipe or a lock held across a plan.
STALL_MS = 250.0

MESSAGE_TYPES = {name: message_class(topic.type_name) for name, topic in TOPICS.items()}


def assert_callbacks_quick(values: Dict[str, str]) -> None:
    """
    Assert the node's callbacks stayed quick, from a status's load counters.

    The work of each executor callback since the node started (its thread's CPU time,
    ``callback_cpu_max_ms``) is below the node's slow threshold, and none stalled
    (``callback_max_ms`` below :data:`STALL_MS`). Wall time above the threshold
    (``slow_callbacks``) is what users see, but on a shared machine it also counts the time
    a callback waited for a CPU, so it is bounded by the stall limit only.
    """
    quick = {k: v for k, v in values.items() if k.startswith(('callback', 'slow'))}
    assert float(values['callback_cpu_max_ms']) < 1e3 * SLOW_CALLBACK_S, quick
    assert float(values['callback_max_ms']) < STALL_MS, quick


def ros_environment(domain_id: int, base: Optional[Dict[str, str]] = None) -> Dict[str, str]:
    """
    Return an environment for a ROS 2 process: localhost discovery on ``domain_id``.

    Parameters
    ----------
    domain_id : int
        ROS domain id.
    base : dict, optional
        Environment to start from; defaults to ``os.environ``.

    Returns
    -------
    dict
        The environment, with the repository root first on ``PYTHONPATH`` if it holds the
        package (an installed package works as well).

    """
    env = dict(os.environ if base is None else base)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain_id)
    env['PYTHONUNBUFFERED'] = '1'
    if (REPO_ROOT / 'giwc_planner' / '__init__.py').is_file():
        paths = [str(REPO_ROOT)] + [p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p]
        env['PYTHONPATH'] = os.pathsep.join(paths)
    return env


def parameter_text(value) -> str:
    """Return a parameter value as ``-p name:=value`` text."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(parameter_text(v) for v in value) + ']'
    return str(value)


class NodeProcess:
    """
    Run ``planner_node`` in its own process group; stop it on exit (SIGINT, then SIGKILL).

    Parameters
    ----------
    work_dir : Path
        Working directory; recordings go to ``work_dir / 'recordings'`` unless
        ``record_dir`` is in ``parameters``, the log to ``work_dir / 'node.log'``.
    domain_id : int
        ROS domain id.
    parameters : dict, optional
        Extra ``-p`` parameters.

    """

    def __init__(self, work_dir: Path, domain_id: int,
                 parameters: Optional[Dict[str, object]] = None):
        self.work_dir = Path(work_dir)
        self.domain_id = domain_id
        self.parameters = {'record_dir': str(self.work_dir / 'recordings')}
        self.parameters.update(parameters or {})
        self.record_dir = Path(self.parameters['record_dir'])
        self.log_path = self.work_dir / 'node.log'
        self.process: Optional[subprocess.Popen] = None
        self._log = None

    def start(self) -> 'NodeProcess':
        """Start the node process."""
        self.work_dir.mkdir(parents=True, exist_ok=True)
        command = [sys.executable, '-m', 'giwc_planner.ros.planner_node', '--ros-args']
        for name, value in self.parameters.items():
            command += ['-p', f'{name}:={parameter_text(value)}']
        self._log = open(self.log_path, 'ab')
        self.process = subprocess.Popen(
            command, cwd=str(self.work_dir), env=ros_environment(self.domain_id),
            stdin=subprocess.DEVNULL, stdout=self._log, stderr=subprocess.STDOUT,
            start_new_session=True)
        return self

    def is_running(self) -> bool:
        """Return True while the process lives."""
        return self.process is not None and self.process.poll() is None

    def send_signal(self, signum: int):
        """Send ``signum`` to the node's process group (if it still runs)."""
        if self.is_running():
            try:
                os.killpg(self.process.pid, signum)
            except ProcessLookupError:
                pass

    def wait(self, timeout_s: float) -> Optional[int]:
        """Return the exit code, or None if the process still runs after ``timeout_s``."""
        try:
            return self.process.wait(timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return None

    def stop(self, signum: int = signal.SIGINT, timeout_s: float = 10.0) -> Optional[int]:
        """
        Stop the node: ``signum`` to its group, wait, then SIGKILL.

        Returns
        -------
        int or None
            Exit code after ``signum``, or None if it had to be killed.

        """
        if self.process is None:
            return None
        code = self.process.poll()
        if code is None:
            self.send_signal(signum)
            code = self.wait(timeout_s)
        if code is None:
            try:
                os.killpg(self.process.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            self.process.wait(timeout=10.0)
        if self._log is not None:
            self._log.close()
            self._log = None
        return code

    def log_text(self) -> str:
        """Return what the node printed so far."""
        try:
            return self.log_path.read_text(errors='replace')
        except OSError:
            return ''

    def wait_for_log(self, pattern: str, timeout_s: float = 60.0) -> bool:
        """Wait until the log matches the regular expression ``pattern``; True if it did."""
        deadline = time.monotonic() + timeout_s
        while not re.search(pattern, self.log_text()):
            if time.monotonic() > deadline or not self.is_running():
                return bool(re.search(pattern, self.log_text()))
            time.sleep(0.05)
        return True

    def wait_planning_ready(self, timeout_s: float = 60.0) -> bool:
        """Wait for the node's log line of a planning process ready to plan."""
        return self.wait_for_log(r'planning process \d+ ready', timeout_s)

    def run_directories(self, prefix: str = '') -> List[Path]:
        """Return the bag directories under ``record_dir`` whose names start with ``prefix``."""
        if not self.record_dir.is_dir():
            return []
        return sorted(p for p in self.record_dir.iterdir()
                      if p.is_dir() and p.name.startswith(prefix))

    def __enter__(self) -> 'NodeProcess':
        """Start the node."""
        return self.start()

    def __exit__(self, *exc_info):
        """Stop the node, also when the block raised."""
        self.stop()


class Client:
    """
    The test side: publishes the planner's inputs and collects its outputs.

    Every received ``planner_status`` is kept as the dict of :func:`status_values`, plus
    ``'stamp_ns'`` (its header stamp, the node's clock at publication).

    Parameters
    ----------
    domain_id : int
        ROS domain id (a private rclpy context is initialized on it).
    name : str
        Node name.

    """

    def __init__(self, domain_id: int, name: str = 'giwc_test_client'):
        os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
        os.environ['ROS_DOMAIN_ID'] = str(domain_id)
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.statuses: List[Dict[str, str]] = []
        self.outputs: Dict[str, List] = {'com_path': [], 'com_trajectory': [],
                                         'contact_markers': []}
        self.poses_pub = self.node.create_publisher(PoseArray, 'contact_sequence',
                                                    topic_profile('contact_sequence'))
        self.dims_pub = self.node.create_publisher(Float64MultiArray, 'contact_sequence/dims',
                                                   topic_profile('contact_sequence'))
        self.com_state_pub = self.node.create_publisher(Odometry, 'com_state',
                                                        topic_profile('contact_sequence'))
        self.publishers = {'contact_sequence': self.poses_pub,
                           'contact_sequence/dims': self.dims_pub,
                           'com_state': self.com_state_pub}
        self.status_sub = self.node.create_subscription(
            DiagnosticArray, 'planner_status', self._on_status, topic_profile('planner_status'))
        self.output_subs = {
            topic: self.node.create_subscription(
                MESSAGE_TYPES[topic], topic, self.outputs[topic].append, topic_profile(topic))
            for topic in self.outputs}
        self._parameter_client = None

    # ---------------------------------------------------------------- basics
    def _on_status(self, message: DiagnosticArray):
        values = status_values(message)
        values['stamp_ns'] = stamp_to_ns(message.header.stamp)
        self.statuses.append(values)

    def now_ns(self) -> int:
        """Return the client clock's now [ns] (a fresh sequence stamp)."""
        return self.node.get_clock().now().nanoseconds

    def spin_for(self, seconds: float):
        """Process callbacks for ``seconds``."""
        self.spin_until(lambda: False, seconds)

    def spin_until(self, condition: Callable[[], object], timeout_s: float):
        """Process callbacks until ``condition()`` is truthy or ``timeout_s``; return it."""
        deadline = time.monotonic() + timeout_s
        while True:
            result = condition()
            if result or time.monotonic() >= deadline:
                return result
            self.executor.spin_once(timeout_sec=min(0.05, max(0.0, deadline -
                                                              time.monotonic())))

    def wait_for_node(self, timeout_s: float = DISCOVERY_TIMEOUT_S) -> bool:
        """Wait until the node subscribes our inputs and publishes to our subscriptions."""
        def matched():
            return (all(p.get_subscription_count() > 0 for p in self.publishers.values())
                    and self.status_sub.get_publisher_count() > 0
                    and all(s.get_publisher_count() > 0 for s in self.output_subs.values()))
        ok = bool(self.spin_until(matched, timeout_s))
        self.spin_for(SETTLE_S)
        return ok

    def close(self):
        """Destroy the node and shut the private context down."""
        self.executor.shutdown(timeout_sec=1.0)
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)

    # ---------------------------------------------------------------- inputs
    def publish(self, topic: str, message):
        """Publish a raw message on one of the planner's input topics."""
        self.publishers[topic].publish(message)

    def publish_sequence(self, poses: PoseArray, dims: Float64MultiArray,
                         dims_first: bool = False):
        """Publish both halves of a sequence, in either order."""
        halves = [('contact_sequence', poses), ('contact_sequence/dims', dims)]
        for topic, message in (halves[::-1] if dims_first else halves):
            self.publish(topic, message)

    # ---------------------------------------------------------------- statuses
    def statuses_of(self, stamp_ns: int, events: Optional[Iterable[str]] = None) -> List[Dict]:
        """Return the statuses of sequence ``stamp_ns`` (optionally of some events)."""
        events = None if events is None else tuple(events)
        return [s for s in self.statuses if s.get('sequence_stamp') == str(stamp_ns)
                and (events is None or s.get('event') in events)]

    def wait_status(self, stamp_ns: int, events: Sequence[str] = FINAL_EVENTS,
                    timeout_s: float = 60.0, count: int = 1) -> Dict[str, str]:
        """
        Wait for the ``count``-th status of sequence ``stamp_ns`` with one of ``events``.

        Raises
        ------
        AssertionError
            On timeout, listing what was received for that stamp.

        """
        found = self.spin_until(lambda: len(self.statuses_of(stamp_ns, events)) >= count,
                                timeout_s)
        assert found, (f'no status {events} (#{count}) for sequence {stamp_ns} within '
                       f'{timeout_s} s; got {self.statuses_of(stamp_ns)}')
        return self.statuses_of(stamp_ns, events)[count - 1]

    def wait_plan(self, stamp_ns: int, timeout_s: float = 60.0,
                  count: int = 1) -> Tuple[Dict[str, str], PathMsg, MultiDOFJointTrajectory]:
        """
        Wait for the ``count``-th plan of sequence ``stamp_ns`` and its outputs.

        The outputs of a plan are stamped with the absolute time of its step 0, which its
        status gives as ``plan_stamp`` (the sequence stamp plus ``start_time_s``).

        Returns
        -------
        status : dict
            The ``planned`` status.
        path : nav_msgs.msg.Path
        trajectory : trajectory_msgs.msg.MultiDOFJointTrajectory

        """
        status = self.wait_status(stamp_ns, FINAL_EVENTS, timeout_s, count)
        assert status['event'] in ('planned', 'replanned'), status
        plan_stamp = int(status['plan_stamp'])

        def matching(topic):
            return [m for m in self.outputs[topic] if stamp_to_ns(m.header.stamp) == plan_stamp]
        got = self.spin_until(lambda: matching('com_path') and matching('com_trajectory'),
                              10.0)
        assert got, f'no com_path/com_trajectory of the plan {status}'
        return status, matching('com_path')[-1], matching('com_trajectory')[-1]

    # ---------------------------------------------------------------- services
    def set_parameters(self, values: Dict[str, object], timeout_s: float = 20.0):
        """Set parameters of the node; return the list of SetParametersResult."""
        if self._parameter_client is None:
            self._parameter_client = AsyncParameterClient(self.node, NODE_NAME)
        assert self._parameter_client.wait_for_services(timeout_sec=timeout_s), \
            'parameter services of planner_node not found'
        future = self._parameter_client.set_parameters(
            [Parameter(name, value=value) for name, value in values.items()])
        assert self.spin_until(future.done, timeout_s), 'set_parameters timed out'
        return list(future.result().results)

    def call_replan(self, timeout_s: float = 20.0) -> Trigger.Response:
        """Call ``~/replan`` of the node and return the response."""
        client = self.node.create_client(Trigger, f'/{NODE_NAME}/replan')
        try:
            assert self.spin_until(lambda: client.service_is_ready(), timeout_s), \
                'replan service not found'
            future = client.call_async(Trigger.Request())
            assert self.spin_until(future.done, timeout_s), 'replan call timed out'
            return future.result()
        finally:
            self.node.destroy_client(client)

    def late_subscription(self, topic: str, timeout_s: float = 10.0) -> List:
        """Subscribe ``topic`` now (latched QoS) and return what arrives within the timeout."""
        received = []
        subscription = self.node.create_subscription(MESSAGE_TYPES[topic], topic,
                                                     received.append, topic_profile(topic))
        try:
            self.spin_until(lambda: received, timeout_s)
            self.spin_for(0.3)
        finally:
            self.node.destroy_subscription(subscription)
        return received


@contextmanager
def connected_client(node: NodeProcess, domain_id: int, name: str = 'giwc_test_client'):
    """Yield a :class:`Client` that discovered ``node``; close it afterwards."""
    client = Client(domain_id, name)
    try:
        assert client.wait_for_node(), f'planner_node not discovered:\n{node.log_text()}'
        yield client
    finally:
        client.close()


# -------------------------------------------------------------------- bags
def bag_mcap_path(bag_dir: Path) -> Path:
    """Return the MCAP file of a bag directory (``<name>_0.mcap``)."""
    files = sorted(Path(bag_dir).glob('*.mcap'))
    assert files, f'no .mcap file in {bag_dir}'
    return files[0]


def read_bag(bag_dir: Path) -> List[Tuple[str, object, int]]:
    """
    Read a bag of planner topics into rclpy message objects.

    Returns
    -------
    list of tuple
        ``(topic, message, log_time_ns)`` in log-time order; topics without the leading
        slash (keys of ``MESSAGE_TYPES``, and ``rejected_inputs``).

    """
    out = []
    with open(bag_mcap_path(bag_dir), 'rb') as stream:
        for _, channel, message in make_reader(stream).iter_messages(log_time_order=True):
            topic = channel.topic.lstrip('/')
            kind = MESSAGE_TYPES.get(topic, DiagnosticArray)  # rejected_inputs excerpts
            out.append((topic, deserialize_message(message.data, kind), message.log_time))
    return out


def restamp(topic: str, message, stamp_ns: int):
    """Give a sequence half the stamp ``stamp_ns`` (PoseArray header or dims slots 4-5)."""
    if topic == 'contact_sequence':
        message.header.stamp = ns_to_stamp(stamp_ns)
    elif topic == 'contact_sequence/dims':
        data = list(message.data)
        sec, nanosec = split_stamp(stamp_ns)
        data[SLOT_STAMP_SEC], data[SLOT_STAMP_NANOSEC] = float(sec), float(nanosec)
        message.data = data
    return message


def replay_bag(client: Client, bag_dir: Path, stamp_ns: Optional[int] = None,
               gap_s: float = 0.02) -> List[Tuple[str, object]]:
    """
    Publish the messages of a bag in log-time order, re-stamped to ``stamp_ns`` if given.

    Returns
    -------
    list of tuple
        ``(topic, message)`` as published.

    """
    sent = []
    for topic, message, _ in read_bag(bag_dir):
        if stamp_ns is not None:
            restamp(topic, message, stamp_ns)
        client.publish(topic, message)
        sent.append((topic, message))
        client.spin_for(gap_s)
    return sent


def wait_for_bag(bag_dir: Path, timeout_s: float = 20.0) -> bool:
    """Wait until a recording is finished (its ``metadata.yaml`` is written last)."""
    deadline = time.monotonic() + timeout_s
    while not (Path(bag_dir) / 'metadata.yaml').is_file():
        if time.monotonic() >= deadline:
            return False
        time.sleep(0.05)
    return True
