"""The datasets ngc_ros reads, in one table: name, files, reader, training windows, protocol.

Each :class:`Dataset` in :data:`DATASETS` says how its published release lays out its
files, reads one recording as a body tracker would report it (:func:`load_motion`: joints
in metres, z up; what ``convert`` writes into a bag), names the builder of its training
windows (``train --data``) and, where there is a benchmark, its evaluation protocol
(``evaluate --dataset``). The three tools take their choices from this table, so one name
means one dataset everywhere, and adding a dataset means its reader and one entry here.

Beside the datasets, :data:`RECORDING_FORMATS` lists the file formats of body trackers
(:mod:`ngc_ros.data.real_sensors`) that ``convert`` reads as they were recorded: in the
sensor's own frame (:attr:`DatasetMotion.up_axis`) at their own stamps
(:attr:`DatasetMotion.stamps_s`). Nothing trains or is evaluated on them.

Training builders and evaluation protocols live in ``ngc_ros.training`` and
``ngc_ros.evaluation``, above this layer, so entries name them as ``module:function`` and
they are imported only when used. Names the tools used to accept (``cmu``, ``cmu-tracker``,
``bvh``, ``asf-amc``) are aliases: still accepted, with a note naming the new one.
"""

from __future__ import annotations

import importlib
import re
import sys
from collections.abc import Callable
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


def _cmu_li_test_actions(data_dir: Path, known: tuple[str, ...], split: str = 'test'
                         ) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(present, absent) of ``known`` in an evaluation split: the release lacks some."""
    return cmu_li.available_actions(data_dir, split, known)


def _imported(reference: str) -> Callable[..., Any]:
    """The function a ``module:function`` reference names, imported now."""
    module, _, name = reference.partition(':')
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class Training:
    """How ``train`` builds windows: ``windows(data_dir, tau, horizon, **options)``.

    ``options`` names the settings the builder takes, of ``actions``, ``stride``,
    ``phases``, ``refit``, ``protocol``, ``seed`` and ``synthetic_count``; the others do
    not apply to it.
    """

    windows: str
    options: tuple[str, ...]
    #: The builder's validation windows are the benchmark's test data (NTU has no
    #: validation split): ``train`` logs them but chooses no epoch on them.
    validation_is_test: bool = False

    def builder(self) -> Callable[..., Any]:
        """The window builder, imported."""
        return _imported(self.windows)

    def build(self, data_dir: Path, tau: int, horizon: int, settings: dict[str, Any]) -> Any:
        """The builder's ``TrainingData``; a setting that is None keeps the builder's default."""
        options = {name: settings[name] for name in self.options
                   if settings.get(name) is not None}
        return self.builder()(data_dir, tau, horizon, **options)


@dataclass(frozen=True)
class Evaluation:
    """The benchmark ``evaluate`` runs on a dataset.

    ``kind``: ``motion`` (fixed test sequences, error per action and horizon; ``protocol``
    is ``(predictor, data_dir, actions, target_length) -> MotionResults``),
    ``recognition`` (top-1 accuracy per split; ``protocol`` is
    ``(classifier, data_dir, tau) -> results``), ``tracker`` (a position model under
    tracker conditions, :mod:`ngc_ros.evaluation.tracker_benchmark`) or ``people`` (a
    position model on H3.6M's test subject and real sensors,
    :mod:`ngc_ros.evaluation.people_benchmark`).
    """

    kind: str
    files: str
    """The files the benchmark reads, under the dataset root DIR."""
    protocol: str | None = None
    horizon: str | None = None
    """motion: the default horizon, ``short`` or ``long``."""
    test_actions: Callable[[Path, tuple[str, ...]],
                           tuple[tuple[str, ...], tuple[str, ...]]] | None = None
    """motion: (present, absent) actions of the test files, where some may be missing."""
    published: str | None = None
    """motion: ``action -> {row: {ms: error}}`` of the paper's table, set beside ours."""
    recognition: str | None = None
    """motion: ``(runner, data_dir) -> RecognitionResults`` of a checkpoint on the test
    files (``evaluate --confusion``)."""
    splits: tuple[str, ...] = ('test',)
    """motion: the splits ``evaluate --split`` scores; beside ``test``, ``validation`` (the
    files training holds out), given to ``protocol`` and ``test_actions`` as ``split``."""
    dense: bool = False
    """motion: whether ``protocol`` takes ``dense=True`` (``evaluate --dense``: every 10th
    sequence of every file instead of the published draws)."""

    def function(self, part: str = 'protocol') -> Callable[..., Any]:
        """The function named by field ``part`` (protocol, published, recognition), imported."""
        reference = getattr(self, part)
        if reference is None:
            raise ValueError(f'this {self.kind} evaluation has no {part}')
        return _imported(reference)


@dataclass(frozen=True)
class Dataset:
    """One dataset: its names, its files, its reader, its training windows, its benchmark."""

    name: str
    title: str
    files: str
    """Where the published release puts the files, under the dataset root DIR."""
    suffixes: tuple[str, ...]
    read: Callable[[Path], DatasetMotion]
    training: Training
    actions: tuple[str, ...] = ()
    evaluation: Evaluation | None = None
    aliases: tuple[str, ...] = ()


