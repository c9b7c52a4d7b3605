"""The smallest changes of the components' time shifts that make a multi-robot dataset
consistent (D4.1: "the amount of time shift that each component dataset is subject to can be
tweaked to avoid triggering the condition").

The condition is the one `scoring.engine.consistency` checks, evaluated for every shift of a
grid at once: for two components, each cell of one with the times the other is within range
of it gives an interval of shifts in conflict (the shifts that bring the two sets of times
within a window of each other), and the intervals are marked on the grid with one cumulative
sum. The components are placed in order of their shifts: the earliest keeps its shift,
each next one takes the smallest change that clears it of every component placed before it.
For two components that is the smallest change there is; for more, the smallest given the
choices before it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator, Sequence

import numpy as np

from scoring.engine.consistency import (
    DEFAULT_CELL_M,
    DEFAULT_RANGE_M,
    DEFAULT_WINDOW_S,
    Component,
    Presence,
    check_components,
    check_parameters,
    chunk_edges,
    presence,
    range_rows,
    shifted_starts,
    within_reach,
)
from scoring.engine.consistency_defaults import DEFAULT_SEARCH_S, DEFAULT_STEP_S  # re-exported
from scoring.engine.errors import MeasureError

# The grid holds at most this many shifts per component (±1 h in 1 s steps is 7,201).
MAX_SHIFTS = 1_000_001
# A shift this close to the end of an interval in conflict counts as in conflict: the search
# and the check compute the same times in different orders, and a suggested shift must pass.
_MARGIN_S = 1e-6
_CHUNK_ROWS = 2_000_000


def suggest_shifts(
    components: Sequence[Component],
    *,
    range_m: float = DEFAULT_RANGE_M,
    window_s: float = DEFAULT_WINDOW_S,
    cell_m: float = DEFAULT_CELL_M,
    search_s: float = DEFAULT_SEARCH_S,
    step_s: float = DEFAULT_STEP_S,
) -> dict[str, float | None]:
    """Per component name, the shift (seconds) closest to its given one, within ±`search_s` in
    steps of `step_s`, that removes every conflict (module docstring); between two equally
    close, the later. None for a component that no shift of the grid clears; it is then left
    out of the others' search. Consistent components keep their shifts.
    """
    check_parameters(range_m=range_m, window_s=window_s, cell_m=cell_m)
    check_components(components)
    if not (math.isfinite(search_s) and search_s >= 0 and math.isfinite(step_s) and step_s > 0):
        raise MeasureError("the search needs a span >= 0 and a positive step, in seconds")
    steps = math.floor(search_s / step_s + 1e-9)
    if 2 * steps + 1 > MAX_SHIFTS:
        raise MeasureError(
            f"the search would try {2 * steps + 1} shifts, more than {MAX_SHIFTS}: widen the step"
        )
    grid = np.arange(-steps, steps + 1) * step_s
    # The closest first; between two equally close, the later.
    preference = np.lexsort((-grid, np.abs(grid)))
    stays = [presence(c.ground_truth, cell_m=cell_m, window_s=window_s) for c in components]
    ranges = [c.range_m if c.range_m is not None else range_m for c in components]
    starts = shifted_starts(components)
    order = sorted(range(len(components)), key=lambda k: (starts[k], k))
    chosen: dict[int, float] = {order[0]: float(components[order[0]].shift_s)}
    suggested: dict[str, float | None] = {c.name: None for c in components}
    for k in order[1:]:
        blocked = np.zeros(len(grid), dtype=bool)
        for j, shift_j in chosen.items():
            lo, hi = forbidden_shifts(
                stays[j],
                stays[k],
                window_s=window_s,
                reach_cells=max(ranges[j], ranges[k]) / cell_m,
            )
            offset = shift_j - components[k].shift_s
            blocked |= _on_grid(lo + offset, hi + offset, steps=steps, step_s=step_s)
        free = preference[~blocked[preference]]
        if len(free):
            chosen[k] = components[k].shift_s + float(grid[free[0]])
    for k, shift in chosen.items():
        suggested[components[k].name] = shift
    return suggested


def _on_grid(lo: np.ndarray, hi: np.ndarray, *, steps: int, step_s: float) -> np.ndarray:
    """(2*steps + 1,) bool: the grid shifts (index 0 is -steps*step_s) inside some [lo, hi]."""
    size = 2 * steps + 1
    first = np.ceil((lo - _MARGIN_S) / step_s) + steps
    last = np.floor((hi + _MARGIN_S) / step_s) + steps
    keep = (last >= 0) & (first <= size - 1) & (first <= last)
    first = np.clip(first[keep], 0, size - 1).astype(np.int64)
    last = np.clip(last[keep], 0, size - 1).astype(np.int64)
    edges = np.bincount(first, minlength=size + 1) - np.bincount(last + 1, minlength=size + 1)
    return np.cumsum(edges)[:size] > 0


# --------------------------------------------------------------------------------------------
# Intervals of shifts in conflict


def forbidden_shifts(
    a: Presence, b: Presence, *, window_s: float, reach_cells: float
) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) of the intervals of d (seconds) for which B's times moved by d conflict with
    A's, both counted from their own first pose (equal shifts): a stay of A at [a0, a1] and a
    time span at [m0, m1] when B is within reach of that cell conflict for d in
    [a0 - m1 - window, a1 - m0 + window]."""
    cells_a, starts_a = _cells(a)
    cells_b, starts_b = _cells(b)
    near_a, near_b = _cells_within_reach(cells_a, cells_b, reach_cells)
    cell, m0, m1 = _times_near(b, starts_b, near_a, near_b, join_s=2.0 * window_s)
    # Per cell of A: its stays (a's rows starts_a[c]..starts_a[c+1]) times B's spans there.
    span_first = np.searchsorted(cell, np.arange(len(cells_a)), side="left")
    span_count = np.searchsorted(cell, np.arange(len(cells_a)), side="right") - span_first
    stay_count = np.diff(starts_a)
    los, his = [], []
    for rows, spans in _product_chunks(starts_a[:-1], stay_count, span_first, span_count):
        los.append(a.t0[rows] - m1[spans] - window_s)
        his.append(a.t1[rows] - m0[spans] + window_s)
    if not los:
        return np.empty(0), np.empty(0)
    return np.concatenate(los), np.concatenate(his)


