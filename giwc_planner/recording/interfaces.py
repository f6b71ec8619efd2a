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
ROS 2 interface definitions as rosbag2 stores them: .msg texts with dependencies, type hashes.

Pure Python: types are found as files (``share/<pkg>/msg/<Type>.msg`` and ``.json``) through
the ament index, ``sys.prefix/share`` or next to the importable Python package, so no
message package needs to be imported. Used by :mod:`giwc_planner.recording.recorder`.
"""

import functools
import importlib.util
import json
from pathlib import Path
import re
import sys
from typing import Iterator, List, Optional, Tuple

from ..exceptions import RecordingError

#: Line separating the definitions of dependencies in a schema.
DEFINITION_SEPARATOR = '=' * 80

#: Primitive .msg field types (never a dependency).
PRIMITIVE_TYPES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16',
    'int32', 'uint32', 'int64', 'uint64', 'string', 'wstring',
))

_TYPE_NAME_RE = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:msg/)?([A-Za-z][A-Za-z0-9_]*)$')


def split_type_name(type_name: str) -> Tuple[str, str]:
    """
    Split ``pkg/msg/Type`` (or ``pkg/Type``) into package and type.

    Parameters
    ----------
    type_name : str
        A message type name.

    Returns
    -------
    tuple of str
        ``(package, type)``.

    Raises
    ------
    RecordingError
        The name is not a message type name.

    """
    match = _TYPE_NAME_RE.match(type_name) if isinstance(type_name, str) else None
    if match is None:
        raise RecordingError(
            f'{type_name!r} is not a message type name (expected pkg/msg/Type)')
    return match.group(1), match.group(2)


def _share_candidates(package: str) -> Iterator[Path]:
    """Yield candidate share directories of ``package``, the ament index first."""
    try:
        from ament_index_python.packages import get_package_share_directory
        yield Path(get_package_share_directory(package))
    except (ImportError, LookupError, OSError, ValueError):
        pass
    yield Path(sys.prefix) / 'share' / package
    try:
        spec = importlib.util.find_spec(package)
    except (ImportError, ValueError):
        spec = None
    for location in (spec.submodule_search_locations or []) if spec else []:
        package_dir = Path(location)
        yield package_dir
        for parent in package_dir.parents:
            yield parent / 'share' / package


@functools.lru_cache(maxsize=None)
def find_interface_file(package: str, type_short: str, extension: str) -> Path:
    """
    Find ``<share>/<package>/msg/<type_short>.<extension>``.

    The share directory comes from the ament index when ``AMENT_PREFIX_PATH`` knows the
    package, otherwise from ``sys.prefix/share`` or from the directories around the importable
    Python package.

    Parameters
    ----------
    package : str
        ROS package name.
    type_short : str
        Message name without package.
    extension : str
        ``'msg'`` or ``'json'``.

    Returns
    -------
    Path
        The existing file.

    Raises
    ------
    RecordingError
        No such file was found.

    """
    tried = []
    for share in _share_candidates(package):
        candidate = share / 'msg' / f'{type_short}.{extension}'
        if candidate.is_file():
            return candidate
        tried.append(str(candidate.parent))
    raise RecordingError(
        f'unknown message type {package}/msg/{type_short}: no {type_short}.{extension} in '
        f'{sorted(set(tried))}')


@functools.lru_cache(maxsize=None)
def _read_msg_text(package: str, type_short: str) -> str:
    """Return the .msg text of ``package/type_short``."""
    path = find_interface_file(package, type_short, 'msg')
    try:
        return path.read_text(encoding='utf-8')
    except (OSError, UnicodeDecodeError) as error:
        raise RecordingError(f'cannot read message definition {path}: {error}') from error


def _field_dependency(type_token: str, package: str) -> Optional[str]:
    """Return ``pkg/Type`` of a field type token, or None for a primitive type."""
    base = type_token.split('[', 1)[0].split('<=', 1)[0]
    if base in PRIMITIVE_TYPES:
        return None
    if '/' in base:
        dep_package, dep_type = split_type_name(base)
        return f'{dep_package}/{dep_type}'
    if base == 'Header':
        return 'std_msgs/Header'
    return f'{package}/{base}'


def msg_dependencies(text: str, package: str) -> List[str]:
    """
    List the message types a .msg text refers to directly.

    Parameters
    ----------
    text : str
        .msg text (comments, constants, arrays and bounded strings allowed).
    package : str
        Package of the message, for relative type names.

    Returns
    -------
    list of str
        Sorted ``pkg/Type`` names.

    """
    dependencies = set()
    for line in text.splitlines():
        tokens = line.split('#', 1)[0].split()
        if len(tokens) < 2:
            continue
        dependency = _field_dependency(tokens[0], package)
        if dependency is not None:
            dependencies.add(dependency)
    return sorted(dependencies)


@functools.lru_cache(maxsize=None)
def message_definition(type_name: str) -> str:
    """
    Return the full ``ros2msg`` schema text of a message type, as rosbag2 Jazzy stores it.

    The root .msg text comes first; then, depth first and in sorted order, each transitive
    dependency once: a newline, a line of 80 ``=``, a line ``MSG: pkg/Type``, its .msg text.

    Parameters
    ----------
    type_name : str
        For example ``'nav_msgs/msg/Path'``.

    Returns
    -------
    str
        The schema text.

    Raises
    ------
    RecordingError
        The type or one of its dependencies cannot be found.

    """
    package, type_short = split_type_name(type_name)
    seen = set()
    return _append_definitions(package, type_short, seen)


def _append_definitions(package: str, type_short: str, seen: set) -> str:
    """Return the .msg text of a type followed by its not yet ``seen`` dependencies."""
    text = _read_msg_text(package, type_short)
    for dependency in msg_dependencies(text, package):
        if dependency in seen:
            continue
        seen.add(dependency)
        dep_package, dep_type = split_type_name(dependency)
        text += f'\n{DEFINITION_SEPARATOR}\nMSG: {dependency}\n'
        text += _append_definitions(dep_package, dep_type, seen)
    return text


@functools.lru_cache(maxsize=None)
def type_hash(type_name: str) -> str:
    """
    Return the ``RIHS01_...`` type description hash of a message type.

    Parameters
    ----------
    type_name : str
        For example ``'nav_msgs/msg/Path'``.

    Returns
    -------
    str
        The hash string from ``share/<pkg>/msg/<Type>.json``.

    Raises
    ------
    RecordingError
        The type, its .json file or its hash entry cannot be found.

    """
    package, type_short = split_type_name(type_name)
    path = find_interface_file(package, type_short, 'json')
    try:
        hashes = json.loads(path.read_text(encoding='utf-8'))['type_hashes']
    except (OSError, ValueError, KeyError, TypeError) as error:
        raise RecordingError(f'cannot read type hashes from {path}: {error}') from error
    full_name = f'{package}/msg/{type_short}'
    for entry in hashes:
        if isinstance(entry, dict) and entry.get('type_name') == full_name:
            return str(entry['hash_string'])
    raise RecordingError(f'{path} has no type hash for {full_name}')
