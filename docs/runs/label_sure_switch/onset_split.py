"""Where the label's delay after a walk starts comes from (issue 24, session 25).

The first 4 s of each held-out S11 walking-class take (the person starts from rest)
through a Kinect-like tracker (seed 300 + i) and the core of the node's defaults: per
take the time from the first walking frame to the first tick whose network marginal of
``walking`` passes 0.5, whose filtered probability does, and whose published label is
``walking``.

    .venv/bin/python docs/runs/label_sure_switch/onset_split.py ../shared/data > onset_split.txt
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data import taxonomy
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import START_NS, stream_predictions
from ngc_ros.model.runner import ModelRunner

SECONDS, SEED = 4.0, 300


def after(mask: np.ndarray, stamps: np.ndarray, start: float) -> str:
    """Seconds from ``start`` to the first tick at or after it where ``mask`` holds."""
    ticks = np.flatnonzero(mask & (stamps >= start))
    return f'{stamps[ticks[0]] - start:.2f}' if ticks.size else 'never'


def main(data_dir: Path) -> None:
    runner = ModelRunner.from_checkpoint()
    walking = taxonomy.class_index('walking')
    label_of = taxonomy.label_of_classes(runner.meta.class_names, CoreConfig.label_set)
    group = np.array([label == 'walking' for label in label_of])
    takes = [c for c in subject_clips(data_dir / 'h36m', 11)
             if taxonomy.taxonomy_class(c.name.split('/')[1].rsplit('_', 1)[0]) == 'walking']
    print('# take | walk starts (s) | then network > 0.5 | filtered > 0.5 | published (s)')
    for i, clip in enumerate(takes):
        frames = int(SECONDS * clip.fps + 1)
        times, stream = kinect_like_stream(clip.positions[:frames], clip.fps, SEED + i)
        predictions = stream_predictions(PredictorCore(runner, CoreConfig()), times, stream)
        stamps = np.array([(p.stamp_ns - START_NS) * 1e-9 for p in predictions])
        at = np.clip(np.rint(stamps * clip.fps).astype(np.int64), 0, len(clip.labels) - 1)
        start = stamps[np.argmax(clip.labels[at] == walking)]

        network = np.array([p.scores[group].sum() for p in predictions])
        filtered = np.array([p.filtered_scores[group].sum() for p in predictions])
        published = np.array([p.label == 'walking' for p in predictions])
        print(f'{clip.name:22s} | {start:.2f} | {after(network > 0.5, stamps, start)} | '
              f'{after(filtered > 0.5, stamps, start)} | {after(published, stamps, start)}')


if __name__ == '__main__':
    main(Path(sys.argv[1]))
