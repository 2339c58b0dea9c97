"""Session 23's study of a mean-reversion anchor for the online blend (issue 24): not adopted.

    .venv/bin/python docs/runs/blend_mean_anchor_study.py shipped
    .venv/bin/python docs/runs/blend_mean_anchor_study.py TAU_S [PRIOR_WINDOWS]

Idea: a person standing and gesturing (Ges06's arm flap) moves around a rest pose, so at
long horizons the pose's running mean may beat the newest pose held. The variant keeps,
per body, an exponential moving average ``m`` of the newest frames (time constant TAU_S),
learns ``b`` (per step and joint, by the blend's own discounted least squares, prior 0 =
zero velocity, worth PRIOR_WINDOWS scored predictions) on ``m - held``, and then the
network's factor against that reference: ``future = r + a (network - r)``,
``r = held + b (m - held)``. ``shipped`` runs the shipped blend. Streams: the 8 real
recordings at their own stamps and the first 20 s of each of the 29 held-out S11 takes
through a drawn Kinect-like tracker (seed 300 + i); the column is the published future's
error over zero velocity's, at the worst of the 10 horizons and at 40 / 160 / 400 ms.
"""
from __future__ import annotations

import sys
from typing import NamedTuple

import numpy as np

import ngc_ros.core.predictor_core as predictor_core
from ngc_ros.core.body_forecast import BodyForecast, Forecast
from ngc_ros.core.online_blend import BlendSettings, BodyBlend
from ngc_ros.core.online_bounds import motion_scale
from ngc_ros.data.clip_windows import LabelledClip
from ngc_ros.data.real_sensors import load_real_sensors
from ngc_ros.evaluation.people_benchmark import streamed_take, subject_clips
from ngc_ros.evaluation.stream_scoring import StreamScore, score_stream
from ngc_ros.model.runner import ModelRunner

DATA = '../shared/data'


class Published(NamedTuple):
    """What a tick of the variant published (the shipped record plus the anchor's)."""

    network: np.ndarray
    held: np.ndarray
    mean: np.ndarray
    reference: np.ndarray
    future: np.ndarray
    radii: np.ndarray | None


class Anchored(BodyForecast):
    """The shipped forecast with the anchored reference in place of the held pose."""

    time_constant_s = 1.0
    prior_windows = 3.0

    def __init__(self, horizon: int, dt_s: float, blend: BlendSettings, bounds) -> None:
        super().__init__(horizon, dt_s, blend, bounds)
        s = self.blend.settings
        self.anchor = BodyBlend(horizon, BlendSettings(s.half_life_s, 0.0,
                                                       self.prior_windows, s.pool))
        self.mean: np.ndarray | None = None
        self.mean_ns = 0

    def update(self, stamps_ns, frames, network, window) -> Forecast:
        stamp_ns, held = int(stamps_ns[-1]), np.array(frames[-1])
        if self.mean is None:
            self.mean = held.copy()
        else:
            elapsed = max(stamp_ns - self.mean_ns, 0) * 1e-9
            self.mean = self.mean + (1 - np.exp(-elapsed / self.time_constant_s)) * (
                held - self.mean)
        self.mean_ns = stamp_ns
        scored = np.zeros(self.horizon, dtype=np.int64)
        missed = np.zeros(self.horizon, dtype=np.int64)
        self.blend.decay_to(stamp_ns)
        self.anchor.decay_to(stamp_ns)
        reached = self._pending.score(stamps_ns, frames)
        if reached.steps.size:
            kept, rows, steps = reached.kept, reached.rows, reached.steps
            self.anchor.learn(steps, reached.truth, kept.mean[rows], kept.held[rows])
            self.blend.learn(steps, reached.truth, kept.network[rows, steps],
                             kept.reference[rows, steps])
            if self.bounds is not None:
                misses = self.bounds.learn(steps, reached.truth, kept.future[rows, steps],
                                           kept.radii[rows, steps])
                np.add.at(scored, steps, misses.shape[1])
                np.add.at(missed, steps, misses.sum(axis=1))
        network = np.array(network)
        reference, _ = self.anchor.mix(np.broadcast_to(self.mean, network.shape), held)
        future, weights = self.blend.mix(network, reference)
        radii = None if self.bounds is None else self.bounds.radii(motion_scale(
            window, self.dt_s, self.horizon, self.bounds.settings.spread))
        self._pending.add(stamp_ns, Published(network, held, self.mean.copy(), reference,
                                              future, radii))
        return Forecast(future, weights, radii, scored, missed)


def ratio(score: StreamScore) -> np.ndarray:
    """(H,) the published future's error over zero velocity's."""
    return score.errors['NGC'] / np.maximum(score.errors['zero-velocity'], 1e-12)


def main() -> None:
    if sys.argv[1:2] != ['shipped']:
        Anchored.time_constant_s = float(sys.argv[1])
        if len(sys.argv) > 2:
            Anchored.prior_windows = float(sys.argv[2])
        predictor_core.BodyForecast = Anchored     # the core builds one per body filling
    runner = ModelRunner.from_checkpoint(None, 'float32', threads=1)
    scores = [score_stream(r.name, runner, r.stamps_s, r.positions, r.layout, r.up_axis)
              for r in load_real_sensors(f'{DATA}/real_sensors')]
    for seed, clip in enumerate(subject_clips(f'{DATA}/h36m', subject=11), start=300):
        end = int(20 * clip.fps)
        first = LabelledClip(clip.positions[:end], clip.labels[:end], clip.fps, clip.name)
        scores.append(streamed_take(runner, first, seed)[0])
    print(f'# {" ".join(sys.argv)}')
    for score in scores:
        r = ratio(score)
        print(f'{score.name:40s} worst {r.max():.4f}  40 ms {r[0]:.3f}  160 ms {r[3]:.3f}  '
              f'400 ms {r[9]:.3f}')


if __name__ == '__main__':
    main()
