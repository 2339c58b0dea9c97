"""Warnings throttled per reason, so a flood of one kind of trouble hides no other kind.

rclpy's ``throttle_duration_sec`` throttles per call site: when every pipeline warning
goes through one logging call, a stream of NaN frames would silence the buffer resets
and left-out bodies behind it. Here each reason key (e.g. ``rejected_non_finite``) has
its own period; what was suppressed is counted and told when that reason is next logged.
The time comes from the caller's clock, so the node throttles on its steady clock and
offline replay on bag time, and tests need neither. :class:`ThrottledWarnings` is the
pipeline's warn hook that both hand to :class:`~ngc_ros.pipeline.tick.PredictionPipeline`.
"""

from collections.abc import Callable
from dataclasses import dataclass

from ngc_ros.pipeline.contract import WARNING_THROTTLE_S


@dataclass
class _ReasonState:
    """When a reason was last logged, and how many of its warnings were held back since."""

    logged_s: float
    suppressed: int = 0


class WarningThrottle:
    """Admits at most one warning per reason per ``period_s``."""

    def __init__(self, period_s: float) -> None:
        self.period_s = period_s
        self._reasons: dict[str, _ReasonState] = {}

    def admit(self, reason: str, text: str, now_s: float) -> str | None:
        """The text to log for a warning of ``reason`` at ``now_s`` (seconds), or None.

        A reason's first warning is logged, later ones within ``period_s`` of the last
        logged one are suppressed; the next one logged after that says how many were.
        """
        state = self._reasons.get(reason)
        if state is None:
            self._reasons[reason] = _ReasonState(now_s)
            return text
        if now_s - state.logged_s < self.period_s:
            state.suppressed += 1
            return None
        suppressed, state.logged_s, state.suppressed = state.suppressed, now_s, 0
        return f'{text} ({suppressed} similar suppressed)' if suppressed else text


class ThrottledWarnings:
    """A warn hook ``(reason, text)`` that logs what the throttle admits at ``clock()``."""

    def __init__(self, log: Callable[[str], None], clock: Callable[[], float],
                 period_s: float = WARNING_THROTTLE_S) -> None:
        self.throttle = WarningThrottle(period_s)
        self._log = log
        self._clock = clock

    def __call__(self, reason: str, text: str) -> None:
        """Log ``text`` unless a warning of ``reason`` was logged within the period."""
        admitted = self.throttle.admit(reason, text, self._clock())
        if admitted is not None:
            self._log(admitted)
