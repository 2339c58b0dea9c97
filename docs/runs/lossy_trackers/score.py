"""The rule of ``RULE.md`` beside this file, criterion by criterion, for a candidate
checkpoint against the shipped default (issue 24, session 26).

    .venv/bin/evaluate --dataset h36m-cmu-positions --data-dir ../shared/data \\
        --split validation --model runs/lossy_s4/export.pt --json runs/lossy_s4/s11.json
    .venv/bin/python docs/runs/lossy_trackers/score.py ../shared/data \\
        runs/lossy_s4/export.pt runs/lossy_s4/s11.json > docs/runs/lossy_trackers/score.txt

The shipped file's S11 scoring is ``docs/runs/candidate_locomotion/s11_labels.json``
(its predictions are its stage 1's).
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.data.sensor_noise import frames_that_arrive
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import pooled_errors, score_stream
from ngc_ros.model.runner import ModelRunner

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from frozen_half_frames import frozen, worst  # noqa: E402

SHIPPED_S11 = Path(__file__).resolve().parents[1] / 'candidate_locomotion' / 's11_labels.json'


def recordings(runner: ModelRunner, data_dir: Path, kept: float) -> dict[str, float]:
    """Worst ratio per real recording with a ``kept`` share of its frames."""
    return {r.name.split('/')[1]: worst(pooled_errors([score_stream(
        r.name, runner, *frames_that_arrive(r.stamps_s, r.positions, kept, 7), r.layout,
        r.up_axis)])) for r in load_real_sensors(data_dir / 'real_sensors')}


def motion(scoring: dict, condition: str) -> np.ndarray:
    """NGC's error per horizon of one S11 condition."""
    (found,) = [m for m in scoring['motion'] if m['condition'] == condition]
    return np.asarray(found['errors']['NGC'])


def main(data_dir: Path, candidate_path: Path, candidate_s11: Path) -> None:
    shipped, candidate = ModelRunner.from_checkpoint(), ModelRunner.from_checkpoint(
        candidate_path)
    clips = subject_clips(data_dir / 'h36m', 11)[::3]
    holds = []
    half = [np.median(frozen(r, clips, 1.0, 0.5)) for r in (shipped, candidate)]
    whole = [np.median(frozen(r, clips, 1.0, 1.0)) for r in (shipped, candidate)]
    holds.append(half[1] <= half[0] - 0.02 and whole[1] <= whole[0] + 0.003)
    print(f'1. frozen S11 poses, median worst ratio: half the frames {half[0]:.4f} -> '
          f'{half[1]:.4f} (<= {half[0] - 0.02:.4f}); every frame {whole[0]:.4f} -> '
          f'{whole[1]:.4f} (<= {whole[0] + 0.003:.4f})')
    for kept, slack, number in ((0.5, 0.01, 2), (1.0, 0.005, 3)):
        before, after = recordings(shipped, data_dir, kept), recordings(candidate, data_dir, kept)
        ok = all(after[n] <= before[n] + slack for n in before)
        if kept < 1.0:
            ok &= after['Ges06_chickenwing'] < before['Ges06_chickenwing']
        holds.append(ok)
        print(f'{number}. real recordings, {kept:.0%} of the frames, worst ratio: '
              + ', '.join(f'{n.split("_")[0]} {before[n]:.3f} -> {after[n]:.3f}'
                          for n in before) + f' ({"met" if ok else "NOT met"})')
    ship, cand = (json.loads(p.read_text()) for p in (SHIPPED_S11, candidate_s11))
    for condition in ('clean', 'kinect', 'kinect-still'):
        ratio = float((motion(cand, condition) / motion(ship, condition)).max())
        holds.append(ratio <= 1.01)
        print(f'4. S11 {condition}: worst horizon {ratio:.4f}x the shipped error (<= 1.01)')
    print('adopt (stage 2 next):', 'yes' if all(holds) else 'no')


if __name__ == '__main__':
    main(Path(sys.argv[1]), Path(sys.argv[2]), Path(sys.argv[3]))
