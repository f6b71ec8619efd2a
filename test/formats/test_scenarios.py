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

"""Tests of giwc_planner.formats.scenarios: the shipped scenario files and the loader's errors."""

import importlib.util
from pathlib import Path

from giwc_planner.exceptions import ScenarioError
from giwc_planner.formats.scenarios import (dump_scenario, list_scenarios, load_scenario,
                                            parse_scenario, PLANNER_OVERRIDE_KEYS, SCENARIO_DIR)
from giwc_planner.geometry.schedule import compute_stance_schedule, stance_surfaces
from giwc_planner.ocp.static_balance import compute_height_band, find_static_com
from giwc_planner.settings import DEFAULTS
from giwc_planner.verify.contact_forces import (compute_contact_wrench,
                                                compute_realizability_residual,
                                                REALIZABILITY_TOLERANCE)
import numpy as np
import pytest
import yaml

EXPECTED = {'flat_straight', 'flat_sinusoidal', 'oblique', 'sinusoidal_ground', 'stairs',
            'stairs_slow', 'wall_climb', 'wall_climb_vertical', 'box', 'chimney'}
MASS = 50.0
GRAVITY = np.array([0.0, 0.0, -9.81])
BAND_TOLERANCE = 1e-9
REPO = Path(__file__).resolve().parents[2]

GOOD = """\
name: tiny
goal: [0.0, 0.0, 0.6]
contacts:
  - {name: right, center: [0.12, 0.0, 0.0], rpy_deg: [0, 0, 90], t_on: 0.0, t_off: 1.0}
  - {name: left, center: [-0.12, 0.0, 0.0], rpy_deg: [0, 0, 90], t_on: 0.0, t_off: 1.0}
"""


def _schedule(scenario):
    """Return the stance schedule of a scenario at its own dt."""
    return compute_stance_schedule(scenario.sequence, scenario.planner_overrides.get('dt', 0.1))


def _bounds(scenario):
    """Return the scenario's height bounds."""
    return scenario.planner_overrides.get('height_bounds', DEFAULTS.height_bounds)


def _write(tmp_path, text, name='bad.yaml'):
    """Write a scenario file and return its path as a string."""
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_all_expected_scenarios_are_listed():
    """The package ships every scenario of the seed's section 3."""
    assert EXPECTED <= set(list_scenarios())
    assert SCENARIO_DIR.is_dir()


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_scenario_loads(name):
    """Each scenario loads with a description, a start and only known planner keys."""
    scenario = load_scenario(name)
    assert scenario.name == name and scenario.description
    assert scenario.sequence.start is not None
    assert set(scenario.planner_overrides) <= PLANNER_OVERRIDE_KEYS


def test_every_stance_is_statically_feasible():
    """Every stance of every scenario admits a static CoM inside its height band."""
    failures = []
    for name in sorted(EXPECTED):
        scenario = load_scenario(name)
        schedule = _schedule(scenario)
        for index, stance in enumerate(schedule.stances):
            surfaces = stance_surfaces(scenario.sequence, stance)
            z_min, z_max = compute_height_band(surfaces, _bounds(scenario))
            if find_static_com(surfaces, MASS, GRAVITY, z_min, z_max) is None:
                failures.append(f'{name} stance {index}: {[s.name for s in surfaces]}')
    print('\n'.join(failures) or 'all stances statically feasible')
    assert not failures


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_switches_on_time_grid(name):
    """Every contact switch falls on the dt grid and some contact is always active."""
    scenario = load_scenario(name)
    dt = scenario.planner_overrides.get('dt', 0.1)
    for phase in scenario.sequence.phases:
        for time in (phase.t_on, phase.t_off):
            assert abs(time / dt - round(time / dt)) < 1e-6, (phase.surface.name, time)
    schedule = _schedule(scenario)
    assert np.all(schedule.num_contacts_at_step() >= 1)


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_start_and_goal_statically_feasible(name):
    """The start holds in the first stance and the goal in the last, inside the band."""
    scenario = load_scenario(name)
    schedule = _schedule(scenario)
    for point, stance in ((scenario.sequence.start, schedule.stances[0]),
                          (scenario.sequence.goal, schedule.stances[-1])):
        surfaces = stance_surfaces(scenario.sequence, stance)
        assert len(surfaces) >= 2
        wrench = compute_contact_wrench(point, np.zeros(3), MASS, GRAVITY)
        assert compute_realizability_residual(surfaces, wrench) <= REALIZABILITY_TOLERANCE
        z_min, z_max = compute_height_band(surfaces, _bounds(scenario))
        assert z_min - BAND_TOLERANCE <= point[2] <= z_max + BAND_TOLERANCE


