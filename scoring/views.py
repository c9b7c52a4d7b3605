"""The score table's pages: the table itself (with its exports) and the comparison per BP instance.

Views stay thin: what a user may see and how rows are grouped, sorted and filtered are
`scoring.score_table`'s answers; a bad parameter (`TableParamError`) becomes a 400 here. What is
left in this module is presentation: the cells as shown (4 significant digits, the exact value
and the whole D4.1 vector in the `title` attribute and in an expandable <details>), the header
links that keep the view's other parameters, and what the comparison plots (its figures are
`scoring.charts`'; plotly.js comes from `submissions:plotly_js`).
"""

from __future__ import annotations

import hashlib
import html
from dataclasses import dataclass, field, replace
from urllib.parse import urlencode

import numpy as np
import plotly
from django.core.cache import cache
from django.http import HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, render
from django.template.loader import render_to_string
from django.urls import reverse
from django.utils.safestring import mark_safe
from django.views.decorators.http import require_safe

from catalog.models import POSE_SOURCE_NAMES, BPInstance, pose_source_name
from groundtruth.models import GroundTruthKind
from portal.ratelimits import rate_limit_hit, too_many_requests
from scoring.charts import error_figure, figure_html, trajectory_figure
from scoring.numbers import figure_text
from scoring.score_table import (
    ATE_SOURCES,
    DEFAULT_PAGE_SIZE,
    EXPORT_MAX_ROWS,
    GROUP_FIELDS,
    HEADLINE_SOURCE_LABEL,
    MAX_COMPARE,
    REC_VECTOR_LABELS,
    VECTOR_LABELS,
    Best,
    Column,
    Group,
    ScoreTable,
    TableParamError,
    TableParams,
    TableRow,
    ate_scores,
    columns_for,
    compare_ids_from_query,
    compare_source_from_query,
    figure_columns_for,
    instance_entries,
    score_table,
    table_choices,
    table_csv,
    table_json,
    table_latex,
    table_params_from_query,
    table_sensor_options,
)
from scoring.selectors import score_arrays
from scoring.table import table_version

# The table of a view is kept this long in the cache at most; a change of any row makes a
# new key at once (scoring.table.table_version): the limit only bounds what a catalog edit
# (a dataset's name) leaves stale.
TABLE_CACHE_S = 300
# One colour per compared BS (MAX_COMPARE of them), the poseGT in grey beneath.
PALETTE = (
    "#0b5cad",
    "#d9480f",
    "#2b8a3e",
    "#862e9c",
    "#c2255c",
    "#1098ad",
    "#e67700",
    "#5c940d",
)
EXPORTS = {
    "csv": ("text/csv; charset=utf-8", "csv", table_csv),
    "json": ("application/json; charset=utf-8", "json", table_json),
    "latex": ("application/x-tex; charset=utf-8", "tex", table_latex),
}


# --------------------------------------------------------------------------------------------
# Cells


@dataclass(frozen=True)
class Cell:
    text: str
    title: str = ""  # the exact value and the D4.1 vector, for hovering
    vector: tuple[tuple[str, str], ...] = ()  # (label, value) pairs, for the <details>
    css: str = ""
    best: bool = False
    key: str = ""  # its column's


def vector_items(column: Column, vector: object) -> tuple[tuple[str, str], ...]:
    if not isinstance(vector, list):
        return ()
    labels = REC_VECTOR_LABELS if column.vector == "rec" else VECTOR_LABELS
    return tuple(
        (label, figure_text(item) if isinstance(item, int | float) else str(item))
        for label, item in zip(labels, vector, strict=False)
    )


def source_name(source: str) -> str:
    return pose_source_name(source) if source else HEADLINE_SOURCE_LABEL


def figure_cell(row: TableRow, column: Column, best: dict[str, Best] | None = None) -> Cell:
    value = row.figures[column.key]
    against = f" against {source_name(row.ate_source)}" if column.key == "ate_mean" else ""
    if value is None:
        return Cell("—", f"not computed{against}", css="num missing", key=column.key)
    items = vector_items(column, row.vectors.get(column.vector))
    unit = f" {column.unit}" if column.unit else ""
    label = "ATE mean" if column.key == "ate_mean" else column.label
    title = f"{label}{against}: {value!r}{unit}"
    if items:
        name = "REC" if column.vector == "rec" else "D4.1 vector"
        title += f" · {name}: " + " · ".join(f"{label} {text}" for label, text in items)
    chosen = (best or {}).get(column.key)
    is_best = chosen is not None and chosen.submission_id == row.submission_id
    return Cell(figure_text(value), title, items, css="num", best=is_best, key=column.key)


