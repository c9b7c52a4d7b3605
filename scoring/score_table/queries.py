"""The score table as a read: visibility, filters, groups with their bests, the page's rows."""

from __future__ import annotations

import hashlib
import json
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from datetime import datetime
from itertools import groupby

from django.core.cache import cache
from django.db import connection
from django.db.models import Count, F, Min, Q, QuerySet, Sum, Window
from django.db.models.expressions import OrderBy
from django.db.models.functions import FirstValue
from django.db.models.lookups import In

from scoring.models import SUMMARY_FIGURES, TableEntry, TableSummary
from scoring.score_table.columns import (
    ATE_SOURCES,
    FILTER_FIELDS,
    FILTER_LOOKUPS,
    GROUP_FIELDS,
    Column,
    GroupField,
    ate_source_field,
    columns_for,
    figure_columns_for,
    source_validate,
)
from scoring.score_table.params import (
    DEFAULT_PAGE_SIZE,
    DEFAULT_SORT,
    EXPORT_MAX_ROWS,
    TableParamError,
    groups_validate,
    sort_validate,
)
from scoring.score_table.visibility import (
    EVERY,
    PUBLIC,
    User,
    table_entries_visible_to,
    table_visibility,
    table_visibility_key,
)
from scoring.table import has_figure_field, table_version

# --------------------------------------------------------------------------------------------
# The table


@dataclass(frozen=True)
class Best:
    """A group's best entry for one measure."""

    column: str
    value: float  # the figure shown (ME: the signed mean)
    rank: float  # what was minimized (ME: |mean|)
    submission_id: int
    title: str


@dataclass
class Group:
    """A group of the whole filtered view (not just the page)."""

    field: str  # a GROUP_FIELDS key
    label: str
    key: str  # the public value (catalog key, sensors, environment)
    path: tuple[object, ...]  # identities from the outermost level down to this one
    count: int
    best: dict[str, Best]
    children: list[Group] = field(default_factory=list)

    @property
    def field_label(self) -> str:
        return GROUP_FIELDS[self.field].label


@dataclass(frozen=True)
class TableRow:
    submission_id: int
    title: str
    authors: str
    bp: str
    bp_name: str
    dataset: str
    location: str
    location_name: str
    environment: str
    sensors: str
    figures: dict[str, float | None]  # figure columns' keys (ATE: against the view's source)
    rec_shape: str
    admissible: bool
    submitted_at: datetime | None
    gt_versions: list[str]
    engine_versions: list[str]
    vectors: dict[str, list[object]]
    hidden: bool
    rescoring: bool
    group_path: tuple[object, ...]
    ate_source: str = ""  # the poseGT source of figures["ate_mean"]
    ate_by_source: dict[str, float | None] = field(default_factory=dict)

    def value(self, key: str) -> object:
        """The value of a column (None for a missing one)."""
        if key in self.figures:
            return self.figures[key]
        if key == "bp":
            return self.bp_name
        if key == "location":
            return self.location_name
        if key == "rec_shape":
            return self.rec_shape or None
        return getattr(self, key)


@dataclass(frozen=True)
class PageGroup:
    """The rows of one group on the page (children instead of rows for an outer group)."""

    group: Group
    rows: list[TableRow] = field(default_factory=list)
    children: list[PageGroup] = field(default_factory=list)


