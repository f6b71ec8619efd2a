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

r"""
Closed-loop simulation: a point-mass CoM executing re-plans, with pushes, mass error, noise.

The robot is a point mass ``m_true = (1 + mass_error) m`` (``m`` the planner's mass). Over
each grid interval ``[k dt, (k + 1) dt)`` it executes the governing plan's acceleration
``a_k``, integrated exactly (no Euler error in the robot; the planner's model has one), in
one of two robot models:

- ``'acceleration'`` (default): the robot's controller tracks the CoM acceleration, so the
  CoM accelerates by ``a_k`` and the contact forces are ``m_true (a_k - g)``. A mass error
  then scales every contact wrench by ``1 + mass_error`` and changes no realizability (the
  contact wrench cone is a cone): the check below proves it run by run.
- ``'force'``: the robot applies the planner's contact force ``F = m (a_k - g)`` open loop,
  so its CoM accelerates by

  .. math::

      a_{true} = g + \frac{m}{m_{true}} (a_k - g),

  a bias of about ``mass_error g`` (0.9 m/s^2 for 10 %) that re-planning alone corrects
  only through its minimum-acceleration cost (weakly over a long window).

The governing plan of interval ``k`` is the latest plan returned that starts at or before step
``k`` and covers it, else the reference. Re-plans happen at ``i / rate`` s (``i >= 1``)
from the state measured then with Gaussian noise (``position_noise_m``,
``velocity_noise_m_s``, one seeded generator per run), through
:meth:`giwc_planner.online.OnlinePlanner.replan` (they start on the grid at or after their
time, so a plan always governs whole intervals). A push adds a velocity jump at its time,
before a re-plan at the same time. A failed re-plan is recorded with its reason; the robot
goes on with the plan it has (the node keeps its last good plan). A late-goal plan (see
:mod:`giwc_planner.online.replanner`) runs past the sequence's end: the robot then stands in
the final stance and the run goes on until that plan ends (``settle_time_s``).

Every executed interval is checked with the independent contact-force check
(:func:`giwc_planner.verify.contact_forces.check_plan`, on the true contacts): the wrench of
the force applied at the true CoM position at the start of the interval must be
realizable by the stance of that interval. The run is ``'ok'`` when the CoM ends within
:data:`GOAL_TOLERANCE_M` of the goal, slower than :data:`FINAL_SPEED_TOLERANCE_M_S`, and
every executed interval passed the check. The run also reports the GIWC margin of every
executed interval: the distance [body weights] of its gravito-inertial wrench to the
nearest face of the true stance's GIWC (its proved face form, as the ``face`` formulation
measures plans), negative outside.

:func:`find_largest_push` bisects the push size [m/s] in one direction that a mode still
recovers from (``'ok'``); :func:`run_sweep` does so per direction, for each mode and each
``cop_margin`` / ``friction_margin`` pair.
"""

from dataclasses import dataclass, field
import math
import time
from typing import Dict, List, Optional, Sequence, Tuple

import numpy as np

from .replanner import OnlinePlanner
from ..exceptions import failure_status, GiwcPlannerError
from ..geometry.schedule import ContactSequence, StanceSchedule, TIME_TOLERANCE
from ..plan import Plan
from ..settings import PlannerSettings
from ..verify.contact_forces import check_plan

#: Largest distance [m] from the goal at the end that counts as reaching it.
GOAL_TOLERANCE_M = 0.02
#: Largest CoM speed [m/s] at the end that counts as standing.
FINAL_SPEED_TOLERANCE_M_S = 0.1
#: Re-planning modes.
MODES = ('receding', 'full', 'open_loop')
#: Default receding-horizon window [s].
DEFAULT_HORIZON_S = 2.0
#: Robot models of :class:`Disturbances`.
ROBOT_MODELS = ('acceleration', 'force')


@dataclass(frozen=True)
class Push:
    """
    A velocity impulse on the CoM.

    Attributes
    ----------
    time_s : float
        When [s] after the sequence's start.
    velocity : tuple of float
        Velocity jump ``(vx, vy, vz)`` [m/s], world frame.

    """

    time_s: float
    velocity: Tuple[float, float, float]


