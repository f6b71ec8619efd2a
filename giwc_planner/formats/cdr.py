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
CDR serialization of message dicts, without ROS (mcap-ros2-support's pure-Python encoder).

``giwc-plan`` writes its bags with this: the message dicts of :mod:`giwc_planner.formats.
messages` become the bytes rclpy's serializer would give, from the ``.msg`` definitions
that :mod:`giwc_planner.recording.interfaces` reads from the installed files.
"""

import functools
from typing import Callable, Dict

from mcap_ros2._dynamic import serialize_dynamic

from ..exceptions import RecordingError
from ..recording.interfaces import message_definition, split_type_name


@functools.lru_cache(maxsize=64)
def _encoder(type_name: str) -> Callable[[object], bytes]:
    """Return the CDR encoder of a message type (built once per type)."""
    package, name = split_type_name(type_name)
    short = f'{package}/msg/{name}'
    encoders = serialize_dynamic(short, message_definition(short))
    for key in (short, f'{package}/{name}'):
        if key in encoders:
            return encoders[key]
    raise RecordingError(f'no CDR encoder for {type_name!r}')


def serialize(type_name: str, message: Dict) -> bytes:
    """
    Serialize a message dict to CDR (little endian, with its encapsulation header).

    Parameters
    ----------
    type_name : str
        ``pkg/msg/Type``.
    message : dict
        Fields by name; missing fields take their default.

    Returns
    -------
    bytes
        The serialized message.

    Raises
    ------
    RecordingError
        If the type's definition cannot be found or the dict does not fit it.

    """
    try:
        return bytes(_encoder(type_name)(message))
    except (ValueError, TypeError, KeyError, AttributeError) as err:
        raise RecordingError(f'cannot serialize a {type_name} message: {err}') from err
