"""Rolling inference-latency percentiles for the diagnostics."""

from collections import deque

import numpy as np


class LatencyWindow:
    """The most recent ``size`` latencies and their percentiles."""

    def __init__(self, size: int = 500) -> None:
        self._seconds: deque[float] = deque(maxlen=size)

    def add(self, seconds: float) -> None:
        """Record one measured latency."""
        self._seconds.append(seconds)

    def percentile_ms(self, q: float) -> float | None:
        """Return the q-th percentile in milliseconds, None before the first sample."""
        if not self._seconds:
            return None
        return float(np.percentile(np.fromiter(self._seconds, float), q)) * 1e3
