"""Training windows, normalisation statistics and the body-centred canonical frame.

* :func:`sliding_windows` cuts a labelled sequence ``(T, N, 3)`` into
  ``tau`` observed + ``horizon`` future frames, every ``stride`` frames.
* :class:`NormStats` standardises coordinates and round-trips through plain
  JSON-serialisable dicts, so it can be stored in a checkpoint.

The body-centred frame that windows are expressed in before the model sees
them is :mod:`ngc_ros.data.body_frame`, shared by training and inference.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


class WindowError(ValueError):
    """Window, normalisation or canonical-frame input of the wrong shape or value."""


@dataclass(frozen=True)
class WindowSet:
    """Training windows: ``observed (W, tau, N, 3)``, ``future (W, horizon, N, 3)``.

    ``labels (W, tau)`` are the per-frame class indices of the observed frames.
    """

    observed: np.ndarray
    future: np.ndarray
    labels: np.ndarray

    def __len__(self) -> int:
        return self.observed.shape[0]

    @classmethod
    def concatenate(cls, sets: Sequence[WindowSet]) -> WindowSet:
        """All windows of ``sets`` (which must share tau, horizon and N), in order."""
        if not sets:
            raise WindowError('cannot concatenate an empty list of window sets')
        shapes = {(s.observed.shape[1:], s.future.shape[1:]) for s in sets}
        if len(shapes) != 1:
            raise WindowError(f'window sets differ in (tau, N, 3)/(horizon, N, 3): {shapes}')
        return cls(np.concatenate([s.observed for s in sets]),
                   np.concatenate([s.future for s in sets]),
                   np.concatenate([s.labels for s in sets]))


def sliding_windows(frames: np.ndarray, labels: np.ndarray, tau: int, horizon: int,
                    stride: int = 1) -> WindowSet:
    """Every window of ``tau + horizon`` consecutive frames starting at 0, stride, 2*stride...

    ``frames`` is ``(T, N, 3)``, ``labels`` ``(T,)`` integer classes. A
    sequence shorter than ``tau + horizon`` gives zero windows. The arrays are
    copies, not views of ``frames``.
    """
    frames = np.asarray(frames)
    labels = np.asarray(labels)
    if frames.ndim != 3 or frames.shape[2] != 3:
        raise WindowError(f'frames must have shape (T, N, 3), got {frames.shape}')
    if labels.shape != frames.shape[:1]:
        raise WindowError(f'labels must have shape ({frames.shape[0]},), got {labels.shape}')
    if tau < 1 or horizon < 0 or stride < 1:
        raise WindowError(f'need tau >= 1, horizon >= 0, stride >= 1; got {tau}, {horizon}, '
                          f'{stride}')
    length = tau + horizon
    starts = np.arange(0, frames.shape[0] - length + 1, stride)
    index = starts[:, None] + np.arange(length)[None, :]
    windows = frames[index]
    return WindowSet(windows[:, :tau], windows[:, tau:], labels[index[:, :tau]])


@dataclass(frozen=True)
class NormStats:
    """Per-coordinate mean and standard deviation, shape ``(3,)`` or per joint ``(N, 3)``."""

    mean: np.ndarray
    std: np.ndarray

    def __post_init__(self) -> None:
        mean, std = np.asarray(self.mean, dtype=np.float64), np.asarray(self.std, np.float64)
        if mean.shape != std.shape or mean.shape[-1:] != (3,) or mean.ndim not in (1, 2):
            raise WindowError(f'mean and std must both be (3,) or (N, 3), got {mean.shape} '
                              f'and {std.shape}')
        if not np.all(np.isfinite(mean)) or not np.all(std > 0):
            raise WindowError('mean must be finite and std positive')
        object.__setattr__(self, 'mean', mean)
        object.__setattr__(self, 'std', std)

    @classmethod
    def fit(cls, frames: np.ndarray, per_joint: bool = False,
            min_std: float = 1e-6) -> NormStats:
        """Statistics of ``frames (..., N, 3)``: over all joints, or per joint.

        Standard deviations below ``min_std`` (a coordinate that never changes)
        are raised to it so that :meth:`apply` never divides by zero.
        """
        frames = np.asarray(frames, dtype=np.float64)
        if frames.ndim < 2 or frames.shape[-1] != 3 or frames.size == 0:
            raise WindowError(f'frames must be a non-empty (..., N, 3) array, got {frames.shape}')
        samples = frames.reshape(-1, frames.shape[-2], 3) if per_joint else frames.reshape(-1, 3)
        return cls(samples.mean(axis=0), np.maximum(samples.std(axis=0), min_std))

    def apply(self, frames: np.ndarray) -> np.ndarray:
        """``(frames - mean) / std``."""
        return (np.asarray(frames) - self.mean) / self.std

    def invert(self, frames: np.ndarray) -> np.ndarray:
        """``frames * std + mean``, the inverse of :meth:`apply`."""
        return np.asarray(frames) * self.std + self.mean

    def to_dict(self) -> dict[str, list]:
        """``{'mean': [...], 'std': [...]}`` with plain (nested) float lists."""
        return {'mean': self.mean.tolist(), 'std': self.std.tolist()}

    @classmethod
    def from_dict(cls, data: dict[str, list]) -> NormStats:
        """Inverse of :meth:`to_dict`; :class:`WindowError` on missing keys or bad shapes."""
        missing = {'mean', 'std'} - set(data)
        if missing:
            raise WindowError(f'normalisation statistics lack {sorted(missing)}')
        return cls(np.array(data['mean'], dtype=np.float64),
                   np.array(data['std'], dtype=np.float64))

