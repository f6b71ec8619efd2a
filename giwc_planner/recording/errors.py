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
Errors and warnings of the recording layer.

:class:`~giwc_planner.exceptions.RecordingError` (re-exported here) is raised on purpose;
:class:`RecordingWarning` reports what a recording could not do without stopping the
caller: a bag directory that retention could not remove, a bag that the exit safety net
could not finish.
"""

from ..exceptions import RecordingError

__all__ = ['RecordingError', 'RecordingWarning']


class RecordingWarning(UserWarning):
    """A recording step failed and was skipped (the recording itself goes on)."""
