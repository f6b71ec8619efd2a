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

"""The planning process's object of the node: which plan each request gets (online/session.py)."""

from dataclasses import replace

from giwc_planner.formats.scenarios import load_scenario
from giwc_planner.online.session import OnlineSession, PlanRequest
from giwc_planner.settings import DEFAULTS
import numpy as np
import pytest

SEQUENCE = load_scenario('flat_straight').sequence
STAMP = 100.0


@pytest.fixture(scope='module')
def session():
    return OnlineSession(replace(DEFAULTS, horizon=2.0))


def test_new_sequence_without_state_is_its_reference(session):
    reply = session.run(PlanRequest('a', SEQUENCE, STAMP))
    assert (reply.kind, reply.accepted, reply.plan.start_time_s) == ('reference', True, 0.0)
    np.testing.assert_allclose(reply.plan.positions[0], SEQUENCE.start)
    again = session.run(PlanRequest('a', SEQUENCE, STAMP))
    assert (again.kind, again.accepted) == ('reference', False)


def test_state_later_is_a_replan_from_it(session):
    session.run(PlanRequest('a', SEQUENCE, STAMP))
    position, velocity = session.planned_state(STAMP + 1.23)
    position = position + [0.0, 0.01, 0.0]
    reply = session.run(PlanRequest('a', SEQUENCE, STAMP, STAMP + 1.23, position, velocity))
    assert reply.kind == 'replan' and not reply.accepted
    assert reply.plan.start_time_s == pytest.approx(1.3)  # the next grid time
    # Carried 0.07 s along the executed acceleration: near the measured position.
    assert np.linalg.norm(reply.plan.positions[0] - position) < 0.02
    assert reply.replan_time_s > 0.0


def test_new_sequence_with_a_current_state_starts_from_it(session):
    start = np.array(SEQUENCE.start) + [0.01, 0.0, -0.02]
    reply = session.run(PlanRequest('b', SEQUENCE, STAMP, STAMP - 0.2, start, np.zeros(3)))
    assert (reply.kind, reply.accepted) == ('reference', True)
    np.testing.assert_allclose(reply.plan.positions[0], start)


def test_new_sequence_starts_from_the_state_moved_to_its_start(session):
    """A moving state measured before t = 0 (or just after it) is carried to t = 0."""
    start = np.array(SEQUENCE.start)
    velocity = np.array([0.1, -0.04, 0.0])
    # Carried the whole gap within carry_max_s (0.5 s), 0.5 s of a longer one, none at 0.
    for key, measured_at, carry_max, carried in (
            ('e', STAMP - 0.25, 0.5, 0.25), ('f', STAMP + 0.004, 0.5, -0.004),
            ('g', STAMP - 3.0, 0.5, 0.5), ('h', STAMP - 0.25, 0.0, 0.0)):
        reply = session.run(PlanRequest(key, SEQUENCE, STAMP, measured_at, start, velocity,
                                        carry_max_s=carry_max))
        assert (reply.kind, reply.accepted) == ('reference', True)
        np.testing.assert_allclose(reply.plan.positions[0], start + carried * velocity,
                                   atol=1e-9)
        np.testing.assert_allclose(reply.plan.velocities[0], velocity, atol=1e-9)


def test_new_sequence_with_a_later_state_accepts_then_replans(session):
    reply = session.run(PlanRequest('c', SEQUENCE, STAMP, STAMP + 0.55,
                                    np.array(SEQUENCE.start), np.zeros(3)))
    assert (reply.kind, reply.accepted) == ('replan', True)
    assert reply.plan.start_time_s == pytest.approx(0.6)
    assert reply.reference_time_s > 0.0


def test_replan_without_state_follows_the_current_plan(session):
    reference = session.run(PlanRequest('d', SEQUENCE, STAMP)).plan
    reply = session.run(PlanRequest('d', SEQUENCE, STAMP, STAMP + 2.0))
    assert reply.kind == 'replan' and reply.plan.start_time_s == pytest.approx(2.0)
    np.testing.assert_allclose(reply.plan.positions[:5], reference.positions[20:25], atol=2e-3)


def test_new_settings_accept_the_sequence_again(session):
    session.run(PlanRequest('e', SEQUENCE, STAMP))
    session.set_settings(replace(DEFAULTS, horizon=2.0, cop_margin=0.01))
    reply = session.run(PlanRequest('e', SEQUENCE, STAMP, STAMP + 1.0))
    assert reply.accepted and reply.kind == 'replan'
    session.set_settings(replace(DEFAULTS, horizon=2.0))


@pytest.mark.parametrize('carry', [-0.1, float('nan'), float('inf')])
def test_a_bad_carry_bound_is_refused(carry):
    with pytest.raises(ValueError, match='carry_max_s'):
        PlanRequest('x', SEQUENCE, STAMP, STAMP, np.zeros(3), np.zeros(3), carry_max_s=carry)
