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

"""Tests of the contact-sequence wire encoding (giwc_planner.formats.encoding and .messages)."""

from dataclasses import replace
import math
from pathlib import Path
import re
import time

from geometry_msgs.msg import PoseArray
from giwc_planner.exceptions import EncodingError
from giwc_planner.formats import encoding, pose_arrays, stamps
from giwc_planner.formats.encoding import DecodedDims
from giwc_planner.formats.pairing import SequencePairer
from giwc_planner.geometry.contact import FRICTION_MODELS, make_surface
from giwc_planner.geometry.schedule import ContactPhase, ContactSequence
from giwc_planner.ros.messages import decode_sequence_messages, encode_sequence_messages
from giwc_planner.ros.messages import dims_stamp_ns, ns_to_stamp, stamp_to_ns
from giwc_planner.settings import PlannerSettings
import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64MultiArray
import yaml

MSG_DEFS = Path(__file__).resolve().parents[2] / 'msg_defs'
STAMP_NS = 1_700_000_123_456_789_012
FRAME = 'world'


def make_sequence(start=(0.05, 0.0, 0.8), model='outer', count=3) -> ContactSequence:
    """Return a walking-like sequence with tilted surfaces."""
    phases = []
    for i in range(count):
        surface = make_surface((0.3 * i, 0.1 * (-1) ** i, 0.02 * i), (0.1 * i, -0.2, 0.3 * i),
                               length=0.24 + 0.01 * i, width=0.18, mu=0.65 - 0.05 * i,
                               friction_model=model, name=f'foot_{i}')
        phases.append(ContactPhase(surface, 0.4 * i, 0.4 * i + 1.2))
    return ContactSequence(tuple(phases), goal=(0.9, 0.0, 0.85), start=start)


def assert_same_sequence(a: ContactSequence, b: ContactSequence, tol: float = 1e-12):
    """Assert that two sequences agree in every encoded quantity within ``tol``."""
    assert len(a.phases) == len(b.phases)
    for pa, pb in zip(a.phases, b.phases):
        sa, sb = pa.surface, pb.surface
        np.testing.assert_allclose(sa.center, sb.center, atol=tol, rtol=0)
        np.testing.assert_allclose(sa.rotation, sb.rotation, atol=tol, rtol=0)
        for value_a, value_b in ((sa.length, sb.length), (sa.width, sb.width), (sa.mu, sb.mu),
                                 (pa.t_on, pb.t_on), (pa.t_off, pb.t_off)):
            assert abs(value_a - value_b) <= tol
        assert sa.friction_model == sb.friction_model
    np.testing.assert_allclose(a.goal, b.goal, atol=tol, rtol=0)
    if a.start is None:
        assert b.start is None
    else:
        np.testing.assert_allclose(a.start, b.start, atol=tol, rtol=0)


def layout_args(layout: encoding.DimsLayout) -> dict:
    """Return the keyword arguments of decode_dims for an encoded layout."""
    return {'labels': list(layout.labels), 'sizes': list(layout.sizes),
            'strides': list(layout.strides), 'data_offset': layout.data_offset,
            'data': np.array(layout.data, dtype=float)}


def decode_modified(modify, max_surfaces: int = 64) -> DecodedDims:
    """Encode the test sequence, apply ``modify`` to the decode_dims arguments, decode."""
    args = layout_args(encoding.encode_dims(make_sequence(), STAMP_NS))
    modify(args)
    return encoding.decode_dims(max_surfaces=max_surfaces, **args)


# --- round trips ------------------------------------------------------------------------------

@pytest.mark.parametrize('start', [(0.05, 0.0, 0.8), None])
@pytest.mark.parametrize('model', ['outer', 'inner'])
def test_round_trip_messages(start, model):
    """Sequence -> messages -> sequence preserves every quantity within 1e-12."""
    sequence = make_sequence(start=start, model=model)
    poses, dims = encode_sequence_messages(sequence, STAMP_NS, FRAME)
    assert poses.header.frame_id == FRAME
    assert stamp_to_ns(poses.header.stamp) == STAMP_NS
    decoded = decode_sequence_messages(poses, dims, max_surfaces=8, expected_frame=FRAME)
    assert_same_sequence(sequence, decoded)


