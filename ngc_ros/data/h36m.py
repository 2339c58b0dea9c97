"""Human3.6M in the exp-map text layout of the motion-prediction literature.

The preprocessed release used by Martinez et al. 2017 (and every paper that
compares with it, the NGC paper included) stores one file per recording,
``S{subject}/{action}_{subaction}.txt``, at 50 Hz. Each line is a frame of 99
comma-separated floats: the root's motion, then the exp-maps of the other 31 joints of
:data:`~ngc_ros.data.expmap_skeletons.H36M_SKELETON` (33 triples). Models work at 25 fps,
every second frame.

The root's six values are *per-frame differences* in the root's own previous frame, not a
pose: the step (mm) and the turn (exp-map) since the frame before, zero on the first frame
(the walking takes turn ~0.5 rad/s and step 13 mm a frame). The angle protocols ignore
them; :func:`absolute_root` integrates them into a path (:func:`recording_positions` does),
without which every H3.6M person walks on the spot facing one way.

Splits: Martinez et al. train on S1, S6, S7, S8, S9, S11 and test on S5;
Mao et al. 2019 hold S11 out for validation. Both test on S5.
"""
from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np

from ngc_ros.data.expmap_skeletons import H36M_SKELETON, ExpmapSkeleton, forward_kinematics
from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.data.motion_text import (
    MissingMotionFileError,
    UnknownNameError,
    check_names,
    downsample_frames,
    existing_motion_file,
    read_motion_text,
)
from ngc_ros.data.rotations import expmap_to_rotmat, rotmat_to_expmap

ACTIONS = ('walking', 'eating', 'smoking', 'discussion', 'directions', 'greeting', 'phoning',
           'posing', 'purchases', 'sitting', 'sittingdown', 'takingphoto', 'waiting',
           'walkingdog', 'walkingtogether')
SUBJECTS = (1, 5, 6, 7, 8, 9, 11)
SUBACTIONS = (1, 2)
TEST_SUBJECT = 5
VALIDATION_SUBJECT = 11
#: ``evaluate --split`` name of the held-out subject's scoring (as CMU's ``validation``).
VALIDATION = 'validation'
EVALUATION_SPLITS = ('test', VALIDATION)
TRAIN_SUBJECTS = (1, 6, 7, 8, 9, 11)

VALUES_PER_FRAME = H36M_SKELETON.values_per_frame
RECORDED_RATE_HZ = 50.0
#: Factor from the recorded 50 Hz to the 25 fps every published protocol uses.
DOWNSAMPLE = 2

#: A recording: (subject, action, subaction).
RecordingKey = tuple[int, str, int]


def train_subjects(hold_out_validation: bool = False) -> tuple[int, ...]:
    """Training subjects: all six (Martinez et al.) or without S11 (Mao et al.)."""
    if hold_out_validation:
        return tuple(s for s in TRAIN_SUBJECTS if s != VALIDATION_SUBJECT)
    return TRAIN_SUBJECTS


#: Where the subject folders lie below the folder the release unpacks into (``h3.6m.zip``
#: holds ``h3.6m/dataset/S1/...``): tried in this order after the folder itself.
RELEASE_SUBFOLDERS = (Path('dataset'), Path('h3.6m') / 'dataset')


def dataset_root(data_dir: Path | str) -> Path:
    """The folder holding ``S1/ ... S11/``: ``data_dir`` or one of :data:`RELEASE_SUBFOLDERS`.

    So the unpacked archive's ``h3.6m`` (or the folder it was unpacked into) works as
    well as ``h3.6m/dataset``. Of several, the one with the most subject folders (a
    stray ``S11/`` beside ``h3.6m/`` does not hide it); a folder with none of them is
    refused, naming the places tried, and so is a ``data_dir`` that does not exist.
    """
    data_dir = Path(data_dir)
    if not data_dir.is_dir():
        raise MissingMotionFileError(f'{data_dir}: H3.6M data directory not found '
                                     '(expected S1/ ... S11/ with {action}_{subaction}.txt, '
                                     'or h3.6m/dataset/ holding them)')
    candidates = (data_dir, *(data_dir / sub for sub in RELEASE_SUBFOLDERS))
    counts = [sum((folder / f'S{subject}').is_dir() for subject in SUBJECTS)
              for folder in candidates]
    if max(counts) == 0:
        raise MissingMotionFileError(
            f'{data_dir}: no H3.6M subject folders (S1/ ... S11/ with '
            f'{{action}}_{{subaction}}.txt) here or in {", ".join(map(str, candidates[1:]))}')
    return candidates[counts.index(max(counts))]


def recording_path(data_dir: Path | str, subject: int, action: str, subaction: int) -> Path:
    """Path of one recording in the published layout."""
    return Path(data_dir) / f'S{subject}' / f'{action}_{subaction}.txt'


