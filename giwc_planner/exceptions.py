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
Exceptions raised by giwc_planner.

Every error the library raises on purpose derives from :class:`GiwcPlannerError`, so a caller
(the node, the CLI) can catch one class, report its message and keep running.
"""


class GiwcPlannerError(Exception):
    """
    Base class of every error raised on purpose by giwc_planner.

    The message is meant for a human: it names the offending value and what was expected.
    """


class ContactError(GiwcPlannerError):
    """A contact surface or contact schedule is malformed (sizes, friction, rotation, times)."""


class ConeError(GiwcPlannerError):
    """A wrench cone could not be computed or could not be verified."""


class EncodingError(GiwcPlannerError):
    """A contact-sequence message does not follow the documented encoding (msg_defs/)."""


class ScenarioError(GiwcPlannerError):
    """A scenario file is missing, is not valid YAML, or does not follow the scenario format."""


class ParameterError(GiwcPlannerError):
    """A planner parameter is out of its documented range."""


class RecordingError(GiwcPlannerError):
    """A bag cannot be recorded or repaired (unknown type, unwritable path, closed recorder)."""


class InfeasibleStanceError(GiwcPlannerError):
    """
    A stance cannot hold the robot statically, so no trajectory can exist.

    Attributes
    ----------
    stance_index : int
        Index of the culprit stance in the schedule.
    reason : str
        Short machine-readable reason, for example ``'static_infeasible'``.

    """

    def __init__(self, message: str, stance_index: int, reason: str = 'static_infeasible'):
        super().__init__(message)
        self.stance_index = stance_index
        self.reason = reason


class OcpFailed(GiwcPlannerError):
    """
    IPOPT did not return a converged, verified trajectory.

    Attributes
    ----------
    status : str
        Short word naming the failure (``'infeasible'``, ``'time_limit'``,
        ``'max_iterations'``, ``'solver_error'``, ``'not_verified'``).
    return_status : str
        IPOPT's own return status string.
    stats : dict
        CasADi solver statistics of the failed call.
    worst : dict
        Where the final iterate is worst: ``family`` (dynamics, giwc, height, boundary),
        ``step``, ``stance`` and ``violation``.

    """

    def __init__(self, message: str, status: str, return_status: str = '',
                 stats: dict = None, worst: dict = None):
        super().__init__(message)
        self.status = status
        self.return_status = return_status
        self.stats = stats or {}
        self.worst = worst or {}


def failure_status(error: BaseException) -> str:
    """
    Return the one-word status naming a failure, for ``planner_status`` and the CLI.

    ``OcpFailed`` and ``InfeasibleStanceError`` carry their own word (``'infeasible'``,
    ``'time_limit'``, ``'static_infeasible'``, ...); other errors map to the class.
    """
    if isinstance(error, OcpFailed):
        return error.status
    if isinstance(error, InfeasibleStanceError):
        return error.reason
    words = [(EncodingError, 'bad_input'), (ScenarioError, 'scenario_error'),
             (ParameterError, 'parameter_error'), (ContactError, 'contact_error'),
             (ConeError, 'cone_error')]
    for cls, word in words:
        if isinstance(error, cls):
            return word
    return 'internal_error'
