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
Wire encoding of a :class:`ContactSequence`, version 1 (pure Python + numpy).

A sequence travels as a ``geometry_msgs/PoseArray`` (one pose per surface) and a
``std_msgs/Float64MultiArray`` (the "dims" message: header slots, then one row of fields
per surface). This module holds the layout constants, the encoder and the decoder of the dims
message, and :func:`build_sequence`, which joins them with the pose arrays
(:mod:`giwc_planner.formats.pose_arrays`; stamps in :mod:`giwc_planner.formats.stamps`;
:mod:`giwc_planner.formats.pairing` matches the two halves by stamp). It imports no ROS package;
:mod:`giwc_planner.ros.messages` adds the message classes. The layout is documented in
``msg_defs/ContactSequence.md`` and, machine-readable, in ``msg_defs/contact_sequence_v1.yaml``
(a test checks both against these constants).

Times are int nanoseconds at the message boundary (stamps) and float seconds in the model
(``t_on``, ``t_off``); lengths are meters.

Work is linear in the message size and the size is bounded before any per-element work:
:func:`check_message_size` compares the lengths of a message's arrays with what
``max_surfaces`` allows (callers can run it on a message as it arrives; :func:`decode_dims`
runs it first), and the field label is bounded by :data:`MAX_LABEL_LENGTH` and
:data:`MAX_FIELDS`. Values have physical ranges (:data:`MAX_TIME_S`, :data:`MAX_MU`,
:data:`MAX_SURFACE_SIZE_M`, :data:`~giwc_planner.formats.pose_arrays.MAX_COORDINATE_M`), so an
accepted sequence cannot overflow the planner.
"""

from dataclasses import dataclass
import math
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .pose_arrays import check_pose_arrays, MAX_COORDINATE_M
from .stamps import is_int, join_stamp, split_stamp
from ..exceptions import ContactError, EncodingError
from ..geometry.contact import ContactSurface
from ..geometry.rotations import rotation_from_quaternion
from ..geometry.schedule import ContactPhase, ContactSequence
from ..settings import DEFAULTS

#: Topic of the ``geometry_msgs/PoseArray`` half (one pose per surface).
POSES_TOPIC = 'contact_sequence'
#: Topic of the ``std_msgs/Float64MultiArray`` half (header slots and per-surface fields).
DIMS_TOPIC = 'contact_sequence/dims'

#: Value of header slot 0: the ASCII bytes ``GIWC`` read as a big-endian integer.
MAGIC = 1195988803
#: Version written by :func:`encode_dims`; the only one :func:`decode_dims` reads.
FORMAT_VERSION = 1
#: Versions :func:`decode_dims` accepts.
SUPPORTED_VERSIONS = (1,)

# Header slots (indices into ``data``; ``layout.data_offset`` = HEADER_SIZE).
SLOT_MAGIC = 0
SLOT_VERSION = 1
SLOT_HEADER_SIZE = 2
SLOT_FIELD_COUNT = 3
SLOT_STAMP_SEC = 4
SLOT_STAMP_NANOSEC = 5
SLOT_SURFACE_COUNT = 6
SLOT_GOAL_X = 7
SLOT_GOAL_Y = 8
SLOT_GOAL_Z = 9
SLOT_HAS_START = 10
SLOT_START_X = 11
SLOT_START_Y = 12
SLOT_START_Z = 13
SLOT_FRICTION_MODEL = 14
#: Number of header values of version 1 (``layout.data_offset``).
HEADER_SIZE = 15

#: Slot names in index order (the names used in the docs, the YAML and error messages).
HEADER_SLOTS = (
    'magic', 'version', 'header_size', 'field_count', 'stamp_sec', 'stamp_nanosec',
    'surface_count', 'goal_x', 'goal_y', 'goal_z', 'has_start', 'start_x', 'start_y',
    'start_z', 'friction_model',
)
#: Slots that must hold exact integers.
INTEGER_SLOTS = (
    SLOT_MAGIC, SLOT_VERSION, SLOT_HEADER_SIZE, SLOT_FIELD_COUNT, SLOT_STAMP_SEC,
    SLOT_STAMP_NANOSEC, SLOT_SURFACE_COUNT, SLOT_HAS_START, SLOT_FRICTION_MODEL,
)

#: Label of layout dimension 0 (size = number of surfaces).
SURFACES_LABEL = 'surfaces'
#: Per-surface fields written by version 1, in order (units: m, m, -, s, s).
SURFACE_FIELDS = ('length', 'width', 'mu', 't_on', 't_off')
#: Fields a decoder requires; other (future) fields in the label are carried, not used.
REQUIRED_FIELDS = frozenset(SURFACE_FIELDS)
#: Units of the per-surface fields.
FIELD_UNITS = {'length': 'm', 'width': 'm', 'mu': '-', 't_on': 's', 't_off': 's'}

#: Friction model name -> code in slot ``friction_model``.
FRICTION_MODEL_CODES = {'outer': 0, 'inner': 1}
_FRICTION_MODEL_NAMES = {code: name for name, code in FRICTION_MODEL_CODES.items()}

#: Default limit on the number of surfaces of one sequence: the planner's default
#: ``max_surfaces`` (:class:`giwc_planner.settings.PlannerSettings`), its one home.
DEFAULT_MAX_SURFACES = DEFAULTS.max_surfaces
#: Largest number of per-surface fields the ``dim[1]`` label may name (v1 writes 5).
MAX_FIELDS = 64
#: Longest ``dim[1]`` label accepted [characters] (64 names of 15 characters and commas).
MAX_LABEL_LENGTH = 1024
#: Most layout dimensions accepted before decoding (v1 has exactly 2).
MAX_LAYOUT_DIMS = 8
#: Latest ``t_on`` / ``t_off`` [s]: one day from the plan start.
MAX_TIME_S = 86400.0
#: Largest friction coefficient ``mu`` [-].
MAX_MU = 10.0
#: Largest surface ``length`` and ``width`` [m].
MAX_SURFACE_SIZE_M = 10.0
_FIELD_NAME = re.compile(r'^[a-z][a-z0-9_]*$')
_CLIP = 80  # longest repr of a received value quoted in an error message [characters]


@dataclass(frozen=True, eq=False)
class DimsLayout:
    """
    Contents of a ``std_msgs/Float64MultiArray`` dims message, without the message class.

    Attributes
    ----------
    labels : list of str
        ``layout.dim[i].label``: ``'surfaces'`` and the comma-separated field names.
    sizes : list of int
        ``layout.dim[i].size``: number of surfaces, number of fields.
    strides : list of int
        ``layout.dim[i].stride``: ``n * F`` and ``F``.
    data_offset : int
        ``layout.data_offset``: number of header values (:data:`HEADER_SIZE`).
    data : np.ndarray
        Shape (data_offset + n * F,), float64: header slots then the rows of fields.

    """

    labels: List[str]
    sizes: List[int]
    strides: List[int]
    data_offset: int
    data: np.ndarray


@dataclass(frozen=True, eq=False)
class DecodedDims:
    """
    A validated dims message.

    Attributes
    ----------
    version : int
        Format version read from the header.
    stamp_ns : int
        Identity of the sequence: the PoseArray ``header.stamp`` [ns].
    count : int
        Number of surfaces ``n``.
    goal : np.ndarray
        Shape (3,), CoM goal in the planning frame [m].
    start : np.ndarray or None
        Shape (3,), CoM start [m], or None when the planner chooses it.
    friction_model : str
        ``'outer'`` or ``'inner'``, shared by every surface.
    fields : dict of str to np.ndarray
        Every per-surface field of the label, each of shape (n,), in label order.

    """

    version: int
    stamp_ns: int
    count: int
    goal: np.ndarray
    start: Optional[np.ndarray]
    friction_model: str
    fields: Dict[str, np.ndarray]

    @property
    def length(self) -> np.ndarray:
        """Shape (n,), full surface lengths [m]."""
        return self.fields['length']

    @property
    def width(self) -> np.ndarray:
        """Shape (n,), full surface widths [m]."""
        return self.fields['width']

    @property
    def mu(self) -> np.ndarray:
        """Shape (n,), friction coefficients [-]."""
        return self.fields['mu']

    @property
    def t_on(self) -> np.ndarray:
        """Shape (n,), contact start times [s]."""
        return self.fields['t_on']

    @property
    def t_off(self) -> np.ndarray:
        """Shape (n,), contact end times [s]."""
        return self.fields['t_off']


def read_dims_stamp(data: Sequence[float]) -> Optional[int]:
    """
    Read the stamp of dims data without validating the rest (for pairing).

    Parameters
    ----------
    data : sequence of float
        ``data`` of a dims message.

    Returns
    -------
    int or None
        The stamp [ns], or None if the magic or the stamp slots are missing, not integers or
        not a valid canonical stamp (such a message can be dropped; :func:`decode_dims` says
        why).

    """
    if len(data) < HEADER_SIZE or float(data[SLOT_MAGIC]) != MAGIC:
        return None
    sec, nanosec = float(data[SLOT_STAMP_SEC]), float(data[SLOT_STAMP_NANOSEC])
    if not (math.isfinite(sec) and math.isfinite(nanosec) and sec.is_integer()
            and nanosec.is_integer()):
        return None
    try:
        return join_stamp(int(sec), int(nanosec))
    except EncodingError:  # not canonical or out of range: decode_dims says which
        return None


def sequence_friction_model(sequence: ContactSequence) -> str:
    """
    Return the friction model shared by every surface of ``sequence``.

    Returns
    -------
    str
        ``'outer'`` or ``'inner'``.

    Raises
    ------
    EncodingError
        If the surfaces use different models (v1 carries one per sequence).

    """
    models = {surface.friction_model for surface in sequence.surfaces}
    if len(models) != 1:
        raise EncodingError(
            f'mixed friction models {sorted(models)}: version {FORMAT_VERSION} carries one '
            'friction model per sequence')
    return models.pop()


def encode_dims(sequence: ContactSequence, stamp_ns: int) -> DimsLayout:
    """
    Encode everything but the poses of ``sequence`` as a dims layout.

    Parameters
    ----------
    sequence : ContactSequence
        The sequence to send.
    stamp_ns : int
        Identity of the sequence [ns]; the PoseArray ``header.stamp`` must carry the same.

    Returns
    -------
    DimsLayout
        Labels, sizes, strides, data_offset and data of the dims message.

    Raises
    ------
    EncodingError
        If ``sequence`` is not a ContactSequence, the stamp is invalid or the surfaces use
        different friction models.

    """
    if not isinstance(sequence, ContactSequence):
        raise EncodingError(f'expected a ContactSequence, got {type(sequence).__name__}')
    sec, nanosec = split_stamp(stamp_ns)
    model = sequence_friction_model(sequence)
    count = len(sequence.phases)
    num_fields = len(SURFACE_FIELDS)
    header = np.zeros(HEADER_SIZE)
    header[SLOT_MAGIC] = MAGIC
    header[SLOT_VERSION] = FORMAT_VERSION
    header[SLOT_HEADER_SIZE] = HEADER_SIZE
    header[SLOT_FIELD_COUNT] = num_fields
    header[SLOT_STAMP_SEC] = sec
    header[SLOT_STAMP_NANOSEC] = nanosec
    header[SLOT_SURFACE_COUNT] = count
    header[SLOT_GOAL_X:SLOT_GOAL_Z + 1] = sequence.goal
    if sequence.start is not None:
        header[SLOT_HAS_START] = 1.0
        header[SLOT_START_X:SLOT_START_Z + 1] = sequence.start
    header[SLOT_FRICTION_MODEL] = FRICTION_MODEL_CODES[model]
    rows = np.array([[phase.surface.length, phase.surface.width, phase.surface.mu,
                      phase.t_on, phase.t_off] for phase in sequence.phases], dtype=float)
    data = np.concatenate([header, rows.reshape(-1)])
    return DimsLayout(labels=[SURFACES_LABEL, ','.join(SURFACE_FIELDS)],
                      sizes=[count, num_fields], strides=[count * num_fields, num_fields],
                      data_offset=HEADER_SIZE, data=data)


def _clip(value: Any) -> str:
    """Return ``repr(value)``, cut to :data:`_CLIP` characters (received text can be huge)."""
    text = repr(value)
    return text if len(text) <= _CLIP else f'{text[:_CLIP]}... ({len(text)} characters)'


def max_data_values(max_surfaces: int = DEFAULT_MAX_SURFACES) -> int:
    """
    Return the largest ``len(data)`` of a dims message that ``max_surfaces`` allows.

    Returns
    -------
    int
        ``HEADER_SIZE + max_surfaces * MAX_FIELDS``.

    """
    return HEADER_SIZE + int(max_surfaces) * MAX_FIELDS


#: Longest ``header.frame_id`` of a PoseArray half [characters].
MAX_FRAME_ID_CHARS = 256


def max_serialized_bytes(topic: str, max_surfaces: int = DEFAULT_MAX_SURFACES) -> int:
    """
    Return the largest CDR size [bytes] a valid half of a sequence can have.

    The node compares it with the raw size of every message before deserializing it, so a
    huge message costs one length comparison. Bounds (CDR with its 4-byte encapsulation):

    - ``contact_sequence`` (PoseArray): 512 bytes of header (a frame id of at most
      :data:`MAX_FRAME_ID_CHARS` characters) + 56 bytes per pose, ``max_surfaces`` poses;
    - ``contact_sequence/dims``: 64 bytes + :data:`MAX_LAYOUT_DIMS` labels of at most
      :data:`MAX_LABEL_LENGTH` characters (+ 16 bytes each) + 8 bytes per value of
      :func:`max_data_values`.

    Parameters
    ----------
    topic : str
        :data:`POSES_TOPIC` or :data:`DIMS_TOPIC`.
    max_surfaces : int
        The planner's ``max_surfaces``.

    """
    if topic == POSES_TOPIC:
        return 512 + 56 * int(max_surfaces)
    if topic == DIMS_TOPIC:
        return 64 + MAX_LAYOUT_DIMS * (MAX_LABEL_LENGTH + 16) + 8 * max_data_values(max_surfaces)
    raise ValueError(f'not a half of a contact sequence: {topic!r}')


def check_message_size(num_poses: int = 0, num_dims: int = 0, num_data: int = 0,
                       max_surfaces: int = DEFAULT_MAX_SURFACES, label_length: int = 0):
    """
    Reject a message too large to decode, from the lengths of its arrays alone (O(1)).

    Callers run it as a message arrives, before reading its elements: on a PoseArray with
    ``len(poses)``, on a dims message with ``len(layout.dim)``, ``len(data)`` and the
    total length of the labels. :func:`decode_dims` runs it before anything else.

    Parameters
    ----------
    num_poses : int
        ``len(poses)`` of a PoseArray (0 for a dims message).
    num_dims : int
        ``len(layout.dim)`` of a dims message.
    num_data : int
        ``len(data)`` of a dims message.
    max_surfaces : int
        Largest number of surfaces accepted (the planner's ``max_surfaces``).
    label_length : int
        Total number of characters of the layout labels.

    Raises
    ------
    EncodingError
        ``too many surfaces`` if ``num_poses > max_surfaces``; ``message too large`` if
        ``num_dims > MAX_LAYOUT_DIMS`` or ``num_data > max_data_values(max_surfaces)``;
        ``bad labels`` if ``label_length`` exceeds what :data:`MAX_LAYOUT_DIMS` labels of
        :data:`MAX_LABEL_LENGTH` characters hold.

    """
    if num_poses > max_surfaces:
        raise EncodingError(
            f'too many surfaces: PoseArray has {num_poses} poses > max_surfaces = '
            f'{max_surfaces}')
    if num_dims > MAX_LAYOUT_DIMS:
        raise EncodingError(
            f'message too large: dims layout has {num_dims} dimensions, more than '
            f'{MAX_LAYOUT_DIMS} (version {FORMAT_VERSION} uses 2)')
    limit = max_data_values(max_surfaces)
    if num_data > limit:
        raise EncodingError(
            f'message too large: dims data has {num_data} values, more than {limit} '
            f'({HEADER_SIZE} header values + max_surfaces {max_surfaces} x {MAX_FIELDS} '
            'fields)')
    if label_length > MAX_LAYOUT_DIMS * MAX_LABEL_LENGTH:
        raise EncodingError(
            f'bad labels: the layout labels have {label_length} characters, more than '
            f'{MAX_LAYOUT_DIMS * MAX_LABEL_LENGTH}')


def parse_field_label(label: str) -> Tuple[str, ...]:
    """
    Parse the label of layout dimension 1 into field names, in time linear in its length.

    Parameters
    ----------
    label : str
        Comma-separated field names, for example ``'length,width,mu,t_on,t_off'``, at most
        :data:`MAX_LABEL_LENGTH` characters and :data:`MAX_FIELDS` names.

    Returns
    -------
    tuple of str
        Field names in data order.

    Raises
    ------
    EncodingError
        ``bad labels`` if the label is too long or names too many fields, a name is empty
        or malformed, repeated, or a required field is missing.

    """
    if not isinstance(label, str):
        raise EncodingError(f'bad labels: dim[1] label must be a string, got {_clip(label)}')
    if len(label) > MAX_LABEL_LENGTH:
        raise EncodingError(
            f'bad labels: dim[1] label has {len(label)} characters, longer than '
            f'MAX_LABEL_LENGTH = {MAX_LABEL_LENGTH}')
    names = tuple(name.strip() for name in label.split(','))
    if len(names) > MAX_FIELDS:
        raise EncodingError(
            f'bad labels: dim[1] label names {len(names)} fields, more than MAX_FIELDS = '
            f'{MAX_FIELDS}')
    seen, duplicates = set(), set()
    for name in names:
        if not _FIELD_NAME.match(name):
            raise EncodingError(
                f'bad labels: field name {_clip(name)} in dim[1] label {_clip(label)} is '
                'empty or not a lower-case identifier')
        if name in seen:
            duplicates.add(name)
        seen.add(name)
    if duplicates:
        raise EncodingError(
            f'bad labels: duplicate field(s) {sorted(duplicates)} in {_clip(label)}')
    missing = sorted(REQUIRED_FIELDS - seen)
    if missing:
        raise EncodingError(
            f'bad labels: missing required field(s) {missing} in dim[1] label {_clip(label)}')
    return names


def _check_layout(labels: Sequence[str], sizes: Sequence[int],
                  strides: Sequence[int]) -> Tuple[int, Tuple[str, ...]]:
    if not (len(labels) == len(sizes) == len(strides)):
        raise EncodingError(
            f'bad layout: {len(labels)} labels, {len(sizes)} sizes and {len(strides)} strides')
    if len(labels) != 2:
        raise EncodingError(
            f'bad labels: expected 2 layout dimensions ({SURFACES_LABEL!r} and the field '
            f'names), got {len(labels)}')
    if labels[0] != SURFACES_LABEL:
        raise EncodingError(
            f'bad labels: dim[0] label must be {SURFACES_LABEL!r}, got {_clip(labels[0])}')
    names = parse_field_label(labels[1])
    for kind, values in (('size', sizes), ('stride', strides)):
        for value in values:
            if not is_int(value) or value < 0:
                raise EncodingError(f'bad layout: {kind} {_clip(value)} is not an int >= 0')
    count, num_fields = int(sizes[0]), int(sizes[1])
    if num_fields != len(names):
        raise EncodingError(
            f'bad layout: dim[1] size {num_fields} but its label names {len(names)} fields')
    if strides[1] != num_fields or strides[0] != count * num_fields:
        raise EncodingError(
            f'bad layout: strides {list(strides)} should be [{count * num_fields}, '
            f'{num_fields}] for {count} surfaces x {num_fields} fields')
    return count, names


def _header_value(data: np.ndarray, slot: int) -> float:
    value = float(data[slot])
    if not math.isfinite(value):
        raise EncodingError(f'not finite: header slot {slot} ({HEADER_SLOTS[slot]}) is {value}')
    return value


def _header_int(data: np.ndarray, slot: int) -> int:
    value = _header_value(data, slot)
    if not value.is_integer():
        raise EncodingError(
            f'not an integer: header slot {slot} ({HEADER_SLOTS[slot]}) is {value!r}')
    return int(value)


def decode_dims(labels: Sequence[str], sizes: Sequence[int], strides: Sequence[int],
                data_offset: int, data: Sequence[float],
                max_surfaces: int = DEFAULT_MAX_SURFACES) -> DecodedDims:
    """
    Decode and validate the contents of a dims message.

    Parameters
    ----------
    labels, sizes, strides : sequence
        ``layout.dim[i].label``, ``.size`` and ``.stride``.
    data_offset : int
        ``layout.data_offset``: number of header values.
    data : sequence of float
        ``data`` of the message.
    max_surfaces : int
        Reject sequences with more surfaces than this, and data longer than
        :func:`max_data_values` before reading it (:func:`check_message_size`).

    Returns
    -------
    DecodedDims
        The stamp, goal, start, friction model and per-surface fields.

    Raises
    ------
    EncodingError
        On any deviation from the documented layout (msg_defs/ContactSequence.md).

    """
    try:
        num_dims = max(len(labels), len(sizes), len(strides))
    except TypeError:
        raise EncodingError('bad layout: labels, sizes and strides must be sequences') from None
    try:
        num_data = len(data)
    except TypeError:
        raise EncodingError(
            f'bad data: not a sequence of float64 (got {type(data).__name__})') from None
    check_message_size(0, num_dims, num_data, max_surfaces)  # bounds num_dims: O(1) below
    check_message_size(0, num_dims, num_data, max_surfaces, label_length=sum(
        len(label) for label in labels if isinstance(label, str)))
    count, names = _check_layout(labels, sizes, strides)
    try:
        values = np.asarray(data, dtype=float).reshape(-1)
    except (TypeError, ValueError) as error:
        raise EncodingError(f'bad data: not a sequence of float64 ({error})') from None
    if len(values) < HEADER_SIZE:
        raise EncodingError(
            f'data too short: {len(values)} values cannot hold the {HEADER_SIZE}-value '
            f'version {FORMAT_VERSION} header')
    magic = float(values[SLOT_MAGIC])
    if magic != MAGIC:
        raise EncodingError(
            f'bad magic: header slot 0 is {magic!r}, expected {MAGIC} (ASCII GIWC); '
            'not a giwc_planner contact sequence')
    version = _header_int(values, SLOT_VERSION)
    if version not in SUPPORTED_VERSIONS:
        raise EncodingError(
            f'unsupported format version {version}; this decoder reads version(s) '
            f'{list(SUPPORTED_VERSIONS)}')
    for slot in range(HEADER_SIZE):
        _header_value(values, slot)
    for slot in INTEGER_SLOTS:
        _header_int(values, slot)
    header_size = _header_int(values, SLOT_HEADER_SIZE)
    if not is_int(data_offset) or data_offset != header_size or header_size != HEADER_SIZE:
        raise EncodingError(
            f'bad header size: layout.data_offset is {data_offset!r} and slot 2 '
            f'(header_size) is {header_size}; version {version} needs both = {HEADER_SIZE}')
    field_count = _header_int(values, SLOT_FIELD_COUNT)
    if field_count != len(names):
        raise EncodingError(
            f'bad layout: header slot 3 (field_count) is {field_count} but the dim[1] label '
            f'names {len(names)} fields')
    header_count = _header_int(values, SLOT_SURFACE_COUNT)
    if header_count != count:
        raise EncodingError(
            f'size mismatch: header slot 6 (surface_count) is {header_count} but layout '
            f'dim[0] size is {count}')
    if count < 1:
        raise EncodingError('no surfaces: a contact sequence needs at least one surface')
    if count > max_surfaces:
        raise EncodingError(f'too many surfaces: {count} > max_surfaces = {max_surfaces}')
    expected = HEADER_SIZE + count * len(names)
    if len(values) != expected:
        which = 'short' if len(values) < expected else 'long'
        raise EncodingError(
            f'data too {which}: {len(values)} values but the layout says {expected} '
            f'(data_offset {HEADER_SIZE} + {count} surfaces x {len(names)} fields)')
    stamp_ns = join_stamp(_header_int(values, SLOT_STAMP_SEC),
                          _header_int(values, SLOT_STAMP_NANOSEC))
    has_start = _header_int(values, SLOT_HAS_START)
    start_values = values[SLOT_START_X:SLOT_START_Z + 1].copy()
    if has_start not in (0, 1):
        raise EncodingError(f'bad has_start flag: slot 10 is {has_start}, must be 0 or 1')
    if has_start == 0 and np.any(start_values != 0.0):
        raise EncodingError(
            f'bad has_start flag: slot 10 is 0 but start slots 11-13 are '
            f'{start_values.tolist()}, must be 0.0')
    code = _header_int(values, SLOT_FRICTION_MODEL)
    if code not in _FRICTION_MODEL_NAMES:
        raise EncodingError(
            f'unknown friction model code {code} in slot 14; known codes '
            f'{_FRICTION_MODEL_NAMES}')
    rows = values[HEADER_SIZE:].reshape(count, len(names))
    fields = {}
    for column, name in enumerate(names):
        array = rows[:, column].copy()
        bad = np.nonzero(~np.isfinite(array))[0]
        if bad.size:
            raise EncodingError(
                f'not finite: surface {int(bad[0])} field {name!r} is {array[bad[0]]}')
        array.setflags(write=False)
        fields[name] = array
    _check_fields(fields)
    goal = values[SLOT_GOAL_X:SLOT_GOAL_Z + 1].copy()
    _check_point('goal', goal)
    goal.setflags(write=False)
    start = None
    if has_start:
        start = start_values
        _check_point('start', start)
        start.setflags(write=False)
    return DecodedDims(version=version, stamp_ns=stamp_ns, count=count, goal=goal,
                       start=start, friction_model=_FRICTION_MODEL_NAMES[code], fields=fields)


def _check_point(name: str, point: np.ndarray):
    if np.any(np.abs(point) > MAX_COORDINATE_M):
        raise EncodingError(
            f'{name} out of range: {name} {point.tolist()} has a coordinate beyond '
            f'+-{MAX_COORDINATE_M:g} m')


#: Range checks of the per-surface fields, in order: (field, predicate, reason text).
_FIELD_CHECKS = (
    ('length', lambda f: f['length'] > 0.0, 'length must be > 0 m'),
    ('length', lambda f: f['length'] <= MAX_SURFACE_SIZE_M,
     f'length must be <= {MAX_SURFACE_SIZE_M:g} m'),
    ('width', lambda f: f['width'] > 0.0, 'width must be > 0 m'),
    ('width', lambda f: f['width'] <= MAX_SURFACE_SIZE_M,
     f'width must be <= {MAX_SURFACE_SIZE_M:g} m'),
    ('mu', lambda f: f['mu'] > 0.0, 'mu must be > 0'),
    ('mu', lambda f: f['mu'] <= MAX_MU, f'mu must be <= {MAX_MU:g}'),
    ('t_on', lambda f: f['t_on'] >= 0.0, 't_on must be >= 0 s'),
    ('t_on', lambda f: f['t_on'] <= MAX_TIME_S, f't_on must be <= {MAX_TIME_S:g} s'),
    ('t_off', lambda f: f['t_off'] > f['t_on'], 't_off must be > t_on'),
    ('t_off', lambda f: f['t_off'] <= MAX_TIME_S, f't_off must be <= {MAX_TIME_S:g} s'),
)


def _check_fields(fields: Dict[str, np.ndarray]):
    for name, predicate, text in _FIELD_CHECKS:
        bad = np.nonzero(~predicate(fields))[0]
        if bad.size:
            index = int(bad[0])
            detail = f'got {float(fields[name][index])!r}'
            if name == 't_off':
                detail = (f'got [{float(fields["t_on"][index])!r}, '
                          f'{float(fields["t_off"][index])!r})')
            raise EncodingError(f'surface {index}: {text}, {detail}')


def build_sequence(positions: Any, quaternions: Any, dims: DecodedDims,
                   name: str = '') -> ContactSequence:
    """
    Assemble a :class:`ContactSequence` from decoded poses and dims.

    Surface ``i`` gets pose ``i`` and row ``i`` of the fields; it is named ``surface_i``.

    Parameters
    ----------
    positions : array_like
        Shape (n, 3), surface centers [m].
    quaternions : array_like
        Shape (n, 4), orientations ``(x, y, z, w)``.
    dims : DecodedDims
        Result of :func:`decode_dims`.
    name : str
        Name of the sequence.

    Returns
    -------
    ContactSequence
        The sequence.

    Raises
    ------
    EncodingError
        If the poses are invalid or do not match ``dims``, or the model rejects a surface
        (the message names the surface index).

    """
    positions, quaternions = check_pose_arrays(positions, quaternions, dims.count)
    phases = []
    for index in range(dims.count):
        try:
            surface = ContactSurface(
                center=positions[index], rotation=rotation_from_quaternion(quaternions[index]),
                length=float(dims.length[index]), width=float(dims.width[index]),
                mu=float(dims.mu[index]), friction_model=dims.friction_model,
                name=f'surface_{index}')
            phases.append(ContactPhase(surface, float(dims.t_on[index]),
                                       float(dims.t_off[index])))
        except ContactError as error:
            raise EncodingError(f'surface {index}: invalid contact surface: {error}') from None
    try:
        return ContactSequence(phases=tuple(phases), goal=dims.goal, start=dims.start,
                               name=name)
    except ContactError as error:
        raise EncodingError(f'invalid contact sequence: {error}') from None
