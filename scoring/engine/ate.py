"""ATE, the Absolute Trajectory Error (D4.1; mandatory).

Move the trajectory into the GT frame with RT; at every poseGT timestamp inside the
trajectory's time span interpolate the estimate and take d_j = ||trans(x_j) − trans(x_j^GT)||.
ATE = stats(d). Beside it: the orientation error stats (when the GT has orientation), the
coverage, the mean GT standard deviation of the poses used (when the GT gives one, as RTK-GPS
does), and the per-instant arrays the portal plots and offers for download.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scoring.engine.align import (
    MIN_FIT_PAIRS,
    RT,
    Fit,
    RTSource,
    ScaleMode,
    distances,
    fit_sampled,
    fit_trajectory,
)
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.interpolate import Sampled, interpolate
from scoring.engine.se2 import wrap
from scoring.engine.stats import Stats, stats


@dataclass(frozen=True, eq=False)
class ATEResult:
    """ATE of one trajectory against one poseGT.

    Per-instant arrays, all (M,) or (M, 2), one row per scored GT timestamp:
    t (s), errors (m), rotation_errors (rad, |wrapped difference|; None without GT
    orientation), estimate_xy and ground_truth_xy (m, GT frame).
    """

    translation: Stats
    rotation: Stats | None
    rt: RT
    fit: Fit | None
    fit_interval: tuple[float, float] | None
    coverage: dict[str, float | int]
    gt_std_mean: dict[str, float] | None
    t: np.ndarray
    errors: np.ndarray
    rotation_errors: np.ndarray | None
    estimate_xy: np.ndarray
    ground_truth_xy: np.ndarray

    @property
    def vector(self) -> tuple[float, float | None, float | None, float | None]:
        return self.translation.vector

    def summary(self) -> dict[str, object]:
        """The JSON `python -m scoring ate` prints (and the portal stores)."""
        result: dict[str, object] = {
            "translation": self.translation.to_dict(),
            "rotation": self.rotation.to_dict() if self.rotation else None,
            "rt": self.rt.to_dict(),
            "coverage": self.coverage,
        }
        if self.fit is not None:
            fit = self.fit.to_dict()
            fit.pop("rt")
            fit["interval"] = list(self.fit_interval) if self.fit_interval else None
            result["alignment"] = fit
        if self.gt_std_mean is not None:
            result["gt_std_mean"] = self.gt_std_mean
        return result

    def per_instant(self) -> np.ndarray:
        """(M, 2): `timestamp d_j`, the file D4.1 asks to be provided with the BS."""
        return np.column_stack([self.t, self.errors])


def ate_min_ground_truth_poses(rt_source: RTSource) -> int:
    """The poseGT timestamps the estimate's span must hold for `ate` to give a result.

    Fitting RT to the poseGT needs MIN_FIT_PAIRS of them; a given RT (a value, or a fit to
    the corners) needs one to score.
    """
    return MIN_FIT_PAIRS if rt_source is RTSource.FIT_TRAJECTORY else 1


def ate(
    estimate: Trajectory,
    ground_truth: Trajectory,
    *,
    rt: RT | None = None,
    fit_interval: tuple[float, float] | None = None,
    scale: ScaleMode = ScaleMode.KNOWN,
    max_gap: float | None = None,
) -> ATEResult:
    """ATE of `estimate` (BS frame) against `ground_truth` (GT frame).

    rt: the RT to apply; None fits it to the poseGT (over `fit_interval` when given, with a
    scale when `scale` is UNKNOWN). GT poses outside the estimate's time span are left out,
    as the RAWSEEDS toolkit does; with max_gap (s) so are those inside longer estimate gaps.
    """
    fit = None
    if rt is None and fit_interval is not None:
        fit = fit_trajectory(
            estimate, ground_truth, interval=fit_interval, scale=scale, max_gap=max_gap
        )
        rt = fit.rt
    sampled = interpolate(estimate, ground_truth.t, max_gap=max_gap)
    if rt is None:
        # The fit over the whole poseGT uses the very poses scored: one sampling for both.
        if len(sampled) < MIN_FIT_PAIRS:
            raise MeasureError(
                f"fewer than {MIN_FIT_PAIRS} ground-truth timestamps fall inside the "
                "estimate's time span",
                file=estimate.name,
            )
        fit = fit_sampled(sampled, ground_truth, _gt_rows(sampled, ground_truth), scale=scale)
        rt = fit.rt
    if len(sampled) == 0:
        raise MeasureError(
            f"no ground-truth timestamp of {ground_truth.name} falls inside the estimate's "
            f"time span {estimate.t[0]:.6f}..{estimate.t[-1]:.6f}",
            file=estimate.name,
        )
    estimate_xy = rt.apply_points(sampled.xy)
    gt_xy = ground_truth.xy[sampled.index]
    errors = distances(estimate_xy, gt_xy)
    rotation_errors = _rotation_errors(sampled, ground_truth, rt)
    rotation = None
    if rotation_errors is not None:
        rotation = stats(rotation_errors, what="orientation errors")
    gt_std_mean = None
    if ground_truth.xy_std is not None:
        used = ground_truth.xy_std[sampled.index]
        gt_std_mean = {"x": float(used[:, 0].mean()), "y": float(used[:, 1].mean())}
    return ATEResult(
        translation=stats(errors, what="translation errors"),
        rotation=rotation,
        rt=rt,
        fit=fit,
        fit_interval=fit_interval,
        coverage=_coverage(sampled, ground_truth),
        gt_std_mean=gt_std_mean,
        t=sampled.t,
        errors=errors,
        rotation_errors=rotation_errors,
        estimate_xy=estimate_xy,
        ground_truth_xy=gt_xy,
    )


def _gt_rows(sampled: Sampled, ground_truth: Trajectory) -> np.ndarray:
    """(M,) the poseGT row of each pose sampled at the poseGT's own timestamps: the row it
    was sampled at, or, should timestamps repeat, the first row holding it (as
    `fit_trajectory`'s search finds)."""
    t = ground_truth.t
    if np.all(t[1:] > t[:-1]):
        return sampled.index
    return np.searchsorted(t, sampled.t)


def _rotation_errors(sampled: Sampled, ground_truth: Trajectory, rt: RT) -> np.ndarray | None:
    """(M,) rad, |heading error| at each scored instant; None when either has no theta."""
    if ground_truth.theta is None or sampled.theta is None:
        return None
    heading = rt.apply_headings(sampled.theta)
    return np.abs(wrap(heading - ground_truth.theta[sampled.index]))


def _coverage(sampled: Sampled, ground_truth: Trajectory) -> dict[str, float | int]:
    """How much of the poseGT was scored, and the estimate's gaps bridged."""
    return {
        "gt_poses": len(ground_truth),
        "scored": len(sampled),
        "share": len(sampled) / len(ground_truth),
        **sampled.coverage(),
    }
