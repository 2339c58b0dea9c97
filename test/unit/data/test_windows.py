"""Sliding windows, normalisation statistics and the canonical body frame."""
from __future__ import annotations

import json

import numpy as np
import pytest

from ngc_ros.data.layouts import get_layout
from ngc_ros.data.windows import (
    NormStats,
    WindowError,
    WindowSet,
    sliding_windows,
)

NTU = get_layout('ntu-25')


def numbered_frames(count: int, joints: int = 2) -> np.ndarray:
    """Frame t holds the value t everywhere, so windows show which frames they took."""
    return np.broadcast_to(np.arange(count, dtype=float)[:, None, None],
                           (count, joints, 3)).copy()


def test_windows_take_the_right_frames_and_labels():
    frames = numbered_frames(10)
    labels = np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 2])
    windows = sliding_windows(frames, labels, tau=3, horizon=2, stride=2)
    assert len(windows) == 3  # starts 0, 2, 4 (start 6 would need frame 10)
    assert windows.observed.shape == (3, 3, 2, 3) and windows.future.shape == (3, 2, 2, 3)
    assert windows.observed[1, :, 0, 0].tolist() == [2, 3, 4]
    assert windows.future[2, :, 1, 2].tolist() == [7, 8]
    assert windows.labels.tolist() == [[0, 0, 0], [0, 1, 1], [1, 1, 2]]
    windows.observed[0] = -1
    assert frames[0, 0, 0] == 0  # copies, not views


def test_short_sequences_give_no_windows_and_sets_concatenate():
    empty = sliding_windows(numbered_frames(4), np.zeros(4, int), tau=3, horizon=2)
    assert empty.observed.shape == (0, 3, 2, 3) and empty.labels.shape == (0, 3)
    full = sliding_windows(numbered_frames(6), np.zeros(6, int), tau=3, horizon=2)
    both = WindowSet.concatenate([empty, full, full])
    assert len(both) == 4 and both.future[3, 1, 0, 0] == 5
    with pytest.raises(WindowError, match='differ'):
        WindowSet.concatenate([full, sliding_windows(numbered_frames(6), np.zeros(6, int), 2, 2)])


def test_window_arguments_are_checked():
    with pytest.raises(WindowError, match=r'labels must have shape \(5,\)'):
        sliding_windows(numbered_frames(5), np.zeros(4, int), 2, 1)
    with pytest.raises(WindowError, match='tau >= 1'):
        sliding_windows(numbered_frames(5), np.zeros(5, int), 0, 1)


def test_norm_stats_fit_apply_invert_and_serialise():
    frames = np.array([[[1.0, 2.0, 3.0]], [[3.0, 6.0, 3.0]]])
    stats = NormStats.fit(frames)
    assert stats.mean.tolist() == [2.0, 4.0, 3.0]
    assert stats.std.tolist() == [1.0, 2.0, 1e-6]  # constant z raised to min_std
    np.testing.assert_allclose(stats.apply(frames)[1, 0], [1.0, 1.0, 0.0])
    np.testing.assert_allclose(stats.invert(stats.apply(frames)), frames)
    restored = NormStats.from_dict(json.loads(json.dumps(stats.to_dict())))
    assert restored.mean.tolist() == stats.mean.tolist()
    assert restored.std.tolist() == stats.std.tolist()


def test_per_joint_norm_stats_have_one_row_per_joint():
    frames = np.zeros((4, 2, 3))
    frames[:, 1, 0] = [0.0, 2.0, 4.0, 6.0]
    stats = NormStats.fit(frames, per_joint=True)
    assert stats.mean.shape == (2, 3)
    assert stats.mean[1, 0] == 3.0
    assert stats.std[1, 0] == pytest.approx(np.sqrt(5.0))
    with pytest.raises(WindowError, match=r'\(3,\) or \(N, 3\)'):
        NormStats.from_dict({'mean': [0.0, 0.0], 'std': [1.0, 1.0]})
    with pytest.raises(WindowError, match='lack'):
        NormStats.from_dict({'mean': [0.0, 0.0, 0.0]})

