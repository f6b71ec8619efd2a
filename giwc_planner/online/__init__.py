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
Planning in the loop: time-anchored re-plans, receding horizon, closed-loop simulation.

"Online" as opposed to the one-shot (offline) plans of :class:`giwc_planner.planner.Planner`:
:class:`OnlinePlanner` re-plans an accepted sequence from measured states at absolute
times (:mod:`.timing`, :mod:`.window`, :mod:`.replanner`); :mod:`.simulation` closes the
loop on a point mass with pushes, a mass error and state noise; :mod:`.walks` generates the
long walks of the benchmarks; :mod:`.requests` holds the node's plan jobs. Pure Python, no
ROS.
"""

from ..lazy import lazy_exports

#: Public name -> its submodule, imported on first use (PEP 562): the node imports
#: :mod:`.requests` without loading the re-planner (and CasADi).
_EXPORTS = {'OnlinePlanner': '.replanner', 'Track': '.replanner',
            'carry_state': '.timing', 'compute_start_step': '.timing',
            'propagate_state': '.timing', 'shift_sequence': '.timing'}

__all__ = [
    'carry_state',
    'compute_start_step',
    'OnlinePlanner',
    'propagate_state',
    'shift_sequence',
    'Track',
]


__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS, __all__)
