"""The demo walk (CMU 131_01, what ``bags/demo_walk`` holds) window by window, and how
walking styles move its labels, through the embedded default model.

    .venv/bin/python docs/runs/demo_walk_windows.py [MODEL.pt] > docs/runs/demo_walk_windows.txt

(MODEL.pt: another checkpoint than the embedded default.)

Why: the demo's agreement with its ground truth (``walk`` wherever the pelvis travels)
is low, and the question is whether the clip or the model is the cause. The window
table shows what the person does in each window (pelvis speed and height, knees and
hands) beside the model's two likeliest classes; the style table applies the walking
styles of :mod:`ngc_ros.data.walking_styles` to the same clip and to a held-out
Human3.6M walker (S11 walking_1, the release's skeleton), so a style that costs the
demo its ``walking`` but not the S11 walker is the clip's, not the posture's.
Windows are clean, body-frame, 25 fps, tau 10, with no label filter: each window's
newest-frame CRF marginal (the table) or newest Viterbi label (the styles).
"""
from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

import numpy as np

from ngc_ros.data import taxonomy
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.cmu_clips import load_clip
from ngc_ros.data.layouts import get_layout
from ngc_ros.data.motion_segments import WALKING_SPEED_M_S, WINDOW_S, locomotion_mask
from ngc_ros.data.tracker_views import windows_of
from ngc_ros.data.walking_styles import WalkingStyle, restyle
from ngc_ros.data.windows import WindowSet
from ngc_ros.model.runner import ModelRunner
from ngc_ros.training.people_positions import h36m_clips

DATA = Path(__file__).resolve().parents[3] / 'shared' / 'data'
DEMO_CLIP = DATA / 'cmu' / '131_01.bvh'
TAU, PERIOD_S = 10, 0.04
TABLE_EVERY = 5          # every 5th window: one row each 0.2 s
#: (name, style): knee drop, lean, and held arms (upper arm, elbow, inward) as radians.
STYLES = (
    ('orig', WalkingStyle(0.0, 0.0)),
    ('crouch.15', WalkingStyle(0.15, 0.0)),
    ('lean20', WalkingStyle(0.0, np.radians(20.0))),
    ('crouch+lean', WalkingStyle(0.15, np.radians(15.0))),
    ('carry', WalkingStyle(0.0, 0.0, np.radians(20.0), np.radians(90.0), np.radians(30.0))),
    ('all', WalkingStyle(0.15, np.radians(15.0), np.radians(20.0), np.radians(90.0),
                         np.radians(30.0))),
    ('raise.1', WalkingStyle(-0.10, 0.0)),
    ('unlean10', WalkingStyle(0.0, np.radians(-10.0))),
)


def joints(*names: str) -> list[int]:
    """NTU-25 indices of ``names``."""
    layout = get_layout('ntu-25')
    return [layout.index(name) for name in names]


PELVIS = joints('SpineBase')[0]
KNEES, ANKLES, HANDS = (joints(f'{part}Left', f'{part}Right')
                        for part in ('Knee', 'Ankle', 'Hand'))


def body_windows(positions: np.ndarray, fps: float) -> WindowSet:
    """Clean body-frame windows of a clip, one per 25-fps frame, each frame labelled 1
    where the pelvis travels by the ground-truth rule (:func:`locomotion_mask`)."""
    travels = locomotion_mask(positions, fps, PELVIS).astype(np.int64)
    return windows_of([LabelledClip(positions, travels, fps)], TAU, 0, PERIOD_S, 1)


def pelvis_speed(windows: np.ndarray) -> np.ndarray:
    """Horizontal pelvis speed over each window (m/s)."""
    travel = windows[:, -1, PELVIS, :2] - windows[:, 0, PELVIS, :2]
    return np.linalg.norm(travel, axis=-1) / ((TAU - 1) * PERIOD_S)


def window_table(runner: ModelRunner, windows: np.ndarray) -> list[str]:
    """One row per :data:`TABLE_EVERY`-th window: what the body does, the two likeliest."""
    names = runner.meta.class_names
    scores = runner.infer(windows).scores
    speed = pelvis_speed(windows)
    rows = []
    for i in range(0, len(windows), TABLE_EVERY):
        newest = windows[i, -1]
        height = newest[PELVIS, 2] - newest[ANKLES, 2].min()
        knee_x = newest[KNEES, 0].mean()
        hands = np.round(newest[HANDS].mean(axis=0) - newest[PELVIS], 2) + 0.0
        first, second = np.argsort(scores[i])[::-1][:2]
        rows.append(f't={(i + TAU - 1) * PERIOD_S:5.2f} v={speed[i]:.2f} h={height:.2f} '
                    f'knee_x={knee_x:5.2f} hands={hands} {names[first]}:{scores[i, first]:.2f} '
                    f'{names[second]}:{scores[i, second]:.2f}')
    return rows


def travelling_shares(runner: ModelRunner, windows: WindowSet) -> dict[str, float]:
    """Share of each newest Viterbi label among the windows whose newest frame travels."""
    labels = runner.classify(windows.observed[windows.labels[:, -1] == 1])
    counts = Counter(runner.meta.class_names[int(k)] for k in labels)
    shares = {name: round(n / len(labels), 2) for name, n in counts.most_common()}
    return {name: share for name, share in shares.items() if share >= 0.05}


def main() -> None:
    runner = ModelRunner.from_checkpoint(sys.argv[1] if len(sys.argv) > 1 else None)
    assert tuple(runner.meta.class_names) == taxonomy.CLASSES, runner.meta.class_names
    demo = load_clip(DEMO_CLIP, target_layout='ntu-25')
    (s11,) = [c for c in h36m_clips(DATA / 'h36m', (11,), 0, own_bodies=False,
                                    actions=('walking',))[0] if c.name == 'S11/walking_1']
    training = runner.meta.training
    print('# The demo walk (CMU 131_01, bags/demo_walk) window by window, through the '
          f'model (seed {training.get("seed")}, epoch '
          f'{training.get("selected_epoch")}).')
    print('# Per window: t (s, the newest frame), v the pelvis\'s '
          'horizontal speed over the window (m/s), h the pelvis height above the lower '
          'ankle (m), knee_x the knees\' mean distance ahead of the pelvis (m), hands the '
          'hands\' mean position relative to the pelvis (body frame x fwd, y left, z up), '
          'the two likeliest classes (newest-frame CRF marginals, no label filter).')
    print('# Made by docs/runs/demo_walk_windows.py (its docstring says why).')
    print('\n'.join(window_table(runner, body_windows(demo.positions, demo.fps).observed)))
    print('#')
    print('# Walking styles (ngc_ros/data/walking_styles.py) on the held-out S11 walking_1 '
          '(the release\'s skeleton) and on 131_01: share (>= 5 %) of each class among the '
          f'windows whose newest frame travels (the bags\' rule: > {WALKING_SPEED_M_S} m/s over '
          f'{WINDOW_S:g} s), newest Viterbi label.')
    for name, style in STYLES:
        for clip_name, clip in (('S11 walk1', s11), ('131_01', demo)):
            windows = body_windows(restyle(clip.positions, style), clip.fps)
            print(name, clip_name, travelling_shares(runner, windows))


if __name__ == '__main__':
    main()
