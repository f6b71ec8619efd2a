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
Long walks, generated reproducibly, for the re-planning benchmarks and the simulation.

A walk of ``n`` footsteps starts in double support with the feet side by side at ``y = 0``
(right foot at ``x = +0.12`` m, left at ``-0.12`` m, toes along +y), moves the right foot
first and then alternates, 0.3 m per footstep along +y; the last footstep puts the feet
side by side again. Timing is the seed's (Table 1): double support 0.3 s, single support
0.7 s, so the horizon is ``T = 0.3 + n`` s (``10 n + 3`` steps at ``dt = 0.1`` s). Terrain:

- ``flat``: every foot on the ground ``z = 0``;
- ``rough``: every footstep after the initial pair on a stepping stone of random height
  (uniform in +-:data:`ROUGH_HEIGHT` m), roll and pitch (uniform in +-:data:`ROUGH_TILT_DEG`)
  and yaw (+-:data:`ROUGH_YAW_DEG` about the walking direction), from ``numpy``'s
  ``default_rng(seed)``: the same arguments give the same walk on every machine.

The CoM starts above the initial feet and ends above the final ones, :data:`COM_HEIGHT` m
above the lower foot (inside the default height band [0.4, 0.7] m, unlike the seed's 0.7 m
at its top, so that a measured CoM a little above the plan stays in the band).
``scripts/make_walks.py`` writes them as scenario files on request.
"""

import math
from typing import List, Tuple

import numpy as np

from ..formats.scenarios import Scenario
from ..geometry.contact import FOOT_LENGTH, FOOT_MU, FOOT_WIDTH, make_surface
from ..geometry.schedule import ContactPhase, ContactSequence

#: Seed Table 1: single and double support [s], step length [m] (foot size and mu:
#: :data:`giwc_planner.geometry.contact.FOOT_LENGTH` and its neighbours).
SS_TIME = 0.7
DS_TIME = 0.3
STEP_LENGTH = 0.3
#: Lateral offset of each foot from the walking line [m].
FOOT_OFFSET = 0.12
#: CoM height above the lower foot of the initial and final stances [m].
COM_HEIGHT = 0.6
#: Rough terrain: largest stone height [m], tilt (roll and pitch) [deg] and yaw [deg].
ROUGH_HEIGHT = 0.04
ROUGH_TILT_DEG = 8.0
ROUGH_YAW_DEG = 5.0
#: Terrains of :func:`make_walk`.
TERRAINS = ('flat', 'rough')
#: Footstep counts of the benchmark's walks.
BENCHMARK_FOOTSTEPS = (6, 24, 96)


def walk_name(terrain: str, num_footsteps: int, seed: int = 0) -> str:
    """Return the name of a generated walk: ``walk_<terrain>_<n>`` (``_s<seed>`` if not 0)."""
    return f'walk_{terrain}_{num_footsteps}' + (f'_s{seed}' if seed else '')


def parse_walk_name(name: str) -> Tuple[str, int, int]:
    """
    Return ``(terrain, footsteps, seed)`` of a walk name, or raise ValueError.

    Parameters
    ----------
    name : str
        For example ``walk_rough_24`` or ``walk_flat_6_s3``.

    """
    parts = name.split('_')
    if len(parts) not in (3, 4) or parts[0] != 'walk' or parts[1] not in TERRAINS:
        raise ValueError(f'{name!r} is not a walk name (walk_<flat|rough>_<n>[_s<seed>])')
    try:
        count = int(parts[2])
        seed = int(parts[3][1:]) if len(parts) == 4 and parts[3].startswith('s') else 0
    except ValueError as err:
        raise ValueError(f'{name!r}: bad footstep count or seed') from err
    if len(parts) == 4 and not parts[3].startswith('s'):
        raise ValueError(f'{name!r}: the seed suffix is _s<seed>')
    return parts[1], count, seed


def compute_footstep_times(num_footsteps: int, ss_time: float = SS_TIME,
                           ds_time: float = DS_TIME, extra_end: float = 0.0
                           ) -> List[Tuple[float, float]]:
    """
    Return ``(t_on, t_off)`` [s] of the feet of a walk, rounded to 1e-6 s.

    Feet 0 and 1 are the initial right and left feet; foot ``j + 1`` (``j >= 1``) is
    footstep ``j``, which moves the foot that did not move last (right first). Footstep
    ``j`` lifts its foot at ``ds + (j - 1) P`` and lands at ``j P`` with ``P = ss + ds``;
    the horizon is ``T = ds + n P + extra_end`` (seed: ``T = t_stance n_stance / 2 +
    ds_time``), when the last two feet lift.

    Parameters
    ----------
    num_footsteps : int
        Footsteps ``n`` after the initial double support (``n + 2`` feet).
    ss_time, ds_time : float
        Single and double support [s].
    extra_end : float
        Final double support beyond ``ds_time`` [s].

    Returns
    -------
    list of tuple
        ``n + 2`` pairs, foot by foot.

    """
    period = ss_time + ds_time
    horizon = ds_time + num_footsteps * period + extra_end

    def lift(step: int) -> float:
        """Return when footstep ``step`` (1-based) lifts its foot [s]."""
        return ds_time + (step - 1) * period if step <= num_footsteps else horizon

    times = []
    for index in range(num_footsteps + 2):
        step = max(index - 1, 0)
        t_on = 0.0 if index < 2 else step * period
        t_off = lift(step + 2) if index >= 2 else lift(index + 1)
        times.append((round(t_on, 6), round(t_off, 6)))
    return times


def make_walk(num_footsteps: int, terrain: str = 'flat', seed: int = 0) -> Scenario:
    """
    Generate a straight walk of ``num_footsteps`` footsteps (see the module docstring).

    Parameters
    ----------
    num_footsteps : int
        Footsteps after the initial double support, >= 2.
    terrain : str
        ``'flat'`` or ``'rough'``.
    seed : int
        Seed of the rough terrain's random stones (unused on flat ground).

    Returns
    -------
    Scenario
        Named :func:`walk_name`, with ``dt = 0.1`` s and height bounds [0.4, 0.7] m.

    Raises
    ------
    ValueError
        For fewer than 2 footsteps or an unknown terrain.

    """
    if not isinstance(num_footsteps, int) or num_footsteps < 2:
        raise ValueError(f'a walk needs at least 2 footsteps, got {num_footsteps!r}')
    if terrain not in TERRAINS:
        raise ValueError(f'terrain must be one of {TERRAINS}, got {terrain!r}')
    rng = np.random.default_rng(seed)
    ys = [STEP_LENGTH * i for i in range(num_footsteps)] + [STEP_LENGTH * (num_footsteps - 1)]
    ys[0] = 0.0
    feet: List[Tuple[str, Tuple[float, float, float], Tuple[float, float, float]]] = []
    counters = {'right': 0, 'left': 0}
    for index, y in enumerate([0.0] + ys):
        side = 'right' if index % 2 == 0 else 'left'
        x = FOOT_OFFSET if side == 'right' else -FOOT_OFFSET
        z, roll, pitch, yaw = 0.0, 0.0, 0.0, 90.0
        if terrain == 'rough' and index >= 2:
            z = float(rng.uniform(-ROUGH_HEIGHT, ROUGH_HEIGHT))
            roll, pitch = (float(a) for a in rng.uniform(-ROUGH_TILT_DEG, ROUGH_TILT_DEG, 2))
            yaw = 90.0 + float(rng.uniform(-ROUGH_YAW_DEG, ROUGH_YAW_DEG))
        feet.append((f'{side}_{counters[side]}', (x, y, round(z, 4)),
                     (round(roll, 2), round(pitch, 2), round(yaw, 2))))
        counters[side] += 1
    phases = []
    for (name, center, rpy_deg), (t_on, t_off) in zip(
            feet, compute_footstep_times(num_footsteps)):
        surface = make_surface(center, [math.radians(a) for a in rpy_deg],
                               length=FOOT_LENGTH, width=FOOT_WIDTH, mu=FOOT_MU, name=name)
        phases.append(ContactPhase(surface=surface, t_on=t_on, t_off=t_off))

    def above(pair) -> List[float]:
        centers = np.array([feet[i][1] for i in pair])
        return [round(float(centers[:, 0].mean()), 4), round(float(centers[:, 1].mean()), 4),
                round(float(centers[:, 2].min()) + COM_HEIGHT, 4)]

    sequence = ContactSequence(phases=tuple(phases), goal=above((-2, -1)), start=above((0, 1)),
                               name=walk_name(terrain, num_footsteps, seed))
    description = (
        f'{num_footsteps}-footstep straight walk on {terrain} ground along +y, 0.3 m '
        'footsteps, seed Table 1 timing (double support 0.3 s, single support 0.7 s), '
        'generated by giwc_planner.online.walks.make_walk'
        + (f' (stones: height +-{ROUGH_HEIGHT} m, tilt +-{ROUGH_TILT_DEG} deg, yaw '
           f'+-{ROUGH_YAW_DEG} deg, seed {seed})' if terrain == 'rough' else '') + '.')
    return Scenario(name=sequence.name, description=description, sequence=sequence,
                    planner_overrides={'dt': 0.1, 'height_bounds': [0.4, 0.7]})


def make_benchmark_walks(seed: int = 0) -> List[Scenario]:
    """Return the flat and rough walks of :data:`BENCHMARK_FOOTSTEPS` footsteps."""
    return [make_walk(count, terrain, seed) for terrain in TERRAINS
            for count in BENCHMARK_FOOTSTEPS]
