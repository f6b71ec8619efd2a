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
Contact sequences and the stance schedule derived from them.

A :class:`ContactSequence` lists surfaces, each in contact during ``[t_on, t_off)`` seconds
from the start of the plan, plus the goal (and optional start) of the CoM. Sampling it
every ``dt`` seconds gives a :class:`StanceSchedule`: at step ``k`` (time ``k dt``) the
active set is the phases with ``t_on <= k dt < t_off``; the last step ``N`` (time ``T``,
the latest ``t_off``) uses the phases that are still in contact at ``T``. A *stance* is a
maximal run of steps with the same active set.
"""

from dataclasses import dataclass, field, replace
import math
from typing import List, Optional, Sequence, Tuple

import numpy as np

from .contact import ContactSurface, shrink_surface
from ..exceptions import ContactError

#: Two times closer than this [s] are equal (contact switches on the dt grid).
TIME_TOLERANCE = 1e-6


@dataclass(frozen=True, eq=False)
class ContactPhase:
    """
    One surface in contact during ``[t_on, t_off)``.

    Attributes
    ----------
    surface : ContactSurface
        The contact rectangle.
    t_on : float
        Contact start [s] from the plan start.
    t_off : float
        Contact end [s] from the plan start; ``t_off > t_on``.

    """

    surface: ContactSurface
    t_on: float
    t_off: float

    def __post_init__(self):
        """Validate the interval; raise :class:`ContactError` on bad input."""
        name = self.surface.name or 'surface'
        for label in ('t_on', 't_off'):
            value = getattr(self, label)
            if not isinstance(value, (int, float, np.floating)) or not math.isfinite(value):
                raise ContactError(f'{name}: {label} must be a finite number, got {value!r}')
        if self.t_on < 0.0:
            raise ContactError(f'{name}: t_on must be >= 0 s, got {self.t_on}')
        if not self.t_off > self.t_on:
            raise ContactError(
                f'{name}: contact interval [{self.t_on}, {self.t_off}) is empty or reversed')
        object.__setattr__(self, 't_on', float(self.t_on))
        object.__setattr__(self, 't_off', float(self.t_off))


@dataclass(frozen=True, eq=False)
class ContactSequence:
    """
    A contact sequence: what the planner is asked to plan for.

    Attributes
    ----------
    phases : tuple of ContactPhase
        Contacts and their intervals, at least one.
    goal : np.ndarray
        Shape (3,), CoM goal position in the planning frame [m].
    start : np.ndarray or None
        Shape (3,), CoM start position [m]; None lets the planner choose (see
        :func:`giwc_planner.ocp.data.compute_default_start`).
    name : str
        Optional label, for logs and recordings.

    """

    phases: Tuple[ContactPhase, ...]
    goal: np.ndarray
    start: Optional[np.ndarray] = None
    name: str = ''

    def __post_init__(self):
        """Validate; raise :class:`ContactError` on bad input."""
        phases = tuple(self.phases)
        if not phases:
            raise ContactError('contact sequence has no contact')
        for phase in phases:
            if not isinstance(phase, ContactPhase):
                raise ContactError(f'contact sequence entries must be ContactPhase, got {phase!r}')
        object.__setattr__(self, 'phases', phases)
        for label in ('goal', 'start'):
            value = getattr(self, label)
            if value is None and label == 'start':
                continue
            array = np.array(value, dtype=float).reshape(-1)
            if array.shape != (3,) or not np.all(np.isfinite(array)):
                raise ContactError(f'{label} must be 3 finite numbers [m], got {value!r}')
            array.setflags(write=False)
            object.__setattr__(self, label, array)

    @property
    def duration(self) -> float:
        """Plan duration ``T`` [s]: the latest ``t_off``."""
        return max(phase.t_off for phase in self.phases)

    @property
    def surfaces(self) -> List[ContactSurface]:
        """Return the surfaces, in phase order."""
        return [phase.surface for phase in self.phases]


@dataclass(frozen=True, eq=False)
class StanceSchedule:
    """
    The stance at every time step of a sampled contact sequence.

    Attributes
    ----------
    dt : float
        Time step [s].
    num_steps : int
        Number ``N`` of intervals; states are indexed ``0..N``.
    stances : list of tuple of int
        Active phase indices of each stance, in time order.
    stance_of_step : np.ndarray
        Shape (N + 1,), int, stance index at each step.

    """

    dt: float
    num_steps: int
    stances: List[Tuple[int, ...]]
    stance_of_step: np.ndarray = field(repr=False)

    @property
    def times(self) -> np.ndarray:
        """Shape (N + 1,), time of each step [s]."""
        return self.dt * np.arange(self.num_steps + 1)

    def num_contacts_at_step(self) -> np.ndarray:
        """Shape (N + 1,), number of active contacts at each step."""
        counts = np.array([len(stance) for stance in self.stances])
        return counts[self.stance_of_step]


def _check_on_grid(value: float, dt: float, label: str):
    ratio = value / dt
    if abs(ratio - round(ratio)) * dt > TIME_TOLERANCE:
        raise ContactError(
            f'{label} = {value} s is not a multiple of the time step dt = {dt} s; '
            'contact switches must fall on the time grid')


def compute_stance_schedule(sequence: ContactSequence, dt: float,
                            allow_flight: bool = False,
                            max_steps: Optional[int] = None) -> StanceSchedule:
    """
    Sample a contact sequence every ``dt`` seconds and group steps into stances.

    Parameters
    ----------
    sequence : ContactSequence
        The sequence to sample.
    dt : float
        Time step [s], > 0.
    allow_flight : bool
        Accept steps with no active contact (ballistic phases).
    max_steps : int, optional
        Reject sequences whose horizon exceeds this many steps.

    Returns
    -------
    StanceSchedule
        The schedule.

    Raises
    ------
    ContactError
        If a switch time is off the grid, the horizon is too long, or some step has no
        contact while ``allow_flight`` is False.

    """
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0.0):
        raise ContactError(f'dt must be a finite number > 0 s, got {dt!r}')
    for index, phase in enumerate(sequence.phases):
        name = phase.surface.name or f'phase {index}'
        _check_on_grid(phase.t_on, dt, f'{name}: t_on')
        _check_on_grid(phase.t_off, dt, f'{name}: t_off')
    num_steps = int(round(sequence.duration / dt))
    if max_steps is not None and num_steps > max_steps:
        raise ContactError(
            f'horizon of {num_steps} steps ({sequence.duration} s at dt = {dt} s) exceeds the '
            f'limit of {max_steps} steps')
    on_steps = np.array([round(phase.t_on / dt) for phase in sequence.phases])
    off_steps = np.array([round(phase.t_off / dt) for phase in sequence.phases])
    stances: List[Tuple[int, ...]] = []
    stance_of_step = np.zeros(num_steps + 1, dtype=int)
    for step in range(num_steps + 1):
        if step < num_steps:
            active = np.nonzero((on_steps <= step) & (step < off_steps))[0]
        else:
            active = np.nonzero(off_steps >= num_steps)[0]
        active_set = tuple(int(i) for i in active)
        if not active_set and not allow_flight:
            raise ContactError(
                f'no contact at t = {step * dt:.3f} s (step {step}): flight phases are not '
                'allowed (set allow_flight to plan ballistic phases)')
        if not stances or stances[-1] != active_set:
            stances.append(active_set)
        stance_of_step[step] = len(stances) - 1
    stance_of_step.setflags(write=False)
    return StanceSchedule(dt=float(dt), num_steps=num_steps, stances=stances,
                          stance_of_step=stance_of_step)


def shrink_sequence(sequence: ContactSequence, cop_margin: float,
                    friction_margin: float) -> ContactSequence:
    """Return ``sequence`` with every surface replaced by its :func:`shrink_surface`."""
    if cop_margin == 0.0 and friction_margin == 0.0:
        return sequence
    phases = tuple(replace(phase, surface=shrink_surface(phase.surface, cop_margin,
                                                         friction_margin))
                   for phase in sequence.phases)
    return replace(sequence, phases=phases)


def stance_surfaces(sequence: ContactSequence, stance: Sequence[int]) -> List[ContactSurface]:
    """Return the surfaces of the phases listed in ``stance``."""
    return [sequence.phases[i].surface for i in stance]