@dataclass(frozen=True)
class Disturbances:
    """
    What the robot does not tell the planner.

    Attributes
    ----------
    mass_error : float
        Relative mass error [-]: the true mass is ``(1 + mass_error)`` times the planner's.
    position_noise_m : float
        Standard deviation of the measured CoM position, per axis [m].
    velocity_noise_m_s : float
        Standard deviation of the measured CoM velocity, per axis [m/s].
    seed : int
        Seed of the noise generator.
    robot_model : str
        ``'acceleration'`` or ``'force'`` (see the module docstring).

    """

    mass_error: float = 0.1
    position_noise_m: float = 0.001
    velocity_noise_m_s: float = 0.01
    seed: int = 0
    robot_model: str = 'acceleration'


#: No disturbance at all (the robot is the planner's point mass, exactly integrated).
NOMINAL = Disturbances(mass_error=0.0, position_noise_m=0.0, velocity_noise_m_s=0.0)


@dataclass
class SimulationResult:
    """
    One closed-loop run.

    Attributes
    ----------
    scenario, mode, status : str
        Scenario name, re-planning mode and outcome (``'ok'`` or a failure word).
    goal_error_m, final_speed_m_s : float
        Distance to the goal [m] and CoM speed [m/s] at the end.
    times : np.ndarray
        Shape (N + 1,), grid times [s].
    positions, velocities : np.ndarray
        Shape (N + 1, 3), true CoM state at the grid times [m], [m/s].
    commanded : np.ndarray
        Shape (N, 3), acceleration of the governing plan over each interval [m/s^2].
    residuals : np.ndarray
        Shape (N,), independent check of each executed interval [body weights].
    margins : np.ndarray
        Shape (N,), GIWC margin of each executed interval in the true contacts [body
        weights] (negative outside the cone).
    planned_margins : np.ndarray
        Shape (N,), margin of the governing plan at each interval, in the planner's
        (shrunk) cones [body weights].
    replan_times_s : list of float
        Wall time of every re-plan call (successful or not) [s].
    replan_cpu_times_s : list of float
        CPU time of the calling thread in each re-plan call [s] (IPOPT and MUMPS run in
        it): what the call costs without the other processes of a shared machine.
    replan_iterations : list of int
        IPOPT iterations of every successful re-plan.
    failures : list of dict
        ``time_s``, ``status`` and ``message`` of every failed re-plan.
    reference : Plan
        The plan accepted at the start.
    plans : list of Plan
        Every plan returned (if kept).
    pushes : list of Push
        The pushes applied.
    counters : dict
        The re-planner's counters.
    accept_time_s : float
        Wall time of the reference plan [s].
    tolerance : float
        Tolerance of the check [body weights].
    steps_after_end : int
        Intervals executed after the sequence's end (a late-goal plan settling).

    """

    scenario: str
    mode: str
    status: str
    goal_error_m: float
    final_speed_m_s: float
    times: np.ndarray
    positions: np.ndarray
    velocities: np.ndarray
    commanded: np.ndarray
    residuals: np.ndarray
    margins: np.ndarray
    planned_margins: np.ndarray
    replan_times_s: List[float]
    replan_cpu_times_s: List[float]
    replan_iterations: List[int]
    failures: List[Dict[str, object]]
    reference: Plan
    plans: List[Plan] = field(default_factory=list)
    pushes: List[Push] = field(default_factory=list)
    counters: Dict[str, int] = field(default_factory=dict)
    accept_time_s: float = 0.0
    tolerance: float = 0.0
    steps_after_end: int = 0

    @property
    def infeasible_steps(self) -> int:
        """Return the executed intervals that failed the independent check."""
        return int(np.sum(self.residuals > self.tolerance))

    def summary(self) -> Dict[str, object]:
        """Return the JSON record of the run (see ``giwc-sim --json``)."""
        latencies = 1e3 * np.array(self.replan_times_s)

        def stat(function):
            return float(function(latencies)) if len(latencies) else None

        return {
            'scenario': self.scenario, 'status': self.status, 'mode': self.mode,
            'goal_error_m': float(self.goal_error_m),
            'final_speed_m_s': float(self.final_speed_m_s),
            'executed_steps': int(len(self.residuals)),
            'settle_time_s': float(self.steps_after_end * (self.times[1] - self.times[0])),
            'infeasible_steps': self.infeasible_steps,
            'replans': len(self.replan_times_s),
            'replan_median_ms': stat(np.median),
            'replan_p99_ms': stat(lambda x: np.percentile(x, 99)),
            'replan_max_ms': stat(np.max),
            'worst_margin': _finite(np.min(self.margins)) if len(self.margins) else None,
            'worst_planned_margin': _finite(np.min(self.planned_margins))
            if len(self.planned_margins) else None,
            'worst_residual': float(np.max(self.residuals)) if len(self.residuals) else None,
            'failures': list(self.failures),
            'fallbacks': int(self.counters.get('fallbacks', 0)),
            'pushes': [[push.time_s, *push.velocity] for push in self.pushes],
            'accept_time_s': float(self.accept_time_s),
        }


