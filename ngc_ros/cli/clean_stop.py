"""SIGINT or SIGTERM at any point of the predictor's life: exit code 0, one INFO line.

A user (Ctrl-C), a launch file or systemd may stop the node at any moment: during the
seconds of imports and model loading as well as under load. Two phases:

1. Until rclpy is initialised (the imports: torch alone takes seconds) there is nothing
   to clean up, so :func:`exit_on_signals` makes either signal print the line and exit
   0 at once (``SystemExit`` out of whatever import was running: no traceback).
2. From just before ``rclpy.init`` on, :func:`note_signals` only records the signal:
   rclpy's own handlers, installed by ``rclpy.init``, shut the context down and chain to
   this one. The main thread then stops the ordinary way (the executor raises
   ``ExternalShutdownException``; a node under construction fails on the dead context,
   or finishes and is never spun) and logs the line itself (:func:`stop_line`). The
   handler also calls what :func:`wake_on_stop` registered: the spin loop
   (:func:`ngc_ros.cli.predictor.spin_until_stopped`) must end on the noted signal
   alone, because rclpy's signal thread wakes the executors *before* it shuts the
   contexts down, and an executor that looks in between waits again, for ever.

Recording rather than raising means no ``KeyboardInterrupt`` lands in the middle of
rclpy or torch, whatever the shell did with SIGINT (a background job of a
non-interactive shell starts with it ignored, a terminal's with Python's handler).
This module imports nothing heavy: the console script (:mod:`ngc_ros.cli.predictor_entry`)
installs phase 1 before importing anything else.
"""

import signal
import sys
import time
from collections.abc import Callable
from types import FrameType

#: The signals that stop the node.
STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)
_received: list[str] = []
#: Called by the handler of :func:`note_signals` after each stop signal it notes.
_wakers: list[Callable[[], None]] = []


def exit_on_signals(node_name: str) -> None:
    """Phase 1: a stop signal prints ``node_name``'s INFO line and exits 0 at once."""
    def stop_now(signum: int, _frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        print(f'[INFO] [{time.time():.9f}] [{node_name}]: {stop_line(name, starting=True)}',
              file=sys.stderr, flush=True)
        raise SystemExit(0)

    for signum in STOP_SIGNALS:
        signal.signal(signum, stop_now)


def note_signals() -> None:
    """Phase 2: a stop signal is only recorded (:func:`received`) and the registered
    wakers called (:func:`wake_on_stop`); rclpy stops the node."""
    def note(signum: int, _frame: FrameType | None) -> None:
        _received.append(signal.Signals(signum).name)
        for wake in tuple(_wakers):
            wake()

    for signum in STOP_SIGNALS:
        signal.signal(signum, note)


def wake_on_stop(wake: Callable[[], None]) -> Callable[[], None]:
    """Call ``wake`` after each stop signal noted from now on; return what unregisters it.

    Python runs the handler on the main thread, between two bytecodes of whatever that
    thread runs, as soon as it runs Python again (after a wait in rclpy returns): ``wake``
    must be quick, take no lock the main thread may hold, and not raise (triggering a
    guard condition is all it should do).
    """
    _wakers.append(wake)

    def forget() -> None:
        if wake in _wakers:
            _wakers.remove(wake)
    return forget


def received() -> str | None:
    """The name of the first stop signal recorded since :func:`note_signals`, if any."""
    return _received[0] if _received else None


def stop_line(signal_name: str | None, starting: bool = False) -> str:
    """The one INFO line of a stop (``signal_name`` None: the context shut down otherwise)."""
    cause = f'stopped by {signal_name}' if signal_name else 'stopped: the ROS context shut down'
    return f'{cause} during start-up' if starting else cause
