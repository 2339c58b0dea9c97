"""The confidence floor below which the node says ``unknown``, calibrated on held-out people.

Held-out clips (a subject and files training did not see) are streamed through the core
as a Kinect-like tracker delivers them (:mod:`ngc_ros.evaluation.held_out_streams`),
through the label filter of the node's defaults with no floor and no dwell: its
published label is then the leading label, which the floor judges. At every tick the
leading label (of the node's default label set) is compared with the label of the clip's
true class at that instant (through the taxonomy).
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

from ngc_ros.core.predictor_core import CoreConfig
from ngc_ros.data.taxonomy import label_of_classes
from ngc_ros.evaluation.held_out_streams import SECONDS_PER_CLIP, HeldOutStream
from ngc_ros.evaluation.stream_scoring import START_NS

#: At most this share of right labels may become ``unknown`` on held-out data. The
#: filtered probabilities of right labels crowd near 1 (successive windows share their
#: frames), so a 10 % share put the floor at 0.97 and turned right labels on the real
#: Kinect v2 / Azure Kinect recordings (less confident: other sensors and people) into
#: ``unknown`` for seconds at a time (10 spells in the 37 s Azure recording); 2 % puts it
#: at 0.83 (calibrated on the held-out S11 and CMU files; S5 was not used).
MISS_RATE = 0.02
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


def held_ticks(runner: Any, stream: HeldOutStream) -> tuple[np.ndarray, np.ndarray]:
    """(confidence, right) per tick of one streamed held-out clip."""
    clip = stream.clip
    labels = label_of_classes(runner.meta.class_names, CoreConfig.label_set)
    confidence, right = [], []
    for prediction in stream.predictions:
        at = int(round((prediction.stamp_ns - START_NS) * 1e-9 * clip.fps))
        confidence.append(prediction.label_probability)
        right.append(prediction.label == labels[clip.labels[min(at, len(clip.labels) - 1)]])
    return np.array(confidence), np.array(right, dtype=bool)


def calibrate_unknown(runner: Any, streams: list[HeldOutStream],
                      miss_rate: float = MISS_RATE) -> Calibration:
    """The floor from the streamed held-out clips (labels index the model's classes)."""
    ticks = [held_ticks(runner, stream) for stream in streams]
    confidence = np.concatenate([c for c, _ in ticks])
    right = np.concatenate([r for _, r in ticks])
    if not right.any():
        raise ValueError('no held-out tick was labelled right: no floor can be calibrated')
    # 'lower': an observed confidence, so at most miss_rate of the right ones lie below it.
    floor = min(float(np.quantile(confidence[right], miss_rate, method='lower')), MAX_FLOOR)
    kept = confidence >= floor
    return Calibration(floor, len(right), float(right.mean()), float(1 - kept.mean()),
                       float(right[kept].mean()))
