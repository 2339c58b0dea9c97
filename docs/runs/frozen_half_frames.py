"""A person frozen in place, and the real recordings, when the tracker keeps only half of
its frames (issue 24, session 26; exploration, no rule: nothing was adopted from it).

Per stream NGC's error over zero velocity's at its worst horizon: a pose of every third
held-out S11 take held 10 s under the measured Kinect v2 noise (x1, x3), 30 Hz, all or
half of the frames arriving (:func:`~ngc_ros.data.sensor_noise.frames_that_arrive`); then,
with half the frames, the online blend's half-life 1 (shipped) / 2 / 4 s on the frozen
poses, on moving S11 people (the first 20 s of every third take from the second) and on
the real recordings.

    .venv/bin/python docs/runs/frozen_half_frames.py ../shared/data \
        > docs/runs/frozen_half_frames.txt
"""
from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

import ngc_ros.core.predictor_core as predictor_core
from ngc_ros.core.online_blend import BlendSettings
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.data.sensor_noise import (
    KINECT_V2_NOISE,
    KINECT_V2_TIMING,
    frames_that_arrive,
    kinect_like_stream,
)
from ngc_ros.data.tracker_stream import add_joint_noise, capture_times
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import pooled_errors, score_stream
from ngc_ros.model.runner import ModelRunner

HELD_S, MOVING_S = 10.0, 20.0


def worst(errors: dict[str, np.ndarray]) -> float:
    """NGC over zero velocity at the worst horizon."""
    return float(np.max(errors['NGC'] / errors['zero-velocity']))


def frozen(runner: ModelRunner, clips: list[LabelledClip], level: float, kept: float
           ) -> list[float]:
    """Worst ratio per held pose."""
    out = []
    for i, clip in enumerate(clips):
        times = capture_times(HELD_S, 30.0, dataclasses.replace(KINECT_V2_TIMING, seed=50 + i))
        noise = dataclasses.replace(KINECT_V2_NOISE, jitter_m=KINECT_V2_NOISE.jitter_m * level,
                                    seed=80 + i)
        pose = clip.positions[len(clip.positions) // 2]
        frames = add_joint_noise(np.repeat(pose[None], len(times), 0), noise)
        stamps, arrived = frames_that_arrive(times, frames, kept, 90 + i)
        out.append(worst(pooled_errors([score_stream(clip.name, runner, stamps, arrived,
                                                     'ntu-25')])))
    return out


def summary(values: list[float]) -> str:
    """Median and largest ratio, and how many streams are above 1."""
    return (f'median {np.median(values):.3f} max {max(values):.3f} '
            f'({sum(v > 1 for v in values)} of {len(values)} above 1)')


def with_half_life(half_life_s: float) -> Callable[..., BlendSettings]:
    """BlendSettings with ``half_life_s`` whatever the core asks for."""
    return lambda **given: BlendSettings(**{**given, 'half_life_s': half_life_s})


def main(data_dir: Path) -> None:
    runner = ModelRunner.from_checkpoint()
    clips = subject_clips(data_dir / 'h36m', 11)
    print('# frozen S11 poses: NGC / zero velocity at the worst horizon, per stream')
    for level in (1.0, 3.0):
        for kept in (1.0, 0.5):
            print(f'noise x{level:g}, {kept:.0%} of the frames: '
                  f'{summary(frozen(runner, clips[::3], level, kept))}', flush=True)
    real = load_real_sensors(data_dir / 'real_sensors')
    print('\n# half of the frames, blend half-life: frozen (noise x1) | moving S11, NGC over '
          'the network at 40 / 200 / 400 ms and over zero velocity (mean) | real recordings')
    try:
        for half_life in (1.0, 2.0, 4.0):
            predictor_core.BlendSettings = with_half_life(half_life)
            moving = []
            for i, clip in enumerate(clips[1::3]):
                last = int(min(len(clip.positions), MOVING_S * clip.fps))
                stamps, frames = frames_that_arrive(
                    *kinect_like_stream(clip.positions[:last], clip.fps, 300 + i), 0.5, 300 + i)
                moving.append(score_stream(clip.name, runner, stamps, frames, 'ntu-25'))
            m = pooled_errors(moving)
            recordings = [worst(pooled_errors([score_stream(
                r.name, runner, *frames_that_arrive(r.stamps_s, r.positions, 0.5, 7),
                r.layout, r.up_axis)])) for r in real]
            print(f'{half_life:g} s: {summary(frozen(runner, clips[::3], 1.0, 0.5))} | '
                  f'{np.round((m["NGC"] / m["network alone"])[[0, 4, 9]], 3)} '
                  f'{np.mean(m["NGC"] / m["zero-velocity"]):.3f} | '
                  + ' '.join(f'{r.name.split("/")[1].split("_")[0]} {w:.3f}'
                             for r, w in zip(real, recordings, strict=True)), flush=True)
    finally:
        predictor_core.BlendSettings = BlendSettings


if __name__ == '__main__':
    main(Path(sys.argv[1]))