def available_actions(data_dir: Path | str, split: str = 'test',
                      actions: Iterable[str] = ACTIONS) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """``(present, absent)`` of ``actions`` for an evaluation split of ``data_dir`` (the
    arguments of :func:`ngc_ros.data.cmu_li.available_actions`).

    ``test``: both of S5's files (Martinez et al.'s draws take four sequences from
    each); ``validation``: at least one of S11's (its dense sequences use what is
    there). A copy of the release may lack files (``../shared/data/h36m`` has neither
    of S5's discussion nor waiting files, and no ``directions_1`` nor
    ``sittingdown_1``): evaluation scores the actions it can and names the rest
    instead of stopping.
    """
    actions = check_names(actions, ACTIONS, 'H3.6M action')
    subject, needed = split_subject(split), (all if split == 'test' else any)
    root = dataset_root(data_dir)
    present = tuple(a for a in actions if needed(
        existing_motion_file(recording_path(root, subject, a, sub)).is_file()
        for sub in SUBACTIONS))
    return present, tuple(a for a in actions if a not in present)


def split_subject(split: str) -> int:
    """The subject an ``evaluate --split`` scores: S5 for ``test``, S11 for ``validation``."""
    if split not in EVALUATION_SPLITS:
        raise ValueError(f'unknown H3.6M split {split!r}; known: {", ".join(EVALUATION_SPLITS)}')
    return TEST_SUBJECT if split == 'test' else VALIDATION_SUBJECT


def read_recording(path: Path | str) -> np.ndarray:
    """Read one recording at its recorded 50 Hz as ``(frames, 99)`` float64."""
    return read_motion_text(path, VALUES_PER_FRAME)


def load_h36m(data_dir: Path | str, subjects: Iterable[int] = SUBJECTS,
              actions: Iterable[str] = ACTIONS, downsample: int = DOWNSAMPLE,
              subactions: Iterable[int] = SUBACTIONS, missing: list[str] | None = None
              ) -> dict[RecordingKey, np.ndarray]:
    """Load recordings keyed by ``(subject, action, subaction)``, each ``(T, 99)``.

    ``downsample`` keeps every n-th frame from the first (2 gives the
    literature's 25 fps). Unknown subjects or actions raise
    :class:`~ngc_ros.data.motion_text.UnknownNameError`; a missing directory
    raises :class:`~ngc_ros.data.motion_text.MissingMotionFileError`, and so does a
    missing file unless ``missing`` is a list: the file is then left out and named
    there (``S7/smoking_1``; a copy of the release may lack some files).
    ``data_dir`` may also be a folder above the subjects' (:func:`dataset_root`).
    """
    actions = check_names(actions, ACTIONS, 'H3.6M action')
    subjects = tuple(subjects)
    unknown = [s for s in subjects if s not in SUBJECTS]
    if unknown or not subjects:
        raise UnknownNameError(f'unknown H3.6M subjects {unknown or "(none given)"}; '
                               f'known: {", ".join(map(str, SUBJECTS))}')
    data_dir = dataset_root(data_dir)
    recordings = {}
    for subject in subjects:
        for action in actions:
            for subaction in subactions:
                try:
                    frames = read_recording(recording_path(data_dir, subject, action,
                                                           subaction))
                except MissingMotionFileError:
                    if missing is None:
                        raise
                    missing.append(f'S{subject}/{action}_{subaction}')
                    continue
                recordings[subject, action, subaction] = downsample_frames(frames, downsample)
    return recordings


def absolute_root(frames: np.ndarray) -> np.ndarray:
    """``frames (T, 99)`` of a whole recording (every frame: the root values are
    differences) with the root's position (mm) and rotation (exp-map) made absolute.

    The skeleton's row-vector convention (``child = offset @ parent_rotation``): the turn
    composes on the left, ``R_t = dR_t @ R_{t-1}``, and the step is taken in the previous
    orientation, ``p_t = p_{t-1} + dp_t @ R_{t-1}``, starting at the origin facing the
    recording's own axes. With this order the stance foot stays planted (median 0.03 m/s
    on S1 walking against 0.45 with the step in the new orientation's transpose).
    """
    frames = np.array(frames, dtype=np.float64)
    turns = expmap_to_rotmat(frames[:, 3:6])
    rotations = np.empty_like(turns)
    rotation, position = np.eye(3), np.zeros(3)
    for t in range(len(frames)):
        position = position + frames[t, :3] @ rotation
        rotation = turns[t] @ rotation
        frames[t, :3], rotations[t] = position, rotation
    frames[:, 3:6] = rotmat_to_expmap(rotations)
    return frames


def recording_positions(frames: np.ndarray, skeleton: ExpmapSkeleton = H36M_SKELETON,
                        travel_scale: float = 1.0) -> np.ndarray:
    """Joint positions ``(T, 32, 3)`` in metres, z up, of a whole recording's exp-map frames
    ``(T, 99)`` (at the recorded rate: the root's differences are integrated,
    :func:`absolute_root`).

    ``skeleton`` (the release's, or another person's bone lengths) and ``travel_scale``
    (on the root's steps, millimetres in the files) let the same motion drive another body.
    """
    frames = np.array(frames, dtype=np.float64)
    frames[:, :3] *= travel_scale
    return y_up_to_z_up(forward_kinematics(skeleton, absolute_root(frames)) / 1000.0)
