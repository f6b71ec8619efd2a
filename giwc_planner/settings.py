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
override a subset (:data:`SCENARIO_KEYS`).
"""

from dataclasses import asdict, dataclass, fields, replace
import math
from typing import Any, Dict, Optional, Tuple

import yaml

from .exceptions import ParameterError

#: Constraint formulations of the optimal control problem.
FORMULATIONS = ('face', 'contact_wrench', 'span')
#: Values of the ``formulation`` parameter: a formulation, or ``'auto'`` for the hybrid
#: (:mod:`giwc_planner.ocp.formulations.hybrid`).
FORMULATION_CHOICES = ('auto',) + FORMULATIONS
#: IPOPT's values of ``alpha_for_y`` (step size of the constraint multipliers).
ALPHA_FOR_Y_CHOICES = ('primal', 'bound-mult', 'min', 'max', 'full', 'min-dual-infeas',
                       'safer-min-dual-infeas', 'primal-and-full', 'dual-and-full',
                       'acceptor')


@dataclass(frozen=True)
class PlannerSettings:
    """
    Parameters of the CoM planner.

    Attributes
    ----------
    mass : float
        Robot mass [kg] (seed Table 1: 50).
    gravity : tuple of float
        Gravity vector in the planning frame [m/s^2].
    dt : float
        Integration step of the explicit Euler double integrator [s].
    height_bounds : tuple of float
        CoM height band ``(low, high)`` [m] above the lowest active contact center.
    nominal_height : float
        Height [m] above the lowest initial contact of the default start.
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
        support). Margins in the plan are measured in the shrunk cones.
    friction_margin : float
        Fraction of every friction coefficient kept in reserve [-]: the problem uses
        ``mu (1 - friction_margin)``.
    cone_arithmetic : str
        ``'auto'``, ``'float'`` or ``'exact'`` (see :func:`giwc_planner.cones.giwc.compute_giwc`).
    max_surfaces : int
        Largest number of surfaces accepted in one sequence.
    max_steps : int
        Largest horizon accepted, in steps.
    max_iter : int
        IPOPT iteration limit.
    max_wall_time : float
        IPOPT wall-time limit per solve [s].
    tol : float
        IPOPT convergence tolerance.
    constraint_tolerance : float
        Largest constraint violation accepted in a returned plan (scaled units: body
        weight for wrenches, m and m/s for states).
    linear_solver : str
        IPOPT linear solver (``'mumps'`` ships with CasADi's wheels).
    mu_strategy : str
        IPOPT barrier update, ``'monotone'`` or ``'adaptive'``.
    mu_init : float
        IPOPT's initial barrier parameter (IPOPT's default is 0.1). The initial guess is
        the problem without its contact rows (:mod:`giwc_planner.ocp.initial_guess`), close to
        the optimum, so a smaller start saves barrier iterations: 1e-2 takes 2 to 5 fewer
        iterations on 6 of the 9 scenarios and none more.
    min_refinement_steps : int
        IPOPT's minimum iterative-refinement steps per linear solve (IPOPT's default is 1).
        With 0, IPOPT still refines when the residual of a solve is too large
        (``residual_ratio_max``), and skips the extra back-solve otherwise: 10-15 % of
        the solve time here.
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

    def __post_init__(self):
        """Check every field; raise :class:`ParameterError` naming the bad one."""
        def positive(name):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ParameterError(f'{name} must be a finite number > 0, got {value!r}')
        for name in ('mass', 'dt', 'nominal_height', 'max_wall_time', 'tol',
                     'constraint_tolerance', 'mu_init', 'verify_tolerance'):
            positive(name)
        if self.verify_tolerance > 0.1:
            raise ParameterError(f'verify_tolerance must be in (0, 0.1] body weights, got '
                                 f'{self.verify_tolerance!r}')
        for name in ('max_surfaces', 'max_steps', 'max_iter'):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ParameterError(f'{name} must be an integer >= 1, got {value!r}')
        for name in ('cop_margin', 'friction_margin'):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0.0:
                raise ParameterError(f'{name} must be a finite number >= 0, got {value!r}')
        if self.friction_margin >= 1.0:
            raise ParameterError(f'friction_margin must be < 1 (a fraction of mu), got '
                                 f'{self.friction_margin!r}')
        object.__setattr__(self, 'cop_margin', float(self.cop_margin))
        object.__setattr__(self, 'friction_margin', float(self.friction_margin))
        if not isinstance(self.min_refinement_steps, int) \
                or isinstance(self.min_refinement_steps, bool) or self.min_refinement_steps < 0:
            raise ParameterError(f'min_refinement_steps must be an integer >= 0, got '
                                 f'{self.min_refinement_steps!r}')
        gravity = tuple(float(g) for g in self.gravity)
        if len(gravity) != 3 or not all(math.isfinite(g) for g in gravity) \
                or math.hypot(*gravity) == 0.0:
            raise ParameterError(f'gravity must be 3 finite numbers, not all 0, got '
                                 f'{self.gravity!r}')
        object.__setattr__(self, 'gravity', gravity)
        bounds = tuple(float(b) for b in self.height_bounds)
        if len(bounds) != 2 or not all(math.isfinite(b) for b in bounds) \
                or not bounds[0] < bounds[1]:
            raise ParameterError(f'height_bounds must be (low, high) with low < high [m], got '
                                 f'{self.height_bounds!r}')
        object.__setattr__(self, 'height_bounds', bounds)
        if self.formulation not in FORMULATION_CHOICES:
            raise ParameterError(f'formulation must be one of {FORMULATION_CHOICES}, got '
                                 f'{self.formulation!r}')
        if self.mu_strategy not in ('monotone', 'adaptive'):
            raise ParameterError("mu_strategy must be 'monotone' or 'adaptive', got "
                                 f'{self.mu_strategy!r}')
        if self.alpha_for_y not in ALPHA_FOR_Y_CHOICES:
            raise ParameterError(f'alpha_for_y must be one of {ALPHA_FOR_Y_CHOICES}, got '
                                 f'{self.alpha_for_y!r}')
        if self.mumps_pivot_order not in range(8):
            raise ParameterError(f'mumps_pivot_order must be an integer in 0..7, got '
                                 f'{self.mumps_pivot_order!r}')
        if self.mumps_scaling not in (-2, -1, 0, 1, 3, 4, 7, 8, 77):
            raise ParameterError(f'mumps_scaling must be one of MUMPS ICNTL(8) values, got '
                                 f'{self.mumps_scaling!r}')
        if self.mumps_permuting_scaling not in range(8):
            raise ParameterError(f'mumps_permuting_scaling must be an integer in 0..7, got '
                                 f'{self.mumps_permuting_scaling!r}')
        if self.cone_arithmetic not in ('auto', 'float', 'exact'):
            raise ParameterError("cone_arithmetic must be 'auto', 'float' or 'exact', got "
                                 f'{self.cone_arithmetic!r}')
        axis = self.positive_velocity_axis
        if axis is not None:
            axis = tuple(float(a) for a in axis)
            if len(axis) != 3 or not all(math.isfinite(a) for a in axis) \
                    or math.hypot(*axis) == 0.0:
                raise ParameterError(f'positive_velocity_axis must be null or 3 finite numbers,'
                                     f' not all 0, got {self.positive_velocity_axis!r}')
            object.__setattr__(self, 'positive_velocity_axis', axis)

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
        values = dict(overrides)
        for key in ('gravity', 'height_bounds', 'positive_velocity_axis'):
            if key in values and values[key] is not None:
                values[key] = tuple(values[key])
        return replace(self, **values)

    def to_dict(self) -> Dict[str, Any]:
        """Return the settings as plain Python values (tuples as lists)."""
        return {key: list(value) if isinstance(value, tuple) else value
                for key, value in asdict(self).items()}


