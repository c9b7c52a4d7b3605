"""Interpolation of a trajectory at given timestamps.

x and y are interpolated linearly, theta along the shorter arc. Nothing is ever extrapolated:
a timestamp before the first or after the last pose is left out. By default every interval is
bridged, as the RAWSEEDS toolkit does; with `max_gap` an interval longer than that is not, and
the timestamps inside it are left out too. Either way the bridged gaps are reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scoring.engine.data import Trajectory
from scoring.engine.se2 import wrap

# An interval between two consecutive poses longer than this is a "gap": D4.1 asks for poses
# at the poseGT rate (50 Hz), so an estimate silent for more than a second has a hole there.
GAP_S = 1.0


@dataclass(frozen=True, eq=False)
class Sampled:
    """A trajectory sampled at the subset of query timestamps it covers.

    index: (M,) int64, which query timestamps were kept, increasing.
    t: (M,) float64 s; xy: (M, 2) m; theta: (M,) rad or None when the trajectory has none.
    bridged_gaps: intervals longer than GAP_S that some kept timestamp falls strictly inside.
    longest_bridged_gap_s: the longest interval any kept timestamp was interpolated across.
    refused: query timestamps inside the span but in an interval longer than max_gap.
    outside: query timestamps outside the trajectory's span.
    """

    index: np.ndarray
    t: np.ndarray
    xy: np.ndarray
    theta: np.ndarray | None
    bridged_gaps: int
    longest_bridged_gap_s: float
    refused: int
    outside: int

    def __len__(self) -> int:
        return len(self.t)

    @property
    def poses(self) -> np.ndarray:
        return np.column_stack([self.xy, self.theta])

    def coverage(self) -> dict[str, float | int]:
        return {
            "bridged_gaps": self.bridged_gaps,
            "longest_bridged_gap_s": self.longest_bridged_gap_s,
            "refused_in_gaps": self.refused,
            "outside_span": self.outside,
        }


def interpolate(
    trajectory: Trajectory, times: np.ndarray, *, max_gap: float | None = None
) -> Sampled:
    """Sample `trajectory` at `times` ((K,) float64 s, any order) without extrapolating."""
    times = np.asarray(times, dtype=np.float64)
    t = trajectory.t
    candidates = _inside(times, t[0], t[-1])
    query = times[candidates]
    if len(t) == 1:
        left = np.zeros(len(query), dtype=np.int64)
        right = left
        weight = np.zeros(len(query))
        interval = np.zeros(len(query))
    else:
        left = np.searchsorted(t, query, side="right")
        left -= 1
        np.clip(left, 0, len(t) - 2, out=left)
        right = left + 1
        t_left = t[left]
        interval = t[right] - t_left
        weight = query - t_left
        weight /= interval
    on_sample = (weight == 0.0) | (weight == 1.0)
    refused = 0
    index = candidates
    if isinstance(index, slice):
        index = np.arange(index.start, index.stop)
    if max_gap is not None:
        keep = on_sample | (interval <= max_gap)
        refused = int(np.count_nonzero(~keep))
        if refused:
            left, right, weight, interval = left[keep], right[keep], weight[keep], interval[keep]
            on_sample = on_sample[keep]
            index = index[keep]
    # By columns: x0 + w * (x1 - x0), each operation as on the (M, 2) rows, bit for bit.
    xy = np.empty((len(left), 2))
    for column in (0, 1):
        values = trajectory.xy[:, column]
        start = values[left]
        step = values[right]
        step -= start
        step *= weight
        step += start
        xy[:, column] = step
    theta = None
    if trajectory.theta is not None:
        th0, th1 = trajectory.theta[left], trajectory.theta[right]
        theta = wrap(th0 + weight * wrap(th1 - th0))
    bridging = ~on_sample
    gap_intervals = _distinct_count(left[bridging & (interval > GAP_S)])
    longest = float(interval[bridging].max()) if bridging.any() else 0.0
    return Sampled(
        index=index,
        t=times[index],
        xy=xy,
        theta=theta,
        bridged_gaps=gap_intervals,
        longest_bridged_gap_s=longest,
        refused=refused,
        outside=int(len(times) - len(query)),
    )


def _inside(times: np.ndarray, first: float, last: float) -> slice | np.ndarray:
    """Which of `times` lie in [first, last]: a slice when they increase (poseGT timestamps:
    two searches instead of two passes and a gather), else their indices."""
    if len(times) and np.all(times[1:] >= times[:-1]):
        start = int(np.searchsorted(times, first, side="left"))
        stop = int(np.searchsorted(times, last, side="right"))
        return slice(start, max(start, stop))
    return np.flatnonzero((times >= first) & (times <= last))


def _distinct_count(values: np.ndarray) -> int:
    """How many distinct values (N,) int64 holds. Not np.unique: it imports numpy.ma, a
    tenth of a second of every `python -m scoring ate`."""
    if not values.size:
        return 0
    ordered = np.sort(values)
    return 1 + int(np.count_nonzero(ordered[1:] != ordered[:-1]))
