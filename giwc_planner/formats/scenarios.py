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
Scenario files: contact sequences written as YAML.

A scenario file is one YAML mapping. Keys (unknown keys are an error):

.. code-block:: yaml

    name: flat_straight            # optional, defaults to the file stem
    description: one paragraph, what and which seed section   # optional
    start: [0.0, 0.0, 0.7]         # CoM start [m], optional
    goal: [0.0, 1.7, 0.7]          # CoM goal [m], required
    planner:                       # optional overrides of planner parameters
      height_bounds: [0.4, 0.7]    # [m] relative to the lowest active contact center
      dt: 0.1                      # [s]
    contact_defaults: {length: 0.24, width: 0.18, mu: 0.65, friction_model: outer}
    contacts:                      # required, at least one
      - {name: right_0, center: [0.12, 0.0, 0.0], rpy_deg: [0, 0, 90], t_on: 0.0, t_off: 1.0}

Each contact has ``center`` [m], ``t_on`` and ``t_off`` [s] (in contact during
``[t_on, t_off)``), optionally ``name``, ``length`` and ``width`` (full sizes [m] along the
surface x and y axes), ``mu`` and ``friction_model`` (``outer`` or ``inner``); missing ones
come from ``contact_defaults`` and then from the report's foot (0.24 m x 0.18 m,
mu = 0.65, outer). The orientation is either ``rpy_deg`` (roll, pitch, yaw in degrees,
``R = Rz(yaw) Ry(pitch) Rx(roll)``) or ``quaternion`` ``[x, y, z, w]``; neither means the
identity (a flat contact whose normal is world z). The surface z axis is the outward
normal (from the environment towards the robot).

