"""Time spans: a dataset's, its poseGT's, an estimate's, and what can never be scored.

RAWSEEDS timestamps are Unix seconds (the dataset's own clock). A BS trajectory whose
timestamps count from 0 shares no instant with the poseGT, and its ATE fails on the worker
long after the researcher has gone. These checks run before submit, in the portal (form and
API) and in `rawseeds-portal validate`: every message comes from here, so that the three say
exactly the same thing.

A poseGT is summarised by its covered segments, `(first, last, count)`: maximal runs of
timestamps no more than `GAP_S` apart. From them the number of poseGT timestamps inside any
interval has an upper bound (exact for segments wholly inside or outside it); a BS is refused
only when even that bound is below what ATE needs, so the check never refuses what the
worker would score.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoring.engine.interpolate import GAP_S

Segment = tuple[float, float, int]


@dataclass(frozen=True)
class Span:
    """A closed interval of time: start ≤ end, seconds (Unix or from a dataset's start)."""

    start: float
    end: float

    def __str__(self) -> str:
        return f"{self.start:.6f} … {self.end:.6f}"

    def overlaps(self, other: Span) -> bool:
        return self.start <= other.end and other.start <= self.end

    @classmethod
    def of(cls, t: np.ndarray) -> Span:
        """The span of increasing timestamps t: (N,) float64, N ≥ 1."""
        return cls(float(t[0]), float(t[-1]))

    @classmethod
    def union(cls, spans: Sequence[Span]) -> Span | None:
        if not spans:
            return None
        return cls(min(s.start for s in spans), max(s.end for s in spans))


def covered_segments(t: np.ndarray, *, gap: float = GAP_S) -> list[Segment]:
    """Maximal runs of t ((N,) float64 s, increasing, N ≥ 1) with steps ≤ gap: (first, last, n)."""
    t = np.asarray(t, dtype=np.float64)
    breaks = np.flatnonzero(np.diff(t) > gap)
    starts = np.concatenate([[0], breaks + 1])
    ends = np.concatenate([breaks, [len(t) - 1]])
    return [
        (float(t[s]), float(t[e]), int(e - s + 1))
        for s, e in zip(starts.tolist(), ends.tolist(), strict=True)
    ]


def timestamps_inside_at_most(segments: Sequence[Segment], span: Span) -> int:
    """An upper bound of the segments' timestamps inside `span` (exact unless one is cut).

    A cut segment counts whole, except where it only touches the span at one instant: there
    it holds at most one timestamp (they increase strictly).
    """
    if not segments:
        return 0
    table = np.asarray(segments, dtype=np.float64).reshape(-1, 3)
    first, last, count = table[:, 0], table[:, 1], table[:, 2]
    touching = (first <= span.end) & (last >= span.start)
    instant = np.minimum(last, span.end) == np.maximum(first, span.start)
    return int(np.where(instant, np.minimum(count, 1), count)[touching].sum())


@dataclass(frozen=True)
class PoseCover:
    """One poseGT source of a dataset as the checks see it (no file read)."""

    source: str  # the PoseSource value: groundtruth, gps, extended
    label: str  # how pages name it, e.g. "GT-extended"
    span: Span
    segments: tuple[Segment, ...]


def estimate_time_problems(
    *,
    estimate: Span,
    dataset: str,
    dataset_span: Span | None,
    headline: PoseCover | None,
    minimum: int,
) -> list[str]:
    """Why a trajectory (item 13) can never get an ATE; empty when it may.

    Reasons, to be shown after the file's name (`name: reason`, as every file error).
    `dataset_span` None (no poseGT yet) checks nothing here: the BP instance's own check says
    it. `headline`: the poseGT the mandatory ATE is scored against; `minimum`: the GT
    timestamps its span must hold (`ate.ate_min_ground_truth_poses`).
    """
    if dataset_span is None:
        return []
    if not estimate.overlaps(dataset_span):
        return [
            f"its timestamps span {estimate} s, but the dataset {dataset} spans "
            f"{dataset_span} s: timestamps are expected in the dataset's Unix seconds, "
            f"{dataset_span}"
        ]
    if headline is None:
        return []
    if timestamps_inside_at_most(headline.segments, estimate) < minimum:
        return [
            f"fewer than {minimum} ground-truth timestamps of the poseGT "
            f"({headline.label}, {headline.span} s) fall inside its time span {estimate} s: "
            "ATE could not be computed"
        ]
    return []


def missing_pose_ground_truth(*, instance: str, dataset: str) -> str:
    """ATE is mandatory (D4.1) and needs a poseGT the dataset does not have yet."""
    return (
        f"{instance}: the dataset {dataset} has no poseGT yet, and ATE (mandatory) needs one: "
        "a BS of this BP instance cannot be scored until a curator stores it"
    )


def missing_corner_list(*, instance: str, location: str) -> str:
    """ME, where mandatory, needs the location's mappingGT corner list."""
    return (
        f"{instance}: the location {location} has no mappingGT corner list yet, and ME "
        "(mandatory for this BP) needs one: a BS of this BP instance cannot be scored until a "
        "curator stores it"
    )
