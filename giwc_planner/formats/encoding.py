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
"""

from dataclasses import dataclass
import math
import re
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from .pose_arrays import check_pose_arrays
from .stamps import check_stamp_ns, is_int, join_stamp, MAX_STAMP_SEC, NS_PER_S, split_stamp
from ..exceptions import ContactError, EncodingError
from ..geometry.contact import ContactSurface, FRICTION_MODELS, rotation_from_quaternion
from ..geometry.schedule import ContactPhase, ContactSequence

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

#: Default limit on the number of surfaces of one sequence.
DEFAULT_MAX_SURFACES = 64
_FIELD_NAME = re.compile(r'^[a-z][a-z0-9_]*$')

assert len(HEADER_SLOTS) == HEADER_SIZE
assert set(FRICTION_MODEL_CODES) == set(FRICTION_MODELS)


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
        The stamp [ns], or None if the magic or the stamp slots are missing or not integers
        (such a message can be dropped; :func:`decode_dims` says why).

    """
    if len(data) < HEADER_SIZE or float(data[SLOT_MAGIC]) != MAGIC:
        return None
    sec, nanosec = float(data[SLOT_STAMP_SEC]), float(data[SLOT_STAMP_NANOSEC])
    if not (math.isfinite(sec) and math.isfinite(nanosec) and sec.is_integer()
            and nanosec.is_integer()):
        return None
    return join_stamp(int(sec), int(nanosec))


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


def parse_field_label(label: str) -> Tuple[str, ...]:
    """
    Parse the label of layout dimension 1 into field names.

    Parameters
    ----------
    label : str
        Comma-separated field names, for example ``'length,width,mu,t_on,t_off'``.

    Returns
    -------
    tuple of str
        Field names in data order.

    Raises
    ------
    EncodingError
        If a name is empty or malformed, repeated, or a required field is missing.

    """
    if not isinstance(label, str):
        raise EncodingError(f'bad labels: dim[1] label must be a string, got {label!r}')
    names = tuple(name.strip() for name in label.split(','))
    for name in names:
        if not _FIELD_NAME.match(name):
            raise EncodingError(
                f'bad labels: field name {name!r} in dim[1] label {label!r} is empty or not '
                'a lower-case identifier')
    duplicates = sorted({name for name in names if names.count(name) > 1})
    if duplicates:
        raise EncodingError(f'bad labels: duplicate field(s) {duplicates} in {label!r}')
    missing = sorted(REQUIRED_FIELDS - set(names))
    if missing:
        raise EncodingError(
            f'bad labels: missing required field(s) {missing} in dim[1] label {label!r}')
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
            f'bad labels: dim[0] label must be {SURFACES_LABEL!r}, got {labels[0]!r}')
    names = parse_field_label(labels[1])
    for kind, values in (('size', sizes), ('stride', strides)):
        for value in values:
            if not is_int(value) or value < 0:
                raise EncodingError(f'bad layout: {kind} {value!r} is not an int >= 0')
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
        Reject sequences with more surfaces than this.

    Returns
    -------
    DecodedDims
        The stamp, goal, start, friction model and per-surface fields.

    Raises
    ------
    EncodingError
        On any deviation from the documented layout (msg_defs/ContactSequence.md).

    """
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
    sec = _header_int(values, SLOT_STAMP_SEC)
    nanosec = _header_int(values, SLOT_STAMP_NANOSEC)
    if not (0 <= sec <= MAX_STAMP_SEC and 0 <= nanosec < NS_PER_S):
        raise EncodingError(
            f'stamp out of range: sec {sec} must be in [0, {MAX_STAMP_SEC}] and nanosec '
            f'{nanosec} in [0, 999999999]')
    stamp_ns = check_stamp_ns(join_stamp(sec, nanosec))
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
    goal.setflags(write=False)
    start = None
    if has_start:
        start = start_values
        start.setflags(write=False)
    return DecodedDims(version=version, stamp_ns=stamp_ns, count=count, goal=goal,
                       start=start, friction_model=_FRICTION_MODEL_NAMES[code], fields=fields)


def _check_fields(fields: Dict[str, np.ndarray]):
    checks = (
        ('length', lambda f: f['length'] > 0.0, 'length must be > 0 m'),
        ('width', lambda f: f['width'] > 0.0, 'width must be > 0 m'),
        ('mu', lambda f: f['mu'] > 0.0, 'mu must be > 0'),
        ('t_on', lambda f: f['t_on'] >= 0.0, 't_on must be >= 0 s'),
        ('t_off', lambda f: f['t_off'] > f['t_on'], 't_off must be > t_on'),
    )
    for name, predicate, text in checks:
        bad = np.nonzero(~predicate(fields))[0]
        if bad.size:
            index = int(bad[0])
            detail = f'got {fields[name][index]!r}'
            if name == 't_off':
                detail = f'got [{fields["t_on"][index]!r}, {fields["t_off"][index]!r})'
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
