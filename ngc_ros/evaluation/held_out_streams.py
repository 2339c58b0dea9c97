"""A training recipe's held-out clips streamed through the core as a tracker delivers them.

The calibrations stored in a checkpoint (the ``unknown`` floor,
:mod:`ngc_ros.evaluation.label_calibration`; the prediction bounds,
:mod:`ngc_ros.evaluation.bound_calibration`) measure what the node publishes on people it
never trained on: the held-out clips (a subject and files training did not see) through
a Kinect-like tracker drawn per clip, tick by tick through the core (resampling, body
frame, online blend, label filter). Both read the same streams, so a checkpoint is
calibrated with one pass over them.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.core.predictor_core import CoreConfig, Prediction, PredictorCore
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.evaluation.stream_scoring import stream_predictions

#: Seconds streamed per held-out clip (the start of each: the calibrations' cost bound).
SECONDS_PER_CLIP = 10.0
SEED = 4242


@dataclass(frozen=True)
class HeldOutStream:
    """One held-out clip as the tracker delivered it, and what the core published."""

    clip: LabelledClip
    stamps_s: np.ndarray        # (T,) capture times of the tracker's frames
    frames: np.ndarray          # (T, N, 3) the tracker's frames (the model's layout)
    predictions: list[Prediction]


def stream_held_out(runner: Any, clips: list[LabelledClip]) -> list[HeldOutStream]:
    """The first :data:`SECONDS_PER_CLIP` of each clip through a tracker drawn with seed
    ``SEED + i`` and a fresh core of the node's defaults, but for the label filter: no
    ``unknown`` floor and no dwell, so its label is the leading one (what the floor judges)."""
    streams = []
    for i, clip in enumerate(clips):
        frames = int(min(len(clip.positions), SECONDS_PER_CLIP * clip.fps + 1))
        times, stream = kinect_like_stream(clip.positions[:frames], clip.fps, SEED + i)
        core = PredictorCore(runner, CoreConfig(label_unknown_below=0.0, label_dwell_s=0.0))
        streams.append(HeldOutStream(clip, times, stream,
                                     stream_predictions(core, times, stream)))
    return streams
