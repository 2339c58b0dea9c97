"""How often the joints lay within their published bounds on streamed recordings.

Each tick's prediction is scored against the recording's own later frames
(:mod:`ngc_ros.evaluation.stream_scoring`: what a user replaying the bag measures). A
joint at step ``k`` is *covered* when it lay at most the radius away from the published
prediction: the checkpoint's multiplier times the tick's motion scale (``offline``: what
the node publishes with ``bound_adaptation_rate`` 0) or the radius published with the
tick (``online``: as the core kept it, :mod:`ngc_ros.core.online_bounds`). The ticks of a
recording's first :data:`WARMUP_S` seconds are the online radii's warm-up: the table
leaves them out (``after_warmup``); ``whole`` counts every tick. A bound that is always
huge covers trivially, so the mean radius goes with each coverage. The joints moving
faster than :data:`MOVING_M_S` at the tick are counted apart as well (``moving_*``): a
bound that covers still legs and misses a waving hand can hold its coverage on average
and fail exactly where a controller needs it.
"""
from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ngc_ros.core.online_bounds import joint_speeds, spread_scale
from ngc_ros.core.predictor_core import Prediction

#: Seconds of each recording before its coverage is counted (the online warm-up). With
#: radii scaled by the motion the offline multipliers fit a new stream from its start,
#: and on held-out S11 segments of 6 s a 1-s warm-up kept more of them within 0.03 of
#: the coverage than a 2-s one (docs/bounds.md).
WARMUP_S = 1.0
#: A joint faster than this (m/s) at the tick counts as moving: an arm in a gesture
#: (on the real Kinect v2 gesture recordings the median joint moves at 0.05 m/s, 80 %
#: of them under 0.3 m/s: tracker jitter and the arm at rest).
MOVING_M_S = 0.5


@dataclass(frozen=True)
class CoverageCounts:
    """Per horizon step (H,): joints scored, covered by either radius, their radii summed;
    and of the moving ones, the scored, covered online and their online radii summed."""

    scored: np.ndarray
    offline_hits: np.ndarray
    online_hits: np.ndarray
    offline_radius_m: np.ndarray
    online_radius_m: np.ndarray
    moving_scored: np.ndarray
    moving_online_hits: np.ndarray
    moving_online_radius_m: np.ndarray

    @classmethod
    def zeros(cls, horizon: int) -> CoverageCounts:
        """Nothing counted yet."""
        return cls(*(np.zeros(horizon) for _ in dataclasses.fields(cls)))

    def __add__(self, other: CoverageCounts) -> CoverageCounts:
        return CoverageCounts(*(getattr(self, f.name) + getattr(other, f.name)
                                for f in dataclasses.fields(self)))

    def share(self, name: str) -> np.ndarray:
        """(H,) ``name`` (a field) per scored joint (per moving one for ``moving_*``): a
        coverage or a mean radius (NaN where nothing was scored)."""
        scored = self.moving_scored if name.startswith('moving_') else self.scored
        with np.errstate(invalid='ignore', divide='ignore'):
            return np.where(scored > 0, getattr(self, name) / scored, np.nan)

    def record(self) -> dict[str, Any]:
        """JSON-ready form: coverages and mean radii (m) per step."""
        return {'scored': self.scored.astype(int).tolist(),
                **{f'{name}_coverage': self.share(f'{name}_hits').tolist()
                   for name in ('offline', 'online')},
                **{f'{name}_mean_radius_m': self.share(f'{name}_radius_m').tolist()
                   for name in ('offline', 'online')},
                'moving_scored': self.moving_scored.astype(int).tolist(),
                'moving_online_coverage': self.share('moving_online_hits').tolist(),
                'moving_online_mean_radius_m': self.share('moving_online_radius_m').tolist()}


