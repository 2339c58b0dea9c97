"""How far each prediction was from what the bag itself shows afterwards.

A replayed bag holds the future of every prediction: the frames that arrive later. For
each body the newest observed frame of every prediction (already in the model's joint
layout) forms the truth series; each predicted step is compared with that series,
linearly interpolated at the step's stamp, as the mean per-joint position error. A step
is only scored when truth frames on both sides lie within the same continuous stretch
of input (no reset, no gap over `max_gap_s` in between).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ngc_ros.core.predictor_core import Prediction


@dataclass
class _Stretch:
    """One continuous stretch of a body's input: truth samples and predictions made in it."""

    stamps: list[int] = field(default_factory=list)
    frames: list[np.ndarray] = field(default_factory=list)
    predictions: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)


class PredictionErrors:
    """Accumulates predictions; `mean_error_m()` scores them per horizon step."""

    def __init__(self, horizon: int, max_gap_s: float) -> None:
        self.horizon = horizon
        self._max_gap_ns = int(max_gap_s * 1e9)
        self._stretches: dict[int, list[_Stretch]] = {}

    def add(self, prediction: Prediction) -> None:
        """Record a prediction and its newest observed frame as truth."""
        stretches = self._stretches.setdefault(prediction.body_id, [_Stretch()])
        current = stretches[-1]
        stamp = prediction.stamp_ns
        if current.stamps and not 0 < stamp - current.stamps[-1] <= self._max_gap_ns:
            current = _Stretch()
            stretches.append(current)
        current.stamps.append(stamp)
        current.frames.append(prediction.observed[-1])
        current.predictions.append((prediction.future_stamps_ns, prediction.future))

    def mean_error_m(self) -> tuple[np.ndarray, np.ndarray]:
        """(mean error in metres, number of scored predictions), both `(horizon,)`.

        The error is NaN at a step no prediction could be scored at.
        """
        total = np.zeros(self.horizon)
        count = np.zeros(self.horizon, dtype=np.int64)
        for stretch in (s for body in self._stretches.values() for s in body):
            stamps = np.asarray(stretch.stamps)
            frames = np.stack(stretch.frames)
            for future_stamps, future in stretch.predictions:
                truth, scored = _interpolate(stamps, frames, future_stamps, self._max_gap_ns)
                errors = np.linalg.norm(future[scored] - truth, axis=-1).mean(axis=-1)
                total[scored] += errors
                count[scored] += 1
        with np.errstate(invalid='ignore', divide='ignore'):
            return total / count, count


def _interpolate(stamps: np.ndarray, frames: np.ndarray, targets: np.ndarray,
                 max_gap_ns: int) -> tuple[np.ndarray, np.ndarray]:
    """Truth frames at the scorable `targets`, and the mask of those targets."""
    upper = np.searchsorted(stamps, targets, side='left')
    scored = (upper < len(stamps)) & (upper > 0)
    upper = np.minimum(upper, len(stamps) - 1)
    lower = np.maximum(upper - 1, 0)
    exact = stamps[upper] == targets
    lower = np.where(exact, upper, lower)
    scored |= exact
    scored &= stamps[upper] - stamps[lower] <= max_gap_ns
    span = np.maximum(stamps[upper] - stamps[lower], 1)
    weight = ((targets - stamps[lower]) / span)[:, None, None]
    truth = frames[lower] * (1.0 - weight) + frames[upper] * weight
    return truth[scored], scored
