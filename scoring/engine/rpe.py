"""RPE, the Relative Pose Error (D4.1, Kümmerle et al. 2009; recommended).

For each relation (t_i, t_j) with reference displacement δ^GT, the estimated displacement is
δ = x_i⁻¹ ⊕ x_j (no RT needed) and the error e = (δ^GT)⁻¹ ⊕ δ. Translational ||e.xy|| and
rotational |e.theta| are reported separately, each as the mean of squares (Eq. 5), the mean of
absolute values (Eq. 6) and the stats block. By default the relations are every consecutive
pair of poseGT poses (D4.1: "all the relative pairs of consecutive poses from the poseGT").
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scoring.engine.data import Origin, Relations, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.interpolate import interpolate
from scoring.engine.se2 import relative, wrap
from scoring.engine.stats import Stats, stats


@dataclass(frozen=True, eq=False)
class RPEResult:
    """RPE over the relations whose two timestamps the estimate covers.

    Per-relation arrays, (K,): t1, t2 (s), translation_errors (m), rotation_errors (rad).
    """

    translation: Stats
    rotation: Stats
    translation_mean_sq: float
    rotation_mean_sq: float
    relations_used: int
    relations_total: int
    scale: float
    t1: np.ndarray
    t2: np.ndarray
    translation_errors: np.ndarray
    rotation_errors: np.ndarray

    def summary(self) -> dict[str, object]:
        """The JSON `python -m scoring rpe` prints (rotation in radians)."""
        return {
            "translation": {
                **self.translation.to_dict(),
                "mean_sq": self.translation_mean_sq,
                "mean_abs": self.translation.mean,
            },
            "rotation": {
                **self.rotation.to_dict(),
                "mean_sq": self.rotation_mean_sq,
                "mean_abs": self.rotation.mean,
            },
            "relations_used": self.relations_used,
            "relations_total": self.relations_total,
            "scale": self.scale,
        }


def relations_from_ground_truth(ground_truth: Trajectory) -> Relations:
    """Every consecutive pair of poseGT poses as a relation (D4.1's default set)."""
    if ground_truth.theta is None:
        raise MeasureError(
            "RPE needs orientation, which this ground truth (positions only) does not have: "
            "give a relations file instead",
            file=ground_truth.name,
        )
    if len(ground_truth) < 2:
        raise MeasureError("RPE needs at least 2 ground-truth poses", file=ground_truth.name)
    poses = ground_truth.poses
    return Relations(
        t1=ground_truth.t[:-1],
        t2=ground_truth.t[1:],
        delta=relative(poses[:-1], poses[1:]),
        origin=Origin(name=ground_truth.name, line_of=ground_truth.origin.line_of),
    )


def rpe(
    estimate: Trajectory,
    relations: Relations,
    *,
    scale: float = 1.0,
    max_gap: float | None = None,
) -> RPEResult:
    """RPE of `estimate` over `relations`.

    scale: factor applied to the estimate's translations first (1 when the BS knows the scale;
    the ATE-fitted scale for monocular BSs). Relations with a timestamp outside the estimate's
    span (or inside a gap longer than max_gap, s) are left out and counted.
    """
    times, slot1, slot2 = _query_times(relations)
    sampled = interpolate(estimate, times, max_gap=max_gap)
    n = len(relations)
    position = np.full(len(times), -1, dtype=np.int64)
    position[sampled.index] = np.arange(len(sampled))
    position1, position2 = position[slot1], position[slot2]
    usable = (position1 >= 0) & (position2 >= 0)
    if not usable.any():
        raise MeasureError(
            f"no relation of {relations.name} has both its timestamps inside the estimate's "
            f"time span {estimate.t[0]:.6f}..{estimate.t[-1]:.6f}",
            file=estimate.name,
        )
    poses = sampled.poses * np.array([scale, scale, 1.0])
    first = poses[position1[usable]]
    second = poses[position2[usable]]
    error = relative(relations.delta[usable], relative(first, second))
    translation_errors = np.linalg.norm(error[:, :2], axis=1)
    rotation_errors = np.abs(wrap(error[:, 2]))
    return RPEResult(
        translation=stats(translation_errors, what="translational relation errors"),
        rotation=stats(rotation_errors, what="rotational relation errors"),
        translation_mean_sq=float(np.mean(translation_errors**2)),
        rotation_mean_sq=float(np.mean(rotation_errors**2)),
        relations_used=int(usable.sum()),
        relations_total=n,
        scale=float(scale),
        t1=relations.t1[usable],
        t2=relations.t2[usable],
        translation_errors=translation_errors,
        rotation_errors=rotation_errors,
    )


def _query_times(relations: Relations) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(Q,) the timestamps to sample the estimate at, and (K,) the slot of each relation's t1
    and t2 among them. Chained relations (each t1 the t2 before it: the poseGT's consecutive
    pairs) share their timestamps, so each is sampled once, in order; a sample depends on its
    timestamp only, so the errors are the same as sampling t1 and t2 apart."""
    t1, t2 = relations.t1, relations.t2
    n = len(t1)
    if n > 1 and np.array_equal(t1[1:], t2[:-1]):
        return np.append(t1, t2[-1]), np.arange(n), np.arange(1, n + 1)
    return np.concatenate([t1, t2]), np.arange(n), np.arange(n, 2 * n)
