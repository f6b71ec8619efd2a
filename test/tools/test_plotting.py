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

"""Tests of giwc_planner.tools.plotting: the PNG figures of real and degenerate plans."""

import dataclasses
import functools
from pathlib import Path
from typing import List, Tuple

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.contact import ContactSurface
from giwc_planner.geometry.schedule import ContactPhase, ContactSequence
from giwc_planner.plan import Plan
from giwc_planner.planner import Planner
from giwc_planner.settings import DEFAULTS
from giwc_planner.tools import plotting
import matplotlib.image
import matplotlib.pyplot
import numpy as np
import pytest

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'
MIN_PNG_BYTES = 20_000


@functools.lru_cache(maxsize=None)
def plan_scenario(name: str) -> Tuple[Plan, ContactSequence]:
    """Return the plan and contact sequence of a shipped scenario (cached)."""
    scenario = load_scenario(name)
    planner = Planner(DEFAULTS.with_overrides(scenario.planner_overrides))
    return planner.plan(scenario.sequence), scenario.sequence


def make_synthetic(num_steps: int, num_contacts: int, margin: float) -> Tuple[Plan,
                                                                              ContactSequence]:
    """Return a hand-made plan over ``num_steps`` steps and a sequence of one foot."""
    foot = ContactSurface(center=[0.0, 0.0, 0.0], rotation=np.eye(3), length=0.24, width=0.18,
                          mu=0.7, name='left_foot')
    duration = 0.1 * num_steps
    sequence = ContactSequence(phases=(ContactPhase(foot, 0.0, duration),),
                               goal=np.array([0.0, 0.1, 0.7]))
    times = np.linspace(0.0, duration, num_steps + 1)
    positions = np.column_stack([np.zeros_like(times), np.linspace(0.0, 0.1, len(times)),
                                 np.full_like(times, 0.7)])
    plan = Plan(times=times, positions=positions, velocities=np.zeros_like(positions),
                accelerations=np.zeros_like(positions),
                stance_of_step=np.zeros(len(times), dtype=int),
                num_contacts=np.full(len(times), num_contacts, dtype=int),
                margins=np.full(len(times), margin), formulation='face', status='ok',
                return_status='Solve_Succeeded', iterations=0, cone_time_s=0.0,
                build_time_s=0.0, solve_time_s=0.0, max_violation=0.0)
    return plan, sequence


def check_pngs(paths: List[str], out_dir: Path, name: str):
    """Assert that ``paths`` are the two expected, valid, non-trivial PNG files."""
    assert paths == [str(out_dir / f'{name}_trajectory_3d.png'),
                     str(out_dir / f'{name}_profiles.png')]
    for path in paths:
        data = Path(path).read_bytes()
        assert data[:8] == PNG_MAGIC
        assert len(data) > MIN_PNG_BYTES
        image = matplotlib.image.imread(path)
        assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 300
        assert np.ptp(image[..., :3]) > 0.5


@pytest.fixture(autouse=True)
def no_pyplot_figures():
    """Check that no test leaves a pyplot figure behind."""
    assert matplotlib.pyplot.get_fignums() == []
    yield
    assert matplotlib.pyplot.get_fignums() == []


@pytest.mark.parametrize('name', ['flat_straight', 'wall_climb_vertical'])
def test_save_plan_figures_real_plan(tmp_path, name):
    """Write valid PNG figures for a real plan of a shipped scenario."""
    plan, sequence = plan_scenario(name)
    check_pngs(plotting.save_plan_figures(plan, sequence, str(tmp_path), name), tmp_path, name)


@pytest.mark.parametrize('name', ['flat_straight', 'wall_climb_vertical'])
def test_figure_axes(name):
    """Give the 3D figure one 3D axes and the profile figure four time axes."""
    plan, sequence = plan_scenario(name)
    figure = plotting.plot_trajectory_3d(plan, sequence, title=name)
    assert len(figure.axes) == 1
    assert figure.axes[0].name == '3d'
    profiles = plotting.plot_profiles(plan, title=name)
    assert len(profiles.axes) == 4
    assert [ax.get_ylabel() for ax in profiles.axes] == [
        'position [m]', 'velocity [m/s]', 'acceleration [m/s²]', 'GIWC margin\n[body weight]']
    assert profiles.axes[-1].get_xlabel() == 'time [s]'


def test_equal_scaling_vertical_wall():
    """Scale the 3D axes equally so vertical walls keep their shape."""
    plan, sequence = plan_scenario('wall_climb_vertical')
    ax = plotting.plot_trajectory_3d(plan, sequence).axes[0]
    spans = np.array([np.ptp(ax.get_xlim()), np.ptp(ax.get_ylim()), np.ptp(ax.get_zlim())])
    box = np.array(ax.get_box_aspect())
    np.testing.assert_allclose(box / box.max(), spans / spans.max(), rtol=1e-6)


def test_support_legend_real_plan():
    """Label single- and double-support samples in the 3D legend of a walking plan."""
    plan, sequence = plan_scenario('flat_straight')
    figure = plotting.plot_trajectory_3d(plan, sequence)
    labels = [text.get_text() for legend in figure.legends for text in legend.get_texts()]
    assert plotting.SUPPORT_STYLES['single'][0] in labels
    assert plotting.SUPPORT_STYLES['double'][0] in labels
    assert 'start' in labels and 'goal' in labels


@pytest.mark.parametrize('num_steps, num_contacts, margin', [
    (1, 1, 0.2), (1, 1, np.inf), (12, 1, np.inf), (12, 0, 0.1)])
def test_degenerate_plans(tmp_path, num_steps, num_contacts, margin):
    """Plot a single step, all-inf margins, one contact and flight without error."""
    plan, sequence = make_synthetic(num_steps, num_contacts, margin)
    name = f'edge_{num_steps}_{num_contacts}'
    check_pngs(plotting.save_plan_figures(plan, sequence, str(tmp_path), name), tmp_path, name)


def test_mixed_infinite_margins(tmp_path):
    """Mask infinite margins but keep the finite ones."""
    plan, sequence = make_synthetic(10, 2, 0.1)
    margins = plan.margins.copy()
    margins[::2] = np.inf
    plan = dataclasses.replace(plan, margins=margins)
    ax = plotting.plot_profiles(plan).axes[-1]
    data = np.concatenate([line.get_ydata() for line in ax.get_lines()
                           if line.get_label() == 'margin'])
    assert not np.any(np.isinf(data))
    assert np.nanmax(data) == pytest.approx(0.1)


def test_support_runs():
    """Split steps into maximal runs of one support type."""
    times = np.arange(6) * 0.1
    runs = plotting._support_runs(times, np.array([2, 2, 1, 1, 3, 3]))
    assert [kind for _, _, kind in runs] == ['double', 'single', 'multi']
    assert runs[0][:2] == (0.0, pytest.approx(0.2))
    assert runs[-1][1] == pytest.approx(0.5)
