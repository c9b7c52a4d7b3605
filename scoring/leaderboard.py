"""The score table as a read: rows, groups, sorting, filters, visibility, exports.

Everything here reads `TableEntry`, the score table's read model (one row per scored BS with
its headline figures against the current ground truth, see `scoring.table`), so that a page
costs the same few SQL queries whatever the number of BSs:

- the catalog choices that validate the URL's parameters (`table_choices`, 4 small queries);
- one GROUP BY query for the groups' counts and the minimum of every measure, over the whole
  filtered view (not the page);
- one query for which entry is each group's best, with its title: over the few rows whose
  figure equals a group's minimum (`measure IN (minima)`, indexed), window functions
  (FIRST_VALUE ... OVER (PARTITION BY the group keys ORDER BY the measure NULLS LAST, id));
- one query for the rows of the page (LIMIT/OFFSET, ordered by the group keys, then the sort).

Nested groups (BP within dataset) are computed at the inner level only; the outer groups'
counts and bests are rolled up from them in Python (the minimum of minima is the minimum).

Visibility (as `submissions.selectors`): a published BS is everyone's; a scored BS that is not
published (hidden) is its owner's, the reviewers' and the curators'. Drafts never have a row.

Missing figures sort last in both directions (`NULLS LAST`), and a text column sorts its empty
values last too. ME sorts, and its best is chosen, on |ME mean|: a map errs by shrinking or by
growing. The view's state is the URL's query string: `table_params_from_query` reads and
validates it, `TableParams.query` writes it back.
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from datetime import datetime
from itertools import groupby
from urllib.parse import urlencode

from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db.models import Count, Expression, F, Min, Q, QuerySet, TextField, Value, Window
from django.db.models.expressions import OrderBy
from django.db.models.functions import Cast, FirstValue, NullIf

from catalog.models import (
    POSE_SOURCE_NAMES,
    BenchmarkProblem,
    Dataset,
    EnvironmentType,
    Location,
    PoseSource,
    SensorStream,
)
from portal.errors import DomainError
from portal.roles import is_reviewer
from scoring.latex import latex_text
from scoring.models import Score, TableEntry
from scoring.numbers import figure_latex
from scoring.table import LOWER_IS_BETTER

User = AbstractBaseUser | AnonymousUser

DEFAULT_SORT = "ate_mean"
DEFAULT_PAGE_SIZE = 50
MAX_PAGE_SIZE = 500  # what a page may ask for in the URL
EXPORT_MAX_ROWS = 10_000  # an export takes the whole view, up to this many rows
MAX_GROUP_LEVELS = 2
MAX_TEXT_LENGTH = 200
MAX_PAGE = 1_000_000
EXPORT_FORMATS = ("csv", "json", "latex")
MAX_COMPARE = 8  # BSs overlaid on one comparison page
COMPARE_CANDIDATES = 200  # BSs of an instance offered to choose from (best ATE first)


class TableParamError(DomainError):
    """A parameter of the score table's URL (or of `score_table`) is not one it knows."""

    code = "invalid_parameter"

    def __init__(self, param: str, message: str) -> None:
        super().__init__(f"{param}: {message}")
        self.param = param
        self.field = param
        self.message = message


# --------------------------------------------------------------------------------------------
# Columns and groups


def _field(name: str) -> Callable[[], Expression]:
    return lambda: F(name)


def _blank_last(name: str) -> Callable[[], Expression]:
    """An empty text is a missing value: NULL for the ordering, so that it sorts last."""
    return lambda: NullIf(F(name), Value(""))


def _empty_list_last(name: str) -> Callable[[], Expression]:
    return lambda: NullIf(Cast(F(name), TextField()), Value("[]"))


@dataclass(frozen=True)
class Column:
    """A column of the table. `key` is its name in the URL (`sort=key` / `sort=-key`), in the
    CSV and JSON exports and in `TableRow.figures` for the measures."""

    key: str
    label: str
    kind: str  # "text", "figure", "bool", "date" or "list"
    order: tuple[Callable[[], Expression], ...]
    unit: str = ""
    decimals: int = 3  # LaTeX: fixed decimals of a figure
    vector: str = ""  # the key of its D4.1 vector in TableEntry.vectors
    best_by: str = ""  # a measure: the field whose minimum is the group's best
    descending_first: bool = False  # the first click on its header sorts it descending
    latex_label: str = ""  # LaTeX source (written here, never user text)
    field: str = ""  # the TableEntry field of its figure, when it is not `key`
    source: str = ""  # ATE: the poseGT source it is against ("" each dataset's headline)

    @property
    def value_field(self) -> str:
        return self.field or self.key

    @property
    def is_figure(self) -> bool:
        return self.kind == "figure"

    @property
    def lower_is_better(self) -> bool:
        return self.best_by in LOWER_IS_BETTER


