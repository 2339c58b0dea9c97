"""Throttles warnings per reason, so a flood of one kind of trouble hides no other kind.

rclpy's ``throttle_duration_sec`` throttles per call site: when every pipeline warning
goes through one logging call, a stream of NaN frames would silence the buffer resets
and left-out bodies behind it. Here each reason key (e.g. ``rejected_non_finite``) has
its own period; what was suppressed is counted and told when that reason is next logged.
The caller passes the time, so the node can throttle on its steady clock and offline
replay on bag time, and tests need neither.
"""

from dataclasses import dataclass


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
