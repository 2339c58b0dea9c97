"""The adoption rule's figures of several S11 scorings side by side, as the tables of
this folder's README show them (issue 24).

    python docs/runs/default_slowed_walkers/compare_s11.py NAME s11_a.json NAME s11_b.json ...

Each JSON is what ``evaluate --dataset h36m-cmu-positions --split validation --json``
wrote. Printed as one markdown table: the walking shares (as recorded, the seven walker
views), the NGC errors of the three S11 conditions at 40 / 160 / 400 ms, recognition,
the real recordings' worst ratio to zero velocity, their label changes and sport labels.
"""
from __future__ import annotations

import json
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np

SPORTS = ('running', 'jumping', 'ball_sports')
VIEWS = ('knees', 'trunk', 'hands', 'all', 'at half', 'Kinect v1', 'NiTE')


def view_share(scoring: dict, prefix: str) -> float:
    """The walking share of the walker view whose name starts with ``prefix``."""
    (share,) = [v for k, v in scoring['walking_share_by_view'].items() if k.startswith(prefix)]
    return share


def motion_cell(scoring: dict, condition: str) -> str:
    """NGC's error of an S11 condition at 40 / 160 / 400 ms, mm."""
    (motion,) = [m for m in scoring['motion'] if m['condition'] == condition]
    return ' / '.join(f'{1000 * motion["errors"]["NGC"][i]:.1f}' for i in (0, 3, 9))


def ratios(recording: dict) -> np.ndarray:
    """NGC's error over zero velocity's, per horizon, of one real recording."""
    errors = recording['errors']
    return np.asarray(errors['NGC']) / np.asarray(errors['zero-velocity'])


def short(name: str) -> str:
    """A recording's name without its folder."""
    return name.split('/')[-1]


def worst_recordings(scoring: dict) -> str:
    """The three recordings with the highest worst ratio to zero velocity."""
    worst = sorted((ratios(s).max(), short(s['name'])) for s in scoring['sensors'])[-3:]
    return ', '.join(f'{name} {ratio:.3f}' for ratio, name in worst)


def ges06(scoring: dict) -> str:
    """Ges06's worst ratio and how many horizons are above 1."""
    (recording,) = [s for s in scoring['sensors'] if 'Ges06' in s['name']]
    ratio = ratios(recording)
    return f'{ratio.max():.3f} ({int((ratio > 1).sum())})'


def label_changes(scoring: dict) -> str:
    """Label changes a minute on Ges05, KinectReader and the Azure recording."""
    changes = {short(s['name']): s['label_changes_per_minute'] for s in scoring['sensors']}
    return ', '.join(f'{changes[k]:.1f}' for k in (
        'Ges05_demopoint', 'KinectReader_joints', 'azure_positions'))


def kinect_reader_labels(scoring: dict) -> str:
    """KinectReader's label shares, largest first."""
    (recording,) = [s for s in scoring['sensors'] if 'KinectReader' in s['name']]
    shares = sorted(recording['label_shares'].items(), key=lambda item: -item[1])
    return ', '.join(f'{label} {100 * share:.0f} %' for label, share in shares)


def sport_recordings(scoring: dict) -> str:
    """The real recordings given a sport class on any tick."""
    named = [short(s['name']) for s in scoring['sensors']
             if any(s['label_shares'].get(label, 0.0) > 0 for label in SPORTS)]
    return ', '.join(named) or 'none'


ROWS: tuple[tuple[str, Callable[[dict], str]], ...] = (
    ('`walking` where the person walks, as recorded',
     lambda d: f'{100 * d["walking_share"]:.1f} %'),
    ('... at half the speed', lambda d: f'{100 * view_share(d, "at half"):.1f} %'),
    ('... knees bent / leant / carrying / all three',
     lambda d: ' / '.join(f'{100 * view_share(d, k):.1f}' for k in VIEWS[:4])),
    ('... Kinect v1 / NiTE joints',
     lambda d: ' / '.join(f'{100 * view_share(d, k):.1f}' for k in VIEWS[5:])),
    ('mean of the seven views',
     lambda d: f'{100 * np.mean([view_share(d, k) for k in VIEWS]):.1f} %'),
    *((f'{c} NGC 40 / 160 / 400 ms (mm)', lambda d, c=c: motion_cell(d, c))
      for c in ('clean', 'kinect', 'kinect-still')),
    ('recognition per frame / per sequence', lambda d: '{:.3f} / {:.3f}'.format(
        d['recognition']['frame_accuracy'], d['recognition']['sequence_accuracy'])),
    ('Ges06 worst NGC / zero velocity (horizons above 1)', ges06),
    ('three worst real recordings, max NGC / zero velocity', worst_recordings),
    ('label changes / min: Ges05, KinectReader, Azure squats', label_changes),
    ('KinectReader labels', kinect_reader_labels),
    ('real recordings with a sport class', sport_recordings),
)


def main(argv: list[str]) -> None:
    if len(argv) < 2 or len(argv) % 2:
        raise SystemExit(__doc__)
    names = argv[0::2]
    scorings = [json.loads(Path(path).read_text()) for path in argv[1::2]]
    print('| S11 / real recordings | ' + ' | '.join(names) + ' |')
    print('|---|' + '---:|' * len(names))
    for label, cell in ROWS:
        print(f'| {label} | ' + ' | '.join(cell(d) for d in scorings) + ' |')


if __name__ == '__main__':
    main(sys.argv[1:])
