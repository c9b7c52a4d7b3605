"""ME, the Mapping Error (D4.1): the normalized difference of the distances between associated
features and between their mappingGT corners. Its table figure is the signed mean; sorting and
bests use |mean| (a map errs by shrinking or by growing)."""

from __future__ import annotations

from functools import partial

from catalog.models import Measure
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from scoring.charts import Chart, map_figure, me_chart
from scoring.engine import readers
from scoring.engine.align import ScaleMode, fit_corners, usable_associations
from scoring.engine.data import Associations, Landmarks
from scoring.engine.me import me
from scoring.engine.outputs import me_arrays
from scoring.measures.base import (
    ChartInput,
    CsvColumn,
    MeasureColumn,
    MeasureSpec,
    StatsBlock,
    stats_vector,
    version_of,
)
from scoring.measures.run import Computed, MeasureRun
from submissions.models import Item, SubmissionFile


def score(run: MeasureRun) -> None:
    if not run.has_map:
        return
    if run.truth.corners_version is None:
        run.outcome.errors[Measure.ME] = "the location has no mappingGT corner list yet"
        return
    run.store(Measure.ME, "", [run.truth.corners_version], compute=partial(_compute, run))


def _compute(run: MeasureRun) -> Computed:
    corners = run.truth.corners()
    usable, dropped = usable_associations(run.material.associations, corners)
    result = me(run.material.features, corners, usable, scale=run.scale)
    summary = result.summary()
    summary["dropped_associations"] = dropped
    return summary, me_arrays(result)


def figures(summary: dict) -> dict[str, object]:
    mean = summary["normalized"]["mean"]
    return {"me_mean": mean, "me_abs_mean": abs(mean)}


def vectors(summary: dict) -> dict[str, object]:
    return {"me": stats_vector(summary["normalized"])}


def charts(chart_input: ChartInput) -> list[Chart]:
    """The histogram, then the map over the corners when the BS's files are there."""
    key = chart_input.div_key
    drawn = [me_chart(chart_input.arrays, div_id=f"{key}-histogram")]
    corners_version = version_of(chart_input.score, GroundTruthKind.CORNERS)
    if corners_version is not None and {Item.FEATURES, Item.ASSOCIATIONS} <= (
        chart_input.files.keys()
    ):
        drawn.append(_map_chart(chart_input, corners_version, f"{key}-map"))
    return drawn


def _map_chart(chart_input: ChartInput, corners_version: GroundTruthVersion, div_id: str) -> Chart:
    # The one chart that reads the BS's files: ME's arrays keep distances, not the features.
    features, associations, corners = _map_material(chart_input.files, corners_version)
    if chart_input.ate_rt is not None:
        rt, note = chart_input.ate_rt, "features moved with the RT the headline ATE applied"
    else:
        known = chart_input.submission.scale_known
        scale = ScaleMode.KNOWN if known else ScaleMode.UNKNOWN
        usable, _ = usable_associations(associations, corners)
        rt = fit_corners(features, corners, usable, scale=scale).rt
        note = "features moved with an RT fitted to the corners (the BS has no ATE)"
    html = map_figure(
        features,
        corners,
        associations,
        rt,
        div_id=div_id,
        corners_label=f"corners ({corners_version})",
    )
    return Chart("Map: features over the mappingGT corners", html, note)


def _map_material(
    files: dict[str, SubmissionFile], corners_version: GroundTruthVersion
) -> tuple[Landmarks, Associations, Landmarks]:
    """The BS's features and associations (items 10, 11) and the corners of a version."""
    features = _read_item(files[Item.FEATURES], readers.read_landmarks)
    associations = _read_item(files[Item.ASSOCIATIONS], readers.read_associations)
    corners = version_parse(corners_version)
    assert isinstance(corners, Landmarks)
    return features, associations, corners


def _read_item(record: SubmissionFile, reader) -> object:
    with record.file.storage.open(record.file.name, "rb") as stored:
        return reader(stored.read(), name=record.original_name)


SPEC = MeasureSpec(
    key=Measure.ME,
    label="ME",
    name="Mapping Error",
    items=(Item.FEATURES, Item.ASSOCIATIONS),
    truth_kinds=(GroundTruthKind.CORNERS,),
    score=score,
    figures=figures,
    vectors=vectors,
    columns=(MeasureColumn("me_mean", "ME mean", "", 4, "ME", vector="me", best_by="me_abs_mean"),),
    stats_blocks=(StatsBlock("normalized", "normalized distance difference (D − Dᴳᵀ)/Dᴳᵀ", ""),),
    csv_columns=(
        CsvColumn("gt_id_a", "gt_a", "%s"),
        CsvColumn("gt_id_b", "gt_b", "%s"),
        CsvColumn("d_gt", "d_gt", "%.12g"),
        CsvColumn("d", "d", "%.12g"),
        CsvColumn("normalized", "normalized", "%.12g"),
    ),
    charts=charts,
    charts_use_ate_rt=True,
)
