"""Latency percentiles of a list of samples, in milliseconds."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Percentiles:
    """p50 / p99 / max of ``count`` samples, in milliseconds."""

    p50_ms: float
    p99_ms: float
    max_ms: float
    count: int

    def cells(self) -> list[str]:
        """The three figures as table cells."""
        return [f'{v:.2f}' for v in (self.p50_ms, self.p99_ms, self.max_ms)]


def percentiles(samples_s: list[float] | np.ndarray) -> Percentiles:
    """Summarise durations given in seconds (at least one)."""
    ms = np.asarray(samples_s, dtype=np.float64) * 1e3
    if ms.size == 0:
        raise ValueError('no samples to summarise')
    return Percentiles(float(np.median(ms)), float(np.percentile(ms, 99)), float(ms.max()),
                       int(ms.size))
