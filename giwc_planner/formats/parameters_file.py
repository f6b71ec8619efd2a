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
ROS 2 parameters files (``--params-file``), read as ROS 2 reads them, without ROS.

A file maps node keys to ``ros__parameters``. A key matches a node's fully qualified name
as in ROS 2: ``planner_node`` and ``/planner_node`` (root namespace), ``/**`` (every node),
``/ns/planner_node``, ``/ns/**``, ``/**/planner_node``, ``/*/planner_node`` (``*`` is one
name, ``**`` any number), and namespaces nested as mappings (``ns: planner_node:
ros__parameters:``). Every matching entry applies, in file order. Every problem is a
one-line :class:`~giwc_planner.exceptions.ParameterError`: ``giwc-plan --params`` prints it
instead of a traceback. :mod:`giwc_planner.settings` re-exports :func:`load_parameters_file`.
"""

from typing import Any, Dict, List, Tuple

import yaml

from ..exceptions import ParameterError

#: Name of the planner node, as keyed in parameters files.
NODE_NAME = 'planner_node'


def _one_line(text: Any) -> str:
    return ' '.join(str(text).split())


def _name_matches(pattern: str, name: str) -> bool:
    """
    Return whether a parameters-file node key matches a fully qualified node name.

    ROS 2 rules: ``*`` stands for one name token, ``**`` for any number (also none); a key
    without a leading slash is relative to the root namespace.
    """
    keys = [token for token in pattern.split('/') if token]
    tokens = [token for token in name.split('/') if token]
    reach = {0}  # indices of ``tokens`` reachable after each key token
    for key in keys:
        if key == '**':
            reach = set(range(min(reach), len(tokens) + 1)) if reach else set()
        else:
            reach = {i + 1 for i in reach if i < len(tokens)
                     and (key == '*' or key == tokens[i])}
    return len(tokens) in reach


def _check_parameter_value(path: str, name: str, value: Any):
    """Raise ParameterError unless ``value`` is a value a ROS 2 parameters file can hold."""
    scalar = (bool, int, float, str)
    if isinstance(value, dict):
        for key, item in value.items():
            _check_parameter_value(path, f'{name}.{key}', item)
        return
    if isinstance(value, scalar):
        return
    if isinstance(value, list):
        kinds = {type(item) for item in value}
        if all(kind in scalar for kind in kinds) and len(kinds) <= 1:
            return
        raise ParameterError(
            f'{path}: parameter {name} must be a list of one type (bool, int, float or '
            f'string, as ROS 2 requires), got {_one_line(repr(value))[:200]}')
    raise ParameterError(
        f'{path}: parameter {name} must be a bool, int, float, string or a list of one of '
        f'them, got {_one_line(repr(value))[:200]}')


def _node_entries(document: Dict, path: str, prefix: str = '') -> List[Tuple[str, Dict]]:
    """Return ``(node key, ros__parameters)`` of every node entry, in file order."""
    entries = []
    for key, value in document.items():
        where = f'{prefix}/{str(key).strip("/")}'
        if not isinstance(value, dict):
            raise ParameterError(
                f'{path}: entry {where} must be a node ("<node>: ros__parameters:") or a '
                f'namespace mapping, got {_one_line(repr(value))[:200]}')
        if 'ros__parameters' in value:
            extra = sorted(str(k) for k in value if k != 'ros__parameters')
            if extra:
                raise ParameterError(f'{path}: node entry {where} has keys {extra} beside '
                                     'ros__parameters')
            parameters = value['ros__parameters']
            if not isinstance(parameters, dict):
                raise ParameterError(
                    f'{path}: {where}: ros__parameters must be a mapping, got '
                    f'{_one_line(repr(parameters))[:200]}')
            entries.append((where, parameters))
        else:
            entries.extend(_node_entries(value, path, where))
    return entries


def _merge(base: Dict, update: Dict) -> Dict:
    merged = dict(base)
    for key, value in update.items():
        if isinstance(value, dict) and isinstance(merged.get(key), dict):
            merged[key] = _merge(merged[key], value)
        else:
            merged[key] = value
    return merged


def load_parameters_file(path: str, node_name: str = NODE_NAME,
                         namespace: str = '/') -> Dict[str, Any]:
    """
    Read the ``ros__parameters`` of a node from a ROS 2 parameters file.

    Node keys are matched as ROS 2 does against ``namespace/node_name``: ``planner_node:``,
    ``/planner_node:``, ``/**:`` (every node), ``/ns/planner_node:``, ``/ns/**:``,
    ``/**/planner_node:`` and nested namespaces (``ns: planner_node: ros__parameters:``).
    Every matching entry applies, later ones overriding earlier ones.

    Parameters
    ----------
    path : str
        The file, for example ``config/planner.yaml``.
    node_name : str
        Name of the node whose parameters to read.
    namespace : str
        Namespace of the node, ``'/'`` for the root one.

    Returns
    -------
    dict
        Parameter name -> value; nested mappings (``topics:``) stay nested.

    Raises
    ------
    ParameterError
        With a one-line message, if the file cannot be read or parsed, is not a mapping of
        node entries, no entry matches the node, or a value is not a ROS 2 parameter value
        (null, nested lists, lists mixing types).

    """
    try:
        with open(path, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except OSError as err:
        raise ParameterError(
            f'cannot read parameters file {path}: {_one_line(err.strerror or err)}') from None
    except (yaml.YAMLError, ValueError) as err:
        raise ParameterError(f'cannot parse parameters file {path}: {_one_line(err)}') from None
    if not isinstance(document, dict):
        raise ParameterError(
            f'{path}: a parameters file must be a mapping of node entries '
            f'("<node>: ros__parameters: ..."), got {type(document).__name__}')
    full_name = f'{namespace.rstrip("/")}/{node_name}'
    entries = _node_entries(document, path)
    matching = [parameters for key, parameters in entries if _name_matches(key, full_name)]
    if not matching:
        raise ParameterError(
            f'{path}: no "ros__parameters" for node {full_name} (entries: '
            f'{[key for key, _ in entries]}); key them "{node_name}:" or "/**:"')
    merged: Dict[str, Any] = {}
    for parameters in matching:
        merged = _merge(merged, parameters)
    for name, value in merged.items():
        _check_parameter_value(path, str(name), value)
    return merged
