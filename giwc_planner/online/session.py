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
The planning process's side of the node: one object that accepts and re-plans on request.

The node sends every plan job as one :class:`PlanRequest` carrying the sequence it is
about (its stamp is its key) and, for a re-plan, the measured state and its time.
:meth:`OnlineSession.run` accepts the sequence when it is not the one already accepted
(a new sequence, a restarted process, changed settings), then re-plans from the state when
there is one. Because each request is self-contained, the planning service may drop a
waiting request for a newer one (newest wins) without ever losing a sequence: the newer
request carries the newest sequence.

Which plan a request gets:

============================  ==========================================================
request                       plan returned (``PlanReply.kind``)
============================  ==========================================================
new sequence, no state        the reference: the whole sequence from its own start
                              (the start in its dims, else the planner's default), at rest
                              (``'reference'``)
new sequence, state measured, the reference from the measured state at ``t = 0``
``now + lead - stamp < dt``   (``'reference'``): the sequence is current, its first step
                              has not passed; the state is moved from its time to
                              ``t = 0`` at its velocity, ``p + c v`` with ``c`` the gap
                              ``stamp - now`` clipped to ``carry_max_s`` either way (a
                              state measured before the start is carried forward)
new sequence, state measured  the reference from the sequence's start, then a re-plan from
later                         the measured state (``'replan'``, ``accepted`` True)
same sequence, state          a re-plan from the measured state (``'replan'``)
same sequence, no time        the current reference (``'reference'``, ``accepted``
                              False)
same sequence, no state       a re-plan from the reference plan's state at that time
                              (``'replan'``; ``~/replan`` without a fresh ``com_state``;
                              the reference is replaced by a full-horizon fallback)
============================  ==========================================================

Plain Python (no ROS): the planning process builds it from the settings alone.
"""

import time
from typing import Hashable, Optional

import numpy as np

from .replanner import OnlinePlanner
from .requests import PlanReply, PlanRequest
from .timing import propagate_state
from ..exceptions import ContactError
from ..geometry.schedule import TIME_TOLERANCE
from ..settings import DEFAULTS, PlannerSettings


class OnlineSession:
    """
    Accept sequences and re-plan them, one :class:`PlanRequest` at a time.

    Parameters
    ----------
    settings : PlannerSettings
        Planner settings (``horizon`` picks receding or full-horizon re-plans).

    """

    def __init__(self, settings: PlannerSettings = DEFAULTS):
        self.online = OnlinePlanner(settings)
        self._key: Optional[Hashable] = None

    def set_settings(self, settings: PlannerSettings):
        """Use new settings from the next request on; the sequence is accepted again."""
        self.online.set_settings(settings)
        self._key = None

    def run(self, request: PlanRequest) -> PlanReply:
        """
        Plan what ``request`` asks (see the module table).

        Raises
        ------
        GiwcPlannerError
            The reason the sequence or the re-plan has no plan (the sequence stays accepted
            when only the re-plan failed).

        """
        online = self.online
        measured = request.position is not None and request.velocity is not None
        accepted, reference_time = False, 0.0
        if self._key != request.key or not online.accepted:
            self._key = None
            begin = time.perf_counter()
            start_here = measured and request.now_s is not None and (
                request.now_s + request.lead_s - request.stamp_s
                < online.settings.dt - TIME_TOLERANCE)
            position = velocity = None
            if start_here:  # the measured state moved to t = 0 at its velocity
                carry = min(max(request.stamp_s - request.now_s, -request.carry_max_s),
                            request.carry_max_s)
                position, velocity = propagate_state(
                    np.asarray(request.position, dtype=float),
                    np.asarray(request.velocity, dtype=float), np.zeros(3), carry)
            plan = online.accept(request.sequence, request.stamp_s, position, velocity)
            self._key = request.key
            reference_time = time.perf_counter() - begin
            accepted = True
            if request.now_s is None or start_here:
                return PlanReply(request.key, 'reference', plan, True, reference_time,
                                 counters=dict(online.counters))
        if request.now_s is None:  # the same sequence again, no time: its reference
            return PlanReply(request.key, 'reference', online.reference, False,
                             counters=dict(online.counters))
        position, velocity = request.position, request.velocity
        if not measured:
            position, velocity = self.planned_state(request.now_s)
        begin = time.perf_counter()
        plan = online.replan(request.now_s, position, velocity, request.lead_s)
        return PlanReply(request.key, 'replan', plan, accepted, reference_time,
                         time.perf_counter() - begin, dict(online.counters))

    def planned_state(self, now_s: float):
        """
        Return the state the reference plan puts the CoM in at absolute time ``now_s``.

        The plan's acceleration ``a_k`` is constant over its step ``k`` and its velocity
        ``v_k`` is the step's mean (explicit Euler), so at ``tau`` into step ``k`` the CoM
        is at ``p_k + (v_k - dt a_k / 2) tau + a_k tau^2 / 2`` with velocity
        ``v_k - dt a_k / 2 + a_k tau`` (clipped to the plan's span).

        Returns
        -------
        tuple of np.ndarray
            Position [m] and velocity [m/s], shape (3,) each.

        """
        online = self.online
        reference = online.reference
        if reference is None:
            raise ContactError('no sequence accepted')
        dt = online.settings.dt
        elapsed = min(max(now_s - online.stamp_s - reference.start_time_s, 0.0),
                      reference.num_steps * dt)
        index = min(int(np.floor(elapsed / dt + 1e-9)), reference.num_steps)
        tau = elapsed - index * dt
        a = np.asarray(reference.accelerations[index], dtype=float)
        v = np.asarray(reference.velocities[index], dtype=float) - 0.5 * dt * a
        p = np.asarray(reference.positions[index], dtype=float)
        return p + v * tau + 0.5 * a * tau * tau, v + a * tau
