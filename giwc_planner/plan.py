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
The planner's result: a converged, checked CoM trajectory (plain numpy, no CasADi).

Messages, recordings, plots and the independent check read a :class:`Plan`; none of them
needs the optimizer loaded.
"""

from dataclasses import dataclass, field
from typing import Dict, List

import numpy as np


@dataclass(frozen=True, eq=False)
class Plan:
    """
    A converged CoM trajectory.

    Attributes
    ----------
    times : np.ndarray
        Shape (N + 1,), time of each step from the plan start [s].
    positions : np.ndarray
        Shape (N + 1, 3), CoM position, planning frame [m].
    velocities : np.ndarray
        Shape (N + 1, 3), CoM velocity [m/s].
    accelerations : np.ndarray
        Shape (N + 1, 3), CoM acceleration applied from step k to k + 1 [m/s^2]; the last
        row is 0 (standing at the goal).
    stance_of_step : np.ndarray
        Shape (N + 1,), int, stance index of each step.
    num_contacts : np.ndarray
        Shape (N + 1,), int, active contacts of each step.
    margins : np.ndarray
        Shape (N + 1,), GIWC margin of each step, in body weights (> 0 inside).
    formulation : str
        Constraint formulation used.
    status : str
        ``'ok'``.
    return_status : str
        IPOPT's return status.
    iterations : int
        IPOPT iterations.
    cone_time_s, build_time_s, solve_time_s : float
        Wall times of cone construction, problem build (0 when reused) and IPOPT [s].
    max_violation : float
        Largest constraint violation of the returned iterate (scaled units).
    cone_methods : list of str
        How each stance's cone was obtained (face formulation).
    verification : float
        Largest residual of the independent contact-force check over every step [body
        weights] (NaN when the check was not run).
    verify_time_s : float
        Wall time of that check [s].
    solution : dict
        The solver's ``x``, ``g``, ``lam_x`` and ``lam_g`` (for warm starts).
    start_time_s : float
        Time of step 0 [s] after the sequence's stamp (its ``t = 0``): step ``k`` is at
        ``stamp + start_time_s + times[k]``. 0 for a plan from the sequence's start; a
        re-plan (:class:`giwc_planner.online.OnlinePlanner`) starts later, on the ``dt`` grid.
    terminal : str
        What the last step is held to: ``'goal'`` (the sequence's goal, at rest, at the end
        of the sequence), ``'reference'`` (a receding-horizon window that ends on the
        reference plan's state at :attr:`end_time_s`, from where that plan goes on) or
        ``'late_goal'`` (the goal at rest at :attr:`end_time_s`, after the end of the
        sequence, its final stance held meanwhile: a re-plan's last resort).

    """

    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    accelerations: np.ndarray
    stance_of_step: np.ndarray
    num_contacts: np.ndarray
    margins: np.ndarray
    formulation: str
    status: str
    return_status: str
    iterations: int
    cone_time_s: float
    build_time_s: float
    solve_time_s: float
    max_violation: float
    cone_methods: List[str] = field(default_factory=list)
    verification: float = float('nan')
    verify_time_s: float = 0.0
    solution: Dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    start_time_s: float = 0.0
    terminal: str = 'goal'

    @property
    def min_margin(self) -> float:
        """Return the smallest per-step GIWC margin [body weights]."""
        return float(np.min(self.margins))

    @property
    def num_steps(self) -> int:
        """Return ``N``."""
        return len(self.times) - 1

    @property
    def end_time_s(self) -> float:
        """Return the time of the last step [s] after the sequence's stamp."""
        return float(self.start_time_s + self.times[-1])