@dataclass
class ScoreTable:
    group_by: tuple[str, ...]
    sort: str
    filters: dict[str, str]
    page: int
    page_size: int
    num_pages: int
    total: int  # rows in the whole filtered view
    rows: list[TableRow]  # this page's
    groups: list[Group]  # the whole view's, nested for two levels
    overall: Group  # the whole view as one group: its count and bests
    page_groups: list[PageGroup]  # this page's rows under their groups
    source: str = ""  # the ATE column's poseGT source ("" each row's headline)

    @property
    def columns(self) -> tuple[Column, ...]:
        return columns_for(self.source)

    @property
    def figure_columns(self) -> tuple[Column, ...]:
        return figure_columns_for(self.source)

    @property
    def sort_column(self) -> Column:
        return sort_validate(self.sort)[0]

    @property
    def descending(self) -> bool:
        return self.sort.startswith("-")

    @property
    def has_previous(self) -> bool:
        return self.page > 1

    @property
    def has_next(self) -> bool:
        return self.page < self.num_pages

    @property
    def first_index(self) -> int:
        return (self.page - 1) * self.page_size + 1 if self.rows else 0

    @property
    def last_index(self) -> int:
        return self.first_index + len(self.rows) - 1 if self.rows else 0

    @property
    def truncated(self) -> bool:
        """The rows are not the whole view (a page, or an export capped at EXPORT_MAX_ROWS)."""
        return self.total > len(self.rows)


def _filtered(queryset: QuerySet[TableEntry], filters: Mapping[str, str]) -> QuerySet[TableEntry]:
    unknown = sorted(set(filters) - set(FILTER_FIELDS))
    if unknown:
        raise TableParamError(unknown[0], f"cannot filter by it; known: {', '.join(FILTER_FIELDS)}")
    for name, lookup in FILTER_LOOKUPS.items():
        value = filters.get(name)
        if value:
            queryset = queryset.filter(**{lookup: value})
    text = filters.get("text")
    if text:
        queryset = queryset.filter(Q(title__icontains=text) | Q(authors__icontains=text))
    return queryset


def _ordering(levels: list[GroupField], column: Column, descending: bool) -> list[OrderBy]:
    ordering = [
        F(name).asc(nulls_last=True) for level in levels for name in (*level.order, level.column)
    ]
    for expression in column.order:
        made = expression()
        ordering.append(made.desc(nulls_last=True) if descending else made.asc(nulls_last=True))
    ordering.append(F("submission_id").asc())
    return ordering


def _best_of(candidates: Iterable[Best]) -> Best | None:
    return min(candidates, key=lambda b: (b.rank, b.submission_id), default=None)


def _rollup(
    field_key: str,
    label: str,
    key: str,
    path: tuple,
    children: list[Group],
    figures: tuple[Column, ...],
) -> Group:
    best = {}
    for column in figures:
        chosen = _best_of(c.best[column.key] for c in children if column.key in c.best)
        if chosen is not None:
            best[column.key] = chosen
    return Group(
        field=field_key,
        label=label,
        key=key,
        path=path,
        count=sum(c.count for c in children),
        best=best,
        children=children,
    )


def _group_label(level: GroupField, value: object) -> str:
    text = "" if value is None else str(value)
    if level.key == "sensors":
        return " + ".join(text.split("+")) if text else "none named"
    return text


@dataclass(frozen=True)
class _Cells:
    """A view's cells of the table's summary, and the viewer's own hidden rows that the
    cells do not count (a signed-in researcher sees the published rows and their own)."""

    cells: QuerySet[TableSummary]
    own_hidden: QuerySet[TableEntry] | None = None


def _cells_of_view(
    user: User | None, visibility: str, filters: Mapping[str, str], figures: tuple[Column, ...]
) -> _Cells | None:
    """The view's cells of the table's summary (TableSummary: counts and minima kept by
    PostgreSQL), when they hold the view's counts and minima: on PostgreSQL, with no text
    filter (the other filters are the cells' columns) and every figure's minimum in them.
    A reviewer's are every cell; anyone else's the published cells, plus a signed-in user's
    own hidden rows (a few: they are aggregated apart and merged, where the rows of the
    whole view took 170–480 ms at 100,000 BSs). Else None: the rows are aggregated."""
    if connection.vendor != "postgresql" or filters.get("text"):
        return None
    if any(column.best_by not in SUMMARY_FIGURES for column in figures):
        return None
    cells = TableSummary.objects.all()
    if visibility == EVERY:
        return _Cells(_filtered(cells, filters))
    published = _Cells(_filtered(cells.filter(published=True), filters))
    if visibility == PUBLIC:
        return published
    # No question first whether they have any: aggregating none costs the same one query.
    own = TableEntry.objects.filter(published=False, owner_id_copy=user.pk)
    return _Cells(published.cells, _filtered(own, filters))