def test_round_trip_cdr_bytes():
    """The round trip also holds through real CDR serialization of both messages."""
    sequence = make_sequence()
    poses, dims = encode_sequence_messages(sequence, STAMP_NS, FRAME)
    poses_back = deserialize_message(serialize_message(poses), PoseArray)
    dims_back = deserialize_message(serialize_message(dims), Float64MultiArray)
    assert stamp_to_ns(poses_back.header.stamp) == STAMP_NS
    assert dims_stamp_ns(dims_back) == STAMP_NS
    assert_same_sequence(sequence, decode_sequence_messages(poses_back, dims_back, 8))


def test_dims_layout_matches_contract():
    """The dims message has the documented labels, sizes, strides and header values."""
    sequence = make_sequence()
    _, dims = encode_sequence_messages(sequence, STAMP_NS, FRAME)
    assert [d.label for d in dims.layout.dim] == ['surfaces', 'length,width,mu,t_on,t_off']
    assert [d.size for d in dims.layout.dim] == [3, 5]
    assert [d.stride for d in dims.layout.dim] == [15, 5]
    assert dims.layout.data_offset == encoding.HEADER_SIZE == 15
    data = np.asarray(dims.data)
    assert len(data) == 15 + 3 * 5
    assert data[encoding.SLOT_MAGIC] == encoding.MAGIC
    assert data[encoding.SLOT_VERSION] == encoding.FORMAT_VERSION == 1
    assert int(data[encoding.SLOT_STAMP_SEC]) * 10 ** 9 + int(
        data[encoding.SLOT_STAMP_NANOSEC]) == STAMP_NS
    assert data[encoding.SLOT_SURFACE_COUNT] == 3


def test_stamp_conversion_is_exact():
    """stamp_to_ns(ns_to_stamp(ns)) is the identity for large nanosecond stamps."""
    for ns in (1, 999_999_999, 10 ** 9, STAMP_NS, (2 ** 31 - 1) * 10 ** 9 + 999_999_999):
        assert stamp_to_ns(ns_to_stamp(ns)) == ns


def test_decoder_reads_field_order_from_label():
    """Fields are located by the label, in any order, and unknown extra fields are carried."""
    layout = encoding.encode_dims(make_sequence(), STAMP_NS)
    n, names = 3, list(encoding.SURFACE_FIELDS)
    rows = layout.data[15:].reshape(n, 5)
    order = [4, 2, 0, 3, 1]
    extra = np.full((n, 1), 7.0)
    new_rows = np.hstack([rows[:, order], extra])
    labels = ['surfaces', ','.join([names[i] for i in order] + ['stiffness'])]
    data = layout.data[:15].copy()
    data[encoding.SLOT_FIELD_COUNT] = 6
    decoded = encoding.decode_dims(labels, [n, 6], [n * 6, 6], 15,
                                   np.concatenate([data, new_rows.ravel()]), 8)
    for column, name in enumerate(names):
        np.testing.assert_array_equal(decoded.fields[name], rows[:, column])
    np.testing.assert_array_equal(decoded.fields['stiffness'], [7.0] * n)


def test_quaternion_is_normalized():
    """A quaternion with norm within 1e-3 of 1 is accepted and normalized."""
    sequence = make_sequence()
    positions, quaternions = pose_arrays.sequence_to_pose_arrays(sequence)
    dims = encoding.decode_dims(**layout_args(encoding.encode_dims(sequence, STAMP_NS)))
    decoded = encoding.build_sequence(positions, quaternions * 1.0009, dims)
    assert_same_sequence(sequence, decoded, tol=1e-9)


# --- rejections -------------------------------------------------------------------------------

def _set(slot, value):
    def modify(args):
        args['data'][slot] = value
    return modify


def _set_field(surface, field, value):
    def modify(args):
        column = encoding.SURFACE_FIELDS.index(field)
        args['data'][encoding.HEADER_SIZE + surface * 5 + column] = value
    return modify


def _set_arg(key, value):
    def modify(args):
        args[key] = value
    return modify


def _truncate(count):
    def modify(args):
        args['data'] = args['data'][:count]
    return modify


def _append(args):
    args['data'] = np.append(args['data'], 0.0)


def _resize(args):
    args['data'][encoding.SLOT_SURFACE_COUNT] = 2
    args['sizes'] = [2, 5]
    args['strides'] = [10, 5]
    args['data'] = args['data'][:25]


def _one_dim(args):
    args['labels'], args['sizes'], args['strides'] = ['surfaces'], [3], [15]


