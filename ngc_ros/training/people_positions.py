"""The default model's training data: Human3.6M and CMU people as body trackers show them.

Two mocap releases drive the NTU/Kinect-v2 25-joint layout the node expects, by forward
kinematics in metres, z up, each performer with a body of their own
(:func:`performer`: the releases' hips and shoulders moved part of the way to Kinect
v2's spacing, then one body per H3.6M take and per CMU file, with the points whose
definition differs between skeletons drawn along their bones, :func:`jitter_definitions`)
and the Kinect-like trunk points of :mod:`ngc_ros.data.ntu_joint_maps`:

* Human3.6M (``DIR/h36m``): subjects 1, 6, 7, 8, 9 train, S11 validates (``refit``
  trains on it too); S5, the test subject, is never read. Files missing from a copy are
  named in the description.
* CMU (Li et al., ``DIR/cmu_li``): the train split; the highest-numbered file of each
  action validates; the test split is never read.

Labels are the controller taxonomy (:mod:`ngc_ros.data.taxonomy`). H3.6M's everyday
scripts mix postures (an ``eating`` take is half seated, ``phoning`` partly), so the
frames of the standing / sitting scripts are labelled by posture: ``sitting`` where
the pelvis is below :data:`SEATED_FRACTION` of the take's standing height above the
lower ankle (a median over 1 s), else ``standing``. And H3.6M's people walk in every
script (to the table, around the room while phoning or greeting: 5-40 % of the frames of
the standing and gesturing scripts), and stop in the walking ones: a controller's
``walking`` is a body that travels, so every upright H3.6M frame is labelled by the same
kinematic rule the bags' ground truth uses (:func:`~ngc_ros.data.motion_segments.
locomotion_mask`, pelvis speed over 0.3 m/s): ``walking`` where the person travels,
``standing`` where a walking script stands. CMU's files keep their action (its sports
travel, and so do its traffic directors); with ``locomotion_labels`` their upright frames
(walking, gesturing, ball sports) are labelled by the same rule: CMU's basketball players
dribble across the court at a walker's pace (1.1-1.4 m/s), and kept ``ball_sports`` they
teach the network to call a walker whose gait resembles theirs ``ball_sports``
(``docs/runs/cmu_walkers_study.txt``).

Each clip is seen clean, through a tracker drawn around the measured Kinect v2
(:mod:`ngc_ros.data.sensor_noise`: rate, stamp jitter, lost frames, per-joint and
correlated noise, inferred joints), and as real poses held still with that noise
(``still``); the CMU clips also through the 1 cm white-noise tracker and slowed down,
as the previous default model was trained (its benchmark conditions).

With ``mirror``, a drawn half of the training takes and files is reflected left to right
(:func:`mirrored`): people are left- or right-handed and turn either way, while each
release's few performers gesture, dribble and turn with the hands and to the sides they
happen to favour (the default model's scores on a CMU walker change by up to 0.2 when it
is mirrored, ``docs/runs/cmu_walkers_study.txt``). Validation stays as recorded.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ngc_ros.data import cmu_li, h36m, taxonomy
from ngc_ros.data.body_proportions import Proportions, kinect_like, person_skeleton
from ngc_ros.data.clip_windows import LabelledClip, heading_joints
from ngc_ros.data.expmap_skeletons import CMU_LI_SKELETON, H36M_SKELETON, ExpmapSkeleton
from ngc_ros.data.layouts import get_layout, joint_mapping, remap
from ngc_ros.data.motion_segments import locomotion_mask
from ngc_ros.data.motion_text import MissingMotionFileError
from ngc_ros.data.tracker_views import LAYOUT, TrackerConditions, condition_clips, windows_of
from ngc_ros.data.windows import WindowSet
from ngc_ros.training.cmu_positions import TRAINING_CONDITIONS
from ngc_ros.training.data_sources import REFIT_NOTE, TrainingData

#: The drawn bodies: wider than real people's spread (stature sd 6 %, segments a few %),
#: so that proportions do not tell the two releases apart either.
PERFORMERS = Proportions(stature_sd=0.07, segment_sd=0.07)
#: Below this fraction of a take's standing pelvis height a frame is seated.
SEATED_FRACTION = 0.78
#: The H3.6M scripts whose frames are labelled by posture (standing or sitting).
POSTURE_SOURCES = frozenset(taxonomy.TAXONOMY['standing'] + taxonomy.TAXONOMY['sitting'])

#: Training views: (source, condition, stride multiplier, resampling phases).
H36M_VIEWS = (('clean', 1, 1), ('kinect', 1, 1), ('kinect-still', 1, 1))
CMU_VIEWS = (('clean', 1, 2), ('slow', 2, 1), ('tracker', 1, 1), ('slow+tracker', 2, 1),
             ('still', 1, 1), ('kinect', 1, 1), ('kinect-still', 1, 1))
VALIDATION_VIEWS = ('clean', 'kinect', 'kinect-still')
#: Held poses per clip: H3.6M has long takes of few subjects, CMU short files.
H36M_STILLS = TrackerConditions(still_seconds=2.0, stills_per_clip=4)


def posture_labels(positions: np.ndarray, fps: float) -> np.ndarray:
    """Per frame of an NTU-25 clip (z up): the ``standing`` or ``sitting`` class index."""
    layout = get_layout(LAYOUT)
    pelvis = positions[:, layout.index('SpineBase'), 2]
    ankles = positions[:, [layout.index('AnkleLeft'), layout.index('AnkleRight')], 2].min(1)
    height = pelvis - ankles
    half = max(1, int(round(fps / 2)))
    padded = np.pad(height, half, mode='edge')
    smooth = np.array([np.median(padded[i:i + 2 * half + 1]) for i in range(len(height))])
    seated = smooth < SEATED_FRACTION * np.percentile(height, 90)
    return np.where(seated, taxonomy.class_index('sitting'), taxonomy.class_index('standing'))


def h36m_labels(action: str, positions: np.ndarray, fps: float) -> np.ndarray:
    """Per frame of an H3.6M take on NTU-25 (z up): its taxonomy class index, by posture
    (the standing / sitting scripts) and by locomotion (every upright frame)."""
    if action in POSTURE_SOURCES:
        labels = posture_labels(positions, fps)
    else:
        labels = np.full(len(positions), taxonomy.class_index(action))
    return by_locomotion(labels, positions, fps, ('walking', 'standing', 'gesturing'))


def by_locomotion(labels: np.ndarray, positions: np.ndarray, fps: float,
                  upright: tuple[str, ...]) -> np.ndarray:
    """``labels`` (T,) with the frames of the ``upright`` classes relabelled by locomotion
    (:func:`~ngc_ros.data.motion_segments.locomotion_mask` on the pelvis of the NTU-25
    ``positions``, z up): ``walking`` where the person travels, ``standing`` where a
    ``walking`` frame does not."""
    labels = np.array(labels)
    walking, standing = taxonomy.class_index('walking'), taxonomy.class_index('standing')
    chosen = np.isin(labels, [taxonomy.class_index(name) for name in upright])
    moving = locomotion_mask(positions, fps, get_layout(LAYOUT).index('SpineBase'))
    labels[chosen & ~moving & (labels == walking)] = standing
    labels[chosen & moving] = walking
    return labels


def cmu_labels(action: str, positions: np.ndarray, fps: float, locomotion: bool
               ) -> np.ndarray:
    """Per frame of a CMU file on NTU-25 (z up): its action's class index; with
    ``locomotion``, its upright frames (walking, gesturing and the ball sports) relabelled
    by :func:`by_locomotion`, as H3.6M's are (module doc)."""
    labels = np.full(len(positions), taxonomy.class_index(action))
    if not locomotion:
        return labels
    return by_locomotion(labels, positions, fps, ('walking', 'gesturing', 'ball_sports'))


