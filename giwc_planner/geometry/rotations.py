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
Rotations: skew matrices, quaternions ``(x, y, z, w)`` and roll-pitch-yaw angles.

Roll-pitch-yaw is ``R = Rz(yaw) Ry(pitch) Rx(roll)`` (radians) throughout the package, as in
the scenario files' ``rpy_deg``.
"""

import math
from typing import Sequence

import numpy as np

from ..exceptions import ContactError

#: Tolerance on ``R^T R = I`` and ``det R = 1`` when validating rotations.
ROTATION_TOLERANCE = 1e-6


def compute_skew(vector: np.ndarray) -> np.ndarray:
    """
    Return the skew-symmetric matrix ``S(r)`` with ``S(r) @ f = r x f``.

    Parameters
    ----------
    vector : np.ndarray
        Shape (3,).

    Returns
    -------
    np.ndarray
        Shape (3, 3).

    """
    x, y, z = vector
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def cross_rows(first: np.ndarray, second: np.ndarray) -> np.ndarray:
    """
    Return the cross products of two arrays of 3-vectors, row by row.

    The same as ``np.cross(first, second)`` for shapes (3,) and (n, 3) (broadcast), without
    its axis handling, which costs more than the products for a few dozen rows.

    Parameters
    ----------
    first, second : np.ndarray
        Shapes (3,) or (n, 3).

    Returns
    -------
    np.ndarray
        Shape (3,) or (n, 3), ``first x second``.

    """
    a_x, a_y, a_z = first[..., 0], first[..., 1], first[..., 2]
    b_x, b_y, b_z = second[..., 0], second[..., 1], second[..., 2]
    return np.stack([a_y * b_z - a_z * b_y, a_z * b_x - a_x * b_z, a_x * b_y - a_y * b_x],
                    axis=-1)


def rotation_from_quaternion(quaternion: Sequence[float],
                             tolerance: float = ROTATION_TOLERANCE) -> np.ndarray:
    """
    Convert a unit quaternion ``(x, y, z, w)`` (ROS order) to a rotation matrix.

    Parameters
    ----------
    quaternion : Sequence[float]
        ``(x, y, z, w)``; its norm must be 1 within ``tolerance``.
    tolerance : float
        Allowed deviation of the norm from 1.

    Returns
    -------
    np.ndarray
        Shape (3, 3), surface-to-world rotation.

    Raises
    ------
    ContactError
        If the quaternion is not finite or not of unit norm.

    """
    q = np.asarray(quaternion, dtype=float)
    if q.shape != (4,) or not np.all(np.isfinite(q)):
        raise ContactError(f'quaternion must be 4 finite numbers, got {quaternion!r}')
    norm = float(np.linalg.norm(q))
    if abs(norm - 1.0) > tolerance:
        raise ContactError(f'quaternion {q.tolist()} is not of unit norm (norm {norm:.9g})')
    x, y, z, w = q / norm
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def quaternion_from_rotation(rotation: np.ndarray) -> np.ndarray:
    """
    Convert a rotation matrix to a unit quaternion ``(x, y, z, w)`` with ``w >= 0``.

    Parameters
    ----------
    rotation : np.ndarray
        Shape (3, 3), proper rotation.

    Returns
    -------
    np.ndarray
        Shape (4,).

    """
    m = np.asarray(rotation, dtype=float)
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
    else:
        i = int(np.argmax([m[0, 0], m[1, 1], m[2, 2]]))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 0.0))
        q = [0.0, 0.0, 0.0, (m[k, j] - m[j, k]) / s]
        q[i] = s / 4
        q[j] = (m[j, i] + m[i, j]) / s
        q[k] = (m[k, i] + m[i, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return -q if q[3] < 0 else q


def rotation_from_rpy(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """
    Return ``Rz(yaw) @ Ry(pitch) @ Rx(roll)`` (angles in radians, ROS convention).

    Returns
    -------
    np.ndarray
        Shape (3, 3).

    """
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


def rpy_from_rotation(rotation: np.ndarray) -> np.ndarray:
    """
    Return roll, pitch, yaw [rad] with ``rotation = Rz(yaw) Ry(pitch) Rx(roll)``.

    At the singularity ``|pitch| = 90 deg`` the roll is set to 0.

    Parameters
    ----------
    rotation : np.ndarray
        Shape (3, 3), proper rotation.

    Returns
    -------
    np.ndarray
        Shape (3,), ``(roll, pitch, yaw)`` [rad].

    """
    m = np.asarray(rotation, dtype=float)
    pitch = math.atan2(-m[2, 0], math.hypot(m[0, 0], m[1, 0]))
    if math.hypot(m[0, 0], m[1, 0]) < 1e-9:
        return np.array([0.0, pitch, math.atan2(-m[0, 1], m[1, 1])])
    return np.array([math.atan2(m[2, 1], m[2, 2]), pitch, math.atan2(m[1, 0], m[0, 0])])