DATASETS: dict[str, Dataset] = {entry.name: entry for entry in (
    Dataset(
        'h36m', "Human3.6M exp-maps (Martinez et al.'s release, 99 values/frame)",
        'DIR/S{subject}/{action}_{1,2}.txt', ('.txt', '.txt.xz'), _read_h36m,
        Training('ngc_ros.training.data_sources:h36m_data', ('actions', 'stride', 'refit')),
        h36m.ACTIONS, Evaluation('motion', 'DIR/S5/{action}_{1,2}.txt',
                                  'ngc_ros.evaluation.motion:evaluate_h36m', 'short')),
    Dataset(
        'cmu-li', "CMU Mocap exp-maps (Li et al.'s release, 117 values/frame)",
        'DIR/{train,test}/{action}/{action}_N.txt', ('.txt', '.txt.xz'), _read_cmu_li,
        Training('ngc_ros.training.data_sources:cmu_li_data',
                 ('actions', 'stride', 'phases', 'refit')),
        cmu_li.ACTIONS,
        Evaluation('motion', 'DIR/test/{action}/{action}_N.txt',
                   'ngc_ros.evaluation.motion:evaluate_cmu', 'long',
                   _cmu_li_test_actions, 'ngc_ros.evaluation.published:published_rows',
                   'ngc_ros.evaluation.cmu_recognition:evaluate_cmu_recognition',
                   cmu_li.EVALUATION_SPLITS, dense=True),
        aliases=('cmu',)),
    Dataset(
        'cmu-li-positions', 'the cmu-li files as ntu-25 joint positions at 120 Hz, seen '
        'through a tracker',
        'DIR/{train,test}/{action}/{action}_N.txt', ('.txt', '.txt.xz'), _read_cmu_li,
        Training('ngc_ros.training.cmu_positions:cmu_li_positions_data', ('stride', 'seed')),
        cmu_li.ACTIONS, Evaluation('tracker', 'DIR/test/{action}/{action}_N.txt'),
        aliases=('cmu-tracker',)),
    Dataset(
        'h36m-cmu-positions', 'Human3.6M (S1, S6, S7, S8, S9; S11 validates) and the cmu-li '
        'train split as ntu-25 joint positions of many bodies, seen through real-like trackers',
        'DIR/h36m/S{subject}/{action}_{1,2}.txt[.xz] and DIR/cmu_li/train/{action}/{action}_N.txt',
        ('.txt', '.txt.xz'), _read_h36m_or_cmu_li,
        Training('ngc_ros.training.people_positions:people_positions_data',
                 ('stride', 'seed', 'refit')),
        h36m.ACTIONS + cmu_li.ACTIONS,
        Evaluation('people', 'DIR/h36m/S5/{action}_{1,2}.txt[.xz] (the test subject), '
                   'DIR/real_sensors/ (real Kinect v2 and Azure Kinect recordings, where '
                   "present) and, for the bounds' coverage, DIR/cmu_li/test/ (where "
                   'present)')),
    Dataset(
        'cmu-clips', 'CMU Mocap clips (BVH, or ASF/AMC), as in ../shared/data/cmu',
        'DIR/*.bvh, DIR/*.amc with {subject}.asf beside it', ('.bvh', '.amc'), _read_clip,
        Training('ngc_ros.training.data_sources:cmu_clips_data', ('synthetic_count', 'seed')),
        aliases=('bvh', 'asf-amc')),
    Dataset(
        'ntu', 'NTU RGB+D 60 skeleton files (up to two bodies)',
        'DIR/S{setup}C{camera}P{performer}R{replication}A{action}.skeleton', ('.skeleton',),
        _read_ntu,
        Training('ngc_ros.training.data_sources:ntu_data', ('protocol', 'seed', 'stride'),
                 validation_is_test=True),
        ntu.NTU60_ACTIONS,
        Evaluation('recognition', 'DIR/*.skeleton or DIR/nturgb+d_skeletons/*.skeleton '
                   '(the CS and CV test samples)',
                   'ngc_ros.evaluation.recognition:evaluate_ntu')),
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


def names(evaluated: bool = False) -> tuple[str, ...]:
    """The dataset names, in table order; ``evaluated``: only those with a benchmark."""
    return tuple(name for name, entry in DATASETS.items()
                 if entry.evaluation is not None or not evaluated)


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


def dataset_choice(prog: str, option: str, evaluated: bool = False,
                   recordings: bool = False) -> dict[str, Any]:
    """``add_argument`` keywords for the dataset option of CLI ``prog``: :func:`names` as
    the choices (``recordings``: and the :data:`RECORDING_FORMATS`), and an alias accepted
    as its dataset with a note on stderr."""

    def canonical(text: str) -> str:
        if text in ALIASES:
            print(f'{prog}: note: {option} {text} is now called {ALIASES[text]} (one name per '
                  'dataset for train, evaluate and convert; the old one still works)',
                  file=sys.stderr)
            return ALIASES[text]
        return text

    return {'type': canonical,
            'choices': names(evaluated) + (tuple(RECORDING_FORMATS) if recordings else ())}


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
