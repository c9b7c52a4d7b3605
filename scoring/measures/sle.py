"""SLE, the Self-Localization Error (D4.1): the BS's localization runs after each kidnap,
through the headline ATE's RT; scored only when ATE has one."""

from __future__ import annotations

from functools import partial

from catalog.models import Measure
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from scoring.charts import Chart, sle_chart
from scoring.engine.align import RT
from scoring.engine.outputs import sle_arrays
from scoring.engine.sle import LocalizationRun as EngineRun
from scoring.engine.sle import sle
from scoring.material import GroundTruth, current_ground_truth
from scoring.measures.base import (
    POSE_ERROR_BLOCKS,
    ChartInput,
    CsvColumn,
    MeasureColumn,
    MeasureSpec,
    stats_vector,
)
from scoring.measures.run import Computed, MeasureRun
from submissions.models import Item


def score(run: MeasureRun) -> None:
    """SLE over the runs; its GT key names every poseGT and kidnap set it depends on."""
    rt = run.headline_rt
    if not run.material.run_records or rt is None:
        return
    versions: list[GroundTruthVersion] = list(run.rt_versions())
    truths: dict[int, GroundTruth] = {}
    for record in run.material.run_records:
        if record.dataset_id not in truths:
            truths[record.dataset_id] = current_ground_truth(record.dataset)
        truth = truths[record.dataset_id]
        if truth.headline_source is None:
            run.outcome.errors[Measure.SLE] = f"{record.dataset.key} has no poseGT yet"
            return
        version = truth.pose_versions[truth.headline_source]
        if version not in versions:
            versions.append(version)
    instance = run.submission.bp_instance
    localization = {
        d.pk: truths.get(d.pk) or current_ground_truth(d)
        for d in instance.dataset.location.datasets.exclude(pk=instance.dataset_id)
    }
    for truth in localization.values():
        if truth.kidnaps_version is not None and truth.kidnaps_version not in versions:
            versions.append(truth.kidnaps_version)
    compute = partial(_compute, run, rt, truths, list(localization.values()))
    run.store(Measure.SLE, "", versions, compute=compute)


def _compute(
    run: MeasureRun, rt: RT, truths: dict[int, GroundTruth], localization: list[GroundTruth]
) -> Computed:
    runs = [
        EngineRun(
            kidnap=record.kidnap,
            trajectory=run.material.run_trajectory(record),
            ground_truth=truths[record.dataset_id].pose(truths[record.dataset_id].headline_source),
            dataset=record.dataset.key,
        )
        for record in run.material.run_records
    ]
    expected = sum(truth.kidnap_count() for truth in localization)
    result = sle(runs, rt=rt, runs_expected=expected or None)
    return result.summary(), sle_arrays(result)


def figures(summary: dict) -> dict[str, object]:
    return {"sle_mean": summary["translation"]["mean"]}


def vectors(summary: dict) -> dict[str, object]:
    return {"sle": stats_vector(summary["translation"])}


def charts(chart_input: ChartInput) -> list[Chart]:
    return [sle_chart(chart_input.arrays, div_id=f"{chart_input.div_key}-runs")]


SPEC = MeasureSpec(
    key=Measure.SLE,
    label="SLE",
    name="Self-Localization Error",
    items=(Item.SLE_ALGORITHM,),
    truth_kinds=(GroundTruthKind.POSE, GroundTruthKind.KIDNAPS),
    score=score,
    figures=figures,
    vectors=vectors,
    columns=(MeasureColumn("sle_mean", "SLE mean", "m", 3, "SLE [m]", vector="sle"),),
    stats_blocks=POSE_ERROR_BLOCKS,
    csv_columns=(
        CsvColumn("run", "run", "%d", offset=1),  # runs numbered from 1, as on the page
        CsvColumn("timestamp", "t", "%.6f"),
        CsvColumn("d", "errors", "%.12g"),
        CsvColumn("rotation_error", "rotation_errors", "%.12g"),
    ),
    charts=charts,
)
