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
Continuous re-planning: one bag per contact sequence, split into files by size.

:class:`SequenceRecorder` keeps one :class:`~giwc_planner.recording.recorder.BagRecorder`
open for the sequence being re-planned (or, while there is none, one for rejected inputs:
see :meth:`SequenceRecorder.write_rejected`). :meth:`SequenceRecorder.begin` opens the bag of a
new sequence and records its inputs once, in arrival order; every re-plan then adds its
state (``com_state``), outputs and statuses with :meth:`SequenceRecorder.write`. When a
file reaches ``split_bytes`` the bag goes on in ``<bag>_<k+1>.mcap`` in the same
directory, listed in ``metadata.yaml``'s ``relative_file_paths`` and ``files``: rosbag2's
own split layout, which ``ros2 bag`` and ``rosbags`` read as one bag. Retention
runs at start-up, after each finished bag and after each split.

Finishing a bag (summary, ``metadata.yaml``, two fsyncs) and the retention pass after it
(:class:`~giwc_planner.recording.retention.RetentionIndex`: it reads every bag directory,
about 90 ms with 1000 bags, at start-up and every 64 passes) run on the recorder's
*finisher* thread, so :meth:`SequenceRecorder.begin` returns once the new bag is open: the
caller (the node's executor) never waits for them. :meth:`SequenceRecorder.end`,
:meth:`SequenceRecorder.sync` and :meth:`SequenceRecorder.close` wait for every finish
queued so far; a bag waiting to be finished is still registered as open, so the exit
safety net (:mod:`~giwc_planner.recording.open_bags`) finishes it too, and retention never
removes it. A finish that fails is raised by the next ``end``, ``sync`` or ``close``, or
handed over by :meth:`SequenceRecorder.take_errors`, once.

Bag directories are named ``<label>_<UTC %Y%m%dT%H%M%S>_<ns within the second, 9 digits>``
in the recording directory (``_2``, ``_3``, ... appended when that name exists).
"""

import os
import threading
import time
from typing import Hashable, Iterable, List, NamedTuple, Optional, Sequence, Tuple

from .bag_metadata import DEFAULT_QOS
from .errors import RecordingError
from .io_thread import Call, IoThread, IoThreadStopped
from .limits import RecordingLimits
from .recorder import BagRecorder
from .retention import RetentionIndex


class _RejectedKey:
    """The key of the bag of rejected inputs (no sequence's key equals it)."""

    def __repr__(self) -> str:
        return 'REJECTED_KEY'


#: :attr:`SequenceRecorder.key` while the open bag holds only rejected inputs.
REJECTED_KEY = _RejectedKey()

#: Longest time a bag of rejected inputs takes new ones [s] (the next rejected input opens a
#: new bag, so a long flood leaves bags that retention can remove by age).
REJECTED_BAG_S = 60.0

#: Finisher calls (a bag's finish, a retention pass) that may wait at once before a new one
#: waits for the oldest, and that wait's bound [s].
MAX_PENDING, PENDING_WAIT_S = 4, 10.0


def _wait_or_run(call: Call) -> None:
    """Wait for a finisher call; run it here if the finisher stopped before running it."""
    try:
        call.wait()
    except IoThreadStopped:  # queued as close() stopped the finisher (a signal handler's)
        call.function(*call.args)


def _ran(call: Call) -> bool:
    """Return whether a finisher call ran (not cancelled by a stopped finisher)."""
    return call.done and not isinstance(call.error, IoThreadStopped)


class InputMessage(NamedTuple):
    """An input message of a sequence, as received."""

    #: Topic, for example ``'/contact_sequence'``.
    topic: str
    #: Type, ``pkg/msg/Type``.
    type_name: str
    #: CDR payload.
    data: bytes
    #: Receive (log) time [ns].
    log_time_ns: int
    #: Offered QoS YAML of its publisher; None: reliable, volatile, keep last 10.
    qos_profiles_yaml: Optional[str] = None
    #: Publish time [ns]; None: the log time.
    publish_time_ns: Optional[int] = None


def new_bag_path(root: str, label: str = 'run', now_ns: Optional[int] = None) -> str:
    """
    Return a new, not existing bag directory path in ``root`` (not created).

    Parameters
    ----------
    root : str
        Recording directory.
    label : str
        Name prefix; characters other than letters, digits, ``-`` and ``_`` become ``_``.
    now_ns : int, optional
        Wall time [ns since the epoch]; defaults to now.

    Returns
    -------
    str
        ``<root>/<label>_<UTC date-time>_<ns>`` (see the module doc).

    """
    now_ns = time.time_ns() if now_ns is None else now_ns
    stamp = time.strftime('%Y%m%dT%H%M%S', time.gmtime(now_ns // 1_000_000_000))
    safe = ''.join(c if c.isalnum() or c in '-_' else '_' for c in str(label)) or 'run'
    base = os.path.join(os.path.abspath(root), f'{safe}_{stamp}_{now_ns % 1_000_000_000:09d}')
    path, suffix = base, 1
    while os.path.lexists(path):
        suffix += 1
        path = f'{base}_{suffix}'
    return path


class SequenceRecorder:
    """
    Record a stream of sequences and their re-plans, one bag per sequence.

    Thread safe; use as a context manager or call :meth:`close`. Finished bags are closed
    and retention applied on a thread of the recorder's own (see the module doc).

    Parameters
    ----------
    root : str
        Recording directory, created when missing.
    limits : RecordingLimits, optional
        Message cap, excerpt size, split size and retention bounds; defaults to
        :class:`RecordingLimits` () (1 MiB, 256 B, 64 MiB, 2 GiB, 1000 bags).
    storage_preset : str
        See :class:`BagRecorder`.

    Raises
    ------
    RecordingError
        The recording directory cannot be created or listed.

    """

    def __init__(self, root: str, limits: Optional[RecordingLimits] = None,
                 storage_preset: str = 'none'):
        self._root = os.path.abspath(os.fspath(root))
        self._limits = RecordingLimits() if limits is None else limits
        self._storage_preset = storage_preset
        self._lock = threading.RLock()
        self._bag: Optional[BagRecorder] = None
        self._key: Optional[Hashable] = None
        self._file_count = 0
        self._closed = False
        #: The bag directory being created by :meth:`_open_bag` (kept by retention).
        self._opening: Optional[str] = None
        self._rejected_since = 0.0  # time.monotonic() the bag of rejected inputs opened
        self._pending: List[Call] = []
        self._errors: List[str] = []
        self._errors_lock = threading.Lock()
        try:
            os.makedirs(self._root, exist_ok=True)
        except OSError as error:
            raise RecordingError(f'cannot create recording directory {self._root}: '
                                 f'{error}') from error
        #: Bag directories removed by the latest retention pass (start-up, end, split).
        self.last_removed: List[str] = []
        self._retention = RetentionIndex(self._root, self._limits.max_bytes,
                                         self._limits.max_bags)
        self._enforce_retention(())
        self._finisher = IoThread(f'finisher {os.path.basename(self._root)}')  # last: no leak

    @property
    def root(self) -> str:
        """Return the recording directory."""
        return self._root

    @property
    def limits(self) -> RecordingLimits:
        """Return the size bounds."""
        return self._limits

    @property
    def bag(self) -> Optional[BagRecorder]:
        """Return the open bag, the current sequence's or that of rejected inputs; or None."""
        return self._bag

    @property
    def key(self) -> Optional[Hashable]:
        """Return the open bag's key: its sequence's, :data:`REJECTED_KEY`, or None."""
        return self._key if self._bag is not None else None

    def __enter__(self) -> 'SequenceRecorder':
        """Return the recorder."""
        return self

    def __exit__(self, exc_type, exc_value, traceback) -> None:
        """Finish every bag (:meth:`close`)."""
        self.close()

    def begin(self, key: Hashable, label: str, inputs: Iterable[InputMessage] = (),
              now_ns: Optional[int] = None) -> bool:
        """
        Make ``key``'s bag the current one; open it and record ``inputs`` when it is new.

        The bag open before (a sequence's or the rejected inputs') is then queued to be
        finished on the finisher thread; this call does not wait for it.

        Parameters
        ----------
        key : Hashable
            Identity of the sequence, for example its stamp [ns]; the same key again (a
            re-plan) keeps the open bag and ignores ``inputs``.
        label : str
            Bag name prefix, for example ``'seq_<stamp>'``.
        inputs : Iterable[InputMessage]
            The sequence's input messages, written in log-time (arrival) order.
        now_ns : int, optional
            Wall time for the bag name [ns]; defaults to now.

        Returns
        -------
        bool
            True when a new bag was opened.

        Raises
        ------
        RecordingError
            Closed recorder, a bag that cannot be created, or a bad input.

        """
        with self._lock:
            if self._closed:
                raise RecordingError(f'sequence recorder of {self._root} is closed')
            if self._bag is not None and self._key == key:
                return False
            previous, self._bag, self._key = self._bag, None, None
            try:
                bag = self._open_bag(label, now_ns)
                self._bag, self._key, self._file_count = bag, key, bag.file_count
                items = list(inputs)
                for item in items:
                    bag.add_topic(item.topic, item.type_name, item.qos_profiles_yaml)
                bag.write_batch([(item.topic, item.data, item.log_time_ns,
                                  item.publish_time_ns) for item in items])
                self._after_write()
            finally:
                # Queued once the new bag is written: the finisher thread's work (and its
                # hold of the GIL) never delays the caller's.
                if previous is not None:
                    self._finish_later(previous)
            return True

    def write(self, topic: str, type_name: str, data: bytes, log_time_ns: int,
              publish_time_ns: Optional[int] = None,
              qos_profiles_yaml: Optional[str] = None,
              key: Optional[Hashable] = None) -> bool:
        """
        Record one message of the current sequence (a state, an output, a status).

        Parameters
        ----------
        topic : str
            Topic; declared on first use with ``type_name`` and ``qos_profiles_yaml``.
        type_name : str
            Type, ``pkg/msg/Type``.
        data : bytes
            CDR payload.
        log_time_ns : int
            Log time [ns].
        publish_time_ns : int, optional
            Publish time [ns]; defaults to the log time.
        qos_profiles_yaml : str, optional
            Offered QoS YAML; None: reliable, volatile, keep last 10.
        key : Hashable, optional
            Write only if the open bag is this sequence's (checked under the lock, so a
            concurrent :meth:`begin` cannot send it to the next sequence's bag).

        Returns
        -------
        bool
            True when written in full; False when only an excerpt was (too large), or when
            ``key`` is not the open bag's (nothing written).

        Raises
        ------
        RecordingError
            No sequence open (call :meth:`begin`), or the write failed.

        """
        with self._lock:
            if key is not None and (self._bag is None or self._key != key):
                return False
            bag = self._current()
            bag.add_topic(topic, type_name,
                          DEFAULT_QOS if qos_profiles_yaml is None else qos_profiles_yaml)
            written = bag.write(topic, data, log_time_ns, publish_time_ns)
            self._after_write()
            return written

    def write_rejected(self, topic: str, type_name: str, data: bytes, log_time_ns: int,
                       reason: str, stamp_ns: Optional[int] = None,
                       label: str = 'rejected') -> str:
        """
        Record a rejected input as an excerpt (see :meth:`BagRecorder.write_rejected`).

        It goes into the current sequence's bag when one is open, else into the bag of the
        rejected inputs (named with ``label``; :attr:`key` is then :data:`REJECTED_KEY`).
        That bag stays open for the rejected inputs that follow, until a sequence's bag
        opens (:meth:`begin`), :meth:`end`, or :data:`REJECTED_BAG_S` after it opened (the
        next one then opens another): a flood of bad messages fills a bag a minute
        instead of making a bag each, which would push every earlier bag out through
        retention. (The node also bounds the excerpts' rate and number.)

        Returns
        -------
        str
            The bag directory it went to.

        Raises
        ------
        RecordingError
            Closed recorder or a failed write.

        """
        return self.write_rejected_inputs([(topic, type_name, data, log_time_ns)], reason,
                                          stamp_ns, label)

    def write_rejected_inputs(self, items: Sequence[Tuple[str, str, bytes, int]],
                              reason: str, stamp_ns: Optional[int] = None,
                              label: str = 'rejected') -> str:
        """
        Record the inputs rejected together (a sequence's two halves) in one bag.

        Parameters
        ----------
        items : sequence of tuple
            ``(topic, type_name, data, log_time_ns)`` of each input, in log-time order.
        reason, stamp_ns, label
            As for :meth:`write_rejected`.

        Returns
        -------
        str
            The bag directory they went to: the current sequence's, else the bag of the
            rejected inputs (see :meth:`write_rejected`).

        Raises
        ------
        RecordingError
            Closed recorder or a failed write.

        """
        with self._lock:
            if self._closed:
                raise RecordingError(f'sequence recorder of {self._root} is closed')
            if self._key is REJECTED_KEY and \
                    time.monotonic() - self._rejected_since > REJECTED_BAG_S:
                self._retire()  # a long flood: bags of a minute each, removable by age
            if self._bag is None:  # the rejected inputs' own bag, open until begin() or end()
                bag = self._open_bag(label, None)
                self._bag, self._key, self._file_count = bag, REJECTED_KEY, bag.file_count
                self._rejected_since = time.monotonic()
            for topic, type_name, data, log_time_ns in items:
                self._bag.write_rejected(topic, type_name, data, log_time_ns, reason,
                                         stamp_ns)
            # Their chunk goes to the file at once (no fsync): a crash (kill -9) then loses
            # none of them. No status flushes a bag of rejected inputs, and a chunk of
            # excerpts, at their size and rate (ros.run_recording.EXCERPT_RATE), would take
            # minutes to fill.
            self._bag.flush(sync=False)
            self._after_write()
            return self._bag.path

    def flush(self) -> None:
        """Push the current bag to disk (see :meth:`BagRecorder.flush`); no bag: nothing."""
        with self._lock:
            if self._bag is not None:
                self._bag.flush()

    def end(self, wait: bool = True) -> List[str]:
        """
        Finish the open bag (a sequence's or the rejected inputs'), then apply retention.

        Parameters
        ----------
        wait : bool
            Wait for the finish and for every one queued before it (default); False
            only queues it (see :meth:`take_errors`).

        Returns
        -------
        list of str
            With ``wait``, the bag directories retention removed after this bag (never
            that bag itself); else an empty list.

        Raises
        ------
        RecordingError
            With ``wait``: a bag could not be finished (it is not retried), or retention
            could not list the directory.

        """
        with self._lock:
            call = self._retire()
        if not wait:
            return []
        self.sync()
        return (call.result or []) if call is not None else []

    def sync(self) -> None:
        """
        Wait until every bag retired so far is finished and retention has run after it.

        Raises
        ------
        RecordingError
            The oldest failure not yet raised or handed over by :meth:`take_errors`
            (the others stay for them).

        """
        with self._lock:
            pending = list(self._pending)  # another thread's sync waits for them too
        for call in pending:
            _wait_or_run(call)
        with self._lock:
            self._drop_done(pending)
        with self._errors_lock:
            error = self._errors.pop(0) if self._errors else None
        if error is not None:  # the others stay for take_errors() or the next sync()
            raise RecordingError(error)

    def take_errors(self) -> List[str]:
        """Return the failures of the finisher thread not yet handed over, and forget them."""
        with self._errors_lock:
            errors, self._errors = self._errors, []
        return errors

    def close(self) -> List[str]:
        """
        Finish the current bag and every retired one (idempotent).

        Returns
        -------
        list of str
            What the retention pass after the current bag removed.

        Raises
        ------
        RecordingError
            As :meth:`sync`.

        """
        with self._lock:
            call = self._retire()
            self._closed = True
        try:
            self.sync()
        finally:
            self._finisher.stop()
        return (call.result or []) if call is not None else []

    def _current(self) -> BagRecorder:
        """Return the open sequence's bag, else raise RecordingError."""
        if self._bag is None or self._key is REJECTED_KEY:
            raise RecordingError('no sequence bag is open; call begin() first')
        return self._bag

    def _open_bag(self, label: str, now_ns: Optional[int]) -> BagRecorder:
        """Create a bag directory in the recording directory."""
        limits = self._limits
        path = new_bag_path(self._root, label, now_ns)
        self._opening = path  # before the directory exists: retention keeps it
        try:
            return BagRecorder(path, self._storage_preset,
                               max_message_bytes=limits.max_message_bytes,
                               split_bytes=limits.split_bytes,
                               excerpt_bytes=limits.excerpt_bytes)
        finally:
            self._opening = None  # registered as open by now (or not created)

    def _retire(self) -> Optional[Call]:
        """Detach the current bag and queue its finish (call with the lock held)."""
        bag, self._bag, self._key = self._bag, None, None
        return None if bag is None else self._finish_later(bag)

    def _finish_later(self, bag: BagRecorder) -> Call:
        """Queue ``bag``'s finish and the retention pass after it on the finisher thread."""
        return self._queue(self._finish, bag)

    def _queue(self, function, *args) -> Call:
        """
        Queue ``function(*args)`` on the finisher thread and return its call.

        Calls that ran are forgotten here (their failures are kept by :meth:`_report`).
        With :data:`MAX_PENDING` calls still waiting, the caller first waits for the
        oldest: a flood of new bags is slowed down to the disk's pace instead of piling up
        open bags, each with its file and thread. If the oldest has not ended within
        :data:`PENDING_WAIT_S` (a stuck disk), the call runs in the caller (a bag's finish
        waits at most its close timeout).
        """
        with self._lock:
            self._drop_done()
            oldest = self._pending[0] if len(self._pending) >= MAX_PENDING else None
        if oldest is not None:
            try:
                oldest.wait(PENDING_WAIT_S)
            except TimeoutError:  # a stuck finisher: no more queued behind it, run it here
                call = Call(function, args)
                call.run()
                return call
            except IoThreadStopped:
                pass
        call = self._finisher.submit(function, *args)
        with self._lock:
            self._pending.append(call)
        return call

    def _drop_done(self, waited: Iterable[Call] = ()) -> None:
        """Forget the pending calls that ran, and ``waited`` (call with the lock held)."""
        waited = {id(call) for call in waited}
        self._pending = [call for call in self._pending
                         if id(call) not in waited and not _ran(call)]

    def _finish(self, bag: BagRecorder) -> List[str]:
        """Finish ``bag``, then apply retention (on the finisher thread; never raises)."""
        try:
            if not bag.close() and not bag.finished:  # a finished one raised its failure
                self._report(f'bag {bag.path} was not finished in time')
        except RecordingError as error:
            self._report(str(error))
        return self._retention_pass((bag.path,), (bag.path,))

    def _retention_pass(self, keep, finished=()) -> List[str]:
        """Apply retention keeping ``keep``, reporting a failure instead of raising it."""
        try:
            return self._enforce_retention(keep, finished)
        except RecordingError as error:
            self._report(str(error))
            return []

    def _report(self, text: str) -> None:
        """Keep a failure of the finisher thread for :meth:`sync` or :meth:`take_errors`."""
        with self._errors_lock:
            self._errors.append(text)

    def _after_write(self) -> None:
        """Apply retention (on the finisher thread) when the current bag went on in a new file."""
        if self._bag is not None and self._bag.file_count != self._file_count:
            self._file_count = self._bag.file_count
            self._queue(self._retention_pass, ())

    def _kept(self, keep) -> Iterable[str]:
        """Yield ``keep`` and the bag being opened, when retention asks (after listing)."""
        yield from keep
        opening = self._opening
        if opening is not None:
            yield opening

    def _enforce_retention(self, keep, finished=()) -> List[str]:
        """Apply the retention bounds, keeping ``keep``; remember what was removed."""
        self.last_removed = self._retention.enforce(self._kept(keep), finished)
        return self.last_removed
