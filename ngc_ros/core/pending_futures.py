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

from typing import Generic, NamedTuple, TypeVar

import numpy as np

from ngc_ros.data.interpolation import interpolate_frames

#: Predictions kept per body while their future is not seen yet (400 ms at 500 Hz = 200).
MAX_PENDING = 256

Record = TypeVar('Record')


class Reached(NamedTuple, Generic[Record]):
    """Every step of the kept predictions that one tick's frames have just reached,
    oldest prediction first and, within one, by increasing step."""

    records: list[Record]   # what was kept with each prediction that has a step here
    which: np.ndarray       # (M,) per reached step, its prediction's index in ``records``
    steps: np.ndarray       # (M,) horizon step indices
    truth: np.ndarray       # (M, N, 3) the joints seen at those steps' instants


class PendingFutures(Generic[Record]):
    """One body's predictions, oldest first, each with a record of what it published.

    Their predicted instants and whether each was scored are kept as (P, H) arrays, so
    that a tick scores every kept prediction in a few array operations."""

    def __init__(self, horizon: int, dt_s: float) -> None:
        self._steps_ns = np.rint(np.arange(1, horizon + 1) * dt_s * 1e9).astype(np.int64)
        self._targets_ns = np.empty((0, horizon), dtype=np.int64)   # (P, H) predicted stamps
        self._scored = np.empty((0, horizon), dtype=bool)           # (P, H)
        self._records: list[Record] = []

    def __len__(self) -> int:
        """Predictions still waiting for (part of) their future."""
        return len(self._records)

    def add(self, stamp_ns: int, record: Record) -> None:
        """Keep the prediction made at ``stamp_ns`` (its step k lies (k + 1) dt later); past
        :data:`MAX_PENDING` kept, the oldest is dropped."""
        keep = max(len(self) + 1 - MAX_PENDING, 0)      # the first row kept
        self._targets_ns = np.concatenate([self._targets_ns[keep:],
                                           (stamp_ns + self._steps_ns)[None]])
        self._scored = np.concatenate([self._scored[keep:],
                                       np.zeros((1, len(self._steps_ns)), dtype=bool)])
        self._records = [*self._records[keep:], record]

    def score(self, stamps_ns: np.ndarray, frames: np.ndarray) -> Reached[Record]:
        """The steps of the kept predictions whose instants the buffered ``frames (M, N, 3)``
        at ``stamps_ns`` (increasing) now reach, with the joints seen there; each step
        once. An instant before the oldest frame (lost in a gap) is never scored."""
        first, last = int(stamps_ns[0]), int(stamps_ns[-1])
        due = ~self._scored & (self._targets_ns <= last)
        rows, steps = np.nonzero(due & (self._targets_ns >= first))    # row-major: in order
        self._scored |= due
        # one interpolation for every instant reached (the same numbers as one by one)
        truth = interpolate_frames(stamps_ns, frames, self._targets_ns[rows, steps])
        used, which = np.unique(rows, return_inverse=True)
        reached = Reached([self._records[r] for r in used], which.astype(np.int64), steps,
                          truth)
        finished = self._scored.all(axis=1)      # drop the oldest ones that are done
        done = len(finished) if finished.all() else int(np.argmin(finished))
        self._targets_ns, self._scored = self._targets_ns[done:], self._scored[done:]
        self._records = self._records[done:]
        return reached
