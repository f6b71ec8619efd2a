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
The node's plan jobs and their answers: what crosses to the planning process and back.

Plain data (numpy and the sequence and plan types only), so that the node, which builds
requests and reads replies, does not import the planner, the cones, SciPy or CasADi; the
planning process answers them with :class:`giwc_planner.online.session.OnlineSession`.
"""

from dataclasses import dataclass, field
import math
from typing import Dict, Hashable, Optional

import numpy as np

from ..geometry.schedule import ContactSequence
from ..plan import Plan


@dataclass(frozen=True, eq=False)
class PlanRequest:
    """
    One plan job of the node.

    Attributes
    ----------
    key : Hashable
        Identity of the sequence (the node uses its stamp [ns]).
    sequence : ContactSequence
        The sequence (contact times from its stamp).
    stamp_s : float
        Absolute time of the sequence's ``t = 0`` [s] (ROS clock).
    now_s : float or None
        Absolute time of the measured state [s]; None: no re-plan time (a new sequence
        planned from its start).
    position, velocity : np.ndarray or None
        Shape (3,), measured CoM state in the planning frame [m], [m/s]; None: none
        measured.
    lead_s : float
        The re-plan starts at the first grid time at or after ``now_s + lead_s`` [s].
    carry_max_s : float
        Longest time [s], >= 0, a new sequence's measured state is carried at its velocity
        from ``now_s`` to the sequence's ``t = 0``, either way (the node passes its
        ``com_state_timeout``: a state is trusted that long); a longer gap is carried that
        far only. 0: the state is used as measured.

    """

    key: Hashable
    sequence: ContactSequence
    stamp_s: float
    now_s: Optional[float] = None
    position: Optional[np.ndarray] = None
    velocity: Optional[np.ndarray] = None
    lead_s: float = 0.0
    carry_max_s: float = 0.0

    def __post_init__(self):
        """Refuse a carry bound that is negative or not finite."""
        if not (math.isfinite(self.carry_max_s) and self.carry_max_s >= 0.0):
            raise ValueError(f'carry_max_s must be a finite time >= 0 [s], got '
                             f'{self.carry_max_s!r}')


@dataclass(eq=False)
class PlanReply:
    """
    The answer to a :class:`PlanRequest`.

    Attributes
    ----------
    key : Hashable
        The request's key.
    kind : str
        ``'reference'`` (a plan from the sequence's start) or ``'replan'``.
    plan : Plan
        The plan; its step 0 is at ``stamp_s + plan.start_time_s``.
    accepted : bool
        This request accepted the sequence (planned its reference).
    reference_time_s : float
        Wall time spent planning the reference in this request [s] (0 if not accepted).
    replan_time_s : float
        Wall time of the re-plan [s] (0 for a reference).
    counters : dict
        :attr:`OnlinePlanner.counters` after the request.

    """

    key: Hashable
    kind: str
    plan: Plan
    accepted: bool
    reference_time_s: float = 0.0
    replan_time_s: float = 0.0
    counters: Dict[str, int] = field(default_factory=dict)
