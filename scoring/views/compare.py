"""The comparison per BP instance: the chosen BSs' trajectories over the poseGT, their ATE
error over time and their figures side by side (figures are `scoring.charts`'; plotly.js
comes from `submissions:plotly_js`)."""

from __future__ import annotations

import html
from dataclasses import dataclass

import numpy as np
from django.http import HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, render
from django.urls import reverse
from django.views.decorators.http import require_safe

from catalog.models import POSE_SOURCE_NAMES, BPInstance
from groundtruth.models import GroundTruthKind
from scoring.charts import PLOTLY_BUNDLE_VERSION, error_figure, figure_html, trajectory_figure
from scoring.engine.figures import COMPARE_PALETTE as PALETTE
from scoring.score_table import (
    ATE_SOURCES,
    HEADLINE_SOURCE_LABEL,
    MAX_COMPARE,
    TableParamError,
    TableParams,
    TableRow,
    ate_scores,
    compare_ids_from_query,
    compare_source_from_query,
    figure_columns_for,
    instance_entries,
)
from scoring.selectors import score_arrays
from scoring.views.cells import Cell, RowView, ate_label, row_view, source_name
from scoring.views.table import bad_params_response


@dataclass
class Compared:
    """One chosen BS on the comparison page."""

    row: RowView
    color: str
    arrays: dict[str, np.ndarray]
    pose_version: object | None
    note: str = ""

    @property
    def name(self) -> str:
        return trace_name(self.row.row)

    @property
    def pose_key(self) -> object:
        return getattr(self.pose_version, "pk", None)

    @property
    def pose_label(self) -> str:
        version = self.pose_version
        if version is None:
            return "poseGT"
        return f"poseGT {source_name(version.series.source)} v{version.number}"


def trace_name(row: TableRow) -> str:
    """A BS's legend entry; plotly.js reads a few HTML tags in names, so the title is escaped.
    Only &, < and >: plotly.js turns `&amp;`, `&lt;` and `&gt;` back into characters but not
    `&quot;`, which a title's quote would otherwise show as, literally, in the legend."""
    return html.escape(f"#{row.submission_id} {row.title}", quote=False)


@dataclass(frozen=True)
class SideBySide:
    label: str
    unit: str
    cells: list[Cell]


def side_by_side(compared: list[Compared], source: str = "") -> list[SideBySide]:
    """The chosen BSs' headline figures (ATE against `source`), a row per measure, a column
    per BS; the best of each row marked (ME by |mean|)."""
    lines = []
    for index, column in enumerate(figure_columns_for(source)):
        ranks = [
            abs(v) if column.key == "me_mean" else v
            for c in compared
            if (v := c.row.row.figures[column.key]) is not None
        ]
        best = min(ranks, default=None)
        cells = []
        for item in compared:
            cell = item.row.figures[index]
            value = item.row.row.figures[column.key]
            rank = abs(value) if value is not None and column.key == "me_mean" else value
            cells.append(
                Cell(
                    cell.text,
                    cell.title,
                    cell.vector,
                    cell.css,
                    best=rank is not None and rank == best and len(compared) > 1,
                )
            )
        label = column.label
        if column.key == "ate_mean" and not source:
            label = ate_label(TableParams(), [c.row.row for c in compared])
        lines.append(SideBySide(label, column.unit, cells))
    return lines


