"""Continuous labelled clips -> training windows in the model's body frame.

The same transform as the inference core: resample onto the model's frame
period, then express each (observed + future) window relative to the root of
the newest observed frame, turned to the canonical heading. Several phase
offsets of the resampling grid turn one high-rate clip into more windows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.core.body_frame import body_frame
from ngc_ros.core.resample import resample
from ngc_ros.training.window_dataset import WindowArrays


@dataclass(frozen=True)
class LabelledClip:
    """One continuous recording: positions (T, N, 3) metres at ``fps``, per-frame labels."""

    positions: np.ndarray
    labels: np.ndarray
    fps: float
    name: str = ''

    def __post_init__(self) -> None:
        """Positions and labels must describe the same frames."""
        if len(self.positions) != len(self.labels):
            raise ValueError(f'{self.name}: {len(self.positions)} frames but '
                             f'{len(self.labels)} labels')

    def split(self, fraction: float) -> tuple[LabelledClip, LabelledClip]:
        """(first part, held-out last part) at ``fraction`` of the frames."""
        cut = int(round(len(self.positions) * fraction))
        head = LabelledClip(self.positions[:cut], self.labels[:cut], self.fps, self.name)
        tail = LabelledClip(self.positions[cut:], self.labels[cut:], self.fps, self.name)
        return head, tail


def resample_clip(clip: LabelledClip, period_s: float, offset_s: float = 0.0
                  ) -> tuple[np.ndarray, np.ndarray]:
    """Positions and labels on a grid of ``period_s`` starting ``offset_s`` into the clip.

    Labels take the nearest original frame.
    """
    stamps = np.rint(np.arange(len(clip.positions)) / clip.fps * 1e9).astype(np.int64)
    grid = np.arange(offset_s, stamps[-1] * 1e-9 + 1e-12, period_s)
    times = np.rint(grid * 1e9).astype(np.int64)
    positions = resample(stamps, clip.positions, times)
    nearest = np.clip(np.rint(grid * clip.fps).astype(int), 0, len(clip.labels) - 1)
    return positions, clip.labels[nearest]


def clip_windows(clips: list[LabelledClip], tau: int, horizon: int, period_s: float,
                 heading_joints: tuple[int, int, int], up_axis: str = 'z',
                 phases: int = 1, stride: int = 1, canonical_heading: bool = True,
                 body_relative: bool = True) -> WindowArrays:
    """Body-frame windows of every clip, ``phases`` resampling offsets per clip.

    ``body_relative=False`` keeps the values as they are (exp-map data).
    """
    observed, future, labels = [], [], []
    length = tau + horizon
    for clip in clips:
        for phase in range(phases):
            if len(clip.positions) < 2:
                continue
            positions, frame_labels = resample_clip(clip, period_s, phase * period_s / phases)
            for start in range(0, len(positions) - length + 1, stride):
                local = positions[start:start + length]
                if body_relative:
                    frame = body_frame(local[:tau], heading_joints, up_axis, canonical_heading)
                    local = frame.to_body(local)
                observed.append(local[:tau])
                future.append(local[tau:])
                labels.append(frame_labels[start:start + tau])
    if not observed:
        raise ValueError(f'no clip is long enough for a window of {length} frames')
    return WindowArrays(np.stack(observed), np.stack(future), np.stack(labels))