#: Per take, points whose definition differs between skeletons and trackers slide along a
#: reference bone by a drawn factor: (joint, bone start, low, high). The releases place
#: them differently (CMU's thumb and finger tips are end sites, H3.6M's are synthesised;
#: CMU's head is the skull base, H3.6M's the head's centre), and a tracker differently
#: again; left fixed, they tell the classifier which dataset a body comes from (a first
#: training called every CMU walker `ball_sports` and every H3.6M walker `walking`).
DEFINITION_JITTER: tuple[tuple[str, str, float, float], ...] = (
    *((f'HandTip{side}', f'Hand{side}', 0.4, 1.4) for side in ('Left', 'Right')),
    *((f'Thumb{side}', f'Wrist{side}', 0.6, 1.4) for side in ('Left', 'Right')),
    *((f'Foot{side}', f'Ankle{side}', 0.6, 1.4) for side in ('Left', 'Right')),
    ('Head', 'Neck', 0.8, 1.25), ('Neck', 'SpineShoulder', 0.6, 1.4),
    ('SpineMid', 'SpineBase', 0.8, 1.2),
)


def jitter_definitions(positions: np.ndarray, seed: int) -> np.ndarray:
    """``positions (T, 25, 3)`` on NTU-25 with :data:`DEFINITION_JITTER` drawn for one take."""
    layout = get_layout(LAYOUT)
    rng = np.random.default_rng(seed)
    out = np.array(positions)
    for joint, base, low, high in DEFINITION_JITTER:
        j, b = layout.index(joint), layout.index(base)
        out[:, j] = out[:, b] + rng.uniform(low, high) * (out[:, j] - out[:, b])
    return out