@dataclass(frozen=True)
class RowView:
    row: TableRow
    url: str
    compare_url: str
    figures: list[Cell]

    @property
    def authors_short(self) -> str:
        return first_author(self.row.authors)

    @property
    def sensor_streams(self) -> list[str]:
        """The streams of `a+b+c`: the cell may break after each `+`."""
        return self.row.sensors.split("+")

    @property
    def dataset_parts(self) -> list[str]:
        """The dataset's key cut at `_` (`Bicocca_2009-02-25b`): the cell may break there."""
        return self.row.dataset.split("_")


def first_author(authors: str) -> str:
    """"First author et al." for a row's authors (joined by ", " in the table's read model);
    the whole list goes in the cell's title: five names would wrap a narrow column to five
    lines."""
    first, _, rest = authors.partition(", ")
    return f"{first} et al." if rest else authors


def row_view(
    row: TableRow, best: dict[str, Best] | None = None, *, source: str = ""
) -> RowView:
    compare = reverse("scoring:compare", args=[row.bp, row.dataset])
    query = urlencode([("bs", row.submission_id), *([("source", source)] if source else [])])
    return RowView(
        row=row,
        url=reverse("submissions:detail", args=[row.submission_id]),
        compare_url=f"{compare}?{query}",
        figures=[figure_cell(row, column, best) for column in figure_columns_for(source)],
    )


@dataclass(frozen=True)
class BestCell:
    label: str  # the measure's
    text: str
    title: str = ""
    url: str = ""


def best_cells(group: Group, source: str = "") -> list[BestCell]:
    cells = []
    for column in figure_columns_for(source):
        chosen = group.best.get(column.key)
        if chosen is None:
            cells.append(BestCell(column.label, "—"))
            continue
        cells.append(
            BestCell(
                column.label,
                figure_text(chosen.value),
                f"best {column.label}: {chosen.title} (BS #{chosen.submission_id})",
                reverse("submissions:detail", args=[chosen.submission_id]),
            )
        )
    return cells


@dataclass
class GroupView:
    group: Group
    bests: list[BestCell]
    rows: list[RowView] = field(default_factory=list)
    children: list[GroupView] = field(default_factory=list)
    compare_url: str = ""

    @property
    def shown(self) -> int:
        return len(self.rows) + sum(len(child.rows) for child in self.children)


@dataclass(frozen=True)
class Header:
    column: Column
    url: str
    state: str  # "asc", "desc" or ""
    hint: str
    source: str = ""  # ATE: "vs GT-extended", on a line of its own (the column stays narrow)

    @property
    def label(self) -> str:
        return SHORT_LABELS.get(self.column.key, self.column.label)


# Compact headers of the columns whose cells are narrower than their labels, so that the
# default view fits a 1,366 px screen; the whole label is the header's title.
SHORT_LABELS = {
    "rec_realtime_factor": "REC RTF",
    "rec_shape": "REC shape",
    "admissible": "Adm.",
    "gt_versions": "GT",
    "sensors": "Sensors",
    "environment": "Env.",
}


def ate_against(params: TableParams, rows: list[TableRow]) -> str:
    """The poseGT source the ATE column's header names: the chosen one, or the headline
    source of the rows shown when they share one (else "headline poseGT")."""
    if params.source:
        return f"vs {source_name(params.source)}"
    sources = {row.ate_source for row in rows if row.ate_source}
    return f"vs {source_name(sources.pop() if len(sources) == 1 else '')}"


def ate_label(params: TableParams, rows: list[TableRow]) -> str:
    return f"ATE mean {ate_against(params, rows)}"


