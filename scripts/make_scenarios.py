#!/usr/bin/env python3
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
Generate the scenario files ``config/scenarios/*.yaml`` (provenance of the data).

Run ``python scripts/make_scenarios.py`` from anywhere; it rewrites the files
deterministically. The YAML files are the data: this script only documents how they were
laid out (seed sections 3.1 to 3.6, Table 1 parameters).
"""

import math
from pathlib import Path
import sys
from typing import List, Sequence, Tuple

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from giwc_planner.formats.scenarios import dump_scenario, Scenario  # noqa: E402
from giwc_planner.geometry.contact import (FOOT_LENGTH, FOOT_MU, FOOT_WIDTH,  # noqa: E402
                                           make_surface)
from giwc_planner.geometry.schedule import ContactPhase, ContactSequence  # noqa: E402
from giwc_planner.online.walks import (compute_footstep_times, DS_TIME,  # noqa: E402
                                       FOOT_OFFSET, SS_TIME, STEP_LENGTH)

OUTPUT_DIR = REPO / 'config' / 'scenarios'

FOOT = (FOOT_LENGTH, FOOT_WIDTH)
HAND = (0.18, 0.18)
MU = FOOT_MU

Footstep = Tuple[str, Sequence[float], Sequence[float]]


def _phase(name: str, center: Sequence[float], rpy_deg: Sequence[float], t_on: float,
           t_off: float, size: Tuple[float, float] = FOOT, mu: float = MU) -> ContactPhase:
    """Build one contact phase; angles in degrees, sizes [m], times [s]."""
    surface = make_surface([round(c, 4) + 0.0 for c in center],
                           [math.radians(a) for a in rpy_deg], length=size[0],
                           width=size[1], mu=mu, name=name)
    return ContactPhase(surface=surface, t_on=round(t_on, 6), t_off=round(t_off, 6))


def make_walk(footsteps: List[Footstep], ss_time: float = SS_TIME, ds_time: float = DS_TIME,
              extra_end: float = 0.0, mu: float = MU) -> List[ContactPhase]:
    """
    Time a walk (:func:`giwc_planner.online.walks.compute_footstep_times`).

    ``footsteps[0]`` and ``footsteps[1]`` are the initial right and left feet; each next
    footstep moves the foot that did not move last (right first).
    """
    times = compute_footstep_times(len(footsteps) - 2, ss_time, ds_time, extra_end)
    return [_phase(name, center, rpy, t_on, t_off, mu=mu)
            for (name, center, rpy), (t_on, t_off) in zip(footsteps, times)]


def straight_footsteps(ys: Sequence[float], z_of_y=None, pitch_of_y=None,
                       roll: float = 0.0) -> List[Footstep]:
    """Return footsteps along +y: initial pair at y = 0, then right/left alternating."""
    z_of_y = z_of_y or (lambda y: 0.0)
    pitch_of_y = pitch_of_y or (lambda y: 0.0)
    steps: List[Footstep] = []
    feet = [('right', FOOT_OFFSET, -roll), ('left', -FOOT_OFFSET, roll)]
    counters = {'right': 0, 'left': 0}
    sequence = [0.0, 0.0] + list(ys)
    for index, y in enumerate(sequence):
        side, x, side_roll = feet[index % 2]
        steps.append((f'{side}_{counters[side]}', (x, y, z_of_y(y)),
                      (side_roll, pitch_of_y(y), 90.0)))
        counters[side] += 1
    return steps


STRAIGHT_YS = [0.3, 0.6, 0.9, 1.2, 1.5, 1.7, 1.7]


def flat_straight() -> Scenario:
    """Seed 3.1: straight flat walk from [0, 0, 0.7] to [0, 1.7, 0.7]."""
    phases = make_walk(straight_footsteps(STRAIGHT_YS))
    return _scenario(
        'flat_straight',
        'Straight walk on flat ground along +y (seed section 3.1): 0.3 m steps, the last two '
        'steps shortened to 0.2 m so both feet end side by side at y = 1.7 m; single '
        'support 0.7 s, double support 0.3 s (Table 1), starting and ending in double '
        'support.', phases, [0.0, 0.0, 0.7], [0.0, 1.7, 0.7])


def flat_sinusoidal() -> Scenario:
    """Seed 3.1: flat walk whose footsteps follow a sinusoid around two obstacles."""
    amplitude, period = 0.25, 2.4
    ys = [0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4, 2.4]
    steps: List[Footstep] = []
    counters = {'right': 0, 'left': 0}
    for index, y in enumerate([0.0, 0.0] + ys):
        side = 'right' if index % 2 == 0 else 'left'
        slope = amplitude * 2.0 * math.pi / period * math.cos(2.0 * math.pi * y / period)
        norm = math.hypot(1.0, slope)
        sign = 1.0 if side == 'right' else -1.0
        x_path = amplitude * math.sin(2.0 * math.pi * y / period)
        center = (x_path + sign * FOOT_OFFSET / norm, y - sign * FOOT_OFFSET * slope / norm,
                  0.0)
        yaw = round(math.degrees(math.atan2(1.0, slope)), 2)
        steps.append((f'{side}_{counters[side]}', center, (0.0, 0.0, yaw)))
        counters[side] += 1
    return _scenario(
        'flat_sinusoidal',
        'Flat walk whose footsteps follow the sinusoid x = 0.25 sin(2 pi y / 2.4) in the x-y '
        'plane, going around two obstacles imagined at (-0.3, 0.6) and (0.3, 1.8) that make '
        'the straight walk impossible (seed section 3.1). Feet are yawed along the path '
        'tangent, 0.12 m either side of it; 0.3 m steps along y; Table 1 timing.',
        phases=make_walk(steps), start=[0.0, 0.0, 0.7], goal=[0.0, 2.4, 0.7])


def oblique() -> Scenario:
    """Seed 3.2: the straight walk on surfaces rolled 20 deg towards the walking line."""
    phases = make_walk(straight_footsteps(STRAIGHT_YS, roll=20.0), ss_time=1.4, ds_time=0.6,
                       extra_end=2.0)
    return _scenario(
        'oblique',
        'Straight walk of section 3.1 on oblique surfaces (seed section 3.2): same footstep '
        'positions, each foot rolled 20 deg about the walking direction so the normals lean '
        'towards the walking line (a V-shaped valley). Single support 1.4 s, double '
        'support 0.6 s, and 2 s extra at the end to stop.',
        phases, [0.0, 0.0, 0.7], [0.0, 1.7, 0.7])


SINE_AMPLITUDE = 0.4
SINE_PERIOD = 3.6
SINE_MU = 0.75


def _ground_z(y: float) -> float:
    return SINE_AMPLITUDE * math.cos(2.0 * math.pi * y / SINE_PERIOD) - SINE_AMPLITUDE


def _ground_pitch_deg(y: float) -> float:
    slope = -SINE_AMPLITUDE * 2.0 * math.pi / SINE_PERIOD * math.sin(
        2.0 * math.pi * y / SINE_PERIOD)
    return round(-math.degrees(math.atan(slope)), 2)


def sinusoidal_ground() -> Scenario:
    """Seed 3.3: straight walk on the ground z = 0.4 cos(2 pi y / 3.6) - 0.4."""
    steps = straight_footsteps(STRAIGHT_YS, z_of_y=_ground_z, pitch_of_y=_ground_pitch_deg)
    phases = make_walk(steps, mu=SINE_MU)
    z_goal = round(_ground_z(1.7), 4) + 0.65
    return _scenario(
        'sinusoidal_ground',
        'Straight walk of section 3.1 on the sinusoidal ground z = 0.4 cos(2 pi y / 3.6) - '
        '0.4 (seed section 3.3, eq. 13): each foot lies on the plane tangent to the wave at '
        'its center. mu is raised from 0.65 to 0.75 because the slope reaches atan(0.698) = '
        '34.9 deg near y = 0.9 m, steeper than atan(0.65) = 33.0 deg, so a foot standing '
        'there could not hold the robot at rest with mu = 0.65; every 0.3 m footstep grid '
        'puts a foot in that region.', phases, [0.0, 0.0, 0.7],
        [0.0, 1.7, round(z_goal, 4)])


def _stairs(name: str, step_time: float) -> Scenario:
    ys = [0.3, 0.6, 0.9, 1.2, 1.5, 1.8, 1.8]
    steps = straight_footsteps(ys, z_of_y=lambda y: round(y / STEP_LENGTH) * 0.1)
    ss_time, ds_time = 0.7 * step_time, 0.3 * step_time
    phases = make_walk(steps, ss_time=ss_time, ds_time=ds_time)
    return _scenario(
        name,
        f'Walk up stairs with a 0.3 m run and 0.1 m rise, one tread per footstep, from [0, 0, '
        f'0.7] to [0, 1.7, 1.3] (seed section 3.4), {step_time:g} s per step (single '
        f'support {ss_time:g} s, double support {ds_time:g} s). Tread i is centered at y = '
        f'0.3 i m, z = 0.1 i m; both feet end on tread 6.',
        phases, [0.0, 0.0, 0.7], [0.0, 1.7, 1.3])


def stairs() -> Scenario:
    """Seed 3.4: stairs at 1 s per step."""
    return _stairs('stairs', 1.0)


def stairs_slow() -> Scenario:
    """Seed 3.4: stairs at 2 s per step."""
    return _stairs('stairs_slow', 2.0)


def _wall_climb(name: str, inclination_deg: float, foot_x: float, description: str,
                mu: float = MU) -> Scenario:
    """Climb between two facing walls: 4 contacts, 8 moves, one contact at a time."""
    rise, shift = 0.2, 0.1
    cot = 1.0 / math.tan(math.radians(inclination_deg))

    def on_wall(side: str, y: float, z: float) -> Tuple[Sequence[float], Sequence[float]]:
        sign = 1.0 if side == 'right' else -1.0
        x = sign * (foot_x + z * cot)
        return (x, y, z), (0.0, -sign * inclination_deg, 0.0)

    # Feet staggered by half a rise so the lowest contact (height band) rises by 0.1 m at a
    # time instead of 0.2 m.
    limbs = {'right_foot': ('right', -0.1, 0.2, FOOT), 'left_foot': ('left', 0.0, 0.3, FOOT),
             'right_hand': ('right', 0.1, 1.0, HAND), 'left_hand': ('left', 0.2, 1.0, HAND)}
    order = ['right_foot', 'left_hand', 'left_foot', 'right_hand'] * 2
    period = SS_TIME + DS_TIME
    horizon = DS_TIME + len(order) * period
    current = {limb: (0, limbs[limb][1], limbs[limb][2], 0.0) for limb in limbs}
    phases = []
    for move, limb in enumerate(order):
        count, y, z, t_on = current[limb]
        side, _, _, size = limbs[limb]
        lift = DS_TIME + move * period
        center, rpy = on_wall(side, y, z)
        phases.append(_phase(f'{limb}_{count}', center, rpy, t_on, lift, size, mu))
        current[limb] = (count + 1, y + shift, z + rise, lift + SS_TIME)
    for limb, (count, y, z, t_on) in current.items():
        side, _, _, size = limbs[limb]
        center, rpy = on_wall(side, y, z)
        phases.append(_phase(f'{limb}_{count}', center, rpy, t_on, horizon, size, mu))
    phases.sort(key=lambda phase: (phase.t_on, phase.surface.name))
    z_start = 0.2 + 0.65
    z_goal = 0.2 + 2 * rise + 0.65
    return _scenario(name, description, phases, [0.0, 0.05, round(z_start, 4)],
                     [0.0, 0.05 + 2 * shift, round(z_goal, 4)],
                     planner={'height_bounds': [0.6, 0.7]})


def wall_climb() -> Scenario:
    """Seed 3.5: climbing between two walls inclined 60 deg."""
    return _wall_climb(
        'wall_climb', 60.0, 0.1,
        'Climbing between two facing walls inclined 60 deg to the horizontal, as in the seed '
        '(section 3.5): the walls open upwards (x = +-(0.1 + z / tan 60) m) so the normals '
        'point inwards and up. Both feet and both hands start on the walls; one contact at '
        'a time is released (0.7 s) and re-placed 0.2 m higher and 0.1 m further along y '
        '(0.3 s of full support), in the order right foot, left hand, left foot, right hand, '
        'twice. The feet start staggered by 0.1 m in height so the lowest contact rises by '
        '0.1 m at a time. Height bounds [z_floor + 0.6, z_floor + 0.7] as in the seed.')


def wall_climb_vertical() -> Scenario:
    """Seed 3.5 with truly vertical walls."""
    return _wall_climb(
        'wall_climb_vertical', 90.0, 0.3,
        'Wall climbing of section 3.5 with truly vertical walls at x = +-0.3 m (the seed '
        'could not use vertical surfaces). The normals are horizontal, so the robot holds '
        'itself by pushing outwards on both walls and friction carries the weight: with '
        'contacts facing each other on the two walls the normal forces cancel and can grow '
        'until friction bears the weight, so every stance is statically feasible with '
        'mu = 0.65 (in this model for any mu > 0, since contact forces are unbounded; a '
        'real robot is limited by how hard it can squeeze). Same moves and height bounds '
        'as wall_climb.')


def box() -> Scenario:
    """Seed 3.6: stepping onto a 0.55 m box with a hand on it."""
    height, front, depth = 0.55, FOOT_OFFSET + 0.1, 0.6
    foot_y = 0.4
    phases = [
        _phase('right_0', (FOOT_OFFSET, 0.0, 0.0), (0, 0, 90), 0.0, 1.3),
        _phase('left_0', (-FOOT_OFFSET, 0.0, 0.0), (0, 0, 90), 0.0, 2.3),
        _phase('hand', (0.0, 0.65, height), (0, 0, 90), 1.0, 4.0, HAND),
        _phase('right_1', (FOOT_OFFSET, foot_y, height), (0, 0, 90), 2.0, 4.0),
        _phase('left_1', (-FOOT_OFFSET, foot_y, height), (0, 0, 90), 3.0, 4.0),
    ]
    return _scenario(
        'box',
        f'Getting onto a box (seed section 3.6): a {height} m high box whose front face is '
        f'0.1 m ahead of the toes (y = {front:g} m, {depth} m deep). The robot leans forward '
        'and puts a hand on the box top at t = 1 s, steps onto the box with the right foot '
        '(1.3 s to 2 s) then the left (2.3 s to 3 s), and stands above its feet on the box '
        'with the hand still in front of them, which helps to decelerate.',
        phases, [0.0, 0.0, 0.7], [0.0, foot_y, height + 0.65])


def chimney() -> Scenario:
    """Not in the seed: a flat walk through a narrow corridor, hands pressing both walls."""
    wall_x, hand_z = 0.45, 1.0
    phases = make_walk(straight_footsteps(STRAIGHT_YS))
    phases += [
        _phase('left_hand', (-wall_x, 0.6, hand_z), (0, 90, 0), 1.0, 4.0, HAND, 0.8),
        _phase('right_hand', (wall_x, 0.7, hand_z), (0, -90, 0), 1.3, 3.7, HAND, 0.8),
    ]
    return _scenario(
        'chimney',
        'Walking through a narrow corridor (not in the seed): the flat walk of '
        f'flat_straight between two vertical walls at x = +-{wall_x} m. The left hand presses '
        'the left wall from 1.0 s to 4.0 s and the right hand the right wall from 1.3 s to '
        '3.7 s, so the sequence mixes pointed stances (feet, feet and one hand) with '
        'force-closure ones (both hands squeezing the walls: any wrench can be resisted, '
        'the GIWC is all of R^6).', phases, [0.0, 0.0, 0.7], [0.0, 1.7, 0.7])


def _scenario(name: str, description: str, phases: List[ContactPhase],
              start: Sequence[float], goal: Sequence[float], planner: dict = None) -> Scenario:
    sequence = ContactSequence(phases=tuple(phases), goal=[round(v, 4) for v in goal],
                               start=[round(v, 4) for v in start], name=name)
    overrides = {'dt': 0.1, 'height_bounds': [0.4, 0.7]}
    overrides.update(planner or {})
    return Scenario(name=name, description=description, sequence=sequence,
                    planner_overrides=overrides)


SCENARIOS = [flat_straight, flat_sinusoidal, oblique, sinusoidal_ground, stairs, stairs_slow,
             wall_climb, wall_climb_vertical, box, chimney]


def main() -> int:
    """Write every scenario file and print its path."""
    OUTPUT_DIR.mkdir(parents=True, exist_ok=True)
    for build in SCENARIOS:
        scenario = build()
        path = OUTPUT_DIR / f'{scenario.name}.yaml'
        dump_scenario(scenario, str(path), decimals=4)
        print(path)
    return 0


if __name__ == '__main__':
    sys.exit(main())
