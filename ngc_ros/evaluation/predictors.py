"""What the evaluation calls: the predictor protocol and the two classic baselines.

A predictor receives observed frames ``(B, tau, D)`` in the dataset's own flat
representation (99 values per H3.6M frame, 117 per CMU frame: root position
then one exp-map per joint) and returns ``(B, horizon, D)`` in the same
representation. Trained models are wrapped by
:mod:`ngc_ros.evaluation.checkpoint`; the baselines below are used the same way.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np


class MotionPredictor(Protocol):
    """Anything that extrapolates observed frames; ``name`` labels its table row."""

    name: str

    def predict(self, observed: np.ndarray, horizon: int) -> np.ndarray:
        """Future frames ``(B, horizon, D)`` following ``observed`` ``(B, tau, D)``."""
        ...


def _check_observed(observed: np.ndarray, min_frames: int, who: str) -> np.ndarray:
    """``observed`` as float64 ``(B, tau, D)`` with at least ``min_frames`` frames."""
    observed = np.asarray(observed, dtype=np.float64)
    if observed.ndim != 3 or observed.shape[1] < min_frames:
        raise ValueError(f'{who} needs observed frames of shape (B, tau >= {min_frames}, D), '
                         f'got {observed.shape}')
    return observed


class ZeroVelocity:
    """Repeat the last observed frame (the "ZeroV" row of Martinez et al.)."""

    name = 'zero-velocity'

    def predict(self, observed: np.ndarray, horizon: int) -> np.ndarray:
        """``horizon`` copies of the last observed frame."""
        observed = _check_observed(observed, 1, self.name)
        return np.repeat(observed[:, -1:], horizon, axis=1)


class ConstantVelocity:
    """Extrapolate the last frame-to-frame displacement linearly.

    The displacement is taken on the stored values (exp-map coordinates), not
    on rotations, like every other extrapolation in this representation.
    """

    name = 'constant-velocity'

    def predict(self, observed: np.ndarray, horizon: int) -> np.ndarray:
        """``last + k * (last - previous)`` for ``k = 1 .. horizon``."""
        observed = _check_observed(observed, 2, self.name)
        last = observed[:, -1:]
        velocity = last - observed[:, -2:-1]
        steps = np.arange(1, horizon + 1, dtype=np.float64)[None, :, None]
        return last + steps * velocity


#: Baselines selectable by name wherever a model is expected.
BASELINES: dict[str, type[ZeroVelocity] | type[ConstantVelocity]] = {
    ZeroVelocity.name: ZeroVelocity,
    ConstantVelocity.name: ConstantVelocity,
}