def _start_without_flag(args):
    args['data'][encoding.SLOT_HAS_START] = 0


DIMS_REJECTIONS = [
    ('bad magic', _set(encoding.SLOT_MAGIC, 42.0)),
    ('unsupported format version', _set(encoding.SLOT_VERSION, 2.0)),
    ('bad header size', _set_arg('data_offset', 16)),
    ('bad header size', _set(encoding.SLOT_HEADER_SIZE, 16.0)),
    ('data too short', _truncate(10)),
    ('data too short', _truncate(29)),
    ('data too long', _append),
    ('bad data', _set_arg('data', ['a'] * 30)),
    ('bad labels', _set_arg('labels', ['surface', 'length,width,mu,t_on,t_off'])),
    ('bad labels', _set_arg('labels', ['surfaces', 'length,width,mu,t_on'])),
    ('bad labels', _set_arg('labels', ['surfaces', 'length,width,,mu,t_on,t_off'])),
    ('bad labels', _set_arg('labels', ['surfaces', 'length,width,mu,t_on,t_on'])),
    ('bad labels', _set_arg('labels', ['surfaces', 'length,Width,mu,t_on,t_off'])),
    ('bad labels', _one_dim),
    ('bad layout', _set_arg('labels', ['surfaces'])),
    ('bad layout', _set_arg('strides', [14, 5])),
    ('bad layout', _set_arg('sizes', [3, 6])),
    ('bad layout', _set(encoding.SLOT_FIELD_COUNT, 4.0)),
    ('not finite', _set(encoding.SLOT_GOAL_Y, math.nan)),
    ('not finite', _set(encoding.SLOT_START_Z, math.inf)),
    ('not finite', _set(encoding.SLOT_STAMP_SEC, math.nan)),
    ('not finite', _set_field(1, 'mu', math.nan)),
    ('not finite', _set_field(2, 't_off', -math.inf)),
    ('not an integer', _set(encoding.SLOT_STAMP_NANOSEC, 12.5)),
    ('not an integer', _set(encoding.SLOT_SURFACE_COUNT, 3.000001)),
    ('not an integer', _set(encoding.SLOT_FRICTION_MODEL, 0.5)),
    ('non-canonical stamp', _set(encoding.SLOT_STAMP_NANOSEC, 1e9)),
    ('non-canonical stamp', _set(encoding.SLOT_STAMP_NANOSEC, 2e9)),
    ('non-canonical stamp', _set(encoding.SLOT_STAMP_NANOSEC, -1.0)),
    ('stamp out of range', _set(encoding.SLOT_STAMP_SEC, -1.0)),
    ('stamp out of range', _set(encoding.SLOT_STAMP_SEC, 2.0 ** 31)),
    ('size mismatch', _set(encoding.SLOT_SURFACE_COUNT, 2.0)),
    ('bad has_start flag', _set(encoding.SLOT_HAS_START, 2.0)),
    ('bad has_start flag', _start_without_flag),
    ('unknown friction model code', _set(encoding.SLOT_FRICTION_MODEL, 2.0)),
    ('surface 1: length must be > 0 m', _set_field(1, 'length', 0.0)),
    ('surface 2: width must be > 0 m', _set_field(2, 'width', -0.1)),
    ('surface 0: mu must be > 0', _set_field(0, 'mu', 0.0)),
    ('surface 1: t_on must be >= 0 s', _set_field(1, 't_on', -0.1)),
    ('surface 2: t_off must be > t_on', _set_field(2, 't_off', 0.8)),
    ('surface 0: t_off must be > t_on', _set_field(0, 't_off', -1.0)),
    ('surface 1: t_off must be <= 86400 s', _set_field(1, 't_off', 1e308)),
    ('surface 2: t_off must be <= 86400 s', _set_field(2, 't_off', 86400.5)),
    ('surface 0: t_on must be <= 86400 s', _set_field(0, 't_on', 9e4)),
    ('surface 1: mu must be <= 10', _set_field(1, 'mu', 1.7e308)),
    ('surface 0: length must be <= 10 m', _set_field(0, 'length', 10.5)),
    ('surface 2: width must be <= 10 m', _set_field(2, 'width', 1e300)),
    ('goal out of range', _set(encoding.SLOT_GOAL_X, 1.0001e4)),
    ('start out of range', _set(encoding.SLOT_START_Y, -1e300)),
]