def _figure(
    key: str, label: str, unit: str, decimals: int, vector: str, latex: str, best_by: str = ""
) -> Column:
    best_by = best_by or key
    return Column(
        key=key,
        label=label,
        kind="figure",
        order=(_field(best_by),),
        unit=unit,
        decimals=decimals,
        vector=vector,
        best_by=best_by,
        latex_label=latex,
    )


COLUMNS: tuple[Column, ...] = (
    Column("title", "Title", "text", (_field("title"),), latex_label="BS"),
    Column("authors", "Authors", "text", (_blank_last("authors"),), latex_label="Authors"),
    Column("bp", "BP", "text", (_field("bp__order"), _field("bp__key")), latex_label="BP"),
    Column("dataset", "Dataset", "text", (_field("dataset__key"),), latex_label="Dataset"),
    Column("location", "Location", "text", (_field("location__name"),), latex_label="Location"),
    Column("environment", "Environment", "text", (_field("environment"),), latex_label="Env."),
    Column("sensors", "Sensor streams", "text", (_blank_last("sensors"),), latex_label="Sensors"),
    _figure("ate_mean", "ATE mean", "m", 3, "ate", "ATE [m]"),
    _figure("rpe_translation", "RPE transl.", "m", 4, "rpe_translation", "RPE$_t$ [m]"),
    _figure("rpe_rotation", "RPE rot.", "rad", 4, "rpe_rotation", "RPE$_r$ [rad]"),
    _figure("me_mean", "ME mean", "", 4, "me", "ME", best_by="me_abs_mean"),
    _figure("sle_mean", "SLE mean", "m", 3, "sle", "SLE [m]"),
    _figure("rec_realtime_factor", "REC real-time factor", "", 2, "rec", "REC RTF"),
    Column("rec_shape", "REC shape", "text", (_blank_last("rec_shape"),), latex_label="REC"),
    Column(
        "admissible",
        "Admissible",
        "bool",
        (_field("admissible"),),
        descending_first=True,
        latex_label="Adm.",
    ),
    Column(
        "submitted_at",
        "Submitted",
        "date",
        (_field("submitted_at"),),
        descending_first=True,
        latex_label="Submitted",
    ),
    Column(
        "gt_versions",
        "GT versions",
        "list",
        (_empty_list_last("gt_versions"),),
        latex_label="GT",
    ),
)
COLUMN_BY_KEY = {column.key: column for column in COLUMNS}
FIGURE_COLUMNS = tuple(column for column in COLUMNS if column.is_figure)
# `?source=`: the ATE column against one poseGT source for every row; absent, each row's
# dataset's headline source (its independent GT: GROUNDTRUTH indoors, RTK-GPS outdoors).
ATE_SOURCES = tuple(PoseSource.values)
HEADLINE_SOURCE_LABEL = "headline poseGT"


def ate_source_field(source: str) -> str:
    """The TableEntry field of the ATE mean against `source` ("" the headline's)."""
    return f"ate_{source}" if source else "ate_mean"


def _ate_column(source: str) -> Column:
    name = POSE_SOURCE_NAMES[source]
    headline = COLUMN_BY_KEY["ate_mean"]
    field_name = ate_source_field(source)
    return replace(
        headline,
        label=f"ATE mean vs {name}",
        order=(_field(field_name),),
        vector=field_name,
        best_by=field_name,
        latex_label=f"ATE [m] vs {latex_text(name)}",
        field=field_name,
        source=source,
    )


def columns_for(source: str) -> tuple[Column, ...]:
    """The table's columns with the ATE column against `source` (the keys stay the same: a
    view's sort and exports keep their names whatever the source)."""
    if not source:
        return COLUMNS
    ate = _ate_column(source)
    return tuple(ate if column.key == "ate_mean" else column for column in COLUMNS)


def figure_columns_for(source: str) -> tuple[Column, ...]:
    return tuple(column for column in columns_for(source) if column.is_figure)


def source_validate(source: str) -> str:
    if source and source not in ATE_SOURCES:
        raise TableParamError(
            "source", f"no poseGT source {source!r}; known: {', '.join(ATE_SOURCES)}"
        )
    return source


# What the labels of a D4.1 vector's items are (REC's vector is its own summary).
VECTOR_LABELS = ("mean", "std", "mean − 3σ", "mean + 3σ")
REC_VECTOR_LABELS = ("total running time (s)", "real-time factor", "growth exponent b", "shape")


@dataclass(frozen=True)
class GroupField:
    key: str
    label: str
    column: str  # the TableEntry column that identifies a group
    public: str  # the value a group shows in the URL and the exports (a key)
    display: str  # the field a group is labelled with
    order: tuple[str, ...]  # the order of the groups


