"""D4.1's consistency condition for a multi-robot dataset built from time-shifted datasets.

D4.1 ("Further BPs"): a multi-robot dataset cannot come from a real multi-robot system when "a
component dataset features the robot passing a region of space in a given time interval T1,
while the same region is featured in another component dataset in T2, and T1 ∩ T2 is not
null". The check makes that computable on the components' poseGT (docs/consistency.md):

- A component's *path* is the set of grid cells (side `cell_m`) its poses fall in, each with
  the times it is there. Only poses count: nothing is interpolated across a gap of the poseGT.
- Its *observed region* over a window of `window_s` seconds is every cell within its sensing
  range `range_m` of a cell its path visits in that window (the closest points of the two
  cells), so no pair of poses closer than the range is ever missed; the region is larger than
  the true disk by at most two cell diagonals.
- A *conflict* is a window (of `window_s` seconds, anywhere on the common timeline: windows
  slide, so no pair is lost at a window's border) in which one component's path enters
  another's observed region: poses a, b of two components with |t_a - t_b| <= window_s and
  cells within the larger of the two ranges (either robot would see the other).

Times are on the common timeline: D4.1 takes the components "like if they were collected
starting at the same time", then shifted. A component's time is the time since its first pose
plus its shift, less the smallest shift, so the timeline's zero is the earliest shifted start
and components of shift 0 start together, whenever they were recorded. The place is in the GT
frame the components share (one location's frame).

The conflicting pairs are merged so that the list reads as encounters (`_merge`); the shift
search is in `scoring.engine.consistency_shifts`.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from scoring.engine.consistency_defaults import (  # re-exported: callers import them here
    DEFAULT_CELL_M,
    DEFAULT_RANGE_M,
    DEFAULT_WINDOW_S,
)
from scoring.engine.consistency_defaults import SENSING_RANGE_M as SENSING_RANGE_M
from scoring.engine.data import Trajectory, frozen_array
from scoring.engine.errors import MeasureError

# Cells a component stays in for longer than this are cut into pieces of at most this many
# windows, so that the time join of `_conflicting_pairs` looks a bounded span ahead.
_PIECE_WINDOWS = 2.0
# Candidate pairs examined at once (memory: about 100 bytes each).
_CHUNK_PAIRS = 2_000_000


@dataclass(frozen=True)
class Component:
    """A component dataset: its poseGT (Unix seconds, GT frame) and its time shift: seconds
    from the common start to its first pose (module docstring).

    `range_m`: this component's sensing range (None: the check's `range_m`).
    """

    name: str
    ground_truth: Trajectory
    shift_s: float = 0.0
    range_m: float | None = None


@dataclass(frozen=True)
class Conflict:
    """Two components' robots within range of each other's path in one window.

    `components` in the order the components were given; t0, t1: seconds on the common
    timeline (the span from one robot's passage to the other's, or their overlap); x, y:
    metres in the GT frame, the midpoint of the closest pair of cells of the encounter.
    """

    components: tuple[str, str]
    t0: float
    t1: float
    x: float
    y: float

    def to_dict(self) -> dict[str, object]:
        return {
            "components": list(self.components),
            "t0": self.t0,
            "t1": self.t1,
            "x": self.x,
            "y": self.y,
        }


@dataclass(frozen=True)
class ConsistencyResult:
    """The verdict and every conflict, in time order, with the parameters used.

    offsets_s: per component name, what to add to its Unix times for times on the common
    timeline. shifts_s and ranges_m: per component name, as used.
    """

    consistent: bool
    conflicts: tuple[Conflict, ...]
    range_m: float
    window_s: float
    cell_m: float
    offsets_s: Mapping[str, float] = field(default_factory=dict)
    shifts_s: Mapping[str, float] = field(default_factory=dict)
    ranges_m: Mapping[str, float] = field(default_factory=dict)

    def summary(self) -> dict[str, object]:
        return {
            "consistent": self.consistent,
            "conflicts": [conflict.to_dict() for conflict in self.conflicts],
            "range_m": self.range_m,
            "window_s": self.window_s,
            "cell_m": self.cell_m,
        }


# --------------------------------------------------------------------------------------------
# Where and when each component is


@dataclass(frozen=True, eq=False)
class Presence:
    """A component's path as cells and the times it is in each.

    i, j: (K,) int64 cell indices (cell (i, j) spans [i*C, (i+1)*C) x [j*C, (j+1)*C));
    t0, t1: (K,) float64 seconds from the component's first pose, the interval of one stay.
    A cell's poses at most two windows apart are one stay: the stays' times widened by a
    window are then exactly the poses' times widened by a window, which is all the condition
    reads. Sorted by cell, then time.
    """

    i: np.ndarray
    j: np.ndarray
    t0: np.ndarray
    t1: np.ndarray

    def __len__(self) -> int:
        return len(self.i)


def presence(trajectory: Trajectory, *, cell_m: float, window_s: float) -> Presence:
    """The stays of `trajectory` on a grid of `cell_m` metres (see `Presence`)."""
    t = trajectory.t - trajectory.t.min()
    ij = np.floor(trajectory.xy / cell_m).astype(np.int64)
    order = np.lexsort((t, ij[:, 1], ij[:, 0]))
    i, j, t = ij[order, 0], ij[order, 1], t[order]
    new = np.ones(len(t), dtype=bool)
    new[1:] = (i[1:] != i[:-1]) | (j[1:] != j[:-1]) | (np.diff(t) > 2.0 * window_s)
    starts = np.flatnonzero(new)
    ends = np.append(starts[1:], len(t)) - 1
    return Presence(
        i=frozen_array(i[starts], dtype=np.int64),
        j=frozen_array(j[starts], dtype=np.int64),
        t0=frozen_array(t[starts]),
        t1=frozen_array(t[ends]),
    )


def _pieces(stays: Presence, length_s: float) -> Presence:
    """The stays cut into contiguous pieces of at most `length_s` (the same times), sorted by
    their start."""
    span = stays.t1 - stays.t0
    count = np.maximum(1, np.ceil(span / length_s)).astype(np.int64)
    row = np.repeat(np.arange(len(stays)), count)
    k = np.arange(len(row)) - np.repeat(np.cumsum(count) - count, count)
    t0 = stays.t0[row] + k * length_s
    t1 = np.minimum(t0 + length_s, stays.t1[row])
    order = np.argsort(t0, kind="stable")
    return Presence(i=stays.i[row][order], j=stays.j[row][order], t0=t0[order], t1=t1[order])


def within_reach(di: np.ndarray, dj: np.ndarray, reach_cells: float) -> np.ndarray:
    """Whether cells (di, dj) apart have points within `reach_cells` cell sides of each other
    (the distance between their closest points)."""
    gi = np.maximum(np.abs(di) - 1, 0).astype(np.float64)
    gj = np.maximum(np.abs(dj) - 1, 0).astype(np.float64)
    return gi * gi + gj * gj <= reach_cells * reach_cells


# --------------------------------------------------------------------------------------------
# Inputs


def check_parameters(*, range_m: float, window_s: float, cell_m: float) -> None:
    for name, value in (("range_m", range_m), ("window_s", window_s), ("cell_m", cell_m)):
        if not (math.isfinite(value) and value > 0):
            raise MeasureError(f"{name} must be a positive number, got {value}")


def check_components(components: Sequence[Component]) -> None:
    if len(components) < 2:
        raise MeasureError(
            f"a multi-robot dataset has two components or more, got {len(components)}"
        )
    names = [component.name for component in components]
    seen = {name for name in names if names.count(name) > 1}
    if seen:
        raise MeasureError(f"component names must differ: {', '.join(sorted(seen))} given twice")
    for component in components:
        if len(component.ground_truth) == 0:
            raise MeasureError(
                f"component {component.name}: the poseGT holds no pose",
                file=component.ground_truth.name,
            )
        if not math.isfinite(component.shift_s):
            raise MeasureError(f"component {component.name}: the shift must be finite")
        if component.range_m is not None and not (
            math.isfinite(component.range_m) and component.range_m > 0
        ):
            raise MeasureError(f"component {component.name}: the range must be positive")


def shifted_starts(components: Sequence[Component]) -> np.ndarray:
    """(n,) each component's first pose on the common timeline, seconds (the earliest is 0)."""
    shifts = np.array([component.shift_s for component in components], dtype=np.float64)
    return shifts - shifts.min()