def _finite(value: float) -> Optional[float]:
    """Return ``value`` as a float, or None if it is not finite (JSON has no inf)."""
    value = float(value)
    return value if math.isfinite(value) else None


def compute_executed_margins(sequence: ContactSequence, schedule, positions: np.ndarray,
                             accelerations: np.ndarray, gravity: Sequence[float],
                             cones) -> np.ndarray:
    """
    Return the GIWC margin of each executed interval in the true contacts [body weights].

    Parameters
    ----------
    sequence : ContactSequence
        The true contacts.
    schedule : StanceSchedule
        Their schedule (N steps).
    positions : np.ndarray
        Shape (>= N, 3), CoM position at the start of each interval [m].
    accelerations : np.ndarray
        Shape (>= N, 3), CoM acceleration over each interval [m/s^2] (the one the contact
        forces make).
    gravity : sequence of float
        Shape (3,) [m/s^2].
    cones : GiwcCache
        Face forms of the stances (:meth:`giwc_planner.cones.cache.GiwcCache.get`).

    Returns
    -------
    np.ndarray
        Shape (N,), ``-max(U w)`` over the unit faces ``U`` of the stance's GIWC, with
        ``w = (f, p x f)``, ``f = (g - a) / |g|``; ``inf`` where the GIWC is all of R^6.

    """
    n = schedule.num_steps
    gravity = np.asarray(gravity, dtype=float)
    forces = (gravity - accelerations[:n]) / np.linalg.norm(gravity)
    wrenches = np.hstack([forces, np.cross(positions[:n], forces)])
    margins = np.full(n, np.inf)
    for index, stance in enumerate(schedule.stances):
        steps = np.flatnonzero(schedule.stance_of_step[:n] == index)
        if not len(steps):
            continue
        if not stance:
            margins[steps] = -np.inf  # no contact: only free fall, never inside
            continue
        faces = cones.get([sequence.phases[i].surface for i in stance]).faces
        if len(faces):
            margins[steps] = -np.max(wrenches[steps] @ faces.T, axis=1)
    return margins


def _mode_settings(settings: PlannerSettings, mode: str,
                   horizon_s: Optional[float]) -> PlannerSettings:
    """Return the settings of a mode (``horizon`` 0 for full and open loop)."""
    if mode not in MODES:
        raise ValueError(f'mode must be one of {MODES}, got {mode!r}')
    if mode == 'receding':
        horizon = horizon_s if horizon_s is not None else (
            settings.horizon if settings.horizon > 0.0 else DEFAULT_HORIZON_S)
        if horizon <= 0.0:
            raise ValueError(f'the receding horizon must be > 0 s, got {horizon!r}')
        return settings.with_overrides({'horizon': float(horizon)})
    return settings.with_overrides({'horizon': 0.0})


def _governing(plans: Dict[int, Plan], references: List[Tuple[int, Plan]], step: int,
               dt: float) -> Plan:
    """Return the plan the robot executes over interval ``step`` (see the module doc)."""
    for start in sorted(plans, reverse=True):
        plan = plans[start]
        if start <= step <= start + plan.num_steps:
            return plan
    for start, plan in reversed(references):
        if start <= step <= start + plan.num_steps:
            return plan
    return references[0][1]


