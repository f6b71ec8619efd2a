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
Hostile input, fuzzed: every case ends in an accepted sequence or a specific rejection.

Property-based tests (hypothesis) over the contact-sequence decoder (the dims layout, the
pose arrays, and the ROS messages carrying them), the stance schedule and the scenario
loader: random bytes as floats, truncated and extended arrays, extreme values (1e300, -0.0,
NaN, inf), huge counts, mismatched sizes, degenerate surfaces and overlapping or gapped
intervals. Anything but our own exception classes escaping is a failure, and so is a case
slower than the deadline. A decoder that rejects everything fails too: valid sequences
(random values up to the documented limits) and their mutations are decoded, every unmutated
one must be accepted, and every accepted one must round-trip (``encode(decode(x)) == x``,
float for float in the dims data, exactly for the positions). The number of cases tried and
accepted is printed at the end of the module.
"""

from collections import Counter
import math
import struct

from geometry_msgs.msg import Point, Pose, PoseArray, Quaternion
from giwc_planner.exceptions import GiwcPlannerError
from giwc_planner.formats.encoding import build_sequence, decode_dims, encode_dims, HEADER_SIZE
from giwc_planner.formats.encoding import MAX_MU, MAX_SURFACE_SIZE_M, MAX_TIME_S
from giwc_planner.formats.pose_arrays import MAX_COORDINATE_M, sequence_to_pose_arrays
from giwc_planner.formats.scenarios import parse_scenario
from giwc_planner.formats.stamps import MAX_STAMP_SEC, NS_PER_S
from giwc_planner.geometry.contact import make_surface
from giwc_planner.geometry.schedule import compute_stance_schedule, ContactPhase, ContactSequence
from giwc_planner.ros.messages import decode_sequence_messages, encode_sequence_messages
from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest
from std_msgs.msg import Float64MultiArray, MultiArrayDimension, MultiArrayLayout
import yaml

CASES = Counter()
OUTCOMES = Counter()
ROUND_TRIPS = Counter()
FUZZ = settings(max_examples=400, deadline=2000, derandomize=True,
                suppress_health_check=[HealthCheck.too_slow])
# The slowest strategies (ROS messages, nested documents) run fewer cases and the cheapest
# more, for 3200 cases in all within the time of 400 each.
FUZZ_SLOW = settings(FUZZ, max_examples=300)
FUZZ_FAST = settings(FUZZ, max_examples=500)
EXTREME = [0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, -1e300, float('nan'), float('inf'),
           -float('inf'), 2.0 ** 31, 2.0 ** 63, 1195988803.0, 15.0, 5.0]
floats = st.one_of(st.sampled_from(EXTREME), st.floats(allow_nan=True, allow_infinity=True))


@pytest.fixture(scope='module', autouse=True)
def report_counts(request):
    """Print how many cases each fuzz test tried and how they ended."""
    yield
    capture = request.config.pluginmanager.getplugin('capturemanager')
    with capture.global_and_fixture_disabled():
        total = sum(CASES.values())
        print(f'\nfuzz: {total} cases tried: ' + ', '.join(
            f'{name} {count}' for name, count in sorted(CASES.items())))
        accepted = {name: OUTCOMES[f'{name}: accepted'] for name in sorted(CASES)}
        print(f'fuzz: {sum(accepted.values())} cases accepted: ' + ', '.join(
            f'{name} {count}' for name, count in accepted.items()))
        print(f'fuzz: {ROUND_TRIPS["dims"]} accepted dims and {ROUND_TRIPS["poses"]} accepted '
              'PoseArrays round-tripped exactly')
        print('fuzz outcomes: ' + ', '.join(f'{k} {v}' for k, v in sorted(OUTCOMES.items())))


def _valid_sequence(count: int = 3) -> ContactSequence:
    phases = [ContactPhase(make_surface([0.0, 0.3 * i, 0.0], name=f's{i}'), 0.0, 1.0 + i)
              for i in range(count)]
    return ContactSequence(tuple(phases), goal=[0.0, 0.3, 0.7], start=[0.0, 0.0, 0.7])


def _outcome(name: str, call):
    """Run ``call``; only a result or one of our errors may come out."""
    CASES[name] += 1
    try:
        result = call()
    except GiwcPlannerError as err:
        assert str(err), 'a rejection must say why'
        OUTCOMES[f'{name}: {type(err).__name__}'] += 1
        return None
    OUTCOMES[f'{name}: accepted'] += 1
    return result


@FUZZ
@given(labels=st.lists(st.text(max_size=40), max_size=4),
       sizes=st.lists(st.integers(-5, 2 ** 40), max_size=4),
       strides=st.lists(st.integers(-5, 2 ** 40), max_size=4),
       data_offset=st.integers(0, 2 ** 32 - 1),
       data=st.lists(floats, max_size=80))
def test_decode_dims_on_arbitrary_layouts(labels, sizes, strides, data_offset, data):
    """Arbitrary layouts and data decode or raise EncodingError."""
    _outcome('arbitrary_layout', lambda: decode_dims(labels, sizes, strides, data_offset,
                                                     data, 16))


@FUZZ_FAST
@given(raw=st.binary(max_size=8 * 60))
def test_decode_dims_on_random_bytes(raw):
    """Random bytes read as float64 data under a valid layout decode or raise."""
    layout = encode_dims(_valid_sequence(), 123)
    usable = len(raw) - len(raw) % 8
    data = list(struct.unpack(f'<{usable // 8}d', raw[:usable]))
    _outcome('random_bytes', lambda: decode_dims(layout.labels, layout.sizes, layout.strides,
                                                 layout.data_offset, data, 16))


def _below(limit: float) -> st.SearchStrategy:
    """Floats in (0, limit], with the limit, tiny values and plain values likely."""
    return st.one_of(st.sampled_from([limit, 0.24, 5e-324, 1e-9]),
                     st.floats(min_value=0.0, max_value=limit, exclude_min=True))


coordinates = st.one_of(st.sampled_from([0.0, -0.0, MAX_COORDINATE_M, -MAX_COORDINATE_M]),
                        st.floats(-MAX_COORDINATE_M, MAX_COORDINATE_M))
points = st.tuples(coordinates, coordinates, coordinates)
times = st.one_of(st.sampled_from([0.0, 1.0, MAX_TIME_S]), st.floats(0.0, MAX_TIME_S))
surface_rows = st.tuples(_below(MAX_SURFACE_SIZE_M), _below(MAX_SURFACE_SIZE_M),
                         _below(MAX_MU), times, times)
stamps_ns = st.one_of(st.sampled_from([1, NS_PER_S, MAX_STAMP_SEC * NS_PER_S + NS_PER_S - 1]),
                      st.integers(1, MAX_STAMP_SEC * NS_PER_S + NS_PER_S - 1))
#: An edit of one data value: near-valid numbers keep many mutated messages valid.
edit_values = st.one_of(floats, st.floats(-12.0, 12.0), st.integers(-2, 5).map(float))


def _interval(t_a: float, t_b: float) -> tuple:
    """Return a non-empty ``[t_on, t_off)`` within [0, MAX_TIME_S] from two times."""
    t_on, t_off = min(t_a, t_b), max(t_a, t_b)
    if t_off == t_on:
        if t_on == MAX_TIME_S:
            t_on = math.nextafter(t_on, 0.0)
        else:
            t_off = math.nextafter(t_on, math.inf)
    return t_on, t_off


def _generated_sequence(rows, goal, start, model) -> ContactSequence:
    phases = []
    for index, (length, width, mu, t_a, t_b) in enumerate(rows):
        surface = make_surface([0.0, 0.3 * index, 0.0], length=length, width=width, mu=mu,
                               friction_model=model)
        phases.append(ContactPhase(surface, *_interval(t_a, t_b)))
    return ContactSequence(tuple(phases), goal=goal, start=start)


def _assert_round_trip(layout, data, decoded, sequence, positions):
    """encode(decode(x)) == x: the dims data float for float, the positions exactly."""
    again = encode_dims(sequence, decoded.stamp_ns)
    assert (again.labels, again.sizes, again.strides, again.data_offset) == (
        list(layout.labels), list(layout.sizes), list(layout.strides), layout.data_offset)
    assert len(again.data) == len(data)
    assert all(a == b for a, b in zip(again.data.tolist(), data)), 'dims data changed'
    assert sequence_to_pose_arrays(sequence)[0].tolist() == np.asarray(positions).tolist()
    ROUND_TRIPS['dims'] += 1


@FUZZ
@given(rows=st.lists(surface_rows, min_size=1, max_size=4), goal=points,
       start=st.one_of(st.none(), points), model=st.sampled_from(['outer', 'inner']),
       stamp_ns=stamps_ns,
       edits=st.lists(st.tuples(st.integers(0, 40), edit_values), max_size=3),
       cut=st.sampled_from([0, 0, 0, -1, 1, -5, 5]))
def test_mutated_valid_dims(rows, goal, start, model, stamp_ns, edits, cut):
    """Valid dims (up to the limits), edited, cut or extended: accepted ones round-trip."""
    layout = encode_dims(_generated_sequence(rows, goal, start, model), stamp_ns)
    data = layout.data.tolist()
    for index, value in edits:
        if index < len(data):
            data[index] = value
    data = data[:len(data) + cut] if cut < 0 else data + [0.0] * cut
    positions = np.array([[0.0, 0.3 * i, 0.0] for i in range(len(rows))])
    quaternions = np.tile([0.0, 0.0, 0.0, 1.0], (len(rows), 1))

    def decode():
        decoded = decode_dims(layout.labels, layout.sizes, layout.strides, layout.data_offset,
                              data, 16)
        return decoded, build_sequence(positions, quaternions, decoded)
    result = _outcome('mutated_dims', decode)
    if not edits and cut == 0:
        assert result is not None, 'a valid sequence was rejected'
    if result is not None:
        _assert_round_trip(layout, data, *result, positions)


def _unit(quaternion) -> tuple:
    """Return ``quaternion`` normalized, or the identity if it is too small to normalize."""
    norm = math.sqrt(sum(q * q for q in quaternion))
    return tuple(q / norm for q in quaternion) if norm > 0.1 else (0.0, 0.0, 0.0, 1.0)


valid_poses = st.tuples(points, st.tuples(*[st.floats(-1.0, 1.0)] * 4).map(_unit))
hostile_poses = st.tuples(st.tuples(floats, floats, floats),
                          st.tuples(floats, floats, floats, floats))


@FUZZ_SLOW
@given(poses=st.sampled_from([3, 3, 3, 3, 0, 1, 2, 4, 5]).flatmap(lambda n: st.lists(
           st.one_of(valid_poses, valid_poses, valid_poses, hostile_poses), min_size=n,
           max_size=n)),
       frame=st.sampled_from(['world'] * 5 + ['', 'odom', 'w' * 300]),
       stamp_shift=st.sampled_from([0, 0, 0, 0, 0, 1, -1, 10 ** 9]))
def test_messages_with_hostile_poses(poses, frame, stamp_shift):
    """Hostile PoseArrays (numbers, counts, frames, stamps) decode or raise; valid ones pass."""
    sequence = _valid_sequence(3)
    poses_msg, dims = encode_sequence_messages(sequence, 10 ** 18, 'world')
    hostile = PoseArray()
    hostile.header.frame_id = frame
    hostile.header.stamp.sec = poses_msg.header.stamp.sec
    hostile.header.stamp.nanosec = max(0, poses_msg.header.stamp.nanosec + stamp_shift)
    for position, quaternion in poses:
        hostile.poses.append(Pose(position=Point(x=position[0], y=position[1], z=position[2]),
                                  orientation=Quaternion(x=quaternion[0], y=quaternion[1],
                                                         z=quaternion[2], w=quaternion[3])))
    result = _outcome('hostile_poses', lambda: decode_sequence_messages(hostile, dims, 16,
                                                                        'world'))
    valid = len(poses) == 3 and frame == 'world' and stamp_shift == 0 and all(
        all(abs(x) <= MAX_COORDINATE_M for x in p) and _unit(q) == q for p, q in poses)
    if valid:
        assert result is not None, 'a valid PoseArray was rejected'
    if result is not None:
        positions, quaternions = sequence_to_pose_arrays(result)
        assert positions.tolist() == [list(p) for p, _ in poses]
        for sent, back in zip((q for _, q in poses), quaternions):
            sent = np.array(sent) / np.linalg.norm(sent)
            assert min(np.abs(sent - back).max(), np.abs(sent + back).max()) < 1e-9
        ROUND_TRIPS['poses'] += 1


@FUZZ
@given(dims_size=st.integers(0, 3), count=st.integers(0, 10 ** 9),
       data=st.lists(floats, max_size=40))
def test_messages_with_hostile_dims(dims_size, count, data):
    """Dims messages with missing dimensions, huge counts or short data raise EncodingError."""
    poses, _ = encode_sequence_messages(_valid_sequence(2), 10 ** 18, 'world')
    dimension = MultiArrayDimension(label='surfaces', size=count % 2 ** 32,
                                    stride=5 * count % 2 ** 32)
    layout = MultiArrayLayout(dim=[dimension] * dims_size, data_offset=HEADER_SIZE)
    message = Float64MultiArray(layout=layout, data=data)
    _outcome('hostile_dims', lambda: decode_sequence_messages(poses, message, 16, 'world'))


T_ON = st.sampled_from([0.0, 0.1, 0.3, 0.35, 1.0, 2.0, -0.1, 1e300, float('nan')])
T_OFF = st.sampled_from([0.0, 0.3, 1.0, 1.05, 2.0, 5.0, 1e9, float('inf')])


@FUZZ
@given(intervals=st.lists(st.tuples(T_ON, T_OFF), min_size=1, max_size=5),
       size=st.sampled_from([0.24, 0.0, -0.1, 1e-300, float('nan')]),
       mu=st.sampled_from([0.65, 0.0, -1.0, 1e300]),
       allow_flight=st.booleans())
def test_schedules_with_overlaps_and_gaps(intervals, size, mu, allow_flight):
    """Overlapping, gapped, reversed or off-grid intervals and degenerate surfaces are handled."""
    def build():
        phases = tuple(ContactPhase(make_surface([0.0, 0.1 * i, 0.0], length=size, mu=mu),
                                    t_on, t_off) for i, (t_on, t_off) in enumerate(intervals))
        sequence = ContactSequence(phases, goal=[0.0, 0.0, 0.7])
        return compute_stance_schedule(sequence, 0.1, allow_flight=allow_flight,
                                       max_steps=1000)
    _outcome('schedule', build)


scalars = st.one_of(st.none(), st.booleans(), st.integers(-10 ** 6, 10 ** 6), floats,
                    st.text(max_size=8))
documents = st.recursive(scalars, lambda children: st.one_of(
    st.lists(children, max_size=4), st.dictionaries(
        st.sampled_from(['name', 'goal', 'start', 'contacts', 'center', 'rpy_deg', 't_on',
                         't_off', 'planner', 'dt', 'quaternion', 'mu', 'length', 'bogus']),
        children, max_size=5)), max_leaves=20)


@FUZZ_SLOW
@given(document=documents)
def test_scenario_loader_on_arbitrary_documents(document):
    """Any YAML-like document becomes a scenario or raises ScenarioError."""
    _outcome('scenario_document', lambda: parse_scenario(document, '<fuzz>'))


@FUZZ_FAST
@given(text=st.text(max_size=200))
def test_scenario_loader_on_arbitrary_text(text):
    """Any text either fails YAML parsing or loads as a scenario or raises ScenarioError."""
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError:
        CASES['scenario_text'] += 1
        OUTCOMES['scenario_text: not YAML'] += 1
        return
    _outcome('scenario_text', lambda: parse_scenario(document, '<fuzz>'))
