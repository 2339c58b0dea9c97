"""A thread that runs the inference tick when woken, and a periodic job on the steady clock.

Why not a guard condition on the executor: while the worker callback group is
busy with a tick, a guard condition triggered by the next frame stays ready,
and rclpy's executor spins on it (measured: 73 % of a core at 30 Hz input).
A plain thread waiting on a threading.Event costs nothing while idle, and
running the diagnostics from the same thread keeps the core single-threaded.

No job can end the thread: an exception escaping a tick or the periodic job goes to
``on_error`` and the loop goes on, so a bug met by one input costs that tick, not
every later prediction and diagnostics report.
"""
from __future__ import annotations

import threading
import time
from collections.abc import Callable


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

    def stop(self, timeout_s: float = 5.0) -> bool:
        """End the loop after the running job; False if it did not finish in time."""
        self._stopping = True
        self._woken.set()
        if self._thread.is_alive():
            self._thread.join(timeout_s)
        return not self._thread.is_alive()

    def _loop(self) -> None:
        next_periodic = time.monotonic() + self._period_s
        while not self._stopping:
            woken = self._woken.wait(max(0.0, next_periodic - time.monotonic()))
            if self._stopping:
                return
            if woken:
                self._woken.clear()
                self._run(self._tick)
            if time.monotonic() >= next_periodic:
                self._run(self._periodic)
                next_periodic += self._period_s

    def _run(self, job: Callable[[], None]) -> None:
        """Run one job; what it raises goes to ``on_error`` instead of ending the thread."""
        try:
            job()
        except Exception as error:  # noqa: BLE001 - any failure of a job, by design
            self._on_error(error)
