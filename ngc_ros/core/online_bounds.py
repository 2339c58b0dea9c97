"""Per body, horizon step and joint, the radius that holds the true joint with a stated
coverage: calibrated offline, kept online.

A bound ``r[k, j]`` says: joint ``j``, ``(k + 1) dt`` after the tick's stamp, lies within
``r`` metres of the published prediction with probability ``coverage``. The true joint is
where the tracker reports it at that instant (the one truth the node, offline replay and
a consumer can measure; the tracker's own noise counts as error).

**Scaled by the motion** (locally weighted conformal prediction; Lei et al. 2018,
"Distribution-free predictive inference for regression", section 5.2). A joint held
still is missed by little more than the tracker's noise and the start of a movement; a
joint in motion by more. So each radius is a multiplier times a scale known when the
prediction is published, :func:`motion_scale`,

    s[k, j] = a_k + b_k * v_j,

``v_j`` the joint's speed (m/s) over the last step of the observed (resampled) window,
``(a_k, b_k)`` per horizon step the checkpoint's ``bound_spread``: a least-squares line
of the held-out errors on that speed (:mod:`ngc_ros.evaluation.bound_calibration`). The
conformal score of a prediction is its error over that scale; the multipliers, not the
radii, are calibrated and tracked, so a hand that starts to wave gets a wider bound at
once instead of after a burst of misses. A checkpoint without ``bound_spread`` stores
radii in metres: its scale is 1 (the bounds of the first calibrated checkpoints).

**Offline**, the checkpoint carries split-conformal multipliers of held-out scores at a
few coverage levels (``CheckpointMeta.bound_levels`` / ``bound_radii``, calibrated by
:mod:`ngc_ros.evaluation.bound_calibration`); :func:`offline_radii` reads them at the
node's coverage (linearly between the two nearest levels). On people, trackers and noise
exchangeable with the held-out ones they cover with at least that probability.

**Online**, each body's multipliers start there and follow the quantile tracker of
Angelopoulos, Candès & Tibshirani (2023, "Conformal PID control for time series
prediction", the P part; adaptive conformal inference, Gibbs & Candès 2021) on the log
multiplier, in two factors, ``log q[k, j] = log g[k] + log h[k, j]``: when step ``k`` of
an earlier prediction is scored (its instant reached, see
:mod:`ngc_ros.core.pending_futures`),

    log h[k, j] <- log h[k, j] + rate_k * (miss_j - (1 - coverage))
    log g[k]    <- log g[k] + pooled_k * (mean_j miss_j - (1 - coverage)),  |log g| <= G

with ``miss_j`` = 1 when joint ``j`` lay farther from that prediction than the radius
``q s`` published with it; after a tick's updates no ``log h`` stays below ``log
MIN_RADIUS_M`` and ``log g`` is clipped to ``[-G, G]`` (:data:`POOLED_BOUND`, a factor
of 2). The joint's own factor ``h`` keeps each joint's coverage; the step's shared factor
``g`` learns from the misses of all joints at once (25 times the evidence per scored
prediction), so it follows a noisier sensor or another person quickly, while a
burst of misses on one hand (all of its predictions in flight miss before the first
raise is felt) moves it little. With one per-joint factor at 0.3 the 6-s held-out
segments and the short real recordings were over-covered after such bursts (a
multiplier comes down nine times slower than it goes up); with ``h`` at 0.1 and ``g`` at
0.3 more segments stay within 0.03 of the target and the mean radius is smaller
(docs/bounds.md, ``docs/runs/bound_pooling_study.py``). The log scale lets one rate
serve steps whose radii differ tenfold and follows a change of scale in proportion.
Step ``k`` (counted from 1) takes ``rate_k = rate / sqrt(k)`` and ``pooled_k = pooled
/ sqrt(k)``: its errors are seen ``k`` frame periods late, so more of its predictions
are in flight when one misses, and a rate that suits the first step (quick to follow a
new person) overshoots at the last.

**Guarantee** (no assumption on the errors: any person, sensor, noise or motion, chosen
adversarially or not). For one body, step ``k`` and joint ``j``, let ``e_t`` be the score
(error over its scale; the error itself for scale 1) of the ``t``-th scored prediction,
``r_t = h_t g_t`` the multiplier published with it, ``alpha = 1 - coverage``, ``eta =
rate_k`` > 0, and ``d`` the most predictions published but not yet scored at once (at
most :data:`~ngc_ros.core.pending_futures.MAX_PENDING`; the input rate times ``k dt``,
plus one: 13 at 30 Hz for 400 ms). ``log h`` moves only with the joint's own misses, by
at most ``eta`` per update (the floor only raises it), so ``eta * sum_t (miss_t - alpha)
<= log h_(T+1) - log h_1``. A radius that misses was below ``max e`` when published, so
then ``log h < log max e - log g <= log max e + G``; between a prediction's publication
and its own update at most ``d`` updates move ``log h``, so ``log h`` never exceeds
``max(log h_1, log max e + G) + (d + 1) eta``. With ``h_1 = r_1`` (``g`` starts at 1),
after ``T`` scored predictions

    (1/T) sum_t miss_t  <=  alpha + (max(0, log(max e / r_1) + G) + (d + 1) eta) / (eta T),

the miss rate never exceeds ``1 - coverage`` by more than ``O(1 / (eta T))``, whatever
the other joints do to ``g``. Where every error is at least ``b >= MIN_RADIUS_M * exp(G +
(d + 1) eta)`` the floor never binds and the same argument bounds it from below (a radius
that covers was above ``b`` when published): ``|miss rate - alpha| <= (log(B / b) + G +
(d + 1) eta) / (eta T)`` for errors in ``[b, B]`` and ``r_1`` between them. The average
over joints (what ``/diagnostics`` reports per step) obeys the same bounds. ``rate`` 0
with ``pooled`` 0 keeps the offline radii (their split-conformal coverage, no online
guarantee); ``rate`` 0 alone keeps only the shared factor, which ``G`` bounds (no
per-joint guarantee).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: No multiplier stays below this (for scale 1 a radius in m: far below any tracker's
#: noise; scaled, a thousandth of the scale), and it keeps the log multiplier finite
#: when a stream is predicted perfectly.
MIN_RADIUS_M = 0.001
_LOG_MIN_RADIUS = float(np.log(MIN_RADIUS_M))
#: ``G``: the shared factor of a step scales its radii by at most this log, up or down
#: (a factor of 2: enough for a sensor of twice the noise, docs/bounds.md).
POOLED_BOUND = float(np.log(2.0))


@dataclass(frozen=True)
class BoundSettings:
    """The coverage the radii are kept at and how fast they adapt."""

    coverage: float = 0.9
    """Probability that the true joint lies within the radius."""
    rate: float = 0.1
    """Step of a joint's log factor per scored prediction at the first horizon step; step k
    (from 1) takes ``rate / sqrt(k)`` (0: fixed)."""
    pooled_rate: float = 0.3
    """Step of a horizon step's shared log factor per scored prediction, times the share of
    joints that missed minus ``1 - coverage``; step k takes ``pooled_rate / sqrt(k)`` (0:
    none; both 0: the offline multipliers, fixed)."""
    spread: tuple[tuple[float, float], ...] = ()
    """Per horizon step ``(a_k, b_k)`` of the motion scale, the checkpoint's
    ``bound_spread`` (empty: scale 1, the multipliers are radii in metres)."""

    def __post_init__(self) -> None:
        if not (0.0 < self.coverage < 1.0 and all(np.isfinite(r) and r >= 0 for r in (
                self.rate, self.pooled_rate))):
            raise ValueError(f'need a coverage in (0, 1) and finite rates >= 0, got {self}')
        if not all(len(pair) == 2 and np.isfinite(pair).all() and pair[0] > 0
                   and pair[1] >= 0 for pair in self.spread):
            raise ValueError(f'each spread pair needs a > 0 and b >= 0, got {self.spread}')


def joint_speeds(window: np.ndarray, dt_s: float) -> np.ndarray:
    """(N,) each joint's speed (m/s) between the last two frames of ``window (tau, N, 3)``,
    frames ``dt_s`` apart."""
    return np.linalg.norm(window[-1] - window[-2], axis=-1) / dt_s


def motion_scale(window: np.ndarray, dt_s: float, horizon: int,
                 spread: tuple[tuple[float, float], ...]) -> np.ndarray:
    """(H, N) the scale ``a_k + b_k v_j`` of each step's bound (module doc) for the observed
    ``window (tau, N, 3)`` at the model's ``dt_s``; all ones without a ``spread`` (radii
    in metres)."""
    if not spread:
        return np.ones((horizon, window.shape[1]))
    return spread_scale(joint_speeds(window, dt_s), spread)


def spread_scale(speeds: np.ndarray, spread: tuple[tuple[float, float], ...]) -> np.ndarray:
    """(..., H, N) the scale ``a_k + b_k v`` for joint ``speeds (..., N)`` (m/s)."""
    line = np.asarray(spread, dtype=np.float64)
    return line[:, :1] + line[:, 1:] * np.asarray(speeds)[..., None, :]


def offline_radii(levels: tuple[float, ...], radii: tuple, coverage: float
                  ) -> np.ndarray | None:
    """(H, N) calibrated multipliers at ``coverage``: the checkpoint's ``radii`` (L, H, N)
    at its increasing ``levels``, linear between the two that enclose it; None without
    levels.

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
    """One body's multipliers (H, N), the product of a per-joint and a per-step factor:
    :meth:`radii` to publish, :meth:`learn` per scored step."""

    def __init__(self, initial: np.ndarray, settings: BoundSettings = BoundSettings()) -> None:
        self.settings = settings
        #: (H, N) ``log h``, each joint's factor, from the offline multipliers.
        self._log_joint = np.log(np.maximum(np.asarray(initial, dtype=np.float64),
                                            MIN_RADIUS_M))
        #: (H,) ``log g``, each step's shared factor.
        self._log_shared = np.zeros(len(self._log_joint))
        sqrt_k = np.sqrt(np.arange(1, len(self._log_joint) + 1))
        #: (H, 1) and (H,) each step's rates.
        self._rates = settings.rate / sqrt_k[:, None]
        self._pooled_rates = settings.pooled_rate / sqrt_k

    def radii(self, scale: np.ndarray | None = None) -> np.ndarray:
        """(H, N) the radii to publish with this tick's prediction (a new array): the
        multipliers times the tick's ``scale`` (:func:`motion_scale`; None: 1)."""
        multipliers = np.exp(self._log_joint + self._log_shared[:, None])
        return multipliers if scale is None else multipliers * scale

    def learn(self, steps: np.ndarray, truth: np.ndarray, future: np.ndarray,
              radii: np.ndarray) -> np.ndarray:
        """Score the steps one tick reached of earlier predictions (in publication order):
        per scored step ``steps`` (M,) its published ``future`` (M, N, 3) and ``radii``
        (M, N) against the ``truth`` (M, N, 3) seen; update both factors by the tracker,
        one update per scored step, and return the misses (M, N)."""
        miss = np.linalg.norm(future - truth, axis=-1) > radii
        alpha = 1.0 - self.settings.coverage
        np.add.at(self._log_joint, steps, self._rates[steps] * (miss - alpha))
        np.maximum(self._log_joint, _LOG_MIN_RADIUS, out=self._log_joint)
        np.add.at(self._log_shared, steps,
                  self._pooled_rates[steps] * (miss.mean(axis=1) - alpha))
        np.clip(self._log_shared, -POOLED_BOUND, POOLED_BOUND, out=self._log_shared)
        return miss
