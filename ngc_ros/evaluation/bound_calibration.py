"""The prediction bounds' offline multipliers: split-conformal quantiles of held-out scores.

The held-out clips are streamed as a tracker delivers them
(:mod:`ngc_ros.evaluation.held_out_streams`); every tick's published prediction (the
online blend's) is scored against the stream's own later frames at its future stamps
(:func:`~ngc_ros.evaluation.stream_scoring.prediction_target`, what the coverage
evaluation scores too). The streams are split in two, alternately: on the first half,
per horizon step, the joint errors are fitted by a line in the joint's speed at the
tick (least squares, intercept > 0, slope >= 0: :func:`fit_spread`), the motion scale
of :func:`~ngc_ros.core.online_bounds.motion_scale`; on the second half each joint error
is divided by its scale, and per step ``k`` and joint ``j`` the ``n`` scores give, at
each coverage level ``c`` of :data:`LEVELS`, the split-conformal multiplier: the
``ceil((n + 1) c)``-th smallest score (:func:`conformal_radius`). The scale is fitted on
other streams than those the quantile is taken on, so for a new score exchangeable with
the second half's, ``P(error <= multiplier * scale) >= c`` (Vovk et al. 2005; Lei et al.
2018, the locally weighted form). Ticks of one stream are not independent, so this holds
for people and trackers like the held-out ones as a whole, not tick by tick; the node's
online tracker
(:mod:`ngc_ros.core.online_bounds`) keeps the coverage on the person in front of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.core.online_bounds import joint_speeds, spread_scale
from ngc_ros.evaluation.held_out_streams import SECONDS_PER_CLIP, HeldOutStream
from ngc_ros.evaluation.stream_scoring import prediction_target

#: The coverage levels calibrated; the node's ``bound_coverage`` may lie anywhere
#: between the first and the last (radii linear in between).
LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99)
#: Multipliers are stored rounded up to this (a micrometre for radii in metres).
RESOLUTION_M = 1e-6


def conformal_radius(scores: np.ndarray, coverage: float) -> np.ndarray:
    """The split-conformal quantile of ``scores (n, ...)`` along axis 0 at ``coverage``:
    the ``ceil((n + 1) coverage)``-th smallest (level ``ceil((n + 1) c) / n``).

    Raises ValueError when ``n`` is too small for that rank to exist (it would be
    infinite: no finite radius has the coverage).
    """
    n = len(scores)
    rank = math.ceil((n + 1) * coverage)
    if not 0.0 < coverage < 1.0 or rank > n:
        raise ValueError(f'{n} held-out errors give no finite radius at coverage {coverage}')
    return np.partition(np.asarray(scores), rank - 1, axis=0)[rank - 1]


@dataclass(frozen=True)
class BoundCalibration:
    """The multipliers and what they were calibrated on."""

    levels: tuple[float, ...]
    radii: np.ndarray           # (L, H, N) multipliers of the motion scale
    scored: np.ndarray          # (H,) held-out ticks scored per step
    mean_radius_m: np.ndarray   # (L, H) the radius they give, on the quantiles' ticks
    spread: tuple[tuple[float, float], ...] = ()   # (H,) the scale's (a_k, b_k)

    def as_meta(self) -> tuple[tuple[float, ...], tuple]:
        """(bound_levels, bound_radii) for the checkpoint's metadata, rounded up to
        :data:`RESOLUTION_M` (so no radius shrinks below its quantile)."""
        rounded = np.ceil(self.radii / RESOLUTION_M) * RESOLUTION_M
        return self.levels, tuple(tuple(tuple(round(float(v), 6) for v in step)
                                        for step in level) for level in rounded)

    def summary(self, period_s: float) -> str:
        """One line: the ticks and, per level, the mean radius at the first and last step."""
        last_ms = 1000 * period_s * self.radii.shape[1]
        radii = ', '.join(f'{level:g}: {1000 * r[0]:.0f} / {1000 * r[-1]:.0f}'
                          for level, r in zip(self.levels, self.mean_radius_m, strict=True))
        return (f'bounds on {int(self.scored.min())} held-out ticks, mean radius (mm) at '
                f'{1000 * period_s:.0f} / {last_ms:.0f} ms per coverage: {radii}')

    def record(self) -> dict[str, Any]:
        """JSON-ready provenance: levels, ticks scored per step, mean radius on the
        held-out ticks per level and step (m), the scale's noise term, the streams' length."""
        return {'levels': list(self.levels), 'scored_ticks': self.scored.tolist(),
                'mean_radius_m': [[round(float(v), 5) for v in level]
                                  for level in self.mean_radius_m],
                'spread': [list(pair) for pair in self.spread],
                'score': 'joint error / (a_k + b_k * joint speed), the line fitted on every '
                         'other held-out stream, the quantiles on the rest',
                'seconds_per_clip': SECONDS_PER_CLIP,
                'truth': "the stream's own later frames at the prediction's stamps"}


def held_out_errors(stream: HeldOutStream) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The joint errors (P, H, N) of the stream's P published predictions at their future
    stamps, the joints' speeds at each tick (P, N), and which steps (P, H) the stream's
    frames score."""
    errors, speeds, scoreable = [], [], []
    for prediction in stream.predictions:
        target, ok = prediction_target(prediction, stream.stamps_s, stream.frames)
        errors.append(np.linalg.norm(prediction.future - target, axis=-1))
        speeds.append(joint_speeds(prediction.observed, prediction.dt_s))
        scoreable.append(ok)
    if not errors:
        return np.zeros((0, 0, 0)), np.zeros((0, 0)), np.zeros((0, 0), dtype=bool)
    return np.stack(errors), np.stack(speeds), np.stack(scoreable)