@pytest.mark.parametrize('reason,modify', DIMS_REJECTIONS)
def test_decode_dims_rejects(reason, modify):
    """Each malformed dims message raises EncodingError naming the problem."""
    with pytest.raises(EncodingError, match=re.escape(reason)):
        decode_modified(modify)


def test_unmodified_dims_decode():
    """The unmodified encoding decodes (the rejections above are due to the modification)."""
    decoded = decode_modified(lambda args: None)
    assert decoded.stamp_ns == STAMP_NS and decoded.count == 3


def test_range_limits_are_inclusive():
    """Values on the documented limits (10 m, mu 10, 86400 s, 1e4 m) are accepted exactly."""
    def at_limits(args):
        for surface in range(3):
            first = encoding.HEADER_SIZE + surface * 5
            args['data'][first:first + 5] = [10.0, 10.0, 10.0, 86399.0, 86400.0]
        args['data'][encoding.SLOT_GOAL_X] = 1e4
        args['data'][encoding.SLOT_START_Z] = -1e4
    decoded = decode_modified(at_limits)
    np.testing.assert_array_equal(decoded.t_off, [86400.0] * 3)
    np.testing.assert_array_equal(decoded.mu, [10.0] * 3)
    assert decoded.goal[0] == 1e4 and decoded.start[2] == -1e4
    positions = np.array([[1e4, -1e4, 0.0]] * 3)
    quaternions = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
    sequence = encoding.build_sequence(positions, quaternions, decoded)
    assert sequence.duration == 86400.0


def test_limits_are_the_planner_defaults():
    """DEFAULT_MAX_SURFACES is the planner's default max_surfaces (32), not a second number."""
    assert encoding.DEFAULT_MAX_SURFACES == PlannerSettings().max_surfaces == 32
    assert pose_arrays.MAX_COORDINATE_M == 1e4
    assert (encoding.MAX_TIME_S, encoding.MAX_MU, encoding.MAX_SURFACE_SIZE_M) == (
        86400.0, 10.0, 10.0)


def test_too_many_surfaces():
    """A sequence with more surfaces than max_surfaces is rejected."""
    with pytest.raises(EncodingError, match='too many surfaces: 3 > max_surfaces = 2'):
        decode_modified(lambda args: None, max_surfaces=2)


def test_no_surfaces():
    """A dims message announcing zero surfaces is rejected."""
    def empty(args):
        args['data'] = args['data'][:15]
        args['data'][encoding.SLOT_SURFACE_COUNT] = 0
        args['sizes'], args['strides'] = [0, 5], [0, 5]
    with pytest.raises(EncodingError, match='no surfaces'):
        decode_modified(empty)


def _decoded_and_poses():
    sequence = make_sequence()
    dims = encoding.decode_dims(**layout_args(encoding.encode_dims(sequence, STAMP_NS)))
    positions, quaternions = pose_arrays.sequence_to_pose_arrays(sequence)
    return dims, positions, quaternions


def test_build_sequence_rejects_pose_problems():
    """Bad poses (count, NaN, non-unit quaternion) raise EncodingError naming the problem."""
    dims, positions, quaternions = _decoded_and_poses()
    with pytest.raises(EncodingError, match='size mismatch: 2 poses'):
        encoding.build_sequence(positions[:2], quaternions[:2], dims)
    with pytest.raises(EncodingError, match='size mismatch'):
        encoding.build_sequence(positions[:, :2], quaternions, dims)
    bad = positions.copy()
    bad[1, 2] = math.nan
    with pytest.raises(EncodingError, match='not finite: pose 1 position'):
        encoding.build_sequence(bad, quaternions, dims)
    bad = quaternions.copy()
    bad[2, 0] = math.inf
    with pytest.raises(EncodingError, match='not finite: pose 2 orientation'):
        encoding.build_sequence(positions, bad, dims)
    bad = quaternions.copy()
    bad[1] *= 1.002
    with pytest.raises(EncodingError, match='non-unit quaternion: pose 1'):
        encoding.build_sequence(positions, bad, dims)
    with pytest.raises(EncodingError, match='non-unit quaternion: pose 0'):
        encoding.build_sequence(positions, np.zeros_like(quaternions), dims)


