"""Resample a recorded motion the way a live body tracker would deliver it.

A tracker captures at its own rate with a jittery clock, drops frames now and then, and
loses the person for a while (occlusion, leaving the view). `capture_times` draws such a
schedule reproducibly from a seed; `sample_motion` reads the motion at those instants by
linear interpolation, so every delivered frame shows the pose at its own stamp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TrackerImperfections:
    """How far the delivered frames depart from a perfect fixed-rate stream."""

    jitter_ms: float = 0.0
    """Standard deviation of each capture time around its nominal slot."""
    drop_prob: float = 0.0
    """Chance that a frame is lost, independently per frame."""
    gaps: tuple[tuple[float, float], ...] = ()
    """(start s, length s) intervals without any frame."""
    seed: int = 0

    def __post_init__(self) -> None:
        if self.jitter_ms < 0 or not 0 <= self.drop_prob < 1:
            raise ValueError(f'need jitter_ms >= 0 and 0 <= drop_prob < 1, got '
                             f'{self.jitter_ms} and {self.drop_prob}')
        if any(length <= 0 for _, length in self.gaps):
            raise ValueError(f'gap lengths must be positive, got {self.gaps}')


def capture_times(duration_s: float, rate_hz: float,
                  imperfections: TrackerImperfections) -> np.ndarray:
    """Seconds from the start of every frame the tracker delivers, increasing.

    Jitter is clipped to less than half a period either way, so frames never swap order.
    """
    if rate_hz <= 0:
        raise ValueError(f'rate must be positive, got {rate_hz}')
    period = 1.0 / rate_hz
    nominal = np.arange(int(np.floor(duration_s * rate_hz + 1e-9)) + 1) * period
    rng = np.random.default_rng(imperfections.seed)
    offsets = rng.normal(0.0, imperfections.jitter_ms / 1000.0, nominal.size)
    times = np.clip(nominal + np.clip(offsets, -0.45 * period, 0.45 * period), 0.0, duration_s)
    keep = rng.random(times.size) >= imperfections.drop_prob
    for start, length in imperfections.gaps:
        keep &= ~((times >= start) & (times < start + length))
    return times[keep]


def sample_motion(positions: np.ndarray, fps: float, times_s: np.ndarray) -> np.ndarray:
    """`positions (T, ...)` recorded at `fps`, linearly interpolated at `times_s`.

    A sample next to a NaN (absent) frame is NaN too.
    """
    position = np.clip(np.asarray(times_s) * fps, 0.0, len(positions) - 1)
    lower = np.floor(position).astype(np.int64)
    upper = np.minimum(lower + 1, len(positions) - 1)
    weight = (position - lower).reshape((-1,) + (1,) * (positions.ndim - 1))
    return positions[lower] * (1.0 - weight) + positions[upper] * weight
