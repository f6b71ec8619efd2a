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
Deprecated location of the message conversions, kept for one release.

Import from :mod:`giwc_planner.ros.messages` instead; this module re-exports its public
functions (it imports rclpy message types, like its new home).
"""

import warnings

from .ros.messages import (decode_dims_message, decode_sequence_messages,  # noqa: F401
                           encode_sequence_messages)

warnings.warn('giwc_planner.messages moved to giwc_planner.ros.messages; the old path '
              'goes away in the next release', DeprecationWarning, stacklevel=2)
