"""CMU Mocap (Li et al.) as a body tracker would show it: the default model's training data.

The exp-map recordings go through forward kinematics (metres, z up, their
true 120 Hz), onto the NTU/Kinect-v2 25-joint layout the node expects, and
into the body-frame windows the inference core builds. Besides the clean
motion, training sees what a real tracker in a work cell delivers
(:class:`TrackerConditions`): the same motion captured at 30 Hz with clock
jitter, dropped frames, ~1 cm joint noise and frozen joints, then resampled
by the core's rule; the motion slowed down; and a person standing still
(real poses held for seconds, with the tracker noise), labelled ``still``.
"""
from __future__ import annotations

from pathlib import Path

from ngc_ros.data import cmu_li
from ngc_ros.data.clip_windows import heading_joints
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.tracker_views import (
    LAYOUT,
    STILL,
    TrackerConditions,
    condition_clips,
    recorded_clips,
    windows_of,
)
from ngc_ros.data.windows import WindowSet
from ngc_ros.training.data_sources import TrainingData

#: Training: (condition, stride multiplier, resampling phases).
TRAIN_VIEWS = (('clean', 1, 2), ('slow', 2, 1), ('tracker', 1, 1), ('slow+tracker', 2, 1),
               ('still', 1, 1))
VALIDATION_VIEWS = ('clean', 'tracker', 'still')
#: Training holds more still poses per clip than a test draws: a person standing still
#: is common in a work cell, and a model trained on too few drifts where nothing moves
#: (the runs with 2, 6 and 18 still poses per clip: docs/runs/default_model_variants.md).
TRAINING_CONDITIONS = TrackerConditions(still_seconds=2.0, stills_per_clip=18)


def cmu_li_positions_data(data_dir: Path, tau: int, horizon: int, stride: int = 2,
                          seed: int = 0, period_s: float = 0.04,
                          conditions: TrackerConditions = TRAINING_CONDITIONS) -> TrainingData:
    """Training windows of the default model from the train split of Li et al.'s CMU files.

    Validation holds out the highest-numbered training file of every action
    with two or more (the test split is never read); classes are the actions
    that have training files, plus ``still``.
    """
    present, absent = cmu_li.available_actions(data_dir, 'train')
    if not present:
        raise FileNotFoundError(f'{data_dir}: no CMU training files '
                                '(expected train/{action}/{action}_N.txt)')
    class_names = (*present, STILL)
    clips = recorded_clips(data_dir, 'train', present, class_names)
    held_out = cmu_li.validation_numbers(clips)
    train = [c for (a, n), c in clips.items() if held_out.get(a) != n]
    val = [c for (a, n), c in clips.items() if held_out.get(a) == n]
    still = class_names.index(STILL)
    train_sets = [windows_of(condition_clips(train, name, period_s, conditions, still, seed),
                             tau, horizon, period_s, stride * step, phases)
                  for name, step, phases in TRAIN_VIEWS]
    val_sets = [windows_of(condition_clips(val, name, period_s, conditions, still, seed + 1),
                           tau, horizon, period_s, 1) for name in VALIDATION_VIEWS]
    layout = get_layout(LAYOUT)
    skipped = f'; skipped (no training files): {", ".join(absent)}' if absent else ''
    return TrainingData(
        WindowSet.concatenate(train_sets), WindowSet.concatenate(val_sets), layout.name,
        layout.joint_names, layout.edges(), class_names, period_s, 'positions',
        heading_joints(layout), True,
        f'CMU (Li et al.) train split from {data_dir} at 120 Hz, forward kinematics onto '
        f'{LAYOUT} in metres, {1 / period_s:g} fps, window stride {stride}; views: '
        f'{", ".join(n for n, _, _ in TRAIN_VIEWS)} (tracker: {conditions.rate_hz:g} Hz, '
        f'{conditions.imperfections.jitter_ms:g} ms clock jitter, '
        f'{conditions.imperfections.drop_prob:.0%} dropped frames, '
        f'{100 * conditions.noise.jitter_m:g} cm joint noise, {conditions.noise.hold_prob:.0%} '
        f'frozen joints; slow x{conditions.slow_factor:g}; still {conditions.still_seconds:g} s '
        f'x{conditions.stills_per_clip}); validation files '
        f'{", ".join(c.name for c in val)}{skipped}')
