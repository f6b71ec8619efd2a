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
giwc_planner: GIWC-based CoM trajectory planning for multi-contact humanoid locomotion.

The core (contacts, cones, schedule, optimizer, encoding, recording) is plain Python; only
:mod:`giwc_planner.ros` imports rclpy. The public names below are imported on first use.
"""

from .lazy import lazy_exports

#: Public name -> the submodule that defines it. Imported on first use (PEP 562), so that
#: ``import giwc_planner.<module>`` (the node, the planning process, the tools) loads
#: only what that module needs, not the cones, the planner, SciPy and CasADi.
_EXPORTS = {
    'GiwcCache': '.cones.cache',
    'compute_giwc': '.cones.giwc', 'Giwc': '.cones.giwc',
    'ConeError': '.exceptions', 'ContactError': '.exceptions', 'EncodingError': '.exceptions',
    'GiwcPlannerError': '.exceptions', 'InfeasibleStanceError': '.exceptions',
    'OcpFailed': '.exceptions', 'ParameterError': '.exceptions', 'ScenarioError': '.exceptions',
    'ContactSurface': '.geometry.contact', 'make_surface': '.geometry.contact',
    'compute_stance_schedule': '.geometry.schedule', 'ContactPhase': '.geometry.schedule',
    'ContactSequence': '.geometry.schedule',
    'Plan': '.plan',
    'Planner': '.planner',
    'PlannerSettings': '.settings',
}

__version__ = '0.1.0'

__all__ = [
    'ConeError',
    'ContactError',
    'ContactPhase',
    'ContactSequence',
    'ContactSurface',
    'EncodingError',
    'Giwc',
    'GiwcCache',
    'GiwcPlannerError',
    'InfeasibleStanceError',
    'OcpFailed',
    'ParameterError',
    'Plan',
    'Planner',
    'PlannerSettings',
    'ScenarioError',
    'compute_giwc',
    'compute_stance_schedule',
    'make_surface',
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, __all__)
