"""Clips as a body tracker would show them: the views the default model trains and is
tested on.

A clip (positions on the NTU/Kinect-v2 25-joint layout the node expects) is seen
clean; through a tracker in a work cell (:class:`TrackerConditions`: captured at
30 Hz with clock jitter, dropped frames, ~1 cm joint noise and frozen joints, then
resampled by the core's rule), or one drawn around the measured Kinect v2
(:mod:`ngc_ros.data.sensor_noise`); slowed down; and as a person standing still (real
poses held for seconds under the tracker's noise). Training
(:mod:`ngc_ros.training.cmu_positions`) and the benchmarks of
:mod:`ngc_ros.evaluation` build their windows from the same views.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ngc_ros.data import cmu_li
from ngc_ros.data.clip_windows import LabelledClip, heading_joints, windows_for
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.data.ntu_joint_maps import TO_NTU_25
from ngc_ros.data.sensor_noise import (
    frames_that_arrive,
    kinect_like_stream,
    sampled_tracker_noise,
)
from ngc_ros.data.tracker_stream import (
    JointNoise,
    TrackerImperfections,
    add_joint_noise,
    tracker_view,
)
from ngc_ros.data.windows import WindowSet

STILL = 'still'
LAYOUT = 'ntu-25'


@dataclass(frozen=True)
class TrackerConditions:
    """The imperfect and slow views of each clip that training or a test adds."""

    rate_hz: float = 30.0
    imperfections: TrackerImperfections = TrackerImperfections(jitter_ms=3.0, drop_prob=0.03)
    noise: JointNoise = JointNoise()
    slow_factor: float = 0.5
    """Playback speed of the slowed copy (0.5 = half speed)."""
    still_seconds: float = 3.0
    stills_per_clip: int = 2


def ntu_positions(frames: np.ndarray) -> np.ndarray:
    """Exp-map frames ``(T, 117)`` -> NTU-25 joints ``(T, 25, 3)`` in metres, z up."""
    mapping = joint_mapping(get_layout('cmu-38'), get_layout(LAYOUT))
    return remap(cmu_li.recording_positions(frames), mapping)


def recorded_clips(data_dir: Path | str, split: str, actions: tuple[str, ...],
                   class_names: tuple[str, ...]) -> dict[cmu_li.RecordingKey, LabelledClip]:
    """Every recording of ``actions`` in ``split`` as a 120 Hz NTU-25 clip, by (action, n)."""
    recordings = cmu_li.load_cmu_li(data_dir, split, actions, downsample=1)
    return {(a, n): LabelledClip(ntu_positions(frames),
                                 np.full(len(frames), class_names.index(a)),
                                 cmu_li.RECORDED_RATE_HZ, f'{split}/{a}_{n}')
            for (a, n), frames in recordings.items()}


def tracker_joints(positions: np.ndarray, layout: str) -> np.ndarray:
    """``positions (T, 25, 3)`` on NTU-25 as a tracker of ``layout`` reports them: each of its
    joints the NTU-25 joint its built-in table copies it into (a Kinect v1's HIP_CENTER is
    SpineBase, NiTE's FOOT the ankle; :mod:`ngc_ros.data.ntu_joint_maps`), so that mapping
    the result back onto NTU-25 is what the node does with that tracker's frames."""
    target = get_layout(layout)
    table = TO_NTU_25.get(layout, {})
    copied = {source: joint for joint, source in table.items() if isinstance(source, str)}
    absent = [joint for joint in target.joint_names if joint not in copied]
    if absent:
        raise ValueError(f'{layout}: joints {absent} are not copied into {LAYOUT}')
    ntu = get_layout(LAYOUT)
    return np.asarray(positions)[:, [ntu.index(copied[j]) for j in target.joint_names]]


def kinect_like_view(positions: np.ndarray, fps: float, seed: int, layout: str = LAYOUT,
                     kept: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """(capture times s, frames) of ``positions (T, 25, 3)`` on NTU-25 at ``fps`` as a
    drawn Kinect-like tracker delivers them (:func:`~ngc_ros.data.sensor_noise.kinect_like_stream`),
    a ``kept`` share of its frames arriving
    (:func:`~ngc_ros.data.sensor_noise.frames_that_arrive`, drawn from ``seed`` too), each
    reporting the joints of ``layout`` (:func:`tracker_joints`)."""
    times, frames = frames_that_arrive(*kinect_like_stream(positions, fps, seed), kept, seed)
    return times, frames if layout == LAYOUT else tracker_joints(frames, layout)


def tracked_clip(clip: LabelledClip, period_s: float, rate_hz: float,
                 imperfections: TrackerImperfections, noise: JointNoise,
                 view: str) -> LabelledClip:
    """``clip`` through one tracker, resampled onto the model's frame grid as the core does."""
    positions = tracker_view(clip.positions, clip.fps, period_s, rate_hz, imperfections, noise)
    labels = clip.labels[np.minimum(np.rint(np.arange(len(positions)) * period_s * clip.fps)
                                    .astype(int), len(clip.labels) - 1)]
    return LabelledClip(positions, labels, 1.0 / period_s, f'{clip.name} ({view})')


def tracker_clip(clip: LabelledClip, period_s: float, conditions: TrackerConditions,
                 seed: int) -> LabelledClip:
    """``clip`` as the core sees a tracker's stream of it, on the model's frame grid."""
    return tracked_clip(clip, period_s, conditions.rate_hz,
                        replace(conditions.imperfections, seed=seed),
                        replace(conditions.noise, seed=seed + 1), 'tracker')


def kinect_clip(clip: LabelledClip, period_s: float, seed: int) -> LabelledClip:
    """``clip`` through a tracker drawn around the measured Kinect v2 (rate, timing, noise)."""
    rate, timing, noise = sampled_tracker_noise(seed)
    return tracked_clip(clip, period_s, rate, timing, noise, 'kinect')


def slow_clip(clip: LabelledClip, factor: float) -> LabelledClip:
    """The same frames played ``factor`` times as fast (0.5 = half speed)."""
    return LabelledClip(clip.positions, clip.labels, clip.fps * factor,
                        f'{clip.name} (x{factor:g})')


def still_clips(clip: LabelledClip, label: int, period_s: float,
                conditions: TrackerConditions, seed: int,
                noise_of: Callable[[int], JointNoise] | None = None) -> list[LabelledClip]:
    """Poses of ``clip`` held for ``still_seconds`` each, seen through the tracker noise.

    ``noise_of(seed)`` gives each held pose its own noise (default: ``conditions.noise``).
    """
    rng = np.random.default_rng(seed)
    frames = int(round(conditions.still_seconds / period_s))
    clips = []
    for k, index in enumerate(rng.integers(0, len(clip.positions), conditions.stills_per_clip)):
        held = np.repeat(clip.positions[index:index + 1], frames, axis=0)
        noise = (noise_of or (lambda s: replace(conditions.noise, seed=s)))(seed + 7 * k)
        clips.append(LabelledClip(add_joint_noise(held, noise), np.full(frames, label),
                                  1.0 / period_s, f'{clip.name} (still {k})'))
    return clips


def kinect_noise(seed: int) -> JointNoise:
    """The joint noise of a tracker drawn around the measured Kinect v2."""
    return sampled_tracker_noise(seed)[2]


def condition_clips(clips: list[LabelledClip], condition: str, period_s: float,
                    conditions: TrackerConditions, still_label: int,
                    seed: int) -> list[LabelledClip]:
    """The clips of one named condition: clean, tracker, slow, slow+tracker, still (1 cm
    white noise, ``conditions``), kinect or kinect-still (a tracker drawn per clip or pose
    around the measured Kinect v2: :mod:`ngc_ros.data.sensor_noise`)."""
    if condition == 'clean':
        return list(clips)
    if condition == 'tracker':
        return [tracker_clip(c, period_s, conditions, seed + 13 * i) for i, c in enumerate(clips)]
    if condition == 'slow':
        return [slow_clip(c, conditions.slow_factor) for c in clips]
    if condition == 'slow+tracker':
        return [tracker_clip(slow_clip(c, conditions.slow_factor), period_s, conditions,
                             seed + 17 * i) for i, c in enumerate(clips)]
    if condition == 'still':
        return [s for i, c in enumerate(clips)
                for s in still_clips(c, still_label, period_s, conditions, seed + 19 * i)]
    if condition == 'kinect':
        return [kinect_clip(c, period_s, seed + 23 * i) for i, c in enumerate(clips)]
    if condition == 'kinect-still':
        return [s for i, c in enumerate(clips)
                for s in still_clips(c, still_label, period_s, conditions, seed + 29 * i,
                                     kinect_noise)]
    raise ValueError(f'unknown condition {condition!r}; known: {", ".join(CONDITIONS)}')


CONDITIONS = ('clean', 'tracker', 'slow', 'slow+tracker', 'still', 'kinect', 'kinect-still')


def windows_of(clips: list[LabelledClip], tau: int, horizon: int, period_s: float,
               stride: int, phases: int = 1) -> WindowSet:
    """Body-frame windows (root-relative, canonical heading) as the core builds them."""
    return windows_for(clips, tau, horizon, period_s, heading_joints(get_layout(LAYOUT)),
                       True, phases, stride)
