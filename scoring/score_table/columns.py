"""The score table's columns (one per headline figure and text field), its poseGT sources and
its group and filter fields. The measures' columns are the registry's (`scoring.measures`), in
its order, between the BS's text fields and its admissibility, date and GT versions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from functools import lru_cache

from django.db.models import Expression, F, FloatField, TextField, Value
from django.db.models.fields.json import KeyTextTransform
from django.db.models.functions import Cast, NullIf

from catalog.models import (
    POSE_SOURCE_NAMES,
    PoseSource,
)
from portal.errors import DomainError
from scoring import measures
from scoring.engine.latex import latex_text
from scoring.measures.base import MeasureColumn
from scoring.models import SORT_COPIES
from scoring.table import has_figure_field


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


def figure_expression(name: str) -> Expression:
    """A figure of the row: its typed column, or else its key in `TableEntry.figures` as a
    number (a measure registered without a column of its own)."""
    if has_figure_field(name):
        return F(name)
    return Cast(KeyTextTransform(name, "figures"), FloatField())


def _text_expression(name: str) -> Expression:
    return F(name) if has_figure_field(name) else KeyTextTransform(name, "figures")


def _blank_last(name: str) -> Callable[[], Expression]:
    """An empty text is a missing value: NULL for the ordering, so that it sorts last."""
    return lambda: NullIf(_text_expression(name), Value(""))


def _empty_list_last(name: str) -> Callable[[], Expression]:
    return lambda: NullIf(Cast(F(name), TextField()), Value("[]"))


def _copies(sort: str) -> tuple[Callable[[], Expression], ...]:
    return tuple(_field(name) for name in SORT_COPIES[sort])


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
    lower_is_better: bool = False  # a figure: sorted ascending, its group's best the minimum
    csv_vector: tuple[tuple[str, int], ...] = ()  # a figure: its vector's items in the CSV

    @property
    def value_field(self) -> str:
        return self.field or self.key

    @property
    def is_figure(self) -> bool:
        return self.kind == "figure"

    def best_expression(self) -> Expression:
        """What sorting and a group's best take the minimum of."""
        return figure_expression(self.best_by)

    def value_expression(self) -> Expression:
        """The figure shown."""
        return figure_expression(self.value_field)


def _measure_column(column: MeasureColumn) -> Column:
    if not column.is_figure:
        return Column(
            column.key,
            column.label,
            "text",
            (_blank_last(column.key),),
            latex_label=column.latex_label,
        )
    best_by = column.sort_field
    return Column(
        key=column.key,
        label=column.label,
        kind="figure",
        order=(lambda: figure_expression(best_by),),
        unit=column.unit,
        decimals=column.decimals,
        vector=column.vector,
        best_by=best_by,
        latex_label=column.latex_label,
        lower_is_better=column.lower_is_better,
        csv_vector=column.csv_items(),
    )


_LEADING: tuple[Column, ...] = (
    Column("title", "Title", "text", (_field("title"),), latex_label="BS"),
    Column("authors", "Authors", "text", (_blank_last("authors"),), latex_label="Authors"),
    # The catalog's sort keys as the row's copies of them (`scoring.sort_copies`): the same
    # order as the joined catalog's, which no index of the rows could serve.
    Column("bp", "BP", "text", _copies("bp"), latex_label="BP"),
    Column("dataset", "Dataset", "text", _copies("dataset"), latex_label="Dataset"),
    Column("location", "Location", "text", _copies("location"), latex_label="Location"),
    Column("environment", "Environment", "text", (_field("environment"),), latex_label="Env."),
    Column("sensors", "Sensor streams", "text", (_blank_last("sensors"),), latex_label="Sensors"),
)
_TRAILING: tuple[Column, ...] = (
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
# `?source=`: the ATE column against one poseGT source for every row; absent, each row's
# dataset's headline source (its independent GT: GROUNDTRUTH indoors, RTK-GPS outdoors).
ATE_SOURCES = tuple(PoseSource.values)
HEADLINE_SOURCE_LABEL = "headline poseGT"


def ate_source_field(source: str) -> str:
    """The TableEntry field of the ATE mean against `source` ("" the headline's)."""
    return f"ate_{source}" if source else "ate_mean"


def _ate_column(headline: Column, source: str) -> Column:
    name = POSE_SOURCE_NAMES[source]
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


def columns_for(source: str = "") -> tuple[Column, ...]:
    """The table's columns, the ATE column against `source` (the keys stay the same: a
    view's sort and exports keep their names whatever the source)."""
    return _columns(measures.version(), source)


def figure_columns_for(source: str = "") -> tuple[Column, ...]:
    return _figure_columns(measures.version(), source)


def measure_column_keys() -> tuple[str, ...]:
    """The measures' columns (figures, then REC's shape), in the table's order."""
    return tuple(column.key for column in measures.table_columns())


def column_by_key() -> dict[str, Column]:
    return _column_by_key(measures.version())


@lru_cache(maxsize=64)
def _columns(registry_version: int, source: str) -> tuple[Column, ...]:
    """The columns while the registry is at `registry_version` (a new measure: new ones)."""
    named = tuple(_measure_column(column) for column in measures.table_columns())
    if source:
        named = tuple(_ate_column(c, source) if c.key == "ate_mean" else c for c in named)
    return (*_LEADING, *named, *_TRAILING)


@lru_cache(maxsize=64)
def _figure_columns(registry_version: int, source: str) -> tuple[Column, ...]:
    return tuple(column for column in _columns(registry_version, source) if column.is_figure)


@lru_cache(maxsize=8)
def _column_by_key(registry_version: int) -> dict[str, Column]:
    return {column.key: column for column in _columns(registry_version, "")}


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
FILTER_LOOKUPS = {
    "bp": "bp__key",
    "dataset": "dataset__key",
    "location": "location__key",
    "environment": "environment",
    "sensors": "sensors",
}