@pytest.mark.parametrize('name', sorted(EXPECTED))
def test_dump_round_trip(name):
    """Dumping and re-parsing a scenario gives the same contacts and times."""
    scenario = load_scenario(name)
    again = parse_scenario(yaml.safe_load(dump_scenario(scenario)), source=name)
    assert again.planner_overrides == scenario.planner_overrides
    for first, second in zip(scenario.sequence.phases, again.sequence.phases):
        assert first.surface.name == second.surface.name
        np.testing.assert_allclose(first.surface.center, second.surface.center)
        np.testing.assert_allclose(first.surface.rotation, second.surface.rotation, atol=1e-9)
        assert (first.t_on, first.t_off) == (second.t_on, second.t_off)


def test_generator_reproduces_files():
    """scripts/make_scenarios.py regenerates exactly the committed YAML files."""
    spec = importlib.util.spec_from_file_location('make_scenarios',
                                                  REPO / 'scripts' / 'make_scenarios.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    for build in module.SCENARIOS:
        scenario = build()
        path = REPO / 'config' / 'scenarios' / f'{scenario.name}.yaml'
        assert dump_scenario(scenario, decimals=4) == path.read_text(), scenario.name


def test_good_file_loads_from_path(tmp_path):
    """A minimal hand-written file loads, with defaults from the seed's foot."""
    scenario = load_scenario(_write(tmp_path, GOOD, 'tiny.yaml'))
    surface = scenario.sequence.phases[0].surface
    assert (surface.length, surface.width, surface.mu) == (0.24, 0.18, 0.65)
    np.testing.assert_allclose(surface.normal, [0.0, 0.0, 1.0], atol=1e-12)


def test_unknown_name_lists_available():
    """An unknown scenario name is an error listing the available ones."""
    with pytest.raises(ScenarioError, match='unknown scenario .*available.*flat_straight'):
        load_scenario('no_such_scenario')


def test_malformed_yaml_reports_line(tmp_path):
    """Malformed YAML names the file, line and column."""
    path = _write(tmp_path, 'goal: [0, 0, 0.7\ncontacts: []\n')
    with pytest.raises(ScenarioError, match=r'bad\.yaml.*line \d+, column \d+'):
        load_scenario(path)


def test_unknown_key_is_rejected(tmp_path):
    """An unknown top-level, planner or contact key is an error naming the key."""
    for text, key in ((GOOD + 'colour: red\n', 'colour'),
                      (GOOD + 'planner: {step: 0.1}\n', 'planner: unknown key.*step'),
                      (GOOD.replace('t_on: 0.0, t_off', 'ton: 0.0, t_off', 1), 'right.*ton')):
        with pytest.raises(ScenarioError, match=key):
            load_scenario(_write(tmp_path, text))


def test_negative_length_names_contact(tmp_path):
    """A contact with a negative length is an error naming the contact and the field."""
    text = GOOD.replace('t_off: 1.0}', 't_off: 1.0, length: -0.2}', 1)
    with pytest.raises(ScenarioError, match=r'contacts\[0\] \(right\).*length'):
        load_scenario(_write(tmp_path, text))


def test_flight_phase_is_rejected(tmp_path):
    """A gap with no contact is an error unless allow_flight is set."""
    text = GOOD.replace('t_on: 0.0, t_off: 1.0}', 't_on: 0.0, t_off: 0.5}', 1)
    text = text.replace('t_on: 0.0, t_off: 1.0}', 't_on: 0.7, t_off: 1.0}', 1)
    with pytest.raises(ScenarioError, match='no contact at t = 0.500'):
        load_scenario(_write(tmp_path, text))
    scenario = load_scenario(_write(tmp_path, text + 'planner: {allow_flight: true}\n'))
    assert scenario.planner_overrides['allow_flight'] is True


def test_wrong_types_and_missing_keys(tmp_path):
    """Wrong types, missing keys and off-grid times give specific messages."""
    cases = [
        (GOOD.replace('goal: [0.0, 0.0, 0.6]', 'goal: [0.0, 0.6]'), 'goal must be a list of 3'),
        (GOOD.replace('goal: [0.0, 0.0, 0.6]\n', ''), "missing required key 'goal'"),
        (GOOD.replace('t_off: 1.0}', 't_off: soon}', 1), r'\(right\)\.t_off'),
        (GOOD.replace('center: [0.12', 'centre: [0.12', 1), 'right.*centre'),
        (GOOD.replace('t_off: 1.0}', 't_off: 1.05}', 1), 'not a multiple of the time step'),
        (GOOD + 'planner: {dt: true}\n', r'planner\.dt must be a finite number'),
        ('- just a list\n', 'scenario must be a mapping'),
    ]
    for text, message in cases:
        with pytest.raises(ScenarioError, match=message):
            load_scenario(_write(tmp_path, text))


def test_missing_file_is_scenario_error(tmp_path):
    """A path to a missing file is a ScenarioError naming it."""
    with pytest.raises(ScenarioError, match='missing.yaml'):
        load_scenario(str(tmp_path / 'missing.yaml'))