def _merged_minima(
    aggregates: list[dict[str, object]],
    own: list[dict[str, object]],
    identity: list[str],
    figures: tuple[Column, ...],
) -> list[dict[str, object]] | None:
    """The cells' aggregates with the own hidden rows' added in (counts summed, minima of
    minima), in the cells' order; None when an own row is in a group the cells lack (the
    database's collation orders the groups: the rows are aggregated instead)."""
    by_path = {tuple(a[name] for name in identity): dict(a) for a in aggregates}
    for extra in own:
        merged = by_path.get(tuple(extra[name] for name in identity))
        if merged is None:
            return None
        merged["count"] = (merged["count"] or 0) + extra["count"]
        for column in figures:
            key = f"min_{column.key}"
            values = [v for v in (merged[key], extra[key]) if v is not None]
            merged[key] = min(values) if values else None
    return list(by_path.values())


def _leaf_groups(
    queryset: QuerySet[TableEntry],
    levels: list[GroupField],
    figures: tuple[Column, ...],
    cells: _Cells | None = None,
) -> list[tuple[Group, dict[str, object]]]:
    """The innermost groups (or the whole view when ungrouped), with counts and bests, each
    with its aggregate row (which also carries the outer levels' labels, for the roll-up).
    The counts and minima come from the view's `cells` of the summary when given (a few
    hundred rows), else from its rows; the bests from its rows."""
    identity = [level.column for level in levels]
    names = list(
        dict.fromkeys(
            [
                *identity,
                *(lv.public for lv in levels),
                *(lv.display for lv in levels),
                *(name for lv in levels for name in lv.order),
            ]
        )
    )
    minima = {f"min_{c.key}": Min(c.best_expression()) for c in figures}
    order = [name for level in levels for name in (*level.order, level.column)]

    def aggregated(rows: QuerySet, count) -> list[dict[str, object]]:
        if levels:
            return list(rows.values(*names).annotate(count=count, **minima).order_by(*order))
        return [rows.aggregate(count=count, **minima)]

    # Counts and minima per group, over the whole filtered view; then each group's best.
    if cells is None:
        aggregates = aggregated(queryset, Count("pk"))
    else:
        aggregates = aggregated(cells.cells, Sum("count"))
        if cells.own_hidden is not None:
            own = aggregated(cells.own_hidden, Count("pk"))
            merged = _merged_minima(aggregates, own, identity, figures)
            aggregates = merged if merged is not None else aggregated(queryset, Count("pk"))
    if not aggregates or not aggregates[0]["count"]:
        return []
    best_rows = _best_rows(queryset, identity, figures, aggregates)
    groups = []
    for aggregate in aggregates:
        path = tuple(aggregate[name] for name in identity)
        picks = best_rows.get(path, {})
        best = {}
        for column in figures:
            rank = aggregate[f"min_{column.key}"]
            value = picks.get(f"best_{column.key}_value")
            if rank is None or value is None:
                continue
            best[column.key] = Best(
                column=column.key,
                value=value,
                rank=rank,
                submission_id=picks[f"best_{column.key}_id"],
                title=picks[f"best_{column.key}_title"],
            )
        inner = levels[-1] if levels else None
        group = Group(
            field=inner.key if inner else "",
            label=_group_label(inner, aggregate[inner.display]) if inner else "all",
            key=str(aggregate[inner.public]) if inner else "",
            path=path,
            count=aggregate["count"],
            best=best,
        )
        groups.append((group, aggregate))
    return groups


