"""Let executor callbacks finish before the node is destroyed.

Destroying the node (or exiting the interpreter) under a callback that is
still inside torch or publishing can crash the process, and rclpy's
MultiThreadedExecutor.shutdown() does not even wait for its pool. Every node
callback, and the tick thread's work, runs through a gate that close() shuts
and drains.
"""
from __future__ import annotations

import threading
from collections.abc import Callable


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
