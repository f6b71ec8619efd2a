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
Planner settings: every tunable number of the planner, with units, defaults and checks.

This is the one place where defaults live. The node declares its ROS parameters from
:data:`DEFAULTS`, ``config/planner.yaml`` repeats them for users, and scenario files
override a subset (``giwc_planner.formats.scenarios.PLANNER_OVERRIDE_KEYS``). Every field has
a physical or practical range (:class:`PlannerSettings`); a value outside it raises
:class:`~giwc_planner.exceptions.ParameterError` naming the field, never a later overflow or
solver crash. :func:`load_parameters_file` (:mod:`giwc_planner.formats.parameters_file`)
reads a ROS 2 parameters file with the node-name matching of ROS 2 (``planner_node:``,
``/**:``, ``/ns/planner_node:``, ``/ns/**:``, nested namespaces).
"""

from dataclasses import asdict, dataclass, fields, replace
import math
import numbers
import os
import re
import subprocess
import sys
import threading
from typing import Any, Dict, List, Optional, Tuple

from .exceptions import ParameterError
from .formats.parameters_file import load_parameters_file, NODE_NAME  # noqa: F401 (re-export)

#: Constraint formulations of the optimal control problem.
FORMULATIONS = ('face', 'contact_wrench', 'span')
#: Values of the ``formulation`` parameter: a formulation, or ``'auto'`` for the hybrid
#: (:mod:`giwc_planner.ocp.formulations.hybrid`).
FORMULATION_CHOICES = ('auto',) + FORMULATIONS
#: IPOPT's values of ``alpha_for_y`` (step size of the constraint multipliers).
ALPHA_FOR_Y_CHOICES = ('primal', 'bound-mult', 'min', 'max', 'full', 'min-dual-infeas',
                       'safer-min-dual-infeas', 'primal-and-full', 'dual-and-full',
                       'acceptor')
#: IPOPT linear solvers the ``linear_solver`` parameter may name; only those this IPOPT
#: build loads are accepted (:func:`available_linear_solvers`).
LINEAR_SOLVER_CANDIDATES = ('mumps', 'ma27', 'ma57', 'ma77', 'ma86', 'ma97', 'pardiso',
                            'spral')
#: Longest plan horizon ``max_steps * dt`` accepted [s] (one day, as the contact times).
MAX_HORIZON_S = 86400.0
#: Largest ``max_surfaces`` accepted: the cone and problem sizes grow with it.
MAX_SURFACES_LIMIT = 256

#: Ranges of the real-valued settings: name -> (low, high, low included, high included, unit).
FLOAT_RANGES = {
    'mass': (0.0, 1e4, False, True, 'kg'),
    'dt': (1e-3, 1.0, True, True, 's'),
    'nominal_height': (0.0, 10.0, False, True, 'm'),
    'cop_margin': (0.0, 5.0, True, True, 'm'),
    'friction_margin': (0.0, 1.0, True, False, '-'),
    'max_wall_time': (0.0, 3600.0, False, True, 's'),
    'tol': (0.0, 1.0, False, False, '-'),
    'constraint_tolerance': (0.0, 1.0, False, False, '-'),
    'mu_init': (0.0, 1e3, False, True, '-'),
    'verify_tolerance': (0.0, 0.1, False, True, 'body weights'),
}
#: Ranges of the integer settings: name -> (low, high), both included.
INT_RANGES = {
    'max_surfaces': (1, MAX_SURFACES_LIMIT),
    'max_steps': (1, 100000),
    'max_iter': (1, 100000),
    'min_refinement_steps': (0, 10),
}
#: Range of the norm of ``gravity`` [m/s^2] (the Moon is 1.6, Jupiter 24.8).
GRAVITY_NORM_RANGE = (0.1, 100.0)
#: Range of each of ``height_bounds`` [m] (``nominal_height`` is in ``(0, 10]``).
HEIGHT_RANGE = (-10.0, 10.0)
#: Boolean settings.
BOOL_FIELDS = ('allow_flight', 'expect_infeasible_problem', 'warm_start', 'verify')


@dataclass(frozen=True)
class PlannerSettings:
    """
    Parameters of the CoM planner.

    Attributes
    ----------
    mass : float
        Robot mass [kg] (seed Table 1: 50), in (0, 1e4].
    gravity : tuple of float
        Gravity vector in the planning frame [m/s^2], 3 finite numbers of norm in
        [0.1, 100].
    dt : float
        Integration step of the explicit Euler double integrator [s], in [1e-3, 1].
    height_bounds : tuple of float
        CoM height band ``(low, high)`` [m] above the lowest active contact center, both
        finite in [-10, 10], ``low < high``.
    nominal_height : float
        Height [m] above the lowest initial contact of the default start, in (0, 10].
    formulation : str
        ``'face'`` (``U_giwc w_gi <= 0``, seed eq. 11), ``'contact_wrench'``
        (per-contact wrenches in their closed-form cones) or ``'span'`` (non-negative
        weights on every corner's friction-pyramid edges); the last two need no double
        description. ``'auto'`` (default): span weights at every step whose stance is
        pointed and no contact row where it is force closure (its GIWC is all of R^6), with
        no double description; plans report ``'span'``, or ``'hybrid'`` when some step was
        force closure.
    positive_velocity_axis : tuple of float or None
        If set, ``v . axis >= 0`` at every step (the seed's walking-direction constraint).
    allow_flight : bool
        Accept steps without contact.
    cop_margin : float
        Safety margin [m] between the planned center of pressure of every contact and the
        edges of its rectangle: the problem uses each rectangle shrunk by this on every side
        (0: the CoP may reach the edges, where a minimum-acceleration plan puts it in single
        support). Margins in the plan are measured in the shrunk cones. In [0, 5] (half the
        largest surface of the encoding, 10 m).
    friction_margin : float
        Fraction of every friction coefficient kept in reserve [-]: the problem uses
        ``mu (1 - friction_margin)``. In [0, 1).
    cone_arithmetic : str
        ``'auto'``, ``'float'`` or ``'exact'`` (see :func:`giwc_planner.cones.giwc.compute_giwc`).
    max_surfaces : int
        Largest number of surfaces accepted in one sequence, in [1, 256]; also the size
        limit of incoming messages (``giwc_planner.formats.encoding.check_message_size``).
    max_steps : int
        Largest horizon accepted, in steps, in [1, 100000], with ``max_steps * dt`` at most
        one day (:data:`MAX_HORIZON_S`).
    max_iter : int
        IPOPT iteration limit, in [1, 100000].
    max_wall_time : float
        IPOPT wall-time limit per solve [s], in (0, 3600].
    tol : float
        IPOPT convergence tolerance, in (0, 1).
    constraint_tolerance : float
        Largest constraint violation accepted in a returned plan (scaled units: body
        weight for wrenches, m and m/s for states), in (0, 1).
    linear_solver : str
        IPOPT linear solver (``'mumps'`` ships with CasADi's wheels): one of
        :data:`LINEAR_SOLVER_CANDIDATES` that this IPOPT build loads
        (:func:`available_linear_solvers`).
    mu_strategy : str
        IPOPT barrier update, ``'monotone'`` or ``'adaptive'``.
    mu_init : float
        IPOPT's initial barrier parameter (IPOPT's default is 0.1). The initial guess is
        the problem without its contact rows (:mod:`giwc_planner.ocp.initial_guess`), close to
        the optimum, so a smaller start saves barrier iterations: 1e-2 takes 2 to 5 fewer
        iterations on 6 of the 9 scenarios and none more. In (0, 1e3].
    min_refinement_steps : int
        IPOPT's minimum iterative-refinement steps per linear solve (IPOPT's default is 1).
        With 0, IPOPT still refines when the residual of a solve is too large
        (``residual_ratio_max``), and skips the extra back-solve otherwise: 10-15 % of
        the solve time here. In [0, 10] (10 is IPOPT's ``max_refinement_steps``).
    mumps_pivot_order : int
        MUMPS fill-reducing ordering (0 AMD, 2 AMF, 3 SCOTCH, 4 PORD, 5 METIS, 6 QAMD,
        7 automatic); AMD is 1.2-1.7x faster than automatic on these problems.
    mumps_scaling : int
        MUMPS scaling (0 none, 77 automatic); the problem is scaled to body weights already.
    mumps_permuting_scaling : int
        MUMPS permuting scaling ICNTL(6) (0 none, 7 automatic: IPOPT's default). The
        automatic one runs a weighted matching at every factorization; skipping it makes
        the solves 1.1-1.8x faster on these problems.
    alpha_for_y : str
        IPOPT's step size for the constraint multipliers (IPOPT's default is
        ``'primal'``). ``'full'`` takes the whole Newton step for them: 1 to 2 fewer
        iterations on 7 of the 9 scenarios and none more, in every formulation.
    expect_infeasible_problem : bool
        IPOPT's ``expect_infeasible_problem`` (IPOPT's default is no): enter the
        restoration phase early and test for infeasibility. An infeasible flat walk (mu =
        0.01) fails after 183 instead of 336 iterations (0.4 s instead of 5 s); no feasible
        scenario takes a different number of iterations, cold or warm.
    warm_start : bool
        Start IPOPT from the previous plan when the structure matches.
    verify : bool
        Check every step of every plan with the independent contact-force check
        (:mod:`giwc_planner.verify`) before returning it; a plan that fails is an error
        (status ``'verification'``), never published.
    verify_tolerance : float
        Largest residual of that check [body weights], in (0, 0.1].
    horizon : float
        Online re-planning (:class:`giwc_planner.online.OnlinePlanner`): length [s] of the
        receding-horizon window of every re-plan, in ``[0, 86400]``; 0 (default) re-plans
        to the end of the sequence every time. Rounded to the ``dt`` grid (at least one
        step); a window that reaches the end of the sequence ends at the goal.

    The booleans (``allow_flight``, ``expect_infeasible_problem``, ``warm_start``,
    ``verify``) must be ``True`` or ``False``; the ranges are :data:`FLOAT_RANGES`,
    :data:`INT_RANGES`, :data:`GRAVITY_NORM_RANGE` and :data:`HEIGHT_RANGE`.

    """

    mass: float = 50.0
    gravity: Tuple[float, float, float] = (0.0, 0.0, -9.81)
    dt: float = 0.1
    height_bounds: Tuple[float, float] = (0.4, 0.7)
    nominal_height: float = 0.7
    formulation: str = 'auto'
    positive_velocity_axis: Optional[Tuple[float, float, float]] = None
    allow_flight: bool = False
    cop_margin: float = 0.0
    friction_margin: float = 0.0
    cone_arithmetic: str = 'auto'
    max_surfaces: int = 32
    max_steps: int = 600
    max_iter: int = 500
    max_wall_time: float = 10.0
    tol: float = 1e-6
    constraint_tolerance: float = 1e-5
    linear_solver: str = 'mumps'
    mu_strategy: str = 'monotone'
    mu_init: float = 1e-2
    min_refinement_steps: int = 0
    alpha_for_y: str = 'full'
    mumps_pivot_order: int = 0
    mumps_scaling: int = 0
    mumps_permuting_scaling: int = 0
    expect_infeasible_problem: bool = True
    warm_start: bool = True
    verify: bool = True
    verify_tolerance: float = 1e-6
    # Online re-planning (giwc_planner.online)
    horizon: float = 0.0

    def __post_init__(self):
        """Check every field; raise :class:`ParameterError` naming the bad one."""
        for name, (low, high, low_in, high_in, unit) in FLOAT_RANGES.items():
            object.__setattr__(self, name, _check_real(
                name, getattr(self, name), low, high, low_in, high_in, unit))
        for name, (low, high) in INT_RANGES.items():
            object.__setattr__(self, name, _check_integer(name, getattr(self, name), low, high))
        if self.max_steps * self.dt > MAX_HORIZON_S:
            raise ParameterError(
                f'max_steps * dt must be <= {MAX_HORIZON_S:g} s (one day), got '
                f'{self.max_steps} * {self.dt!r} s')
        for name in BOOL_FIELDS:
            value = getattr(self, name)
            if not isinstance(value, bool):
                raise ParameterError(f'{name} must be true or false, got {value!r}')
        gravity = _real_tuple('gravity', self.gravity, 3, 'm/s^2')
        norm = math.sqrt(sum(g * g for g in gravity))
        if not GRAVITY_NORM_RANGE[0] <= norm <= GRAVITY_NORM_RANGE[1]:
            raise ParameterError(
                f'gravity must be 3 finite numbers of norm in [{GRAVITY_NORM_RANGE[0]:g}, '
                f'{GRAVITY_NORM_RANGE[1]:g}] m/s^2, got {self.gravity!r} (norm {norm:.6g})')
        object.__setattr__(self, 'gravity', gravity)
        bounds = _real_tuple('height_bounds', self.height_bounds, 2, 'm')
        if not (HEIGHT_RANGE[0] <= bounds[0] < bounds[1] <= HEIGHT_RANGE[1]):
            raise ParameterError(
                f'height_bounds must be (low, high) with {HEIGHT_RANGE[0]:g} <= low < high <= '
                f'{HEIGHT_RANGE[1]:g} [m], got {self.height_bounds!r}')
        object.__setattr__(self, 'height_bounds', bounds)
        choices = (('formulation', FORMULATION_CHOICES), ('mu_strategy', ('monotone', 'adaptive')),
                   ('alpha_for_y', ALPHA_FOR_Y_CHOICES),
                   ('cone_arithmetic', ('auto', 'float', 'exact')))
        for name, allowed in choices:
            if getattr(self, name) not in allowed:
                raise ParameterError(
                    f'{name} must be one of {allowed}, got {getattr(self, name)!r}')
        mumps = (('mumps_pivot_order', tuple(range(8)), 'an integer in 0..7'),
                 ('mumps_scaling', (-2, -1, 0, 1, 3, 4, 7, 8, 77), 'one of MUMPS ICNTL(8) values'),
                 ('mumps_permuting_scaling', tuple(range(8)), 'an integer in 0..7'))
        for name, allowed, text in mumps:
            value = getattr(self, name)
            if not _is_integer(value) or value not in allowed:
                raise ParameterError(f'{name} must be {text} {allowed}, got {value!r}')
            object.__setattr__(self, name, int(value))
        _check_linear_solver(self.linear_solver)
        axis = self.positive_velocity_axis
        if axis is not None:
            axis = _real_tuple('positive_velocity_axis', axis, 3, '-', 'null or ')
            if math.hypot(*axis) == 0.0:
                raise ParameterError(f'positive_velocity_axis must be null or 3 finite numbers,'
                                     f' not all 0, got {self.positive_velocity_axis!r}')
            object.__setattr__(self, 'positive_velocity_axis', axis)
        # Online re-planning (giwc_planner.online)
        horizon = self.horizon
        if isinstance(horizon, bool) or not isinstance(horizon, numbers.Real) \
                or not math.isfinite(horizon) or not 0.0 <= horizon <= MAX_HORIZON_S:
            raise ParameterError(f'horizon must be a finite number in [0, {MAX_HORIZON_S:g}] '
                                 f's (0: to the end of the sequence), got {horizon!r}')
        object.__setattr__(self, 'horizon', float(horizon))

    @property
    def gravity_norm(self) -> float:
        """Return ``|g|`` [m/s^2]."""
        return math.sqrt(sum(g * g for g in self.gravity))

    def with_overrides(self, overrides: Dict[str, Any]) -> 'PlannerSettings':
        """Return a copy with some fields replaced; unknown names raise ParameterError."""
        known = {f.name for f in fields(self)}
        unknown = sorted(set(overrides) - known)
        if unknown:
            raise ParameterError(f'unknown planner parameter(s) {unknown}; known: {sorted(known)}')
        return replace(self, **dict(overrides))  # __post_init__ checks and converts

    def to_dict(self) -> Dict[str, Any]:
        """Return the settings as plain Python values (tuples as lists)."""
        return {key: list(value) if isinstance(value, tuple) else value
                for key, value in asdict(self).items()}


def _interval(low: float, high: float, low_in: bool, high_in: bool) -> str:
    return f'{"[" if low_in else "("}{low:g}, {high:g}{"]" if high_in else ")"}'


def _is_integer(value: Any) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _check_real(name: str, value: Any, low: float, high: float, low_in: bool, high_in: bool,
                unit: str) -> float:
    """Return ``value`` as a float if it is a finite real in the interval, else raise."""
    interval = _interval(low, high, low_in, high_in)
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) \
        and math.isfinite(value)
    if ok:
        value = float(value)
        ok = (low <= value if low_in else low < value) \
            and (value <= high if high_in else value < high)
    if not ok:
        raise ParameterError(
            f'{name} must be a finite number in {interval} {unit}, got {value!r}')
    return value


def _check_integer(name: str, value: Any, low: int, high: int) -> int:
    """Return ``value`` as an int if it is an integer in ``[low, high]``, else raise."""
    if not _is_integer(value) or not low <= value <= high:
        raise ParameterError(f'{name} must be an integer in [{low}, {high}], got {value!r}')
    return int(value)


def _real_tuple(name: str, value: Any, size: int, unit: str,
                alternative: str = '') -> Tuple[float, ...]:
    """Return ``value`` as a tuple of ``size`` finite floats, else raise ParameterError."""
    try:
        items = tuple(value)
        ok = len(items) == size and all(
            isinstance(item, numbers.Real) and not isinstance(item, bool)
            and math.isfinite(item) for item in items)
    except TypeError:
        ok = False
    if not ok:
        raise ParameterError(
            f'{name} must be {alternative}{size} finite numbers [{unit}], got {value!r}')
    return tuple(float(item) for item in items)


# --- IPOPT linear solvers: probed once per process, in a subprocess ------------------------

#: Order in which the probe tries the candidates: a failing HSL solver can leave IPOPT in a
#: state where the next solver crashes the process (here, 'ma97' then 'mumps' segfaults),
#: so the HSL solvers, which fail where no HSL library is installed, come last.
_PROBE_ORDER = ('mumps', 'spral', 'pardiso', 'ma27', 'ma57', 'ma77', 'ma86', 'ma97')
assert set(_PROBE_ORDER) == set(LINEAR_SOLVER_CANDIDATES)
#: Timeout of one probe subprocess [s] (importing CasADi and 8 tiny solves take ~0.3 s).
PROBE_TIMEOUT_S = 60.0
_PROBE_PREFIX = 'giwc-linear-solver-probe'
# Run as ``python -c _PROBE_SCRIPT NAME...``: one line per solver, flushed before the next,
# so the parent knows which solver a crash interrupted; os._exit skips IPOPT's teardown.
_PROBE_SCRIPT = f"""
import os, sys
import casadi
x = casadi.MX.sym('x')
for name in sys.argv[1:]:
    print('{_PROBE_PREFIX} try', name, flush=True)
    ok = False
    try:
        solver = casadi.nlpsol('probe', 'ipopt', {{'x': x, 'f': (x - 1) ** 2}},
                               {{'print_time': False, 'ipopt.print_level': 0,
                                 'ipopt.sb': 'yes', 'ipopt.linear_solver': name}})
        solver(x0=0)
        ok = bool(solver.stats()['success'])
    except Exception:
        pass
    print('{_PROBE_PREFIX}', 'ok' if ok else 'no', name, flush=True)
os._exit(0)
"""
_LINE = re.compile(rf'^{_PROBE_PREFIX} (try|ok|no) ([a-z0-9_]+)$')
_PROBE_LOCK = threading.Lock()
#: Result of the probe, once it ran: the linear solvers this IPOPT build loads.
_available_linear_solvers: Optional[Tuple[str, ...]] = None


def parse_probe_output(text: str) -> Tuple[List[str], List[str]]:
    """
    Read the output of the linear-solver probe subprocess.

    Parameters
    ----------
    text : str
        Its standard output (IPOPT's own lines in it are ignored).

    Returns
    -------
    available : list of str
        Solvers that solved the test problem.
    tried : list of str
        Every solver the probe started, including one it crashed on (no result line).

    """
    available, tried = [], []
    for line in text.splitlines():
        match = _LINE.match(line.strip())
        if match:
            word, name = match.groups()
            if word == 'try':
                tried.append(name)
            elif word == 'ok':
                available.append(name)
    return available, tried


def _run_probe(names: Tuple[str, ...]) -> Tuple[List[str], List[str]]:
    """Probe ``names`` in one subprocess; return (available, tried), both empty on failure."""
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    try:
        result = subprocess.run([sys.executable, '-c', _PROBE_SCRIPT, *names],
                                capture_output=True, text=True, timeout=PROBE_TIMEOUT_S,
                                env=environment, check=False)
    except (OSError, subprocess.SubprocessError, ValueError):
        return [], []
    return parse_probe_output(result.stdout or '')


def available_linear_solvers() -> Tuple[str, ...]:
    """
    Return the IPOPT linear solvers that this IPOPT build loads (probed once per process).

    Each candidate of :data:`LINEAR_SOLVER_CANDIDATES` must create and solve a 1-variable
    CasADi ``nlpsol``. The probe runs in a subprocess (a failing solver can crash the
    process that tried it), normally one for all candidates; if it crashes on one, that one
    counts as unavailable and the rest are probed in another. ``'mumps'`` (CasADi's wheels
    ship it) is always in the result, also when the probe fails for any reason.

    Returns
    -------
    tuple of str
        Available solvers, in the order of :data:`LINEAR_SOLVER_CANDIDATES`.

    """
    global _available_linear_solvers
    with _PROBE_LOCK:
        if _available_linear_solvers is None:
            available = {'mumps'}
            remaining = _PROBE_ORDER
            while remaining:
                found, tried = _run_probe(remaining)
                if not tried:  # the probe itself failed: keep what is known
                    break
                available.update(name for name in found if name in remaining)
                remaining = tuple(name for name in remaining if name not in tried)
            _available_linear_solvers = tuple(
                name for name in LINEAR_SOLVER_CANDIDATES if name in available)
        return _available_linear_solvers


def _check_linear_solver(name: Any):
    if not isinstance(name, str):
        raise ParameterError(f'linear_solver must be a string, got {name!r}')
    if name == 'mumps':  # ships with CasADi: accepted without probing
        return
    available = available_linear_solvers()
    if name not in available:
        raise ParameterError(
            f'linear_solver {name!r} is not available in this IPOPT build; available: '
            f'{", ".join(available)} (candidates: {", ".join(LINEAR_SOLVER_CANDIDATES)})')


#: Default settings.
DEFAULTS = PlannerSettings()


def settings_from_parameters(parameters: Dict[str, Any],
                             base: PlannerSettings = None) -> PlannerSettings:
    """
    Build settings from flat parameters, ignoring names that are not planner settings.

    ``positive_velocity_axis`` may be given as an empty list or ``[0, 0, 0]`` for "none"
    (ROS parameters cannot be null).

    Raises
    ------
    ParameterError
        If a value is of the wrong type or out of its range (never TypeError or ValueError).

    """
    if not isinstance(parameters, dict):
        raise ParameterError(f'parameters must be a mapping, got {type(parameters).__name__}')
    known = {f.name for f in fields(PlannerSettings)}
    values = {key: value for key, value in parameters.items() if key in known}
    axis = values.get('positive_velocity_axis')
    if isinstance(axis, (list, tuple)) and all(
            isinstance(a, numbers.Real) and not isinstance(a, bool) for a in axis) \
            and not any(a != 0 for a in axis):
        values['positive_velocity_axis'] = None
    return (base or DEFAULTS).with_overrides(values)
