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

"""``config/planner.yaml`` states every default, and only the defaults the code has."""

from pathlib import Path

from giwc_planner.exceptions import ParameterError
from giwc_planner.formats.topics import TOPICS
from giwc_planner.ros.planner_node import NODE_DEFAULTS
from giwc_planner.settings import DEFAULTS, load_parameters_file, settings_from_parameters
import pytest

CONFIG = Path(__file__).resolve().parents[1] / 'config' / 'planner.yaml'


def test_yaml_lists_every_parameter_with_its_default():
    """Each planner and node parameter is in the YAML with the built-in default value."""
    parameters = load_parameters_file(str(CONFIG))
    expected = DEFAULTS.to_dict()
    expected['positive_velocity_axis'] = [0.0, 0.0, 0.0]  # ROS has no null: zero = none
    expected.update(NODE_DEFAULTS)
    topics = parameters.pop('topics')
    assert parameters == expected
    assert topics == {topic.replace('/', '_'): topic for topic in TOPICS}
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
])
def test_bad_parameters_are_named(name, value, fragment):
    """An out-of-range or unknown parameter raises ParameterError naming it."""
    with pytest.raises(ParameterError, match=fragment):
        DEFAULTS.with_overrides({name: value})