def _best_rows(
    queryset: QuerySet[TableEntry],
    identity: list[str],
    figures: tuple[Column, ...],
    aggregates: list[dict[str, object]],
) -> dict[tuple, dict[str, object]]:
    """Each group's best entry of every measure (its id, title and figure), by group path.

    Among the rows whose figure equals some group's minimum (an indexed IN per measure: a few
    rows, not the view), the first of its group ordered by the measure, then by id. A group's
    minimum rows are all among them and nothing of the group is lower, so the first is its
    best; the window sorts a handful."""
    candidates = Q()
    for column in figures:
        minima_of_column = {a[f"min_{column.key}"] for a in aggregates} - {None}
        if minima_of_column:
            candidates |= Q(In(column.best_expression(), sorted(minima_of_column)))
    if not candidates:
        return {}
    partition = [F(name) for name in identity] or None
    windows: dict[str, Window] = {}
    for column in figures:
        order = [column.best_expression().asc(nulls_last=True), F("submission_id").asc()]
        picked = (
            ("id", F("submission_id")),
            ("title", F("title")),
            ("value", column.value_expression()),
        )
        for suffix, source in picked:
            windows[f"best_{column.key}_{suffix}"] = Window(
                FirstValue(source), partition_by=partition, order_by=order
            )
    rows = (
        queryset.filter(candidates)
        .order_by()
        .annotate(**windows)
        .values(*identity, *windows)
        .distinct()
    )
    return {tuple(row[name] for name in identity): row for row in rows}


def _nest(
    leaves: list[tuple[Group, dict[str, object]]],
    levels: list[GroupField],
    figures: tuple[Column, ...],
) -> list[Group]:
    """The top level of the groups: the leaves, or for two levels their roll-ups."""
    if len(levels) < 2:
        return [group for group, _ in leaves]
    outer = levels[0]
    nested = []
    for identity, members in groupby(leaves, key=lambda pair: pair[0].path[0]):
        members = list(members)
        first = members[0][1]
        nested.append(
            _rollup(
                outer.key,
                _group_label(outer, first[outer.display]),
                str(first[outer.public]),
                (identity,),
                [group for group, _ in members],
                figures,
            )
        )
    return nested


_TEXT_FIELDS = (
    "submission_id",
    "title",
    "authors",
    "bp__key",
    "bp__name",
    "dataset__key",
    "location__key",
    "location__name",
    "environment",
    "sensors",
    "rec_shape",
    "admissible",
    "submitted_at",
    "gt_versions",
    "engine_versions",
    "vectors",
    "published",
    "rescoring",
    "bp_id",
    "dataset_id",
    "location_id",
    "figures",
    "ate_source",
    *(ate_source_field(source) for source in ATE_SOURCES),
)


def row_fields() -> tuple[str, ...]:
    """What a row is read with: its fields and the typed columns of the figures (the other
    figures come with `figures`)."""
    typed = (c.key for c in figure_columns_for() if has_figure_field(c.key))
    return (*_TEXT_FIELDS, *typed)


def _figure_of(values: dict[str, object], column: Column) -> object:
    if column.value_field in values:
        return values[column.value_field]
    return (values["figures"] or {}).get(column.value_field)


def table_row(
    values: dict[str, object],
    identity: list[str],
    figures: tuple[Column, ...],
) -> TableRow:
    return TableRow(
        submission_id=values["submission_id"],
        title=values["title"],
        authors=values["authors"],
        bp=values["bp__key"],
        bp_name=values["bp__name"],
        dataset=values["dataset__key"],
        location=values["location__key"],
        location_name=values["location__name"],
        environment=values["environment"],
        sensors=values["sensors"],
        figures={column.key: _figure_of(values, column) for column in figures},
        rec_shape=values["rec_shape"],
        admissible=values["admissible"],
        submitted_at=values["submitted_at"],
        gt_versions=list(values["gt_versions"] or []),
        engine_versions=list(values["engine_versions"] or []),
        vectors=dict(values["vectors"] or {}),
        hidden=not values["published"],
        rescoring=values["rescoring"],
        group_path=tuple(values[name] for name in identity),
        ate_source=next((c.source for c in figures if c.key == "ate_mean" and c.source), "")
        or values["ate_source"],
        ate_by_source={s: values[ate_source_field(s)] for s in ATE_SOURCES},
    )


