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
Figures of a planned CoM trajectory (seed section 3).

Two figures per plan:

- :func:`plot_trajectory_3d`: the contact rectangles (translucent, with their outward
  normals), the CoM samples coloured by support type (single, double or multi-contact), the
  path, its start and its goal, with equal axis scaling so tilted and vertical walls keep
  their true shape;
- :func:`plot_profiles`: CoM position, velocity and acceleration against time over shaded
  support intervals, plus the per-step GIWC margin.

Only the object-oriented API is used (:class:`matplotlib.figure.Figure` drawn by
:class:`matplotlib.backends.backend_agg.FigureCanvasAgg`): importing this module neither
selects a backend nor touches :mod:`matplotlib.pyplot` state.
"""

import os
from typing import Dict, List, Optional, Sequence, Tuple

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
import numpy as np

from ..geometry.contact import ContactSurface
from ..geometry.schedule import ContactSequence
from ..plan import Plan

#: Resolution of the saved PNG files [dots per inch].
DPI = 120
#: Length of the drawn contact normals [m].
NORMAL_LENGTH = 0.12
#: Padding around the 3D scene [m].
SCENE_PADDING = 0.08
#: Support types: (label, sample colour, background shading colour).
SUPPORT_STYLES: Dict[str, Tuple[str, str, str]] = {
    'flight': ('flight (0 contacts)', '#7f7f7f', '#e6e6e6'),
    'single': ('single support (1 contact)', '#e6550d', '#fdd9b5'),
    'double': ('double support (2 contacts)', '#3182bd', '#d3e4f3'),
    'multi': ('multi-contact (3+ contacts)', '#756bb1', '#e2dcef'),
}
#: Contact surface styles: (face colour, edge colour).
SURFACE_STYLES: Dict[str, Tuple[str, str]] = {
    'foot': ('#9ecae1', '#2b5d84'),
    'hand': ('#fdae6b', '#a34a06'),
}
#: Line colours of the x, y and z components.
AXIS_COLOURS = ('#c0392b', '#27ae60', '#34495e')


def classify_support(num_contacts: int) -> str:
    """
    Return the support type of a step with ``num_contacts`` active contacts.

    Parameters
    ----------
    num_contacts : int
        Number of active contacts.

    Returns
    -------
    str
        ``'flight'``, ``'single'``, ``'double'`` or ``'multi'``.

    """
    if num_contacts <= 0:
        return 'flight'
    if num_contacts == 1:
        return 'single'
    if num_contacts == 2:
        return 'double'
    return 'multi'


def classify_surface(surface: ContactSurface) -> str:
    """
    Return ``'hand'`` or ``'foot'`` for a contact surface.

    The name decides when it mentions a hand (``'hand'``, ``'palm'``, ``'grip'``); otherwise
    surfaces are feet.

    Parameters
    ----------
    surface : ContactSurface
        The surface.

    Returns
    -------
    str
        ``'hand'`` or ``'foot'``.

    """
    name = surface.name.lower()
    if any(word in name for word in ('hand', 'palm', 'grip')):
        return 'hand'
    return 'foot'


def _support_runs(times: np.ndarray, num_contacts: np.ndarray) -> List[Tuple[float, float, str]]:
    """
    Return the maximal runs of steps of one support type as ``(t_start, t_end, kind)``.

    Step ``k`` covers ``[t_k, t_{k+1})``; the last step covers a zero-length interval, so
    it only extends the run before it.
    """
    kinds = [classify_support(int(n)) for n in num_contacts]
    runs = []
    start = 0
    for k in range(1, len(kinds) + 1):
        if k == len(kinds) or kinds[k] != kinds[start]:
            t_end = times[min(k, len(times) - 1)]
            runs.append((float(times[start]), float(t_end), kinds[start]))
            start = k
    return [run for run in runs if run[1] > run[0]] or runs[:1]


def _set_equal_3d(ax, points: np.ndarray):
    """Give the 3D axes ``ax`` equal scaling along x, y and z around ``points`` (M, 3)."""
    low = np.min(points, axis=0) - SCENE_PADDING
    high = np.max(points, axis=0) + SCENE_PADDING
    ranges = high - low
    # Keep very flat scenes readable: no axis thinner than a fifth of the largest.
    minimum = 0.2 * float(np.max(ranges))
    grow = np.maximum(minimum - ranges, 0.0)
    low, high = low - 0.5 * grow, high + 0.5 * grow
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(tuple(high - low), zoom=1.12)


def _view_azimuth(start: np.ndarray, goal: np.ndarray) -> float:
    """
    Return a view azimuth [deg] that shows the horizontal travel from left to right.

    The camera looks across the travel direction, slightly from behind; with little
    horizontal travel (climbing) the matplotlib-like default is kept.
    """
    travel = np.asarray(goal, dtype=float)[:2] - np.asarray(start, dtype=float)[:2]
    if np.linalg.norm(travel) < 0.3:
        return -58.0
    return float(np.degrees(np.arctan2(travel[1], travel[0]))) - 120.0


def _new_figure(size: Tuple[float, float]) -> Figure:
    """Return a figure attached to an Agg canvas, independent of pyplot."""
    figure = Figure(figsize=size, layout='constrained')
    FigureCanvasAgg(figure)
    return figure


def plot_trajectory_3d(plan: Plan, sequence: ContactSequence, title: str = '') -> Figure:
    """
    Draw the CoM trajectory over the contact surfaces in 3D.

    Parameters
    ----------
    plan : Plan
        The planned trajectory.
    sequence : ContactSequence
        The contact sequence it was planned for.
    title : str
        Figure title; empty for none.

    Returns
    -------
    Figure
        One 3D axes; draw it with its Agg canvas or :func:`save_plan_figures`.

    """
    figure = _new_figure((9.0, 6.5))
    ax = figure.add_subplot(projection='3d')
    positions = np.asarray(plan.positions, dtype=float).reshape(-1, 3)
    num_contacts = np.asarray(plan.num_contacts, dtype=int).reshape(-1)
    goal = np.asarray(sequence.goal, dtype=float)
    handles = []

    # Contact surfaces, each drawn once even if it appears in several phases.
    points = [positions, goal[None, :]]
    drawn = set()
    kinds_drawn = []
    for phase in sequence.phases:
        surface = phase.surface
        vertices = surface.vertices_in_world()
        key = (surface.name, tuple(np.round(vertices.reshape(-1), 6)))
        if key in drawn:
            continue
        drawn.add(key)
        kind = classify_surface(surface)
        face, edge = SURFACE_STYLES[kind]
        ax.add_collection3d(Poly3DCollection(
            [vertices], facecolors=face, edgecolors=edge, linewidths=1.0, alpha=0.45))
        tip = surface.center + NORMAL_LENGTH * surface.normal
        ax.quiver(*surface.center, *surface.normal, length=NORMAL_LENGTH, color=edge,
                  linewidth=1.2, arrow_length_ratio=0.35)
        points.extend([vertices, tip[None, :]])
        if kind not in kinds_drawn:
            kinds_drawn.append(kind)
    for kind in ('foot', 'hand'):
        if kind in kinds_drawn:
            face, edge = SURFACE_STYLES[kind]
            handles.append(Patch(facecolor=face, edgecolor=edge, alpha=0.6,
                                 label=f'{kind} contact (arrow: normal)'))

    # CoM path and samples.
    ax.plot(*positions.T, color='0.35', linewidth=1.0, zorder=3)
    handles.append(Line2D([], [], color='0.35', linewidth=1.0, label='CoM path'))
    kinds = np.array([classify_support(int(n)) for n in num_contacts])
    for kind, (label, colour, _) in SUPPORT_STYLES.items():
        mask = kinds == kind
        if not np.any(mask):
            continue
        ax.scatter(*positions[mask].T, color=colour, s=12, depthshade=False, zorder=4)
        handles.append(Line2D([], [], linestyle='', marker='o', color=colour, markersize=5,
                              label=label))
    ax.scatter(*positions[0], marker='s', s=60, color='black', depthshade=False, zorder=5)
    ax.scatter(*goal, marker='*', s=180, color='gold', edgecolors='black', linewidths=0.8,
               depthshade=False, zorder=5)
    handles.append(Line2D([], [], linestyle='', marker='s', color='black', markersize=7,
                          label='start'))
    handles.append(Line2D([], [], linestyle='', marker='*', color='gold',
                          markeredgecolor='black', markersize=12, label='goal'))

    _set_equal_3d(ax, np.vstack(points))
    ax.view_init(elev=22.0, azim=_view_azimuth(positions[0], goal))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(nbins=5, steps=[1, 2, 2.5, 5, 10]))
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.set_zlabel('z [m]')
    figure.legend(handles=handles, loc='outside right upper', fontsize=8, frameon=False)
    if title:
        figure.suptitle(title)
    return figure


def _shade_supports(ax, runs: Sequence[Tuple[float, float, str]], changes: np.ndarray):
    """Shade the support intervals ``runs`` and mark the stance ``changes`` [s] on ``ax``."""
    for t_start, t_end, kind in runs:
        ax.axvspan(t_start, t_end, color=SUPPORT_STYLES[kind][2], linewidth=0, zorder=0)
    for t_change in changes:
        ax.axvline(t_change, color='0.55', linewidth=0.6, linestyle=':', zorder=0.5)


def plot_profiles(plan: Plan, title: str = '') -> Figure:
    """
    Draw CoM position, velocity, acceleration and GIWC margin against time.

    Parameters
    ----------
    plan : Plan
        The planned trajectory.
    title : str
        Figure title; empty for none.

    Returns
    -------
    Figure
        Four axes sharing the time axis: position, velocity, acceleration (x, y and z each)
        and the per-step GIWC margin (infinite margins, unconstrained stances, are masked).

    """
    figure = _new_figure((9.0, 8.5))
    axes = figure.subplots(4, 1, sharex=True, gridspec_kw={'height_ratios': [3, 3, 3, 1.6]})
    times = np.asarray(plan.times, dtype=float).reshape(-1)
    num_contacts = np.asarray(plan.num_contacts, dtype=int).reshape(-1)
    runs = _support_runs(times, num_contacts)
    stances = np.asarray(plan.stance_of_step).reshape(-1)
    changes = times[1:][stances[1:] != stances[:-1]] if len(stances) == len(times) else []
    series = [
        (np.asarray(plan.positions, dtype=float).reshape(-1, 3), 'position [m]', 'p'),
        (np.asarray(plan.velocities, dtype=float).reshape(-1, 3), 'velocity [m/s]', 'v'),
        (np.asarray(plan.accelerations, dtype=float).reshape(-1, 3),
         'acceleration [m/s²]', 'a'),
    ]
    for ax, (values, label, symbol) in zip(axes[:3], series):
        _shade_supports(ax, runs, changes)
        for index, (axis, colour) in enumerate(zip('xyz', AXIS_COLOURS)):
            if symbol == 'a':
                # u_k acts on [t_k, t_{k+1}): a step plot shows it as applied.
                ax.step(times, values[:, index], where='post', color=colour, linewidth=1.3,
                        label=f'{symbol}_{axis}')
            else:
                ax.plot(times, values[:, index], color=colour, linewidth=1.3,
                        label=f'{symbol}_{axis}')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.35)
        ax.legend(loc='upper left', bbox_to_anchor=(1.005, 1.0), fontsize=8, frameon=False)

    ax = axes[3]
    _shade_supports(ax, runs, changes)
    margins = np.asarray(plan.margins, dtype=float).reshape(-1)
    finite = np.isfinite(margins)
    if np.any(finite):
        masked = np.where(finite, margins, np.nan)
        ax.step(times, masked, where='post', color='black', linewidth=1.2, label='margin')
        ax.axhline(0.0, color='#c0392b', linewidth=0.8, linestyle='--')
        if not np.all(finite):
            # Outside the data area, under the support legend.
            hidden = int(np.sum(~finite))
            ax.text(1.012, 0.02, f'{hidden} unconstrained steps\n(inf margin) hidden',
                    transform=ax.transAxes, ha='left', va='bottom', fontsize=7, color='0.3')
    else:
        ax.set_ylim(-1.0, 1.0)
        ax.set_yticks([])
        ax.text(0.5, 0.5, 'no finite GIWC margin (all stances unconstrained: inf)',
                transform=ax.transAxes, ha='center', va='center', fontsize=8, color='0.3',
                bbox={'facecolor': 'white', 'edgecolor': 'none', 'alpha': 0.8})
    ax.set_ylabel('GIWC margin\n[body weight]')
    ax.set_xlabel('time [s]')
    ax.grid(True, alpha=0.35)
    if times[-1] > times[0]:
        ax.set_xlim(times[0], times[-1])

    present = [kind for kind in SUPPORT_STYLES if any(run[2] == kind for run in runs)]
    ax.legend(handles=[Patch(color=SUPPORT_STYLES[kind][2], label=SUPPORT_STYLES[kind][0])
                       for kind in present],
              loc='upper left', bbox_to_anchor=(1.005, 1.0), fontsize=7, frameon=False,
              title='support (dotted: stance change)', title_fontsize=7)
    if title:
        figure.suptitle(title)
    return figure


def save_plan_figures(plan: Plan, sequence: ContactSequence, out_dir: str, name: str,
                      title: Optional[str] = None) -> List[str]:
    """
    Write the 3D trajectory and the profile figures of a plan as PNG files.

    Parameters
    ----------
    plan : Plan
        The planned trajectory.
    sequence : ContactSequence
        The contact sequence it was planned for.
    out_dir : str
        Output directory, created if missing.
    name : str
        File name prefix.
    title : str, optional
        Title of both figures; defaults to ``name``.

    Returns
    -------
    list of str
        Paths of ``<name>_trajectory_3d.png`` and ``<name>_profiles.png``.

    """
    os.makedirs(out_dir, exist_ok=True)
    title = name if title is None else title
    figures = [
        ('trajectory_3d', plot_trajectory_3d(plan, sequence, title=title)),
        ('profiles', plot_profiles(plan, title=title)),
    ]
    paths = []
    for suffix, figure in figures:
        path = os.path.join(out_dir, f'{name}_{suffix}.png')
        figure.savefig(path, dpi=DPI, bbox_inches='tight')
        paths.append(path)
    return paths
