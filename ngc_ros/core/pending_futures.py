"""One body's published predictions awaiting their future, scored as that future is seen.

400 ms after a tick the core knows where the joints it predicted really went: the body's
buffered tracker frames cover the predicted instants by then. Two online learners use
that knowledge, per body and horizon step: the blend of the network's future with zero
velocity (:mod:`ngc_ros.core.online_blend`) and the coverage of the published bounds
(:mod:`ngc_ros.core.online_bounds`). :class:`PendingFutures` is the one place that keeps
the predictions and scores them, so both learn from the same instants and truths.

Scoring uses only what the core holds at the tick: the body's buffered frames (the
tracker's, on the model's joints, the newest at the tick's stamp), read linearly between
the two frames around each predicted instant, which is how a user scoring a bag against
its own later frames reads them (:mod:`ngc_ros.evaluation.stream_scoring`). So the node,
offline replay and batched replay (ticks finished in order) see the same truths bit for
bit. Each predicted instant is scored once, at the first tick whose frames reach it; an
instant before the oldest buffered frame (lost in a gap) is never scored. Memory is
bounded (:data:`MAX_PENDING` predictions; the oldest is dropped first).
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Generic, NamedTuple, TypeVar

import numpy as np

from ngc_ros.data.interpolation import interpolate_frames

#: Predictions kept per body while their future is not seen yet (400 ms at 500 Hz = 200).
MAX_PENDING = 256

Record = TypeVar('Record')


class Scored(NamedTuple, Generic[Record]):
    """The steps of one earlier prediction that the newest window has just reached."""

    record: Record          # what was kept with the prediction
    steps: np.ndarray       # (S,) horizon step indices, increasing
    truth: np.ndarray       # (S, N, 3) the joints seen at those steps' instants


@dataclass
class _Pending(Generic[Record]):
    targets_ns: np.ndarray      # (H,) stamps of the predicted frames
    record: Record
    scored: np.ndarray          # (H,) bool


class PendingFutures(Generic[Record]):
    """One body's predictions, oldest first, each with a record of what it published."""

    def __init__(self, horizon: int, dt_s: float) -> None:
        self._steps_ns = np.rint(np.arange(1, horizon + 1) * dt_s * 1e9).astype(np.int64)
        self._pending: deque[_Pending[Record]] = deque(maxlen=MAX_PENDING)

    def __len__(self) -> int:
        """Predictions still waiting for (part of) their future."""
        return len(self._pending)

    def add(self, stamp_ns: int, record: Record) -> None:
        """Keep the prediction made at ``stamp_ns`` (its step k lies (k + 1) dt later)."""
        self._pending.append(_Pending(stamp_ns + self._steps_ns, record,
                                      np.zeros(len(self._steps_ns), dtype=bool)))

    def score(self, stamps_ns: np.ndarray, frames: np.ndarray) -> list[Scored[Record]]:
        """The steps of the kept predictions whose instants the buffered ``frames (M, N, 3)``
        at ``stamps_ns`` (increasing) now reach, oldest prediction first, with the joints
        seen there; each step once."""
        first, last = int(stamps_ns[0]), int(stamps_ns[-1])
        reached = []
        for pending in self._pending:
            due = ~pending.scored & (pending.targets_ns <= last)
            seen = due & (pending.targets_ns >= first)
            pending.scored |= due          # an instant before the window (a gap): unscored
            steps = np.flatnonzero(seen)
            if steps.size:
                reached.append((pending, steps))
        while self._pending and self._pending[0].scored.all():
            self._pending.popleft()
        if not reached:
            return []
        # one interpolation for every instant reached (the same numbers as one by one)
        truth = interpolate_frames(stamps_ns, frames, np.concatenate(
            [pending.targets_ns[steps] for pending, steps in reached]))
        ends = np.cumsum([len(steps) for _, steps in reached])[:-1]
        return [Scored(pending.record, steps, seen)
                for (pending, steps), seen in zip(reached, np.split(truth, ends), strict=True)]