def page_groups_of(rows: list[TableRow], groups: list[Group], depth: int) -> list[PageGroup]:
    if depth == 0:
        return []
    by_path: dict[tuple, Group] = {}
    for group in groups:
        by_path[group.path] = group
        for child in group.children:
            by_path[child.path] = child
    result: list[PageGroup] = []
    for outer_key, outer_rows in groupby(rows, key=lambda r: r.group_path[:1]):
        outer_rows = list(outer_rows)
        if depth == 1:
            result.append(PageGroup(by_path[outer_key], rows=outer_rows))
            continue
        children = [
            PageGroup(by_path[inner_key], rows=list(inner_rows))
            for inner_key, inner_rows in groupby(outer_rows, key=lambda r: r.group_path)
        ]
        result.append(PageGroup(by_path[outer_key], children=children))
    return result


def _groups_and_overall(
    queryset: QuerySet,
    levels: list[GroupField],
    figures: tuple[Column, ...],
    cells: _Cells | None = None,
) -> tuple[list[Group], Group]:
    """The view's groups (nested by `levels`) and its overall group: counts and bests."""
    leaves = _leaf_groups(queryset, levels, figures, cells)
    if not levels:
        return [], leaves[0][0] if leaves else Group("", "all", "", (), 0, {})
    groups = _nest(leaves, levels, figures)
    overall = _rollup("", "all", "", (), [group for group, _ in leaves], figures)
    overall.children = groups
    return groups, overall


# A view's groups, counts and bests (every page and sort of it shares them) are kept this long
# at most; a change of any row makes a new key at once (scoring.table.table_version).
SUMMARY_CACHE_S = 300


def _summary_key(
    user: User | None,
    *,
    version: str,
    group_by: list[GroupField],
    filters: Mapping[str, str],
    source: str,
) -> str:
    """The cache key of a view's summary (groups and overall) as `user` sees it: one per
    table version, visibility (the public's, a reviewer's every row, an owner's with their
    hidden rows), grouping, filters and source. Sort and page are not in it."""
    view = json.dumps(
        [version, table_visibility_key(user), [lv.key for lv in group_by], filters, source],
        sort_keys=True,
    )
    return f"score-table:summary:{hashlib.sha256(view.encode()).hexdigest()}"


def _summary(
    queryset: QuerySet[TableEntry],
    levels: list[GroupField],
    figures: tuple[Column, ...],
    user: User | None,
    visibility: str,
    filters: Mapping[str, str],
    source: str,
    version: str | None,
) -> tuple[list[Group], Group]:
    """The view's groups and overall group: an anonymous visitor's from the cache (shared by
    every page and sort of the view); a signed-in user's made afresh, as their table is
    (scoring.views.table: no role change or hidden row can leak through a cached copy)."""
    if user is not None and user.is_authenticated:
        cells = _cells_of_view(user, visibility, filters, figures)
        return _groups_and_overall(queryset, levels, figures, cells)
    key = _summary_key(
        user, version=version or table_version(), group_by=levels, filters=filters, source=source
    )
    groups, overall = cache.get(key) or (None, None)
    if overall is None:
        cells = _cells_of_view(user, visibility, filters, figures)
        groups, overall = _groups_and_overall(queryset, levels, figures, cells)
        cache.set(key, (groups, overall), SUMMARY_CACHE_S)
    return groups, overall


def _page_values(
    queryset: QuerySet[TableEntry], ordering: list[OrderBy], total: int, start: int, size: int
) -> list[dict[str, object]]:
    """The rows `start` to `start + size` of the view in `ordering`. A page in the back half
    is read from the end in the reversed ordering (and turned round): an index walk or a
    top-N sort skips `total - start` rows instead of `start` (the last page of 100,000 rows
    skipped 99,950)."""
    stop = min(start + size, total)
    if start <= total - stop:
        return list(queryset.order_by(*ordering).values(*row_fields())[start:stop])
    reversed_ordering = []
    for expression in ordering:
        flipped = expression.copy()
        flipped.reverse_ordering()
        reversed_ordering.append(flipped)
    back = queryset.order_by(*reversed_ordering).values(*row_fields())[total - stop : total - start]
    return list(back)[::-1]


