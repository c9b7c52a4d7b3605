"""Reading a ground-truth file of each kind with the scoring engine's readers."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from groundtruth.models import GroundTruthKind
from scoring.engine import readers
from scoring.engine.data import Landmarks, Relations, Trajectory
from scoring.engine.errors import FormatError
from scoring.engine.timespan import covered_segments


@dataclass(frozen=True, eq=False)
class KidnapSet:
    """SLE kidnap timestamps of a dataset: t (N,) float64 Unix seconds, increasing."""

    t: np.ndarray
    name: str

    def __len__(self) -> int:
        return len(self.t)


Parsed = Landmarks | Trajectory | Relations | KidnapSet


def read_kidnaps(data: bytes, *, name: str) -> KidnapSet:
    """One kidnap timestamp per line (Unix seconds), strictly increasing."""
    table = readers.read_table(data, layouts=(readers.KIDNAPS_LAYOUT,), name=name)
    t = table.values[:, 0]
    repeated = np.flatnonzero(np.diff(t) <= 0)
    if repeated.size:
        row = int(repeated[0]) + 1
        raise table.error(row, f"timestamp {t[row]:.6f} does not increase")
    return KidnapSet(t=t.copy(), name=name)


def parse(kind: str, data: bytes, *, name: str) -> Parsed:
    """Parse `data` as a file of `kind`; raises FormatError with file and line."""
    if kind == GroundTruthKind.CORNERS:
        return readers.read_landmarks(data, name=name)
    if kind == GroundTruthKind.POSE:
        return readers.read_ground_truth(data, name=name)
    if kind == GroundTruthKind.RELATIONS:
        return readers.read_relations(data, name=name)
    if kind == GroundTruthKind.KIDNAPS:
        return read_kidnaps(data, name=name)
    raise FormatError(f"unknown ground-truth kind {kind!r}", file=name, line=1)


def summarize(parsed: Parsed) -> dict[str, object]:
    """What a version holds, for its page: counts and spans.

    A poseGT's span (start, end: Unix s) and covered segments ([first, last, poses] runs,
    scoring.engine.timespan) are what the checks before submit read: stored here once, so
    that no check parses the file.
    """
    if isinstance(parsed, Landmarks):
        xy = np.asarray(parsed.xy)
        return {
            "corners": len(parsed),
            "x_range": [float(xy[:, 0].min()), float(xy[:, 0].max())],
            "y_range": [float(xy[:, 1].min()), float(xy[:, 1].max())],
        }
    if isinstance(parsed, Trajectory):
        return {
            "poses": len(parsed),
            "format": parsed.kind,
            "start": float(parsed.t[0]),
            "end": float(parsed.t[-1]),
            "orientation": parsed.has_orientation,
            "segments": [list(segment) for segment in covered_segments(parsed.t)],
        }
    if isinstance(parsed, Relations):
        return {"relations": len(parsed)}
    return {"kidnaps": len(parsed), "timestamps": [float(t) for t in parsed.t]}
