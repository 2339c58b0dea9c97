"""The prediction bounds' offline radii: split-conformal quantiles of held-out errors.

The held-out clips are streamed as a tracker delivers them
(:mod:`ngc_ros.evaluation.held_out_streams`); every tick's published prediction (the
online blend's) is scored against the stream's own later frames at its future stamps
(:func:`~ngc_ros.evaluation.stream_scoring.prediction_target`, what the coverage
evaluation scores too). Per horizon step ``k`` and joint ``j`` the ``n`` scored errors
give, at each coverage level ``c`` of :data:`LEVELS`, the split-conformal radius: the
``ceil((n + 1) c)``-th smallest error (:func:`conformal_radius`). For a new error
exchangeable with the held-out ones, ``P(error <= radius) >= c`` (Vovk et al. 2005; Lei
et al. 2018). Ticks of one stream are not independent, so this holds for people and
trackers like the held-out ones as a whole, not tick by tick; the node's online tracker
(:mod:`ngc_ros.core.online_bounds`) keeps the coverage on the person in front of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ngc_ros.evaluation.held_out_streams import SECONDS_PER_CLIP, HeldOutStream
from ngc_ros.evaluation.stream_scoring import prediction_target

#: The coverage levels calibrated; the node's ``bound_coverage`` may lie anywhere
#: between the first and the last (radii linear in between).
LEVELS = (0.5, 0.8, 0.9, 0.95, 0.99)
#: Radii are stored rounded up to this (m): a micrometre, far below any error.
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
    """The radii and what they were calibrated on."""

    levels: tuple[float, ...]
    radii: np.ndarray           # (L, H, N) metres
    scored: np.ndarray          # (H,) held-out ticks scored per step

    def as_meta(self) -> tuple[tuple[float, ...], tuple]:
        """(bound_levels, bound_radii) for the checkpoint's metadata, rounded up to
        :data:`RESOLUTION_M` (so no radius shrinks below its quantile)."""
        rounded = np.ceil(self.radii / RESOLUTION_M) * RESOLUTION_M
        return self.levels, tuple(tuple(tuple(round(float(v), 6) for v in step)
                                        for step in level) for level in rounded)

    def summary(self, period_s: float) -> str:
        """One line: the ticks and, per level, the mean radius at the first and last step."""
        last_ms = 1000 * period_s * self.radii.shape[1]
        radii = ', '.join(f'{level:g}: {1000 * r[0].mean():.0f} / {1000 * r[-1].mean():.0f}'
                          for level, r in zip(self.levels, self.radii, strict=True))
        return (f'bounds on {int(self.scored.min())} held-out ticks, mean radius (mm) at '
                f'{1000 * period_s:.0f} / {last_ms:.0f} ms per coverage: {radii}')

    def record(self) -> dict[str, Any]:
        """JSON-ready provenance: levels, ticks scored per step, mean radius per level and
        step (m), the streams' length."""
        return {'levels': list(self.levels), 'scored_ticks': self.scored.tolist(),
                'mean_radius_m': [[round(float(v), 5) for v in level.mean(axis=1)]
                                  for level in self.radii],
                'seconds_per_clip': SECONDS_PER_CLIP,
                'truth': "the stream's own later frames at the prediction's stamps"}


def held_out_errors(stream: HeldOutStream) -> tuple[np.ndarray, np.ndarray]:
    """The joint errors (P, H, N) of the stream's P published predictions at their future
    stamps, and which steps (P, H) the stream's frames score."""
    errors, scoreable = [], []
    for prediction in stream.predictions:
        target, ok = prediction_target(prediction, stream.stamps_s, stream.frames)
        errors.append(np.linalg.norm(prediction.future - target, axis=-1))
        scoreable.append(ok)
    if not errors:
        return np.zeros((0, 0, 0)), np.zeros((0, 0), dtype=bool)
    return np.stack(errors), np.stack(scoreable)


def calibrate_bounds(streams: list[HeldOutStream], levels: tuple[float, ...] = LEVELS
                     ) -> BoundCalibration:
    """The radii at ``levels`` from the streamed held-out clips (the model's layout).

    Raises ValueError when a step has too few scored ticks for the highest level.
    """
    scored = [held_out_errors(stream) for stream in streams]
    scored = [(errors, ok) for errors, ok in scored if len(errors)]
    if not scored:
        raise ValueError('no held-out prediction was made: no bounds can be calibrated')
    errors = np.concatenate([e for e, _ in scored])
    ok = np.concatenate([o for _, o in scored])
    steps = [errors[ok[:, k], k] for k in range(errors.shape[1])]
    radii = np.stack([np.stack([conformal_radius(step, level) for step in steps])
                      for level in levels])
    return BoundCalibration(tuple(levels), radii, ok.sum(axis=0))
