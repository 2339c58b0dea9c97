"""Continuous labelled clips -> training windows in the model's body frame.

The same transform as the inference core: resample onto the model's frame
period, then express each (observed + future) window relative to the root of
the newest observed frame, turned to the canonical heading. Several phase
offsets of the resampling grid turn one high-rate clip into more windows.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ngc_ros.data.body_frame import body_frame
from ngc_ros.data.interpolation import interpolate_frames, span_grid
from ngc_ros.data.layouts import Layout
from ngc_ros.data.windows import WindowSet, sliding_windows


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
    stamps = np.arange(len(clip.positions)) / clip.fps
    grid = span_grid(offset_s, stamps[-1], period_s)
    positions = interpolate_frames(stamps, clip.positions, grid)
    nearest = np.clip(np.rint(grid * clip.fps).astype(int), 0, len(clip.labels) - 1)
    return positions, clip.labels[nearest]


def clip_windows(clips: list[LabelledClip], tau: int, horizon: int, period_s: float,
                 heading_joints: tuple[int, int, int], up_axis: str = 'z',
                 phases: int = 1, stride: int = 1, canonical_heading: bool = True,
                 body_relative: bool = True) -> WindowSet:
    """Body-frame windows of every clip, ``phases`` resampling offsets per clip.

    ``body_relative=False`` keeps the values as they are (exp-map data).
    """
    sets = []
    for clip in clips:
        for phase in range(phases if len(clip.positions) > 1 else 0):
            positions, labels = resample_clip(clip, period_s, phase * period_s / phases)
            windows = sliding_windows(positions, labels, tau, horizon, stride)
            if body_relative:
                for i in range(len(windows)):
                    frame = body_frame(windows.observed[i], heading_joints, up_axis,
                                       canonical_heading)
                    windows.observed[i] = frame.to_body(windows.observed[i])
                    windows.future[i] = frame.to_body(windows.future[i])
            sets.append(windows)
    if not sets or sum(len(s) for s in sets) == 0:
        raise ValueError(f'no clip is long enough for a window of {tau + horizon} frames')
    return WindowSet.concatenate(sets)


def heading_joints(layout: Layout) -> tuple[int, int, int]:
    """(root, left hip, right hip) indices from a layout's first lateral pair."""
    left, right = layout.lateral_pairs[0]
    return layout.root, layout.index(left), layout.index(right)


def windows_for(clips: list[LabelledClip], tau: int, horizon: int, period_s: float,
                heading: tuple[int, int, int], body_relative: bool, phases: int,
                stride: int) -> WindowSet:
    """clip_windows with the training conventions (z up, canonical heading when
    body-relative)."""
    return clip_windows(clips, tau, horizon, period_s, heading, 'z', phases=phases,
                        stride=stride, canonical_heading=body_relative,
                        body_relative=body_relative)