def headers(params: TableParams, rows: list[TableRow] | None = None) -> list[Header]:
    """The column headers as links that sort on them and keep the other parameters: the first
    click sorts a column its natural way (lower is better: ascending), the next reverses it."""
    current = params.sort.removeprefix("-")
    descending = params.sort.startswith("-")
    result = []
    for column in columns_for(params.source):
        source = ""
        if column.key == "ate_mean":
            column = replace(column, label="ATE mean")
            source = ate_against(params, rows or [])
        if column.key == current:
            target = column.key if descending else f"-{column.key}"
            state = "desc" if descending else "asc"
        else:
            target = f"-{column.key}" if column.descending_first else column.key
            state = ""
        hint = "lower is better" if column.is_figure and column.lower_is_better else ""
        if column.key == "me_mean":
            hint = "sorted by |ME mean|: closer to 0 is better"
        if column.key == "ate_mean":
            hint += "; the poseGT source is chosen above the table"
        if column.key in SHORT_LABELS:
            hint = "; ".join(filter(None, [column.label, hint]))
        url = "?" + params.query(sort=target, page=1)
        result.append(Header(column, url, state, hint, source))
    return result


def _group_views(table: ScoreTable, params: TableParams) -> list[GroupView]:
    instance_levels = {"bp", "dataset"} == set(table.group_by)
    source = table.source

    def compare_url(group: Group, rows: list[TableRow]) -> str:
        if not instance_levels or not rows:
            return ""
        ids = [str(b.submission_id) for b in group.best.values()]
        ids = list(dict.fromkeys(ids))[:MAX_COMPARE]
        base = reverse("scoring:compare", args=[rows[0].bp, rows[0].dataset])
        return f"{base}?" + urlencode(
            [*(("bs", i) for i in ids), *([("source", source)] if source else [])]
        )

    views = []
    for page_group in table.page_groups:
        view = GroupView(page_group.group, best_cells(page_group.group, source))
        if page_group.children:
            for child in page_group.children:
                view.children.append(
                    GroupView(
                        child.group,
                        best_cells(child.group, source),
                        rows=[
                            row_view(row, child.group.best, source=source) for row in child.rows
                        ],
                        compare_url=compare_url(child.group, child.rows),
                    )
                )
        else:
            view.rows = [
                row_view(row, page_group.group.best, source=source) for row in page_group.rows
            ]
            view.compare_url = compare_url(page_group.group, page_group.rows)
        views.append(view)
    return views


# --------------------------------------------------------------------------------------------
# The table


def _bad_request(request: HttpRequest, error: TableParamError) -> HttpResponse:
    return render(
        request,
        "scoring/bad_params.html",
        {"error": error, "table_url": reverse("scoring:table")},
        status=400,
    )


def _export(request: HttpRequest, params: TableParams, common: dict) -> HttpResponse:
    """The whole view as a file. Anonymous visitors' exports are cached as their table is
    (the key holds the table's version, so a cached export is never stale); a signed-in
    user's is made afresh."""
    content_type, extension, render_export = EXPORTS[params.format]

    def body() -> str:
        return render_export(score_table(**common, page=1, page_size=EXPORT_MAX_ROWS))

    if request.user.is_authenticated:
        text = body()
    else:
        # Paging does not change an export: one entry whatever page the link came from.
        key = _public_cache_key("export", replace(params, page=1, page_size=DEFAULT_PAGE_SIZE))
        text = cache.get(key)
        if text is None:
            text = body()
            cache.set(key, text, TABLE_CACHE_S)
    response = HttpResponse(text, content_type=content_type)
    response["Content-Disposition"] = f'attachment; filename="rawseeds-score-table.{extension}"'
    response["X-Content-Type-Options"] = "nosniff"
    return response


