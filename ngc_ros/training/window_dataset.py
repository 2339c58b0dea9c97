"""Training samples as tensors: normalised observed window, future frames, per-frame labels."""
from __future__ import annotations

import numpy as np
import torch
from torch.utils.data import Dataset

from ngc_ros.data.windows import NormStats, WindowSet


class WindowDataset(Dataset):
    """Normalised float32 tensors of a WindowSet, for the DataLoader."""

    def __init__(self, windows: WindowSet, stats: NormStats) -> None:
        self.observed = torch.from_numpy(stats.apply(windows.observed).astype(np.float32))
        self.future = torch.from_numpy(stats.apply(windows.future).astype(np.float32))
        self.labels = torch.from_numpy(windows.labels.astype(np.int64))

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        return self.observed[i], self.future[i], self.labels[i]


def window_stats(windows: WindowSet, per_joint: bool = False) -> NormStats:
    """Statistics over every observed and future frame: per coordinate ``(3,)`` or per joint.

    Positions share one scale across joints (x, y, z mean the same thing for
    every joint); exp-map data need ``per_joint=True`` because triple 0 is the
    root position in millimetres while the other triples are radians.
    """
    return NormStats.fit(np.concatenate((windows.observed, windows.future), axis=1),
                         per_joint=per_joint)


def expmap_stats(windows: WindowSet) -> NormStats:
    """Exp-map statistics: a mean per value, one shared scale for all angles.

    Triple 0 (the root position, in the skeleton's length unit) keeps a scale
    per coordinate; every exp-map value (radians) is divided by the same pooled
    standard deviation, so the loss in normalised units stays proportional to
    the angle error the benchmarks score. A scale per angle value would blow
    up near-constant angles and spend the loss on them.
    """
    frames = np.concatenate((windows.observed, windows.future), axis=1)
    per_value = NormStats.fit(frames, per_joint=True)
    angles = frames[..., 1:, :] - per_value.mean[1:]
    std = per_value.std.copy()
    std[1:] = max(float(np.sqrt(np.mean(angles ** 2))), 1e-6)
    return NormStats(per_value.mean, std)


def displacement_scale(windows: WindowSet, stats: NormStats) -> float:
    """RMS frame-to-frame displacement of the normalised future frames (for NGCConfig)."""
    frames = stats.apply(np.concatenate((windows.observed[:, -1:], windows.future), axis=1))
    return float(np.sqrt(np.mean(np.diff(frames, axis=1) ** 2)))
