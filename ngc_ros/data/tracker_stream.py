"""Resample a recorded motion the way a live body tracker would deliver it.

A tracker captures at its own rate with a jittery clock, drops frames now and then, and
loses the person for a while (occlusion, leaving the view). `capture_times` draws such a
schedule reproducibly from a seed; `sample_motion` reads the motion at those instants by
linear interpolation, so every delivered frame shows the pose at its own stamp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.data.interpolation import interpolate_frames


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


@dataclass(frozen=True)
class JointNoise:
    """What a depth-camera tracker adds to every joint it reports.

    Defaults follow what Kinect-class trackers show on a still person: about
    1 cm of independent jitter per joint and frame, and now and then a joint
    the tracker loses for a few frames and reports where it last saw it.
    """

    jitter_m: float = 0.01
    """Standard deviation of the per-joint, per-frame position noise (metres)."""
    hold_prob: float = 0.01
    """Chance per frame and joint that the joint freezes at its last reported position."""
    hold_frames: tuple[int, int] = (2, 6)
    """Range (inclusive) of how many frames a frozen joint stays frozen."""
    seed: int = 0

    def __post_init__(self) -> None:
        low, high = self.hold_frames
        if self.jitter_m < 0 or not 0 <= self.hold_prob < 1 or not 1 <= low <= high:
            raise ValueError(f'need jitter_m >= 0, 0 <= hold_prob < 1 and 1 <= low <= high '
                             f'frames, got {self.jitter_m}, {self.hold_prob}, {self.hold_frames}')


def add_joint_noise(frames: np.ndarray, noise: JointNoise) -> np.ndarray:
    """``frames (T, J, 3)`` as a tracker would report them: jittered, with frozen joints."""
    rng = np.random.default_rng(noise.seed)
    noisy = np.asarray(frames, dtype=np.float64) + rng.normal(0.0, noise.jitter_m, np.shape(frames))
    starts = np.argwhere(rng.random(noisy.shape[:2]) < noise.hold_prob)
    lengths = rng.integers(noise.hold_frames[0], noise.hold_frames[1] + 1, len(starts))
    for (frame, joint), length in zip(starts, lengths, strict=True):
        if frame > 0:
            noisy[frame:frame + length, joint] = noisy[frame - 1, joint]
    return noisy


def tracker_view(positions: np.ndarray, fps: float, period_s: float, rate_hz: float,
                 imperfections: TrackerImperfections, noise: JointNoise) -> np.ndarray:
    """A motion as the node's core sees it: tracker frames resampled onto ``period_s``.

    The motion ``(T, J, 3)`` at ``fps`` is captured at ``rate_hz`` with the
    given clock jitter and dropped frames, every captured frame gets the joint
    noise, and the frames are linearly interpolated onto the model's grid
    ``0, period_s, 2 period_s, ...`` within the captured span, as the core does.
    """
    times = capture_times((len(positions) - 1) / fps, rate_hz, imperfections)
    captured = add_joint_noise(sample_motion(positions, fps, times), noise)
    grid = np.arange(times[0], times[-1] + 1e-9, period_s)
    return interpolate_frames(times, captured, grid)
