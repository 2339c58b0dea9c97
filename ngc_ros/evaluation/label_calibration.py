"""The confidence floor below which the node says ``unknown``, calibrated on held-out people.

Held-out clips (a subject and files training did not see) are streamed through the core
as a Kinect-like tracker delivers them, through the label filter of the node's defaults
with no floor and no dwell: its published label is then the leading label, which the
floor judges. At every tick the leading label (of the node's default label set) is
compared with the label of the clip's true class at that instant (through the taxonomy).
The floor is the ``miss_rate`` quantile of the filtered probability of the leading
label over the ticks where it was right: on people like the held-out ones, a right label
is turned into ``unknown`` at most that often (a split-conformal reading of the
threshold), while the labels the filter holds with less confidence than nearly all right
ones are not published as facts. The floor fits the default label set (``controller``);
a node publishing ``classes`` should set its own ``label_unknown_below``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.data.taxonomy import label_of_classes
from ngc_ros.evaluation.stream_scoring import START_NS, stream_predictions
from ngc_ros.training.clip_windows import LabelledClip

#: At most this share of right labels may become ``unknown`` on held-out data. The
#: filtered probabilities of right labels crowd near 1 (successive windows share their
#: frames), so a 10 % share put the floor at 0.97 and turned right labels on the real
#: Kinect v2 / Azure Kinect recordings (less confident: other sensors and people) into
#: ``unknown`` for seconds at a time (10 spells in the 37 s Azure recording); 2 % puts it
#: at 0.83 (calibrated on the held-out S11 and CMU files; S5 was not used).
MISS_RATE = 0.02
#: Seconds streamed per held-out clip (the start of each: the calibration's cost bound).
SECONDS_PER_CLIP = 10.0
SEED = 4242
#: The checkpoint's floor must stay below 1 (a floor of 1 would never publish a class).
MAX_FLOOR = 0.99


@dataclass(frozen=True)
class Calibration:
    """The floor and what it does on the held-out ticks."""

    unknown_below: float
    ticks: int
    accuracy: float             # of the published class, no floor
    unknown_share: float        # ticks the floor turns into unknown
    accepted_accuracy: float    # of the ticks still labelled

    def record(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {'unknown_below': self.unknown_below, 'ticks': self.ticks,
                'accuracy': self.accuracy, 'unknown_share': self.unknown_share,
                'accepted_accuracy': self.accepted_accuracy, 'miss_rate': MISS_RATE,
                'label_set': CoreConfig.label_set,
                'seconds_per_clip': SECONDS_PER_CLIP}


def _held_ticks(runner: Any, clip: LabelledClip, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(confidence, right) per tick of one clip streamed through a Kinect-like tracker."""
    meta = runner.meta
    frames = int(min(len(clip.positions), SECONDS_PER_CLIP * clip.fps + 1))
    times, stream = kinect_like_stream(clip.positions[:frames], clip.fps, seed)
    core = PredictorCore(runner, CoreConfig(label_unknown_below=0.0, label_dwell_s=0.0))
    labels = label_of_classes(meta.class_names, core.config.label_set)
    confidence, right = [], []
    for prediction in stream_predictions(core, times, stream):
        at = int(round((prediction.stamp_ns - START_NS) * 1e-9 * clip.fps))
        confidence.append(prediction.label_probability)
        right.append(prediction.label == labels[clip.labels[min(at, len(clip.labels) - 1)]])
    return np.array(confidence), np.array(right, dtype=bool)


def calibrate_unknown(runner: Any, clips: list[LabelledClip],
                      miss_rate: float = MISS_RATE) -> Calibration:
    """The floor from held-out ``clips`` (labels index the model's classes)."""
    ticks = [_held_ticks(runner, clip, SEED + i) for i, clip in enumerate(clips)]
    confidence = np.concatenate([c for c, _ in ticks])
    right = np.concatenate([r for _, r in ticks])
    if not right.any():
        raise ValueError('no held-out tick was labelled right: no floor can be calibrated')
    # 'lower': an observed confidence, so at most miss_rate of the right ones lie below it.
    floor = min(float(np.quantile(confidence[right], miss_rate, method='lower')), MAX_FLOOR)
    kept = confidence >= floor
    return Calibration(floor, len(right), float(right.mean()), float(1 - kept.mean()),
                       float(right[kept].mean()))
