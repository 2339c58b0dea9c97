"""Trained checkpoints seen through the evaluation protocols.

``ngc_ros.model.runner.ModelRunner`` works on joint arrays ``(B, tau, N, 3)``;
the motion protocols hand out flat exp-map frames ``(B, 50, D)``. The adapter
reshapes each frame into ``D / 3`` triples (row 0 is the root position, the
others the joints' exp-maps, in file order), feeds the model its last ``tau``
observed frames and cuts its prediction to the requested horizon.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np


class CheckpointMismatchError(ValueError):
    """A checkpoint cannot run the requested protocol (representation, tau, horizon)."""


def load_runner(path: Path | str | None, device: str = 'cpu') -> Any:
    """``ModelRunner.from_checkpoint(path, device=device)`` (None = the embedded default
    model); torch is imported only here."""
    from ngc_ros.model.runner import ModelRunner

    return ModelRunner.from_checkpoint(None if path is None else Path(path), device=device)


class CheckpointPredictor:
    """A :class:`~ngc_ros.evaluation.predictors.MotionPredictor` backed by a model runner."""

    def __init__(self, runner: Any, name: str) -> None:
        meta = runner.meta
        if meta.representation != 'expmap':
            raise CheckpointMismatchError(
                f'{name}: the exp-map protocols need a model trained on exp-maps; this one '
                f'uses {meta.representation!r}')
        self.runner = runner
        self.name = name

    def predict(self, observed: np.ndarray, horizon: int) -> np.ndarray:
        """Predict ``(B, horizon, D)`` from the last ``tau`` of ``observed`` ``(B, T, D)``."""
        meta = self.runner.meta
        batch, frames, values = observed.shape
        if values != 3 * meta.config.num_joints:
            raise CheckpointMismatchError(
                f'{self.name} was trained on {meta.config.num_joints} triples per frame '
                f'({meta.layout}); this dataset has {values // 3}')
        if frames < meta.tau:
            raise CheckpointMismatchError(
                f'{self.name} observes tau={meta.tau} frames; the protocol offers {frames}')
        if horizon > meta.horizon:
            raise CheckpointMismatchError(
                f'{self.name} predicts {meta.horizon} frames; the protocol scores {horizon}')
        joints = observed[:, -meta.tau:].reshape(batch, meta.tau, values // 3, 3)
        future = np.asarray(self.runner.predict(joints))
        return future[:, :horizon].reshape(batch, horizon, values)


class CheckpointClassifier:
    """An :class:`~ngc_ros.evaluation.recognition.ActionClassifier` backed by a model runner.

    Windows are moved into the body frame first when the checkpoint was
    trained that way (``meta.root_relative``), exactly as the inference core
    and the training windows do.
    """

    def __init__(self, runner: Any, name: str) -> None:
        self.runner = runner
        self.name = name

    @property
    def tau(self) -> int:
        """Frames per observed window the model expects."""
        return int(self.runner.meta.tau)

    def _body_frame(self, observed: np.ndarray) -> np.ndarray:
        from ngc_ros.data.body_frame import body_frame

        meta = self.runner.meta
        if not meta.root_relative:
            return observed
        return np.stack([body_frame(window, meta.heading_joints, meta.up_axis,
                                    meta.canonical_heading).to_body(window)
                         for window in observed])

    def classify(self, observed: np.ndarray) -> np.ndarray:
        """0-based class indices ``(B,)`` (newest Viterbi label) for windows ``(B, tau, 25, 3)``."""
        return np.asarray(self.runner.classify(self._body_frame(observed)))

    def log_scores(self, observed: np.ndarray) -> np.ndarray:
        """Log newest-frame class probabilities ``(B, C)`` (CRF marginals) of windows."""
        scores = self.runner.infer(self._body_frame(observed)).scores
        return np.log(np.maximum(scores, 1e-30))
