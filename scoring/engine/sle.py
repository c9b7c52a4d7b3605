"""SLE, the Self-Localization Error (D4.1; recommended).

For each localization dataset of the same location and each of its kidnap timestamps, the BS
provides the trajectory its localization algorithm reconstructed in the map's frame (the frame
of the first pose of the SLAM dataset). It is moved into the GT frame with the BS's RT and
compared with that dataset's poseGT from the kidnap timestamp on, as for ATE. SLE = stats of the
translation errors and of the orientation errors over all runs, with a per-run table and the
share of the expected runs provided.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoring.engine.align import RT
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.interpolate import interpolate
from scoring.engine.se2 import wrap
from scoring.engine.stats import Stats, stats


@dataclass(frozen=True, eq=False)
class LocalizationRun:
    """One run: kidnap timestamp (s), the localization trajectory, its dataset's poseGT."""

    kidnap: float
    trajectory: Trajectory
    ground_truth: Trajectory
    dataset: str = ""


@dataclass(frozen=True, eq=False)
class SLEResult:
    """SLE pooled over runs; `runs` is the per-run table, `errors` the pooled (M,) array (m)."""

    translation: Stats
    rotation: Stats | None
    runs: list[dict[str, object]]
    runs_expected: int | None
    errors: np.ndarray
    rotation_errors: np.ndarray | None
    run_of_error: np.ndarray
    t: np.ndarray

    @property
    def runs_provided(self) -> int:
        return len(self.runs)

    def summary(self) -> dict[str, object]:
        """The JSON `python -m scoring sle` prints."""
        share = None
        if self.runs_expected:
            share = min(self.runs_provided / self.runs_expected, 1.0)
        return {
            "translation": self.translation.to_dict(),
            "rotation": self.rotation.to_dict() if self.rotation else None,
            "runs": self.runs,
            "runs_provided": self.runs_provided,
            "runs_expected": self.runs_expected,
            "runs_share": share,
        }


def sle(
    runs: Sequence[LocalizationRun],
    *,
    rt: RT,
    runs_expected: int | None = None,
    max_gap: float | None = None,
) -> SLEResult:
    """SLE of localization runs, each scored from its kidnap timestamp on against its poseGT."""
    if not runs:
        raise MeasureError("SLE needs at least one localization run")
    errors: list[np.ndarray] = []
    rotation_errors: list[np.ndarray] = []
    times: list[np.ndarray] = []
    run_index: list[np.ndarray] = []
    table: list[dict[str, object]] = []
    with_rotation = all(
        run.ground_truth.theta is not None and run.trajectory.theta is not None for run in runs
    )
    for number, run in enumerate(runs):
        gt = run.ground_truth
        after = np.flatnonzero(gt.t >= run.kidnap)
        sampled = interpolate(run.trajectory, gt.t[after], max_gap=max_gap)
        if len(sampled) == 0:
            raise MeasureError(
                f"the run kidnapped at {run.kidnap:.6f} covers no ground-truth timestamp of "
                f"{gt.name} after its kidnap",
                file=run.trajectory.name,
            )
        gt_rows = after[sampled.index]
        d = np.linalg.norm(rt.apply_points(sampled.xy) - gt.xy[gt_rows], axis=1)
        row: dict[str, object] = {
            "dataset": run.dataset,
            "kidnap": run.kidnap,
            "file": run.trajectory.name,
            "scored": len(d),
            "gt_poses_after_kidnap": len(after),
            "translation_mean": float(d.mean()),
            "translation_max": float(d.max()),
        }
        if with_rotation:
            heading = rt.apply_headings(sampled.theta)
            r = np.abs(wrap(heading - gt.theta[gt_rows]))
            rotation_errors.append(r)
            row["rotation_mean"] = float(r.mean())
        errors.append(d)
        times.append(sampled.t)
        run_index.append(np.full(len(d), number))
        table.append(row)
    pooled = np.concatenate(errors)
    pooled_rotation = np.concatenate(rotation_errors) if with_rotation else None
    return SLEResult(
        translation=stats(pooled, what="localization errors"),
        rotation=stats(pooled_rotation) if pooled_rotation is not None else None,
        runs=table,
        runs_expected=runs_expected,
        errors=pooled,
        rotation_errors=pooled_rotation,
        run_of_error=np.concatenate(run_index),
        t=np.concatenate(times),
    )