Allowed ``planner`` keys are :data:`PLANNER_OVERRIDE_KEYS`. Contact switch times must be
multiples of ``planner.dt`` (default 0.1 s) and, unless ``planner.allow_flight`` is true,
some contact must be active at every time. Every problem is reported as a
:class:`~giwc_planner.exceptions.ScenarioError` naming the file and the offending entry.
"""

from dataclasses import dataclass, field
import math
import os
from pathlib import Path
import sys
import textwrap
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
import yaml

from ..exceptions import ContactError, ScenarioError
from ..geometry.contact import (ContactSurface, FOOT_LENGTH, FOOT_MU, FOOT_WIDTH,
                                FRICTION_MODELS, make_surface)
from ..geometry.rotations import rotation_from_quaternion, rotation_from_rpy, rpy_from_rotation
from ..geometry.schedule import compute_stance_schedule, ContactPhase, ContactSequence

#: Keys accepted in a scenario's ``planner`` section.
PLANNER_OVERRIDE_KEYS = frozenset({
    'dt', 'mass', 'gravity', 'height_bounds', 'formulation', 'positive_velocity_axis',
    'allow_flight'})

#: Top-level keys of a scenario file.
SCENARIO_KEYS = frozenset({
    'name', 'description', 'start', 'goal', 'planner', 'contact_defaults', 'contacts'})

#: Keys of ``contact_defaults``.
CONTACT_DEFAULT_KEYS = frozenset({'length', 'width', 'mu', 'friction_model'})

#: Keys of one ``contacts`` entry.
CONTACT_KEYS = frozenset({'name', 'center', 'rpy_deg', 'quaternion', 't_on', 't_off'}) \
    | CONTACT_DEFAULT_KEYS

#: Contact parameters used when neither the contact nor ``contact_defaults`` sets them.
BUILTIN_CONTACT_DEFAULTS = {'length': FOOT_LENGTH, 'width': FOOT_WIDTH, 'mu': FOOT_MU,
                            'friction_model': 'outer'}

#: Time step [s] used to check switch times when ``planner.dt`` is not given.
DEFAULT_DT = 0.1

_PACKAGE = 'giwc_planner'
_RELATIVE_DIR = Path('config') / 'scenarios'


def _candidate_dirs() -> List[Path]:
    candidates = [Path(__file__).resolve().parents[2] / _RELATIVE_DIR,
                  Path(sys.prefix) / 'share' / _PACKAGE / _RELATIVE_DIR]
    try:
        from ament_index_python.packages import get_package_share_directory
        candidates.append(Path(get_package_share_directory(_PACKAGE)) / _RELATIVE_DIR)
    except (ImportError, LookupError, OSError, ValueError):
        pass
    unique: List[Path] = []
    for candidate in candidates:
        if candidate not in unique:
            unique.append(candidate)
    return unique


def find_scenario_dirs() -> List[Path]:
    """
    Return the existing scenario directories, source tree first, then installed ones.

    Returns
    -------
    list of Path
        Existing directories among ``<repo>/config/scenarios``,
        ``<sys.prefix>/share/giwc_planner/config/scenarios`` and the ament index share.

    """
    return [path for path in _candidate_dirs() if path.is_dir()]


def _default_scenario_dir() -> Path:
    existing = find_scenario_dirs()
    return existing[0] if existing else _candidate_dirs()[0]


#: The package's scenario directory (source tree if present, else the installed share).
SCENARIO_DIR = _default_scenario_dir()


@dataclass(frozen=True, eq=False)
class Scenario:
    """
    A loaded scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    description : str
        One paragraph describing it.
    sequence : ContactSequence
        Contacts, goal and optional start.
    planner_overrides : dict
        Planner parameters set by the file (keys in :data:`PLANNER_OVERRIDE_KEYS`).
    path : str or None
        File it was read from.

    """

    name: str
    description: str
    sequence: ContactSequence
    planner_overrides: Dict[str, Any] = field(default_factory=dict)
    path: Optional[str] = None


def list_scenarios() -> List[str]:
    """
    Return the names of the scenarios shipped with the package.

    Returns
    -------
    list of str
        Sorted file stems of ``*.yaml`` in the scenario directories.

    """
    names = set()
    for directory in find_scenario_dirs():
        names.update(path.stem for path in directory.glob('*.yaml'))
    return sorted(names)


def _resolve(name_or_path: str) -> Path:
    text = os.fspath(name_or_path)
    looks_like_path = (os.sep in text or '/' in text or text.endswith(('.yaml', '.yml'))
                       or Path(text).is_file())
    if looks_like_path:
        path = Path(text)
        if not path.is_file():
            raise ScenarioError(f'scenario file {text!r} does not exist')
        return path
    for directory in find_scenario_dirs():
        path = directory / f'{text}.yaml'
        if path.is_file():
            return path
    available = ', '.join(list_scenarios()) or 'none'
    raise ScenarioError(f'unknown scenario {text!r}; available scenarios: {available}')


def _is_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)


def _number(value: Any, where: str, positive: bool = False) -> float:
    if not _is_number(value):
        raise ScenarioError(f'{where} must be a finite number, got {value!r}')
    if positive and value <= 0:
        raise ScenarioError(f'{where} must be > 0, got {value!r}')
    return float(value)


def _vector(value: Any, size: int, where: str) -> List[float]:
    if not isinstance(value, (list, tuple)) or len(value) != size \
            or not all(_is_number(v) for v in value):
        raise ScenarioError(f'{where} must be a list of {size} finite numbers, got {value!r}')
    return [float(v) for v in value]


def _mapping(value: Any, where: str, allowed: frozenset) -> dict:
    if not isinstance(value, dict):
        raise ScenarioError(f'{where} must be a mapping, got {type(value).__name__}')
    unknown = sorted(str(key) for key in value if key not in allowed)
    if unknown:
        raise ScenarioError(
            f'{where}: unknown key(s) {", ".join(unknown)}; allowed: '
            f'{", ".join(sorted(allowed))}')
    return value


def _parse_planner(value: Any, where: str) -> Dict[str, Any]:
    section = _mapping(value, where, PLANNER_OVERRIDE_KEYS)
    overrides: Dict[str, Any] = {}
    for key, item in section.items():
        label = f'{where}.{key}'
        if key in ('dt', 'mass'):
            overrides[key] = _number(item, label, positive=True)
        elif key == 'gravity':
            overrides[key] = _vector(item, 3, label)
        elif key == 'height_bounds':
            lower, upper = _vector(item, 2, label)
            if not lower < upper:
                raise ScenarioError(f'{label} must be [lower, upper] with lower < upper, '
                                    f'got {item!r}')
            overrides[key] = [lower, upper]
        elif key == 'allow_flight':
            if not isinstance(item, bool):
                raise ScenarioError(f'{label} must be true or false, got {item!r}')
            overrides[key] = item
        elif key == 'formulation':
            if not isinstance(item, str):
                raise ScenarioError(f'{label} must be a string, got {item!r}')
            overrides[key] = item
        else:
            if not (item is None or isinstance(item, str) or _vector_like(item)):
                raise ScenarioError(
                    f'{label} must be null, an axis name or a list of 3 numbers, got {item!r}')
            overrides[key] = list(item) if isinstance(item, list) else item
    return overrides


def _vector_like(item: Any) -> bool:
    return isinstance(item, list) and len(item) == 3 and all(_is_number(v) for v in item)


def _parse_defaults(value: Any, where: str) -> Dict[str, Any]:
    section = _mapping(value, where, CONTACT_DEFAULT_KEYS)
    defaults = dict(BUILTIN_CONTACT_DEFAULTS)
    for key, item in section.items():
        if key == 'friction_model':
            if item not in FRICTION_MODELS:
                raise ScenarioError(f'{where}.friction_model must be one of '
                                    f'{sorted(FRICTION_MODELS)}, got {item!r}')
            defaults[key] = item
        else:
            defaults[key] = _number(item, f'{where}.{key}', positive=True)
    return defaults


def _parse_contact(entry: Any, index: int, defaults: Dict[str, Any]) -> ContactPhase:
    where = f'contacts[{index}]'
    if isinstance(entry, dict) and isinstance(entry.get('name'), str):
        where = f'contacts[{index}] ({entry["name"]})'
    entry = _mapping(entry, where, CONTACT_KEYS)
    for key in ('center', 't_on', 't_off'):
        if key not in entry:
            raise ScenarioError(f'{where}: missing required key {key!r}')
    name = entry.get('name', f'contact_{index}')
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'{where}.name must be a non-empty string, got {name!r}')
    center = _vector(entry['center'], 3, f'{where}.center')
    if 'rpy_deg' in entry and 'quaternion' in entry:
        raise ScenarioError(f'{where}: give either rpy_deg or quaternion, not both')
    try:
        if 'quaternion' in entry:
            rotation = rotation_from_quaternion(
                _vector(entry['quaternion'], 4, f'{where}.quaternion'))
        else:
            rpy = _vector(entry.get('rpy_deg', [0.0, 0.0, 0.0]), 3, f'{where}.rpy_deg')
            rotation = rotation_from_rpy(*np.radians(rpy))
        params = dict(defaults)
        for key in CONTACT_DEFAULT_KEYS:
            if key in entry:
                item = entry[key]
                if key != 'friction_model' and not _is_number(item):
                    raise ScenarioError(f'{where}.{key} must be a finite number, got {item!r}')
                params[key] = item
        surface = make_surface(center, length=params['length'], width=params['width'],
                               mu=params['mu'], friction_model=params['friction_model'],
                               name=name, rotation=rotation)
        t_on = _number(entry['t_on'], f'{where}.t_on')
        t_off = _number(entry['t_off'], f'{where}.t_off')
        return ContactPhase(surface=surface, t_on=t_on, t_off=t_off)
    except ContactError as error:
        raise ScenarioError(f'{where}: {error}') from error


def _read_yaml(path: Path) -> Any:
    try:
        text = path.read_text(encoding='utf-8')
    except OSError as error:
        raise ScenarioError(f'cannot read scenario file {str(path)!r}: {error}') from error
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as error:
        mark = getattr(error, 'problem_mark', None)
        where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark else ''
        problem = getattr(error, 'problem', None) or str(error)
        raise ScenarioError(f'malformed YAML{where}: {problem}') from error


def parse_scenario(data: Any, source: str = '<scenario>',
                   path: Optional[str] = None) -> Scenario:
    """
    Build a :class:`Scenario` from an already parsed YAML document.

    Parameters
    ----------
    data : Any
        The document (a mapping in the scenario format).
    source : str
        Label used in error messages (typically the file name); also the default name.
    path : str, optional
        File the document came from.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        If the document does not follow the format.

    """
    try:
        return _parse(data, source, path)
    except ScenarioError as error:
        raise ScenarioError(f'{source}: {error}') from error


def _parse(data: Any, source: str, path: Optional[str]) -> Scenario:
    document = _mapping(data, 'scenario', SCENARIO_KEYS)
    for key in ('goal', 'contacts'):
        if key not in document:
            raise ScenarioError(f'missing required key {key!r}')
    name = document.get('name', Path(source).stem)
    if not isinstance(name, str) or not name:
        raise ScenarioError(f'name must be a non-empty string, got {name!r}')
    description = document.get('description', '')
    if description is None:
        description = ''
    if not isinstance(description, str):
        raise ScenarioError(f'description must be a string, got {description!r}')
    goal = _vector(document['goal'], 3, 'goal')
    start = document.get('start')
    if start is not None:
        start = _vector(start, 3, 'start')
    overrides = _parse_planner(document.get('planner') or {}, 'planner')
    defaults = _parse_defaults(document.get('contact_defaults') or {}, 'contact_defaults')
    contacts = document['contacts']
    if not isinstance(contacts, list) or not contacts:
        raise ScenarioError('contacts must be a non-empty list')
    phases = [_parse_contact(entry, index, defaults) for index, entry in enumerate(contacts)]
    names = [phase.surface.name for phase in phases]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ScenarioError(f'duplicate contact name(s): {", ".join(duplicates)}')
    try:
        sequence = ContactSequence(phases=tuple(phases), goal=goal, start=start, name=name)
        compute_stance_schedule(sequence, overrides.get('dt', DEFAULT_DT),
                                allow_flight=overrides.get('allow_flight', False))
    except ContactError as error:
        raise ScenarioError(str(error)) from error
    return Scenario(name=name, description=description.strip(), sequence=sequence,
                    planner_overrides=overrides, path=path)


def load_scenario(name_or_path: str) -> Scenario:
    """
    Load a scenario by name (from the package's scenario directory) or by file path.

    Parameters
    ----------
    name_or_path : str
        A bare name such as ``'stairs'``, or a path to a ``.yaml`` file.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        If the scenario is unknown, unreadable, not valid YAML or not in the format; the
        message names the file and the offending key or entry.

    """
    path = _resolve(name_or_path)
    try:
        data = _read_yaml(path)
    except ScenarioError as error:
        raise ScenarioError(f'{path}: {error}') from error
    return parse_scenario(data, source=str(path), path=str(path))


def _round(values: Sequence[float], decimals: int) -> List[float]:
    return [round(float(v), decimals) + 0.0 for v in values]


def _surface_params(surface: ContactSurface) -> Dict[str, Any]:
    return {'length': surface.length, 'width': surface.width, 'mu': surface.mu,
            'friction_model': surface.friction_model}


def scenario_to_dict(scenario: Scenario, decimals: int = 6) -> Dict[str, Any]:
    """
    Convert a scenario to a plain mapping in the scenario file format.

    The most common contact parameters become ``contact_defaults``; orientations are
    written as ``rpy_deg``.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    decimals : int
        Rounding applied to floats.

    Returns
    -------
    dict
        Mapping that :func:`parse_scenario` accepts.

    """
    sequence = scenario.sequence
    params = [_surface_params(phase.surface) for phase in sequence.phases]
    keyed = [tuple(sorted(p.items())) for p in params]
    defaults = dict(max(keyed, key=keyed.count))
    data: Dict[str, Any] = {'name': scenario.name, 'description': scenario.description}
    if sequence.start is not None:
        data['start'] = _round(sequence.start, decimals)
    data['goal'] = _round(sequence.goal, decimals)
    if scenario.planner_overrides:
        data['planner'] = {key: scenario.planner_overrides[key]
                           for key in sorted(scenario.planner_overrides)}
    data['contact_defaults'] = {key: defaults[key] for key in
                                ('length', 'width', 'mu', 'friction_model')}
    contacts = []
    for phase, param in zip(sequence.phases, params):
        surface = phase.surface
        entry: Dict[str, Any] = {'name': surface.name,
                                 'center': _round(surface.center, decimals),
                                 'rpy_deg': _round(np.degrees(rpy_from_rotation(
                                     surface.rotation)), decimals),
                                 't_on': round(phase.t_on, decimals) + 0.0,
                                 't_off': round(phase.t_off, decimals) + 0.0}
        for key in ('length', 'width', 'mu', 'friction_model'):
            if param[key] != defaults[key]:
                entry[key] = param[key]
        contacts.append(entry)
    data['contacts'] = contacts
    return data


def _flow(value: Any) -> str:
    text = yaml.safe_dump(value, default_flow_style=True, width=10000, sort_keys=False)
    if text.endswith('\n...\n'):
        text = text[:-len('\n...\n')]
    return text.strip()


def dump_scenario(scenario: Scenario, path: Optional[str] = None, decimals: int = 6) -> str:
    """
    Write a scenario in the file format: block style on top, one flow mapping per contact.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    path : str, optional
        File to write; nothing is written when None.
    decimals : int
        Rounding applied to floats.

    Returns
    -------
    str
        The YAML text.

    """
    data = scenario_to_dict(scenario, decimals)
    lines = [f'name: {_flow(data["name"])}']
    description = ' '.join(data['description'].split())
    if description:
        lines.append('description: >-')
        lines.extend(f'  {line}' for line in textwrap.wrap(description, 88))
    for key in ('start', 'goal'):
        if key in data:
            lines.append(f'{key}: {_flow(data[key])}')
    if 'planner' in data:
        lines.append('planner:')
        lines.extend(f'  {key}: {_flow(value)}' for key, value in data['planner'].items())
    lines.append(f'contact_defaults: {_flow(data["contact_defaults"])}')
    lines.append('contacts:')
    lines.extend(f'  - {_flow(entry)}' for entry in data['contacts'])
    text = '\n'.join(lines) + '\n'
    if path is not None:
        Path(path).write_text(text, encoding='utf-8')
    return text
