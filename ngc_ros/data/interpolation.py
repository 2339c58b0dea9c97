"""Linear interpolation of frames sampled at known times (core resampling, clip resampling)."""
from __future__ import annotations

import numpy as np


def interpolate_frames(stamps: np.ndarray, frames: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Frames (M, ...) at ascending ``stamps`` (M,) -> frames at ``times`` (K,), linearly.

    Every requested time must lie within [stamps[0], stamps[-1]]: nothing is
    ever extrapolated. Stamps may be integer nanoseconds or float seconds.
    """
    stamps, times = np.asarray(stamps), np.asarray(times)
    if stamps.ndim != 1 or len(stamps) != len(frames) or len(frames) == 0:
        raise ValueError('stamps and frames must be non-empty and of equal length')
    if len(times) and (times[0] < stamps[0] or times[-1] > stamps[-1]):
        raise ValueError('interpolation times fall outside the sampled span')
    if len(stamps) == 1:
        return np.repeat(np.asarray(frames)[:1], len(times), axis=0)
    right = np.clip(np.searchsorted(stamps, times, side='left'), 1, len(stamps) - 1)
    left = right - 1
    span = (stamps[right] - stamps[left]).astype(np.float64)
    weight = ((times - stamps[left]) / span).reshape((-1,) + (1,) * (np.ndim(frames) - 1))
    return frames[left] * (1.0 - weight) + frames[right] * weight


def span_grid(start_s: float, end_s: float, period_s: float) -> np.ndarray:
    """``start_s, start_s + period_s, ...`` up to ``end_s`` and never past it: a step whose
    product rounds up (``3 * 0.04 > 0.12`` in floating point) is pulled back onto the span's
    end, which interpolation must not leave."""
    count = int(np.floor((end_s - start_s) / period_s + 1e-9)) + 1
    return np.minimum(start_s + np.arange(count) * period_s, end_s)
