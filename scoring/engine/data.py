"""The engine's inputs as immutable arrays.

Every container copies what it is given and marks its arrays read-only, so no measure can
change a caller's data in place. Each remembers where it came from (`Origin`), so that an
error found later (an unknown id, a pose outside the ground truth) still names file and line.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass, field
from decimal import Decimal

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


# A decimal number as the readers accept one (ASCII only: `1_000` and `٣` are text); the
# digits after the point only after a point, so that a long run of digits is not split in n
# ways (n² backtracking), as in readers/text.py.
_DECIMAL = re.compile(r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?\Z")
# An integer-valued number with more digits than this is kept as written (`1e999999`).
_MAX_ID_DIGITS = 40


def _canonical_id(token: str) -> str:
    if not _DECIMAL.match(token):
        return token
    number = Decimal(token)
    if number.adjusted() >= _MAX_ID_DIGITS or number != number.to_integral_value():
        return token
    return str(int(number))


def _is_ascii(strings: np.ndarray) -> np.ndarray:
    width = strings.dtype.itemsize // 4
    if width == 0:
        return np.ones(len(strings), dtype=bool)
    return strings.view(np.uint32).reshape(len(strings), width).max(axis=1) < 128


def id_array(values: object) -> np.ndarray:
    """(N,) read-only str array of landmark ids (corners, features, associations).

    An id is a token (DESIGN.md): any text without whitespace or control characters, compared
    as written (`c12` is not `C12`, `2.5` is not `2.50`), except that a decimal number with
    an integer value is written as that integer: `7`, `7.0`, `+7`, `007` and `7e0` are all the
    id `7`, so numeric ids compare as the numbers they are. Integer and float arrays (ids made
    by code) become their integer text the same way.
    """
    array = np.asarray(values)
    if array.ndim != 1:
        raise ValueError(f"expected a 1-D array of ids, got shape {array.shape}")
    if array.dtype.kind in "iub":
        out = array.astype(np.int64).astype(str)
    elif array.dtype.kind == "f":
        integral = np.isfinite(array) & (array == np.round(array)) & (np.abs(array) < 2.0**63)
        ints = np.where(integral, array, 0.0).astype(np.int64).astype(str)
        out = np.where(integral, ints, array.astype(str))
    else:
        out = array.astype(str)
        if out.size:
            # Vectorised for plain digits (the common case); only tokens that start like a
            # number and are not plain digits go through Decimal, one by one.
            digits = np.char.isdigit(out) & _is_ascii(out)
            padded = digits & np.char.startswith(out, "0") & (np.char.str_len(out) > 1)
            if padded.any():
                stripped = np.char.lstrip(out[padded], "0")
                out[padded] = np.where(stripped == "", "0", stripped)
            starts = out.astype("U1")
            maybe = ~digits & np.isin(starts, list("+-.0123456789"))
            rows = np.flatnonzero(maybe)
            if rows.size:
                changed = [_canonical_id(str(token)) for token in out[rows]]
                out = out.astype(object)  # a canonical integer may be longer than the token
                out[rows] = changed
                out = out.astype(str)
    if out.dtype.kind != "U":
        out = out.astype(str)
    out = out.copy()
    out.setflags(write=False)
    return out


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

    ids: (N,) str, unique tokens (`id_array`). xy: (N, 2) float64, metres.
    """

    ids: np.ndarray
    xy: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "ids", id_array(self.ids))
        object.__setattr__(self, "xy", frozen_array(self.xy, ndim=2))

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def name(self) -> str:
        return self.origin.name


@dataclass(frozen=True, eq=False)
class Associations:
    """Pairs (mappingGT corner id, reconstructed feature id); each id appears once.

    gt_ids, rec_ids: (N,) str tokens (`id_array`).
    """

    gt_ids: np.ndarray
    rec_ids: np.ndarray
    origin: Origin = field(default_factory=Origin)

    def __post_init__(self) -> None:
        object.__setattr__(self, "gt_ids", id_array(self.gt_ids))
        object.__setattr__(self, "rec_ids", id_array(self.rec_ids))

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
