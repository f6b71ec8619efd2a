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
Topics of the planner and the ROS messages of its outputs (message classes only, no rclpy).

Every topic name, type and QoS kind is listed once, in :data:`TOPICS`; the node, the CLI and
the recorder all read it. A plan becomes:

- ``com_path`` (``nav_msgs/Path``): one stamped pose per step, stamps ``t0 + k dt``;
- ``com_trajectory`` (``trajectory_msgs/MultiDOFJointTrajectory``): joint ``com``, with
  position, velocity and acceleration per step and ``time_from_start``;
- ``contact_markers`` (``visualization_msgs/MarkerArray``): the contact rectangles, their
  normals and the CoM path coloured by support (single, double, multi);
- ``planner_status`` (``diagnostic_msgs/DiagnosticArray``): one status per event.
"""

from typing import Dict, Mapping, Optional, Sequence

from builtin_interfaces.msg import Duration
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, Pose, PoseStamped, Quaternion, Transform, Twist, Vector3
from nav_msgs.msg import Path
import numpy as np
from std_msgs.msg import ColorRGBA, Header
from trajectory_msgs.msg import MultiDOFJointTrajectory, MultiDOFJointTrajectoryPoint
from visualization_msgs.msg import Marker, MarkerArray

from .messages import ns_to_stamp
from ..geometry.contact import quaternion_from_rotation
from ..geometry.schedule import ContactSequence
from ..plan import Plan

#: topic -> (ROS type, QoS kind). 'latched' = reliable, transient local, depth 1 (a late
#: subscriber such as RViz still gets the last plan); 'reliable' = reliable, volatile.
TOPICS = {
    'contact_sequence': ('geometry_msgs/msg/PoseArray', 'reliable'),
    'contact_sequence/dims': ('std_msgs/msg/Float64MultiArray', 'reliable'),
    'com_state': ('nav_msgs/msg/Odometry', 'reliable'),
    'com_path': ('nav_msgs/msg/Path', 'latched'),
    'com_trajectory': ('trajectory_msgs/msg/MultiDOFJointTrajectory', 'latched'),
    'contact_markers': ('visualization_msgs/msg/MarkerArray', 'latched'),
    'planner_status': ('diagnostic_msgs/msg/DiagnosticArray', 'reliable'),
}

#: Output topics, in the order they are published.
OUTPUT_TOPICS = ('com_path', 'com_trajectory', 'contact_markers')

#: Name of the status entry in ``planner_status``.
STATUS_NAME = 'giwc_planner'

#: Marker colours (r, g, b, a) by number of active contacts (3 means 3 or more).
SUPPORT_COLOURS = {1: (0.2, 0.75, 0.2, 1.0), 2: (0.85, 0.15, 0.15, 1.0),
                   3: (0.2, 0.4, 0.9, 1.0), 0: (0.6, 0.6, 0.6, 1.0)}
SURFACE_COLOUR = (0.55, 0.55, 0.6, 0.6)
#: Thickness of a drawn contact rectangle [m].
SURFACE_THICKNESS = 0.01


def _header(frame_id: str, stamp_ns: int) -> Header:
    return Header(frame_id=frame_id, stamp=ns_to_stamp(stamp_ns))


def _duration(seconds: float) -> Duration:
    nanoseconds = int(round(seconds * 1e9))
    return Duration(sec=nanoseconds // 1_000_000_000, nanosec=nanoseconds % 1_000_000_000)


def _point(vector: Sequence[float]) -> Point:
    return Point(x=float(vector[0]), y=float(vector[1]), z=float(vector[2]))


def _vector(vector: Sequence[float]) -> Vector3:
    return Vector3(x=float(vector[0]), y=float(vector[1]), z=float(vector[2]))


def _colour(rgba: Sequence[float]) -> ColorRGBA:
    return ColorRGBA(r=float(rgba[0]), g=float(rgba[1]), b=float(rgba[2]), a=float(rgba[3]))


def plan_to_path(plan: Plan, frame_id: str, stamp_ns: int) -> Path:
    """
    Convert a plan to ``nav_msgs/Path``: pose ``k`` is stamped ``stamp + t_k``.

    Parameters
    ----------
    plan : Plan
        The plan.
    frame_id : str
        Planning frame.
    stamp_ns : int
        Plan start time [ns].

    Returns
    -------
    nav_msgs.msg.Path
        One pose per step, identity orientation.

    """
    path = Path(header=_header(frame_id, stamp_ns))
    for time_s, position in zip(plan.times, plan.positions):
        pose = Pose(position=_point(position), orientation=Quaternion(w=1.0))
        path.poses.append(PoseStamped(
            header=_header(frame_id, stamp_ns + int(round(time_s * 1e9))), pose=pose))
    return path


def plan_to_trajectory(plan: Plan, frame_id: str, stamp_ns: int) -> MultiDOFJointTrajectory:
    """
    Convert a plan to ``trajectory_msgs/MultiDOFJointTrajectory`` (joint ``com``).

    Returns
    -------
    trajectory_msgs.msg.MultiDOFJointTrajectory
        Positions [m], linear velocities [m/s] and accelerations [m/s^2] per step.

    """
    trajectory = MultiDOFJointTrajectory(header=_header(frame_id, stamp_ns), joint_names=['com'])
    for k, time_s in enumerate(plan.times):
        trajectory.points.append(MultiDOFJointTrajectoryPoint(
            transforms=[Transform(translation=_vector(plan.positions[k]),
                                  rotation=Quaternion(w=1.0))],
            velocities=[Twist(linear=_vector(plan.velocities[k]))],
            accelerations=[Twist(linear=_vector(plan.accelerations[k]))],
            time_from_start=_duration(float(time_s))))
    return trajectory


def trajectory_to_arrays(trajectory: MultiDOFJointTrajectory) -> Dict[str, np.ndarray]:
    """
    Read positions, velocities, accelerations and times back from a trajectory message.

    Returns
    -------
    dict
        ``times`` (N + 1,) [s] and ``positions``, ``velocities``, ``accelerations``
        (N + 1, 3).

    """
    def xyz(vector):
        return [vector.x, vector.y, vector.z]
    points = trajectory.points
    return {
        'times': np.array([p.time_from_start.sec + 1e-9 * p.time_from_start.nanosec
                           for p in points]),
        'positions': np.array([xyz(p.transforms[0].translation) for p in points]),
        'velocities': np.array([xyz(p.velocities[0].linear) for p in points]),
        'accelerations': np.array([xyz(p.accelerations[0].linear) for p in points]),
    }


def plan_to_markers(plan: Plan, sequence: ContactSequence, frame_id: str,
                    stamp_ns: int) -> MarkerArray:
    """
    Draw the contact surfaces and the CoM path for RViz and Foxglove.

    Returns
    -------
    visualization_msgs.msg.MarkerArray
        A ``DELETEALL`` marker, then per surface a thin cube (namespace ``surfaces``) and a
        normal arrow (``normals``), then the path as a line strip and a sphere list
        coloured by the number of active contacts (``com_path``).

    """
    header = _header(frame_id, stamp_ns)
    markers = [Marker(header=header, action=Marker.DELETEALL)]
    for index, phase in enumerate(sequence.phases):
        surface = phase.surface
        orientation = quaternion_from_rotation(surface.rotation)
        markers.append(Marker(
            header=header, ns='surfaces', id=index, type=Marker.CUBE, action=Marker.ADD,
            pose=Pose(position=_point(surface.center - 0.5 * SURFACE_THICKNESS
                                      * surface.normal),
                      orientation=Quaternion(x=float(orientation[0]), y=float(orientation[1]),
                                             z=float(orientation[2]),
                                             w=float(orientation[3]))),
            scale=_vector([surface.length, surface.width, SURFACE_THICKNESS]),
            color=_colour(SURFACE_COLOUR), text=surface.name))
        markers.append(Marker(
            header=header, ns='normals', id=index, type=Marker.ARROW, action=Marker.ADD,
            points=[_point(surface.center), _point(surface.center + 0.1 * surface.normal)],
            scale=_vector([0.01, 0.02, 0.02]), color=_colour(SURFACE_COLOUR)))
    line = Marker(header=header, ns='com_path', id=0, type=Marker.LINE_STRIP,
                  action=Marker.ADD, scale=_vector([0.005, 0.0, 0.0]),
                  color=_colour((0.1, 0.1, 0.1, 0.8)), pose=Pose(orientation=Quaternion(w=1.0)))
    spheres = Marker(header=header, ns='com_path', id=1, type=Marker.SPHERE_LIST,
                     action=Marker.ADD, scale=_vector([0.02, 0.02, 0.02]),
                     color=_colour((1.0, 1.0, 1.0, 1.0)),
                     pose=Pose(orientation=Quaternion(w=1.0)))
    for position, count in zip(plan.positions, plan.num_contacts):
        line.points.append(_point(position))
        spheres.points.append(_point(position))
        spheres.colors.append(_colour(SUPPORT_COLOURS[min(int(count), 3)]))
    markers += [line, spheres]
    return MarkerArray(markers=markers)


def make_status(level: str, message: str, values: Mapping[str, object], stamp_ns: int,
                hardware_id: Optional[str] = None) -> DiagnosticArray:
    """
    Build a ``planner_status`` message.

    Parameters
    ----------
    level : str
        ``'ok'``, ``'warn'`` or ``'error'``.
    message : str
        Human-readable summary (for example the rejection reason).
    values : mapping
        Key/values (stringified), for example ``event``, ``status``, ``iterations``.
    stamp_ns : int
        Stamp [ns].
    hardware_id : str, optional
        Defaults to the frame-independent ``giwc_planner``.

    Returns
    -------
    diagnostic_msgs.msg.DiagnosticArray
        One status named :data:`STATUS_NAME`.

    """
    levels = {'ok': DiagnosticStatus.OK, 'warn': DiagnosticStatus.WARN,
              'error': DiagnosticStatus.ERROR}
    status = DiagnosticStatus(level=levels[level], name=STATUS_NAME, message=message,
                              hardware_id=hardware_id or STATUS_NAME,
                              values=[KeyValue(key=str(k), value=str(v))
                                      for k, v in values.items()])
    return DiagnosticArray(header=Header(stamp=ns_to_stamp(stamp_ns)), status=[status])


def status_values(status_message: DiagnosticArray) -> Dict[str, str]:
    """Return the key/values of the first status of a ``planner_status`` message."""
    status = status_message.status[0]
    return dict({kv.key: kv.value for kv in status.values}, message=status.message,
                level=str(int.from_bytes(status.level, 'little')
                          if isinstance(status.level, bytes) else status.level))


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
