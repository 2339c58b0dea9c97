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

A filter's first ticks have seen less evidence, so their probabilities are lower for
the same rightness (a first window alone gives a right ``standing`` 0.5-0.7 where the
filter holds 0.9 later): judged by the one floor, every body would start ``unknown``
and change label a tick or a few later. So the floors of the first ticks are calibrated
the same way on those ticks alone (:func:`young_floors`): the filter is run afresh from
every :data:`START_STRIDE`-th tick of every held-out stream (on the stored per-tick
network scores, no network call), and the ``n``-th tick of all those runs gives the
``n``-th floor, for as many ticks as it stays below the floor of all ticks.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, PredictorCore
from ngc_ros.data.taxonomy import label_of_classes
from ngc_ros.evaluation.held_out_streams import SECONDS_PER_CLIP, HeldOutStream
from ngc_ros.evaluation.stream_scoring import START_NS

#: At most this share of right labels may become ``unknown`` on held-out data. The
#: filtered probabilities of right labels crowd near 1 (successive windows share their
#: frames), so a 10 % share put the floor at 0.97 and turned right labels on the real
#: Kinect v2 / Azure Kinect recordings (less confident: other sensors and people) into
#: ``unknown`` for seconds at a time (10 spells in the 37 s Azure recording); 2 % puts it
#: at 0.83, 0.86 since the first window enters the filter at full weight (calibrated on
#: the held-out S11 and CMU files; S5 was not used).
MISS_RATE = 0.02
#: The checkpoint's floor must stay below 1 (a floor of 1 would never publish a class).
MAX_FLOOR = 0.99
#: A fresh filter is started at every this many ticks of each held-out stream for the
#: floors of the first ticks (more starts than streams: 1,771 per tick count on the
#: default model's 36 streams).
START_STRIDE = 5
#: At most this many first ticks get a floor of their own.
MAX_YOUNG_TICKS = 30


@dataclass(frozen=True)
class Calibration:
    """The floor and what it does on the held-out ticks."""

    unknown_below: float
    #: The floors of a filter's first ticks (``unknown_below`` after them).
    unknown_below_first: tuple[float, ...]
    ticks: int
    accuracy: float             # of the published class, no floor
    unknown_share: float        # ticks the floor turns into unknown
    accepted_accuracy: float    # of the ticks still labelled

    def record(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {'unknown_below': self.unknown_below,
                'unknown_below_first': list(self.unknown_below_first), 'ticks': self.ticks,
                'accuracy': self.accuracy, 'unknown_share': self.unknown_share,
                'accepted_accuracy': self.accepted_accuracy, 'miss_rate': MISS_RATE,
                'label_set': CoreConfig.label_set,
                'seconds_per_clip': SECONDS_PER_CLIP, 'start_stride': START_STRIDE}


def true_label(stream: HeldOutStream, stamp_ns: int, labels: tuple[str, ...]) -> str:
    """The label (of ``labels``, per model class) of the clip's true class at a tick."""
    clip = stream.clip
    at = int(round((stamp_ns - START_NS) * 1e-9 * clip.fps))
    return labels[clip.labels[min(at, len(clip.labels) - 1)]]


def held_ticks(runner: Any, stream: HeldOutStream) -> tuple[np.ndarray, np.ndarray]:
    """(confidence, right) per tick of one streamed held-out clip."""
    labels = label_of_classes(runner.meta.class_names, CoreConfig.label_set)
    return (np.array([p.label_probability for p in stream.predictions]),
            np.array([p.label == true_label(stream, p.stamp_ns, labels)
                      for p in stream.predictions], dtype=bool))


def floor_of(confidence: np.ndarray, right: np.ndarray, miss_rate: float) -> float:
    """The ``miss_rate`` quantile of the ``confidence`` of the ``right`` ticks, below
    :data:`MAX_FLOOR`."""
    if not right.any():
        raise ValueError('no held-out tick was labelled right: no floor can be calibrated')
    # 'lower': an observed confidence, so at most miss_rate of the right ones lie below it.
    return min(float(np.quantile(confidence[right], miss_rate, method='lower')), MAX_FLOOR)


def young_ticks(runner: Any, streams: list[HeldOutStream], count: int
                ) -> tuple[np.ndarray, np.ndarray]:
    """(confidence, right), each (runs, ``count``): a fresh filter of the node's defaults
    (no floor, no dwell) run over ``count`` ticks from every :data:`START_STRIDE`-th tick of
    every stream, on the network scores the stream's predictions carry."""
    core = PredictorCore(runner, CoreConfig(label_unknown_below=0.0, label_dwell_s=0.0))
    labels = label_of_classes(runner.meta.class_names, CoreConfig.label_set)
    confidence, right = [], []
    for stream in streams:
        predictions = stream.predictions
        for start in range(0, len(predictions) - count + 1, START_STRIDE):
            run = core.new_label_filter()
            for p in predictions[start:start + count]:
                out = run.update(p.stamp_ns, p.scores)
                confidence.append(out.label_probability)
                right.append(out.label == true_label(stream, p.stamp_ns, labels))
    return (np.array(confidence).reshape(-1, count),
            np.array(right, dtype=bool).reshape(-1, count))


def young_floors(confidence: np.ndarray, right: np.ndarray, floor: float,
                 miss_rate: float) -> tuple[float, ...]:
    """Per tick ``n`` (column) the floor of those ticks, kept from falling from one tick to
    the next, for the ticks before the first whose floor reaches ``floor`` (the floor
    of all ticks)."""
    young: list[float] = []
    for n in range(confidence.shape[1]):
        if not right[:, n].any():
            break
        value = max([floor_of(confidence[:, n], right[:, n], miss_rate), *young[-1:]])
        if value >= floor:
            break
        young.append(value)
    return tuple(young)


def calibrate_unknown(runner: Any, streams: list[HeldOutStream],
                      miss_rate: float = MISS_RATE) -> Calibration:
    """The floors from the streamed held-out clips (labels index the model's classes)."""
    ticks = [held_ticks(runner, stream) for stream in streams]
    confidence = np.concatenate([c for c, _ in ticks])
    right = np.concatenate([r for _, r in ticks])
    floor = floor_of(confidence, right, miss_rate)
    young = young_floors(*young_ticks(runner, streams, MAX_YOUNG_TICKS), floor, miss_rate)
    kept = confidence >= floor
    return Calibration(floor, young, len(right), float(right.mean()), float(1 - kept.mean()),
                       float(right[kept].mean()))
