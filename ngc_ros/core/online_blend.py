"""Per body, horizon step and joint, how far to follow the network's predicted motion
rather than stand still, learnt online.

The network was trained on mocap people through simulated trackers; the person and the
sensor in front of the robot are new. Nothing tells in advance how much of the network's
predicted motion to trust for *this* person: someone who barely moves under a tracker's
filtered, correlated noise is best predicted by standing still (holding the newest pose:
zero velocity), a walker by the network, and a person between the two by part of the
network's motion. But 400 ms after each tick the core knows where each joint went.
:class:`BodyBlend` publishes, per body, horizon step ``k`` and joint ``j``,
``held + a * (network - held)`` with the factor ``a`` that would have fitted this body's
scored predictions best in the squared error, fading with a half-life: with
``d = network - held`` and ``t = truth - held`` (the network's and the true displacement),

    a = clip((A + m * p * S) / (B + m * S), 0, 1),  A = sum w <d, t>,  B = sum w |d|^2,

the weights ``w`` halving every ``half_life_s``; ``S`` is the running mean of ``|d|^2``
and ``m * S`` a prior worth ``prior_windows`` scored predictions of factor ``p``: the
``prior`` factor pulled halfway (``pool``) toward the step's factor over all joints, so a
joint with little evidence follows its body. Without the clip and the prior, ``A / B``
is the least-squares factor, whose squared error is never above zero velocity's
(``|t|^2 - <d, t>^2 / |d|^2``) and never above the network's: a network that moves the
right way but overshoots (as on a periodic gesture) gives ``0 < a < 1``, better than
either alone, where a forecaster choosing between the two experts can only follow the
better one. Per joint, because the network's worth differs across one body: a tracker
that loses the legs makes the network extrapolate noise there while it still predicts
the arms well. On the real Kinect v2 / Azure Kinect recordings and 24 held-out S11
streams replayed offline (``docs/runs/blend_least_squares.txt``) this factor was within
1 % of the two-expert forecaster it replaced where that one was close to standing still
(Ges02 0.983 → 0.967, Ges06 1.016 → 1.010, KinectReader 0.991 → 0.991 of zero
velocity's error at its worst horizon) and 1.3 % better on the held-out S11 streams.

The losses are scored against the body's later tracker frames by its
:class:`~ngc_ros.core.pending_futures.PendingFutures` (the truths the published bounds
are scored on too), which the core keeps per filling of the body's buffer with this
state (:mod:`ngc_ros.core.body_forecast`), so the state is bounded and dropped with the
body's buffer, and the node, offline replay and batched replay compute the same factors
bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlendSettings:
    """How fast the factor learns and forgets, and where it starts."""

    half_life_s: float = 1.0
    """Time for a scored prediction to count half: how fast a change of person, motion or
    sensor is followed."""
    prior: float = 0.9
    """The factor before any evidence (a joint of a new body follows 90 % of the network's
    predicted motion)."""
    prior_windows: float = 3.0
    """How many scored predictions the prior is worth."""
    pool: float = 0.5
    """How far a joint's prior is pulled from ``prior`` toward its step's factor over all
    joints (0: not at all, 1: entirely)."""

    def __post_init__(self) -> None:
        finite = np.isfinite([self.half_life_s, self.prior, self.prior_windows, self.pool])
        if not (finite.all() and self.half_life_s > 0 and 0 <= self.prior <= 1
                and self.prior_windows > 0 and 0 <= self.pool <= 1):
            raise ValueError(f'need a positive finite half-life and prior_windows, and a '
                             f'prior and pool in [0, 1], got {self}')


class BodyBlend:
    """One body's factors: per tick :meth:`decay_to` its stamp, :meth:`learn` the newly
    scored steps, then :meth:`mix` the tick's network future."""

    def __init__(self, horizon: int, settings: BlendSettings = BlendSettings()):
        """The joint count is taken from the first future or loss (a body's layout)."""
        self.horizon, self.settings = horizon, settings
        self._agreement = np.zeros((horizon, 1))   # (H, N) A: discounted sum of <d, t>
        self._spread = np.zeros((horizon, 1))      # (H, N) B: discounted sum of |d|^2
        self._scale = np.zeros((horizon, 1))       # (H, N) S: running mean of |d|^2
        self._updated_ns: int | None = None

    def _joints(self, joints: int) -> None:
        """Give the sums one column per joint (at the body's first future or loss)."""
        if self._agreement.shape[1] != joints:
            self._agreement = np.broadcast_to(self._agreement, (self.horizon, joints)).copy()
            self._spread = np.broadcast_to(self._spread, (self.horizon, joints)).copy()
            self._scale = np.broadcast_to(self._scale, (self.horizon, joints)).copy()

    def weights(self) -> np.ndarray:
        """(H, N) the factor on the network's motion per horizon step and joint ((H, 1)
        before the body's first future): ``settings.prior`` before any evidence."""
        s = self.settings
        prior_mass = s.prior_windows * self._scale
        step_mass = prior_mass.sum(axis=1, keepdims=True)
        step = np.divide(self._agreement.sum(axis=1, keepdims=True) + s.prior * step_mass,
                         self._spread.sum(axis=1, keepdims=True) + step_mass,
                         out=np.full_like(step_mass, s.prior), where=step_mass > 0)
        prior = s.pool * np.clip(step, 0.0, 1.0) + (1.0 - s.pool) * s.prior
        factor = np.divide(self._agreement + prior * prior_mass, self._spread + prior_mass,
                           out=np.broadcast_to(prior, prior_mass.shape).copy(),
                           where=prior_mass > 0)
        return np.clip(factor, 0.0, 1.0)

    def decay_to(self, stamp_ns: int) -> None:
        """Fade the sums by the half-life over the time since the previous tick."""
        if self._updated_ns is not None:
            elapsed = max(stamp_ns - self._updated_ns, 0) * 1e-9
            decay = 0.5 ** (elapsed / self.settings.half_life_s)
            self._agreement *= decay
            self._spread *= decay
        self._updated_ns = stamp_ns

    def learn(self, steps: np.ndarray, truth: np.ndarray, network: np.ndarray,
              held: np.ndarray) -> None:
        """Add the steps one tick reached of earlier predictions (in publication order):
        per scored step ``steps`` (M,) its prediction's ``network`` guess (M, N, 3) and
        ``held`` pose (M, N, 3) against the ``truth`` (M, N, 3) seen. One update per
        scored step in that order: a step that several predictions reach at one tick
        (after lost frames) is updated once per prediction, oldest first, so the sums are
        those of one call per step (the scale is a running mean: the order matters)."""
        moved = network - held                                        # d (M, N, 3)
        agreement = np.einsum('mnc,mnc->mn', moved, truth - held)     # <d, t>
        spread = np.einsum('mnc,mnc->mn', moved, moved)               # |d|^2
        self._joints(spread.shape[1])
        if np.bincount(steps).max(initial=0) <= 1:       # the usual tick: distinct steps
            self._add(steps, agreement, spread)
            return
        rank = _occurrence(steps)
        for r in range(int(rank.max()) + 1):
            row = rank == r
            self._add(steps[row], agreement[row], spread[row])

    def _add(self, steps: np.ndarray, agreement: np.ndarray, spread: np.ndarray) -> None:
        """Update distinct ``steps``: their running scale, then the discounted sums."""
        scale = self._scale[steps]
        self._scale[steps] = np.where(scale > 0, 0.95 * scale + 0.05 * spread, spread)
        self._agreement[steps] += agreement
        self._spread[steps] += spread

    def mix(self, network: np.ndarray, held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(published future (H, N, 3), factors (H, N)): ``held + a * (network - held)``."""
        self._joints(network.shape[1])
        factor = self.weights()
        return held + factor[:, :, None] * (network - held), factor


def _occurrence(steps: np.ndarray) -> np.ndarray:
    """(M,) how many times each entry of ``steps`` occurred before it (0 for the first)."""
    seen: dict[int, int] = {}
    rank = np.empty(len(steps), dtype=np.int64)
    for i, step in enumerate(steps.tolist()):
        rank[i] = seen.get(step, 0)
        seen[step] = rank[i] + 1
    return rank
