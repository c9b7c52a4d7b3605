"""Writers for every file format the readers accept (DESIGN.md), read back by
scoring.engine.readers; fast enough for a one-hour dataset."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from scoring.engine.data import Associations, Landmarks, RecLog, Relations, Trajectory

PathLike = str | os.PathLike[str]

# Writers format this many rows per string operation: one C-level `%` per chunk, bounded memory.
_WRITE_CHUNK_ROWS = 50_000
# The poseGT covariance written when a trajectory gives none: 3 mm in x and y, 4 mrad in theta.
DEFAULT_GT_STD = (0.003, 0.003, 0.004)


def _write_table(
    path: PathLike, columns: Sequence[np.ndarray], formats: Sequence[str], delimiter: str
) -> Path:
    """Write columns (each (N,): numbers, ints exact below 2**53, or id text) as text, one `%`
    format per chunk.

    A whole chunk is one format string applied to one tuple: the formatting runs in C, with no
    Python loop over lines, and memory stays bounded for files of any length.
    """
    arrays = [np.asarray(column) for column in columns]
    if any(array.dtype.kind in "UO" for array in arrays):
        table = np.empty((len(arrays[0]), len(arrays)), dtype=object)
        for index, array in enumerate(arrays):
            table[:, index] = array if array.dtype.kind in "UO" else array.astype(np.float64)
    else:
        table = np.column_stack([array.astype(np.float64) for array in arrays])
    line = delimiter.join(formats) + "\n"
    path = Path(path)
    with path.open("w", encoding="utf-8", newline="\n") as out:
        for start in range(0, len(table), _WRITE_CHUNK_ROWS):
            chunk = table[start : start + _WRITE_CHUNK_ROWS]
            out.write((line * len(chunk)) % tuple(chunk.ravel().tolist()))
    return path


def _poses_of(trajectory: Trajectory) -> np.ndarray:
    if trajectory.theta is None:
        raise ValueError(f"{trajectory.name} has positions only: this format needs theta")
    return trajectory.poses


def write_trajectory(path: PathLike, trajectory: Trajectory) -> Path:
    """`t, x, y, theta`, comma separated, 6 decimals, like RAWSEEDS GT-extended and BS files."""
    poses = _poses_of(trajectory)
    return _write_table(path, [trajectory.t, *poses.T], ["%.6f"] * 4, ", ")


def write_groundtruth_csv(
    path: PathLike, trajectory: Trajectory, *, covariance: np.ndarray | None = None
) -> Path:
    """RAWSEEDS `SESSION-GROUNDTRUTH.csv`: `t,x,y,theta` then the 3×3 covariance of (x, y,
    theta), row-major: 13 comma-separated columns.

    covariance: (N, 3, 3) or (3, 3) (m², m·rad, rad²); when None, diagonal from the
    trajectory's xy_std (or DEFAULT_GT_STD) and DEFAULT_GT_STD's theta.
    """
    poses = _poses_of(trajectory)
    n = len(trajectory)
    if covariance is None:
        std = np.tile(np.asarray(DEFAULT_GT_STD), (n, 1))
        if trajectory.xy_std is not None:
            std[:, :2] = trajectory.xy_std
        covariance = np.einsum("ni,ij->nij", std**2, np.eye(3))
    covariance = np.broadcast_to(np.asarray(covariance, dtype=np.float64), (n, 3, 3))
    formats = ["%.6f"] * 4 + ["%.9f"] * 9  # variances of mm² need more than 6 decimals
    return _write_table(path, [trajectory.t, *poses.T, *covariance.reshape(n, 9).T], formats, ",")


def write_tum(path: PathLike, trajectory: Trajectory) -> Path:
    """TUM `t x y z qx qy qz qw`, single spaces (as evo requires): z = 0, the yaw quaternion."""
    poses = _poses_of(trajectory)
    half = poses[:, 2] / 2.0
    zero = np.zeros(len(trajectory))
    columns = [trajectory.t, poses[:, 0], poses[:, 1], zero, zero, zero, np.sin(half), np.cos(half)]
    return _write_table(path, columns, ["%.6f"] * 4 + ["%.9f"] * 4, " ")


def write_landmarks(path: PathLike, landmarks: Landmarks) -> Path:
    """`id x y`: mappingGT corners or BS features (item 10)."""
    return _write_table(path, [landmarks.ids, *landmarks.xy.T], ["%s", "%.6f", "%.6f"], " ")


def write_associations(path: PathLike, associations: Associations) -> Path:
    """`gt_id rec_id` (item 11)."""
    return _write_table(path, [associations.gt_ids, associations.rec_ids], ["%s", "%s"], " ")


def write_relations(path: PathLike, relations: Relations) -> Path:
    """RAWSEEDS `SESSION.relations`: `t1 t2 x y z roll pitch yaw`, 8 space-separated columns."""
    zero = np.zeros(len(relations))
    columns = [relations.t1, relations.t2, *relations.delta[:, :2].T, zero, zero, zero]
    columns.append(relations.delta[:, 2])
    return _write_table(path, columns, ["%.6f"] * 8, " ")


def write_rec(path: PathLike, log: RecLog) -> Path:
    """REC `timestamp running_time`, seconds from the dataset's start."""
    return _write_table(path, [log.t, log.running_time], ["%.6f", "%.6f"], " ")
