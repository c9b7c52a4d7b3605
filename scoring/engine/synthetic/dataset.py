"""A whole synthetic dataset and BS, written into a folder."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from pathlib import Path

from scoring.engine.align import RT
from scoring.engine.rpe import relations_from_ground_truth
from scoring.engine.synthetic.estimates import EstimateKind, simulated_estimate
from scoring.engine.synthetic.maps import features_for
from scoring.engine.synthetic.paths import cut_gaps, ground_truth_path
from scoring.engine.synthetic.plan import FloorPlan, floor_plan_corners
from scoring.engine.synthetic.rec import rec_log
from scoring.engine.synthetic.writers import (
    PathLike,
    write_associations,
    write_groundtruth_csv,
    write_landmarks,
    write_rec,
    write_relations,
    write_trajectory,
    write_tum,
)


@dataclass(frozen=True)
class DatasetFiles:
    """The files `generate_dataset` wrote, and the true RT of its estimate."""

    gt_csv: Path  # poseGT `t, x, y, theta` (like GT-extended)
    gt_groundtruth_csv: Path  # the same poses as a 13-column GROUNDTRUTH file
    gt_tum: Path
    estimate_csv: Path  # BS trajectory `t, x, y, theta` (item 13)
    estimate_tum: Path
    corners: Path  # mappingGT `id x y`
    features: Path  # BS map `id x y` (item 10)
    associations: Path  # `gt_id rec_id` (item 11)
    rec: Path
    relations: Path  # consecutive poseGT pairs, `t1 t2 x y z roll pitch yaw`
    rt: RT

    def paths(self) -> dict[str, Path]:
        """Every file by field name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "rt"}


def generate_dataset(
    folder: PathLike,
    *,
    duration_s: float = 600.0,
    gt_rate_hz: float = 50.0,
    estimate_rate_hz: float = 75.0,
    n_associations: int = 200,
    seed: int = 0,
    kind: EstimateKind = EstimateKind.LASER_SLAM,
    gaps: int = 0,
) -> DatasetFiles:
    """Write a complete synthetic dataset and BS into `folder` (created if missing).

    The plan is the smallest with enough corners for `n_associations` (features_for's default
    10% missing included). Files: gt.csv, gt-groundtruth.csv, gt.tum, estimate.csv,
    estimate.tum, corners.txt, features.txt, associations.txt, rec.csv, gt.relations.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    plan = FloorPlan.sized_for(math.ceil(n_associations / 0.9) + 1)
    corners = floor_plan_corners(plan)
    path = ground_truth_path(duration_s=duration_s, rate_hz=gt_rate_hz, seed=seed, plan=plan)
    estimate = simulated_estimate(path, rate_hz=estimate_rate_hz, kind=kind, seed=seed + 1)
    gt = cut_gaps(path, gaps=gaps, seed=seed + 2) if gaps else path
    features, associations = features_for(
        corners, rt=estimate.rt, seed=seed + 3, n_associations=n_associations
    )
    log = rec_log(duration_s, exponent=1.05, realtime_factor=0.4, seed=seed + 4)
    return DatasetFiles(
        gt_csv=write_trajectory(folder / "gt.csv", gt),
        gt_groundtruth_csv=write_groundtruth_csv(folder / "gt-groundtruth.csv", gt),
        gt_tum=write_tum(folder / "gt.tum", gt),
        estimate_csv=write_trajectory(folder / "estimate.csv", estimate.trajectory),
        estimate_tum=write_tum(folder / "estimate.tum", estimate.trajectory),
        corners=write_landmarks(folder / "corners.txt", corners),
        features=write_landmarks(folder / "features.txt", features),
        associations=write_associations(folder / "associations.txt", associations),
        rec=write_rec(folder / "rec.csv", log),
        relations=write_relations(folder / "gt.relations", relations_from_ground_truth(gt)),
        rt=estimate.rt,
    )
