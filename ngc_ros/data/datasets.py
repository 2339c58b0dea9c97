"""The datasets ngc_ros reads, in one table: name, files, reader, actions, old names.

Each :class:`Dataset` in :data:`DATASETS` says how its published release lays out its
files and reads one recording as a body tracker would report it (:func:`load_motion`:
joints in metres, z up; what ``convert`` writes into a bag). The tools take their choices
from this table, so one name means one dataset everywhere.

Beside the datasets, :data:`RECORDING_FORMATS` lists the file formats of body trackers
(:mod:`ngc_ros.data.real_sensors`) that ``convert`` reads as they were recorded: in the
sensor's own frame (:attr:`DatasetMotion.up_axis`) at their own stamps
(:attr:`DatasetMotion.stamps_s`). Nothing trains or is evaluated on them.

What the layers above do with a dataset they say themselves, keyed by its name here:
the training layer which builder makes its windows (``train --data``,
``training/dataset_windows.py``), the evaluation layer its benchmark, where it has one
(``evaluate --dataset``, ``evaluation/dataset_benchmarks.py``). This layer names neither.
Names the tools used to accept (``cmu``, ``cmu-tracker``, ``bvh``, ``asf-amc``) are
aliases: still accepted, with a note naming the new one.
"""

from __future__ import annotations

import re
import sys
from collections.abc import Callable, Collection
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ngc_ros.data import cmu_li, h36m, ntu
from ngc_ros.data.cmu_clips import CLIP_LABELS, load_clip
from ngc_ros.data.errors import (
    DatasetFormatError,
    DatasetNotFoundError,
    UnknownDatasetError,
)
from ngc_ros.data.kinematics import y_up_to_z_up
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.data.real_sensors import (
    SensorRecording,
    nominal_period_s,
    read_azure_kinect_csv,
    read_kinect_v2_csv,
)

# The recordings' true frame rates (Li et al.'s CMU files: see ngc_ros.data.cmu_li).
H36M_FPS = 50.0
NTU_FPS = 30.0
NTU_MAX_BODIES = 2


@dataclass(frozen=True)
class DatasetMotion:
    """Joint positions `(T, bodies, J, 3)` in metres, z up unless `up_axis` says otherwise;
    NaN where a body is absent. Every frame is right-handed."""

    positions: np.ndarray
    fps: float
    """Frame rate; of a recording with `stamps_s`, its nominal rate (median interval)."""
    layout: str
    label: str | None
    source: Path
    stamps_s: np.ndarray | None = None
    """`(T,)` capture times since the first frame where the recording has its own clock
    (a tracker's file: jitter and lost frames kept); None: frames every 1 / `fps` s."""
    up_axis: str = 'z'
    """The frame's up axis, signed, as the node's `up_axis` parameter takes it."""
    label_segments: tuple[tuple[float, str], ...] = ()
    """(start s, label) where the true label changes within the recording (e.g. a walk's
    standing start and stop, :mod:`ngc_ros.data.motion_segments`); empty: `label` all
    through."""

    def label_at(self, time_s: float) -> str | None:
        """The true label at `time_s` s from the first frame."""
        if not self.label_segments:
            return self.label
        starts = [start for start, _ in self.label_segments]
        index = max(int(np.searchsorted(starts, time_s, side='right')) - 1, 0)
        return self.label_segments[index][1]

    @property
    def duration_s(self) -> float:
        """Time from the first to the last frame."""
        if self.stamps_s is not None:
            return float(self.stamps_s[-1])
        return (len(self.positions) - 1) / self.fps


def _read_clip(path: Path) -> DatasetMotion:
    """A CMU BVH clip, or an AMC clip with its subject's `.asf` beside it."""
    clip = load_clip(path, label=CLIP_LABELS.get(path.stem, ''))
    return DatasetMotion(clip.positions[:, None], clip.fps, clip.layout, clip.label or None,
                         path)


def _read_h36m(path: Path) -> DatasetMotion:
    """A Human3.6M exp-map recording; the label is the action in its file name."""
    positions = h36m.recording_positions(h36m.read_recording(path))
    action = path.stem.rsplit('_', 1)[0]
    return DatasetMotion(positions[:, None], H36M_FPS, 'h36m-32',
                         action if action in h36m.ACTIONS else None, path)


