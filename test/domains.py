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

"""ROS domain ids of the tests: one per module, disjoint between pytest-xdist workers."""

import os
import random


def random_domain_id() -> int:
    """
    Return a random ROS domain id in 100..199 (one per test module).

    Under pytest-xdist each worker draws from its own share of the range, so modules that
    run at the same time on different workers never share a domain.
    """
    count = max(1, int(os.environ.get('PYTEST_XDIST_WORKER_COUNT', '1')))
    if count > 50:  # a module's own second domain needs a share of two at least
        raise RuntimeError(f'{count} pytest-xdist workers: the tests support 50 at most')
    worker = os.environ.get('PYTEST_XDIST_WORKER', 'gw0')
    index = int(worker[2:]) if worker[2:].isdigit() else 0
    share = 100 // count
    low = 100 + (index % count) * share
    return random.SystemRandom().randint(low, low + share - 1)


def other_domain_id(taken: int) -> int:
    """Return a domain id of this worker's share other than ``taken`` (a test's own node)."""
    while (domain := random_domain_id()) == taken:
        pass
    return domain
