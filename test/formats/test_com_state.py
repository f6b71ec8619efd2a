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

"""The measured-state conventions of com_state (formats/com_state.py)."""

import math

from giwc_planner.exceptions import EncodingError
from giwc_planner.formats.com_state import make_com_state, MAX_SPEED_M_S, staleness
import numpy as np
import pytest

IDENTITY = (0.0, 0.0, 0.0, 1.0)
YAW_90 = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))


def state(frame='world', child='', position=(0.1, 0.2, 0.7), orientation=IDENTITY,
          velocity=(0.3, 0.0, 0.0), stamp_ns=5_000_000_000, received_ns=5_000_000_000):
    return make_com_state(stamp_ns, received_ns, frame, child, position, orientation,
                          velocity, 'world')


def test_pose_in_the_planning_frame_or_unnamed_is_used_as_is():
    for frame in ('world', ''):
        s = state(frame=frame)
        np.testing.assert_array_equal(s.position, [0.1, 0.2, 0.7])
        np.testing.assert_array_equal(s.velocity, [0.3, 0.0, 0.0])


def test_twist_in_the_child_frame_is_rotated_into_the_planning_frame():
    s = state(child='base_link', orientation=YAW_90)
    np.testing.assert_allclose(s.velocity, [0.0, 0.3, 0.0], atol=1e-12)
    # A child frame equal to the planning frame means the twist is already in it.
    np.testing.assert_allclose(state(child='world', orientation=YAW_90).velocity,
                               [0.3, 0.0, 0.0])


@pytest.mark.parametrize('kwargs, word', [
    ({'frame': 'odom'}, 'wrong_frame'),
    ({'position': (math.nan, 0.0, 0.7)}, 'bad_state'),
    ({'position': (0.0, 1e300, 0.7)}, 'bad_state'),
    ({'velocity': (math.inf, 0.0, 0.0)}, 'bad_state'),
    ({'velocity': (MAX_SPEED_M_S + 1.0, 0.0, 0.0)}, 'bad_state'),
    ({'child': 'base_link', 'orientation': (0.0, 0.0, 0.0, 0.0)}, 'bad_state'),
    ({'child': 'base_link', 'orientation': (0.0, 0.0, 0.0, 1.1)}, 'bad_state'),
])
def test_bad_states_are_rejected_with_a_word(kwargs, word):
    with pytest.raises(EncodingError, match=f'^{word}:'):
        state(**kwargs)


def test_the_quaternion_is_not_needed_without_a_child_frame():
    assert state(orientation=(0.0, 0.0, 0.0, 0.0)).velocity[0] == 0.3


@pytest.mark.parametrize('stamp_s, received_s, now_s, fresh', [
    (5.0, 5.0, 5.2, True),
    (5.0, 5.0, 5.6, False),     # stamp too old
    (5.0, 4.0, 5.2, False),     # received too long ago (a replayed or stuck stream)
    (6.0, 5.0, 5.2, False),     # stamped in the future
    (0.0, 5.0, 5.0, False),     # stamp 0: unset
])
def test_freshness_by_stamp_and_by_receipt(stamp_s, received_s, now_s, fresh):
    s = state(stamp_ns=int(stamp_s * 1e9), received_ns=int(received_s * 1e9))
    reason = staleness(s, int(now_s * 1e9), 0.5)
    assert (reason is None) == fresh, reason


def test_no_state_is_not_fresh():
    assert 'no com_state' in staleness(None, 1, 0.5)
