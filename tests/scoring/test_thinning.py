"""scoring/thinning.py: series thinned to screen resolution keep every pixel column's extremes.

Hypothesis properties against a plain per-column reference (a loop over the columns, written
for the test), hand-computed known answers, and the gap breaks carried from the full series."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from scoring.engine.thinning import column_extremes, gap_breaks, path_extremes, with_breaks

values = st.floats(-1e6, 1e6, allow_nan=False, width=64)


@st.composite
def series(draw, *, max_size: int = 3_000):
    """(x, y, columns): x non-decreasing (times, repeats allowed), y any finite values."""
    n = draw(st.integers(1, max_size))
    steps = draw(arrays(np.float64, n, elements=st.floats(0, 10, width=64)))
    y = draw(arrays(np.float64, n, elements=values))
    return np.cumsum(steps), y, draw(st.integers(1, 400))


def _pixel_columns(x: np.ndarray, columns: int) -> np.ndarray:
    """The pixel column of each x: `columns` equal-width columns over x's range."""
    span = x.max() - x.min()
    if span == 0:
        return np.zeros(len(x), dtype=np.int64)
    return np.minimum(((x - x.min()) / span * columns).astype(np.int64), columns - 1)


@settings(max_examples=100, deadline=None)
@given(series())
def test_every_pixel_columns_lowest_and_highest_value_survives(case):
    x, y, columns = case
    keep = column_extremes(x, y, columns)
    assert len(keep) <= 2 * columns
    assert np.all(np.diff(keep) > 0)  # ascending indices, none twice
    assert np.all(np.diff(x[keep]) >= 0)  # x stays monotone
    if len(x) <= 2 * columns:
        assert keep.tolist() == list(range(len(x)))  # nothing to thin: every point kept
        return
    pixel = _pixel_columns(x, columns)
    kept_pixel = pixel[keep]
    for column in np.unique(pixel):
        full = y[pixel == column]
        thinned = y[keep][kept_pixel == column]
        assert thinned.min() == full.min() and thinned.max() == full.max()


@settings(max_examples=100, deadline=None)
@given(series(), st.data())
def test_a_spike_anywhere_survives(case, data):
    # Any local extreme that stands out of its pixel column (the only kind a screen can
    # show) is kept: a spike above (or below) everything else of the series survives.
    x, y, columns = case
    at = data.draw(st.integers(0, len(y) - 1))
    sign = data.draw(st.sampled_from([1.0, -1.0]))
    spiked = y.copy()
    spiked[at] = sign * 1e7
    assert at in column_extremes(x, spiked, columns)


@settings(max_examples=100, deadline=None)
@given(series(max_size=2_000))
def test_every_local_extreme_of_a_column_is_kept(case):
    x, y, columns = case
    keep = set(column_extremes(x, y, columns).tolist())
    pixel = _pixel_columns(x, columns)
    for column in np.unique(pixel):
        members = np.flatnonzero(pixel == column)
        top, bottom = members[np.argmax(y[members])], members[np.argmin(y[members])]
        # The first of equal lowest values is kept; the highest is kept as one of its equals.
        assert bottom in keep
        assert any(i in keep for i in members[y[members] == y[top]])


def test_a_hand_computed_series_keeps_each_columns_minimum_and_maximum():
    x = np.arange(8.0)  # columns of width 3.5 over [0, 7]: x 0..3 in column 0, 4..7 in 1
    y = np.array([5.0, 1.0, 9.0, 2.0, 3.0, 8.0, 0.0, 4.0])
    assert column_extremes(x, y, 2).tolist() == [1, 2, 5, 6]
    assert column_extremes(x, y, 4).tolist() == list(range(8))  # 8 <= 2 * 4: all kept


def test_points_that_are_not_finite_are_left_out():
    x = np.arange(10.0)
    y = np.array([1.0, np.nan, 7.0, 2.0, np.inf, 3.0, 0.5, 6.0, 2.0, 1.0])
    keep = column_extremes(x, y, 2)
    assert keep.tolist() == [0, 2, 6, 7]  # columns [0, 4.5) and [4.5, 9]
    assert column_extremes(np.array([0.0, np.nan]), np.array([1.0, 2.0]), 3).tolist() == [0]


def test_a_series_at_one_instant_is_one_column():
    keep = column_extremes(np.zeros(100), np.arange(100.0), 5)
    assert keep.tolist() == [0, 99]


@settings(max_examples=100, deadline=None)
@given(series(), st.data())
def test_a_path_keeps_the_extremes_of_x_and_of_y(case, data):
    t, x, columns = case
    y = data.draw(arrays(np.float64, len(t), elements=values))
    keep = path_extremes(t, np.column_stack([x, y]), columns)
    assert len(keep) <= 4 * columns and np.all(np.diff(keep) > 0)
    assert x[keep].max() == x.max() and x[keep].min() == x.min()
    assert y[keep].max() == y.max() and y[keep].min() == y.min()


def test_a_gap_of_the_full_series_breaks_the_thinned_line():
    t = np.r_[np.arange(0.0, 100.0, 0.1), np.arange(500.0, 600.0, 0.1)]  # a 400 s gap
    y = np.sin(t)
    breaks = gap_breaks(t)
    assert breaks.tolist() == [1000]
    keep = column_extremes(t, y, 50)
    x_out, y_out = with_breaks(keep, breaks, t, y)
    gaps = np.flatnonzero(np.isnan(x_out))
    assert len(gaps) == 1 and np.isnan(y_out[gaps[0]])
    assert x_out[gaps[0] - 1] < 100 and x_out[gaps[0] + 1] >= 500
    assert len(x_out) == len(keep) + 1


def test_breaks_at_the_ends_of_the_kept_points_add_nothing():
    keep = np.array([3, 4, 5])
    x, y = with_breaks(keep, np.array([1, 9]), np.arange(10.0), np.arange(10.0))
    assert x.tolist() == [3.0, 4.0, 5.0] and y.tolist() == [3.0, 4.0, 5.0]