def _view_of(
    *,
    user: User | None,
    group_by: list[str] | tuple[str, ...],
    sort: str,
    filters: Mapping[str, str] | None,
    source: str,
) -> tuple[list[GroupField], Column, bool, dict[str, str], tuple[Column, ...], str, QuerySet]:
    """A view's validated parameters, who sees which rows (`table_visibility`) and its rows
    as a query (visibility and filters)."""
    levels = [GROUP_FIELDS[key] for key in groups_validate(group_by)]
    column, descending = sort_validate(sort)
    filters = dict(filters or {})
    figures = figure_columns_for(source_validate(source))
    column = next((c for c in figures if c.key == column.key), column)
    visibility = table_visibility(user)
    rows = table_entries_visible_to(user, visibility=visibility)
    return levels, column, descending, filters, figures, visibility, _filtered(rows, filters)


def _grouped_page_values(
    queryset: QuerySet[TableEntry],
    ordering: list[OrderBy],
    identity: list[str],
    groups: list[Group],
    start: int,
    size: int,
    *,
    depth: int,
    group_terms: int,
) -> list[dict[str, object]]:
    """The rows `start` to `start + size` of a grouped view: read from the groups the page
    spans only (their counts say which, and where the page starts in the first), so that the
    database sorts those groups' rows (the ordering is by the catalog's keys, joined: no index
    serves it) instead of every row of the view. A page within one group is ordered by the
    sort alone (the group's keys are the same on every row: the first `group_terms` terms of
    `ordering`), which the sort's index serves."""
    leaves = [child for group in groups for child in group.children] if depth == 2 else groups
    spanned: list[tuple] = []
    skip = 0
    first = 0  # the index in the view of the current group's first row
    for leaf in leaves:
        if first + leaf.count > start and first < start + size:
            if not spanned:
                skip = start - first
            spanned.append(leaf.path)
        first += leaf.count
    if not spanned:
        return []
    within = Q()
    for path in spanned:
        within |= Q(**dict(zip(identity, path, strict=True)))
    if len(spanned) == 1:
        ordering = ordering[group_terms:]
    page = queryset.filter(within).order_by(*ordering).values(*row_fields())
    return list(page[skip : skip + size])


def score_table(
    *,
    user: User | None,
    group_by: list[str] | tuple[str, ...] = (),
    sort: str = DEFAULT_SORT,
    filters: Mapping[str, str] | None = None,
    page: int = 1,
    page_size: int = DEFAULT_PAGE_SIZE,
    source: str = "",
    version: str | None = None,
) -> ScoreTable:
    """One page of the score table as `user` may see it, its ATE against `source` (each
    dataset's headline poseGT source when empty).

    Rows are ordered by the group keys, then by `sort` (missing values last in both
    directions), then by BS id. Groups (and the overall count and bests) are the whole
    filtered view's, an anonymous visitor's kept in the cache under the table's `version`
    (table_version(), read when not given). A page past the last is the last. The SQL
    queries are the same few whatever the number of rows (see the module's docstring).
    """
    if not 1 <= page_size <= EXPORT_MAX_ROWS:
        raise TableParamError("size", f"{page_size} is outside 1–{EXPORT_MAX_ROWS}")
    if page < 1:
        raise TableParamError("page", f"{page} is below 1")
    levels, column, descending, filters, figures, visibility, queryset = _view_of(
        user=user, group_by=group_by, sort=sort, filters=filters, source=source
    )

    groups, overall = _summary(
        queryset, levels, figures, user, visibility, filters, source, version
    )
    total = overall.count
    num_pages = max(1, math.ceil(total / page_size))
    page = min(page, num_pages)
    identity = [level.column for level in levels]
    rows: list[TableRow] = []
    if total:
        ordering = _ordering(levels, column, descending)
        start = (page - 1) * page_size
        if levels:
            values = _grouped_page_values(
                queryset,
                ordering,
                identity,
                groups,
                start,
                page_size,
                depth=len(levels),
                group_terms=sum(len(level.order) + 1 for level in levels),
            )
        else:
            values = _page_values(queryset, ordering, total, start, page_size)
        rows = [table_row(item, identity, figures) for item in values]
    return ScoreTable(
        group_by=tuple(level.key for level in levels),
        sort=sort,
        filters=filters,
        page=page,
        page_size=page_size,
        num_pages=num_pages,
        total=total,
        rows=rows,
        groups=groups,
        overall=overall,
        page_groups=page_groups_of(rows, groups, len(levels)),
        source=source,
    )


