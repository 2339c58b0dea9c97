"""The model's sample grid: tau times ending at the newest frame, one frame period apart."""
from __future__ import annotations

import numpy as np


def window_times(newest_ns: int, count: int, period_s: float) -> np.ndarray:
    """``count`` sample times (ns, int64) ending at ``newest_ns``, ``period_s`` apart."""
    steps = np.arange(count - 1, -1, -1, dtype=np.float64)
    return newest_ns - np.rint(steps * period_s * 1e9).astype(np.int64)