def test_build_sequence_rejects_far_positions():
    """A surface center beyond 1e4 m in any coordinate is rejected, naming the pose."""
    dims, positions, quaternions = _decoded_and_poses()
    far = positions.copy()
    far[2, 1] = -1.5e4
    with pytest.raises(EncodingError, match=r'position out of range: pose 2 .*10000 m'):
        encoding.build_sequence(far, quaternions, dims)
    far[2, 1] = 1e308
    with pytest.raises(EncodingError, match='position out of range: pose 2'):
        encoding.build_sequence(far, quaternions, dims)


def test_build_sequence_wraps_contact_errors():
    """A ContactError of the model becomes an EncodingError naming the surface index."""
    dims, positions, quaternions = _decoded_and_poses()
    fields = dict(dims.fields)
    fields['mu'] = np.array([0.6, -1.0, 0.5])
    with pytest.raises(EncodingError, match='surface 1: invalid contact surface'):
        encoding.build_sequence(positions, quaternions, replace(dims, fields=fields))
    with pytest.raises(EncodingError, match='invalid contact sequence'):
        encoding.build_sequence(positions, quaternions,
                                replace(dims, goal=np.array([0.0, math.nan, 0.0])))


def test_message_level_rejections():
    """Stamp mismatch, frames and invalid stamps are rejected at the message layer."""
    sequence = make_sequence()
    poses, dims = encode_sequence_messages(sequence, STAMP_NS, FRAME)
    other_poses, _ = encode_sequence_messages(sequence, STAMP_NS + 1, FRAME)
    with pytest.raises(EncodingError, match='stamp mismatch'):
        decode_sequence_messages(other_poses, dims, 8)
    with pytest.raises(EncodingError, match='frame mismatch'):
        decode_sequence_messages(poses, dims, 8, expected_frame='map')
    poses.header.frame_id = ''
    with pytest.raises(EncodingError, match='empty frame_id'):
        decode_sequence_messages(poses, dims, 8)
    with pytest.raises(EncodingError, match='empty frame_id'):
        encode_sequence_messages(sequence, STAMP_NS, '')
    with pytest.raises(EncodingError, match='stamp out of range'):
        encode_sequence_messages(sequence, 0, FRAME)
    with pytest.raises(EncodingError, match='stamp out of range'):
        encode_sequence_messages(sequence, 2 ** 31 * 10 ** 9, FRAME)
    with pytest.raises(EncodingError, match='stamp must be an int'):
        encode_sequence_messages(sequence, 1.5e9, FRAME)
    few_poses, dims = encode_sequence_messages(sequence, STAMP_NS, FRAME)
    few_poses.poses = few_poses.poses[:2]
    with pytest.raises(EncodingError, match='size mismatch'):
        decode_sequence_messages(few_poses, dims, 8)


def test_encoder_rejections():
    """The encoder rejects non-sequences and mixed friction models."""
    with pytest.raises(EncodingError, match='expected a ContactSequence'):
        encoding.encode_dims('not a sequence', STAMP_NS)
    sequence = make_sequence()
    inner = make_surface((0, 0, 0), friction_model='inner')
    mixed = ContactSequence(sequence.phases + (ContactPhase(inner, 0.0, 1.0),),
                            goal=sequence.goal)
    with pytest.raises(EncodingError, match='mixed friction models'):
        encoding.encode_dims(mixed, STAMP_NS)


def test_rejection_reasons_are_documented():
    """Every reason text asserted in these tests appears in msg_defs/ContactSequence.md."""
    doc = (MSG_DEFS / 'ContactSequence.md').read_text()
    reasons = {re.sub(r'^surface \d+: ', '', reason) for reason, _ in DIMS_REJECTIONS}
    reasons |= {'too many surfaces', 'no surfaces', 'non-unit quaternion', 'stamp mismatch',
                'frame mismatch', 'empty frame_id', 'stamp must be an int',
                'invalid contact surface', 'invalid contact sequence', 'mixed friction models',
                'expected a ContactSequence', 'pairer timeout_s', 'pairer capacity',
                'pairer stamp', 'pairer order_window_s', 'pairer kind', 'pairer now_s',
                'message too large', 'position out of range', 'non-canonical stamp',
                'stamp out of range'}
    for reason in sorted(reasons):
        assert f'`{reason}`' in doc, reason


# --- bounded size and linear time -----------------------------------------------------------

def _v1_args(label: str) -> dict:
    """Return decode_dims arguments of the test sequence with another dim[1] label."""
    args = layout_args(encoding.encode_dims(make_sequence(), STAMP_NS))
    args['labels'][1] = label
    return args