# Rows an export reads from the server-side cursor at a time: its memory is this many rows,
# whatever the size of the view (about 2 KiB of Python objects a row).
EXPORT_CHUNK_ROWS = 500


@dataclass(frozen=True)
class TableExport:
    """A whole view to export: its summary (`table`, with no rows: its groups, counts and
    bests), the number of rows exported (the view's, up to EXPORT_MAX_ROWS) and the rows,
    read as they are consumed (`rows`, an iterator: once)."""

    table: ScoreTable
    exported: int
    rows: Iterator[TableRow]
    versions: Callable[[], tuple[list[str], list[str]]]

    @property
    def truncated(self) -> bool:
        return self.table.total > self.exported


def score_table_export(
    *,
    user: User | None,
    group_by: list[str] | tuple[str, ...] = (),
    sort: str = DEFAULT_SORT,
    filters: Mapping[str, str] | None = None,
    source: str = "",
    version: str | None = None,
) -> TableExport:
    """The whole view (as `score_table` orders it, its first EXPORT_MAX_ROWS rows) for an
    export that streams: the summary now, the rows through a server-side cursor
    (`QuerySet.iterator`, EXPORT_CHUNK_ROWS at a time) as the export is written, so that the
    export's memory does not grow with the view. `versions()` reads the GT and engine
    versions behind the exported rows (a query of its own: the LaTeX header names them before
    the rows)."""
    levels, column, descending, filters, figures, visibility, queryset = _view_of(
        user=user, group_by=group_by, sort=sort, filters=filters, source=source
    )
    groups, overall = _summary(
        queryset, levels, figures, user, visibility, filters, source, version
    )
    total = overall.count
    exported = min(total, EXPORT_MAX_ROWS)
    identity = [level.column for level in levels]
    ordered = queryset.order_by(*_ordering(levels, column, descending))
    table = ScoreTable(
        group_by=tuple(level.key for level in levels),
        sort=sort,
        filters=filters,
        page=1,
        page_size=EXPORT_MAX_ROWS,
        num_pages=max(1, math.ceil(total / EXPORT_MAX_ROWS)),
        total=total,
        rows=[],
        groups=groups,
        overall=overall,
        page_groups=[],
        source=source,
    )

    def rows() -> Iterator[TableRow]:
        if not exported:
            return
        values = ordered.values(*row_fields())[:exported].iterator(chunk_size=EXPORT_CHUNK_ROWS)
        for item in values:
            yield table_row(item, identity, figures)

    def versions() -> tuple[list[str], list[str]]:
        gt: set[str] = set()
        engines: set[str] = set()
        if exported:
            labels = ordered.values_list("gt_versions", "engine_versions")[:exported]
            for gt_labels, engine_labels in labels.iterator(chunk_size=EXPORT_CHUNK_ROWS * 4):
                gt.update(gt_labels or ())
                engines.update(engine_labels or ())
        return sorted(gt), sorted(engines)

    return TableExport(table=table, exported=exported, rows=rows(), versions=versions)
