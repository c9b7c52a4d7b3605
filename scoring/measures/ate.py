"""ATE, the Absolute Trajectory Error (D4.1): the estimate after RT against every poseGT source
of the dataset; the headline source's mean is the table's figure, its RT the one RPE and SLE
use."""

from __future__ import annotations

import functools
from functools import partial

import numpy as np

from catalog.models import Measure, pose_source_name
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from scoring.charts import Chart, ate_chart, trajectory_chart
from scoring.engine.align import RT
from scoring.engine.ate import ate
from scoring.engine.data import Trajectory
from scoring.measures.base import (
    POSE_ERROR_BLOCKS,
    ChartInput,
    CsvColumn,
    MeasureColumn,
    MeasureSpec,
    stats_vector,
    version_of,
)
from scoring.measures.run import Computed, MeasureRun
from scoring.thinning import gap_breaks, path_extremes, with_breaks
from submissions.models import Item, RTSource, Submission


def score(run: MeasureRun) -> None:
    """ATE against every poseGT source; keeps the headline source's RT on the run."""
    if not run.material.has(Item.TRAJECTORY):
        return  # a mapping BS, whose map is the product, may give none
    corner_fit_versions = run.rt_versions()
    if Measure.ATE in run.outcome.errors:
        return
    if not run.truth.pose_versions:
        run.outcome.errors[Measure.ATE] = "the dataset has no poseGT yet"
    for source, version in run.truth.pose_versions.items():
        is_headline = source == run.truth.headline_source
        stored = run.store(
            Measure.ATE,
            source,
            [version, *corner_fit_versions],
            headline=is_headline,
            compute=partial(_compute, run, source),
        )
        if is_headline and stored is not None and stored.ok:
            run.headline_rt = RT(**stored.summary["rt"])


def _compute(run: MeasureRun, source: str) -> Computed:
    applied, fit = _rt_of(run.submission), None
    if run.submission.rt_source == RTSource.FIT_CORNERS:
        fit, dropped = run.corner_fit()
        applied = fit.rt
    result = ate(run.material.trajectory, run.truth.pose(source), rt=applied, scale=run.scale)
    arrays = {
        "t": result.t,
        "errors": result.errors,
        "estimate_xy": result.estimate_xy,
        "ground_truth_xy": result.ground_truth_xy,
    }
    if result.rotation_errors is not None:
        arrays["rotation_errors"] = result.rotation_errors
    summary = result.summary()
    if fit is not None:
        details = fit.to_dict()
        details.pop("rt")
        summary["corner_fit"] = {**details, "dropped_associations": dropped}
    return summary, arrays


def _rt_of(submission: Submission) -> RT | None:
    if submission.rt_source == RTSource.VALUE:
        return RT(submission.rt_x, submission.rt_y, submission.rt_theta)
    return None


def figures(summary: dict) -> dict[str, object]:
    return {"ate_mean": summary["translation"]["mean"]}


def vectors(summary: dict) -> dict[str, object]:
    return {"ate": stats_vector(summary["translation"])}


def charts(chart_input: ChartInput) -> list[Chart]:
    """The estimate over its poseGT (when the score names the version), then the errors."""
    score_, arrays, key = chart_input.score, chart_input.arrays, chart_input.div_key
    drawn = []
    pose = version_of(score_, GroundTruthKind.POSE)
    if pose is not None and "estimate_xy" in arrays:
        drawn.append(
            trajectory_chart(
                arrays,
                _pose_line(pose.pk, pose.sha256),
                pose_source=pose_source_name(pose.series.source),
                pose_number=pose.number,
                div_id=f"{key}-trajectory",
            )
        )
    against = pose_source_name(score_.gt_source)
    drawn.append(ate_chart(arrays, div_id=f"{key}-errors", against=against))
    return drawn


@functools.lru_cache(maxsize=32)
def _pose_line(pk: int, sha256: str) -> tuple[np.ndarray, np.ndarray]:
    """x, y (m) of a poseGT version, thinned and broken at its gaps. Versions are immutable:
    (pk, sha256) names the content, so the parsed line is kept."""
    version = GroundTruthVersion.objects.select_related("series").get(pk=pk)
    trajectory = version_parse(version)
    assert isinstance(trajectory, Trajectory)
    t, xy = trajectory.t, trajectory.xy
    x, y = with_breaks(path_extremes(t, xy), gap_breaks(t), xy[:, 0], xy[:, 1])
    for array in (x, y):
        array.setflags(write=False)
    return x, y


SPEC = MeasureSpec(
    key=Measure.ATE,
    label="ATE",
    name="Absolute Trajectory Error",
    mandatory=True,
    items=(Item.TRAJECTORY,),
    truth_kinds=(GroundTruthKind.POSE, GroundTruthKind.CORNERS),
    score=score,
    figures=figures,
    vectors=vectors,
    columns=(MeasureColumn("ate_mean", "ATE mean", "m", 3, "ATE [m]", vector="ate"),),
    stats_blocks=POSE_ERROR_BLOCKS,
    csv_columns=(
        CsvColumn("timestamp", "t", "%.6f"),
        CsvColumn("d_j", "errors", "%.12g"),
        CsvColumn("rotation_error", "rotation_errors", "%.12g"),
    ),
    charts=charts,
)