def test_huge_field_label_is_rejected_fast():
    """A label of 40k distinct names is rejected as too long at once (was 14 s, quadratic)."""
    names = ','.join(list(encoding.SURFACE_FIELDS) + [f'f{i}' for i in range(40_000)])
    start = time.perf_counter()
    with pytest.raises(EncodingError, match='bad labels: dim.1. label has .* longer than'):
        encoding.parse_field_label(names)
    with pytest.raises(EncodingError, match='bad labels'):
        encoding.decode_dims(**_v1_args(names))
    assert time.perf_counter() - start < 0.5


def test_field_label_limits():
    """A label at the limits parses; one more field or character is rejected by name."""
    extra = [f'x{i}' for i in range(encoding.MAX_FIELDS - 5)]
    label = ','.join(list(encoding.SURFACE_FIELDS) + extra)
    assert len(label) <= encoding.MAX_LABEL_LENGTH
    assert len(encoding.parse_field_label(label)) == encoding.MAX_FIELDS
    with pytest.raises(EncodingError, match=f'more than MAX_FIELDS = {encoding.MAX_FIELDS}'):
        encoding.parse_field_label(label + ',y')
    padded = 'length,width,mu,t_on,t_off,' + 'z' * (encoding.MAX_LABEL_LENGTH - 27)
    assert len(padded) == encoding.MAX_LABEL_LENGTH
    assert encoding.parse_field_label(padded)[-1] == padded[27:]
    with pytest.raises(EncodingError, match='longer than MAX_LABEL_LENGTH = 1024'):
        encoding.parse_field_label(padded + 'z')
    with pytest.raises(EncodingError, match=r"duplicate field\(s\) \['mu', 't_on'\]"):
        encoding.parse_field_label('t_on,length,mu,width,t_on,mu,t_off')


def test_rejection_messages_clip_received_text():
    """An error quoting a received label shows at most a clipped excerpt of it."""
    with pytest.raises(EncodingError) as info:
        encoding.decode_dims(**dict(_v1_args('length'), labels=['s' * 10 ** 6, 'length']))
    assert 'bad labels' in str(info.value) and len(str(info.value)) < 300


def test_check_message_size():
    """Sizes up to what max_surfaces allows pass; larger ones are rejected naming the sizes."""
    limit = encoding.max_data_values(32)
    assert limit == encoding.HEADER_SIZE + 32 * encoding.MAX_FIELDS
    encoding.check_message_size(32, 2, limit, 32, label_length=200)
    with pytest.raises(EncodingError, match='too many surfaces: PoseArray has 33 poses > '
                                            'max_surfaces = 32'):
        encoding.check_message_size(33, 0, 0, 32)
    with pytest.raises(EncodingError, match=f'message too large: dims data has {limit + 1} '
                                            f'values, more than {limit}'):
        encoding.check_message_size(0, 2, limit + 1, 32)
    with pytest.raises(EncodingError, match='message too large: dims layout has 9 dimensions'):
        encoding.check_message_size(0, 9, 20, 32)
    with pytest.raises(EncodingError, match='bad labels'):
        encoding.check_message_size(0, 2, 20, 32, label_length=10 ** 6)


class _HugeData:
    """A sequence of 10^9 values that fails the test if any element is read."""

    def __len__(self):
        return 10 ** 9

    def __getitem__(self, index):
        raise AssertionError('an element of oversize data was read')

    def __array__(self, *args, **kwargs):
        raise AssertionError('oversize data was converted to an array')


def test_oversize_dims_rejected_before_reading_data():
    """decode_dims rejects data longer than max_surfaces allows without reading an element."""
    args = layout_args(encoding.encode_dims(make_sequence(), STAMP_NS))
    args['data'] = _HugeData()
    with pytest.raises(EncodingError, match='message too large: dims data has 1000000000'):
        encoding.decode_dims(**args)
    args = layout_args(encoding.encode_dims(make_sequence(), STAMP_NS))
    args['labels'] = ['surfaces'] * 1000
    with pytest.raises(EncodingError, match='message too large: dims layout has 1000'):
        encoding.decode_dims(**args)


def test_oversize_pose_arrays_rejected_before_conversion():
    """check_pose_arrays rejects a wrong pose count before converting the poses."""
    dims, _, _ = _decoded_and_poses()
    with pytest.raises(EncodingError, match='size mismatch: 1000000000 poses'):
        encoding.build_sequence(_HugeData(), _HugeData(), dims)


