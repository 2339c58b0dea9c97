"""Turn each supported dataset into training/validation windows plus model metadata.

Positions datasets (the CMU clips, NTU RGB+D) are trained in metres in the
body frame, as the live node feeds them; the exp-map datasets (H3.6M, CMU of
Li et al.) are trained on their exp-map triples (one "joint" per triple), as
the paper's angle-space tables require.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ngc_ros.data.clip_windows import LabelledClip, heading_joints, windows_for
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.windows import WindowSet

#: What a refit run's description adds: its validation data are among its training data.
REFIT_NOTE = ' (refit: also trained on, so validation chooses nothing)'


@dataclass
class TrainingData:
    """Windows and everything the checkpoint must record about them."""

    train: WindowSet
    val: WindowSet
    layout: str
    joint_names: tuple[str, ...]
    edges: tuple[tuple[int, int], ...]
    class_names: tuple[str, ...]
    frame_period_s: float
    representation: str
    heading_joints: tuple[int, int, int]
    body_relative: bool
    description: str
    #: Class name -> the dataset labels it groups, where the classes are a taxonomy.
    taxonomy: dict[str, tuple[str, ...]] = field(default_factory=dict)
    #: The held-out recordings behind ``val`` (labels index ``class_names``), where a
    #: builder has them as clips: ``train`` calibrates the label's ``unknown`` floor on them.
    held_out_clips: list[LabelledClip] = field(default_factory=list)


def expmap_edges(parents: tuple[int, ...]) -> tuple[tuple[int, int], ...]:
    """Graph over exp-map triples: triple 0 is the root position, triple j + 1 joint j."""
    edges = [(1, 0)]
    edges += [(j + 1, p + 1) for j, p in enumerate(parents) if p >= 0]
    return tuple(edges)


def _expmap_clips(recordings: dict, actions: tuple[str, ...], fps: float,
                  action_of) -> list[LabelledClip]:
    clips = []
    for key, frames in sorted(recordings.items()):
        label = actions.index(action_of(key))
        triples = frames.reshape(len(frames), -1, 3)
        clips.append(LabelledClip(triples, np.full(len(frames), label), fps, str(key)))
    return clips


def h36m_data(data_dir: Path, tau: int, horizon: int, actions: tuple[str, ...] | None = None,
              stride: int = 5, refit: bool = False) -> TrainingData:
    """H3.6M exp-maps at 25 fps: train S1, S6, S7, S8, S9; validate on S11 (S5 is the test).

    ``refit`` trains on S11 too (all six training subjects, as Martinez et al.): the
    final fit once the epoch count was chosen on S11, whose validation columns then
    measure seen data.
    """
    from ngc_ros.data import h36m
    from ngc_ros.data.expmap_skeletons import H36M_SKELETON
    actions = tuple(actions or h36m.ACTIONS)
    fps = h36m.RECORDED_RATE_HZ / h36m.DOWNSAMPLE

    missing: list[str] = []

    def load(subjects):
        recordings = h36m.load_h36m(data_dir, subjects, actions, missing=missing)
        return _expmap_clips(recordings, actions, fps, lambda key: key[1])

    train_subjects = h36m.train_subjects(hold_out_validation=not refit)
    names = ('root_position',) + H36M_SKELETON.joint_names
    windows = [windows_for(load(subjects), tau, horizon, 1 / fps, (0, 0, 0), False, 1, stride)
               for subjects in (train_subjects, (h36m.VALIDATION_SUBJECT,))]
    return TrainingData(windows[0], windows[1], 'h36m-expmap-33', names,
                        expmap_edges(H36M_SKELETON.parents), actions, 1 / fps, 'expmap',
                        (0, 0, 0), False, f'H3.6M exp-maps from {data_dir}, subjects '
                        f'{train_subjects}, validation S{h36m.VALIDATION_SUBJECT}'
                        f'{REFIT_NOTE if refit else ""}'
                        f'{"; missing from this copy: " + ", ".join(missing) if missing else ""}')


def cmu_li_data(data_dir: Path, tau: int, horizon: int, actions: tuple[str, ...] | None = None,
                stride: int = 1, phases: int = 1, refit: bool = False) -> TrainingData:
    """CMU (Li et al.) exp-maps from the train split only; the test split is never read.

    Validation (the choice of epochs and settings) uses the highest-numbered
    training file of every action that has two or more, so the test files that
    Table III reports stay unseen. Actions without training files are skipped
    and named in the description; the classes are the actions that train.

    ``phases`` 2 trains on both halves of the stored frames' 2x downsampling (the
    literature's even frames, and the odd ones as a second view of every training
    file); validation keeps the even frames only, as the test protocol scores them.

    ``refit`` trains on the held-out files too (every training file, as the
    literature's final models): the final fit once settings and the epoch count were
    chosen on them, whose validation columns then measure seen data.
    """
    from ngc_ros.data import cmu_li
    if not 1 <= phases <= cmu_li.DOWNSAMPLE:
        raise ValueError(f'phases must be 1..{cmu_li.DOWNSAMPLE} (the downsampling has '
                         f'{cmu_li.DOWNSAMPLE}), got {phases}')
    from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON
    requested = tuple(actions or cmu_li.ACTIONS)
    present, absent = cmu_li.available_actions(data_dir, 'train', requested)
    if not present:
        raise FileNotFoundError(f'{data_dir}: none of the actions {", ".join(requested)} has '
                                'training files (expected train/{action}/{action}_N.txt)')
    # The literature scores CMU horizons at 40 ms per frame after the 2x downsampling.
    fps = 25.0
    recordings = cmu_li.load_cmu_li(data_dir, 'train', present, downsample=1)
    held_out = cmu_li.validation_numbers(recordings)
    parts: tuple[dict, dict] = ({}, {})
    for (action, n), frames in recordings.items():
        validating = held_out.get(action) == n
        if validating:
            parts[1][action, n, 0] = frames[::cmu_li.DOWNSAMPLE]
        if refit or not validating:
            for phase in range(phases):
                parts[0][action, n, phase] = frames[phase::cmu_li.DOWNSAMPLE]
    names = ('root_position',) + CMU_LI_SKELETON.joint_names
    windows = [windows_for(_expmap_clips(part, present, fps, lambda key: key[0]), tau,
                           horizon, 1 / fps, (0, 0, 0), False, 1, step)
               for part, step in zip(parts, (stride, 1), strict=True)]
    skipped = f'; skipped (no training files): {", ".join(absent)}' if absent else ''
    validation = ', '.join(f'{a}_{n}' for a, n in held_out.items())
    return TrainingData(windows[0], windows[1], 'cmu-li-expmap-39', names,
                        expmap_edges(CMU_LI_SKELETON.parents), present, 1 / fps, 'expmap',
                        (0, 0, 0), False, f'CMU (Li et al.) exp-maps from {data_dir}, train '
                        f'split, window stride {stride}, {phases} downsampling phase(s), '
                        f'validation files {validation}{REFIT_NOTE if refit else ""}'
                        f'{skipped}')


def random_subject_split(paths: list[Path], seed: int) -> tuple[list[Path], list[Path]]:
    """Half of the performers (drawn with ``seed``) train, the others test (Table V's splits)."""
    from ngc_ros.data import ntu
    subjects = sorted({ntu.parse_ntu_name(p.name).subject for p in paths})
    rng = np.random.default_rng(seed)
    train = set(rng.choice(subjects, size=len(subjects) // 2, replace=False).tolist())
    chosen = [ntu.parse_ntu_name(p.name).subject in train for p in paths]
    return ([p for p, c in zip(paths, chosen, strict=True) if c],
            [p for p, c in zip(paths, chosen, strict=True) if not c])


def ntu_data(data_dir: Path, tau: int, horizon: int, protocol: str = 'CS',
             stride: int = 10, seed: int = 0) -> TrainingData:
    """NTU RGB+D positions (every body of a sample, 30 fps, turned z-up).

    ``protocol`` is 'CS' or 'CV' (the standard splits) or 'random' (half of
    the performers drawn with ``seed``, for the Monte Carlo runs of Table V).
    Each body slot (up to two: two-person actions have both) is a clip of the
    frames where that body is present (the reader fills absent bodies with
    zeros, which are not poses); a body with fewer than ``tau + horizon`` such
    frames is left out, and a sample with no such body is counted in the
    description as skipped. So are the samples of the authors' missing-skeleton
    list, NTU-120 files and files that cannot be read (:mod:`ngc_ros.data.ntu`).
    The validation windows are the protocol's test half, which ``train`` logs but
    chooses nothing on (the registry's ``validation_is_test``).
    """
    from ngc_ros.data import ntu
    from ngc_ros.data.kinematics import y_up_to_z_up
    layout = get_layout('ntu-25')
    heading = heading_joints(layout)
    paths, excluded = ntu.benchmark_folder(data_dir)
    train_paths, test_paths = (random_subject_split(paths, seed) if protocol == 'random'
                               else ntu.split(paths, protocol))
    short = 0

    def load(selected):
        nonlocal short
        clips = []
        for path, sample in ntu.read_samples(selected, excluded):
            bodies = [sample.joints[:, slot] for slot in range(sample.joints.shape[1])]
            present = [body[np.any(body != 0, axis=(1, 2))] for body in bodies]
            long_enough = [frames for frames in present if len(frames) >= tau + horizon]
            short += not long_enough
            clips += [LabelledClip(y_up_to_z_up(frames), np.full(len(frames), sample.action - 1),
                                   30.0, f'{path.name} body {slot}')
                      for slot, frames in enumerate(long_enough)]
        return clips

    windows = []
    for half, selected in (('training', train_paths), ('test', test_paths)):
        clips = load(selected)
        if not clips:
            raise ValueError(f'{data_dir}: the {protocol} {half} half has no sample with '
                             f'{tau + horizon} frames of a body ({len(selected)} files; '
                             f'{excluded.summary()})')
        windows.append(windows_for(clips, tau, horizon, 1 / 30.0, heading, True, 1, stride))
    return TrainingData(windows[0], windows[1], layout.name, layout.joint_names,
                        layout.edges(), ntu.NTU60_ACTIONS, 1 / 30.0, 'positions', heading,
                        True, f'NTU RGB+D {protocol} split (seed {seed}) from {data_dir}, '
                        f'{short} of {len(paths)} samples skipped (fewer than '
                        f'{tau + horizon} frames with a body); {excluded.summary()}; '
                        'validation: the test half, logged only')


def synthetic_clips(count: int, seed: int, fps: float = 25.0
                    ) -> tuple[list[LabelledClip], tuple[str, ...]]:
    """``count`` synthetic labelled NTU-25 sequences (labels index the returned names)."""
    from ngc_ros.data.synthetic import SYNTHETIC_CLASSES, generate_dataset
    clips = [LabelledClip(seq.positions, seq.labels, seq.fps, f'synthetic_{i}')
             for i, seq in enumerate(generate_dataset(seed, count, fps=fps))]
    return clips, SYNTHETIC_CLASSES


def cmu_clips_data(data_dir: Path, tau: int, horizon: int, period_s: float = 0.04,
                   held_out_fraction: float = 0.25, phases: int = 4,
                   synthetic_count: int = 0, seed: int = 0) -> TrainingData:
    """The real CMU clips on the NTU-25 layout.

    The last ``held_out_fraction`` of every clip is held out for validation;
    ``synthetic_count`` synthetic labelled sequences top up training (their
    classes join the clips' own, shared names such as 'walk' merge).
    """
    from ngc_ros.data.cmu_clips import load_clips
    layout = get_layout('ntu-25')
    heading = heading_joints(layout)
    clips = load_clips(data_dir, target_layout=layout.name)
    synthetic, synthetic_names = (synthetic_clips(synthetic_count, seed) if synthetic_count
                                  else ([], ()))
    class_names = tuple(dict.fromkeys([c.label for c in clips] + list(synthetic_names)))
    train_clips, val_clips = [], []
    for clip in clips:
        labelled = LabelledClip(clip.positions, np.full(len(clip.positions),
                                class_names.index(clip.label)), clip.fps, clip.source.name)
        head, tail = labelled.split(1.0 - held_out_fraction)
        train_clips.append(head)
        val_clips.append(tail)
    train = windows_for(train_clips, tau, horizon, period_s, heading, True, phases, 1)
    if synthetic:
        # Already at the model's rate: one phase, labels renumbered into class_names.
        merged = np.array([class_names.index(n) for n in synthetic_names], dtype=np.int64)
        synthetic = [LabelledClip(c.positions, merged[c.labels], c.fps, c.name)
                     for c in synthetic]
        train = WindowSet.concatenate(
            [train, windows_for(synthetic, tau, horizon, period_s, heading, True, 1, 1)])
    val = windows_for(val_clips, tau, horizon, period_s, heading, True, 1, 1)
    names = ', '.join(sorted(c.source.name for c in clips))
    extra = f' + {synthetic_count} synthetic sequences (seed {seed})' if synthetic_count else ''
    return TrainingData(train, val, layout.name, layout.joint_names, layout.edges(),
                        class_names, period_s, 'positions', heading, True,
                        f'CMU clips {names} from {data_dir} (last {held_out_fraction:.0%} of '
                        f'each held out){extra}')
