"""Session 23: why is CMU's held-out test walker ``ball_sports``? (issue 24, a lead, no fix)

    .venv/bin/python docs/runs/cmu_walkers_study.py [MODEL] > docs/runs/cmu_walkers_study.txt

MODEL: a checkpoint (default: the embedded default model).

The default model calls the CMU (Li et al.) test file ``walking_1`` ``ball_sports`` (88 %
of its clean frames in ``docs/runs/default_cmu.json``). This prints, per CMU walking,
basketball and soccer file of both splits (the release's skeleton on NTU-25): the
published labels when the file is streamed through a drawn Kinect-like tracker into the
core (30 Hz, controller label set; walking files only), and simple gait measures (the
pelvis's horizontal speed, its height over the lower ankle, the hands' mean height over
the pelvis, the hands' mean speed, the trunk's lean from vertical, the hip line's mean
turning rate), to see whether the test walker lies outside what the training walkers span. Then the
mean newest-frame scores of every clean window of the test walker and of the held-out
validation walker (``walking_5``), as they are, mirrored, played at 0.8x and 1.25x, and
with the upper body (above the hips, turned to the other's heading) of the other: which
part of the body carries the verdict.
"""
from __future__ import annotations

import collections
import sys

import numpy as np

from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.tracker_views import recorded_clips, windows_of
from ngc_ros.evaluation.people_benchmark import streamed_take
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.people_positions import mirrored

DATA = '../shared/data/cmu_li'
ACTIONS = ('walking', 'basketball', 'soccer')


def gait(positions: np.ndarray, fps: float) -> str:
    """The measures of the module text, for one NTU-25 clip (z up)."""
    index = get_layout('ntu-25').index
    pelvis = positions[:, index('SpineBase')]
    speed = np.median(np.linalg.norm(np.diff(pelvis[:, :2], axis=0), axis=1)) * fps
    ankle = positions[:, [index('AnkleLeft'), index('AnkleRight')], 2].min(axis=1)
    hands = positions[:, [index('HandLeft'), index('HandRight')]] - pelvis[:, None]
    hand_speed = np.linalg.norm(np.diff(hands, axis=0), axis=-1).mean() * fps
    trunk = positions[:, index('SpineShoulder')] - pelvis
    lean = np.degrees(np.arccos(trunk[:, 2] / np.linalg.norm(trunk, axis=1))).mean()
    hip = positions[:, index('HipLeft'), :2] - positions[:, index('HipRight'), :2]
    turning = np.degrees(np.abs(np.diff(np.unwrap(np.arctan2(hip[:, 1], hip[:, 0]))))).mean()
    return (f'speed {speed:.2f} m/s, pelvis over ankle {np.median(pelvis[:, 2] - ankle):.2f} m, '
            f'hands {hands[..., 2].mean():+.2f} m, hand speed {hand_speed:.2f} m/s, '
            f'lean {lean:.0f} deg, hip line turning {turning * fps:.0f} deg/s')


def mean_scores(runner: ModelRunner, clip: LabelledClip) -> str:
    """The three likeliest classes of the mean newest-frame scores over ``clip``'s windows."""
    windows = windows_of([clip], runner.meta.tau, 0, runner.meta.frame_period_s, 1).observed
    scores = runner.infer(windows.astype(np.float32)).scores.mean(axis=0)
    return ', '.join(f'{runner.meta.class_names[i]} {scores[i]:.2f}'
                     for i in np.argsort(-scores)[:3])


def with_upper_body_of(clip: LabelledClip, donor: LabelledClip) -> LabelledClip:
    """``clip``'s hips and legs with ``donor``'s upper body, relative to the pelvis and
    turned by the difference of their hip lines' headings, frame by frame."""
    layout = get_layout('ntu-25')
    count = min(len(clip.positions), len(donor.positions))
    own, other = np.array(clip.positions[:count]), donor.positions[:count]
    upper = [layout.index(n) for n in layout.joint_names
             if not any(part in n for part in ('Hip', 'Knee', 'Ankle', 'Foot', 'SpineBase'))]
    pelvis = layout.index('SpineBase')

    def heading(positions: np.ndarray) -> np.ndarray:
        left, right = layout.index('HipLeft'), layout.index('HipRight')
        line = positions[:, left, :2] - positions[:, right, :2]
        return np.arctan2(line[:, 1], line[:, 0])

    turn = (heading(own) - heading(other))[:, None]
    rel = other[:, upper] - other[:, pelvis, None]
    x = rel[..., 0] * np.cos(turn) - rel[..., 1] * np.sin(turn)
    y = rel[..., 0] * np.sin(turn) + rel[..., 1] * np.cos(turn)
    own[:, upper] = np.stack([x, y, rel[..., 2]], axis=-1) + own[:, pelvis, None]
    return LabelledClip(own, clip.labels[:count], clip.fps, clip.name)


def probes(runner: ModelRunner, names: tuple[str, ...]) -> None:
    """The second table of the module text."""
    test = recorded_clips(DATA, 'test', ('walking',), names)[('walking', 1)]
    held_out = recorded_clips(DATA, 'train', ('walking',), names)[('walking', 5)]
    print('\n# clean windows, mean newest-frame scores')
    for name, clip, other in (('test/walking_1', test, held_out),
                              ('train/walking_5 (validation)', held_out, test)):
        print(f'{name}: {mean_scores(runner, clip)}')
        image = LabelledClip(mirrored(clip.positions), clip.labels, clip.fps, clip.name)
        print(f'  mirrored: {mean_scores(runner, image)}')
        for factor in (0.8, 1.25):
            paced = LabelledClip(clip.positions, clip.labels, clip.fps * factor, clip.name)
            print(f'  at {factor}x: {mean_scores(runner, paced)}')
        swapped = with_upper_body_of(clip, other)
        print(f'  with the other\'s upper body: {mean_scores(runner, swapped)}')


def main() -> None:
    model = sys.argv[1] if len(sys.argv) > 1 else None
    runner = ModelRunner.from_checkpoint(model, 'float32', threads=1)
    names = (*taxonomy.CLASSES, 'basketball', 'soccer')
    print(f'# model: {model or "the embedded default"}')
    print('# file (seconds): published labels, streamed (walking files) | gait')
    for split in ('train', 'test'):
        clips = recorded_clips(DATA, split, ACTIONS, names)
        for (action, number), clip in sorted(clips.items()):
            labels = ''
            if action == 'walking':
                score, _ = streamed_take(runner, clip, 400 + number)
                counts = collections.Counter(score.labels)
                labels = ', '.join(f'{label} {100 * n / len(score.labels):.0f} %'
                                   for label, n in counts.most_common(2))
            print(f'{split}/{action}_{number} ({len(clip.positions) / clip.fps:.1f} s): '
                  f'{labels} | {gait(clip.positions, clip.fps)}')
    probes(runner, names)


if __name__ == '__main__':
    main()
