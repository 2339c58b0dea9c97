"""Resample a recorded motion the way a live body tracker would deliver it.

A tracker captures at its own rate with a jittery clock, drops frames now and then, and
loses the person for a while (occlusion, leaving the view). `capture_times` draws such a
schedule reproducibly from a seed; `sample_motion` reads the motion at those instants by
linear interpolation, so every delivered frame shows the pose at its own stamp.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.data.interpolation import interpolate_frames, span_grid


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
    joint_scales: tuple[float, ...] = ()
    """Per joint, a factor on ``jitter_m`` (real trackers jitter ~1 mm on the trunk and
    ~1 cm at the feet and finger tips); empty: 1 for every joint."""
    correlation: float = 0.0
    """Correlation of a joint's noise between consecutive frames (an AR(1) coefficient;
    the marginal standard deviation stays ``jitter_m``): real trackers filter over time,
    so their noise is not white."""
    inferred_prob: float = 0.0
    """Chance per frame that a joint becomes 'inferred' (guessed by the tracker) and sits
    off its true place for ``inferred_frames``; weighted per joint by ``joint_scales``
    relative to their largest (the extremities are inferred most)."""
    inferred_frames: tuple[int, int] = (5, 30)
    """Range (inclusive) of how many frames an inferred joint stays off."""
    inferred_offset_m: float = 0.03
    """Standard deviation, per axis, of an inferred joint's offset (metres)."""

    def __post_init__(self) -> None:
        low, high = self.hold_frames
        if self.jitter_m < 0 or not 0 <= self.hold_prob < 1 or not 1 <= low <= high:
            raise ValueError(f'need jitter_m >= 0, 0 <= hold_prob < 1 and 1 <= low <= high '
                             f'frames, got {self.jitter_m}, {self.hold_prob}, {self.hold_frames}')
        first, last = self.inferred_frames
        if (not 0 <= self.correlation < 1 or not 0 <= self.inferred_prob < 1
                or not 1 <= first <= last or self.inferred_offset_m < 0
                or any(scale < 0 for scale in self.joint_scales)):
            raise ValueError(f'need 0 <= correlation < 1, 0 <= inferred_prob < 1, 1 <= '
                             f'inferred frames low <= high, offsets and joint scales >= 0; '
                             f'got {self.correlation}, {self.inferred_prob}, '
                             f'{self.inferred_frames}, {self.inferred_offset_m}, '
                             f'{self.joint_scales}')


def _correlated(white: np.ndarray, correlation: float) -> np.ndarray:
    """AR(1) noise along axis 0 from white noise, with the white noise's variance."""
    out = np.array(white)
    innovation = np.sqrt(1.0 - correlation ** 2)
    for t in range(1, len(out)):
        out[t] = correlation * out[t - 1] + innovation * white[t]
    return out


def add_joint_noise(frames: np.ndarray, noise: JointNoise) -> np.ndarray:
    """``frames (T, J, 3)`` as a tracker would report them: jittered, with frozen joints
    and (where ``noise`` asks) temporally correlated noise and inferred-joint offsets.

    With the default correlation, scales and inferred probability the random draws are
    those of plain white noise with frozen joints, so seeds keep their streams.
    """
    rng = np.random.default_rng(noise.seed)
    jitter = rng.normal(0.0, noise.jitter_m, np.shape(frames))
    if noise.correlation > 0:
        jitter = _correlated(jitter, noise.correlation)
    scales = np.asarray(noise.joint_scales or np.ones(np.shape(frames)[1]), dtype=np.float64)
    if len(scales) != np.shape(frames)[1]:
        raise ValueError(f'{len(scales)} joint scales for {np.shape(frames)[1]} joints')
    noisy = np.asarray(frames, dtype=np.float64) + jitter * scales[None, :, None]
    starts = np.argwhere(rng.random(noisy.shape[:2]) < noise.hold_prob)
    lengths = rng.integers(noise.hold_frames[0], noise.hold_frames[1] + 1, len(starts))
    for (frame, joint), length in zip(starts, lengths, strict=True):
        if frame > 0:
            noisy[frame:frame + length, joint] = noisy[frame - 1, joint]
    if noise.inferred_prob > 0:
        weight = scales / max(scales.max(), 1e-12)
        starts = np.argwhere(rng.random(noisy.shape[:2]) < noise.inferred_prob * weight)
        lengths = rng.integers(noise.inferred_frames[0], noise.inferred_frames[1] + 1,
                               len(starts))
        offsets = rng.normal(0.0, noise.inferred_offset_m, (len(starts), 3))
        for (frame, joint), length, offset in zip(starts, lengths, offsets, strict=True):
            noisy[frame:frame + length, joint] += offset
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
    return interpolate_frames(times, captured, span_grid(times[0], times[-1], period_s))
