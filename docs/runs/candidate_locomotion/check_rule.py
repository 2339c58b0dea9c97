"""The adoption rule of ``RULE.md`` checked item by item on two S11 scorings (issue 24).

    python docs/runs/candidate_locomotion/check_rule.py SHIPPED.json CANDIDATE.json

Each JSON is what ``evaluate --dataset h36m-cmu-positions --split validation --json``
wrote. Prints, per rule, the worst figure against its limit and whether it holds.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / 'default_slowed_walkers'))
from compare_s11 import ratios, short  # noqa: E402


def motion(scoring: dict, condition: str) -> np.ndarray:
    """NGC's error per horizon of one S11 condition."""
    (found,) = [m for m in scoring['motion'] if m['condition'] == condition]
    return np.asarray(found['errors']['NGC'])


def main() -> None:
    shipped, candidate = (json.loads(Path(p).read_text()) for p in sys.argv[1:3])
    holds = []
    for condition in ('clean', 'kinect', 'kinect-still'):
        worst = float((motion(candidate, condition) / motion(shipped, condition)).max())
        holds.append(worst <= 1.01)
        print(f'1. S11 {condition}: worst horizon {worst:.4f}x the shipped error (<= 1.01)')
    recognition = [s['recognition']['frame_accuracy_controller'] for s in (shipped, candidate)]
    holds.append(recognition[1] >= recognition[0] - 0.01)
    print(f'1. recognition per frame, controller set: {recognition[0]:.3f} -> '
          f'{recognition[1]:.3f} (>= {recognition[0] - 0.01:.3f})')
    walking = [s['walking_share'] for s in (shipped, candidate)]
    holds.append(walking[1] >= walking[0] - 0.01)
    print(f'1. walking share on S11 walking ticks: {walking[0]:.4f} -> {walking[1]:.4f}')
    before = {short(s['name']): s for s in shipped['sensors']}
    lower = 0
    for after in candidate['sensors']:
        name = short(after['name'])
        old, new = ratios(before[name]).max(), ratios(after).max()
        changes = (before[name]['label_changes_per_minute'], after['label_changes_per_minute'])
        holds.append(new <= old + 0.005 and changes[1] <= changes[0])
        lower += new < old
        print(f'2. {name}: worst ratio {old:.4f} -> {new:.4f} (<= {old + 0.005:.4f}); '
              f'changes a minute {changes[0]:.1f} -> {changes[1]:.1f}')
    gain = lower > len(candidate['sensors']) / 2 or recognition[1] > recognition[0] or (
        walking[1] > walking[0])
    print(f'3. lower worst ratio on {lower} of {len(candidate["sensors"])} recordings; '
          f'a gain: {gain}')
    print('rules 1-2 hold' if all(holds) else 'rules 1-2 FAIL', '| rule 3 holds' if gain
          else '| rule 3 FAILS')


if __name__ == '__main__':
    main()
