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
The rosbag2 (Jazzy) metadata of an MCAP bag: QoS profiles, BagMetadata and their YAML.

rosbag2 stores each channel's ``offered_qos_profiles`` as yaml-cpp style YAML (a list of
profiles, keys in its order) and the BagMetadata (version 9) twice: in the MCAP metadata
record ``rosbag2`` and in the bag directory's ``metadata.yaml``. This module builds those
values (from a :class:`RecordedTopic` per topic: its channel, QoS and message count) and
writes them the way yaml-cpp's ``YAML::Dump`` does, so a bag reads the same as one
``ros2 bag record -s mcap`` wrote. Pure Python, no rclpy; :mod:`giwc_planner.recording.recorder`
writes the bag.
"""

from dataclasses import dataclass
import json
import re
from typing import List, Optional, Sequence

import yaml

from ..exceptions import RecordingError

#: ROS distribution stamped into the bag metadata.
ROS_DISTRO = 'jazzy'

#: BagMetadata version written by rosbag2 in Jazzy.
METADATA_VERSION = 9

#: rosbag2 storage identifier of the MCAP plugin.
STORAGE_IDENTIFIER = 'mcap'

#: Name of the metadata file of a bag directory.
METADATA_FILENAME = 'metadata.yaml'

#: Message encoding of CDR-serialized ROS 2 messages.
MESSAGE_ENCODING = 'cdr'

#: ``RMW_DURATION_INFINITE`` as rosbag2 writes it (``sec``, ``nsec``).
INFINITE_DURATION = {'sec': 9223372036, 'nsec': 854775807}

#: rosbag2's starting time of a bag without messages (``nanoseconds::max()``).
NO_MESSAGE_START_NS = 2 ** 63 - 1

HISTORY_POLICIES = ('keep_last', 'keep_all', 'system_default', 'unknown')
RELIABILITY_POLICIES = ('reliable', 'best_effort', 'system_default', 'unknown')
DURABILITY_POLICIES = ('volatile', 'transient_local', 'system_default', 'unknown')

_PLAIN_SCALAR_RE = re.compile(r'^[A-Za-z_/.][A-Za-z0-9_/.\-]*$')
_YAML_RESERVED = frozenset(('true', 'false', 'yes', 'no', 'on', 'off', 'null', 'y', 'n'))


# --------------------------------------------------------------------------------------------
# yaml-cpp style emission


def _yaml_scalar(value) -> str:
    """Return ``value`` as a yaml-cpp style scalar."""
    if value is None:
        return '~'
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, int):
        return str(value)
    text = str(value)
    if text == '':
        return '""'
    if _PLAIN_SCALAR_RE.match(text) and text.lower() not in _YAML_RESERVED:
        return text
    return json.dumps(text)


def _yaml_lines(value, indent: int) -> List[str]:
    """Return the block-style YAML lines of a dict / list tree, indented by ``indent``."""
    pad = ' ' * indent
    lines = []
    if isinstance(value, dict):
        for key, item in value.items():
            if isinstance(item, (dict, list)) and item:
                lines.append(f'{pad}{key}:')
                lines.extend(_yaml_lines(item, indent + 2))
            else:
                lines.append(f'{pad}{key}: {_yaml_empty_or_scalar(item)}')
    else:
        for item in value:
            if isinstance(item, (dict, list)) and item:
                nested = _yaml_lines(item, indent + 2)
                nested[0] = f'{pad}- {nested[0][indent + 2:]}'
                lines.extend(nested)
            else:
                lines.append(f'{pad}- {_yaml_empty_or_scalar(item)}')
    return lines


def _yaml_empty_or_scalar(value) -> str:
    """Return the flow form of an empty container, else the scalar."""
    if isinstance(value, dict):
        return '{}'
    if isinstance(value, list):
        return '[]'
    return _yaml_scalar(value)


def dump_yaml(value) -> str:
    """
    Dump a tree of dicts, lists and scalars the way yaml-cpp's ``YAML::Dump`` does.

    Parameters
    ----------
    value : dict or list
        The tree; dict order is kept.

    Returns
    -------
    str
        Block-style YAML without a trailing newline.

    """
    if isinstance(value, (dict, list)) and value:
        return '\n'.join(_yaml_lines(value, 0))
    return _yaml_empty_or_scalar(value)


# --------------------------------------------------------------------------------------------
# QoS profiles


def qos_profile(reliability: str = 'reliable', durability: str = 'volatile',
                history: str = 'keep_last', depth: int = 10) -> dict:
    """
    Build one offered QoS profile as rosbag2 Jazzy serializes it (metadata version 9).

    Deadline, lifespan and liveliness lease are infinite, liveliness is automatic.

    Parameters
    ----------
    reliability : str
        ``'reliable'`` or ``'best_effort'`` (or ``'system_default'``, ``'unknown'``).
    durability : str
        ``'volatile'`` or ``'transient_local'`` (or ``'system_default'``, ``'unknown'``).
    history : str
        ``'keep_last'`` or ``'keep_all'`` (or ``'system_default'``, ``'unknown'``).
    depth : int
        History depth, >= 0.

    Returns
    -------
    dict
        Keys in rosbag2's order.

    Raises
    ------
    RecordingError
        A policy name is unknown or the depth is negative.

    """
    _check_policy('reliability', reliability, RELIABILITY_POLICIES)
    _check_policy('durability', durability, DURABILITY_POLICIES)
    _check_policy('history', history, HISTORY_POLICIES)
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise RecordingError(f'QoS depth must be an integer >= 0, got {depth!r}')
    return {
        'history': history,
        'depth': depth,
        'reliability': reliability,
        'durability': durability,
        'deadline': dict(INFINITE_DURATION),
        'lifespan': dict(INFINITE_DURATION),
        'liveliness': 'automatic',
        'liveliness_lease_duration': dict(INFINITE_DURATION),
        'avoid_ros_namespace_conventions': False,
    }


def _check_policy(name: str, value: str, allowed: Sequence[str]) -> None:
    """Raise RecordingError when ``value`` is not one of ``allowed``."""
    if value not in allowed:
        raise RecordingError(f'unknown QoS {name} {value!r}; expected one of {list(allowed)}')


def qos_profiles_yaml(reliability: str = 'reliable', durability: str = 'volatile',
                      history: str = 'keep_last', depth: int = 10) -> str:
    """
    Return the ``offered_qos_profiles`` string of a topic offered with one QoS profile.

    Parameters
    ----------
    reliability : str
        See :func:`qos_profile`.
    durability : str
        See :func:`qos_profile`.
    history : str
        See :func:`qos_profile`.
    depth : int
        See :func:`qos_profile`.

    Returns
    -------
    str
        The YAML list rosbag2 Jazzy stores in the channel metadata.

    """
    return dump_yaml([qos_profile(reliability, durability, history, depth)])


def reliable_qos_yaml(depth: int = 10) -> str:
    """Return the offered QoS YAML of a reliable, volatile, keep-last publisher."""
    return qos_profiles_yaml('reliable', 'volatile', 'keep_last', depth)


def latched_qos_yaml(depth: int = 1) -> str:
    """Return the offered QoS YAML of a reliable, transient-local, keep-last publisher."""
    return qos_profiles_yaml('reliable', 'transient_local', 'keep_last', depth)


def best_effort_qos_yaml(depth: int = 10) -> str:
    """Return the offered QoS YAML of a best-effort, volatile, keep-last publisher."""
    return qos_profiles_yaml('best_effort', 'volatile', 'keep_last', depth)


#: Offered QoS of a default ROS 2 publisher: reliable, volatile, keep last 10.
DEFAULT_QOS = reliable_qos_yaml()

#: Offered QoS of a latched publisher: reliable, transient local, keep last 1.
LATCHED_QOS = latched_qos_yaml()

#: Offered QoS of a sensor-data style publisher: best effort, volatile, keep last 10.
BEST_EFFORT_QOS = best_effort_qos_yaml()


def parse_qos_profiles(qos_profiles_yaml_text: str) -> list:
    """
    Parse an ``offered_qos_profiles`` string back to a list of profiles.

    Parameters
    ----------
    qos_profiles_yaml_text : str
        The channel metadata value; empty means no profile.

    Returns
    -------
    list
        The profiles, or ``[]`` when the text is empty or not a YAML list.

    """
    if not qos_profiles_yaml_text:
        return []
    try:
        profiles = yaml.safe_load(qos_profiles_yaml_text)
    except yaml.YAMLError:
        return []
    return profiles if isinstance(profiles, list) else []


# --------------------------------------------------------------------------------------------
# Bag metadata


@dataclass
class RecordedTopic:
    """A recorded topic: its channel and what the bag metadata says about it."""

    name: str
    type_name: str
    channel_id: int
    offered_qos_profiles: str
    type_description_hash: str
    message_count: int = 0
    next_sequence: int = 1


def _topic_entry(topic: RecordedTopic) -> dict:
    """Return one ``topics_with_message_count`` entry."""
    return {
        'topic_metadata': {
            'name': topic.name,
            'type': topic.type_name,
            'serialization_format': MESSAGE_ENCODING,
            'offered_qos_profiles': parse_qos_profiles(topic.offered_qos_profiles),
            'type_description_hash': topic.type_description_hash,
        },
        'message_count': topic.message_count,
    }


def bag_metadata(file_name: str, topics: Sequence[RecordedTopic], start_ns: Optional[int],
                 end_ns: Optional[int], ros_distro: str = ROS_DISTRO) -> dict:
    """
    Build rosbag2's BagMetadata (version 9) of a single-file MCAP bag.

    Parameters
    ----------
    file_name : str
        The .mcap file name, relative to the bag directory.
    topics : Sequence[RecordedTopic]
        Recorded topics with their message counts.
    start_ns : int, optional
        Earliest log time, None when there are no messages.
    end_ns : int, optional
        Latest log time, None when there are no messages.
    ros_distro : str
        ROS distribution name.

    Returns
    -------
    dict
        Keys in rosbag2's order.

    """
    count = sum(topic.message_count for topic in topics)
    start = NO_MESSAGE_START_NS if start_ns is None else start_ns
    duration = 0 if start_ns is None else end_ns - start_ns
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': count,
        'topics_with_message_count': [_topic_entry(topic) for topic in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{
            'path': file_name,
            'starting_time': {'nanoseconds_since_epoch': start},
            'duration': {'nanoseconds': duration},
            'message_count': count,
        }],
        'custom_data': None,
        'ros_distro': ros_distro,
    }