GROUP_FIELDS: dict[str, GroupField] = {
    "dataset": GroupField(
        "dataset", "Dataset", "dataset_id", "dataset__key", "dataset__key", ("dataset__key",)
    ),
    "location": GroupField(
        "location",
        "Location",
        "location_id",
        "location__key",
        "location__name",
        ("location__name", "location__key"),
    ),
    "bp": GroupField("bp", "BP", "bp_id", "bp__key", "bp__name", ("bp__order", "bp__key")),
    "sensors": GroupField(
        "sensors", "Sensor streams", "sensors", "sensors", "sensors", ("sensors",)
    ),
    "environment": GroupField(
        "environment",
        "Environment",
        "environment",
        "environment",
        "environment",
        ("environment",),
    ),
}
FILTER_FIELDS = ("bp", "dataset", "location", "environment", "sensors", "text")
_FILTER_LOOKUPS = {
    "bp": "bp__key",
    "dataset": "dataset__key",
    "location": "location__key",
    "environment": "environment",
    "sensors": "sensors",
}


# --------------------------------------------------------------------------------------------
# Visibility


def table_entries_visible_to(user: User | None) -> QuerySet[TableEntry]:
    """The rows a user may see: published ones; their own hidden ones; for reviewers and
    curators every hidden one. (A row exists only for a scored BS: never a draft.)"""
    queryset = TableEntry.objects.all()
    if user is None or not user.is_authenticated:
        return queryset.filter(published=True)
    if is_reviewer(user):
        return queryset
    return queryset.filter(Q(published=True) | Q(owner_id_copy=user.pk))


# --------------------------------------------------------------------------------------------
# Parameters


@dataclass(frozen=True)
class TableChoices:
    """The values the filters accept (from the catalog), as (key, label) pairs."""

    bps: tuple[tuple[str, str], ...]
    datasets: tuple[tuple[str, str], ...]
    locations: tuple[tuple[str, str], ...]
    environments: tuple[tuple[str, str], ...]
    streams: tuple[tuple[str, str], ...]


def table_choices() -> TableChoices:
    """The catalog's BPs, datasets, locations, environment types and sensor streams."""
    return TableChoices(
        bps=tuple(BenchmarkProblem.objects.order_by("order", "key").values_list("key", "name")),
        datasets=tuple(Dataset.objects.order_by("key").values_list("key", "key")),
        locations=tuple(Location.objects.order_by("name").values_list("key", "name")),
        environments=tuple(EnvironmentType.choices),
        streams=tuple(SensorStream.objects.order_by("key").values_list("key", "name")),
    )


def table_sensor_options(*, user: User | None) -> list[str]:
    """The combinations of sensor streams the user's visible rows have (for the filter)."""
    return list(
        table_entries_visible_to(user)
        .order_by("sensors")
        .values_list("sensors", flat=True)
        .distinct()
    )


@dataclass(frozen=True)
class TableParams:
    """The state of a score-table view, as its URL says it."""

    group_by: tuple[str, ...] = ()
    sort: str = DEFAULT_SORT
    filters: Mapping[str, str] = field(default_factory=dict)
    page: int = 1
    page_size: int = DEFAULT_PAGE_SIZE
    format: str = ""
    source: str = ""  # ATE's poseGT source; "" each dataset's headline

    def query(self, **changes: object) -> str:
        """The query string of this state with `changes` applied (None removes a value);
        defaults are left out, so that equal views have equal URLs."""
        state = replace(self, **changes) if changes else self
        pairs: list[tuple[str, str]] = [("group", key) for key in state.group_by]
        pairs += [(key, state.filters[key]) for key in FILTER_FIELDS if state.filters.get(key)]
        if state.source:
            pairs.append(("source", state.source))
        if state.sort != DEFAULT_SORT:
            pairs.append(("sort", state.sort))
        if state.page_size != DEFAULT_PAGE_SIZE:
            pairs.append(("size", str(state.page_size)))
        if state.page != 1:
            pairs.append(("page", str(state.page)))
        if state.format:
            pairs.append(("format", state.format))
        return urlencode(pairs)


QUERY_PARAMS = frozenset({"group", "sort", "page", "size", "format", "source", *FILTER_FIELDS})


def _values(query: Mapping[str, object], name: str) -> list[str]:
    if hasattr(query, "getlist"):
        raw = query.getlist(name)
    else:
        value = query.get(name)
        raw = [] if value is None else value if isinstance(value, list | tuple) else [value]
    return [str(value).strip() for value in raw if str(value).strip()]


def _single(query: Mapping[str, object], name: str) -> str:
    values = _values(query, name)
    if len(values) > 1:
        raise TableParamError(name, f"given {len(values)} times; give it once")
    return values[0] if values else ""


def _integer(text: str, name: str, low: int, high: int, default: int) -> int:
    if not text:
        return default
    if not re.fullmatch(r"[0-9]{1,9}", text):
        raise TableParamError(name, f"{text!r} is not a whole number")
    number = int(text)
    if not low <= number <= high:
        raise TableParamError(name, f"{number} is outside {low}–{high}")
    return number


