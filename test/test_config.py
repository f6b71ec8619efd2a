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

"""``config/planner.yaml`` states every default; settings have ranges; files load as in ROS 2."""

import math
from pathlib import Path
import re
import subprocess
import textwrap

from giwc_planner import settings as settings_module
from giwc_planner.exceptions import ParameterError
from giwc_planner.formats.encoding import DEFAULT_MAX_SURFACES
from giwc_planner.ros.parameters import NODE_PARAMETERS
from giwc_planner.settings import available_linear_solvers, DEFAULTS, LINEAR_SOLVER_CANDIDATES
from giwc_planner.settings import load_parameters_file, PlannerSettings, settings_from_parameters
import pytest

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'planner.yaml'


def test_yaml_lists_every_parameter_with_its_default():
    """Each planner and node parameter is in the YAML with the built-in default value."""
    parameters = load_parameters_file(str(CONFIG))
    expected = DEFAULTS.to_dict()
    expected['positive_velocity_axis'] = [0.0, 0.0, 0.0]  # ROS has no null: zero = none
    expected.update({name: item.default for name, item in NODE_PARAMETERS.items()})
    assert 'topics' not in parameters  # remap topics; they are not parameters
    assert parameters == expected
    assert settings_from_parameters(parameters) == DEFAULTS


@pytest.mark.parametrize('name, value, fragment', [
    ('mass', -1.0, 'mass'), ('dt', 0.0, 'dt'), ('height_bounds', [0.7, 0.4], 'height_bounds'),
    ('formulation', 'magic', 'formulation'), ('max_steps', 0, 'max_steps'),
    ('mumps_pivot_order', 9, 'mumps_pivot_order'), ('gravity', [0.0, 0.0, 0.0], 'gravity'),
    ('mumps_permuting_scaling', -1, 'mumps_permuting_scaling'),
    ('cop_margin', -0.01, 'cop_margin'), ('friction_margin', 1.0, 'friction_margin'),
    ('mu_init', 0.0, 'mu_init'), ('min_refinement_steps', -1, 'min_refinement_steps'),
    ('min_refinement_steps', 0.5, 'min_refinement_steps'), ('alpha_for_y', 'big', 'alpha_for_y'),
    ('bogus', 1, 'unknown planner parameter'),
    # physical and practical ranges
    ('mass', 1.0001e4, 'mass'), ('mass', math.inf, 'mass'), ('mass', True, 'mass'),
    ('gravity', [0.0, 0.0, -1000.0], 'gravity'), ('gravity', [0.0, 0.05, 0.0], 'gravity'),
    ('gravity', [0.0, 0.0, 1e308], 'gravity'), ('gravity', 'down', 'gravity'),
    ('gravity', 9.81, 'gravity'), ('gravity', [0.0, 'x', -9.81], 'gravity'),
    ('dt', 1.5, 'dt'), ('dt', 1e-4, 'dt'), ('dt', '0.1', 'dt'),
    ('max_iter', 100001, 'max_iter'), ('max_iter', True, 'max_iter'),
    ('max_steps', 100001, 'max_steps'), ('max_steps', 10.0, 'max_steps'),
    ('max_surfaces', 257, 'max_surfaces'), ('max_surfaces', 0, 'max_surfaces'),
    ('max_wall_time', 3600.5, 'max_wall_time'), ('max_wall_time', 0.0, 'max_wall_time'),
    ('tol', 1.0, 'tol'), ('tol', 0.0, 'tol'),
    ('constraint_tolerance', 1.0, 'constraint_tolerance'),
    ('mu_init', 1001.0, 'mu_init'), ('mu_init', 1e308, 'mu_init'),
    ('nominal_height', 10.5, 'nominal_height'), ('nominal_height', math.nan, 'nominal_height'),
    ('height_bounds', [-20.0, 0.7], 'height_bounds'),
    ('height_bounds', [0.4, 1e308], 'height_bounds'), ('height_bounds', [0.4], 'height_bounds'),
    ('height_bounds', None, 'height_bounds'),
    ('cop_margin', 5.5, 'cop_margin'), ('min_refinement_steps', 11, 'min_refinement_steps'),
    ('verify', 'yes', 'verify'), ('warm_start', 1, 'warm_start'),
    ('allow_flight', None, 'allow_flight'), ('mumps_scaling', 0.5, 'mumps_scaling'),
    ('positive_velocity_axis', 'x', 'positive_velocity_axis'),
    ('linear_solver', 3, 'linear_solver'),
    ('linear_solver', 'no_such_solver', 'linear_solver .no_such_solver. is not available'),
])
def test_bad_parameters_are_named(name, value, fragment):
    """An out-of-range or unknown parameter raises ParameterError naming it."""
    with pytest.raises(ParameterError, match=fragment):
        DEFAULTS.with_overrides({name: value})