def mirrored(positions: np.ndarray) -> np.ndarray:
    """``positions (T, 25, 3)`` on NTU-25 (z up) reflected left to right: y negated and each
    left joint swapped with its right one, so the mirror image is again a person."""
    layout = get_layout(LAYOUT)
    order = [layout.index(name.replace('Left', '#').replace('Right', 'Left')
                          .replace('#', 'Right')) for name in layout.joint_names]
    return positions[:, order] * np.array([1.0, -1.0, 1.0])


def mirror_drawn(positions: np.ndarray, seed: int, mirror: bool) -> np.ndarray:
    """``positions``, or (``mirror``, with probability 1/2 drawn from ``seed``) its mirror."""
    if mirror and np.random.default_rng(seed + 313).random() < 0.5:
        return mirrored(positions)
    return positions


def performer(skeleton: ExpmapSkeleton, seed: int) -> tuple[ExpmapSkeleton, float]:
    """One drawn performer's body: the release's hips and shoulders moved a drawn part of
    the way (uniform in [0, 1]) to Kinect v2's spacing, then the person's own bones
    (:func:`~ngc_ros.data.body_proportions.person_skeleton`). Both releases then share the
    Kinect-like bodies, while their own proportions stay covered too."""
    amount = float(np.random.default_rng(seed + 77).uniform(0.0, 1.0))
    return person_skeleton(kinect_like(skeleton, amount), seed, PERFORMERS)


def h36m_clips(data_dir: Path, subjects: tuple[int, ...], seed: int,
               own_bodies: bool = True, actions: tuple[str, ...] = h36m.ACTIONS,
               mirror: bool = False) -> tuple[list[LabelledClip], list[str]]:
    """Every take of ``subjects`` (of ``actions``) at 50 Hz on NTU-25, each with a drawn
    body of its own (``own_bodies``: more bodies than the five performers; else the
    release's skeleton) and, with ``mirror``, half of them mirrored (:func:`mirror_drawn`);
    and the takes missing from this copy."""
    to_ntu = joint_mapping(get_layout('h36m-32'), get_layout(LAYOUT))
    root = h36m.dataset_root(data_dir)
    clips, missing = [], []
    for subject in subjects:
        for number, action in enumerate(actions):
            for sub in h36m.SUBACTIONS:
                skeleton, stature = (
                    performer(H36M_SKELETON, seed * 10000 + subject * 100 + 2 * number + sub)
                    if own_bodies else (H36M_SKELETON, 1.0))
                try:
                    frames = h36m.read_recording(h36m.recording_path(root, subject, action, sub))
                except MissingMotionFileError:
                    missing.append(f'S{subject}/{action}_{sub}')
                    continue
                positions = remap(h36m.recording_positions(frames, skeleton, stature), to_ntu)
                take_seed = seed * 10000 + subject * 100 + 2 * number + sub
                if own_bodies:
                    positions = jitter_definitions(positions, take_seed)
                positions = mirror_drawn(positions, take_seed, mirror)
                clips.append(LabelledClip(positions, h36m_labels(action, positions,
                                                                 h36m.RECORDED_RATE_HZ),
                                          h36m.RECORDED_RATE_HZ, f'S{subject}/{action}_{sub}'))
    return clips, missing


def cmu_clips(data_dir: Path, seed: int, mirror: bool = False, locomotion: bool = False
              ) -> tuple[list[LabelledClip], list[LabelledClip]]:
    """(training, validation) CMU train-split files at 120 Hz on NTU-25, one body per file;
    with ``mirror``, half of the training files mirrored (:func:`mirror_drawn`); with
    ``locomotion``, the upright frames of both labelled by :func:`cmu_labels`."""
    to_ntu = joint_mapping(get_layout('cmu-38'), get_layout(LAYOUT))
    present, _ = cmu_li.available_actions(data_dir, 'train')
    recordings = cmu_li.load_cmu_li(data_dir, 'train', present, downsample=1)
    held_out = cmu_li.validation_numbers(recordings)
    train, val = [], []
    for index, ((action, n), frames) in enumerate(sorted(recordings.items())):
        skeleton, stature = performer(CMU_LI_SKELETON, seed * 1000 + 500 + index)
        positions = jitter_definitions(
            remap(cmu_li.recording_positions(frames, skeleton, stature), to_ntu),
            seed * 1000 + 500 + index)
        validation = held_out.get(action) == n
        if not validation:
            positions = mirror_drawn(positions, seed * 1000 + 500 + index, mirror)
        clip = LabelledClip(positions, cmu_labels(action, positions, cmu_li.RECORDED_RATE_HZ,
                                                  locomotion),
                            cmu_li.RECORDED_RATE_HZ, f'cmu train/{action}_{n}')
        (val if validation else train).append(clip)
    return train, val