def groups_validate(group_by: Iterable[str]) -> tuple[str, ...]:
    """0 to 2 distinct grouping fields, each one of GROUP_FIELDS."""
    keys = tuple(group_by)
    for key in keys:
        if key not in GROUP_FIELDS:
            raise TableParamError(
                "group", f"cannot group by {key!r}; known: {', '.join(GROUP_FIELDS)}"
            )
    if len(set(keys)) != len(keys):
        raise TableParamError("group", f"{', '.join(keys)} names a field twice")
    if len(keys) > MAX_GROUP_LEVELS:
        raise TableParamError("group", f"at most {MAX_GROUP_LEVELS} levels, not {len(keys)}")
    return keys


def sort_validate(sort: str) -> tuple[Column, bool]:
    """The column and direction (descending?) of `key` or `-key`."""
    descending = sort.startswith("-")
    column = COLUMN_BY_KEY.get(sort.removeprefix("-"))
    if column is None:
        raise TableParamError("sort", f"no column {sort!r}; known: {', '.join(COLUMN_BY_KEY)}")
    return column, descending


def _sensors_normalized(text: str, streams: set[str]) -> str:
    parts = [part.strip() for part in re.split(r"[+ ]", text) if part.strip()]
    unknown = [part for part in parts if part not in streams]
    if unknown:
        raise TableParamError(
            "sensors",
            f"unknown sensor streams {', '.join(unknown)}; known: " + ", ".join(sorted(streams)),
        )
    return "+".join(sorted(set(parts)))


def table_params_from_query(
    query: Mapping[str, object], *, choices: TableChoices | None = None
) -> TableParams:
    """Read and validate a score-table URL's query string (a QueryDict or a plain mapping).

    Parameters: `group` (repeated, or comma-separated; 0–2 of dataset, location, bp,
    sensors, environment), `sort` (a column key, `-` for descending), the filters `bp`,
    `dataset`, `location` (catalog keys), `environment`, `sensors` (stream keys joined by
    `+`), `text` (in titles and authors), `page`, `size`, `format` (csv, json, latex) and
    `source` (the poseGT source of the ATE column: groundtruth, gps, extended).
    Empty values count as absent (an unset form field). Anything else → TableParamError.
    """
    unknown = sorted(set(query.keys()) - QUERY_PARAMS)
    if unknown:
        raise TableParamError(
            unknown[0], f"unknown parameter; known: {', '.join(sorted(QUERY_PARAMS))}"
        )
    for name in sorted(query.keys()):
        # PostgreSQL refuses NUL in text: say so instead of failing in the query.
        if any("\x00" in str(value) for value in _values(query, name)):
            raise TableParamError(name, "must not contain NUL characters")
    choices = choices or table_choices()
    group_by = groups_validate(
        part.strip()
        for value in _values(query, "group")
        for part in value.split(",")
        if part.strip()
    )
    sort = _single(query, "sort") or DEFAULT_SORT
    sort_validate(sort)
    filters: dict[str, str] = {}
    allowed = {
        "bp": choices.bps,
        "dataset": choices.datasets,
        "location": choices.locations,
        "environment": choices.environments,
    }
    for name, pairs in allowed.items():
        value = _single(query, name)
        if not value:
            continue
        keys = [key for key, _ in pairs]
        if value not in keys:
            shown = ", ".join(keys[:20]) + (" …" if len(keys) > 20 else "")
            raise TableParamError(name, f"no {name} {value!r}; known: {shown}")
        filters[name] = value
    sensors = _single(query, "sensors")
    if sensors:
        filters["sensors"] = _sensors_normalized(sensors, {key for key, _ in choices.streams})
    text = _single(query, "text")
    if len(text) > MAX_TEXT_LENGTH:
        raise TableParamError("text", f"longer than {MAX_TEXT_LENGTH} characters")
    if text:
        filters["text"] = text
    export = _single(query, "format")
    if export and export not in EXPORT_FORMATS:
        raise TableParamError("format", f"{export!r}; known: {', '.join(EXPORT_FORMATS)}")
    return TableParams(
        group_by=group_by,
        sort=sort,
        filters=filters,
        page=_integer(_single(query, "page"), "page", 1, MAX_PAGE, 1),
        page_size=_integer(_single(query, "size"), "size", 1, MAX_PAGE_SIZE, DEFAULT_PAGE_SIZE),
        format=export,
        source=source_validate(_single(query, "source")),
    )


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
    figures: dict[str, float | None]  # FIGURE_COLUMNS keys (ATE: against the view's source)
    rec_shape: str
    admissible: bool
    submitted_at: datetime | None
    gt_versions: list[str]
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
    for name, lookup in _FILTER_LOOKUPS.items():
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
    figures: tuple[Column, ...] = FIGURE_COLUMNS,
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


