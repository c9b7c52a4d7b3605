"""RPE, the Relative Pose Error (D4.1): over the dataset's custom relations, or else over
consecutive poses of the headline poseGT when it has orientations."""

from __future__ import annotations

from functools import partial

from catalog.models import Measure
from groundtruth.models import GroundTruthKind
from scoring.charts import Chart, rpe_chart
from scoring.engine.outputs import rpe_arrays
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.measures import multirobot
from scoring.measures.base import (
    ChartInput,
    CsvColumn,
    MeasureColumn,
    MeasureSpec,
    StatsBlock,
    stats_vector,
)
from scoring.measures.run import Computed, MeasureRun
from submissions.models import Item


def score(run: MeasureRun) -> None:
    """Its scale is the headline ATE's when the BS cannot know it."""
    truth, headline_rt = run.truth, run.headline_rt
    if truth.multirobot:
        multirobot.score_rpe(run)
        return
    if not run.material.has(Item.TRAJECTORY):
        return
    if truth.relations_version is not None:
        version, source = truth.relations_version, "relations"
    elif truth.headline_source and truth.pose(truth.headline_source).has_orientation:
        version, source = truth.pose_versions[truth.headline_source], truth.headline_source
    else:
        return
    scale = headline_rt.scale if headline_rt and not run.submission.scale_known else 1.0
    run.store(Measure.RPE, source, [version], compute=partial(_compute, run, source, scale))


def _compute(run: MeasureRun, source: str, scale: float) -> Computed:
    if source == "relations":
        relations = run.truth.relations()
    else:
        relations = relations_from_ground_truth(run.truth.pose(source))
    result = rpe(run.material.trajectory, relations, scale=scale)
    return result.summary(), rpe_arrays(result)


def figures(summary: dict) -> dict[str, object]:
    return {
        "rpe_translation": summary["translation"]["mean"],
        "rpe_rotation": summary["rotation"]["mean"],
    }


def vectors(summary: dict) -> dict[str, object]:
    return {
        "rpe_translation": stats_vector(summary["translation"]),
        "rpe_rotation": stats_vector(summary["rotation"]),
    }


def charts(chart_input: ChartInput) -> list[Chart]:
    if "robot" in chart_input.arrays:
        return multirobot.rpe_charts(chart_input)
    return [rpe_chart(chart_input.arrays, div_id=f"{chart_input.div_key}-errors")]


SPEC = MeasureSpec(
    key=Measure.RPE,
    label="RPE",
    name="Relative Pose Error",
    items=(Item.TRAJECTORY,),
    truth_kinds=(GroundTruthKind.RELATIONS, GroundTruthKind.POSE),
    score=score,
    figures=figures,
    vectors=vectors,
    columns=(
        MeasureColumn(
            "rpe_translation", "RPE transl.", "m", 4, "RPE$_t$ [m]", vector="rpe_translation"
        ),
        MeasureColumn("rpe_rotation", "RPE rot.", "rad", 4, "RPE$_r$ [rad]", vector="rpe_rotation"),
    ),
    stats_blocks=(
        StatsBlock("translation", "translational error", "m"),
        StatsBlock("rotation", "rotational error", "rad"),
    ),
    csv_columns=(
        CsvColumn("t1", "t1", "%.6f"),
        CsvColumn("t2", "t2", "%.6f"),
        CsvColumn("translation_error", "translation_errors", "%.12g"),
        CsvColumn("rotation_error", "rotation_errors", "%.12g"),
    ),
    charts=charts,
)
