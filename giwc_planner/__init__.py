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
:mod:`giwc_planner.ros.planner_node` imports rclpy.
"""

from .cones.cache import GiwcCache
from .cones.giwc import compute_giwc, Giwc
from .exceptions import (ConeError, ContactError, EncodingError, GiwcPlannerError,
                         InfeasibleStanceError, OcpFailed, ParameterError, ScenarioError)
from .geometry.contact import ContactSurface, make_surface
from .geometry.schedule import compute_stance_schedule, ContactPhase, ContactSequence
from .plan import Plan
from .planner import Planner
from .settings import PlannerSettings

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