def test_horizon_is_at_most_one_day():
    """max_steps * dt above 86400 s is rejected; exactly one day is accepted."""
    with pytest.raises(ParameterError, match=r'max_steps \* dt must be <= 86400 s'):
        DEFAULTS.with_overrides({'max_steps': 100000, 'dt': 1.0})
    assert DEFAULTS.with_overrides({'max_steps': 86400, 'dt': 1.0}).max_steps == 86400


@pytest.mark.parametrize('overrides', [
    {'mass': 1e4}, {'mass': 1e-3}, {'dt': 1e-3}, {'dt': 1.0, 'max_steps': 100},
    {'max_surfaces': 256}, {'max_surfaces': 1}, {'max_iter': 100000}, {'max_wall_time': 3600},
    {'tol': 0.5}, {'mu_init': 1e3}, {'nominal_height': 10.0},
    {'height_bounds': [-10.0, 10.0]}, {'gravity': [0.0, 0.0, -100.0]},
    {'gravity': [0.1, 0.0, 0.0]}, {'cop_margin': 5}, {'min_refinement_steps': 10},
])
def test_range_limits_are_accepted(overrides):
    """Values on the documented limits are valid settings, converted to their types."""
    settings = DEFAULTS.with_overrides(overrides)
    for name, value in overrides.items():
        got = getattr(settings, name)
        assert got == (tuple(value) if isinstance(value, list) else value)
        assert type(got) is type(getattr(DEFAULTS, name))


def test_bad_values_from_parameters_are_parameter_errors():
    """settings_from_parameters turns wrong types into ParameterError, never TypeError."""
    for parameters in ({'gravity': 'down'}, {'positive_velocity_axis': 5},
                       {'max_iter': '5'}, {'height_bounds': [0.4, 'x']}, 7):
        with pytest.raises(ParameterError):
            settings_from_parameters(parameters)


def test_one_home_for_the_surface_limit():
    """The decoder's default max_surfaces is the planner's default (32), and the YAML says so."""
    assert DEFAULT_MAX_SURFACES == PlannerSettings().max_surfaces == 32
    text = CONFIG.read_text()
    assert re.search(r'^    max_surfaces: 32 .*\[1, 256\]', text, flags=re.MULTILINE)


def test_config_comments_state_the_ranges():
    """Every range-checked parameter's line in planner.yaml states its range in brackets."""
    text = CONFIG.read_text()
    names = set(settings_module.FLOAT_RANGES) | set(settings_module.INT_RANGES) | {
        'gravity', 'height_bounds'}
    for name in sorted(names):
        (line,) = re.findall(rf'^    {name}: .*$', text, flags=re.MULTILINE)
        assert '#' in line, line
        assert re.search(r'[\[(][^\])]*, [^\])]*[\])]', line.split('#', 1)[1]), line


# --- linear solvers -----------------------------------------------------------------------

@pytest.fixture()
def fresh_probe(monkeypatch):
    """Forget the cached linear-solver probe (restored after the test)."""
    monkeypatch.setattr(settings_module, '_available_linear_solvers', None)
    return monkeypatch


def test_probe_finds_the_loadable_solvers(fresh_probe):
    """The real probe finds mumps, only candidates, runs once, and they all validate."""
    available = available_linear_solvers()
    assert available[0] == 'mumps' and set(available) <= set(LINEAR_SOLVER_CANDIDATES)

    def no_second_probe(*args, **kwargs):
        raise AssertionError('the probe ran twice')
    fresh_probe.setattr(settings_module.subprocess, 'run', no_second_probe)
    assert available_linear_solvers() == available
    for name in available:
        assert DEFAULTS.with_overrides({'linear_solver': name}).linear_solver == name
    for name in sorted(set(LINEAR_SOLVER_CANDIDATES) - set(available)):
        with pytest.raises(ParameterError, match=f'available: {", ".join(available)} '):
            DEFAULTS.with_overrides({'linear_solver': name})


@pytest.mark.parametrize('error', [OSError('no python'), subprocess.TimeoutExpired('x', 1.0)])
def test_failed_probe_accepts_mumps_only(fresh_probe, error):
    """If the probe cannot run, mumps is still accepted and every other solver is not."""
    def failing(*args, **kwargs):
        raise error
    fresh_probe.setattr(settings_module.subprocess, 'run', failing)
    assert available_linear_solvers() == ('mumps',)
    assert DEFAULTS.with_overrides({'linear_solver': 'mumps'}).linear_solver == 'mumps'
    with pytest.raises(ParameterError, match="'spral' is not available .*available: mumps "):
        DEFAULTS.with_overrides({'linear_solver': 'spral'})