def _read_cmu_li(path: Path) -> DatasetMotion:
    """A CMU recording of Li et al. through forward kinematics, in metres at 120 Hz."""
    positions = cmu_li.recording_positions(cmu_li.read_recording(path))
    action = path.stem.rsplit('_', 1)[0]
    return DatasetMotion(positions[:, None], cmu_li.RECORDED_RATE_HZ, 'cmu-38',
                         action if action in cmu_li.ACTIONS else None, path)


def _read_h36m_or_cmu_li(path: Path) -> DatasetMotion:
    """A file of either release below the folder holding both (``h36m/S1/...`` or
    ``cmu_li/train/...``): H3.6M where it lies in a subject folder, else CMU (Li et al.)."""
    return _read_h36m(path) if re.fullmatch(r'S\d+', path.parent.name) else _read_cmu_li(path)


def _read_ntu(path: Path) -> DatasetMotion:
    """An NTU RGB+D sample with up to two bodies; all-zero (absent) bodies become NaN."""
    sample = ntu.read_skeleton(path, max_bodies=NTU_MAX_BODIES)
    joints = y_up_to_z_up(sample.joints)
    joints[np.all(sample.joints == 0.0, axis=(-2, -1))] = np.nan
    return DatasetMotion(joints, NTU_FPS, 'ntu-25', ntu.action_name(sample.action), path)


def _recorded_motion(recording: SensorRecording, path: Path) -> DatasetMotion:
    """A tracker recording as it was captured: its frame, its stamps, one body, no label."""
    return DatasetMotion(recording.positions[:, None], 1.0 / nominal_period_s(recording.stamps_s),
                         recording.layout, None, path, recording.stamps_s, recording.up_axis)


def _read_kinect_v2(path: Path) -> DatasetMotion:
    """A Kinect v2 joints CSV, in camera space (y up) at its recorded stamps."""
    return _recorded_motion(read_kinect_v2_csv(path), path)


def _read_azure_kinect(path: Path) -> DatasetMotion:
    """An Azure Kinect positions CSV's most seen body, in the depth camera's frame (y down)."""
    return _recorded_motion(read_azure_kinect_csv(path), path)


@dataclass(frozen=True)
class Dataset:
    """One dataset: its names, its files, its reader, its actions."""

    name: str
    title: str
    files: str
    """Where the published release puts the files, under the dataset root DIR."""
    suffixes: tuple[str, ...]
    read: Callable[[Path], DatasetMotion]
    actions: tuple[str, ...] = ()
    aliases: tuple[str, ...] = ()


DATASETS: dict[str, Dataset] = {entry.name: entry for entry in (
    Dataset(
        'h36m', "Human3.6M exp-maps (Martinez et al.'s release, 99 values/frame)",
        'DIR/S{subject}/{action}_{1,2}.txt', ('.txt', '.txt.xz'), _read_h36m, h36m.ACTIONS),
    Dataset(
        'cmu-li', "CMU Mocap exp-maps (Li et al.'s release, 117 values/frame)",
        'DIR/{train,test}/{action}/{action}_N.txt', ('.txt', '.txt.xz'), _read_cmu_li,
        cmu_li.ACTIONS, aliases=('cmu',)),
    Dataset(
        'cmu-li-positions', 'the cmu-li files as ntu-25 joint positions at 120 Hz, seen '
        'through a tracker',
        'DIR/{train,test}/{action}/{action}_N.txt', ('.txt', '.txt.xz'), _read_cmu_li,
        cmu_li.ACTIONS, aliases=('cmu-tracker',)),
    Dataset(
        'h36m-cmu-positions', 'Human3.6M (S1, S6, S7, S8, S9; S11 validates) and the cmu-li '
        'train split as ntu-25 joint positions of many bodies, seen through real-like trackers',
        'DIR/h36m/S{subject}/{action}_{1,2}.txt[.xz] and DIR/cmu_li/train/{action}/{action}_N.txt',
        ('.txt', '.txt.xz'), _read_h36m_or_cmu_li, h36m.ACTIONS + cmu_li.ACTIONS),
    Dataset(
        'cmu-clips', 'CMU Mocap clips (BVH, or ASF/AMC), as in ../shared/data/cmu',
        'DIR/*.bvh, DIR/*.amc with {subject}.asf beside it', ('.bvh', '.amc'), _read_clip,
        aliases=('bvh', 'asf-amc')),
    Dataset(
        'ntu', 'NTU RGB+D 60 skeleton files (up to two bodies)',
        'DIR/S{setup}C{camera}P{performer}R{replication}A{action}.skeleton', ('.skeleton',),
        _read_ntu, ntu.NTU60_ACTIONS),
)}


