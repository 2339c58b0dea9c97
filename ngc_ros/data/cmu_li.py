"""CMU Mocap as preprocessed by Li et al. 2018 (convolutional seq2seq).

Layout: ``{train,test}/{action}/{action}_{n}.txt`` with ``n = 1, 2, ...``. Each
line is a frame of 117 comma-separated floats: root position (raw ASF units),
root rotation exp-map, then the exp-maps of the other 37 joints of
:data:`~ngc_ros.data.expmap_skeletons.CMU_LI_SKELETON` (39 triples). Li et al.
and Mao et al. 2019 use every second frame and treat it as 40 ms.

Files are enumerated by their number ``n`` in increasing order; other files in
an action directory, and directories that are not one of the eight actions
(Li et al.'s release also ships ``walking_extra/``), are ignored.
"""
from __future__ import annotations

import re
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON
from ngc_ros.data.motion_text import (
    MissingMotionFileError,
    check_names,
    downsample_frames,
    read_motion_text,
)

ACTIONS = ('basketball', 'basketball_signal', 'directing_traffic', 'jumping', 'running',
           'soccer', 'walking', 'washwindow')
SPLITS = ('train', 'test')
VALUES_PER_FRAME = CMU_LI_SKELETON.values_per_frame
DOWNSAMPLE = 2

#: A recording: (action, file number n).
RecordingKey = tuple[str, int]


def recording_paths(data_dir: Path | str, split: str, action: str) -> list[tuple[int, Path]]:
    """``(n, path)`` of every ``{action}_{n}.txt`` of one split and action, by increasing ``n``."""
    (split,) = check_names([split], SPLITS, 'CMU split')
    folder = Path(data_dir) / split / action
    if not folder.is_dir():
        raise MissingMotionFileError(f'{folder}: CMU action directory not found '
                                     f'(expected {{train,test}}/{action}/{action}_N.txt)')
    pattern = re.compile(rf'{re.escape(action)}_(\d+)\.txt')
    found = sorted((int(m.group(1)), path) for path in folder.iterdir()
                   if (m := pattern.fullmatch(path.name)))
    if not found:
        raise MissingMotionFileError(f'{folder}: no {action}_N.txt files')
    return found


def available_actions(data_dir: Path | str, split: str,
                      actions: Iterable[str] = ACTIONS) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(present, absent)``: which of ``actions`` have at least one file in ``split``.

    The public copies of the release lack some folders (no ``train/washwindow``,
    no ``test/basketball_signal``); training and evaluation use what is there
    and report the rest instead of stopping.
    """
    actions = check_names(actions, ACTIONS, 'CMU action')
    present, absent = [], []
    for action in actions:
        try:
            recording_paths(data_dir, split, action)
            present.append(action)
        except MissingMotionFileError:
            absent.append(action)
    return tuple(present), tuple(absent)


def read_recording(path: Path | str) -> np.ndarray:
    """Read one recording at its stored rate as ``(frames, 117)`` float64."""
    return read_motion_text(path, VALUES_PER_FRAME)


def load_cmu_li(data_dir: Path | str, split: str, actions: Iterable[str] = ACTIONS,
                downsample: int = DOWNSAMPLE) -> dict[RecordingKey, np.ndarray]:
    """Load one split keyed by ``(action, n)``, each ``(T, 117)`` after downsampling."""
    actions = check_names(actions, ACTIONS, 'CMU action')
    return {
        (action, n): downsample_frames(read_recording(path), downsample)
        for action in actions for n, path in recording_paths(data_dir, split, action)
    }
