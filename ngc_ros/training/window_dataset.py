"""Training samples as tensors: observed window, future frames, per-frame labels."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from torch.utils.data import Dataset


@dataclass
class WindowArrays:
    """Windows already in the model's input space (body frame, not yet normalised)."""

    observed: np.ndarray   # (S, tau, N, 3)
    future: np.ndarray     # (S, H, N, 3)
    labels: np.ndarray     # (S, tau) class indices

    def __post_init__(self) -> None:
        """Check that the three arrays describe the same samples."""
        s = len(self.observed)
        if len(self.future) != s or len(self.labels) != s:
            raise ValueError(f'sample counts differ: observed {s}, future {len(self.future)}, '
                             f'labels {len(self.labels)}')
        if self.labels.shape[1:] != self.observed.shape[1:2]:
            raise ValueError('labels must be (S, tau)')

    def __len__(self) -> int:
        return len(self.observed)

    def subset(self, index: np.ndarray) -> WindowArrays:
        """The samples at ``index``."""
        return WindowArrays(self.observed[index], self.future[index], self.labels[index])


class WindowDataset(Dataset):
    """Normalised float32 tensors for the DataLoader."""

    def __init__(self, arrays: WindowArrays, mean: np.ndarray, std: np.ndarray) -> None:
        self.observed = torch.from_numpy(((arrays.observed - mean) / std).astype(np.float32))
        self.future = torch.from_numpy(((arrays.future - mean) / std).astype(np.float32))
        self.labels = torch.from_numpy(arrays.labels.astype(np.int64))

    def __len__(self) -> int:
        return len(self.labels)

    def __getitem__(self, i: int) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        return self.observed[i], self.future[i], self.labels[i]


def coordinate_stats(arrays: WindowArrays) -> tuple[np.ndarray, np.ndarray]:
    """Per-coordinate mean and std over all observed and future frames (3,) each."""
    points = np.concatenate((arrays.observed.reshape(-1, 3), arrays.future.reshape(-1, 3)))
    return points.mean(axis=0), np.maximum(points.std(axis=0), 1e-6)
