"""Per body, horizon step and joint, the radius that holds the true joint with a stated
coverage: calibrated offline, kept online.

A bound ``r[k, j]`` says: joint ``j``, ``(k + 1) dt`` after the tick's stamp, lies within
``r`` metres of the published prediction with probability ``coverage``. The true joint is
where the tracker reports it at that instant (the one truth the node, offline replay and
a consumer can measure; the tracker's own noise counts as error).

**Offline**, the checkpoint carries split-conformal radii of held-out errors at a few
coverage levels (``CheckpointMeta.bound_levels`` / ``bound_radii``, calibrated by
:mod:`ngc_ros.evaluation.bound_calibration`); :func:`offline_radii` reads them at the
node's coverage (linearly between the two nearest levels). On people, trackers and noise
exchangeable with the held-out ones they cover with at least that probability.

**Online**, each body's radii start there and follow the quantile tracker of
Angelopoulos, Candès & Tibshirani (2023, "Conformal PID control for time series
prediction", the P part; adaptive conformal inference, Gibbs & Candès 2021) on the log
radius: when step ``k`` of an earlier prediction is scored (its instant reached, see
:mod:`ngc_ros.core.pending_futures`),

    log r[k, j] <- log r[k, j] + rate_k * (miss - (1 - coverage))

with ``miss`` = 1 when joint ``j`` lay farther from that prediction than the radius
published with it; after a tick's updates no log radius stays below ``log
MIN_RADIUS_M``. The log scale lets one rate serve steps whose radii differ tenfold and
follows a change of scale (a noisier sensor, a faster person) in proportion. Step ``k``
(counted from 1) takes ``rate_k = rate / sqrt(k)``: its errors are seen ``k`` frame
periods late, so more of its predictions are in flight when one misses, and a rate that
suits the first step (quick to follow a new person) overshoots at the last. On held-out
streams (S11, the CMU validation files; docs/bounds.md) one rate of 0.3 for every step
kept the coverage but more than doubled the mean radius at 400 ms, one of 0.1 was slow
to shrink at 40 ms, and 0.3 / sqrt(k) kept 0.90 at every step.

**Guarantee** (no assumption on the errors: any person, sensor, noise or motion, chosen
adversarially or not). For one body, step ``k`` and joint ``j``, let ``e_t`` be the error
of the ``t``-th scored prediction, ``r_t`` the radius published with it, ``alpha = 1 -
coverage``, ``eta = rate_k``, and ``d`` the most predictions published but not yet scored
at once (at most :data:`~ngc_ros.core.pending_futures.MAX_PENDING`; the input rate times
``k dt``, plus one: 13 at 30 Hz for 400 ms). Between a prediction's publication and its
own update at most ``d`` updates move ``log r`` by at most ``eta`` each, so a radius
that misses was below ``max e`` when published and ``log r`` never exceeds
``max(log r_1, log max e) + (d + 1) eta``; the updates telescope to
``eta * sum_t (miss_t - alpha) <= log r_(T+1) - log r_1``, hence after ``T`` scored
predictions

    (1/T) sum_t miss_t  <=  alpha + (max(0, log(max e / r_1)) + (d + 1) eta) / (eta T),

the miss rate never exceeds ``1 - coverage`` by more than ``O(1 / (eta T))``. Where
every error is at least ``b >= MIN_RADIUS_M * exp((d + 1) eta)`` the floor never binds
and the same argument bounds it from below: ``|miss rate - alpha| <= (log(B / b) + (d +
1) eta) / (eta T)`` for errors in ``[b, B]`` and ``r_1`` between them. The average over
joints (what ``/diagnostics`` reports per step) obeys the same bounds. ``rate`` 0 keeps
the offline radii (their split-conformal coverage, no online guarantee).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: No radius is published below this (m): far below any tracker's noise, and it keeps
#: the log radius finite when a stream is predicted perfectly.
MIN_RADIUS_M = 0.001
_LOG_MIN_RADIUS = float(np.log(MIN_RADIUS_M))


@dataclass(frozen=True)
class BoundSettings:
    """The coverage the radii are kept at and how fast they adapt."""

    coverage: float = 0.9
    """Probability that the true joint lies within the radius."""
    rate: float = 0.3
    """Step of the log radius per scored prediction at the first horizon step; step k
    (from 1) takes ``rate / sqrt(k)`` (0: the offline radii, fixed)."""

    def __post_init__(self) -> None:
        if not (0.0 < self.coverage < 1.0 and np.isfinite(self.rate) and self.rate >= 0):
            raise ValueError(f'need a coverage in (0, 1) and a finite rate >= 0, got {self}')


def offline_radii(levels: tuple[float, ...], radii: tuple, coverage: float
                  ) -> np.ndarray | None:
    """(H, N) calibrated radii at ``coverage``: the checkpoint's ``radii`` (L, H, N) at its
    increasing ``levels``, linear between the two that enclose it; None without levels.

    Raises ValueError for a coverage outside the calibrated levels (no quantile there).
    """
    if not levels:
        return None
    if not levels[0] <= coverage <= levels[-1]:
        raise ValueError(f'bound_coverage {coverage} lies outside the coverage levels the '
                         f'checkpoint is calibrated at ({levels[0]} .. {levels[-1]})')
    table = np.asarray(radii, dtype=np.float64)
    upper = min(int(np.searchsorted(levels, coverage, side='left')), len(levels) - 1)
    if levels[upper] == coverage:
        return np.array(table[upper])
    low, high = levels[upper - 1], levels[upper]
    weight = (coverage - low) / (high - low)
    return (1.0 - weight) * table[upper - 1] + weight * table[upper]


class BodyBounds:
    """One body's radii (H, N): :meth:`radii` to publish, :meth:`learn` per scored step."""

    def __init__(self, initial: np.ndarray, settings: BoundSettings = BoundSettings()) -> None:
        self.settings = settings
        self._log_radius = np.log(np.maximum(np.asarray(initial, dtype=np.float64),
                                             MIN_RADIUS_M))
        #: (H, 1) each step's rate.
        self._rates = settings.rate / np.sqrt(np.arange(1, len(self._log_radius) + 1))[:, None]

    def radii(self) -> np.ndarray:
        """(H, N) the radii to publish with this tick's prediction (a new array)."""
        return np.exp(self._log_radius)

    def learn(self, steps: np.ndarray, truth: np.ndarray, future: np.ndarray,
              radii: np.ndarray) -> np.ndarray:
        """Score the steps one tick reached of earlier predictions (in publication order):
        per scored step ``steps`` (M,) its published ``future`` (M, N, 3) and ``radii``
        (M, N) against the ``truth`` (M, N, 3) seen; update the radii by the tracker, one
        update per scored step in that order, and return the misses (M, N)."""
        miss = np.linalg.norm(future - truth, axis=-1) > radii
        alpha = 1.0 - self.settings.coverage
        np.add.at(self._log_radius, steps, self._rates[steps] * (miss - alpha))
        np.maximum(self._log_radius, _LOG_MIN_RADIUS, out=self._log_radius)
        return miss
