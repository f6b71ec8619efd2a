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

"""Generated walks: reproducible, well-timed, valid, and written only on request."""

from pathlib import Path
import subprocess
import sys

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.geometry.schedule import compute_stance_schedule
from giwc_planner.online.walks import make_walk, parse_walk_name, walk_name
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


def _surfaces(scenario):
    return [(p.surface.name, p.surface.center.tolist(), p.surface.rotation.tolist(), p.t_on,
             p.t_off) for p in scenario.sequence.phases]


@pytest.mark.parametrize('count', [2, 6, 24, 96])
@pytest.mark.parametrize('terrain', ['flat', 'rough'])
def test_walk_timing_and_contacts(terrain, count):
    """A walk of n footsteps has n + 2 feet, lasts 0.3 + n s, always one or two feet down."""
    walk = make_walk(count, terrain)
    sequence = walk.sequence
    assert len(sequence.phases) == count + 2
    assert sequence.duration == pytest.approx(0.3 + count)
    schedule = compute_stance_schedule(sequence, 0.1)
    assert set(schedule.num_contacts_at_step()) == {1, 2}
    np.testing.assert_allclose(sequence.goal[:2], [0.0, 0.3 * (count - 1)], atol=1e-9)


def test_walks_are_reproducible_and_seeded():
    """The same arguments give the same stones; another seed gives others; flat is flat."""
    assert _surfaces(make_walk(12, 'rough', 5)) == _surfaces(make_walk(12, 'rough', 5))
    assert _surfaces(make_walk(12, 'rough', 5)) != _surfaces(make_walk(12, 'rough', 6))
    assert all(p.surface.center[2] == 0.0 for p in make_walk(12).sequence.phases)


def test_walk_names_round_trip():
    """walk_<terrain>_<n>[_s<seed>] names the walk and parses back."""
    for terrain, count, seed in (('flat', 6, 0), ('rough', 96, 3)):
        assert parse_walk_name(walk_name(terrain, count, seed)) == (terrain, count, seed)
    for bad in ('walk_icy_6', 'walk_flat_x', 'flat_straight', 'walk_flat_6_3'):
        with pytest.raises(ValueError):
            parse_walk_name(bad)


def test_script_lists_by_default_and_writes_loadable_files_on_request(tmp_path):
    """make_walks.py writes nothing unless asked; its files load back to the same walk."""
    script = str(ROOT / 'scripts' / 'make_walks.py')
    listing = subprocess.run([sys.executable, script], capture_output=True, text=True,
                             timeout=120, cwd=tmp_path)
    assert listing.returncode == 0 and 'walk_rough_96: 98 contacts' in listing.stdout
    assert not list(tmp_path.iterdir())
    written = subprocess.run([sys.executable, script, '--out', str(tmp_path), '--footsteps',
                              '6', '--terrain', 'rough', '--seed', '2'], capture_output=True,
                             text=True, timeout=120)
    assert written.returncode == 0, written.stderr
    loaded = load_scenario(str(tmp_path / 'walk_rough_6_s2.yaml'))
    original = make_walk(6, 'rough', 2)
    for ours, theirs in zip(loaded.sequence.phases, original.sequence.phases):
        np.testing.assert_allclose(ours.surface.center, theirs.surface.center, atol=1e-12)
        np.testing.assert_allclose(ours.surface.rotation, theirs.surface.rotation, atol=1e-12)
        assert (ours.t_on, ours.t_off) == (theirs.t_on, theirs.t_off)
