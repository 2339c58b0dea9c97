"""Stage 1 of the default recipe with trackers that lose up to 60 % of their frames
(issue 24, session 26; ``RULE.md`` beside this file): the ``train`` command, with the
training's tracker draw changed for this run only; with ``--lossy-stills`` first (rule 2),
a third of the held-still clips seen through such trackers too.

    .venv/bin/python docs/runs/lossy_trackers/train.py --config params/train_default.yaml \\
        --data-dir ../shared/data --out runs/lossy_s4 --export runs/lossy_s4/export.pt
    .venv/bin/python docs/runs/lossy_trackers/train.py --lossy-stills \\
        --config params/train_default.yaml --data-dir ../shared/data \\
        --out runs/lossy_stills_s4 --export runs/lossy_stills_s4/export.pt
"""
from __future__ import annotations

import dataclasses
import sys
from collections.abc import Callable

import numpy as np

import ngc_ros.data.sensor_noise as sensor_noise
import ngc_ros.data.tracker_views as tracker_views
from ngc_ros.cli import train
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.sensor_noise import NoiseSpread
from ngc_ros.data.tracker_stream import JointNoise, TrackerImperfections
from ngc_ros.data.tracker_views import TrackerConditions

#: Share of the clips whose tracker loses many frames, and how many it loses.
LOSSY_SHARE, LOST = 1 / 3, (0.3, 0.6)
#: The capture rate of a lossy held-still clip's tracker.
STILL_RATE_HZ = 30.0
drawn = sensor_noise.sampled_tracker_noise
held_still = tracker_views.still_clips


def lossy_tracker(seed: int, spread: NoiseSpread = NoiseSpread()
                  ) -> tuple[float, TrackerImperfections, JointNoise]:
    """The tracker training draws for ``seed``, a LOSSY_SHARE of them losing LOST frames."""
    rate, timing, noise = drawn(seed, spread)
    rng = np.random.default_rng([seed, 5])
    if rng.random() < LOSSY_SHARE:
        timing = dataclasses.replace(timing, drop_prob=float(rng.uniform(*LOST)))
    return rate, timing, noise


def lossy_still_clips(clip: LabelledClip, label: int, period_s: float,
                      conditions: TrackerConditions, seed: int,
                      noise_of: Callable[[int], JointNoise] | None = None
                      ) -> list[LabelledClip]:
    """The training's held-still clips of ``clip``, a LOSSY_SHARE of them (drawn per held
    pose) instead captured at STILL_RATE_HZ by a tracker losing LOST of its frames, with
    the same joint noise, and resampled onto the model's grid."""
    clips = held_still(clip, label, period_s, conditions, seed, noise_of)
    poses = np.random.default_rng(seed).integers(0, len(clip.positions),
                                                 conditions.stills_per_clip)
    frames = int(round(conditions.still_seconds * STILL_RATE_HZ)) + 1
    out = []
    for k, (still, index) in enumerate(zip(clips, poses, strict=True)):
        pick = np.random.default_rng([seed, k, 11])
        if pick.random() >= LOSSY_SHARE:
            out.append(still)
            continue
        noise = (noise_of or (lambda s: dataclasses.replace(conditions.noise, seed=s)))(
            seed + 7 * k)
        held = LabelledClip(np.repeat(clip.positions[index:index + 1], frames, axis=0),
                            np.full(frames, label), STILL_RATE_HZ, clip.name)
        timing = TrackerImperfections(jitter_ms=0.7, drop_prob=float(pick.uniform(*LOST)),
                                      seed=seed + 7 * k + 3)
        out.append(tracker_views.tracked_clip(held, period_s, STILL_RATE_HZ, timing, noise,
                                              f'still {k}, lossy'))
    return out


if __name__ == '__main__':
    tracker_views.sampled_tracker_noise = lossy_tracker
    sensor_noise.sampled_tracker_noise = lossy_tracker
    argv = sys.argv[1:]
    if argv[:1] == ['--lossy-stills']:
        tracker_views.still_clips = lossy_still_clips
        argv = argv[1:]
    sys.exit(train.main(argv))
