"""Per body, horizon step and joint, the network's prediction weighed against standing
still, online.

The network was trained on mocap people through simulated trackers; the person and the
sensor in front of the robot are new. Nothing tells in advance whether the network's
future beats simply holding the newest pose (zero velocity) for *this* person: someone
who barely moves under a tracker's filtered, correlated noise is best predicted by
standing still, a walker by the network. But 400 ms after each tick the core knows how
wrong each guess was. :class:`BodyBlend` keeps, per body, horizon step and joint, an
exponentially weighted average forecaster over the two experts (Cesa-Bianchi & Lugosi,
*Prediction, Learning, and Games*, ch. 2): each expert's losses (the distance between
its guess of the joint and where the joint was seen at that instant, normalised by
their running scale) are summed with a time half-life, and the published joint is the
convex combination ``w * network + (1 - w) * zero velocity`` with
``w = sigmoid(prior + rate * (S_zero - S_network))``. Per joint, because the network's
worth differs across one body: a tracker that loses the legs (they jump, or hold a
guessed pose) makes the network extrapolate noise there while it still predicts the
arms well; on the real Kinect v2 / Azure Kinect recordings one weight per step left
the blend 4 % worse than standing still where the legs were lost, one per joint 1 %
better (docs/runs/blend_per_joint.txt). As the loss is convex in the guess,
the blend never does worse than the same mixture of the two experts' losses, and the
forecaster's regret against the better expert over a stretch of ``n`` scored ticks is
``O(sqrt(n))`` (``ln 2 / rate + rate * n / 8`` for losses in [0, 1], undiscounted), so
on a person for whom standing still is better the output converges to it, and back.

The losses are scored against the body's later tracker frames by its
:class:`~ngc_ros.core.pending_futures.PendingFutures` (the truths the published bounds
are scored on too), which the core keeps per filling of
the body's buffer with this forecaster (:mod:`ngc_ros.core.body_forecast`), so the state
is bounded and dropped with the body's buffer, and the node, offline replay and batched
replay compute the same weights bit for bit.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class BlendSettings:
    """How fast the blend learns and forgets."""

    half_life_s: float = 1.0
    """Time for a scored loss to count half: how fast a change of person, motion or
    sensor is followed."""
    rate: float = 2.0
    """Learning rate on the normalised loss sums."""
    prior: float = 3.0
    """Log-odds for the network before any evidence (3: weight 0.95)."""

    def __post_init__(self) -> None:
        if not (np.isfinite(self.half_life_s) and self.half_life_s > 0
                and np.isfinite(self.rate) and self.rate > 0 and np.isfinite(self.prior)):
            raise ValueError(f'need a positive finite half-life and rate and a finite prior, '
                             f'got {self}')


class BodyBlend:
    """One body's forecaster: per tick :meth:`decay_to` its stamp, :meth:`learn` each
    newly scored prediction, then :meth:`mix` the tick's network future."""

    def __init__(self, horizon: int, settings: BlendSettings = BlendSettings()):
        """The joint count is taken from the first future or loss (a body's layout)."""
        self.horizon, self.settings = horizon, settings
        self._network = np.zeros((horizon, 1))   # (H, N) discounted normalised loss sums
        self._zero = np.zeros((horizon, 1))
        self._scale = np.zeros((horizon, 1))     # running mean loss, the normaliser
        self._updated_ns: int | None = None

    def _joints(self, joints: int) -> None:
        """Give the sums one column per joint (at the body's first future or loss)."""
        if self._network.shape[1] != joints:
            self._network = np.broadcast_to(self._network, (self.horizon, joints)).copy()
            self._zero = np.broadcast_to(self._zero, (self.horizon, joints)).copy()
            self._scale = np.broadcast_to(self._scale, (self.horizon, joints)).copy()

    def weights(self) -> np.ndarray:
        """(H, N) the network's current weight per horizon step and joint ((H, 1) before
        the body's first future)."""
        logit = self.settings.prior + self.settings.rate * (self._zero - self._network)
        return np.exp(-np.logaddexp(0.0, -logit))       # the logistic function, overflow-free

    def decay_to(self, stamp_ns: int) -> None:
        """Fade the loss sums by the half-life over the time since the previous tick."""
        if self._updated_ns is not None:
            elapsed = max(stamp_ns - self._updated_ns, 0) * 1e-9
            decay = 0.5 ** (elapsed / self.settings.half_life_s)
            self._network *= decay
            self._zero *= decay
        self._updated_ns = stamp_ns

    def learn(self, steps: np.ndarray, truth: np.ndarray, network: np.ndarray,
              held: np.ndarray) -> None:
        """Add the losses of the steps one tick reached of earlier predictions (in
        publication order): per scored step ``steps`` (M,) its prediction's ``network``
        guess (M, N, 3) and ``held`` pose (M, N, 3) against the ``truth`` (M, N, 3) seen.
        One update per scored step in that order: the losses are computed at once, and a
        step that several predictions reach at one tick (after lost frames) is updated
        once per prediction, oldest first, so the sums are those of one call per step."""
        network_loss = np.linalg.norm(network - truth, axis=-1)             # (M, N)
        zero_loss = np.linalg.norm(held - truth, axis=-1)
        self._joints(network_loss.shape[1])
        if np.bincount(steps).max(initial=0) <= 1:       # the usual tick: distinct steps
            self._add(steps, network_loss, zero_loss)
            return
        rank = _occurrence(steps)
        for r in range(int(rank.max()) + 1):
            row = rank == r
            self._add(steps[row], network_loss[row], zero_loss[row])

    def _add(self, steps: np.ndarray, network_loss: np.ndarray, zero_loss: np.ndarray
             ) -> None:
        """Update distinct ``steps``: their loss scales, then the normalised loss sums."""
        scale = self._scale[steps]
        scale = np.where(scale > 0, 0.9 * scale + 0.1 * (network_loss + zero_loss) / 2,
                         (network_loss + zero_loss) / 2)
        self._scale[steps] = scale
        normaliser = np.maximum(scale, 1e-6)
        self._network[steps] += network_loss / normaliser
        self._zero[steps] += zero_loss / normaliser

    def mix(self, network: np.ndarray, held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(blended future (H, N, 3), weights (H, N)): ``w * network + (1 - w) * held``."""
        self._joints(network.shape[1])
        weight = self.weights()
        return weight[:, :, None] * network + (1.0 - weight[:, :, None]) * held, weight


def _occurrence(steps: np.ndarray) -> np.ndarray:
    """(M,) how many times each entry of ``steps`` occurred before it (0 for the first)."""
    seen: dict[int, int] = {}
    rank = np.empty(len(steps), dtype=np.int64)
    for i, step in enumerate(steps.tolist()):
        rank[i] = seen.get(step, 0)
        seen[step] = rank[i] + 1
    return rank
