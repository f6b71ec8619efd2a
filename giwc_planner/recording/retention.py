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
Retention of a recording directory: remove the oldest bags past a size or count bound.

The node applies retention at start-up, after finishing each bag and when its bag splits
(:class:`~giwc_planner.recording.sequence_recorder.SequenceRecorder`, through a
:class:`RetentionIndex`, which lists the directory only every :data:`RESCAN_EVERY` passes;
:func:`enforce_retention` lists it on every call). Only **our bag directories** directly
in the recording directory are counted and removed: a directory (not a symbolic link)
holding nothing but regular files named ``metadata.yaml``, ``metadata.yaml.tmp`` or
``<directory name>_<k>.mcap``, with at least one such .mcap file or a ``metadata.yaml``
whose ``storage_identifier`` is ``mcap``. Any other file or directory, anywhere, is never
touched, and a directory holding one is not ours. Age is the newest modification time of
a bag's files; the oldest go first. A bag in ``keep`` or still open in this process
(:func:`~giwc_planner.recording.open_bags.open_bag_paths`) is never removed, but it counts
toward both bounds.
"""

from dataclasses import dataclass
import os
import re
from typing import Iterable, List, Optional, Tuple
import warnings

from .bag_metadata import METADATA_FILENAME, STORAGE_IDENTIFIER
from .errors import RecordingError, RecordingWarning
from .limits import check_count, DEFAULT_RECORD_MAX_BAGS, DEFAULT_RECORD_MAX_BYTES
from .open_bags import open_bag_paths

_STORAGE_RE = re.compile(r'^[ ]*storage_identifier:[ ]*["\']?([^"\'\s]*)', re.MULTILINE)
_TEMPORARY = METADATA_FILENAME + '.tmp'
#: Longest metadata.yaml read to find the storage identifier [bytes].
_METADATA_READ_BYTES = 1 << 20
#: Passes of a :class:`RetentionIndex` between two full listings of the directory.
RESCAN_EVERY = 64


@dataclass(frozen=True)
class BagDirectory:
    """One of our bag directories: its path, total size [bytes] and age [ns since epoch]."""

    path: str
    size_bytes: int
    mtime_ns: int


def _our_files(path: str) -> Optional[List[os.DirEntry]]:
    """Return the entries of a bag directory of ours, or None when it is not one."""
    if os.path.islink(path) or not os.path.isdir(path):
        return None
    mcap_name = re.compile(re.escape(os.path.basename(path)) + r'_\d+\.mcap')
    try:
        with os.scandir(path) as scan:
            entries = list(scan)
    except OSError:
        return None
    has_mcap = has_metadata = False
    for entry in entries:
        if not entry.is_file(follow_symlinks=False):
            return None
        if mcap_name.fullmatch(entry.name):
            has_mcap = True
        elif entry.name == METADATA_FILENAME:
            has_metadata = True
        elif entry.name != _TEMPORARY:
            return None
    if has_metadata:
        storage = _storage_identifier(os.path.join(path, METADATA_FILENAME))
        if storage is not None and storage != STORAGE_IDENTIFIER:
            return None
        has_metadata = storage == STORAGE_IDENTIFIER
    return entries if has_mcap or has_metadata else None


def _storage_identifier(metadata_path: str) -> Optional[str]:
    """Return the storage identifier of a metadata.yaml, or None when unreadable."""
    try:
        with open(metadata_path, 'r', encoding='utf-8', errors='replace') as stream:
            text = stream.read(_METADATA_READ_BYTES)
    except OSError:
        return None
    match = _STORAGE_RE.search(text)
    return match.group(1) if match else None


def inspect_bag_directory(path: str) -> Optional[BagDirectory]:
    """
    Return size and age of a bag directory of ours, or None when it is not one.

    Parameters
    ----------
    path : str
        A directory.

    Returns
    -------
    BagDirectory or None
        See the module doc for what counts as ours.

    """
    entries = _our_files(path)
    if entries is None:
        return None
    size = mtime = 0
    for entry in entries:
        try:
            status = entry.stat(follow_symlinks=False)
        except OSError:
            continue
        size += status.st_size
        mtime = max(mtime, status.st_mtime_ns)
    return BagDirectory(os.path.abspath(path), size, mtime)


def list_bags(root: str) -> List[BagDirectory]:
    """
    List our bag directories directly in ``root``, oldest first.

    Parameters
    ----------
    root : str
        Recording directory; a missing one holds no bag.

    Returns
    -------
    list of BagDirectory
        Sorted by age, then by path.

    Raises
    ------
    RecordingError
        ``root`` exists but is not a readable directory.

    """
    if not os.path.lexists(root):
        return []
    try:
        with os.scandir(root) as scan:
            candidates = [entry.path for entry in scan
                          if entry.is_dir(follow_symlinks=False)]
    except OSError as error:
        raise RecordingError(f'cannot list recording directory {root}: {error}') from error
    bags = [bag for bag in map(inspect_bag_directory, candidates) if bag is not None]
    return sorted(bags, key=lambda bag: (bag.mtime_ns, bag.path))


def _remove_bag(path: str) -> bool:
    """Remove our files of a bag directory, then the directory; warn and return False."""
    entries = _our_files(path)
    if entries is None:
        return False
    try:
        for entry in entries:
            os.unlink(entry.path)
        os.rmdir(path)
    except OSError as error:
        warnings.warn(f'retention could not remove bag {path}: {error}', RecordingWarning)
        return False
    return True


def enforce_retention(root: str, max_bytes: int = DEFAULT_RECORD_MAX_BYTES,
                      max_bags: int = DEFAULT_RECORD_MAX_BAGS,
                      keep: Iterable[str] = ()) -> List[str]:
    """
    Remove the oldest bag directories of ``root`` until both bounds hold.

    Parameters
    ----------
    root : str
        Recording directory (the node's ``record_dir``).
    max_bytes : int
        Bound of the total size of our bags [bytes], default 2 GiB; 0: unbounded.
    max_bags : int
        Bound of the number of our bags, default 1000; 0: unbounded.
    keep : Iterable[str]
        Bag directories never to remove (the one being written), read after the listing;
        bags still open in this process are kept too.

    Returns
    -------
    list of str
        The removed bag directories, oldest first. A bag that cannot be removed is
        skipped with a :class:`~giwc_planner.recording.errors.RecordingWarning`.

    Raises
    ------
    RecordingError
        A bound is not an integer >= 0, or ``root`` is not a readable directory.

    """
    check_count('max_bytes', max_bytes)
    check_count('max_bags', max_bags)
    if not max_bytes and not max_bags:
        return []
    bags = list_bags(root)
    # Protected bags are read after the listing: a bag created while it ran is either not
    # listed or already registered as open (or in ``keep``, which may be lazy for that).
    return _trim(bags, max_bytes, max_bags, _protected(keep))[0]


def _protected(keep: Iterable[str]) -> set:
    """Return the real paths of ``keep`` and of the bags open in this process."""
    return {os.path.realpath(path) for path in list(keep) + open_bag_paths()}


def _trim(bags: List[BagDirectory], max_bytes: int, max_bags: int, protected: set,
          recheck: bool = False) -> Tuple[List[str], List[BagDirectory]]:
    """
    Remove the oldest of ``bags`` (oldest first) that are not protected until both bounds hold.

    With ``recheck`` (``bags`` may be stale) each bag is inspected again before it is
    removed; one that changed since (another program still writing it) is kept this time.

    Returns
    -------
    tuple
        The removed bag directories, oldest first, and the bags left (those that could not
        be removed included; those found gone are dropped and not counted), in order.

    """
    total = sum(bag.size_bytes for bag in bags)
    count = len(bags)
    removed, left = [], []
    for bag in bags:
        over = (max_bytes and total > max_bytes) or (max_bags and count > max_bags)
        if not over or os.path.realpath(bag.path) in protected:
            left.append(bag)
            continue
        if recheck:
            fresh = inspect_bag_directory(bag.path)
            if fresh is not None and fresh != bag:  # written since it was read
                left.append(fresh)
                total += fresh.size_bytes - bag.size_bytes
                continue
        if _remove_bag(bag.path):
            removed.append(bag.path)
            total -= bag.size_bytes
            count -= 1
        elif os.path.isdir(bag.path):
            left.append(bag)
        else:  # gone already (an index entry someone else removed): it does not count
            total -= bag.size_bytes
            count -= 1
    return removed, left


class RetentionIndex:
    """
    The retention of one recording directory, without reading every bag on every pass.

    The first pass, and every ``rescan_every``-th after it, lists the directory like
    :func:`enforce_retention` (about 90 ms for 1000 bags). The passes in between start from
    the bags left by the previous pass and read only the bags finished since (given by the
    caller), those open in this process and those that were open at the previous pass, and
    inspect a bag again before removing it (one that changed since it was read, another
    program's bag still being written, stays). Bags that another program adds to the
    directory or removes from it are counted from the next full pass. Not thread safe: one
    thread at a time.

    Parameters
    ----------
    root : str
        Recording directory.
    max_bytes, max_bags : int
        The bounds, as for :func:`enforce_retention`.
    rescan_every : int
        Passes between two full listings, at least 1 (1: every pass lists).

    Raises
    ------
    RecordingError
        A bound is not an integer >= 0, or ``rescan_every`` is not a positive integer.

    """

    def __init__(self, root: str, max_bytes: int = DEFAULT_RECORD_MAX_BYTES,
                 max_bags: int = DEFAULT_RECORD_MAX_BAGS, rescan_every: int = RESCAN_EVERY):
        self._root = os.path.abspath(os.fspath(root))
        self._max_bytes = check_count('max_bytes', max_bytes)
        self._max_bags = check_count('max_bags', max_bags)
        if isinstance(rescan_every, bool) or not isinstance(rescan_every, int) \
                or rescan_every < 1:
            raise RecordingError(f'rescan_every must be a positive integer, got '
                                 f'{rescan_every!r}')
        self._rescan_every = rescan_every
        self._passes = 0
        self._bags: Optional[List[BagDirectory]] = None
        self._watched: List[str] = []

    def enforce(self, keep: Iterable[str] = (), finished: Iterable[str] = ()) -> List[str]:
        """
        Apply the bounds; return the removed bag directories, oldest first.

        Parameters
        ----------
        keep : Iterable[str]
            Bag directories never to remove, read after the bags are gathered (see
            :func:`enforce_retention`).
        finished : Iterable[str]
            Bag directories of ``root`` finished since the previous pass.

        Raises
        ------
        RecordingError
            ``root`` is not a readable directory (on a full pass).

        """
        if not self._max_bytes and not self._max_bags:
            return []
        mine = [os.path.abspath(path) for path in open_bag_paths()]
        mine = [path for path in mine if os.path.dirname(path) == self._root]
        listed = self._bags is None or self._passes % self._rescan_every == 0
        if listed:
            bags = list_bags(self._root)
        else:
            known = {bag.path: bag for bag in self._bags}
            for path in {os.path.abspath(p) for p in finished} | set(mine) | set(self._watched):
                bag = inspect_bag_directory(path)
                if bag is None:
                    known.pop(path, None)
                else:
                    known[bag.path] = bag
            bags = sorted(known.values(), key=lambda bag: (bag.mtime_ns, bag.path))
        self._passes += 1
        self._watched = mine
        removed, self._bags = _trim(bags, self._max_bytes, self._max_bags, _protected(keep),
                                    recheck=not listed)
        return removed
