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
Running plans for the node, off its threads and outside its process.

:class:`PlanningService` (``service.py``) runs plans in a supervised child process
(``child.py``, driven through ``process.py`` and ``supervision.py``): newest job first,
with a wall-time limit, memory limits and crash recovery; results are :class:`JobResult`
(``results.py``).
"""

from .results import JobResult, PlanningProcessError, ServiceStats
from .service import (DEFAULT_FACTORY, DEFAULT_MEMORY_LIMIT_BYTES, DEFAULT_PLAN_TIMEOUT_S,
                      DEFAULT_RSS_LIMIT_BYTES, PlanningService)

__all__ = [
    'DEFAULT_FACTORY',
    'DEFAULT_MEMORY_LIMIT_BYTES',
    'DEFAULT_PLAN_TIMEOUT_S',
    'DEFAULT_RSS_LIMIT_BYTES',
    'JobResult',
    'PlanningProcessError',
    'PlanningService',
    'ServiceStats',
]
