"""Session 23: why is CMU's held-out test walker ``ball_sports``? (issue 24, a lead, no fix)

    .venv/bin/python docs/runs/cmu_walkers_study.py > docs/runs/cmu_walkers_study.txt

The default model calls the CMU (Li et al.) test file ``walking_1`` ``ball_sports`` (88 %
of its clean frames in ``docs/runs/default_cmu.json``). This prints, per CMU walking,
basketball and soccer file of both splits (the release's skeleton on NTU-25): the
published labels when the file is streamed through a drawn Kinect-like tracker into the
core (30 Hz, controller label set; walking files only), and simple gait measures (the
pelvis's horizontal speed, its height over the lower ankle, the hands' mean height over
the pelvis, the hands' mean speed, the trunk's lean from vertical, the hip line's mean
turning rate), to see whether the test walker lies outside what the training walkers span.
"""
from __future__ import annotations

import collections

import numpy as np

from ngc_ros.data import taxonomy
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.tracker_views import recorded_clips
from ngc_ros.evaluation.people_benchmark import streamed_take
from ngc_ros.model.runner import ModelRunner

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


def main() -> None:
    runner = ModelRunner.from_checkpoint(None, 'float32', threads=1)
    names = (*taxonomy.CLASSES, 'basketball', 'soccer')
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


if __name__ == '__main__':
    main()
