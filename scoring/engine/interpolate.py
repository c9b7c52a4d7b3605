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
    inside = (times >= t[0]) & (times <= t[-1])
    candidates = np.flatnonzero(inside)
    query = times[candidates]
    if len(t) == 1:
        left = np.zeros(len(query), dtype=np.int64)
        right = left
        weight = np.zeros(len(query))
        interval = np.zeros(len(query))
    else:
        left = np.clip(np.searchsorted(t, query, side="right") - 1, 0, len(t) - 2)
        right = left + 1
        interval = t[right] - t[left]
        weight = (query - t[left]) / interval
    on_sample = (weight == 0.0) | (weight == 1.0)
    keep = np.ones(len(query), dtype=bool)
    if max_gap is not None:
        keep = on_sample | (interval <= max_gap)
    refused = int(np.count_nonzero(~keep))
    left, right, weight, interval = left[keep], right[keep], weight[keep], interval[keep]
    index = candidates[keep]
    xy0, xy1 = trajectory.xy[left], trajectory.xy[right]
    xy = xy0 + weight[:, None] * (xy1 - xy0)
    theta = None
    if trajectory.theta is not None:
        th0, th1 = trajectory.theta[left], trajectory.theta[right]
        theta = wrap(th0 + weight * wrap(th1 - th0))
    bridging = ~on_sample[keep]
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
        outside=int(len(times) - len(candidates)),
    )


def _distinct_count(values: np.ndarray) -> int:
    """How many distinct values (N,) int64 holds. Not np.unique: it imports numpy.ma, a
    tenth of a second of every `python -m scoring ate`."""
    if not values.size:
        return 0
    ordered = np.sort(values)
    return 1 + int(np.count_nonzero(ordered[1:] != ordered[:-1]))
