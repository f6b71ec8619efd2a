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
Sequence stamps: int nanoseconds in the core, ``builtin_interfaces/Time`` on the wire.

A contact sequence is identified by its stamp (the two halves of a sequence carry the same
one, :mod:`giwc_planner.formats.pairing` matches them by it). Stamps are exact ints [ns], never
floats; 0 means "unset" and is rejected. On the wire a stamp is ``(sec, nanosec)`` in canonical
form only: ``0 <= nanosec <= 999999999`` and ``0 <= sec <= 2147483647`` (int32), so every
stamp has one wire form and two halves pair only if they carry the same ``(sec, nanosec)``;
``(0 s, 2e9 ns)`` is not another spelling of ``(2 s, 0 ns)``, it is rejected.
"""

from typing import Any, Tuple

import numpy as np

from ..exceptions import EncodingError

#: Largest ``stamp_sec`` (``builtin_interfaces/Time.sec`` is int32).
MAX_STAMP_SEC = 2 ** 31 - 1

#: Nanoseconds per second.
NS_PER_S = 1_000_000_000


def is_int(value: Any) -> bool:
    """Return whether ``value`` is a Python or numpy integer (booleans are not)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_stamp_ns(stamp_ns: Any) -> int:
    """
    Check a sequence stamp and return it as an int.

    Parameters
    ----------
    stamp_ns : int
        Stamp [ns], ``1 <= stamp_ns <= MAX_STAMP_SEC * 1e9 + 999999999``.

    Returns
    -------
    int
        The stamp [ns].

    Raises
    ------
    EncodingError
        If the stamp is not an int, is zero (unset) or is out of range.

    """
    if not is_int(stamp_ns):
        raise EncodingError(f'stamp must be an int number of nanoseconds, got {stamp_ns!r}')
    stamp_ns = int(stamp_ns)
    if stamp_ns == 0:
        raise EncodingError('stamp out of range: 0 ns means unset; stamp every sequence')
    if not 0 < stamp_ns <= MAX_STAMP_SEC * NS_PER_S + NS_PER_S - 1:
        raise EncodingError(
            f'stamp out of range: {stamp_ns} ns is outside [1, {MAX_STAMP_SEC} s + 999999999 ns]')
    return stamp_ns


def split_stamp(stamp_ns: int) -> Tuple[int, int]:
    """
    Split a stamp into ``(sec, nanosec)`` as in ``builtin_interfaces/Time``.

    Parameters
    ----------
    stamp_ns : int
        Stamp [ns], checked by :func:`check_stamp_ns`.

    Returns
    -------
    tuple of int
        ``(sec, nanosec)`` with ``0 <= nanosec < 1e9``.

    """
    stamp_ns = check_stamp_ns(stamp_ns)
    return stamp_ns // NS_PER_S, stamp_ns % NS_PER_S


def join_stamp(sec: int, nanosec: int) -> int:
    """
    Return the stamp ``sec * 1e9 + nanosec`` [ns] of a canonical wire stamp, exactly.

    Parameters
    ----------
    sec : int
        ``builtin_interfaces/Time.sec`` [s], in ``[0, MAX_STAMP_SEC]``.
    nanosec : int
        ``builtin_interfaces/Time.nanosec`` [ns], in ``[0, 999999999]``.

    Returns
    -------
    int
        Stamp [ns], ``>= 1``.

    Raises
    ------
    EncodingError
        ``non-canonical stamp`` if ``nanosec`` is outside ``[0, 999999999]`` (or either
        part is not an integer), ``stamp out of range`` if ``sec`` is outside the int32
        range or the stamp is 0 (unset).

    """
    for label, value in (('sec', sec), ('nanosec', nanosec)):
        if not is_int(value):
            raise EncodingError(f'non-canonical stamp: {label} must be an int, got {value!r}')
    sec, nanosec = int(sec), int(nanosec)
    if not 0 <= nanosec < NS_PER_S:
        raise EncodingError(
            f'non-canonical stamp: nanosec {nanosec} must be in [0, {NS_PER_S - 1}] (carry '
            f'whole seconds into sec; stamp ({sec} s, {nanosec} ns))')
    if not 0 <= sec <= MAX_STAMP_SEC:
        raise EncodingError(
            f'stamp out of range: sec {sec} must be in [0, {MAX_STAMP_SEC}] (int32)')
    return check_stamp_ns(sec * NS_PER_S + nanosec)
