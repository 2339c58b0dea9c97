"""The online blend's prior on short streams (issue 24, session 25): ``RULE.md`` beside.

Streams short clips of the real recordings and of held-out S11 takes (and both whole)
through the core with the blend's ``prior`` set to each candidate, and prints NGC's error
over zero velocity's (and over the network's) per horizon.

    .venv/bin/python docs/runs/blend_prior_short/study.py ../shared/data > out.txt
"""
from __future__ import annotations

import functools
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

import ngc_ros.core.predictor_core as predictor_core
from ngc_ros.core.online_blend import BlendSettings
from ngc_ros.data.real_sensors import SensorRecording, load_real_sensors
from ngc_ros.data.sensor_noise import kinect_like_stream
from ngc_ros.evaluation.people_benchmark import subject_clips
from ngc_ros.evaluation.stream_scoring import pooled_errors, score_stream
from ngc_ros.model.runner import ModelRunner

PRIORS = (0.9, 0.7, 0.5, 0.3)
CLIP_S, REAL_STEP_S, S11_STEP_S, S11_S, SEED = 2.5, 1.25, 5.0, 30.0, 300


def cuts(stamps: np.ndarray, step_s: float) -> Iterator[np.ndarray]:
    """Index masks of the CLIP_S clips starting every ``step_s``."""
    start, end = stamps[0], stamps[-1]
    while start + CLIP_S <= end + 1e-9:
        yield (stamps >= start) & (stamps <= start + CLIP_S)
        start += step_s


def run(runner: ModelRunner, real: list[SensorRecording],
        s11: list[tuple[str, np.ndarray, np.ndarray]]) -> dict[str, Any]:
    """Every measure of the rule for the prior now patched in."""
    short_real, full_real = {}, {}
    for r in real:
        clips = [score_stream(r.name, runner, r.stamps_s[k] - r.stamps_s[k][0],
                              r.positions[k], r.layout, r.up_axis)
                 for k in cuts(r.stamps_s, REAL_STEP_S)]
        short_real[r.name] = pooled_errors(clips)
        full_real[r.name] = pooled_errors([score_stream(r.name, runner, r.stamps_s, r.positions,
                                                 r.layout, r.up_axis)])
    short_s11, full_s11 = [], []
    for name, times, frames in s11:
        full_s11.append(score_stream(name, runner, times, frames, 'ntu-25'))
        short_s11 += [score_stream(name, runner, times[k] - times[k][0], frames[k], 'ntu-25')
                      for k in cuts(times, S11_STEP_S)]
    return {'short real': short_real, 'full real': full_real,
            'short S11': pooled_errors(short_s11), 'full S11': pooled_errors(full_s11)}


def ratio(errors: dict[str, np.ndarray], over: str = 'zero-velocity') -> np.ndarray:
    """NGC's error over ``over``'s per horizon."""
    return errors['NGC'] / errors[over]


def main(data_dir: Path) -> None:
    runner = ModelRunner.from_checkpoint()
    real = load_real_sensors(data_dir / 'real_sensors')
    s11 = []
    for i, clip in enumerate(subject_clips(data_dir / 'h36m', 11)):
        frames = int(min(len(clip.positions), S11_S * clip.fps + 1))
        s11.append((clip.name, *kinect_like_stream(clip.positions[:frames], clip.fps,
                                                   SEED + i)))
    results = {}
    try:
        for prior in tqdm(PRIORS, desc='priors'):
            predictor_core.BlendSettings = functools.partial(BlendSettings, prior=prior)
            results[prior] = run(runner, real, s11)
    finally:
        predictor_core.BlendSettings = BlendSettings
    shipped = results[PRIORS[0]]
    for prior, r in results.items():
        worst = {name: ratio(e).max() for name, e in r['short real'].items()}
        full_worst = {name: ratio(e).max() for name, e in r['full real'].items()}
        print(f'## prior {prior}')
        print(f'short real: {sum(w > 1 for w in worst.values())} recordings above 1, mean '
              f'worst ratio {np.mean(list(worst.values())):.4f}')
        for name, e in r['short real'].items():
            print(f'  {name:38s} worst {worst[name]:.4f} | NGC/ZV '
                  + ' '.join(f'{x:.3f}' for x in ratio(e)))
        for key in ('short S11', 'full S11'):
            e = r[key]
            print(f'{key}: NGC mean {e["NGC"].mean() * 1000:.3f} mm '
                  f'({e["NGC"].mean() / shipped[key]["NGC"].mean():.4f} of the shipped prior\'s);'
                  f' NGC/ZV ' + ' '.join(f'{x:.3f}' for x in ratio(e))
                  + ' | NGC/network ' + ' '.join(f'{x:.3f}' for x in ratio(e, 'network alone')))
        print('full real worst ratio: ' + ', '.join(
            f'{name.split("/")[1][:12]} {w:.4f}' for name, w in full_worst.items()), flush=True)


if __name__ == '__main__':
    main(Path(sys.argv[1]))