@require_safe
def compare_view(request: HttpRequest, bp: str, dataset: str) -> HttpResponse:
    """One BP instance: its visible BSs to choose from, the chosen ones' trajectories over the
    poseGT, their ATE error over time and their figures side by side (`?bs=1&bs=2…`)."""
    instance = get_object_or_404(
        BPInstance.objects.select_related("bp", "dataset__location"),
        bp__key=bp,
        dataset__key=dataset,
    )
    try:
        chosen_ids = compare_ids_from_query(request.GET)
        source = compare_source_from_query(request.GET)
    except TableParamError as error:
        return bad_params_response(request, error)
    candidates = instance_entries(user=request.user, bp_key=bp, dataset_key=dataset, source=source)
    # One dataset: its headline source has a name.
    against = source_name(source or instance.dataset.headline_source or "")
    by_id = {row.submission_id: row for row in candidates}
    missing = [pk for pk in chosen_ids if pk not in by_id]
    chosen = [by_id[pk] for pk in chosen_ids if pk in by_id]
    compared = _compared(chosen, source, against)
    charts, trajectory_traces, error_traces = _charts(compared, against)
    chosen_set = set(chosen_ids)
    return render(
        request,
        "scoring/compare.html",
        {
            "instance": instance,
            "candidates": [(row, row.submission_id in chosen_set) for row in candidates],
            "compared": compared,
            "missing": missing,
            "charts": charts,
            "trajectory_traces": trajectory_traces,
            "error_traces": error_traces,
            "side_by_side": side_by_side(compared, source),
            "source": "" if source == instance.dataset.headline_source else source,
            "source_choices": _compare_source_choices(instance, source),
            "plotly_version": PLOTLY_BUNDLE_VERSION,
            "max_compare": MAX_COMPARE,
            "table_url": reverse("scoring:table")
            + "?"
            + TableParams(
                group_by=("dataset", "bp"), filters={"bp": bp, "dataset": dataset}, source=source
            ).query(),
        },
    )


def _compared(chosen: list[TableRow], source: str, against: str) -> list[Compared]:
    """The chosen rows with what their ATE score stored to draw (none: a note says so)."""
    scores = ate_scores(submission_ids=[row.submission_id for row in chosen], source=source)
    compared = []
    for number, row in enumerate(chosen):
        score = scores.get(row.submission_id)
        arrays = score_arrays(score) if score is not None and score.ok else {}
        pose = None
        if score is not None:
            pose = next(
                (v for v in score.gt_versions.all() if v.series.kind == GroundTruthKind.POSE),
                None,
            )
        compared.append(
            Compared(
                row=row_view(row, source=source),
                color=PALETTE[number % len(PALETTE)],
                arrays=arrays,
                pose_version=pose,
                note="" if arrays else f"no ATE against {against} to draw",
            )
        )
    return compared


def _charts(
    compared: list[Compared], against: str
) -> tuple[list[tuple[str, str, str]], list[str], list[str]]:
    """(title, plot, note) of each chart, and the names of the trajectories' and the errors'
    traces; nothing when no chosen BS has arrays to draw."""
    if not any(c.arrays for c in compared):
        return [], [], []
    trajectory = trajectory_figure(compared)
    errors = error_figure(compared)
    trajectory_traces = [trace.name for trace in trajectory.data if trace.meta == "bs"]
    error_traces = [trace.name for trace in errors.data]
    charts = [
        (
            f"Trajectories over the poseGT ({against}), after RT",
            figure_html(trajectory, "compare-trajectories", height=560),
            "each estimate is drawn at the poseGT instants it was scored at",
        ),
        (f"ATE error over time, against {against}", figure_html(errors, "compare-errors"), ""),
    ]
    return charts, trajectory_traces, error_traces


def _compare_source_choices(instance, source: str) -> list[tuple[str, str]]:
    """The compare page's poseGT choices: the headline, the dataset's other sources, and the
    one asked for in the URL even when the dataset has none of it, so that the form shows the
    source the page is drawn against."""
    dataset = instance.dataset
    choices = [("", f"{HEADLINE_SOURCE_LABEL} ({_headline_name(instance)})")]
    choices += [
        (key, POSE_SOURCE_NAMES[key])
        for key in dataset.pose_sources
        if key in ATE_SOURCES and key != dataset.headline_source
    ]
    if source and source != dataset.headline_source and source not in dict(choices):
        choices.append((source, f"{POSE_SOURCE_NAMES[source]} (none on this dataset)"))
    return choices


def _headline_name(instance: BPInstance) -> str:
    return source_name(instance.dataset.headline_source or "")