def _leaf_groups(
    queryset: QuerySet[TableEntry],
    levels: list[GroupField],
    figures: tuple[Column, ...] = FIGURE_COLUMNS,
) -> list[tuple[Group, dict[str, object]]]:
    """The innermost groups (or the whole view when ungrouped), with counts and bests, each
    with its aggregate row (which also carries the outer levels' labels, for the roll-up)."""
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
    minima = {f"min_{c.key}": Min(c.best_by) for c in figures}
    # 1. Counts and minima per group, over the whole filtered view.
    if levels:
        order = [name for level in levels for name in (*level.order, level.column)]
        aggregates = list(
            queryset.values(*names).annotate(count=Count("pk"), **minima).order_by(*order)
        )
    else:
        aggregates = [queryset.aggregate(count=Count("pk"), **minima)]
    if not aggregates or not aggregates[0]["count"]:
        return []
    # 2. Which entry is each group's best: among the rows whose figure equals some group's
    # minimum (an indexed IN per measure: a few rows, not the view), the first of its group
    # ordered by the measure, then by id. A group's minimum rows are all among them and
    # nothing of the group is lower, so the first is its best; the window sorts a handful.
    candidates = Q()
    for column in figures:
        minima_of_column = {a[f"min_{column.key}"] for a in aggregates} - {None}
        if minima_of_column:
            candidates |= Q(**{f"{column.best_by}__in": sorted(minima_of_column)})
    partition = [F(name) for name in identity] or None
    windows: dict[str, Window] = {}
    for column in figures:
        order = [F(column.best_by).asc(nulls_last=True), F("submission_id").asc()]
        picked = (("id", "submission_id"), ("title", "title"), ("value", column.value_field))
        for suffix, source in picked:
            windows[f"best_{column.key}_{suffix}"] = Window(
                FirstValue(source), partition_by=partition, order_by=order
            )
    best_rows = (
        {
            tuple(row[name] for name in identity): row
            for row in queryset.filter(candidates)
            .order_by()
            .annotate(**windows)
            .values(*identity, *windows)
            .distinct()
        }
        if candidates
        else {}
    )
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


def _nest(
    leaves: list[tuple[Group, dict[str, object]]],
    levels: list[GroupField],
    figures: tuple[Column, ...] = FIGURE_COLUMNS,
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


_ROW_FIELDS = (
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
    "vectors",
    "published",
    "rescoring",
    "bp_id",
    "dataset_id",
    "location_id",
    *(column.key for column in FIGURE_COLUMNS),
    "ate_source",
    *(ate_source_field(source) for source in ATE_SOURCES),
)


def _row(
    values: dict[str, object],
    identity: list[str],
    figures: tuple[Column, ...] = FIGURE_COLUMNS,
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
        figures={column.key: values[column.value_field] for column in figures},
        rec_shape=values["rec_shape"],
        admissible=values["admissible"],
        submitted_at=values["submitted_at"],
        gt_versions=list(values["gt_versions"] or []),
        vectors=dict(values["vectors"] or {}),
        hidden=not values["published"],
        rescoring=values["rescoring"],
        group_path=tuple(values[name] for name in identity),
        ate_source=next((c.source for c in figures if c.key == "ate_mean" and c.source), "")
        or values["ate_source"],
        ate_by_source={s: values[ate_source_field(s)] for s in ATE_SOURCES},
    )


def _page_groups(rows: list[TableRow], groups: list[Group], depth: int) -> list[PageGroup]:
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


def score_table(
    *,
    user: User | None,
    group_by: list[str] | tuple[str, ...] = (),
    sort: str = DEFAULT_SORT,
    filters: Mapping[str, str] | None = None,
    page: int = 1,
    page_size: int = DEFAULT_PAGE_SIZE,
    source: str = "",
) -> ScoreTable:
    """One page of the score table as `user` may see it, its ATE against `source` (each
    dataset's headline poseGT source when empty).

    Rows are ordered by the group keys, then by `sort` (missing values last in both
    directions), then by BS id. Groups (and the overall count and bests) are the whole
    filtered view's. A page past the last is the last. The SQL queries are the same few
    whatever the number of rows (see the module's docstring).
    """
    levels = [GROUP_FIELDS[key] for key in groups_validate(group_by)]
    column, descending = sort_validate(sort)
    filters = dict(filters or {})
    if not 1 <= page_size <= EXPORT_MAX_ROWS:
        raise TableParamError("size", f"{page_size} is outside 1–{EXPORT_MAX_ROWS}")
    if page < 1:
        raise TableParamError("page", f"{page} is below 1")
    figures = figure_columns_for(source_validate(source))
    column = next((c for c in figures if c.key == column.key), column)
    queryset = _filtered(table_entries_visible_to(user), filters)

    leaves = _leaf_groups(queryset, levels, figures)
    if levels:
        groups = _nest(leaves, levels, figures)
        overall = _rollup("", "all", "", (), [group for group, _ in leaves], figures)
        overall.children = groups
    else:
        groups = []
        overall = leaves[0][0] if leaves else Group("", "all", "", (), 0, {})
    total = overall.count
    num_pages = max(1, math.ceil(total / page_size))
    page = min(page, num_pages)
    identity = [level.column for level in levels]
    rows: list[TableRow] = []
    if total:
        start = (page - 1) * page_size
        values = queryset.order_by(*_ordering(levels, column, descending)).values(*_ROW_FIELDS)[
            start : start + page_size
        ]
        rows = [_row(item, identity, figures) for item in values]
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
        page_groups=_page_groups(rows, groups, len(levels)),
        source=source,
    )