#: The smallest intercept a fitted line may have (m): a scale never reaches 0.
MIN_INTERCEPT_M = 1e-3


def fit_spread(errors: np.ndarray, speeds: np.ndarray, ok: np.ndarray
               ) -> tuple[tuple[float, float], ...]:
    """Per step ``k`` the line ``a_k + b_k * speed`` of least squares through the joint
    ``errors (P, H, N)`` against the ``speeds (P, N)`` on the scored steps ``ok (P, H)``,
    with ``b_k >= 0`` (a line falling with speed is refitted flat) and ``a_k >=``
    :data:`MIN_INTERCEPT_M`."""
    lines = []
    for k in range(errors.shape[1]):
        error, speed = errors[ok[:, k], k].ravel(), speeds[ok[:, k]].ravel()
        design = np.stack([np.ones_like(speed), speed], axis=1)
        a, b = np.linalg.lstsq(design, error, rcond=None)[0]
        if b < 0:
            a, b = error.mean(), 0.0
        lines.append((round(max(float(a), MIN_INTERCEPT_M), 6), round(float(b), 6)))
    return tuple(lines)


def calibrate_bounds(streams: list[HeldOutStream], levels: tuple[float, ...] = LEVELS
                     ) -> BoundCalibration:
    """The motion scale and its multipliers at ``levels`` from the streamed held-out clips
    (the model's layout): the scale fitted on streams 0, 2, 4, ..., the multipliers on
    streams 1, 3, 5, ... (module doc).

    Raises ValueError when a step has too few scored ticks for the highest level.
    """
    scored = [held_out_errors(stream) for stream in streams]
    scored = [parts for parts in scored if len(parts[0])]
    if len(scored) < 2:
        raise ValueError(f'{len(scored)} held-out stream(s) with predictions: the bounds need '
                         f'two, one to fit the scale on and one for the quantiles')
    halves = [[np.concatenate(part) for part in zip(*scored[start::2], strict=True)]
              for start in (0, 1)]
    spread = fit_spread(*halves[0])
    errors, speeds, ok = halves[1]
    scales = spread_scale(speeds, spread)
    scores = errors / scales
    steps = [scores[ok[:, k], k] for k in range(scores.shape[1])]
    radii = np.stack([np.stack([conformal_radius(step, level) for step in steps])
                      for level in levels])
    mean_radius = np.stack([[(radii[i, k] * scales[ok[:, k], k]).mean()
                             for k in range(scores.shape[1])] for i in range(len(levels))])
    return BoundCalibration(tuple(levels), radii, ok.sum(axis=0), mean_radius, spread)