# --------------------------------------------------------------------------------------------
# The check


def check_consistency(
    components: Sequence[Component],
    *,
    range_m: float = DEFAULT_RANGE_M,
    window_s: float = DEFAULT_WINDOW_S,
    cell_m: float = DEFAULT_CELL_M,
) -> ConsistencyResult:
    """Every conflict of a multi-robot dataset (module docstring), merged into encounters."""
    check_parameters(range_m=range_m, window_s=window_s, cell_m=cell_m)
    check_components(components)
    starts = shifted_starts(components)
    ranges = [c.range_m if c.range_m is not None else range_m for c in components]
    stays = [presence(c.ground_truth, cell_m=cell_m, window_s=window_s) for c in components]
    pieces = [_pieces(s, _PIECE_WINDOWS * window_s) for s in stays]
    conflicts: list[Conflict] = []
    for a in range(len(components)):
        for b in range(a + 1, len(components)):
            pairs = _conflicting_pairs(
                pieces[a],
                pieces[b],
                offset_s=float(starts[b] - starts[a]),
                window_s=window_s,
                reach_cells=max(ranges[a], ranges[b]) / cell_m,
            )
            names = (components[a].name, components[b].name)
            conflicts.extend(
                _merge(
                    pairs,
                    names=names,
                    start_s=float(starts[a]),
                    window_s=window_s,
                    cell_m=cell_m,
                    range_m=max(ranges[a], ranges[b]),
                )
            )
    conflicts.sort(key=lambda c: (c.t0, c.t1, c.x, c.y))
    return ConsistencyResult(
        consistent=not conflicts,
        conflicts=tuple(conflicts),
        range_m=float(range_m),
        window_s=float(window_s),
        cell_m=float(cell_m),
        offsets_s={
            c.name: float(start - c.ground_truth.t.min())
            for c, start in zip(components, starts, strict=True)
        },
        shifts_s={c.name: float(c.shift_s) for c in components},
        ranges_m={c.name: float(r) for c, r in zip(components, ranges, strict=True)},
    )