# --- stamps -----------------------------------------------------------------------------------

def test_join_stamp_accepts_only_canonical_stamps():
    """(sec, nanosec) must have nanosec < 1e9, sec in int32 and be > 0, each named."""
    assert stamps.join_stamp(2, 0) == 2 * 10 ** 9
    assert stamps.join_stamp(0, 999_999_999) == 999_999_999
    assert stamps.join_stamp(2 ** 31 - 1, 999_999_999) == (2 ** 31 - 1) * 10 ** 9 + 999_999_999
    for sec, nanosec, reason in [(0, 2 * 10 ** 9, 'non-canonical stamp'),
                                 (1, 10 ** 9, 'non-canonical stamp'),
                                 (3, -1, 'non-canonical stamp'),
                                 (1.0, 0, 'non-canonical stamp'),
                                 (-1, 0, 'stamp out of range'),
                                 (2 ** 31, 0, 'stamp out of range'),
                                 (0, 0, 'stamp out of range')]:
        with pytest.raises(EncodingError, match=reason):
            stamps.join_stamp(sec, nanosec)


def test_non_canonical_pose_stamp_is_not_paired_with_its_alias():
    """A PoseArray stamped (0 s, 2e9 ns) is rejected, not decoded with dims stamped (2 s, 0)."""
    sequence = make_sequence()
    poses, dims = encode_sequence_messages(sequence, 2 * 10 ** 9, FRAME)
    assert (dims.data[encoding.SLOT_STAMP_SEC], dims.data[encoding.SLOT_STAMP_NANOSEC]) == (2, 0)
    poses.header.stamp.sec, poses.header.stamp.nanosec = 0, 2 * 10 ** 9
    with pytest.raises(EncodingError, match='non-canonical stamp'):
        decode_sequence_messages(poses, dims, 8)
    with pytest.raises(EncodingError, match='non-canonical stamp'):
        stamp_to_ns(poses.header.stamp)


def test_dims_stamp_of_non_canonical_header_is_none():
    """read_dims_stamp gives None (unpairable) for a non-canonical or zero header stamp."""
    data = encoding.encode_dims(make_sequence(), 2 * 10 ** 9).data.copy()
    assert encoding.read_dims_stamp(data) == 2 * 10 ** 9
    data[encoding.SLOT_STAMP_SEC], data[encoding.SLOT_STAMP_NANOSEC] = 0.0, 2e9
    assert encoding.read_dims_stamp(data) is None
    data[encoding.SLOT_STAMP_NANOSEC] = 0.0
    assert encoding.read_dims_stamp(data) is None


# --- pairing messages (the pairer alone: test_pairing.py) -------------------------------------

def test_pairer_with_messages():
    """Messages paired by their stamps (any order) decode to the sent sequences."""
    first, second = make_sequence(), make_sequence(start=None, count=2)
    p1, d1 = encode_sequence_messages(first, STAMP_NS, FRAME)
    p2, d2 = encode_sequence_messages(second, STAMP_NS + 1, FRAME)
    pairer = SequencePairer()
    assert pairer.add_dims(dims_stamp_ns(d2), d2, 0.0) is None
    assert pairer.add_poses(stamp_to_ns(p1.header.stamp), p1, 0.0) is None
    assert pairer.add_dims(dims_stamp_ns(d1), d1, 0.1) == (p1, d1)
    assert pairer.add_poses(stamp_to_ns(p2.header.stamp), p2, 0.2) == (p2, d2)
    assert_same_sequence(second, decode_sequence_messages(p2, d2, 8))
    d1.data = d1.data[:3]
    assert dims_stamp_ns(d1) is None


# --- the doc and the YAML agree with the code -------------------------------------------------