def _cells(stays: Presence) -> tuple[np.ndarray, np.ndarray]:
    """The distinct cells (K, 2) of stays sorted by cell, and where each cell's rows start
    (K + 1,)."""
    new = np.ones(len(stays), dtype=bool)
    new[1:] = (stays.i[1:] != stays.i[:-1]) | (stays.j[1:] != stays.j[:-1])
    starts = np.flatnonzero(new)
    cells = np.column_stack([stays.i[starts], stays.j[starts]])
    return cells, np.append(starts, len(stays))


def _cells_within_reach(
    cells_a: np.ndarray, cells_b: np.ndarray, reach_cells: float
) -> tuple[np.ndarray, np.ndarray]:
    """Every (row of cells_a, row of cells_b) within reach, sorted by the row of A.

    Buckets of reach + 2 cells: a pair within reach lies in one bucket or two adjacent ones.
    """
    side = math.ceil(reach_cells) + 2
    bucket_b = cells_b // side
    key_b = bucket_b[:, 0] * (1 << 32) + bucket_b[:, 1]
    order_b = np.argsort(key_b, kind="stable")
    key_b = key_b[order_b]
    bucket_a = cells_a // side
    found_a, found_b = [], []
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            key = (bucket_a[:, 0] + di) * (1 << 32) + (bucket_a[:, 1] + dj)
            lo = np.searchsorted(key_b, key, side="left")
            count = np.searchsorted(key_b, key, side="right") - lo
            rows_a, sorted_b = range_rows(lo, count)
            rows_b = order_b[sorted_b]
            d = cells_a[rows_a] - cells_b[rows_b]
            keep = within_reach(d[:, 0], d[:, 1], reach_cells)
            found_a.append(rows_a[keep])
            found_b.append(rows_b[keep])
    rows_a, rows_b = np.concatenate(found_a), np.concatenate(found_b)
    order = np.argsort(rows_a, kind="stable")
    return rows_a[order], rows_b[order]


def _times_near(
    b: Presence, starts_b: np.ndarray, near_a: np.ndarray, near_b: np.ndarray, *, join_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per cell of A (`near_a`, sorted), the time spans when B is within reach of it: B's
    stays in every near cell, joined where at most `join_s` apart (which changes nothing the
    condition reads, as for stays). Returns cell (sorted), m0, m1."""
    owner, rows = range_rows(starts_b[near_b], starts_b[near_b + 1] - starts_b[near_b])
    cell = near_a[owner]
    t0, t1 = b.t0[rows], b.t1[rows]
    order = np.lexsort((t0, cell))
    cell, t0, t1 = cell[order], t0[order], t1[order]
    if len(cell) == 0:
        return cell, t0, t1
    # The latest end so far within each cell, by one running maximum: each cell's times are
    # lifted above every earlier cell's.
    low = float(t0.min())
    lift = float(t1.max()) - low + 1.0
    rank = np.concatenate([[0], np.cumsum(cell[1:] != cell[:-1])])
    latest = np.maximum.accumulate((t1 - low) + rank * lift) - rank * lift + low
    # Rounding in the lift may only keep spans apart (always exact), never join them.
    new = np.ones(len(cell), dtype=bool)
    new[1:] = (cell[1:] != cell[:-1]) | (t0[1:] > latest[:-1] + join_s - _MARGIN_S)
    starts = np.flatnonzero(new)
    return cell[starts], t0[starts], np.maximum.reduceat(t1, starts)


def _product_chunks(
    first_a: np.ndarray, count_a: np.ndarray, first_m: np.ndarray, count_m: np.ndarray
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """For each cell c, every pair (a row in first_a[c] + 0..count_a[c]-1, an m row in
    first_m[c] + 0..count_m[c]-1), in chunks of about _CHUNK_ROWS pairs."""
    per_cell = count_a * count_m
    for lo, hi in itertools.pairwise(chunk_edges(per_cell, _CHUNK_ROWS)):
        cell, k = range_rows(np.zeros(hi - lo, dtype=np.int64), per_cell[lo:hi])
        cell += lo
        yield first_a[cell] + k // count_m[cell], first_m[cell] + k % count_m[cell]
