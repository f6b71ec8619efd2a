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

r"""
Time semantics of re-planning: absolute times, the ``dt`` grid and shifted sequences.

A contact sequence's stamp is the absolute time of its ``t = 0``; its contact times are
relative to it. A re-plan at absolute time ``now`` starts at the **first grid time at or
after** ``now`` (rounded up):

.. math::

    e = now - stamp, \qquad k = \lceil e / dt - \epsilon \rceil, \qquad
    \tau = k\,dt - e \in [0, dt)

with ``epsilon dt`` = :data:`~giwc_planner.geometry.schedule.TIME_TOLERANCE` (a re-plan
within 1 us of a grid time starts there). The measured state is carried to ``k dt`` by
exact integration of the acceleration the robot is executing meanwhile, step by step (the
plan governing each step, :func:`carry_state`: with a lead or a late measurement the carry
crosses grid times), so step 0 of the new plan is a state the robot is going to be in, at a
time it has not reached yet: the robot hands over from the old plan to the new one on
the grid, and every plan's first step has one constant acceleration over one full ``dt``,
which is what the planner's contact constraint (sampled on the grid) is about. Rounding
down instead would start the plan in the past, from a state the robot was not in then.

:func:`shift_sequence` drops what is over: the phases that ended by ``k dt`` go, the others
are shifted by ``-k dt`` (start clipped at 0, so a foot already on the ground keeps its
stance), and the result is validated as any sequence is.
"""

import math
from typing import Callable, Optional, Tuple

import numpy as np

from ..exceptions import ContactError
from ..geometry.schedule import ContactPhase, ContactSequence, TIME_TOLERANCE


def compute_start_step(elapsed_s: float, dt: float) -> int:
    """
    Return the first grid step at or after ``elapsed_s`` (see the module docstring).

    Parameters
    ----------
    elapsed_s : float
        Time since the sequence's stamp [s]; negative times start at step 0.
    dt : float
        Grid step [s].

    Returns
    -------
    int
        ``k >= 0`` with ``k dt >= elapsed_s - TIME_TOLERANCE``.

    Raises
    ------
    ContactError
        If ``elapsed_s`` is not finite.

    """
    if not math.isfinite(elapsed_s):
        raise ContactError(f'the re-plan time must be finite, got {elapsed_s!r} s after the '
                           'stamp')
    return max(int(math.ceil((elapsed_s - TIME_TOLERANCE) / dt)), 0)


def propagate_state(position: np.ndarray, velocity: np.ndarray, acceleration: np.ndarray,
                    duration_s: float) -> Tuple[np.ndarray, np.ndarray]:
    """
    Integrate a constant acceleration exactly over ``duration_s``.

    Parameters
    ----------
    position, velocity, acceleration : np.ndarray
        Shape (3,), CoM position [m], velocity [m/s] and acceleration [m/s^2].
    duration_s : float
        Time [s]; negative integrates backward.

    Returns
    -------
    tuple of np.ndarray
        ``p + tau v + tau^2 a / 2`` [m] and ``v + tau a`` [m/s].

    """
    tau = float(duration_s)
    return (position + tau * velocity + 0.5 * tau * tau * acceleration,
            velocity + tau * acceleration)


def carry_state(position: np.ndarray, velocity: np.ndarray, elapsed_s: float, step: int,
                dt: float, acceleration_of: Callable[[int], np.ndarray]
                ) -> Tuple[np.ndarray, np.ndarray]:
    """
    Carry a state measured ``elapsed_s`` after the stamp to grid time ``step dt``.

    Integrated exactly, one grid interval at a time: over step ``j`` (``[j dt, (j + 1) dt)``)
    the acceleration is ``acceleration_of(j)``, the one the robot executes then. A state
    measured a step or more before ``step dt`` (a late measurement, a long lead) so crosses
    every step between with that step's acceleration, not the last one's.

    Parameters
    ----------
    position, velocity : np.ndarray
        Shape (3,), the measured CoM position [m] and velocity [m/s].
    elapsed_s : float
        Time of the measurement since the stamp [s], at most ``step dt`` (negative: before
        the stamp).
    step : int
        The grid step to carry to.
    dt : float
        Grid step [s].
    acceleration_of : callable
        ``acceleration_of(j) -> np.ndarray`` of shape (3,) [m/s^2], for every step ``j`` from
        ``floor(elapsed_s / dt)`` to ``step - 1``; before the stamp, ``acceleration_of(-1)``
        for all of it.

    Returns
    -------
    tuple of np.ndarray
        The position [m] and velocity [m/s] at ``step dt``.

    """
    end_s = step * dt
    time_s = float(elapsed_s)
    if time_s < 0.0:  # before the stamp, one stretch (however early the state)
        until_s = min(0.0, end_s)
        position, velocity = propagate_state(position, velocity, acceleration_of(-1),
                                             until_s - time_s)
        time_s = until_s
    j = int(math.floor(time_s / dt + TIME_TOLERANCE / dt))
    while end_s - time_s > TIME_TOLERANCE:
        until_s = min((j + 1) * dt, end_s)
        position, velocity = propagate_state(position, velocity, acceleration_of(j),
                                             until_s - time_s)
        time_s, j = until_s, j + 1
    return position, velocity


def shift_sequence(sequence: ContactSequence, elapsed_s: float,
                   until_s: Optional[float] = None) -> ContactSequence:
    """
    Return what is left of a sequence ``elapsed_s`` seconds after its start.

    Parameters
    ----------
    sequence : ContactSequence
        The sequence, times from its start.
    elapsed_s : float
        Time [s] of the new ``t = 0``, in ``[0, duration)``; on the planner's grid for the
        result to be (a re-plan uses ``k dt``).
    until_s : float, optional
        Also drop the phases that start later than this [s] after the new start.

    Returns
    -------
    ContactSequence
        Phases with ``t_off > elapsed_s`` (in order), times minus ``elapsed_s``, ``t_on``
        clipped at 0; the same goal; no start (the re-plan's start is the measured state).

    Raises
    ------
    ContactError
        If nothing is left (``elapsed_s`` at or after the end).

    """
    phases = []
    for phase in sequence.phases:
        if phase.t_off - elapsed_s <= TIME_TOLERANCE:
            continue
        t_on = max(phase.t_on - elapsed_s, 0.0)
        if until_s is not None and t_on > until_s + TIME_TOLERANCE:
            continue
        # Rounded to 1e-9 s so that times on the grid stay on it after the subtraction.
        phases.append(ContactPhase(surface=phase.surface, t_on=round(t_on, 9),
                                   t_off=round(phase.t_off - elapsed_s, 9)))
    if not phases:
        raise ContactError(f'the sequence is over: {elapsed_s:.3f} s after its start, its '
                           f'{sequence.duration:.3f} s have elapsed')
    return ContactSequence(phases=tuple(phases), goal=sequence.goal, name=sequence.name)
