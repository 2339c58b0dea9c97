"""Depth-camera tracker noise as measured on real recordings, and its spread for training.

The numbers come from the real Kinect v2 recordings in ``shared/data/real_sensors``
(``docs/tracker_realism.md`` measures them with ``ngc_ros.evaluation.tracker_realism``,
the residual of a local quadratic fit on still, tracked joints): the trunk jitters
~0.7 mm per axis, arms and legs ~0.7-1 mm, the hands ~3 mm, the feet ~4.5 mm, finger
tips and thumbs ~7 mm; the noise is not white (the second frame differences are
1.65-2.9 times the first, white noise gives 3: the tracker smooths over time);
'inferred' joints sit ~3 cm off; frames come every 33.0 ms with 0.5-0.9 ms of stamp
jitter and 1.3 % of them lost (a lost frame is a 67 ms interval).

Other people, sensors (Kinect v1, Azure Kinect, stereo cameras) and distances are
noisier or quieter, so training draws each clip's noise level and correlation from a
range around the measurement (:func:`sampled_tracker_noise`) instead of one value.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.tracker_stream import (
    JointNoise,
    TrackerImperfections,
    add_joint_noise,
    capture_times,
    sample_motion,
)

#: Per-axis jitter of the trunk joints on a still person, metres (Kinect v2, measured).
TRUNK_JITTER_M = 0.0008

#: NTU-25 joint -> jitter relative to the trunk's (Kinect v2, measured).
NTU_25_JITTER_SCALES: dict[str, float] = {
    'SpineBase': 1.0, 'SpineMid': 1.0, 'SpineShoulder': 1.0, 'Neck': 1.5, 'Head': 1.5,
    'ShoulderLeft': 1.0, 'ShoulderRight': 1.0, 'HipLeft': 1.0, 'HipRight': 1.0,
    'ElbowLeft': 1.0, 'ElbowRight': 1.0, 'KneeLeft': 1.3, 'KneeRight': 1.3,
    'WristLeft': 1.5, 'WristRight': 1.5, 'AnkleLeft': 1.3, 'AnkleRight': 1.3,
    'HandLeft': 3.8, 'HandRight': 3.8, 'FootLeft': 6.0, 'FootRight': 6.0,
    'HandTipLeft': 9.0, 'HandTipRight': 9.0, 'ThumbLeft': 9.0, 'ThumbRight': 9.0,
}


def ntu_25_scales() -> tuple[float, ...]:
    """:data:`NTU_25_JITTER_SCALES` in the ``ntu-25`` joint order."""
    return tuple(NTU_25_JITTER_SCALES[name] for name in get_layout('ntu-25').joint_names)


#: Kinect v2 as measured: 30 Hz, stamp jitter and lost frames.
KINECT_V2_RATE_HZ = 30.0
KINECT_V2_TIMING = TrackerImperfections(jitter_ms=0.7, drop_prob=0.013)
KINECT_V2_NOISE = JointNoise(jitter_m=TRUNK_JITTER_M, hold_prob=0.0,
                             joint_scales=ntu_25_scales(), correlation=0.6,
                             inferred_prob=0.003, inferred_frames=(5, 30),
                             inferred_offset_m=0.03)


@dataclass(frozen=True)
class NoiseSpread:
    """The range each clip's tracker is drawn from in training."""

    level: tuple[float, float] = (0.5, 8.0)
    """Factor on the measured jitter, drawn log-uniformly (quieter and noisier trackers:
    Kinect v1, stereo cameras and people farther away jitter several times more)."""
    correlation: tuple[float, float] = (0.2, 0.85)
    rates_hz: tuple[float, ...] = (15.0, 30.0, 30.0, 30.0, 60.0)
    """Tracker rates drawn uniformly from (Kinect and Azure Kinect 30 Hz, stereo 15-60)."""
    stamp_jitter_ms: tuple[float, float] = (0.3, 3.0)
    drop_prob: tuple[float, float] = (0.0, 0.04)


def sampled_tracker_noise(seed: int, spread: NoiseSpread = NoiseSpread()
                          ) -> tuple[float, TrackerImperfections, JointNoise]:
    """One clip's tracker: (rate Hz, timing, joint noise) drawn around the measured one."""
    rng = np.random.default_rng(seed)
    level = float(np.exp(rng.uniform(*np.log(spread.level))))
    rate = float(rng.choice(spread.rates_hz))
    timing = TrackerImperfections(jitter_ms=float(rng.uniform(*spread.stamp_jitter_ms)),
                                  drop_prob=float(rng.uniform(*spread.drop_prob)),
                                  seed=seed + 1)
    noise = JointNoise(jitter_m=TRUNK_JITTER_M * level, hold_prob=0.0,
                       joint_scales=KINECT_V2_NOISE.joint_scales,
                       correlation=float(rng.uniform(*spread.correlation)),
                       inferred_prob=KINECT_V2_NOISE.inferred_prob,
                       inferred_frames=KINECT_V2_NOISE.inferred_frames,
                       inferred_offset_m=KINECT_V2_NOISE.inferred_offset_m, seed=seed + 2)
    return rate, timing, noise


def frames_that_arrive(times_s: np.ndarray, frames: np.ndarray, kept: float, seed: int
                       ) -> tuple[np.ndarray, np.ndarray]:
    """The frames of a tracker that records only the frames it tracked: each of
    ``times_s`` (T,) and ``frames`` (T, ...) kept with probability ``kept`` (drawn from
    ``seed``), the first always. Kinect v1 datasets keep about half of the sensor's 30 Hz
    that way, irregularly (1 for ``kept``: every frame)."""
    if kept >= 1.0:
        return times_s, frames
    arrive = np.random.default_rng(seed).random(len(times_s)) < kept
    arrive[0] = True
    return times_s[arrive], frames[arrive]


def kinect_like_stream(positions: np.ndarray, fps: float, seed: int,
                       rate_hz: float = KINECT_V2_RATE_HZ) -> tuple[np.ndarray, np.ndarray]:
    """(capture times s, raw tracker frames) of ``positions (T, J, 3)`` at ``fps`` as a
    tracker drawn with :func:`sampled_tracker_noise` delivers them at ``rate_hz`` (its
    timing and joint noise; the rate fixed, as the benchmarks stream Kinect-class ones)."""
    _, timing, noise = sampled_tracker_noise(seed)
    times = capture_times((len(positions) - 1) / fps, rate_hz, timing)
    return times, add_joint_noise(sample_motion(positions, fps, times), noise)
