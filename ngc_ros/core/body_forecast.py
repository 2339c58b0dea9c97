"""What one body's earlier predictions teach the core once their future is seen.

Per tick, the body's :class:`~ngc_ros.core.pending_futures.PendingFutures` scores the
earlier predictions whose instants its buffered frames reach; each scored step feeds the
online blend (network against zero velocity, :mod:`ngc_ros.core.online_blend`) and the
bounds' quantile tracker (:mod:`ngc_ros.core.online_bounds`), either of which may be
off. Then the tick's network future is blended, the radii are read, and what was
published is kept for its own scoring later. The core keeps one :class:`BodyForecast`
per filling of a body's buffer (:class:`~ngc_ros.core.body_labels.FillingStates`), so a
reset, a forgotten or an evicted body starts afresh, and memory stays bounded.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ngc_ros.core.online_blend import BlendSettings, BodyBlend
from ngc_ros.core.online_bounds import BodyBounds, BoundSettings, motion_scale
from ngc_ros.core.pending_futures import PendingFutures


class _Published(NamedTuple):
    """What one tick published, kept until its future is seen (a field per array)."""

    network: np.ndarray         # (H, N, 3) the network's own future
    held: np.ndarray            # (N, 3) the newest observed pose (zero velocity's guess)
    future: np.ndarray          # (H, N, 3) the published future
    radii: np.ndarray | None    # (H, N) the published bounds


class Forecast(NamedTuple):
    """One tick's outputs, and how the bounds did on the steps scored at this tick."""

    future: np.ndarray                  # (H, N, 3) to publish
    blend_weights: np.ndarray | None    # (H, N) the network's weight (None: no blend)
    radii: np.ndarray | None            # (H, N) the bounds (None: no bounds)
    bound_scored: np.ndarray            # (H,) joints scored per step at this tick
    bound_missed: np.ndarray            # (H,) of those, outside their published radius


class BodyForecast:
    """One body's scoring of its earlier predictions, blend and bounds; ticks in order."""

    def __init__(self, horizon: int, dt_s: float, blend: BlendSettings | None,
                 bounds: tuple[np.ndarray, BoundSettings] | None) -> None:
        """``blend`` None: publish the network's future; ``bounds`` (the offline multipliers
        (H, N) and the tracker's settings) None: publish no bounds."""
        self.horizon, self.dt_s = horizon, dt_s
        self._pending: PendingFutures[_Published] = PendingFutures(horizon, dt_s)
        self.blend = None if blend is None else BodyBlend(horizon, blend)
        self.bounds = None if bounds is None else BodyBounds(*bounds)

    @property
    def pending(self) -> int:
        """Predictions still waiting for (part of) their future."""
        return len(self._pending)

    def update(self, stamps_ns: np.ndarray, frames: np.ndarray, network: np.ndarray,
               window: np.ndarray) -> Forecast:
        """Learn from the earlier predictions that the body's buffered ``frames (M, N, 3)``
        at ``stamps_ns`` (the newest is the tick's) now reach, then blend this tick's
        ``network`` future (H, N, 3) with the newest frame held, and bound it at the
        motion of its observed ``window`` (tau, N, 3), as the network saw it."""
        stamp_ns = int(stamps_ns[-1])
        scored = np.zeros(self.horizon, dtype=np.int64)
        missed = np.zeros(self.horizon, dtype=np.int64)
        if self.blend is not None:
            self.blend.decay_to(stamp_ns)
        reached = self._pending.score(stamps_ns, frames)
        if reached.steps.size:
            # every step this tick reached, in publication order, for both learners at once
            kept, rows, steps = reached.kept, reached.rows, reached.steps
            if self.blend is not None:
                self.blend.learn(steps, reached.truth, kept.network[rows, steps],
                                 kept.held[rows])
            if self.bounds is not None:
                misses = self.bounds.learn(steps, reached.truth, kept.future[rows, steps],
                                           kept.radii[rows, steps])
                np.add.at(scored, steps, misses.shape[1])
                np.add.at(missed, steps, misses.sum(axis=1))
        network, held = np.array(network), np.array(frames[-1])
        future, weights = (network, None) if self.blend is None else self.blend.mix(network,
                                                                                   held)
        radii = None if self.bounds is None else self.bounds.radii(motion_scale(
            window, self.dt_s, self.horizon, self.bounds.settings.spread))
        self._pending.add(stamp_ns, _Published(network, held, future, radii))
        return Forecast(future, weights, radii, scored, missed)