# --------------------------------------------------------------------------------------------
# The comparison page's reads


def instance_entries(
    *,
    user: User | None,
    bp_key: str,
    dataset_key: str,
    source: str = "",
    limit: int = COMPARE_CANDIDATES,
) -> list[TableRow]:
    """The BSs of one BP instance the user may see, best ATE (against `source`, the
    headline's when empty) first, missing last."""
    values = (
        table_entries_visible_to(user)
        .filter(bp__key=bp_key, dataset__key=dataset_key)
        .order_by(
            F(ate_source_field(source_validate(source))).asc(nulls_last=True), "submission_id"
        )
        .values(*_ROW_FIELDS)[:limit]
    )
    return [_row(item, [], figure_columns_for(source)) for item in values]


def ate_scores(*, submission_ids: list[int], source: str = "") -> dict[int, Score]:
    """The newest ATE score of each BS against `source` (the headline one when empty: the
    one its table row shows), with the GT versions it was computed against. Two queries
    whatever the number of BSs."""
    scores: dict[int, Score] = {}
    against = {"gt_source": source} if source else {"headline": True}
    queryset = (
        Score.objects.filter(submission_id__in=submission_ids, measure="ate", **against)
        .prefetch_related("gt_versions__series")
        .order_by("submission_id", "-created_at", "-pk")
    )
    for score in queryset:
        scores.setdefault(score.submission_id, score)
    return scores


def compare_ids_from_query(query: Mapping[str, object]) -> list[int]:
    """The `bs` parameters of a comparison URL: distinct BS ids, at most MAX_COMPARE (its
    `source` is read by `compare_source_from_query`)."""
    unknown = sorted(set(query.keys()) - {"bs", "source"})
    if unknown:
        raise TableParamError(unknown[0], "unknown parameter; known: bs, source")
    ids: list[int] = []
    for text in _values(query, "bs"):
        for part in text.split(","):
            if part.strip():
                number = _integer(part.strip(), "bs", 1, 2**63 - 1, 0)
                if number not in ids:
                    ids.append(number)
    if len(ids) > MAX_COMPARE:
        raise TableParamError("bs", f"at most {MAX_COMPARE} BSs at once, not {len(ids)}")
    return ids


def compare_source_from_query(query: Mapping[str, object]) -> str:
    return source_validate(_single(query, "source"))


# --------------------------------------------------------------------------------------------
# Exports: the whole filtered, sorted view (score_table with page_size=EXPORT_MAX_ROWS)

# Beside each figure its D4.1 vector's other items, as the JSON's `vectors` has them (REC's
# vector is its own summary: total running time, real-time factor, growth exponent, shape).
_VECTOR_SUFFIXES = ("std", "ci3_low", "ci3_high")
_REC_CSV = (("rec_total_s", 0), ("rec_growth_exponent", 2))


def _csv_figure_names(column: Column) -> list[str]:
    if column.vector == "rec":
        return [column.key, *(name for name, _ in _REC_CSV)]
    return [column.key, *(f"{column.key}_{suffix}" for suffix in _VECTOR_SUFFIXES)]


CSV_COLUMNS = (
    "submission_id",
    "title",
    "authors",
    "bp",
    "dataset",
    "location",
    "environment",
    "sensors",
    *(name for column in FIGURE_COLUMNS for name in _csv_figure_names(column)),
    "ate_source",
    *(ate_source_field(source) for source in ATE_SOURCES),
    "rec_shape",
    "admissible",
    "submitted_at",
    "gt_versions",
    "hidden",
    "rescoring",
)
# A line that starts with one of these is a formula to a spreadsheet; a CR or LF inside a
# field starts a line of its own there, so each line gets the guard.
_FORMULA_LINE_START = re.compile(r"(?:^|(?<=[\r\n]))(?=[=+\-@\t])")


def _csv_text(text: str) -> str:
    """Text a spreadsheet will not run as a formula: a quote before each line's formula
    start (OWASP's advice, line by line: `Benign\r=cmd` is two lines in a spreadsheet)."""
    return _FORMULA_LINE_START.sub("'", text)