def simulate(sequence: ContactSequence, settings: PlannerSettings, mode: str = 'receding',
             rate_hz: float = 10.0, horizon_s: Optional[float] = None,
             pushes: Sequence[Push] = (), disturbances: Disturbances = Disturbances(),
             keep_plans: bool = False, online: Optional[OnlinePlanner] = None,
             give_up_after_s: Optional[float] = None,
             replan_until_s: Optional[float] = None) -> SimulationResult:
    """
    Run the closed loop once (see the module docstring).

    Parameters
    ----------
    sequence : ContactSequence
        The contacts and goal (the true ones; the planner gets the same).
    settings : PlannerSettings
        Planner settings (``horizon`` is set from ``mode`` and ``horizon_s``).
    mode : str
        ``'receding'`` (window of ``horizon_s``, default ``settings.horizon`` or
        :data:`DEFAULT_HORIZON_S`), ``'full'`` (every re-plan to the end) or
        ``'open_loop'`` (the reference only, no re-plan).
    rate_hz : float
        Re-plans per second, > 0.
    horizon_s : float, optional
        Receding window [s].
    pushes : sequence of Push
        Velocity impulses.
    disturbances : Disturbances
        Mass error and measurement noise.
    keep_plans : bool
        Keep every plan in the result.
    online : OnlinePlanner, optional
        Re-planner to use (its settings are replaced if they differ); a new one by
        default.
    give_up_after_s : float, optional
        Stop re-planning once every re-plan has failed for this long [s] (the robot
        finishes on the plans it has): saves the time of hopeless runs in a sweep.
    replan_until_s : float, optional
        No re-plan after this time [s] (the robot finishes on its last plan): a sample of
        the re-plans of a long walk, for timing.

    Returns
    -------
    SimulationResult
        The run; a reference that cannot be planned raises instead.

    Raises
    ------
    GiwcPlannerError
        If the reference plan fails.
    ValueError
        For a bad mode or rate.

    """
    if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0.0):
        raise ValueError(f'rate_hz must be a finite number > 0, got {rate_hz!r}')
    settings = _mode_settings(settings, mode, horizon_s)
    if online is None:
        online = OnlinePlanner(settings)
    elif online.settings != settings:
        online.set_settings(settings)  # same settings: keep its structures and solvers
    start = time.perf_counter()
    reference = online.accept(sequence)
    accept_time = time.perf_counter() - start
    dt = settings.dt
    n = online.num_steps
    gravity = np.array(settings.gravity)
    if disturbances.robot_model not in ROBOT_MODELS:
        raise ValueError(f'robot_model must be one of {ROBOT_MODELS}, got '
                         f'{disturbances.robot_model!r}')
    if not -1.0 < disturbances.mass_error < 10.0:
        raise ValueError(f'mass_error must be in (-1, 10), got {disturbances.mass_error!r}')
    true_mass = (1.0 + disturbances.mass_error) * settings.mass  # [kg]
    # m / m_true: the 'force' robot applies the planner's force to the true mass.
    mass_ratio = settings.mass / true_mass if disturbances.robot_model == 'force' else 1.0
    rng = np.random.default_rng(disturbances.seed)
    events: List[Tuple[float, int, object]] = [
        (float(push.time_s), 0, push) for push in pushes
        if 0.0 <= push.time_s < n * dt - TIME_TOLERANCE]
    if mode != 'open_loop':
        # Up to one window past the end (a late goal may settle there); each re-plan is
        # skipped unless it would start before the plans' end step minus one.
        last = (n + online.window_steps()) * dt
        if replan_until_s is not None:
            last = min(last, replan_until_s + TIME_TOLERANCE)
        count = int(math.ceil(last * rate_hz)) + 1
        events += [(i / rate_hz, 1, None) for i in range(1, count) if i / rate_hz <= last]
    events.sort(key=lambda event: (event[0], event[1]))
    position = reference.positions[0].copy()
    velocity = reference.velocities[0].copy()
    positions, velocities, commanded, planned_margins = [], [], [], []
    plans: Dict[int, Plan] = {}
    references: List[Tuple[int, Plan]] = [(0, reference)]
    kept: List[Plan] = []
    replan_times: List[float] = []
    replan_cpu_times: List[float] = []
    iterations: List[int] = []
    failures: List[Dict[str, object]] = []
    cursor = 0
    failing_since = None  # time of the first of the failed re-plans in a row [s]
    step = 0
    while True:
        now = step * dt
        plan = _governing(plans, references, step, dt)
        local = step - int(round(plan.start_time_s / dt))
        if step >= n and local >= plan.num_steps:
            break  # the end, or a late-goal plan's end: standing at its goal
        positions.append(position)
        velocities.append(velocity)
        commanded.append(plan.accelerations[local])
        planned_margins.append(plan.margins[local])
        acceleration = gravity + mass_ratio * (commanded[-1] - gravity)
        end = (step + 1) * dt
        while cursor < len(events) and events[cursor][0] <= end + TIME_TOLERANCE:
            when, kind, payload = events[cursor]
            cursor += 1
            span = max(when - now, 0.0)
            position = position + span * velocity + 0.5 * span * span * acceleration
            velocity = velocity + span * acceleration
            now = max(now, when)
            if kind == 0:
                velocity = velocity + np.asarray(payload.velocity, dtype=float)
                continue
            if give_up_after_s is not None and failing_since is not None \
                    and when - failing_since >= give_up_after_s:
                continue
            if online.compute_start_step(when) >= online.end_step - 1:
                continue  # the last step is fixed by the state at its start: nothing to plan
            measured_position = position + disturbances.position_noise_m * \
                rng.standard_normal(3)
            measured_velocity = velocity + disturbances.velocity_noise_m_s * \
                rng.standard_normal(3)
            call, cpu = time.perf_counter(), time.thread_time()
            try:
                new = online.replan(when, measured_position, measured_velocity)
            except GiwcPlannerError as err:
                replan_times.append(time.perf_counter() - call)
                replan_cpu_times.append(time.thread_time() - cpu)
                failures.append({'time_s': round(when, 6), 'status': failure_status(err),
                                 'message': str(err)})
                failing_since = when if failing_since is None else failing_since
                continue
            replan_times.append(time.perf_counter() - call)
            replan_cpu_times.append(time.thread_time() - cpu)
            iterations.append(new.iterations)
            failing_since = None
            first = int(round(new.start_time_s / dt))
            plans[first] = new
            for old in [s for s in plans if s < first - n]:
                del plans[old]
            if online.reference is not references[-1][1]:
                references.append((int(round(online.reference.start_time_s / dt)),
                                   online.reference))
            if keep_plans:
                kept.append(new)
        span = max(end - now, 0.0)
        position = position + span * velocity + 0.5 * span * span * acceleration
        velocity = velocity + span * acceleration
        step += 1
    positions.append(position)
    velocities.append(velocity)
    positions, velocities = np.array(positions), np.array(velocities)
    commanded, planned_margins = np.array(commanded), np.array(planned_margins)
    executed = len(commanded)  # n, or more after a late goal
    schedule = online.planner.compute_schedule(sequence)
    if executed > n:  # standing in the final stance after the end
        stance_of_step = np.concatenate([schedule.stance_of_step,
                                         np.full(executed - n, schedule.stance_of_step[-1])])
        schedule = StanceSchedule(dt=dt, num_steps=executed, stances=schedule.stances,
                                  stance_of_step=stance_of_step)
    # The contact forces: m_true (a_true - g) = m (a_k - g) for the force robot, and
    # m_true (a_k - g) for the acceleration robot; the check sees the true mass.
    applied = gravity + mass_ratio * (commanded - gravity)
    check = check_plan(sequence, schedule, positions, np.vstack([applied, np.zeros((1, 3))]),
                       true_mass, settings.gravity, settings.verify_tolerance)
    residuals = np.array(check.residuals[:executed])
    margins = compute_executed_margins(sequence, schedule, positions, applied,
                                       settings.gravity, online.planner.cones)
    goal_error = float(np.linalg.norm(positions[-1] - np.asarray(sequence.goal)))
    final_speed = float(np.linalg.norm(velocities[-1]))
    bad = np.flatnonzero(residuals > settings.verify_tolerance)
    reached = goal_error <= GOAL_TOLERANCE_M and final_speed <= FINAL_SPEED_TOLERANCE_M_S
    status = 'ok' if reached and not len(bad) else 'goal_missed'
    if len(bad):
        status = 'unrealizable_step'
    if status != 'ok' and failures and (
            not len(bad) or failures[0]['time_s'] <= bad[0] * dt + TIME_TOLERANCE):
        status = str(failures[0]['status'])  # the first thing that went wrong
    return SimulationResult(
        scenario=sequence.name, mode=mode, status=status, goal_error_m=goal_error,
        final_speed_m_s=final_speed, times=dt * np.arange(executed + 1), positions=positions,
        velocities=velocities, commanded=commanded, residuals=residuals, margins=margins,
        planned_margins=planned_margins,
        replan_times_s=replan_times, replan_cpu_times_s=replan_cpu_times,
        replan_iterations=iterations, failures=failures,
        reference=reference, plans=kept,
        pushes=list(pushes), counters=dict(online.counters), accept_time_s=accept_time,
        tolerance=settings.verify_tolerance, steps_after_end=executed - n)


