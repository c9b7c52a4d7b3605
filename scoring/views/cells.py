"""The score table as shown: its cells (4 significant digits, the exact value and the whole
D4.1 vector in the `title` attribute and in an expandable <details>), rows, best-of-group
cells, groups, and the header links that keep the view's other parameters."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from functools import lru_cache
from urllib.parse import urlencode

from django.conf import settings
from django.urls import get_script_prefix, get_urlconf, reverse

from catalog.models import pose_source_name
from scoring.numbers import figure_text
from scoring.score_table import (
    HEADLINE_SOURCE_LABEL,
    MAX_COMPARE,
    REC_VECTOR_LABELS,
    VECTOR_LABELS,
    Best,
    Column,
    Group,
    ScoreTable,
    TableParams,
    TableRow,
    columns_for,
    figure_columns_for,
)


@dataclass(frozen=True)
class Cell:
    text: str
    title: str = ""  # the exact value and the D4.1 vector, for hovering
    vector: tuple[tuple[str, str], ...] = ()  # (label, value) pairs, for the <details>
    css: str = ""
    best: bool = False
    key: str = ""  # its column's


_NUMBER_TYPES = (int, float)  # a tuple: `int | float` would make a union at every item


def vector_items(column: Column, vector: object) -> tuple[tuple[str, str], ...]:
    if not isinstance(vector, list):
        return ()
    labels = REC_VECTOR_LABELS if column.vector == "rec" else VECTOR_LABELS
    return tuple(
        (label, figure_text(item) if isinstance(item, _NUMBER_TYPES) else str(item))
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
    """ "First author et al." for a row's authors (joined by ", " in the table's read model);
    the whole list goes in the cell's title: five names would wrap a narrow column to five
    lines."""
    first, _, rest = authors.partition(", ")
    return f"{first} et al." if rest else authors


# reverse() costs ~15 µs, and a page of 500 rows asked it twice a row (a tenth of its time).
# A row's two links are one pattern with its id put in, and one per BP instance: both are
# reversed once per script prefix and URLconf (what reverse() itself depends on), which a
# page reads once (`Links`): each read is a thread-local lookup.
_ID_MARK = 987654321


@lru_cache(maxsize=16)
def _detail_url_pattern(prefix: str, urlconf: str) -> tuple[str, str]:
    before, _, after = reverse("submissions:detail", args=[_ID_MARK]).partition(str(_ID_MARK))
    return before, after


@lru_cache(maxsize=1024)
def _compare_url(prefix: str, urlconf: str, bp: str, dataset: str) -> str:
    return reverse("scoring:compare", args=[bp, dataset])


@dataclass(frozen=True)
class Links:
    """The table's links as reverse() makes them now (its script prefix and URLconf)."""

    prefix: str = field(default_factory=get_script_prefix)
    urlconf: str = field(default_factory=lambda: get_urlconf() or settings.ROOT_URLCONF)

    def submission(self, submission_id: int) -> str:
        """reverse("submissions:detail", args=[submission_id]), without its cost a row."""
        before, after = _detail_url_pattern(self.prefix, self.urlconf)
        return f"{before}{int(submission_id)}{after}"

    def compare(self, bp: str, dataset: str) -> str:
        """reverse("scoring:compare", args=[bp, dataset]), once a BP instance."""
        return _compare_url(self.prefix, self.urlconf, bp, dataset)


def submission_url(submission_id: int) -> str:
    return Links().submission(submission_id)


def compare_url(bp: str, dataset: str) -> str:
    return Links().compare(bp, dataset)


def row_view(
    row: TableRow,
    best: dict[str, Best] | None = None,
    *,
    source: str = "",
    links: Links | None = None,
) -> RowView:
    links = links or Links()
    compare = links.compare(row.bp, row.dataset)
    query = urlencode([("bs", row.submission_id), *([("source", source)] if source else [])])
    return RowView(
        row=row,
        url=links.submission(row.submission_id),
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
                submission_url(chosen.submission_id),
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
    rows_html: str = ""  # its rows, written by scoring.views.rows_html (not a template)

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


def group_views(table: ScoreTable, params: TableParams) -> list[GroupView]:
    instance_levels = {"bp", "dataset"} == set(table.group_by)
    source = table.source
    links = Links()

    def group_compare_url(group: Group, rows: list[TableRow]) -> str:
        if not instance_levels or not rows:
            return ""
        ids = [str(b.submission_id) for b in group.best.values()]
        ids = list(dict.fromkeys(ids))[:MAX_COMPARE]
        base = links.compare(rows[0].bp, rows[0].dataset)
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
                            row_view(row, child.group.best, source=source, links=links)
                            for row in child.rows
                        ],
                        compare_url=group_compare_url(child.group, child.rows),
                    )
                )
        else:
            view.rows = [
                row_view(row, page_group.group.best, source=source, links=links)
                for row in page_group.rows
            ]
            view.compare_url = group_compare_url(page_group.group, page_group.rows)
        views.append(view)
    return views
