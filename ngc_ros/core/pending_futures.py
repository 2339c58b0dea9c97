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

What each prediction published is kept in one stacked array per field, rows appended
and cut without restacking (:class:`Rows`): a tick reads what every prediction it reached
published at those steps by one index into each field.
"""
from __future__ import annotations

from typing import Generic, NamedTuple, TypeVar

import numpy as np

from ngc_ros.core.stacked_rows import Rows
from ngc_ros.data.interpolation import interpolate_frames

#: Predictions kept per body while their future is not seen yet (400 ms at 500 Hz = 200).
MAX_PENDING = 256

#: A NamedTuple of arrays (or None fields): what one prediction published.
Record = TypeVar('Record', bound=tuple)


class Reached(NamedTuple, Generic[Record]):
    """Every step of the kept predictions that one tick's frames have just reached,
    oldest prediction first and, within one, by increasing step."""

    kept: Record            # each field stacked over the kept predictions, oldest first
    rows: np.ndarray        # (M,) per reached step, its prediction's row in ``kept``
    steps: np.ndarray       # (M,) horizon step indices
    truth: np.ndarray       # (M, N, 3) the joints seen at those steps' instants


class PendingFutures(Generic[Record]):
    """One body's predictions, oldest first, each with a record of what it published.

    A record is a NamedTuple of arrays (a field may be None in every record). Each field
    is kept stacked over the predictions in :class:`Rows`, beside their predicted
    instants and whether each was scored, so that a tick scores every kept prediction,
    and reads what they published at the steps it reached, in a few array operations
    (no per-tick stacking of records)."""

    def __init__(self, horizon: int, dt_s: float) -> None:
        self._steps_ns = np.rint(np.arange(1, horizon + 1) * dt_s * 1e9).astype(np.int64)
        self._rows = Rows()     # columns: (H,) predicted stamps, (H,) scored, record fields
        self._record_type: type | None = None

    def __len__(self) -> int:
        """Predictions still waiting for (part of) their future."""
        return len(self._rows)

    def add(self, stamp_ns: int, record: Record) -> None:
        """Keep the prediction made at ``stamp_ns`` (its step k lies (k + 1) dt later); past
        :data:`MAX_PENDING` kept, the oldest is dropped."""
        if len(self) == MAX_PENDING:
            self._rows.drop_front(1)
        self._record_type = type(record)
        self._rows.append((stamp_ns + self._steps_ns,
                           np.zeros(len(self._steps_ns), dtype=bool), *record))

    def score(self, stamps_ns: np.ndarray, frames: np.ndarray) -> Reached[Record]:
        """The steps of the kept predictions whose instants the buffered ``frames (M, N, 3)``
        at ``stamps_ns`` (increasing) now reach, with the joints seen there; each step
        once. An instant before the oldest frame (lost in a gap) is never scored."""
        if self._record_type is None:          # nothing was ever kept
            none = np.empty(0, dtype=np.int64)
            return Reached(None, none, none, np.empty((0, *np.shape(frames)[1:])))
        first, last = int(stamps_ns[0]), int(stamps_ns[-1])
        targets_ns, scored, *fields = self._rows.columns()
        due = ~scored & (targets_ns <= last)
        rows, steps = np.nonzero(due & (targets_ns >= first))    # row-major: in order
        scored |= due                                            # a view: kept
        # one interpolation for every instant reached (the same numbers as one by one)
        truth = interpolate_frames(stamps_ns, frames, targets_ns[rows, steps])
        kept = self._record_type(*fields)
        finished = scored.all(axis=1)      # drop the oldest ones that are done
        self._rows.drop_front(len(finished) if finished.all() else int(np.argmin(finished)))
        return Reached(kept, rows, steps, truth)
