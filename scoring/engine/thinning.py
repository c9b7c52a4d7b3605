"""Series thinned to screen resolution for the charts: min/max per pixel column.

A chart a few hundred to ~1,000 pixels wide cannot show more than one vertical stroke per pixel
column, so each column keeps the lowest and the highest of its points: the line drawn from them
covers the same pixels' vertical extent as the full series, and no spike disappears (a stride
would skip it). The full-resolution values stay one click away, in the per-item CSV of the
score. Pure numpy, no Django: index arrays in, index arrays out, vectorised (no loop over
points).
"""

from __future__ import annotations

import numpy as np

# Pixel columns of a BS page chart: the page's main column is 72 rem (1,152 px) at most, and
# a chart's plot area in it, inside its card and axis margins, is about 950-1,000 px wide.
SCREEN_COLUMNS = 1_000


def column_extremes(x: np.ndarray, y: np.ndarray, columns: int = SCREEN_COLUMNS) -> np.ndarray:
    """The indices of the points to draw of the series (x, y): in each of `columns` equal-width
    columns of x's range, the point with the lowest y and the one with the highest (the first
    of equals). Points whose x or y is not finite are left out.

    x, y: (N,) float64, any unit, x in any order. Returns (M,) int64 indices, ascending,
    M <= 2 * columns: when x is monotone, so are the thinned x.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    if columns < 1:
        raise ValueError(f"columns must be at least 1, not {columns}")
    finite = np.flatnonzero(np.isfinite(x) & np.isfinite(y))
    if len(finite) <= 2 * columns:
        return finite
    fx, fy = x[finite], y[finite]
    low, high = fx.min(), fx.max()
    span = high - low
    column = np.zeros(len(fx), dtype=np.int64)
    if span > 0:
        column = np.minimum(((fx - low) / span * columns).astype(np.int64), columns - 1)
    # Sorted by column, then y, then index: each column's first entry is its lowest point
    # (first of equals) and its last entry its highest (last of equals).
    order = np.lexsort((finite, fy, column))
    sorted_column = column[order]
    first = np.flatnonzero(np.r_[True, sorted_column[1:] != sorted_column[:-1]])
    last = np.r_[first[1:] - 1, len(order) - 1]
    return np.unique(finite[np.r_[order[first], order[last]]])


def path_extremes(t: np.ndarray, xy: np.ndarray, columns: int = SCREEN_COLUMNS) -> np.ndarray:
    """The indices of the points to draw of a planar path `xy` ((N, 2), m) sampled at the times
    `t` ((N,), s): per time column, the extremes of x and those of y, so that every excursion
    of the path (a spike in x or in y) survives. Returns (M,) int64 indices, ascending,
    M <= 4 * columns."""
    return np.union1d(column_extremes(t, xy[:, 0], columns), column_extremes(t, xy[:, 1], columns))


def gap_breaks(t: np.ndarray, factor: float = 10.0) -> np.ndarray:
    """The indices i of the full series (N,) where t[i] - t[i-1] is more than `factor` times the
    median step: a line is not drawn across such a gap (of the poseGT, say)."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 3:
        return np.zeros(0, dtype=np.int64)
    step = np.diff(t)
    return np.flatnonzero(step > factor * np.median(step)) + 1


def with_breaks(
    keep: np.ndarray, breaks: np.ndarray, *columns: np.ndarray
) -> tuple[np.ndarray, ...]:
    """The full `columns` taken at `keep` (ascending indices), as float64, with a NaN row
    inserted between two kept points wherever a break of the full series (`gap_breaks`) lies
    between them."""
    where = np.unique(np.searchsorted(keep, breaks, side="left"))
    where = where[(where > 0) & (where < len(keep))]
    return tuple(
        np.insert(np.asarray(column, dtype=np.float64)[keep], where, np.nan) for column in columns
    )
