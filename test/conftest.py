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

"""Shared fixtures of the ROS 2 integration tests (see ``ros_harness.py``)."""

import os

import pytest
from ros_harness import random_domain_id

# Whatever a test starts, ROS 2 discovery stays on this machine.
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'


@pytest.fixture(scope='module')
def domain_id():
    """Return a random ROS domain id for the module, also set in ``os.environ``."""
    value = random_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(value)
    return value