def _finite(number: object) -> object:
    if isinstance(number, float) and not math.isfinite(number):
        return None
    return number


def _csv_number(value: object) -> str:
    return repr(value) if isinstance(value, int | float) and _finite(value) is not None else ""


def _csv_figures(row: TableRow, column: Column) -> list[str]:
    vector = row.vectors.get(column.vector)
    vector = vector if isinstance(vector, list) else []

    def item(index: int) -> str:
        return _csv_number(vector[index]) if index < len(vector) else ""

    if column.vector == "rec":
        return [_csv_number(row.figures[column.key]), *(item(i) for _, i in _REC_CSV)]
    return [_csv_number(row.figures[column.key]), item(1), item(2), item(3)]


def _csv_record(row: TableRow, figure_columns: tuple[Column, ...]) -> list[object]:
    figures = [text for c in figure_columns for text in _csv_figures(row, c)]
    return [
        row.submission_id,
        _csv_text(row.title),
        _csv_text(row.authors),
        row.bp,
        row.dataset,
        _csv_text(row.location),
        row.environment,
        row.sensors,
        *figures,
        row.ate_source,
        *(_csv_number(row.ate_by_source.get(source)) for source in ATE_SOURCES),
        row.rec_shape,
        "yes" if row.admissible else "no",
        row.submitted_at.isoformat() if row.submitted_at else "",
        _csv_text("; ".join(row.gt_versions)),
        "yes" if row.hidden else "no",
        "yes" if row.rescoring else "no",
    ]


def table_csv(table: ScoreTable) -> str:
    """The rows as CSV: one header line, then a line per BS, in the view's order; figures
    at full precision with their D4.1 vectors, missing ones empty; `ate_source` names the
    poseGT source of each row's ATE (the view's `source`, or the row's headline), and
    `ate_<source>` gives its ATE mean against every source."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for row in table.rows:
        record = _csv_record(row, table.figure_columns)
        if any(isinstance(value, str) and "\r" in value for value in record):
            out.write(_csv_line_quoting_cr(record))
        else:
            writer.writerow(record)
    return out.getvalue()


def _csv_line_quoting_cr(record: list[object]) -> str:
    """A CSV line whose fields holding a CR are quoted too (Python's csv quotes a field for
    the line terminator's characters only, here LF: a bare CR would end the line for
    spreadsheets that read CR as a line break)."""
    line = io.StringIO()
    csv.writer(line, lineterminator="\r\n").writerow(record)
    return line.getvalue()[:-2] + "\n"


def row_json(row: TableRow) -> dict[str, object]:
    """A row as the JSON export has it (a non-finite number, if any, becomes null there)."""
    return {
        "submission_id": row.submission_id,
        "title": row.title,
        "authors": row.authors,
        "bp": row.bp,
        "bp_name": row.bp_name,
        "dataset": row.dataset,
        "location": row.location,
        "environment": row.environment,
        "sensors": row.sensors.split("+") if row.sensors else [],
        **row.figures,
        "ate_source": row.ate_source or None,
        "ate_by_source": row.ate_by_source,
        "rec_shape": row.rec_shape or None,
        "admissible": row.admissible,
        "submitted_at": row.submitted_at.isoformat() if row.submitted_at else None,
        "gt_versions": row.gt_versions,
        "vectors": row.vectors,
        "hidden": row.hidden,
        "rescoring": row.rescoring,
    }


def _best_json(best: dict[str, Best]) -> dict[str, object]:
    return {
        key: {"submission_id": b.submission_id, "title": b.title, "value": b.value}
        for key, b in best.items()
    }


def _group_json(group: Group) -> dict[str, object]:
    return {
        "field": group.field,
        "key": group.key,
        "label": group.label,
        "count": group.count,
        "best": _best_json(group.best),
        "groups": [_group_json(child) for child in group.children],
    }


def table_json(table: ScoreTable) -> str:
    """The view (grouping, sort, filters), the columns, every row with its figures and D4.1
    vectors, the groups with their counts and bests, and the overall bests."""
    document = {
        "view": {
            "group_by": list(table.group_by),
            "sort": table.sort,
            "filters": table.filters,
            "source": table.source or None,
        },
        "total": table.total,
        "exported": len(table.rows),
        "truncated": table.truncated,
        "columns": [
            {
                "key": c.key,
                "label": c.label,
                "unit": c.unit,
                "lower_is_better": c.lower_is_better if c.is_figure else None,
                "vector": c.vector or None,
            }
            for c in table.columns
        ],
        "vector_items": {"default": list(VECTOR_LABELS), "rec": list(REC_VECTOR_LABELS)},
        "rows": [row_json(row) for row in table.rows],
        "groups": [_group_json(group) for group in table.groups],
        "best": _best_json(table.overall.best),
    }
    # No indent: only then does the json module use its C encoder (10,000 rows in ~0.2 s).
    try:
        return json.dumps(document, ensure_ascii=False, allow_nan=False)
    except ValueError:  # NaN or infinity somewhere: JSON has no such numbers, null instead
        return json.dumps(_json_finite(document), ensure_ascii=False, allow_nan=False)


def _json_finite(value: object) -> object:
    if isinstance(value, dict):
        return {key: _json_finite(item) for key, item in value.items()}
    if isinstance(value, list):
        return [_json_finite(item) for item in value]
    return _finite(value)


def _latex_number(value: float | None, bold: bool) -> str:
    text = figure_latex(value)
    return rf"\textbf{{{text}}}" if bold and text != "--" else text


def _latex_columns(table: ScoreTable) -> list[Column]:
    """The paper's columns: the grouped fields are the group headers instead."""
    keys = [
        "title",
        "authors",
        "bp",
        "dataset",
        "sensors",
        *(c.key for c in FIGURE_COLUMNS),
        "rec_shape",
        "admissible",
    ]
    by_key = {column.key: column for column in table.columns}
    return [by_key[key] for key in keys if key not in table.group_by]


