"""The score table's URL parameters: read, validated and written back (`TableParams`)."""

from __future__ import annotations

import hashlib
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from urllib.parse import urlencode

from django.core.cache import cache
from django.db import connection
from django.db.models import QuerySet

from catalog.models import (
    BenchmarkProblem,
    Dataset,
    EnvironmentType,
    Location,
    SensorStream,
)
from scoring.models import TableEntry, TableSummary
from scoring.score_table.columns import (
    FILTER_FIELDS,
    GROUP_FIELDS,
    Column,
    TableParamError,
    column_by_key,
    source_validate,
)
from scoring.score_table.visibility import (
    EVERY,
    PUBLIC,
    User,
    table_entries_visible_to,
    table_visibility,
)
from scoring.table import table_version

DEFAULT_SORT = "ate_mean"
DEFAULT_PAGE_SIZE = 50
MAX_PAGE_SIZE = 500  # what a page may ask for in the URL
EXPORT_MAX_ROWS = 10_000  # an export takes the whole view, up to this many rows
MAX_GROUP_LEVELS = 2
MAX_TEXT_LENGTH = 200
MAX_PAGE = 1_000_000
EXPORT_FORMATS = ("csv", "json", "latex")
# The sensor filter's options: kept at most this long (a changed row makes a new key at once).
SENSOR_OPTIONS_CACHE_S = 300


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


def _visible_sensors(user: User | None) -> QuerySet:
    """The sensor streams of the user's visible rows, DISTINCT in order: from the table's
    summary's cells (TableSummary, PostgreSQL), a few hundred cells instead of every row, and
    for a signed-in researcher their own hidden rows beside the published cells (the DISTINCT
    over every visible row took 50–70 ms at 100,000 BSs); else from the rows."""
    visibility = table_visibility(user)
    if connection.vendor == "postgresql":
        cells = TableSummary.objects.all()
        if visibility == EVERY:
            return cells.order_by("sensors").values_list("sensors", flat=True).distinct()
        public = cells.filter(published=True).values_list("sensors", flat=True)
        if visibility == PUBLIC:
            return public.order_by("sensors").distinct()
        own = TableEntry.objects.filter(published=False, owner_id_copy=user.pk)
        return public.union(own.values_list("sensors", flat=True)).order_by("sensors")
    visible = table_entries_visible_to(user, visibility=visibility)
    return visible.order_by("sensors").values_list("sensors", flat=True).distinct()


def table_sensor_options(*, user: User | None, version: str | None = None) -> list[str]:
    """The combinations of sensor streams the user's visible rows have (for the filter): a
    DISTINCT over every visible row, an anonymous visitor's kept in the cache per table
    version (it was most of a cached page's time at 100,000 rows); a signed-in user's made
    afresh, as their table is."""
    visible = _visible_sensors(user)
    if user is not None and user.is_authenticated:
        return list(visible)
    version = hashlib.sha256((version or table_version()).encode()).hexdigest()
    key = f"score-table:sensors:{version}"
    options = cache.get(key)
    if options is None:
        options = list(visible)
        cache.set(key, options, SENSOR_OPTIONS_CACHE_S)
    return options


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


def param_values(query: Mapping[str, object], name: str) -> list[str]:
    if hasattr(query, "getlist"):
        raw = query.getlist(name)
    else:
        value = query.get(name)
        raw = [] if value is None else value if isinstance(value, list | tuple) else [value]
    return [str(value).strip() for value in raw if str(value).strip()]


def param_single(query: Mapping[str, object], name: str) -> str:
    values = param_values(query, name)
    if len(values) > 1:
        raise TableParamError(name, f"given {len(values)} times; give it once")
    return values[0] if values else ""


def param_integer(text: str, name: str, low: int, high: int, default: int) -> int:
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
    known = column_by_key()
    column = known.get(sort.removeprefix("-"))
    if column is None:
        raise TableParamError("sort", f"no column {sort!r}; known: {', '.join(known)}")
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


def _query_names_check(query: Mapping[str, object]) -> None:
    unknown = sorted(set(query.keys()) - QUERY_PARAMS)
    if unknown:
        raise TableParamError(
            unknown[0], f"unknown parameter; known: {', '.join(sorted(QUERY_PARAMS))}"
        )
    for name in sorted(query.keys()):
        # PostgreSQL refuses NUL in text: say so instead of failing in the query.
        if any("\x00" in str(value) for value in param_values(query, name)):
            raise TableParamError(name, "must not contain NUL characters")


def _filters_from_query(query: Mapping[str, object], choices: TableChoices) -> dict[str, str]:
    """The filters `bp`, `dataset`, `location`, `environment`, `sensors` and `text`."""
    filters: dict[str, str] = {}
    allowed = {
        "bp": choices.bps,
        "dataset": choices.datasets,
        "location": choices.locations,
        "environment": choices.environments,
    }
    for name, pairs in allowed.items():
        value = param_single(query, name)
        if not value:
            continue
        keys = [key for key, _ in pairs]
        if value not in keys:
            shown = ", ".join(keys[:20]) + (" …" if len(keys) > 20 else "")
            raise TableParamError(name, f"no {name} {value!r}; known: {shown}")
        filters[name] = value
    sensors = param_single(query, "sensors")
    if sensors:
        filters["sensors"] = _sensors_normalized(sensors, {key for key, _ in choices.streams})
    text = param_single(query, "text")
    if len(text) > MAX_TEXT_LENGTH:
        raise TableParamError("text", f"longer than {MAX_TEXT_LENGTH} characters")
    if text:
        filters["text"] = text
    return filters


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
    _query_names_check(query)
    choices = choices or table_choices()
    group_by = groups_validate(
        part.strip()
        for value in param_values(query, "group")
        for part in value.split(",")
        if part.strip()
    )
    sort = param_single(query, "sort") or DEFAULT_SORT
    sort_validate(sort)
    filters = _filters_from_query(query, choices)
    export = param_single(query, "format")
    if export and export not in EXPORT_FORMATS:
        raise TableParamError("format", f"{export!r}; known: {', '.join(EXPORT_FORMATS)}")
    return TableParams(
        group_by=group_by,
        sort=sort,
        filters=filters,
        page=param_integer(param_single(query, "page"), "page", 1, MAX_PAGE, 1),
        page_size=param_integer(
            param_single(query, "size"), "size", 1, MAX_PAGE_SIZE, DEFAULT_PAGE_SIZE
        ),
        format=export,
        source=source_validate(param_single(query, "source")),
    )
