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
The planner's ROS messages as plain Python: nested dicts keyed by the ``.msg`` field names.

Every message the planner sends (the contact-sequence halves of
``msg_defs/ContactSequence.md``, ``com_path``, ``com_trajectory``, ``contact_markers`` and
``planner_status``) is built here once, without importing rclpy or a message package: the
ROS layer turns the dicts into message objects (:func:`giwc_planner.ros.conversion.
to_message`), ``giwc-plan`` serializes them straight to CDR for its bags
(:mod:`giwc_planner.formats.cdr`). Stamps are int nanoseconds until here.

A plan becomes:

- ``com_path`` (``nav_msgs/Path``): one stamped pose per step, stamps ``t0 + k dt``;
- ``com_trajectory`` (``trajectory_msgs/MultiDOFJointTrajectory``): joint ``com``, with
  position, velocity and acceleration per step and ``time_from_start``;
- ``contact_markers`` (``visualization_msgs/MarkerArray``): the contact rectangles, their
  normals and the CoM path coloured by support (single, double, multi);
- ``planner_status`` (``diagnostic_msgs/DiagnosticArray``): one status per event.
"""

from typing import Dict, List, Mapping, Optional, Sequence, Tuple

import numpy as np

from .encoding import encode_dims
from .pose_arrays import sequence_to_pose_arrays
from .stamps import split_stamp
from .topics import PLAN_TOPICS
from ..exceptions import EncodingError
from ..geometry.rotations import quaternion_from_rotation
from ..geometry.schedule import ContactSequence
from ..plan import Plan

#: Name of the status entry in ``planner_status`` (and its default hardware id).
STATUS_NAME = 'giwc_planner'
#: ``diagnostic_msgs/DiagnosticStatus`` levels.
LEVELS = {'ok': 0, 'warn': 1, 'error': 2, 'stale': 3}
#: ``visualization_msgs/Marker`` types and actions used here.
MARKER_ARROW, MARKER_CUBE, MARKER_LINE_STRIP, MARKER_SPHERE_LIST = 0, 1, 4, 7
MARKER_ADD, MARKER_DELETEALL = 0, 3
#: Marker colours (r, g, b, a) by number of active contacts (3 means 3 or more).
SUPPORT_COLOURS = {1: (0.2, 0.75, 0.2, 1.0), 2: (0.85, 0.15, 0.15, 1.0),
                   3: (0.2, 0.4, 0.9, 1.0), 0: (0.6, 0.6, 0.6, 1.0)}
SURFACE_COLOUR = (0.55, 0.55, 0.6, 0.6)
#: Thickness of a drawn contact rectangle [m].
SURFACE_THICKNESS = 0.01


def stamp(stamp_ns: int) -> Dict[str, int]:
    """
    Return a ``builtin_interfaces/Time`` dict of int nanoseconds (int32 seconds).

    0 is a valid output stamp (simulated time before the first ``/clock``); a sequence's
    own stamp must be > 0 (:func:`giwc_planner.formats.stamps.split_stamp`).
    """
    if stamp_ns == 0:
        return {'sec': 0, 'nanosec': 0}
    sec, nanosec = split_stamp(stamp_ns)
    return {'sec': sec, 'nanosec': nanosec}


def header(frame_id: str, stamp_ns: int) -> Dict:
    """Return a ``std_msgs/Header`` dict."""
    return {'frame_id': frame_id, 'stamp': stamp(stamp_ns)}


def duration(seconds: float) -> Dict[str, int]:
    """Return a ``builtin_interfaces/Duration`` dict of ``seconds`` >= 0 [s]."""
    nanoseconds = int(round(seconds * 1e9))
    return {'sec': nanoseconds // 1_000_000_000, 'nanosec': nanoseconds % 1_000_000_000}


def vector(values: Sequence[float]) -> Dict[str, float]:
    """Return a ``geometry_msgs/Point`` or ``Vector3`` dict."""
    return {'x': float(values[0]), 'y': float(values[1]), 'z': float(values[2])}


def quaternion(values: Sequence[float] = (0.0, 0.0, 0.0, 1.0)) -> Dict[str, float]:
    """Return a ``geometry_msgs/Quaternion`` dict of ``(x, y, z, w)``."""
    return {'x': float(values[0]), 'y': float(values[1]), 'z': float(values[2]),
            'w': float(values[3])}


def colour(rgba: Sequence[float]) -> Dict[str, float]:
    """Return a ``std_msgs/ColorRGBA`` dict."""
    return {'r': float(rgba[0]), 'g': float(rgba[1]), 'b': float(rgba[2]),
            'a': float(rgba[3])}


def encode_sequence(sequence: ContactSequence, stamp_ns: int,
                    frame_id: str) -> Tuple[Dict, Dict]:
    """
    Encode a sequence as its PoseArray and dims messages (``msg_defs/ContactSequence.md``).

    Parameters
    ----------
    sequence : ContactSequence
        The sequence, expressed in ``frame_id``.
    stamp_ns : int
        Identity of the sequence [ns], the time of its t = 0; both messages carry it.
    frame_id : str
        Planning frame, non-empty.

    Returns
    -------
    tuple of dict
        ``geometry_msgs/PoseArray`` (topic ``contact_sequence``) and
        ``std_msgs/Float64MultiArray`` (topic ``contact_sequence/dims``).

    Raises
    ------
    EncodingError
        If the stamp or frame is invalid, or the sequence cannot be encoded.

    """
    if not isinstance(frame_id, str) or not frame_id:
        raise EncodingError(f'empty frame_id: the planning frame must be named, got {frame_id!r}')
    layout = encode_dims(sequence, stamp_ns)
    positions, quaternions = sequence_to_pose_arrays(sequence)
    poses = {'header': header(frame_id, stamp_ns),
             'poses': [{'position': vector(p), 'orientation': quaternion(q)}
                       for p, q in zip(positions, quaternions)]}
    dims = {'layout': {'dim': [{'label': label, 'size': int(size), 'stride': int(stride)}
                               for label, size, stride in zip(layout.labels, layout.sizes,
                                                              layout.strides)],
                       'data_offset': int(layout.data_offset)},
            'data': [float(value) for value in np.ravel(layout.data)]}
    return poses, dims


def path(plan: Plan, frame_id: str, stamp_ns: int) -> Dict:
    """
    Return the ``nav_msgs/Path`` of a plan: pose ``k`` is stamped ``stamp + t_k``.

    Parameters
    ----------
    plan : Plan
        The plan.
    frame_id : str
        Planning frame.
    stamp_ns : int
        Time of the plan's step 0 [ns].

    """
    rotation = quaternion()
    return {'header': header(frame_id, stamp_ns),
            'poses': [{'header': header(frame_id, stamp_ns + int(round(t * 1e9))),
                       'pose': {'position': vector(p), 'orientation': rotation}}
                      for t, p in zip(plan.times, plan.positions)]}


def trajectory(plan: Plan, frame_id: str, stamp_ns: int) -> Dict:
    """
    Return the ``trajectory_msgs/MultiDOFJointTrajectory`` of a plan (joint ``com``).

    Positions [m], linear velocities [m/s] and accelerations [m/s^2] per step, with
    ``time_from_start`` measured from ``stamp_ns`` (the plan's step 0).
    """
    rotation = quaternion()
    return {'header': header(frame_id, stamp_ns), 'joint_names': ['com'],
            'points': [{'transforms': [{'translation': vector(plan.positions[k]),
                                        'rotation': rotation}],
                        'velocities': [{'linear': vector(plan.velocities[k])}],
                        'accelerations': [{'linear': vector(plan.accelerations[k])}],
                        'time_from_start': duration(float(t))}
                       for k, t in enumerate(plan.times)]}


def markers(plan: Plan, sequence: ContactSequence, frame_id: str, stamp_ns: int) -> Dict:
    """
    Return the ``visualization_msgs/MarkerArray`` drawing the contacts and the CoM path.

    A ``DELETEALL`` marker, then per surface a thin cube (namespace ``surfaces``) and a
    normal arrow (``normals``), then the path as a line strip and a sphere list coloured by
    the number of active contacts (``com_path``).
    """
    head = header(frame_id, stamp_ns)
    result = [{'header': head, 'action': MARKER_DELETEALL}]
    for index, phase in enumerate(sequence.phases):
        surface = phase.surface
        result.append({
            'header': head, 'ns': 'surfaces', 'id': index, 'type': MARKER_CUBE,
            'action': MARKER_ADD, 'text': surface.name,
            'pose': {'position': vector(surface.center
                                        - 0.5 * SURFACE_THICKNESS * surface.normal),
                     'orientation': quaternion(quaternion_from_rotation(surface.rotation))},
            'scale': vector([surface.length, surface.width, SURFACE_THICKNESS]),
            'color': colour(SURFACE_COLOUR)})
        result.append({
            'header': head, 'ns': 'normals', 'id': index, 'type': MARKER_ARROW,
            'action': MARKER_ADD, 'pose': {'orientation': quaternion()},
            'points': [vector(surface.center), vector(surface.center + 0.1 * surface.normal)],
            'scale': vector([0.01, 0.02, 0.02]), 'color': colour(SURFACE_COLOUR)})
    points = [vector(p) for p in plan.positions]
    result.append({'header': head, 'ns': 'com_path', 'id': 0, 'type': MARKER_LINE_STRIP,
                   'action': MARKER_ADD, 'scale': vector([0.005, 0.0, 0.0]),
                   'color': colour((0.1, 0.1, 0.1, 0.8)),
                   'pose': {'orientation': quaternion()}, 'points': points})
    result.append({'header': head, 'ns': 'com_path', 'id': 1, 'type': MARKER_SPHERE_LIST,
                   'action': MARKER_ADD, 'scale': vector([0.02, 0.02, 0.02]),
                   'color': colour((1.0, 1.0, 1.0, 1.0)),
                   'pose': {'orientation': quaternion()}, 'points': points,
                   'colors': [colour(SUPPORT_COLOURS[min(int(c), 3)])
                              for c in plan.num_contacts]})
    return {'markers': result}


def status(level: str, message: str, values: Mapping[str, object], stamp_ns: int,
           hardware_id: Optional[str] = None, name: str = STATUS_NAME) -> Dict:
    """
    Return a ``diagnostic_msgs/DiagnosticArray`` with one status.

    Parameters
    ----------
    level : str
        A key of :data:`LEVELS`.
    message : str
        Human-readable summary (for example the rejection reason).
    values : mapping
        Key/values (stringified), for example ``event``, ``status``, ``iterations``.
    stamp_ns : int
        Stamp [ns].
    hardware_id : str, optional
        Defaults to :data:`STATUS_NAME`.
    name : str
        The status name (the node uses its fully qualified name on ``/diagnostics``).

    """
    return {'header': {'stamp': stamp(stamp_ns), 'frame_id': ''},
            'status': [{'level': LEVELS[level], 'name': name, 'message': message,
                        'hardware_id': hardware_id or STATUS_NAME,
                        'values': [{'key': str(k), 'value': str(v)}
                                   for k, v in values.items()]}]}


def plan_summary(plan: Plan) -> Dict[str, object]:
    """Return the status key/values that describe a successful plan."""
    return {
        'status': plan.status, 'return_status': plan.return_status,
        'iterations': plan.iterations, 'steps': plan.num_steps,
        'formulation': plan.formulation,
        'cone_time_s': f'{plan.cone_time_s:.6f}', 'build_time_s': f'{plan.build_time_s:.6f}',
        'solve_time_s': f'{plan.solve_time_s:.6f}',
        'min_margin': f'{plan.min_margin:.6g}',
        'verification': f'{plan.verification:.3g}',
        'verify_time_s': f'{plan.verify_time_s:.6f}',
    }


def plan_messages(plan: Plan, sequence: ContactSequence, frame_id: str, stamp_ns: int,
                  topics: Sequence[str] = PLAN_TOPICS) -> List[Tuple[str, Dict]]:
    """
    Return ``(topic, message)`` of the plan outputs in ``topics``, in publishing order.

    :data:`~giwc_planner.formats.topics.PLAN_TOPICS` order: the trajectory a controller
    tracks first, then the path, then the markers (the costliest, for people).
    """
    builders = {'com_trajectory': lambda: trajectory(plan, frame_id, stamp_ns),
                'com_path': lambda: path(plan, frame_id, stamp_ns),
                'contact_markers': lambda: markers(plan, sequence, frame_id, stamp_ns)}
    return [(topic, builders[topic]()) for topic in PLAN_TOPICS if topic in topics]