def _latex_cell(row: TableRow, column: Column, best: dict[str, Best]) -> str:
    if column.is_figure:
        chosen = best.get(column.key)
        bold = chosen is not None and chosen.submission_id == row.submission_id
        return _latex_number(row.figures[column.key], bold)
    if column.key == "title":
        marks = [
            r" \emph{(hidden)}" if row.hidden else "",
            r" \emph{(re-scoring)}" if row.rescoring else "",
        ]
        return latex_text(row.title) + "".join(marks)
    if column.key == "admissible":
        return "yes" if row.admissible else "no"
    if column.key == "sensors":
        return latex_text(row.sensors.replace("+", ", ")) if row.sensors else "--"
    value = row.value(column.key)
    return latex_text(str(value)) if value not in (None, "") else "--"


def table_latex(table: ScoreTable) -> str:
    """A booktabs `tabular` of the view, ready for a paper: escaped text, figures as the
    page writes them (`scoring.numbers`, scientific notation for tiny ones) and units and
    the ATE's poseGT source in the header, `--` for a missing figure, the best figure of each
    group (of the view when ungrouped) in bold, groups as \\multicolumn header lines."""
    columns = _latex_columns(table)
    width = len(columns)
    spec = "".join("r" if c.is_figure else "l" for c in columns)
    lines = [
        '% RAWSEEDS Benchmark Portal score table (measures of D4.1 "Benchmark Problems").',
        "% Needs \\usepackage{booktabs}. " + latex_text(_view_summary(table)),
    ]
    versions = sorted({label for row in table.rows for label in row.gt_versions})
    if versions:
        lines.append("% Ground-truth versions behind the numbers: " + "; ".join(versions))
    lines += [
        rf"\begin{{tabular}}{{{spec}}}",
        r"\toprule",
        " & ".join(c.latex_label for c in columns) + r" \\",
        r"\midrule",
    ]

    def body(rows: list[TableRow], best: dict[str, Best]) -> None:
        for row in rows:
            lines.append(" & ".join(_latex_cell(row, c, best) for c in columns) + r" \\")

    def header(group: Group, indent: bool) -> None:
        label = rf"\textbf{{{latex_text(group.field_label)}: {latex_text(group.label)}}}"
        if indent:
            label = r"\quad " + label
        count = f"{group.count} BS" + ("" if group.count == 1 else "s")
        lines.append(rf"\multicolumn{{{width}}}{{l}}{{{label} ({count})}} \\")

    if not table.group_by:
        body(table.rows, table.overall.best)
    else:
        for number, page_group in enumerate(
            _page_groups(table.rows, table.groups, len(table.group_by))
        ):
            if number:
                lines.append(r"\midrule")
            header(page_group.group, indent=False)
            if page_group.children:
                for child in page_group.children:
                    header(child.group, indent=True)
                    body(child.rows, child.group.best)
            else:
                body(page_group.rows, page_group.group.best)
    lines += [r"\bottomrule", r"\end{tabular}", ""]
    return "\n".join(lines)


def _view_summary(table: ScoreTable) -> str:
    noun = "BS" if table.total == 1 else "BSs"
    parts = [f"{len(table.rows)} of {table.total} {noun}", f"sorted by {table.sort}"]
    against = POSE_SOURCE_NAMES[table.source] if table.source else "each dataset's headline"
    parts.append(f"ATE against {against} poseGT")
    if table.group_by:
        parts.append("grouped by " + " then ".join(table.group_by))
    if table.filters:
        parts.append("filters " + ", ".join(f"{k}={v}" for k, v in table.filters.items()))
    return "; ".join(parts) + "."
