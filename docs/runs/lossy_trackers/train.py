"""Stage 1 of the default recipe with trackers that lose up to 60 % of their frames
(issue 24, session 26; ``RULE.md`` beside this file): the ``train`` command, with the
training's tracker draw changed for this run only.

    .venv/bin/python docs/runs/lossy_trackers/train.py --config params/train_default.yaml \\
        --data-dir ../shared/data --out runs/lossy_s4 --export runs/lossy_s4/export.pt
"""
from __future__ import annotations

import dataclasses
import sys

import numpy as np

import ngc_ros.data.sensor_noise as sensor_noise
import ngc_ros.data.tracker_views as tracker_views
from ngc_ros.cli import train
from ngc_ros.data.sensor_noise import NoiseSpread
from ngc_ros.data.tracker_stream import JointNoise, TrackerImperfections

#: Share of the clips whose tracker loses many frames, and how many it loses.
LOSSY_SHARE, LOST = 1 / 3, (0.3, 0.6)
drawn = sensor_noise.sampled_tracker_noise


def lossy_tracker(seed: int, spread: NoiseSpread = NoiseSpread()
                  ) -> tuple[float, TrackerImperfections, JointNoise]:
    """The tracker training draws for ``seed``, a LOSSY_SHARE of them losing LOST frames."""
    rate, timing, noise = drawn(seed, spread)
    rng = np.random.default_rng([seed, 5])
    if rng.random() < LOSSY_SHARE:
        timing = dataclasses.replace(timing, drop_prob=float(rng.uniform(*LOST)))
    return rate, timing, noise


if __name__ == '__main__':
    tracker_views.sampled_tracker_noise = lossy_tracker
    sensor_noise.sampled_tracker_noise = lossy_tracker
    sys.exit(train.main(sys.argv[1:]))
