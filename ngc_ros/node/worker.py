"""The node's threading: the subscription hands frames over, one worker thread ticks.

Three threads touch the node: the executor (subscription, timer), the worker, and
whoever destroys the node. The pieces, in the order a frame meets them:

:class:`FrameInbox`
    The subscription callback must stay cheap so that no frame is lost while the model
    runs, so it only decodes each message and appends it here; the worker drains them
    all in arrival order and runs one pipeline tick on them (every frame feeds the
    core's buffer, then one inference per body: latest frame wins). The inbox is
    bounded by what a tick can use (a body's buffer keeps no more frames): when ticks
    stop (a timer on a paused /clock) or fall behind, the oldest messages are dropped
    and counted, so memory stays bounded in every tick mode and clock.
:class:`TickWorker`
    A plain thread that runs the tick after each wake (by each frame, ``tick_mode:
    every_frame``, or by the node's timer, ``tick_mode: timer``) and the diagnostics
    report periodically on the steady clock, so the core is only ever touched from
    one thread. Why not a guard condition on the executor: while the worker callback
    group is busy with a tick, a guard condition triggered by the next frame stays
    ready and rclpy's executor spins on it, using most of a core; a thread waiting on a
    threading.Event costs nothing while idle. The executor then runs only cheap
    callbacks: spin the node with a SingleThreadedExecutor (a MultiThreadedExecutor's
    pool beside the worker stalled ticks for seconds on a small machine; see
    docs/benchmark.md).
:class:`InternalErrorLog`
    No job can end the worker: an exception escaping a tick or a report goes to the
    node, which counts it (``internal_errors`` in /diagnostics, which turn ERROR),
    forgets the bodies the failed tick was working on (their next frames start
    afresh, so one poisoned buffer cannot fail every later tick) and logs it here. The
    first exception of each kind (type and the line it was raised at) is logged with
    its traceback, so the bug can be found; the rest are one line each, throttled like
    every other warning, so a failure on every frame cannot flood the log.
:class:`CallbackGate`
    Destroying the node (or exiting the interpreter) under a callback that is still
    inside torch or publishing can crash the process, and rclpy's
    MultiThreadedExecutor.shutdown() does not even wait for its pool. Every node
    callback, and the worker's jobs, run through a gate that close() shuts and drains.
"""
from __future__ import annotations

import threading
import time
import traceback
from collections import deque
from collections.abc import Callable, Collection

from ngc_ros.pipeline.diagnostics import InboxStats, LatencyWindow
from ngc_ros.pipeline.inputs import DecodedInput
from ngc_ros.pipeline.throttled_log import WarningThrottle

#: Throttle key of internal errors: the diagnostics counter's name.
INTERNAL_ERRORS = 'internal_errors'
#: Kinds of exception remembered as already logged with a traceback; bounded, so that
#: a bug raising from ever new places cannot grow the set without end.
MAX_KINDS = 64


class FrameInbox:
    """A locked, bounded queue of decoded messages, with what the diagnostics count of
    them: messages received and dropped, and how long each took to handle."""

    def __init__(self, capacity: int) -> None:
        """Hold at most ``capacity`` messages; a put beyond drops the oldest."""
        self._lock = threading.Lock()
        self._pending: deque[DecodedInput] = deque(maxlen=capacity)
        self._messages = 0
        self._dropped = 0
        self._handling = LatencyWindow()

    def put(self, decoded: DecodedInput, handling_s: float) -> None:
        """Append one decoded input message that took ``handling_s`` to decode."""
        with self._lock:
            self._dropped += len(self._pending) == self._pending.maxlen
            self._pending.append(decoded)
            self._messages += 1
            self._handling.add(handling_s)

    def drain(self) -> list[DecodedInput]:
        """Return and remove every message held, oldest first."""
        with self._lock:
            pending = list(self._pending)
            self._pending.clear()
        return pending

    def __len__(self) -> int:
        """Messages held now."""
        with self._lock:
            return len(self._pending)

    @property
    def messages_received(self) -> int:
        """Input messages received since start-up."""
        with self._lock:
            return self._messages

    def stats(self) -> InboxStats:
        """Messages dropped since start-up, and the recent handling times."""
        with self._lock:
            return InboxStats(self._dropped, self._handling.percentiles())


