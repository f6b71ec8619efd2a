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
values (from a :class:`RecordedTopic` per topic: its channel, QoS and message count, and a
:class:`BagFile` per .mcap file of a split bag) and writes them the way yaml-cpp's
``YAML::Dump`` does, so a bag reads the same as one ``ros2 bag record -s mcap`` wrote.

It is the single home of the QoS YAML strings: the defaults (:data:`DEFAULT_QOS`,
:data:`LATCHED_QOS`, :data:`BEST_EFFORT_QOS`, :data:`QOS_BY_KIND`), the check and canonical
form of a caller's string (:func:`normalize_qos_profiles_yaml`) and the conversion of the
offered QoS a ROS graph query reports (:func:`qos_profiles_yaml_from_endpoints`, duck-typed
on rclpy's ``QoSProfile``). Pure Python, no rclpy; :mod:`giwc_planner.recording.recorder`
writes the bag.
"""

from dataclasses import dataclass
import functools
import json
import re
from typing import Iterable, List, Mapping, Optional, Sequence

import yaml

from ..exceptions import RecordingError

#: Distinct offered-QoS texts whose canonical form is kept (a node sees a handful), and
#: the longest one kept [characters]: parsing one takes about 0.5 ms.
QOS_TEXT_CACHE, QOS_TEXT_CACHE_CHARS = 64, 4096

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

#: QoS policy names of rosbag2 Jazzy (metadata version 9), indexed by the rmw enum value.
HISTORY_POLICIES = ('system_default', 'keep_last', 'keep_all', 'unknown')
RELIABILITY_POLICIES = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
DURABILITY_POLICIES = ('system_default', 'transient_local', 'volatile', 'unknown',
                       'best_available')
LIVELINESS_POLICIES = ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic',
                       'unknown', 'best_available')

#: The keys of one offered QoS profile, in rosbag2's order.
QOS_PROFILE_KEYS = ('history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
                    'liveliness', 'liveliness_lease_duration',
                    'avoid_ros_namespace_conventions')

_DURATION_KEYS = ('deadline', 'lifespan', 'liveliness_lease_duration')
_POLICY_NAMES = {'history': HISTORY_POLICIES, 'reliability': RELIABILITY_POLICIES,
                 'durability': DURABILITY_POLICIES, 'liveliness': LIVELINESS_POLICIES}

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


#: QoS kind of a topic (the kinds of :data:`giwc_planner.ros.plan_messages.TOPICS`) -> YAML.
QOS_BY_KIND = {'reliable': DEFAULT_QOS, 'latched': LATCHED_QOS, 'best_effort': BEST_EFFORT_QOS}


def _field(profile, key: str):
    """Return ``profile[key]`` of a mapping, or the attribute of a QoS object."""
    try:
        return profile[key] if isinstance(profile, Mapping) else getattr(profile, key)
    except (KeyError, AttributeError) as error:
        raise RecordingError(f'QoS profile has no {key!r}: {profile!r}') from error


def _policy_name(key: str, value) -> str:
    """Return rosbag2's name of a QoS policy given as a name, an enum member or an rmw int."""
    names = _POLICY_NAMES[key]
    name = getattr(value, 'name', value)  # rclpy's QoS*Policy members are IntEnums
    if isinstance(name, str) and name.lower() in names:
        return name.lower()
    if isinstance(value, int) and not isinstance(value, bool) and 0 <= value < len(names):
        return names[value]
    raise RecordingError(f'unknown QoS {key} {value!r}; expected one of {list(names)}')


def _duration(key: str, value) -> dict:
    """Return ``{'sec', 'nsec'}`` of a duration given as such a dict, int [ns] or Duration."""
    if isinstance(value, Mapping):
        sec, nsec = value.get('sec'), value.get('nsec')
    else:
        total = getattr(value, 'nanoseconds', value)
        if isinstance(total, bool) or not isinstance(total, int) or total < 0:
            raise RecordingError(f'QoS {key} must be a duration >= 0, got {value!r}')
        sec, nsec = divmod(total, 1_000_000_000)
    for part in (sec, nsec):
        if isinstance(part, bool) or not isinstance(part, int) or part < 0:
            raise RecordingError(f'QoS {key} must have integer sec, nsec >= 0, got {value!r}')
    return {'sec': sec, 'nsec': nsec}


def canonical_qos_profile(profile) -> dict:
    """
    Return one offered QoS profile in rosbag2 Jazzy's form (keys in order, policy names).

    Parameters
    ----------
    profile : Mapping or object
        A dict with the nine :data:`QOS_PROFILE_KEYS` (policies as names or rmw ints,
        durations as ``{sec, nsec}``), or an object with those attributes such as rclpy's
        ``QoSProfile`` from ``Node.get_publishers_info_by_topic(...)[i].qos_profile``
        (policies as enum members, durations with ``nanoseconds``).

    Returns
    -------
    dict
        The profile as :func:`qos_profile` builds it.

    Raises
    ------
    RecordingError
        A key is missing or a value is not valid.

    """
    depth = _field(profile, 'depth')
    if isinstance(depth, bool) or not isinstance(depth, int) or depth < 0:
        raise RecordingError(f'QoS depth must be an integer >= 0, got {depth!r}')
    avoid = _field(profile, 'avoid_ros_namespace_conventions')
    if not isinstance(avoid, bool):
        raise RecordingError(f'QoS avoid_ros_namespace_conventions must be a bool, got {avoid!r}')
    out = {}
    for key in QOS_PROFILE_KEYS:
        if key == 'depth':
            out[key] = depth
        elif key == 'avoid_ros_namespace_conventions':
            out[key] = avoid
        elif key in _DURATION_KEYS:
            out[key] = _duration(key, _field(profile, key))
        else:
            out[key] = _policy_name(key, _field(profile, key))
    return out


def normalize_qos_profiles_yaml(qos_profiles_yaml_text: str) -> str:
    """
    Check a caller's ``offered_qos_profiles`` YAML and return it in rosbag2's exact form.

    The canonical text makes the channel metadata and ``metadata.yaml`` agree (readers such
    as rosbags match a file's channels to the metadata by the parsed QoS).

    Parameters
    ----------
    qos_profiles_yaml_text : str
        A YAML list of profiles (see :func:`canonical_qos_profile`); ``''`` or ``'[]'`` for
        a topic offered by no known publisher.

    Returns
    -------
    str
        The yaml-cpp style YAML, ``''`` for no profile.

    Raises
    ------
    RecordingError
        Not a string, not YAML, not a list, or a profile is not valid.

    """
    if not isinstance(qos_profiles_yaml_text, str):
        raise RecordingError(f'offered_qos_profiles must be a YAML string, got '
                             f'{type(qos_profiles_yaml_text).__name__}')
    if len(qos_profiles_yaml_text) > QOS_TEXT_CACHE_CHARS:
        return _normalize_qos_text(qos_profiles_yaml_text)
    return _normalize_cached(qos_profiles_yaml_text)


def _normalize_qos_text(qos_profiles_yaml_text: str) -> str:
    """Return :func:`normalize_qos_profiles_yaml` of a string."""
    if not qos_profiles_yaml_text.strip():
        return ''
    try:
        profiles = yaml.safe_load(qos_profiles_yaml_text)
    except yaml.YAMLError as error:
        raise RecordingError(f'offered_qos_profiles is not YAML: {error}') from error
    if not isinstance(profiles, list):
        raise RecordingError(f'offered_qos_profiles must be a YAML list, got {profiles!r}')
    return qos_profiles_yaml_from_endpoints(profiles)


_normalize_cached = functools.lru_cache(maxsize=QOS_TEXT_CACHE)(_normalize_qos_text)


def qos_profiles_yaml_from_endpoints(profiles: Iterable) -> str:
    """
    Return the ``offered_qos_profiles`` YAML of the publishers of a topic.

    rosbag2 records one profile per publisher; pass ``[info.qos_profile for info in
    node.get_publishers_info_by_topic(name)]`` (rclpy) or dicts.

    Parameters
    ----------
    profiles : Iterable
        Profiles, see :func:`canonical_qos_profile`.

    Returns
    -------
    str
        The YAML list; ``''`` when there is no profile.

    Raises
    ------
    RecordingError
        A profile is not valid.

    """
    canonical = [canonical_qos_profile(profile) for profile in profiles]
    return dump_yaml(canonical) if canonical else ''


# --------------------------------------------------------------------------------------------
# Bag metadata


@dataclass
class RecordedTopic:
    """A recorded topic: its channel (in the current file) and what the metadata says."""

    name: str
    type_name: str
    channel_id: int
    offered_qos_profiles: str
    type_description_hash: str
    message_count: int = 0
    #: Sequence number of the next message; rosbag2 counts from 0 (MCAP wraps at 2**32).
    next_sequence: int = 0


@dataclass
class BagFile:
    """One .mcap file of a bag: its name and the log times and count of its messages."""

    path: str
    start_ns: Optional[int] = None
    end_ns: Optional[int] = None
    message_count: int = 0

    def add(self, log_time_ns: int) -> None:
        """Count one message logged at ``log_time_ns`` [ns]."""
        self.message_count += 1
        self.start_ns = log_time_ns if self.start_ns is None else min(self.start_ns,
                                                                      log_time_ns)
        self.end_ns = log_time_ns if self.end_ns is None else max(self.end_ns, log_time_ns)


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


def _time_range(start_ns: Optional[int], end_ns: Optional[int]) -> dict:
    """Return rosbag2's ``starting_time`` and ``duration`` of a time range."""
    start = NO_MESSAGE_START_NS if start_ns is None else start_ns
    duration = 0 if start_ns is None else end_ns - start_ns
    return {'starting_time': {'nanoseconds_since_epoch': start},
            'duration': {'nanoseconds': duration}}


def bag_metadata(files: Sequence[BagFile], topics: Sequence[RecordedTopic],
                 ros_distro: str = ROS_DISTRO) -> dict:
    """
    Build rosbag2's BagMetadata (version 9) of an MCAP bag of one or more files.

    A split bag lists its files in order in ``relative_file_paths`` and ``files`` (each with
    its own start, duration and count), as rosbag2's ``--max-bag-size`` splitting writes it.

    Parameters
    ----------
    files : Sequence[BagFile]
        The .mcap files, names relative to the bag directory, in recording order.
    topics : Sequence[RecordedTopic]
        Recorded topics with their message counts over all files.
    ros_distro : str
        ROS distribution name.

    Returns
    -------
    dict
        Keys in rosbag2's order.

    """
    starts = [item.start_ns for item in files if item.start_ns is not None]
    ends = [item.end_ns for item in files if item.end_ns is not None]
    whole = _time_range(min(starts) if starts else None, max(ends) if ends else None)
    return {
        'version': METADATA_VERSION,
        'storage_identifier': STORAGE_IDENTIFIER,
        'duration': whole['duration'],
        'starting_time': whole['starting_time'],
        'message_count': sum(topic.message_count for topic in topics),
        'topics_with_message_count': [_topic_entry(topic) for topic in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [item.path for item in files],
        'files': [dict({'path': item.path}, **_time_range(item.start_ns, item.end_ns),
                       message_count=item.message_count) for item in files],
        'custom_data': None,
        'ros_distro': ros_distro,
    }
