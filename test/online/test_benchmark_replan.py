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

"""``giwc-bench --replan-only``: rows per walk and mode, with times and verdicts."""

import json

from giwc_planner.tools import benchmark


def test_replan_benchmark_reports_both_modes(tmp_path):
    """Short walks: a receding and a full-horizon row each, timed, with targets judged."""
    out = tmp_path / 'replan.json'
    assert benchmark.main(['--replan-only', '--replan-scenarios', '', '--walks', '2,3',
                           '--full-until', '0.5', '--out', str(out)]) == 0
    report = json.loads(out.read_text(encoding='utf-8'))['replan']
    rows = {(row['scenario'], row['mode']): row for row in report['rows']}
    assert set(rows) == {(f'walk_{terrain}_{count}', mode) for terrain in ('flat', 'rough')
                         for count in (2, 3) for mode in ('receding', 'full')}
    for (name, mode), row in rows.items():
        assert row['replans'] > 0 and 0.0 < row['wall']['median_s'] <= row['wall']['max_s']
        assert row['cpu']['median_s'] > 0.0
        assert row['verdicts']['median'] in (('PASS', 'MISS') if mode == 'receding'
                                             else ('-',))
    assert rows[('walk_flat_3', 'full')]['replans'] == 5  # re-plans up to 0.5 s only
    assert set(report['flat']) == {'flat', 'rough'}
    assert report['options']['horizon_s'] == 2.0
