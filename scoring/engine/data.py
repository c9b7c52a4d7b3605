"""The engine's inputs as immutable arrays.

Every container copies what it is given and marks its arrays read-only, so no measure can
change a caller's data in place. Each remembers where it came from (`Origin`), so that an
error found later (an unknown id, a pose outside the ground truth) still names file and line.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np


def frozen_array(
    values: object, *, dtype: type = np.float64, ndim: int | None = None
) -> np.ndarray:
    """A read-only copy of `values`."""
    array = np.array(values, dtype=dtype, copy=True)
    if ndim is not None and array.ndim != ndim:
        raise ValueError(f"expected a {ndim}-D array, got shape {array.shape}")
    array.setflags(write=False)
    return array


def _row_is_line(row: int) -> int:
    return row + 1


@dataclass(frozen=True)
class Origin:
    """Where a container came from: a file name and how its rows map to 1-based file lines."""

    name: str = "<memory>"
    line_of: Callable[[int], int] = field(default=_row_is_line, repr=False, compare=False)


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Timed planar poses or positions.

    t: (N,) float64, seconds (Unix time for datasets; kept as read, nothing subtracted).
    xy: (N, 2) float64, metres.
    theta: (N,) float64, radians wrapped to (-pi, pi]; None for position-only ground truth (GPS).
    xy_std: (N, 2) float64, metres, standard deviations of x and y where the source gives them.
    """

    t: np.ndarray
    xy: np.ndarray
    theta: np.ndarray | None = None
    xy_std: np.ndarray | None = None
    origin: Origin = field(default_factory=Origin)
    kind: str = "trajectory"

    def __post_init__(self) -> None:
        object.__setattr__(self, "t", frozen_array(self.t, ndim=1))
        object.__setattr__(self, "xy", frozen_array(self.xy, ndim=2))
        if self.theta is not None:
            object.__setattr__(self, "theta", frozen_array(self.theta, ndim=1))
        if self.xy_std is not None:
            object.__setattr__(self, "xy_std", frozen_array(self.xy_std, ndim=2))
        n = len(self.t)
        if self.xy.shape != (n, 2):
            raise ValueError(f"xy has shape {self.xy.shape}, expected ({n}, 2)")
        if self.theta is not None and self.theta.shape != (n,):
            raise ValueError(f"theta has shape {self.theta.shape}, expected ({n},)")
        if self.xy_std is not None and self.xy_std.shape != (n, 2):
            raise ValueError(f"xy_std has shape {self.xy_std.shape}, expected ({n}, 2)")

    def __len__(self) -> int:
        return len(self.t)

    @property
    def name(self) -> str:
        return self.origin.name

    @property
    def has_orientation(self) -> bool:
        return self.theta is not None

    @property
    def poses(self) -> np.ndarray:
        """(N, 3) float64: x, y (m), theta (rad). Position-only trajectories have no poses."""
        if self.theta is None:
            raise ValueError(f"{self.name} has positions only, no orientation")
        return np.column_stack([self.xy, self.theta])


@dataclass(frozen=True, eq=False)
class Relations:
    """Reference relative displacements for RPE.

    t1, t2: (N,) float64, seconds; t2 may precede t1.
    delta: (N, 3) float64: the motion from the pose at t1 to the pose at t2, expressed in the
    frame of the pose at t1 (x, y metres; theta radians, wrapped to (-pi, pi]).
    """

    t1: np.ndarray
    t2: np.ndarray
    delta: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "t1", frozen_array(self.t1, ndim=1))
        object.__setattr__(self, "t2", frozen_array(self.t2, ndim=1))
        object.__setattr__(self, "delta", frozen_array(self.delta, ndim=2))

    def __len__(self) -> int:
        return len(self.t1)

    @property
    def name(self) -> str:
        return self.origin.name


@dataclass(frozen=True, eq=False)
class Landmarks:
    """Point features of a map: mappingGT corners or a BS's reconstructed features.

    ids: (N,) int64, unique. xy: (N, 2) float64, metres.
    """

    ids: np.ndarray
    xy: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ids", frozen_array(self.ids, dtype=np.int64, ndim=1))
        object.__setattr__(self, "xy", frozen_array(self.xy, ndim=2))

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def name(self) -> str:
        return self.origin.name


@dataclass(frozen=True, eq=False)
class Associations:
    """Pairs (mappingGT corner id, reconstructed feature id); each id appears once.

    gt_ids, rec_ids: (N,) int64.
    """

    gt_ids: np.ndarray
    rec_ids: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "gt_ids", frozen_array(self.gt_ids, dtype=np.int64, ndim=1))
        object.__setattr__(self, "rec_ids", frozen_array(self.rec_ids, dtype=np.int64, ndim=1))

    def __len__(self) -> int:
        return len(self.gt_ids)

    @property
    def name(self) -> str:
        return self.origin.name


@dataclass(frozen=True, eq=False)
class RecLog:
    """The REC running-time file.

    t: (N,) float64, seconds of dataset time from the dataset's start, strictly increasing.
    running_time: (N,) float64, seconds of computation up to t, non-decreasing.
    dataset_start: the dataset's start (Unix s) subtracted from the file's timestamps, which
    were in the dataset's Unix time; None when the file counted from the start (D4.1).
    """

    t: np.ndarray
    running_time: np.ndarray
    origin: Origin = field(default_factory=Origin)
    dataset_start: float | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "t", frozen_array(self.t, ndim=1))
        object.__setattr__(self, "running_time", frozen_array(self.running_time, ndim=1))

    def __len__(self) -> int:
        return len(self.t)

    @property
    def name(self) -> str:
        return self.origin.name


@dataclass(frozen=True, eq=False)
class Segments:
    """Map segments (walls) of a BS's map, before corners are derived from them.

    ends: (N, 2, 2) float64: for each segment its two end points (x, y) in metres, already
    projected on the floor when the file gave 3D points.
    """

    ends: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ends", frozen_array(self.ends, ndim=3))

    def __len__(self) -> int:
        return len(self.ends)

    @property
    def name(self) -> str:
        return self.origin.name