def test_probe_survives_a_crashing_solver(fresh_probe):
    """A solver that kills the probe process is unavailable; the others are still probed."""
    fresh_probe.setattr(settings_module, '_PROBE_SCRIPT', textwrap.dedent(f"""
        import os, signal, sys
        for name in sys.argv[1:]:
            print('{settings_module._PROBE_PREFIX} try', name, flush=True)
            if name == 'pardiso':
                os.kill(os.getpid(), signal.SIGSEGV)
            word = 'ok' if name in ('mumps', 'ma57') else 'no'
            print('IPOPT noise: ok spral', flush=True)
            print('{settings_module._PROBE_PREFIX}', word, name, flush=True)
        """))
    assert available_linear_solvers() == ('mumps', 'ma57')


def test_probe_output_parsing_ignores_other_lines():
    """Only the probe's own lines count; a solver started but not finished is 'tried'."""
    prefix = settings_module._PROBE_PREFIX
    text = (f'{prefix} try mumps\nEXIT: Optimal Solution Found.\n{prefix} ok mumps\n'
            f'{prefix} try ma27\nTried to obtain MA27 from shared library\n{prefix} no ma27\n'
            f'{prefix} try ma97\n')
    assert settings_module.parse_probe_output(text) == (['mumps'], ['mumps', 'ma27', 'ma97'])


# --- parameters files ---------------------------------------------------------------------

def _write(tmp_path, text: str) -> str:
    path = tmp_path / 'params.yaml'
    path.write_text(textwrap.dedent(text))
    return str(path)


@pytest.mark.parametrize('text, namespace', [
    ('/**:\n  ros__parameters:\n    mass: 42.0\n', '/'),
    ('/**:\n  ros__parameters:\n    mass: 42.0\n', '/robot'),
    ('/robot/**:\n  ros__parameters:\n    mass: 42.0\n', '/robot'),
    ('/**/planner_node:\n  ros__parameters:\n    mass: 42.0\n', '/a/b'),
    ('/robot/planner_node:\n  ros__parameters:\n    mass: 42.0\n', '/robot'),
    ('robot:\n  planner_node:\n    ros__parameters:\n      mass: 42.0\n', '/robot'),
    ('/*/planner_node:\n  ros__parameters:\n    mass: 42.0\n', '/robot'),
])
def test_parameters_file_node_keys(tmp_path, text, namespace):
    """Wildcard, namespaced and nested node keys apply to planner_node as in ROS 2."""
    parameters = load_parameters_file(_write(tmp_path, text), namespace=namespace)
    assert settings_from_parameters(parameters).mass == 42.0


def test_parameters_file_merges_matching_entries(tmp_path):
    """/** applies first, the node's own entry overrides it, other nodes are ignored."""
    path = _write(tmp_path, """\
        /**:
          ros__parameters:
            mass: 40.0
            dt: 0.05
            topics: {com_path: a, com_trajectory: b}
        other_node:
          ros__parameters:
            mass: 1.0
        planner_node:
          ros__parameters:
            mass: 45.0
            topics: {com_path: c}
        """)
    parameters = load_parameters_file(path)
    assert parameters == {'mass': 45.0, 'dt': 0.05,
                          'topics': {'com_path': 'c', 'com_trajectory': 'b'}}


@pytest.mark.parametrize('text, fragment', [
    ('mass: [1, 2\n', 'cannot parse parameters file'),
    ('- a\n- b\n', 'must be a mapping of node entries'),
    ('', 'must be a mapping of node entries'),
    ('other_node:\n  ros__parameters:\n    mass: 1.0\n', 'no "ros__parameters" for node'),
    ('/robot/planner_node:\n  ros__parameters:\n    mass: 1.0\n', 'for node /planner_node'),
    ('planner_node:\n  ros__parameters: 3\n', 'ros__parameters must be a mapping'),
    ('planner_node: 3\n', 'must be a node'),
    ('planner_node:\n  ros__parameters:\n    mass:\n', 'parameter mass must be'),
    ('planner_node:\n  ros__parameters:\n    gravity: [0, 0, -9.81]\n',
     'parameter gravity must be a list of one type'),
    ('planner_node:\n  ros__parameters:\n    topics: {a: [[1]]}\n', 'parameter topics.a'),
    ('planner_node:\n  ros_parameters:\n    mass: 1.0\n', 'must be a node'),
])
def test_bad_parameters_file_is_one_line(tmp_path, text, fragment):
    """An unparsable, non-mapping or badly valued file gives a one-line ParameterError."""
    with pytest.raises(ParameterError, match=re.escape(fragment)) as info:
        load_parameters_file(_write(tmp_path, text))
    assert '\n' not in str(info.value) and info.value.__cause__ is None


def test_unreadable_parameters_file_is_one_line(tmp_path):
    """A missing file or a directory gives a one-line ParameterError naming the path."""
    for path in (tmp_path / 'missing.yaml', tmp_path):
        with pytest.raises(ParameterError, match='cannot read parameters file') as info:
            load_parameters_file(str(path))
        assert str(path) in str(info.value) and '\n' not in str(info.value)
