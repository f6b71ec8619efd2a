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

"""The test environment: disjoint ROS domains per worker, the discovery profile, SIGINT."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import xml.etree.ElementTree as ElementTree

from domains import random_domain_id

NAMESPACE = '{http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles}'


def draws(monkeypatch, worker, count, n=400):
    """Return the set of domain ids ``worker`` of ``count`` draws."""
    monkeypatch.setenv('PYTEST_XDIST_WORKER', worker)
    monkeypatch.setenv('PYTEST_XDIST_WORKER_COUNT', str(count))
    return {random_domain_id() for _ in range(n)}


def test_workers_draw_from_disjoint_shares_of_100_to_199(monkeypatch):
    """Two or three workers never share a domain; one worker uses the whole range."""
    for count in (2, 3):
        shares = [draws(monkeypatch, f'gw{i}', count) for i in range(count)]
        for i in range(count):
            assert min(shares[i]) >= 100 and max(shares[i]) <= 199
            for j in range(i):
                assert not shares[i] & shares[j], (count, i, j)
    monkeypatch.delenv('PYTEST_XDIST_WORKER')
    monkeypatch.delenv('PYTEST_XDIST_WORKER_COUNT')
    alone = {random_domain_id() for _ in range(2000)}
    assert min(alone) == 100 and max(alone) == 199


def test_discovery_profile_is_the_default_and_only_changes_announcements():
    """The test conftest points Fast DDS at the profile, which sets announcement periods only."""
    path = Path(os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'])
    assert path.is_file(), path
    participant = ElementTree.parse(path).getroot().find(f'{NAMESPACE}profiles/'
                                                         f'{NAMESPACE}participant')
    assert participant.get('is_default_profile') == 'true'
    config = participant.find(f'{NAMESPACE}rtps/{NAMESPACE}builtin/'
                              f'{NAMESPACE}discovery_config')
    assert [child.tag[len(NAMESPACE):] for child in config] == [
        'initialAnnouncements', 'leaseAnnouncement']
    assert len(list(participant.iter())) == 12, 'only the announcement periods are set'


def test_children_get_sigint_even_when_the_suite_was_started_ignoring_it():
    """Started with SIGINT ignored, the conftest still lets the processes it starts get it."""
    here = Path(__file__).resolve().parent
    grandchild = 'import signal; print(signal.getsignal(signal.SIGINT) == signal.SIG_IGN)'
    child = (f'import sys, subprocess; sys.path.insert(0, {str(here)!r}); import conftest; '
             f'print(subprocess.run([sys.executable, "-c", {grandchild!r}], '
             f'capture_output=True, text=True).stdout.strip())')
    result = subprocess.run(
        [sys.executable, '-c', child], capture_output=True, text=True, timeout=60,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip() == 'False', result.stdout  # not ignored in the grandchild
