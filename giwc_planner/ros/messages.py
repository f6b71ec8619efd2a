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
ROS message layer of the contact-sequence encoding (message classes, no rclpy node).

Publishing a sequence from another node takes three lines::

    from giwc_planner.ros.messages import encode_sequence_messages
    poses, dims = encode_sequence_messages(sequence, node.get_clock().now().nanoseconds, 'world')
    poses_publisher.publish(poses); dims_publisher.publish(dims)

on the topics :data:`~giwc_planner.formats.encoding.POSES_TOPIC` and
:data:`~giwc_planner.formats.encoding.DIMS_TOPIC`. The layout is ``msg_defs/ContactSequence.md``.
"""

from typing import Optional, Sequence, Tuple

from builtin_interfaces.msg import Time
from geometry_msgs.msg import Pose, PoseArray
import numpy as np
from std_msgs.msg import Float64MultiArray

from .conversion import to_message
from ..exceptions import EncodingError
from ..formats.encoding import build_sequence, decode_dims, DecodedDims, DEFAULT_MAX_SURFACES
from ..formats.encoding import read_dims_stamp
from ..formats.messages import encode_sequence, stamp
from ..formats.stamps import check_stamp_ns, join_stamp
from ..geometry.schedule import ContactSequence


def stamp_to_ns(stamp: Time) -> int:
    """
    Convert a ``builtin_interfaces/Time`` to int nanoseconds.

    Parameters
    ----------
    stamp : builtin_interfaces.msg.Time
        The stamp.

    Returns
    -------
    int
        ``sec * 1e9 + nanosec`` [ns], exact.

    """
    return join_stamp(stamp.sec, stamp.nanosec)


def ns_to_stamp(stamp_ns: int) -> Time:
    """
    Convert int nanoseconds to a ``builtin_interfaces/Time``.

    Parameters
    ----------
    stamp_ns : int
        Stamp [ns], > 0 and representable as int32 seconds.

    Returns
    -------
    builtin_interfaces.msg.Time
        The stamp.

    Raises
    ------
    EncodingError
        If ``stamp_ns`` is not a valid stamp.

    """
    return Time(**stamp(stamp_ns))


def poses_to_arrays(poses: Sequence[Pose]) -> Tuple[np.ndarray, np.ndarray]:
    """
    Read ``geometry_msgs/Pose`` messages into arrays.

    Parameters
    ----------
    poses : sequence of Pose
        The poses.

    Returns
    -------
    positions : np.ndarray
        Shape (n, 3) [m].
    quaternions : np.ndarray
        Shape (n, 4), ``(x, y, z, w)`` as received (not normalized).

    """
    positions = np.array([[p.position.x, p.position.y, p.position.z] for p in poses],
                         dtype=float).reshape(-1, 3)
    quaternions = np.array([[p.orientation.x, p.orientation.y, p.orientation.z,
                             p.orientation.w] for p in poses], dtype=float).reshape(-1, 4)
    return positions, quaternions


def encode_sequence_messages(sequence: ContactSequence, stamp_ns: int,
                             frame_id: str) -> Tuple[PoseArray, Float64MultiArray]:
    """
    Encode a sequence as its PoseArray and dims messages.

    Parameters
    ----------
    sequence : ContactSequence
        The sequence, expressed in ``frame_id``.
    stamp_ns : int
        Identity of the sequence [ns], the time of its t = 0 (for example the node clock's
        now); both messages carry it. Use a new stamp for every new sequence.
    frame_id : str
        Planning frame, non-empty.

    Returns
    -------
    poses : geometry_msgs.msg.PoseArray
        For topic ``contact_sequence``.
    dims : std_msgs.msg.Float64MultiArray
        For topic ``contact_sequence/dims``.

    Raises
    ------
    EncodingError
        If the stamp or frame is invalid, or the sequence cannot be encoded.

    """
    poses, dims = encode_sequence(sequence, stamp_ns, frame_id)
    return (to_message('geometry_msgs/msg/PoseArray', poses),
            to_message('std_msgs/msg/Float64MultiArray', dims))


def decode_dims_message(dims_msg: Float64MultiArray,
                        max_surfaces: int = DEFAULT_MAX_SURFACES) -> DecodedDims:
    """
    Decode a ``std_msgs/Float64MultiArray`` dims message.

    Parameters
    ----------
    dims_msg : std_msgs.msg.Float64MultiArray
        The message.
    max_surfaces : int
        Reject sequences with more surfaces than this.

    Returns
    -------
    giwc_planner.formats.encoding.DecodedDims
        The validated contents.

    Raises
    ------
    EncodingError
        If the message does not follow the layout.

    """
    dims = list(dims_msg.layout.dim)
    return decode_dims([d.label for d in dims], [d.size for d in dims],
                       [d.stride for d in dims], dims_msg.layout.data_offset,
                       np.asarray(dims_msg.data, dtype=float), max_surfaces)


def decode_sequence_messages(pose_array: PoseArray, dims_msg: Float64MultiArray,
                             max_surfaces: int = DEFAULT_MAX_SURFACES,
                             expected_frame: Optional[str] = None,
                             name: Optional[str] = None) -> ContactSequence:
    """
    Decode a paired PoseArray and dims message into a sequence.

    Parameters
    ----------
    pose_array : geometry_msgs.msg.PoseArray
        The poses, one per surface.
    dims_msg : std_msgs.msg.Float64MultiArray
        The dims message with the same stamp.
    max_surfaces : int
        Reject sequences with more surfaces than this.
    expected_frame : str, optional
        If given, reject a PoseArray in another frame.
    name : str, optional
        Name of the sequence; default ``'<frame_id>@<stamp_ns>'``.

    Returns
    -------
    ContactSequence
        The sequence, in the frame ``pose_array.header.frame_id``.

    Raises
    ------
    EncodingError
        If the messages do not follow the layout or do not belong together.

    """
    frame_id = pose_array.header.frame_id
    if not frame_id:
        raise EncodingError('empty frame_id: the PoseArray header must name the planning frame')
    if expected_frame is not None and frame_id != expected_frame:
        raise EncodingError(
            f'frame mismatch: sequence is in {frame_id!r}, planner expects {expected_frame!r}')
    dims = decode_dims_message(dims_msg, max_surfaces)
    stamp_ns = stamp_to_ns(pose_array.header.stamp)
    if stamp_ns != dims.stamp_ns:
        raise EncodingError(
            f'stamp mismatch: PoseArray stamp {stamp_ns} ns, dims stamp {dims.stamp_ns} ns; '
            'the two messages are not one sequence')
    check_stamp_ns(stamp_ns)
    positions, quaternions = poses_to_arrays(pose_array.poses)
    return build_sequence(positions, quaternions, dims,
                          name=f'{frame_id}@{stamp_ns}' if name is None else name)


def dims_stamp_ns(dims_msg: Float64MultiArray) -> Optional[int]:
    """
    Read the stamp of a dims message without validating the rest (for pairing).

    Parameters
    ----------
    dims_msg : std_msgs.msg.Float64MultiArray
        The message.

    Returns
    -------
    int or None
        The stamp [ns], or None if the header slots are missing or not integers (the message
        is then rejected by :func:`decode_sequence_messages` or should be dropped).

    """
    return read_dims_stamp(dims_msg.data)