def test_yaml_matches_constants():
    """msg_defs/contact_sequence_v1.yaml agrees with the constants of encoding.py."""
    spec = yaml.safe_load((MSG_DEFS / 'contact_sequence_v1.yaml').read_text())
    assert spec['version'] == encoding.FORMAT_VERSION
    assert spec['magic'] == encoding.MAGIC
    assert spec['topics'] == {'poses': encoding.POSES_TOPIC, 'dims': encoding.DIMS_TOPIC}
    assert spec['header_size'] == encoding.HEADER_SIZE
    slots = spec['header_slots']
    assert [s['index'] for s in slots] == list(range(encoding.HEADER_SIZE))
    assert tuple(s['name'] for s in slots) == encoding.HEADER_SLOTS
    for slot in slots:
        assert getattr(encoding, f"SLOT_{slot['name'].upper()}") == slot['index']
    assert {s['index'] for s in slots if s['integer']} == set(encoding.INTEGER_SLOTS)
    assert spec['dims'][0]['label'] == encoding.SURFACES_LABEL
    assert spec['dims'][1]['label'] == ','.join(encoding.SURFACE_FIELDS)
    assert tuple(f['name'] for f in spec['surface_fields']) == encoding.SURFACE_FIELDS
    assert {f['name']: f['unit'] for f in spec['surface_fields']} == encoding.FIELD_UNITS
    assert spec['friction_models'] == encoding.FRICTION_MODEL_CODES
    assert set(encoding.FRICTION_MODEL_CODES) == set(FRICTION_MODELS)
    assert len(encoding.HEADER_SLOTS) == encoding.HEADER_SIZE
    assert spec['limits'] == {
        'max_surfaces_default': encoding.DEFAULT_MAX_SURFACES,
        'max_stamp_sec': stamps.MAX_STAMP_SEC,
        'max_nanosec': stamps.NS_PER_S - 1,
        'quaternion_norm_tolerance': pose_arrays.QUATERNION_NORM_TOLERANCE,
        'max_coordinate_m': pose_arrays.MAX_COORDINATE_M,
        'max_time_s': encoding.MAX_TIME_S,
        'max_mu': encoding.MAX_MU,
        'max_surface_size_m': encoding.MAX_SURFACE_SIZE_M,
        'max_fields': encoding.MAX_FIELDS,
        'max_label_length': encoding.MAX_LABEL_LENGTH,
        'max_layout_dims': encoding.MAX_LAYOUT_DIMS,
        'max_data_values': 'header_size + max_surfaces * max_fields'}
    assert encoding.max_data_values(7) == spec['header_size'] + 7 * spec['limits']['max_fields']
    pairer = SequencePairer()
    assert spec['pairer_defaults'] == {'timeout_s': pairer.timeout_s,
                                       'capacity': pairer.capacity,
                                       'order_window_s': pairer.order_window_s}


def test_markdown_tables_match_yaml():
    """The slot and field tables of ContactSequence.md agree with the YAML layout."""
    spec = yaml.safe_load((MSG_DEFS / 'contact_sequence_v1.yaml').read_text())
    doc = (MSG_DEFS / 'ContactSequence.md').read_text()
    slot_rows = re.findall(r'^\| (\d+) \| (\w+) \| ([^ |]+) \|', doc, flags=re.MULTILINE)
    assert [(int(i), name, unit) for i, name, unit in slot_rows] == [
        (s['index'], s['name'], s['unit']) for s in spec['header_slots']]
    field_rows = re.findall(r'^\| (length|width|mu|t_on|t_off) \| ([^ |]+) \|', doc,
                            flags=re.MULTILINE)
    assert field_rows == [(f['name'], f['unit']) for f in spec['surface_fields']]
    assert ','.join(encoding.SURFACE_FIELDS) in doc
    assert str(encoding.MAGIC) in doc


def test_markdown_states_the_limits():
    """The limits of ContactSequence.md are the numbers of the code (and max_surfaces 32)."""
    doc = (MSG_DEFS / 'ContactSequence.md').read_text()
    section = doc[doc.index('## Limits'):doc.index('## Rejections')]
    expected = [f'default {encoding.DEFAULT_MAX_SURFACES})', f'{stamps.MAX_STAMP_SEC} s',
                f'{encoding.MAX_TIME_S:g} s', f'(0, {encoding.MAX_MU:g}]',
                f'(0, {encoding.MAX_SURFACE_SIZE_M:g}] m',
                f'{pose_arrays.MAX_COORDINATE_M:g} m', f'{encoding.MAX_FIELDS} names',
                f'{encoding.MAX_LABEL_LENGTH} characters',
                f'{encoding.MAX_LAYOUT_DIMS} layout dimensions',
                f'{encoding.HEADER_SIZE} + max_surfaces x {encoding.MAX_FIELDS}']
    for text in expected:
        assert text in section, text
    assert 'default 64' not in doc
