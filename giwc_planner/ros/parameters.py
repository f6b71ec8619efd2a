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
planner_node's parameters: one table, declared with descriptors, validated when set.

Every planner setting (:class:`giwc_planner.settings.PlannerSettings`) is a parameter of the
same name; its description is the first sentence of the setting's documentation and its
range is the settings' own range table, so ``ros2 param describe`` shows what the code
checks. Node parameters are listed in :data:`NODE_PARAMETERS` with theirs. Parameters whose
change at run time would mean nothing are ``read_only`` (set them at start-up: params file,
``-p`` or the launch file). Topic names are not parameters: remap them.
"""

from dataclasses import dataclass, fields
import math
import re
from typing import Any, Dict, Optional, Tuple

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

from ..exceptions import ParameterError
from ..recording.excerpts import DEFAULT_EXCERPT_BYTES, MAX_EXCERPT_BYTES
from ..recording.limits import (DEFAULT_MAX_MESSAGE_BYTES, DEFAULT_RECORD_MAX_BAGS,
                                DEFAULT_RECORD_MAX_BYTES, DEFAULT_SPLIT_BYTES)
from ..settings import DEFAULTS, FLOAT_RANGES, INT_RANGES, PlannerSettings

#: Largest byte count a byte-size parameter takes (1 TiB).
MAX_BYTES = 1 << 40


@dataclass(frozen=True)
class NodeParameter:
    """
    A node-only parameter.

    Attributes
    ----------
    default : bool, int, float or str
        Default value (its type is the parameter's).
    description : str
        What it is, with its unit.
    low, high : float or None
        Inclusive range of a number (None: unbounded).
    read_only : bool
        Only settable at start-up.

    """

    default: Any
    description: str
    low: Optional[float] = None
    high: Optional[float] = None
    read_only: bool = False


#: Node parameters (planner parameters: every field of PlannerSettings).
NODE_PARAMETERS: Dict[str, NodeParameter] = {
    'frame_id': NodeParameter(
        'world', 'Planning frame: incoming poses and com_state must be in it; outputs are.'),
    'record': NodeParameter(True, 'Record every sequence and its plans to MCAP.'),
    'record_dir': NodeParameter(
        'giwc_recordings', 'Directory of the bags (one per sequence) [path].', read_only=True),
    'record_max_bytes': NodeParameter(
        DEFAULT_RECORD_MAX_BYTES, 'Bound of all bags in record_dir [bytes], oldest removed '
        'first; 0: unbounded.', 0, MAX_BYTES, read_only=True),
    'record_max_bags': NodeParameter(
        DEFAULT_RECORD_MAX_BAGS, 'Bound of the number of bags in record_dir, oldest removed '
        'first; 0: unbounded.', 0, 10 ** 9, read_only=True),
    'record_split_bytes': NodeParameter(
        DEFAULT_SPLIT_BYTES, 'Size of one .mcap file of a bag before it goes on in the next '
        '[bytes]; 0: no split.', 0, MAX_BYTES, read_only=True),
    'record_max_message_bytes': NodeParameter(
        DEFAULT_MAX_MESSAGE_BYTES, 'Largest message recorded in full [bytes]; a larger '
        'input is recorded as an excerpt on /rejected_inputs.', 0, MAX_BYTES,
        read_only=True),
    'record_excerpt_bytes': NodeParameter(
        DEFAULT_EXCERPT_BYTES, 'Payload bytes kept in the excerpt of a rejected or too '
        'large input [bytes].', 0, MAX_EXCERPT_BYTES, read_only=True),
    'pairing_timeout': NodeParameter(
        5.0, 'Time an unpaired poses or dims half waits for its partner [s] (ROS clock).',
        0.01, 3600.0),
    'com_state_timeout': NodeParameter(
        0.5, 'com_state older than this, by stamp or by receipt, is not used [s].',
        0.001, 60.0),
    'replan_rate': NodeParameter(
        0.0, 'Re-plan from the latest fresh com_state at this rate [Hz]; 0: only on a new '
        'sequence and on ~/replan.', 0.0, 1000.0),
    'replan_lead': NodeParameter(
        0.0, 'A re-plan starts at the first time step at or after now + replan_lead [s] '
        '(the expected planning and transport delay).', 0.0, 10.0),
    'plan_timeout': NodeParameter(
        30.0, 'Hard limit on one whole plan (cones, build, solve, check) [s]: the planning '
        'process is then killed and restarted, status timeout.', 0.1, 3600.0),
    'plan_memory_limit': NodeParameter(
        2 * 1024 ** 3, 'Address-space limit of the planning process [bytes] (status memory '
        'when exceeded); 0: none.', 0, MAX_BYTES, read_only=True),
    'diagnostics_period': NodeParameter(
        1.0, 'Period of the summary on /diagnostics [s]; 0: only on events.', 0.0, 3600.0),
}


def _setting_descriptions() -> Dict[str, str]:
    """Return each setting's first documented sentence (the ``Attributes`` section)."""
    descriptions, current = {}, None
    for line in (PlannerSettings.__doc__ or '').splitlines():
        stripped = line.strip()
        if line.startswith('    ') and not line.startswith('        ') and ' : ' in stripped:
            current = stripped.split(' : ')[0]
            descriptions[current] = ''
        elif current is not None and stripped and line.startswith('        '):
            descriptions[current] = (descriptions[current] + ' ' + stripped).strip()
    return {name: _plain(text.split('. ')[0].rstrip('.') + '.')
            for name, text in descriptions.items()}


def _plain(text: str) -> str:
    """Return reST text as plain text (``ros2 param describe`` shows it as is)."""
    text = re.sub(r':[a-z]+:`~?([^`]+)`', lambda m: m.group(1).split('.')[-1], text)
    return text.replace('``', '')


def ros_value(name: str, value: Any) -> Any:
    """Return a setting's value as a ROS parameter value (lists for tuples, no null)."""
    if name == 'positive_velocity_axis' and value is None:
        return [0.0, 0.0, 0.0]
    return list(value) if isinstance(value, tuple) else value


def _range(descriptor: ParameterDescriptor, default: Any, low: Optional[float],
           high: Optional[float]):
    """Attach an inclusive range to a numeric descriptor (ROS ranges are inclusive)."""
    if isinstance(default, bool) or (low is None and high is None):
        return
    if isinstance(default, int):
        descriptor.integer_range = [IntegerRange(
            from_value=int(low if low is not None else -2 ** 63),
            to_value=int(min(high, 2 ** 63 - 1) if high is not None else 2 ** 63 - 1),
            step=0)]
    elif isinstance(default, float):
        descriptor.floating_point_range = [FloatingPointRange(
            from_value=float(low if low is not None else -math.inf),
            to_value=float(high if high is not None else math.inf), step=0.0)]


def declarations() -> Dict[str, Tuple[Any, ParameterDescriptor]]:
    """
    Return every parameter of planner_node with its default and descriptor.

    Returns
    -------
    dict
        Name -> (default value, :class:`rcl_interfaces.msg.ParameterDescriptor`).

    """
    result = {}
    descriptions = _setting_descriptions()
    for item in fields(PlannerSettings):
        default = ros_value(item.name, getattr(DEFAULTS, item.name))
        descriptor = ParameterDescriptor(
            name=item.name, description=descriptions.get(item.name, item.name),
            additional_constraints='see giwc_planner/settings.py (PlannerSettings)')
        low, high = None, None
        if item.name in FLOAT_RANGES:
            low, high = FLOAT_RANGES[item.name][:2]
        elif item.name in INT_RANGES:
            low, high = INT_RANGES[item.name]
        _range(descriptor, default, low, high)
        result[item.name] = (default, descriptor)
    for name, parameter in NODE_PARAMETERS.items():
        descriptor = ParameterDescriptor(name=name, description=parameter.description,
                                         read_only=parameter.read_only)
        _range(descriptor, parameter.default, parameter.low, parameter.high)
        result[name] = (parameter.default, descriptor)
    return result


def check_node_parameter(name: str, value: Any):
    """
    Check a node parameter's value against its range and type.

    Raises
    ------
    ParameterError
        Naming the parameter, the value and the range.

    """
    parameter = NODE_PARAMETERS[name]
    default = parameter.default
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ParameterError(f'{name} must be true or false, got {value!r}')
        return
    if isinstance(default, str):
        if not isinstance(value, str) or (name == 'frame_id' and not value.strip()):
            raise ParameterError(f'{name} must be a non-empty string, got {value!r}')
        return
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or (isinstance(default, int) and not isinstance(value, int)) \
            or not math.isfinite(value):
        kind = 'an integer' if isinstance(default, int) else 'a finite number'
        raise ParameterError(f'{name} must be {kind}, got {value!r}')
    if not parameter.low <= value <= parameter.high:
        raise ParameterError(f'{name} must be in [{parameter.low:g}, {parameter.high:g}], '
                             f'got {value!r}')