class TickWorker:
    """Runs ``tick`` after each ``wake()`` (coalesced) and ``periodic`` every ``period_s``.

    ``on_error`` receives every exception a job raises (it must not raise itself).
    """

    def __init__(self, tick: Callable[[], None], periodic: Callable[[], None],
                 period_s: float, on_error: Callable[[Exception], None],
                 name: str = 'ngc_ros_tick') -> None:
        self._tick, self._periodic, self._period_s = tick, periodic, period_s
        self._on_error = on_error
        self._woken = threading.Event()
        self._stopping = False
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)

    def start(self) -> None:
        """Start the thread."""
        self._thread.start()

    def wake(self) -> None:
        """Ask for a tick; wakes made while a tick runs merge into one more tick."""
        self._woken.set()

    def set_period(self, period_s: float) -> None:
        """Run ``periodic`` every ``period_s`` from its last run on (a runtime change of
        the diagnostics rate); the wait under way is cut short."""
        self._period_s = period_s
        self._woken.set()

    def stop(self, timeout_s: float = 5.0) -> bool:
        """End the loop after the running job; False if it did not finish in time."""
        self._stopping = True
        self._woken.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)
        return not self._thread.is_alive()

    def _loop(self) -> None:
        last_periodic = time.monotonic()
        while not self._stopping:
            woken = self._woken.wait(max(0.0, last_periodic + self._period_s - time.monotonic()))
            if self._stopping:
                return
            if woken:
                self._woken.clear()
                self._run(self._tick)
            if time.monotonic() >= last_periodic + self._period_s:
                self._run(self._periodic)
                last_periodic = max(last_periodic + self._period_s,
                                    time.monotonic() - self._period_s)

    def _run(self, job: Callable[[], None]) -> None:
        """Run one job; what it raises goes to ``on_error`` instead of ending the thread."""
        try:
            job()
        except Exception as error:  # noqa: BLE001 - any failure of a job, by design
            self._on_error(error)


def _kind(error: BaseException) -> tuple[str, str, int]:
    """The exception's type and the file and line it was raised at."""
    frames = traceback.extract_tb(error.__traceback__)
    where = frames[-1] if frames else None
    return (type(error).__name__, where.filename if where else '?',
            where.lineno or 0 if where else 0)


class InternalErrorLog:
    """Formats and throttles the log lines of internal errors."""

    def __init__(self, throttle: WarningThrottle, log: Callable[[str], None]) -> None:
        self._throttle = throttle
        self._log = log
        self._kinds: set[tuple[str, str, int]] = set()

    def report(self, error: BaseException, bodies: Collection[int], now_s: float) -> None:
        """Log one internal error at ``now_s`` (seconds) that reset ``bodies``."""
        reset = (f'reset the buffers of bodies {sorted(bodies)}' if bodies
                 else 'no body buffer involved')
        text = (f'internal error in a tick, caught ({type(error).__name__}: {error}); '
                f'{reset}; the node goes on')
        kind = _kind(error)
        if kind not in self._kinds and len(self._kinds) < MAX_KINDS:
            self._kinds.add(kind)
            trace = ''.join(traceback.format_exception(error)).rstrip()
            self._log(f'{text}\n{trace}')
            return
        admitted = self._throttle.admit(INTERNAL_ERRORS, text, now_s)
        if admitted is not None:
            self._log(admitted)


class CallbackGate:
    """Counts running callbacks; once closed, new ones are skipped."""

    def __init__(self) -> None:
        self._state = threading.Condition()
        self._running = 0
        self._closed = False

    def run(self, callback: Callable[..., None], *args: object) -> None:
        """Run ``callback`` unless the gate is closed."""
        with self._state:
            if self._closed:
                return
            self._running += 1
        try:
            callback(*args)
        finally:
            with self._state:
                self._running -= 1
                self._state.notify_all()

    def wrap(self, callback: Callable[..., None]) -> Callable[..., None]:
        """``callback`` as a function that runs through the gate."""
        return lambda *args: self.run(callback, *args)

    def close(self, timeout_s: float | None = None) -> bool:
        """Refuse new callbacks and wait for running ones; False if ``timeout_s`` ran out."""
        with self._state:
            self._closed = True
            return self._state.wait_for(lambda: self._running == 0, timeout_s)