@dataclass(frozen=True)
class RecordingFormat:
    """A body tracker's file format: ``convert`` reads it, nothing trains or evaluates on it."""

    name: str
    title: str
    files: str
    suffixes: tuple[str, ...]
    read: Callable[[Path], DatasetMotion]


RECORDING_FORMATS: dict[str, RecordingFormat] = {entry.name: entry for entry in (
    RecordingFormat(
        'kinect-v2-csv', 'Kinect v2 joints CSV (ntu-25, camera space: up y; stamps in '
        '100 ns ticks)', 'DIR/*.csv, as ../shared/data/real_sensors/kinect_v2_laban',
        ('.csv',), _read_kinect_v2),
    RecordingFormat(
        'azure-kinect-csv', 'Azure Kinect body tracking positions CSV (k4abt-32, depth '
        'camera: up -y; the body on most frames)',
        'DIR/azure_positions.csv, as ../shared/data/real_sensors/azure_kinect', ('.csv',),
        _read_azure_kinect),
)}

#: Old name -> the dataset it now names.
ALIASES: dict[str, str] = {alias: entry.name for entry in DATASETS.values()
                           for alias in entry.aliases}


def names(among: Collection[str] | None = None) -> tuple[str, ...]:
    """The dataset names, in table order; ``among``: only those in it (e.g. the datasets a
    higher layer has an entry for)."""
    return tuple(name for name in DATASETS if among is None or name in among)


def dataset(name: str) -> Dataset:
    """The entry of ``name`` or of the alias ``name``; an unknown name is an error."""
    entry = DATASETS.get(ALIASES.get(name, name))
    if entry is None:
        raise UnknownDatasetError(f'unknown dataset {name!r}; known: {", ".join(DATASETS)}')
    return entry


def readable(name: str) -> Dataset | RecordingFormat:
    """The dataset (or alias) or the recording format ``name``; an unknown name is an error."""
    if name in RECORDING_FORMATS:
        return RECORDING_FORMATS[name]
    try:
        return dataset(name)
    except UnknownDatasetError:
        raise UnknownDatasetError(
            f'unknown dataset or recording format {name!r}; known: '
            f'{", ".join([*DATASETS, *RECORDING_FORMATS])}') from None


def dataset_choice(prog: str, option: str, among: Collection[str] | None = None,
                   recordings: bool = False) -> dict[str, Any]:
    """``add_argument`` keywords for the dataset option of CLI ``prog``: :func:`names` (of
    ``among``) as the choices (``recordings``: and the :data:`RECORDING_FORMATS`), and an
    alias accepted as its dataset with a note on stderr."""

    def canonical(text: str) -> str:
        if text in ALIASES:
            print(f'{prog}: note: {option} {text} is now called {ALIASES[text]} (one name per '
                  'dataset for train, evaluate and convert; the old one still works)',
                  file=sys.stderr)
            return ALIASES[text]
        return text

    return {'type': canonical,
            'choices': names(among) + (tuple(RECORDING_FORMATS) if recordings else ())}


def load_motion(path: str | Path, name: str, layout: str | None = None) -> DatasetMotion:
    """Read `path` as a recording of dataset (or recording format) `name`, mapped onto
    `layout` (default: its own).

    A missing file raises `DatasetNotFoundError`; an unknown name `UnknownDatasetError`;
    an unreadable file, or joints that cannot be mapped, `DatasetFormatError` with the
    reader's explanation.
    """
    path = Path(path)
    entry = readable(name)
    if not path.is_file():
        raise DatasetNotFoundError(f'{path}: no such file')
    if not path.name.lower().endswith(entry.suffixes):
        raise DatasetFormatError(f'{path}: a {entry.name} file must end in '
                                 f'{" or ".join(entry.suffixes)}')
    try:
        motion = entry.read(path)
        if layout is None or layout == motion.layout:
            return motion
        mapping = joint_mapping(get_layout(motion.layout), get_layout(layout))
        return replace(motion, positions=remap(motion.positions, mapping), layout=layout)
    except FileNotFoundError as err:  # e.g. the .asf beside an .amc
        raise DatasetNotFoundError(str(err)) from None
    except ValueError as err:  # every reader's format error, and LayoutError
        raise DatasetFormatError(f'{path}: {err}') from None
