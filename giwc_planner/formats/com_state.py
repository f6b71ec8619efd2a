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
The measured CoM state (``nav_msgs/Odometry`` on ``com_state``): conventions and checks.

Odometry conventions (REP 105, ``nav_msgs/Odometry``'s own comments):

- ``pose`` is in ``header.frame_id``, which must be the planning frame (``frame_id``
  parameter); an empty ``header.frame_id`` means the planning frame;
- ``twist`` is in ``child_frame_id``: its linear part is rotated into the planning frame with
  the pose's orientation, ``v = R(q) v_child``. An empty ``child_frame_id``, or one equal to
  ``header.frame_id``, means the twist is already in the planning frame;
- the position is the CoM [m], the linear velocity the CoM's [m/s]; angular parts and
  covariances are not used.

A state is used only when it is **finite and plausible** (``|position| <= 1e4 m`` per
coordinate, like every pose of the encoding; ``|velocity| <= 100 m/s``; a unit quaternion
within 1e-3 when the twist has to be rotated) and **fresh**: its stamp and its receipt are
both within ``com_state_timeout`` of now (ROS clock, so simulated time works), and its
stamp is not in the future by more than that. A stamp of 0 is never fresh.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence

import numpy as np

from .pose_arrays import MAX_COORDINATE_M, QUATERNION_NORM_TOLERANCE
from ..exceptions import EncodingError
from ..geometry.rotations import rotation_from_quaternion

#: Largest CoM speed accepted [m/s] (a humanoid's CoM moves at a few m/s).
MAX_SPEED_M_S = 100.0
#: Largest CDR size of a ``com_state`` message [bytes]: an Odometry is 700 bytes with its
#: covariances, plus two frame ids (longer ones are not frame ids).
MAX_ODOMETRY_BYTES = 4096


@dataclass(frozen=True, eq=False)
class ComState:
    """
    A checked CoM state in the planning frame.

    Attributes
    ----------
    stamp_ns : int
        Measurement time [ns] (ROS clock).
    received_ns : int
        Receipt time [ns] (ROS clock).
    position : np.ndarray
        Shape (3,), CoM position [m].
    velocity : np.ndarray
        Shape (3,), CoM velocity [m/s].

    """

    stamp_ns: int
    received_ns: int
    position: np.ndarray
    velocity: np.ndarray


def make_com_state(stamp_ns: int, received_ns: int, frame_id: str, child_frame_id: str,
                   position: Sequence[float], orientation: Sequence[float],
                   linear_velocity: Sequence[float], planning_frame: str) -> ComState:
    """
    Check an Odometry's fields and return the state in the planning frame.

    Parameters
    ----------
    stamp_ns, received_ns : int
        ``header.stamp`` and the receipt time [ns].
    frame_id, child_frame_id : str
        ``header.frame_id`` and ``child_frame_id``.
    position : Sequence[float]
        ``pose.pose.position`` [m].
    orientation : Sequence[float]
        ``pose.pose.orientation`` ``(x, y, z, w)``.
    linear_velocity : Sequence[float]
        ``twist.twist.linear`` in ``child_frame_id`` [m/s].
    planning_frame : str
        The planning frame.

    Raises
    ------
    EncodingError
        ``wrong_frame: ...`` or ``bad_state: ...`` with the offending values.

    """
    if frame_id not in ('', planning_frame):
        raise EncodingError(f'wrong_frame: com_state pose in frame {frame_id!r}, not the '
                            f'planning frame {planning_frame!r}')
    p = np.asarray(position, dtype=float).reshape(3)
    v = np.asarray(linear_velocity, dtype=float).reshape(3)
    if not (np.all(np.isfinite(p)) and np.all(np.abs(p) <= MAX_COORDINATE_M)):
        raise EncodingError(f'bad_state: com_state position {p.tolist()} m is not finite or '
                            f'outside +-{MAX_COORDINATE_M:g} m')
    if not (np.all(np.isfinite(v)) and float(np.linalg.norm(v)) <= MAX_SPEED_M_S):
        raise EncodingError(f'bad_state: com_state velocity {v.tolist()} m/s is not finite or '
                            f'faster than {MAX_SPEED_M_S:g} m/s')
    if child_frame_id not in ('', frame_id, planning_frame):
        q = np.asarray(orientation, dtype=float).reshape(4)
        norm = float(np.linalg.norm(q)) if np.all(np.isfinite(q)) else math.nan
        if not abs(norm - 1.0) <= QUATERNION_NORM_TOLERANCE:
            raise EncodingError(f'bad_state: com_state orientation {q.tolist()} is not a unit '
                                f'quaternion (norm {norm:.6g}), so its twist in '
                                f'{child_frame_id!r} cannot be rotated into the planning frame')
        v = rotation_from_quaternion(q / norm) @ v
    return ComState(int(stamp_ns), int(received_ns), p, v)


def staleness(state: Optional[ComState], now_ns: int, timeout_s: float) -> Optional[str]:
    """
    Return why ``state`` is not fresh at ``now_ns``, or None when it is.

    Parameters
    ----------
    state : ComState or None
        The latest checked state.
    now_ns : int
        Now [ns] (ROS clock).
    timeout_s : float
        ``com_state_timeout`` [s].

    """
    if state is None:
        return 'no com_state received'
    limit = int(timeout_s * 1e9)
    if state.stamp_ns <= 0:
        return 'com_state stamped 0'
    age = now_ns - state.stamp_ns
    if age > limit:
        return f'com_state stamped {age * 1e-9:.3f} s ago (com_state_timeout {timeout_s:g} s)'
    if age < -limit:
        return f'com_state stamped {-age * 1e-9:.3f} s in the future'
    if now_ns - state.received_ns > limit:
        return (f'com_state received {(now_ns - state.received_ns) * 1e-9:.3f} s ago '
                f'(com_state_timeout {timeout_s:g} s)')
    return None
