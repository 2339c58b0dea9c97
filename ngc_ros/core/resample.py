"""Linear resampling of stamped frames onto the model's fixed frame period."""
from __future__ import annotations

import numpy as np


def window_times(newest_ns: int, count: int, period_s: float) -> np.ndarray:
    """``count`` sample times (ns, int64) ending at ``newest_ns``, ``period_s`` apart."""
    steps = np.arange(count - 1, -1, -1, dtype=np.float64)
    return newest_ns - np.rint(steps * period_s * 1e9).astype(np.int64)


def resample(stamps_ns: np.ndarray, frames: np.ndarray, times_ns: np.ndarray) -> np.ndarray:
    """Interpolate frames (M, N, 3) at ascending stamps onto ``times_ns`` (K,) -> (K, N, 3).

    Every requested time must lie within [stamps[0], stamps[-1]]: the core
    never extrapolates into the past it did not see.
    """
    if stamps_ns.ndim != 1 or len(stamps_ns) != len(frames) or len(frames) == 0:
        raise ValueError('stamps and frames must be non-empty and of equal length')
    if times_ns[0] < stamps_ns[0] or times_ns[-1] > stamps_ns[-1]:
        raise ValueError('resample times fall outside the buffered span')
    right = np.clip(np.searchsorted(stamps_ns, times_ns, side='left'), 1, len(stamps_ns) - 1)
    if len(stamps_ns) == 1:
        return np.repeat(frames[:1], len(times_ns), axis=0)
    left = right - 1
    span = (stamps_ns[right] - stamps_ns[left]).astype(np.float64)
    weight = ((times_ns - stamps_ns[left]) / span)[:, None, None]
    return frames[left] * (1.0 - weight) + frames[right] * weight