#: Default settings.
DEFAULTS = PlannerSettings()


def load_parameters_file(path: str) -> Dict[str, Any]:
    """
    Read the ``ros__parameters`` of a ROS 2 parameters file (``config/planner.yaml``).

    The first node entry (for example ``planner_node`` or ``/**``) is used.

    Raises
    ------
    ParameterError
        If the file cannot be read or has no ``ros__parameters``.

    """
    try:
        with open(path, encoding='utf-8') as stream:
            document = yaml.safe_load(stream)
    except (OSError, yaml.YAMLError) as err:
        raise ParameterError(f'cannot read parameters file {path}: {err}') from err
    if isinstance(document, dict):
        for entry in document.values():
            if isinstance(entry, dict) and isinstance(entry.get('ros__parameters'), dict):
                return dict(entry['ros__parameters'])
    raise ParameterError(f'{path}: no "<node>: ros__parameters:" mapping found')


def settings_from_parameters(parameters: Dict[str, Any],
                             base: PlannerSettings = None) -> PlannerSettings:
    """
    Build settings from flat parameters, ignoring names that are not planner settings.

    ``positive_velocity_axis`` may be given as an empty list or ``[0, 0, 0]`` for "none"
    (ROS parameters cannot be null).
    """
    known = {f.name for f in fields(PlannerSettings)}
    values = {key: value for key, value in parameters.items() if key in known}
    axis = values.get('positive_velocity_axis')
    if axis is not None and (len(axis) == 0 or not any(float(a) for a in axis)):
        values['positive_velocity_axis'] = None
    return (base or DEFAULTS).with_overrides(values)