#: A sweep's run stops re-planning after failing for this long [s] (shorter changes the
#: answer: a robot pushed in single support often fails for a few steps, then recovers).
GIVE_UP_AFTER_S = 1.0
#: Push directions of the sweep: name -> unit vector (world frame; the seed's walks go
#: along +y, so +x is to the right of the walking direction).
DIRECTIONS = {'+x': (1.0, 0.0, 0.0), '-x': (-1.0, 0.0, 0.0), '+y': (0.0, 1.0, 0.0),
              '-y': (0.0, -1.0, 0.0)}


def compute_default_push_time(sequence: ContactSequence, settings: PlannerSettings) -> float:
    """
    Return the middle of the first single-support phase from a third of the sequence [s].

    (Or the middle of the sequence when there is no single support then.)
    """
    from ..geometry.schedule import compute_stance_schedule  # local: schedule helpers only
    schedule = compute_stance_schedule(sequence, settings.dt, settings.allow_flight)
    counts = schedule.num_contacts_at_step()
    n = schedule.num_steps
    single = [k for k in range(n // 3, n) if counts[k] == 1]
    if not single:
        return round(0.5 * n * settings.dt, 6)
    first = last = single[0]
    while last + 1 < n and counts[last + 1] == 1:
        last += 1
    return round(0.5 * (first + last + 1) * settings.dt, 6)


def find_largest_push(sequence: ContactSequence, settings: PlannerSettings, mode: str,
                      direction: Sequence[float], time_s: float, max_speed: float = 1.5,
                      resolution: float = 0.025, online: Optional[OnlinePlanner] = None,
                      **options) -> Tuple[float, List[Dict[str, object]]]:
    """
    Bisect the largest push a mode recovers from (status ``'ok'``), in one direction.

    Assumes that a mode that recovers from a push recovers from any smaller one in the
    same direction (true of every run seen; a violation shows as a failed run below the
    answer in the returned runs).

    Parameters
    ----------
    sequence : ContactSequence
        The walk.
    settings : PlannerSettings
        Planner settings (margins included).
    mode : str
        One of :data:`MODES`.
    direction : sequence of float
        Shape (3,), push direction (normalized here).
    time_s : float
        Push time [s].
    max_speed : float
        Largest push tried [m/s].
    resolution : float
        Bisection stops when the bracket is this narrow [m/s].
    online : OnlinePlanner, optional
        Re-planner reused across the runs (cones and structures stay cached).
    **options
        Passed to :func:`simulate` (``rate_hz``, ``horizon_s``, ``disturbances``).

    Returns
    -------
    tuple
        The largest recovered push [m/s] (0 when even no push fails, see the runs), and
        ``(speed, status)`` of every run made.

    """
    unit = np.asarray(direction, dtype=float)
    unit = unit / np.linalg.norm(unit)
    online = online or OnlinePlanner(settings)
    runs: List[Dict[str, object]] = []

    def recovers(speed: float) -> bool:
        pushes = [Push(time_s, tuple(float(c) for c in speed * unit))] if speed > 0.0 else []
        result = simulate(sequence, settings, mode=mode, pushes=pushes, online=online,
                          give_up_after_s=GIVE_UP_AFTER_S, **options)
        runs.append({'speed_m_s': round(speed, 6), 'status': result.status})
        return result.status == 'ok'

    if not recovers(0.0):
        return 0.0, runs
    low, high = 0.0, float(max_speed)
    if recovers(high):
        return high, runs
    while high - low > resolution:
        middle = 0.5 * (low + high)
        if recovers(middle):
            low = middle
        else:
            high = middle
    return low, runs


def run_sweep(sequence: ContactSequence, settings: PlannerSettings,
              directions: Sequence[str] = tuple(DIRECTIONS), modes: Sequence[str] = MODES,
              margins: Sequence[Tuple[float, float]] = ((0.0, 0.0),),
              time_s: Optional[float] = None, max_speed: float = 1.5,
              resolution: float = 0.025, progress=None, **options) -> List[Dict[str, object]]:
    """
    Find the largest recoverable push per direction, for each mode and margin pair.

    Every mode runs with every ``(cop_margin, friction_margin)`` pair of ``margins``.

    Parameters
    ----------
    sequence : ContactSequence
        The walk.
    settings : PlannerSettings
        Base settings (the margins are replaced).
    directions : sequence of str
        Keys of :data:`DIRECTIONS`.
    modes : sequence of str
        Modes to compare.
    margins : sequence of (float, float)
        ``(cop_margin [m], friction_margin [-])`` pairs.
    time_s : float, optional
        Push time [s] (default :func:`compute_default_push_time`).
    max_speed, resolution : float
        Bisection range and resolution [m/s].
    progress : callable, optional
        Called with each row when done (for a progress line).
    **options
        Passed to :func:`simulate`.

    Returns
    -------
    list of dict
        One row per (mode, margins): ``mode``, ``cop_margin``, ``friction_margin``,
        ``push_time_s``, ``largest_push_m_s`` (direction -> [m/s]), ``runs``.

    """
    when = compute_default_push_time(sequence, settings) if time_s is None else time_s
    rows = []
    online = OnlinePlanner(settings)
    for mode in modes:
        for cop_margin, friction_margin in margins:
            tuned = settings.with_overrides({'cop_margin': cop_margin,
                                             'friction_margin': friction_margin})
            largest, runs = {}, {}
            for name in directions:
                largest[name], runs[name] = find_largest_push(
                    sequence, tuned, mode, DIRECTIONS[name], when, max_speed, resolution,
                    online, **options)
            row = {'mode': mode, 'cop_margin': cop_margin, 'friction_margin': friction_margin,
                   'push_time_s': when, 'largest_push_m_s': largest, 'runs': runs}
            rows.append(row)
            if progress is not None:
                progress(row)
    return rows


def recommend_margins(rows: Sequence[Dict[str, object]], mode: str = 'receding'
                      ) -> Optional[Dict[str, object]]:
    """
    Return the margin pair of ``mode`` whose weakest direction recovers the largest push.

    Ties go to the smaller margins (less conservative plans). None without rows of
    ``mode``.
    """
    candidates = [row for row in rows if row['mode'] == mode]
    if not candidates:
        return None
    best = max(candidates, key=lambda row: (min(row['largest_push_m_s'].values()),
                                            sum(row['largest_push_m_s'].values()),
                                            -row['cop_margin'], -row['friction_margin']))
    return {'mode': mode, 'cop_margin': best['cop_margin'],
            'friction_margin': best['friction_margin'],
            'weakest_push_m_s': min(best['largest_push_m_s'].values()),
            'largest_push_m_s': best['largest_push_m_s']}
