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
Copyright and license headers (ament_copyright is not on PyPI, so this checks them here).

Every Python file starts with ``# Copyright <year> <holder>`` and the Apache-2.0 header of
``scripts/license_header.txt``, which matches ``package.xml``'s license.
"""

from pathlib import Path
import re

import pytest

ROOT = Path(__file__).resolve().parents[1]
HEADER = (ROOT / 'scripts' / 'license_header.txt').read_text(encoding='utf-8')
CHECKED = ['giwc_planner', 'test', 'scripts', 'benchmarks', 'launch']


def _python_files():
    files = [ROOT / 'setup.py']
    for folder in CHECKED:
        files += sorted((ROOT / folder).rglob('*.py'))
    return files


@pytest.mark.copyright
@pytest.mark.linter
@pytest.mark.parametrize('path', _python_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_copyright_header(path):
    """The file starts with a copyright line and the full Apache-2.0 license header."""
    text = path.read_text(encoding='utf-8')
    if text.startswith('#!'):
        text = text.split('\n', 1)[1]  # a shebang may come first
    assert re.match(r'# Copyright \d{4} \S', text), f'{path}: no "# Copyright <year>" line'
    body = HEADER.split('\n', 1)[1]
    assert text.split('\n', 1)[1].startswith(body), f'{path}: license header differs'


def test_package_license_matches_header():
    """package.xml declares the license the headers state."""
    assert '<license>Apache-2.0</license>' in (ROOT / 'package.xml').read_text()
    assert 'Apache License, Version 2.0' in HEADER