@dataclass(frozen=True)
class BoundCoverage:
    """One recording's (or several pooled) coverage against its target."""

    target: float
    warmup_s: float
    after_warmup: CoverageCounts
    whole: CoverageCounts

    @staticmethod
    def pooled(parts: Sequence[BoundCoverage]) -> BoundCoverage:
        """The counts of ``parts`` (same target and warm-up) summed."""
        first = parts[0]
        return BoundCoverage(first.target, first.warmup_s,
                             sum((p.after_warmup for p in parts[1:]), first.after_warmup),
                             sum((p.whole for p in parts[1:]), first.whole))

    def record(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {'target': self.target, 'warmup_s': self.warmup_s,
                'after_warmup': self.after_warmup.record(), 'whole': self.whole.record()}


class BoundTally:
    """Counts the coverage of one streamed recording's predictions, tick by tick."""

    def __init__(self, offline: np.ndarray, target: float, warmup_s: float = WARMUP_S,
                 spread: tuple[tuple[float, float], ...] = ()) -> None:
        """``offline``: the checkpoint's multipliers (H, N) at ``target`` coverage, of the
        motion scale with the checkpoint's ``spread`` (empty: radii in metres)."""
        self._offline, self._target, self._warmup_s = offline, target, warmup_s
        self._spread = spread
        self._after = CoverageCounts.zeros(len(offline))
        self._whole = CoverageCounts.zeros(len(offline))

    def add(self, prediction: Prediction, target: np.ndarray, ok: np.ndarray,
            elapsed_s: float) -> None:
        """Count one tick's prediction, ``elapsed_s`` into the recording, against where the
        joints were (``target`` (H, N, 3), scoreable steps ``ok`` (H,))."""
        error = np.linalg.norm(prediction.future - target, axis=-1)
        joints = ok[:, None] * np.ones_like(error)
        online = prediction.bounds
        speeds = joint_speeds(prediction.observed, prediction.dt_s)
        offline = (self._offline * spread_scale(speeds, self._spread) if self._spread
                   else self._offline)
        moving = joints * (speeds > MOVING_M_S)[None, :]
        counts = CoverageCounts(joints.sum(axis=1),
                                (joints * (error <= offline)).sum(axis=1),
                                (joints * (error <= online)).sum(axis=1),
                                (joints * offline).sum(axis=1),
                                (joints * online).sum(axis=1),
                                moving.sum(axis=1), (moving * (error <= online)).sum(axis=1),
                                (moving * online).sum(axis=1))
        self._whole = self._whole + counts
        if elapsed_s >= self._warmup_s:
            self._after = self._after + counts

    def coverage(self) -> BoundCoverage:
        """What was counted."""
        return BoundCoverage(self._target, self._warmup_s, self._after, self._whole)


#: (data set name, its recordings' coverage): a row group of the table and a plot line.
CoverageRows = Sequence[tuple[str, Sequence[BoundCoverage]]]


def format_coverage(rows: CoverageRows, period_s: float,
                    horizons_ms: tuple[int, ...] = (40, 80, 160, 280, 400)) -> str:
    """Markdown: per data set (its recordings pooled) and radius kind, the coverage and
    mean radius (mm) at ``horizons_ms``, and the range of the online coverage over its
    recordings at any of those horizons."""
    steps = [int(round(ms / 1000 / period_s)) - 1 for ms in horizons_ms]
    lines = ['| data | recordings | radii | ' + ' | '.join(f'{m} ms' for m in horizons_ms)
             + ' | online, per recording (min-max) |',
             '|---|---:|---|' + '---:|' * len(horizons_ms) + '---:|']
    for name, parts in rows:
        pooled = BoundCoverage.pooled(parts).after_warmup
        each = np.array([p.after_warmup.share('online_hits')[steps] for p in parts])
        spread = (f'{np.nanmin(each):.3f}-{np.nanmax(each):.3f}'
                  if np.isfinite(each).any() else 'n/a')
        for kind in ('offline', 'online', 'moving_online'):
            hits, radius = pooled.share(f'{kind}_hits'), pooled.share(f'{kind}_radius_m')
            cells = ' | '.join(f'{hits[k]:.3f} ({1000 * radius[k]:.0f})' for k in steps)
            label = (f'online, joints > {MOVING_M_S:g} m/s' if kind == 'moving_online'
                     else kind)
            lines.append(f'| {name} | {len(parts)} | {label} | {cells} | '
                         f'{spread if kind == "online" else ""} |')
    target, warmup = rows[0][1][0].target, rows[0][1][0].warmup_s
    return (f'coverage of the {target:g} bounds after {warmup:g} s of each recording '
            f'(mean radius, mm):\n\n' + '\n'.join(lines) + '\n')


def plot_coverage(rows: CoverageRows, period_s: float, path: Path) -> None:
    """PNG: per data set the pooled coverage against the horizon, offline (dashed) and
    online (solid), with the target."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    figure, axes = plt.subplots(figsize=(7, 4.5))
    for index, (name, parts) in enumerate(rows):
        pooled = BoundCoverage.pooled(parts).after_warmup
        ms = 1000 * period_s * np.arange(1, len(pooled.scored) + 1)
        colour = f'C{index}'
        axes.plot(ms, pooled.share('offline_hits'), '--', color=colour, alpha=0.7)
        axes.plot(ms, pooled.share('online_hits'), '-o', color=colour, markersize=3,
                  label=name)
    target = rows[0][1][0].target
    axes.axhspan(target - 0.03, target + 0.03, color='0.9', zorder=0)
    axes.axhline(target, color='k', linewidth=0.8)
    axes.set_xlabel('horizon (ms)')
    axes.set_ylabel('coverage')
    axes.set_title(f'bound coverage (target {target:g}): online solid, offline radii dashed')
    axes.legend(fontsize=7, loc='lower left')
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    plt.close(figure)