@dataclass(frozen=True)
class _Pairs:
    """Conflicting pairs of pieces (one row each): t_lo, t_hi seconds on A's timeline (A's
    first pose at 0), x, y the midpoint of the two cells in cells x2, d2 their squared
    distance in cells."""

    t_lo: np.ndarray
    t_hi: np.ndarray
    x2: np.ndarray
    y2: np.ndarray
    d2: np.ndarray


def range_rows(first: np.ndarray, count: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Every row of the ranges first[k] .. first[k] + count[k] - 1, concatenated: (k, row)."""
    owner = np.repeat(np.arange(len(count)), count)
    within = np.arange(len(owner)) - np.repeat(np.cumsum(count) - count, count)
    return owner, first[owner] + within


def chunk_edges(sizes: np.ndarray, limit: int) -> list[int]:
    """Edges of consecutive groups of `sizes` holding about `limit` in all (an item larger
    than `limit` is a group of its own), so that expanding them bounds memory."""
    cum = np.cumsum(sizes)
    total = int(cum[-1]) if len(cum) else 0
    cuts = np.searchsorted(cum, np.arange(limit, total, limit), side="left") + 1
    return np.unique(np.concatenate([[0], cuts, [len(sizes)]])).astype(np.int64).tolist()


def _conflicting_pairs(
    a: Presence, b: Presence, *, offset_s: float, window_s: float, reach_cells: float
) -> _Pairs:
    """Pieces of A and B (sorted by start) in conflict; B's times are moved by `offset_s`
    onto A's timeline."""
    b0, b1 = b.t0 + offset_s, b.t1 + offset_s
    longest = float(np.max(b.t1 - b.t0)) if len(b) else 0.0
    # A B piece within a window of [a0, a1] starts in [a0 - window - longest, a1 + window].
    lo = np.searchsorted(b0, a.t0 - window_s - longest, side="left")
    hi = np.searchsorted(b0, a.t1 + window_s, side="right")
    found: list[tuple[np.ndarray, ...]] = []
    for first, last in itertools.pairwise(chunk_edges(hi - lo, _CHUNK_PAIRS)):
        ra, rb = range_rows(lo[first:last], hi[first:last] - lo[first:last])
        ra += first
        a0, a1, p0, p1 = a.t0[ra], a.t1[ra], b0[rb], b1[rb]
        di, dj = a.i[ra] - b.i[rb], a.j[ra] - b.j[rb]
        near = (np.maximum(p0 - a1, a0 - p1) <= window_s) & within_reach(di, dj, reach_cells)
        ra, rb, a0, a1, p0, p1 = ra[near], rb[near], a0[near], a1[near], p0[near], p1[near]
        later_start, earlier_end = np.maximum(a0, p0), np.minimum(a1, p1)
        found.append(
            (
                np.minimum(later_start, earlier_end),
                np.maximum(later_start, earlier_end),
                a.i[ra] + b.i[rb] + 1,
                a.j[ra] + b.j[rb] + 1,
                di[near] ** 2 + dj[near] ** 2,
            )
        )
    if not found:
        empty = np.empty(0)
        return _Pairs(empty, empty, empty.astype(np.int64), empty.astype(np.int64), empty)
    return _Pairs(*(np.concatenate(column) for column in zip(*found, strict=True)))


# --------------------------------------------------------------------------------------------
# From pairs to a readable list


def _merge(
    pairs: _Pairs,
    *,
    names: tuple[str, str],
    start_s: float,
    window_s: float,
    cell_m: float,
    range_m: float,
) -> list[Conflict]:
    """One pair of components' conflicting pairs as encounters.

    An *episode* is a run of pairs each starting within a window of the latest end before it
    (a continuous stretch of conflict). Its pairs are summed up per window of the common
    timeline (an *atom*: the earliest start, the latest end, the closest pair), and an
    episode's atoms form one conflict while their places stay within the range of the
    conflict's first place; a robot standing still beside the other is then one conflict
    however long, two robots moving together one conflict per range of way. The conflict's
    place is its closest pair's: the smallest distance between the cells, then the shortest
    time apart, then the earliest, then the smallest x, then y.
    """
    conflicts: list[Conflict] = []
    current: _Encounter | None = None
    for ep, t0, t1, x, y, closeness in _atoms(
        pairs, start_s=start_s, window_s=window_s, cell_m=cell_m
    ):
        if (
            current is not None
            and ep == current.episode
            and math.hypot(x - current.anchor[0], y - current.anchor[1]) <= range_m
        ):
            current.t1 = max(current.t1, t1)
            if closeness < current.closeness:  # an earlier atom wins a tie
                current.closeness, current.place = closeness, (x, y)
            continue
        if current is not None:
            conflicts.append(current.conflict(names))
        current = _Encounter(ep, t0, t1, (x, y), closeness, (x, y))
    if current is not None:
        conflicts.append(current.conflict(names))
    return conflicts


def _atoms(
    pairs: _Pairs, *, start_s: float, window_s: float, cell_m: float
) -> list[tuple[int, float, float, float, float, tuple[int, float]]]:
    """The pairs summed up per episode and window of the common timeline (see `_merge`), in
    time order: (episode, t0, t1, x, y, (squared distance in cells, time apart))."""
    if len(pairs.t_lo) == 0:
        return []
    t_lo, t_hi = pairs.t_lo + start_s, pairs.t_hi + start_s
    order = np.lexsort((pairs.y2, pairs.x2, t_hi, t_lo))
    t_lo, t_hi = t_lo[order], t_hi[order]
    x2, y2, d2 = pairs.x2[order], pairs.y2[order], pairs.d2[order]
    latest = np.maximum.accumulate(t_hi)
    episode = np.concatenate([[0], np.cumsum(t_lo[1:] > latest[:-1] + window_s)])
    atom_bin = np.floor(t_lo / window_s)
    new_atom = np.ones(len(t_lo), dtype=bool)
    new_atom[1:] = (episode[1:] != episode[:-1]) | (atom_bin[1:] != atom_bin[:-1])
    atom = np.cumsum(new_atom) - 1
    atom_starts = np.flatnonzero(new_atom)
    gap = t_hi - t_lo
    closest = np.lexsort((y2, x2, t_lo, gap, d2, atom))
    closest = closest[np.flatnonzero(np.diff(atom[closest], prepend=-1))]
    return list(
        zip(
            episode[atom_starts].tolist(),
            t_lo[atom_starts].tolist(),
            np.maximum.reduceat(t_hi, atom_starts).tolist(),
            (x2[closest] * (cell_m / 2)).tolist(),
            (y2[closest] * (cell_m / 2)).tolist(),
            zip(d2[closest].tolist(), gap[closest].tolist(), strict=True),
            strict=True,
        )
    )


@dataclass
class _Encounter:
    """A conflict being merged: its first place (`anchor`) and its closest atom's."""

    episode: int
    t0: float
    t1: float
    anchor: tuple[float, float]
    closeness: tuple[int, float]  # squared distance in cells, time apart (s)
    place: tuple[float, float]

    def conflict(self, names: tuple[str, str]) -> Conflict:
        return Conflict(names, self.t0, self.t1, self.place[0], self.place[1])


# --------------------------------------------------------------------------------------------
# What to draw


@dataclass(frozen=True, eq=False)
class ChartPath:
    """One component's path on the common timeline, thinned for drawing.

    t: (N,) seconds on the common timeline; xy: (N, 2) metres, GT frame; in_conflict: (N,)
    bool, whether a conflict of this component spans the point's time (or, thinned, the time
    of a pose the point stands for).
    """

    name: str
    t: np.ndarray
    xy: np.ndarray
    in_conflict: np.ndarray


@dataclass(frozen=True)
class ConsistencyChart:
    """Both (every) paths over time with the conflicts, arrays only: the portal draws it."""

    paths: tuple[ChartPath, ...]
    conflicts: tuple[Conflict, ...]


def consistency_chart(
    components: Sequence[Component], result: ConsistencyResult, *, max_points: int = 5_000
) -> ConsistencyChart:
    """The chart of `result`, which `check_consistency(components, ...)` returned."""
    starts = shifted_starts(components)
    paths = []
    for component, start in zip(components, starts, strict=True):
        gt = component.ground_truth
        order = np.argsort(gt.t, kind="stable")
        t = (gt.t[order] - gt.t.min()) + start
        marked = np.zeros(len(t) + 1, dtype=np.int64)
        for conflict in result.conflicts:
            if component.name in conflict.components:
                marked[np.searchsorted(t, conflict.t0, side="left")] += 1
                marked[np.searchsorted(t, conflict.t1, side="right")] -= 1
        in_conflict = np.cumsum(marked)[:-1] > 0
        stride = max(1, math.ceil(len(t) / max_points))
        kept = np.arange(0, len(t), stride)
        paths.append(
            ChartPath(
                name=component.name,
                t=frozen_array(t[kept]),
                xy=frozen_array(gt.xy[order][kept]),
                in_conflict=frozen_array(np.maximum.reduceat(in_conflict, kept), dtype=bool),
            )
        )
    return ConsistencyChart(paths=tuple(paths), conflicts=result.conflicts)
