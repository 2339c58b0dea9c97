"""What the node does with an exception that escaped a tick: count it, log it, go on.

Such an exception is a bug met by some input, never something to die of: the node
counts it (``internal_errors`` in /diagnostics, which turn ERROR), forgets the bodies
the failed tick was working on (their next frames start afresh, so one poisoned buffer
cannot fail every later tick) and logs it. The first exception of each kind (type and
the line it was raised at) is logged with its traceback, so the bug can be found; the
rest are one line each, throttled like every other warning, so a failure on every
frame cannot flood the log.
"""

from __future__ import annotations

import traceback
from collections.abc import Callable, Collection

from ngc_ros.node.warning_throttle import WarningThrottle

REASON = 'internal_errors'  # throttle key: the diagnostics counter's name
#: Kinds of exception remembered as already logged with a traceback; bounded, so that
#: a bug raising from ever new places cannot grow the set without end.
MAX_KINDS = 64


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
        admitted = self._throttle.admit(REASON, text, now_s)
        if admitted is not None:
            self._log(admitted)
