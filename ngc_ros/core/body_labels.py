"""Per-body state of the core (the label filter, the online blend), one per filling of the
body's buffer, kept while a step may reach it.

A body's filter must see its ticks in order and start afresh when its buffer does (gap,
stamp backwards, frame id change, eviction, a forgotten body). Offline replay prepares
many ticks before it finishes the first, so a later message may already have reset a
body whose earlier ticks are still to be finished; those must still run on the old
filter, exactly as the live node, which finishes each tick before the next push, runs
them. So filters are keyed by (body, buffer generation) rather than dropped at the reset:
the core *retires* a body's filter when it forgets the body, noting the sequence number
of the next step it will prepare, and the filter is released once the step before that
one has finished (steps finish in the order they were prepared). Memory stays bounded:
a retired filter outlives its body by the steps in flight at most.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from typing import Generic, TypeVar

import numpy as np

from ngc_ros.core.label_filter import FilteredLabel, LabelFilter, LabelFilterSettings

#: (body id, buffer generation): one filling of one body's buffer.
FillingKey = tuple[int, int]
State = TypeVar('State')


class FillingStates(Generic[State]):
    """One state per (body, buffer filling), current or recently retired."""

    def __init__(self, new_state: Callable[[], State]) -> None:
        self._new_state = new_state
        self._states: dict[FillingKey, State] = {}
        #: Retired filling -> sequence number of the first step that cannot reach it.
        self._retired: dict[FillingKey, int] = {}

    def __len__(self) -> int:
        """States held (current and retired)."""
        return len(self._states)

    def state(self, key: FillingKey, current: bool) -> State:
        """The state of filling ``key`` (``current``: still its body's), new if it has none."""
        state = self._states.get(key)
        if state is None:
            state = self._new_state()
            # A filling neither current nor retired can get no later tick: keep nothing.
            if current or key in self._retired:
                self._states[key] = state
        return state

    def drop(self, key: FillingKey) -> None:
        """Forget the state of ``key`` (its next tick starts afresh)."""
        self._states.pop(key, None)

    def retire(self, key: FillingKey, next_sequence: int) -> None:
        """The body of ``key`` was forgotten before step ``next_sequence`` was prepared."""
        self._retired[key] = next_sequence

    def release(self, finished_sequence: int) -> None:
        """Step ``finished_sequence`` (and so every earlier one) has finished: drop the
        states no step still to finish can reach."""
        for key in [k for k, first in self._retired.items() if first <= finished_sequence + 1]:
            del self._retired[key]
            self._states.pop(key, None)


class BodyLabels(FillingStates[LabelFilter]):
    """The label filters of every body's current and recently retired buffer fillings."""

    def update(self, key: FillingKey, current: bool, stamp_ns: int,
               scores: np.ndarray, travel_mps: float = math.nan) -> FilteredLabel | None:
        """The filtered label of a tick of filling ``key`` (``current``: still its body's)
        whose body travels ``travel_mps`` over the floor.

        None for non-finite ``scores`` (a prediction the pipeline withholds): the filling's
        filter is dropped rather than poisoned, and its next tick starts afresh.
        """
        if not np.isfinite(scores).all():
            self.drop(key)
            return None
        return self.state(key, current).update(stamp_ns, scores, travel_mps)

    def retune(self, settings: LabelFilterSettings) -> None:
        """Every filter held, current or retired, goes on under ``settings``."""
        for label_filter in self._states.values():
            label_filter.retune(settings)
