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
The ``geometry_msgs/PoseArray`` half of a contact sequence, as numpy arrays.

One pose per surface: its center [m], finite and within :data:`MAX_COORDINATE_M` of the
planning-frame origin in every coordinate, and its surface-to-planning-frame rotation as a
quaternion ``(x, y, z, w)`` of unit norm (within :data:`QUATERNION_NORM_TOLERANCE`, then
normalized). :mod:`giwc_planner.formats.encoding` combines them with the dims half.
"""

from typing import Any, Tuple

import numpy as np

from ..exceptions import EncodingError
from ..geometry.rotations import quaternion_from_rotation
from ..geometry.schedule import ContactSequence

#: Allowed deviation of a pose quaternion's norm from 1 (it is then normalized).
QUATERNION_NORM_TOLERANCE = 1e-3
#: Largest absolute value of any coordinate of a position (surface center, CoM goal and
#: start) [m]: 10 km from the planning-frame origin is far beyond any robot's workspace, and
#: it keeps every product the planner forms (moments ``p x f``, squared distances) finite.
MAX_COORDINATE_M = 1e4


def sequence_to_pose_arrays(sequence: ContactSequence) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return the surface centers and orientations of ``sequence``.

    Parameters
    ----------
    sequence : ContactSequence
        The sequence.

    Returns
    -------
    positions : np.ndarray
        Shape (n, 3), surface centers in the planning frame [m].
    quaternions : np.ndarray
        Shape (n, 4), surface-to-planning-frame rotations ``(x, y, z, w)``, ``w >= 0``.

    """
    positions = np.array([surface.center for surface in sequence.surfaces], dtype=float)
    quaternions = np.array([quaternion_from_rotation(surface.rotation)
                            for surface in sequence.surfaces], dtype=float)
    return positions.reshape(-1, 3), quaternions.reshape(-1, 4)


def check_pose_arrays(positions: Any, quaternions: Any,
                      count: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Validate pose arrays and normalize the quaternions.

    Parameters
    ----------
    positions : array_like
        Shape (n, 3), surface centers [m], each coordinate finite with
        ``|x| <= MAX_COORDINATE_M``.
    quaternions : array_like
        Shape (n, 4), ``(x, y, z, w)``, finite; each norm must be 1 within
        :data:`QUATERNION_NORM_TOLERANCE` (a zero quaternion is rejected).
    count : int
        Number of surfaces announced by the dims message.

    Returns
    -------
    positions : np.ndarray
        Shape (n, 3).
    quaternions : np.ndarray
        Shape (n, 4), of unit norm.

    Raises
    ------
    EncodingError
        On a shape or count mismatch (``size mismatch``), a non-finite value
        (``not finite``), a coordinate beyond :data:`MAX_COORDINATE_M`
        (``position out of range``) or a non-unit quaternion (``non-unit quaternion``).

    """
    for label, array in (('poses', positions), ('orientations', quaternions)):
        if hasattr(array, '__len__') and len(array) != count:  # before any per-pose work
            raise EncodingError(
                f'size mismatch: {len(array)} {label} but the dims header says {count} '
                'surfaces')
    positions = np.asarray(positions, dtype=float)
    quaternions = np.asarray(quaternions, dtype=float)
    if positions.ndim != 2 or positions.shape[1] != 3 or quaternions.ndim != 2 \
            or quaternions.shape[1] != 4 or len(positions) != len(quaternions):
        raise EncodingError(
            f'size mismatch: positions {positions.shape} and quaternions {quaternions.shape} '
            'must be (n, 3) and (n, 4)')
    if len(positions) != count:
        raise EncodingError(
            f'size mismatch: {len(positions)} poses but the dims header says {count} surfaces')
    for label, array in (('position', positions), ('orientation', quaternions)):
        bad = np.nonzero(~np.all(np.isfinite(array), axis=1))[0]
        if bad.size:
            raise EncodingError(
                f'not finite: pose {int(bad[0])} {label} is {array[bad[0]].tolist()}')
    bad = np.nonzero(np.any(np.abs(positions) > MAX_COORDINATE_M, axis=1))[0]
    if bad.size:
        raise EncodingError(
            f'position out of range: pose {int(bad[0])} position {positions[bad[0]].tolist()} '
            f'has a coordinate beyond +-{MAX_COORDINATE_M:g} m')
    with np.errstate(over='ignore'):  # a huge component gives norm inf: rejected below
        norms = np.linalg.norm(quaternions, axis=1)
    bad = np.nonzero(np.abs(norms - 1.0) > QUATERNION_NORM_TOLERANCE)[0]
    if bad.size:
        index = int(bad[0])
        note = ': a zero quaternion is no rotation' if norms[index] == 0.0 else ''
        raise EncodingError(
            f'non-unit quaternion: pose {index} orientation has norm {norms[index]:.9g} '
            f'(allowed 1 +- {QUATERNION_NORM_TOLERANCE}){note}')
    return positions, quaternions / norms[:, None]