@require_safe
def score_table_view(request: HttpRequest) -> HttpResponse:
    """The score table; its state is the query string (see table_params_from_query), and
    `format=csv|json|latex` exports the whole view (up to EXPORT_MAX_ROWS rows)."""
    choices = table_choices()
    try:
        params = table_params_from_query(request.GET, choices=choices)
    except TableParamError as error:
        return _bad_request(request, error)
    common = {
        "user": request.user,
        "group_by": list(params.group_by),
        "sort": params.sort,
        "filters": dict(params.filters),
        "source": params.source,
    }
    if params.format:
        # Up to EXPORT_MAX_ROWS rows each, cached or not (another view is another export).
        wait = rate_limit_hit(request=request, scope="export")
        if wait:
            return too_many_requests(request, scope="export", wait_s=wait)
        return _export(request, params, common)
    # Rendering the rows is most of the page's time, and every anonymous visitor of a view
    # gets the same table: theirs is kept in the (shared) cache under the view and the
    # table's version. A signed-in user's table (their hidden BSs, a reviewer's every one)
    # is rendered afresh: no role change or hidden row can leak through a cached copy.
    if request.user.is_authenticated:
        table_html = _table_html(params, common)
    else:
        key = _public_cache_key("table", params)
        table_html = cache.get(key)
        if table_html is None:
            table_html = _table_html(params, common)
            cache.set(key, table_html, TABLE_CACHE_S)
    context = {
        "table_html": mark_safe(table_html),  # our own template's output, escaped there
        "params": params,
        "choices": choices,
        "group_fields": [(key, level.label) for key, level in GROUP_FIELDS.items()],
        "group_first": params.group_by[0] if params.group_by else "",
        "group_second": params.group_by[1] if len(params.group_by) > 1 else "",
        "sensor_options": table_sensor_options(user=request.user),
        "source_choices": [("", f"{HEADLINE_SOURCE_LABEL} (each dataset's own)")]
        + [(source, POSE_SOURCE_NAMES[source]) for source in ATE_SOURCES],
        "page_sizes": (25, 50, 100, 200, 500),
    }
    return render(request, "scoring/table.html", context)


def _public_cache_key(what: str, params: TableParams) -> str:
    """The cache key of the anonymous `what` (the table's HTML, an export) of a view: a new
    one as soon as any row changes (scoring.table.table_version)."""
    view = hashlib.sha256(f"{table_version()}|{params.query()}".encode()).hexdigest()
    return f"score-table:public:{what}:{view}"


def _table_html(params: TableParams, common: dict) -> str:
    table = score_table(**common, page=params.page, page_size=params.page_size)
    if table.page != params.page:  # past the last page: the links say which page it is
        params = replace(params, page=table.page)
    flat_rows = (
        [row_view(row, table.overall.best, source=table.source) for row in table.rows]
        if not table.group_by
        else []
    )
    # Inside a group every row has the group's value: its column is left out.
    grouped = set(table.group_by)
    columns = table.columns
    context = {
        "table": table,
        "params": params,
        "grouped": grouped,
        "headers": [h for h in headers(params, table.rows) if h.column.key not in grouped],
        "figure_columns": table.figure_columns,
        # The best-of-group row spans the columns before and after the figures.
        "leading_columns": len(
            [c for c in columns[: columns.index(table.figure_columns[0])] if c.key not in grouped]
        ),
        "trailing_columns": len(columns) - columns.index(table.figure_columns[-1]) - 1,
        "flat_rows": flat_rows,
        "groups": _group_views(table, params),
        "overall_bests": best_cells(table.overall, table.source),
        "export_links": [
            (label, "?" + params.query(format=export, page=1))
            for export, label in (("csv", "CSV"), ("json", "JSON"), ("latex", "LaTeX"))
        ],
        "previous_url": "?" + params.query(page=table.page - 1) if table.has_previous else "",
        "next_url": "?" + params.query(page=table.page + 1) if table.has_next else "",
        "export_max": EXPORT_MAX_ROWS,
    }
    return render_to_string("scoring/_table.html", context)  # no request: the same for all


# --------------------------------------------------------------------------------------------
# The comparison per BP instance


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
        return _bad_request(request, error)
    candidates = instance_entries(
        user=request.user, bp_key=bp, dataset_key=dataset, source=source
    )
    # One dataset: its headline source has a name.
    against = source_name(source or instance.dataset.headline_source or "")
    by_id = {row.submission_id: row for row in candidates}
    missing = [pk for pk in chosen_ids if pk not in by_id]
    chosen = [by_id[pk] for pk in chosen_ids if pk in by_id]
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
    charts = []
    trajectory_traces: list[str] = []
    error_traces: list[str] = []
    if any(c.arrays for c in compared):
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
            "plotly_version": plotly.__version__,
            "max_compare": MAX_COMPARE,
            "table_url": reverse("scoring:table")
            + "?"
            + TableParams(
                group_by=("dataset", "bp"), filters={"bp": bp, "dataset": dataset}, source=source
            ).query(),
        },
    )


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
