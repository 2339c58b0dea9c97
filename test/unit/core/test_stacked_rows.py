"""Rows stacked per column, grown at the back and cut at the front, against plain lists."""
from __future__ import annotations

import numpy as np
import pytest

from ngc_ros.core.stacked_rows import Rows


def test_rows_equal_a_list_appended_at_the_back_and_cut_at_the_front():
    """Random appends and cuts, through growing and compacting: the live rows are always
    those of the same operations on a list, in order, with a None column kept None."""
    rng = np.random.default_rng(7)
    rows, reference = Rows(capacity=2), []
    for step in range(400):
        if reference and rng.random() < 0.45:
            count = int(rng.integers(0, len(reference) + 1))
            rows.drop_front(count)
            del reference[:count]
        else:
            reference.append((np.full((2, 3), step, dtype=np.int64), rng.random(4) > 0.5))
            rows.append((*reference[-1], None))
        assert len(rows) == len(reference)
        stamps, flags, nothing = rows.columns()
        assert nothing is None
        if reference:
            assert np.array_equal(stamps, np.stack([r[0] for r in reference]))
            assert np.array_equal(flags, np.stack([r[1] for r in reference]))


def test_a_view_of_the_columns_writes_into_the_rows():
    rows = Rows()
    for _ in range(3):
        rows.append((np.zeros(2, dtype=bool),))
    (flags,) = rows.columns()
    flags[1] = True
    rows.drop_front(1)
    assert rows.columns()[0].tolist() == [[True, True], [False, False]]


def test_a_wider_row_widens_its_column_as_stacking_would():
    rows = Rows()
    rows.append((np.array([0.1], dtype=np.float32),))
    rows.append((np.array([0.1], dtype=np.float64),))
    (values,) = rows.columns()
    expected = np.stack([np.array([0.1], dtype=np.float32), np.array([0.1])])
    assert values.dtype == np.float64 and np.array_equal(values, expected)


@pytest.mark.parametrize('row', [(np.zeros(3),), (None,), (np.zeros(2), np.zeros(2))])
def test_a_row_of_another_shape_or_none_field_is_refused_not_broadcast(row):
    rows = Rows()
    rows.append((np.zeros(2),))
    with pytest.raises(ValueError, match='column|columns'):
        rows.append(row)
    assert len(rows) == 1


def test_more_rows_than_are_live_cannot_be_cut():
    rows = Rows()
    rows.append((np.zeros(1),))
    with pytest.raises(ValueError, match='cannot drop 2 of 1'):
        rows.drop_front(2)
    with pytest.raises(ValueError, match='capacity'):
        Rows(capacity=0)