def _view_windows(clips: list[LabelledClip], views, tau: int, horizon: int, period_s: float,
                  stride: int, conditions: TrackerConditions, seed: int) -> list[WindowSet]:
    still = taxonomy.class_index('still')
    return [windows_of(condition_clips(clips, name, period_s, conditions, still, seed + 101 * k),
                       tau, horizon, period_s, stride * step, phases)
            for k, (name, step, phases) in enumerate(views)]


def people_positions_data(data_dir: Path, tau: int, horizon: int, stride: int = 10,
                          seed: int = 0, refit: bool = False, period_s: float = 0.04,
                          mirror: bool = False, locomotion_labels: bool = False
                          ) -> TrainingData:
    """Training windows of the default model from ``DIR/h36m`` and ``DIR/cmu_li``.

    ``stride`` is the H3.6M window stride at the model's rate (its takes are long);
    CMU's files are short and use a third of it (at least 1). ``mirror``: half of the
    training takes and files mirrored; ``locomotion_labels``: CMU's upright frames labelled
    by locomotion, as H3.6M's (module doc).
    """
    data_dir = Path(data_dir)
    train_subjects = h36m.train_subjects(hold_out_validation=not refit)
    h36m_train, missing = h36m_clips(data_dir / 'h36m', train_subjects, seed, mirror=mirror)
    h36m_val, missing_val = h36m_clips(data_dir / 'h36m', (h36m.VALIDATION_SUBJECT,), seed)
    cmu_train, cmu_val = cmu_clips(data_dir / 'cmu_li', seed, mirror, locomotion_labels)
    cmu_stride = max(1, stride // 3)
    train = (_view_windows(h36m_train, H36M_VIEWS, tau, horizon, period_s, stride,
                           H36M_STILLS, seed)
             + _view_windows(cmu_train, CMU_VIEWS, tau, horizon, period_s, cmu_stride,
                             TRAINING_CONDITIONS, seed + 1))
    val = [windows_of(condition_clips(clips, name, period_s, conditions,
                                      taxonomy.class_index('still'), seed + 2),
                      tau, horizon, period_s, step)
           for clips, conditions, step in ((h36m_val, H36M_STILLS, 2 * stride),
                                           (cmu_val, TRAINING_CONDITIONS, 1))
           for name in VALIDATION_VIEWS]
    layout = get_layout(LAYOUT)
    absent = missing + missing_val
    return TrainingData(
        WindowSet.concatenate(train), WindowSet.concatenate(val), layout.name,
        layout.joint_names, layout.edges(), taxonomy.CLASSES, period_s, 'positions',
        heading_joints(layout), True,
        f'Human3.6M subjects {train_subjects} from {data_dir / "h36m"} (50 Hz) and CMU '
        f'(Li et al.) train split from {data_dir / "cmu_li"} (120 Hz), forward kinematics '
        f'onto {LAYOUT} with Kinect-like trunk points, a body per take or file (hips and '
        f'shoulders drawn between the release\'s and Kinect v2\'s spacing, the joints of '
        f'differing definitions drawn along their bones), metres, '
        f'{1 / period_s:g} fps, H3.6M window stride {stride}, CMU {cmu_stride}; '
        f'{"half of the training takes and files mirrored left to right; " if mirror else ""}'
        f'{"CMU upright frames labelled by locomotion; " if locomotion_labels else ""}'
        f'views: '
        f'H3.6M {", ".join(n for n, _, _ in H36M_VIEWS)}; CMU '
        f'{", ".join(n for n, _, _ in CMU_VIEWS)}; labels: the taxonomy '
        f'{", ".join(taxonomy.CLASSES)}; validation S{h36m.VALIDATION_SUBJECT} and CMU '
        f'files {", ".join(c.name for c in cmu_val)}'
        f'{REFIT_NOTE if refit else ""}'
        f'{"; missing from this copy: " + ", ".join(absent) if absent else ""}',
        dict(taxonomy.TAXONOMY), [] if refit else h36m_val + cmu_val)
