"""Arrays that grow by rows at the back and lose rows at the front, without restacking.

A body's frame buffer and its pending predictions both hold a sliding run of rows (a
stamp and its joints; a prediction and what it published) that each tick reads as whole
arrays. Kept in deques, every tick would stack them anew (40 µs for 12 frames, 190 µs
for 180 at 500 Hz on a 2-core EPYC); :class:`Rows` keeps them stacked.
"""
from __future__ import annotations

import numpy as np


class Rows:
    """Arrays of equal length ("columns", or None) grown at the back, cut at the front.

    The rows live between a start and an end index of preallocated arrays: an append
    writes one row, a cut moves the start. Only an append to full arrays moves the live
    rows to the front, into arrays twice as long when more than half was live, so each
    row is copied a bounded number of times on average. A row must match the columns'
    shapes and None fields (a silent broadcast would change the data); a row of a wider
    dtype widens its column, as stacking the rows would.
    """

    def __init__(self, capacity: int = 16) -> None:
        if capacity < 1:
            raise ValueError(f'capacity must be >= 1 (got {capacity})')
        self._capacity = capacity
        self._columns: list[np.ndarray | None] = []
        self._start = self._end = 0

    def __len__(self) -> int:
        return self._end - self._start

    def columns(self) -> list[np.ndarray | None]:
        """Writable views of the live rows of each column, oldest first."""
        return [None if c is None else c[self._start:self._end] for c in self._columns]

    def append(self, row: tuple[np.ndarray | None, ...]) -> None:
        """Add ``row`` (one array, or None, per column) at the back."""
        if not self._columns:
            self._columns = [None if v is None else np.empty((self._capacity, *v.shape), v.dtype)
                             for v in row]
        if len(row) != len(self._columns):
            raise ValueError(f'a row of {len(row)} values for {len(self._columns)} columns')
        if self._end == self._capacity:
            self._make_room()
        for index, (column, value) in enumerate(zip(self._columns, row, strict=True)):
            if column is None or value is None or value.shape != column.shape[1:]:
                if column is None and value is None:
                    continue
                raise ValueError(f'column {index}: a row of shape {np.shape(value)} for rows '
                                 f'of shape {None if column is None else column.shape[1:]}')
            if value.dtype != column.dtype:
                column = self._columns[index] = column.astype(np.result_type(column, value))
            column[self._end] = value
        self._end += 1

    def drop_front(self, count: int) -> None:
        """Cut the ``count`` oldest rows."""
        if not 0 <= count <= len(self):
            raise ValueError(f'cannot drop {count} of {len(self)} rows')
        self._start += count

    def _make_room(self) -> None:
        """Move the live rows to the front, of arrays twice as long if over half is live."""
        live = len(self)
        if 2 * live > self._capacity:
            self._capacity *= 2
        self._columns = [None if c is None else _moved(c, self._start, self._end,
                                                       self._capacity)
                         for c in self._columns]
        self._start, self._end = 0, live


def _moved(column: np.ndarray, start: int, end: int, capacity: int) -> np.ndarray:
    """``column[start:end]`` at the front of an array of ``capacity`` rows."""
    out = np.empty((capacity, *column.shape[1:]), column.dtype)
    out[:end - start] = column[start:end]
    return out
