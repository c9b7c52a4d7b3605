"""The score table's columns (one per headline figure and text field), its poseGT sources and
its group and filter fields."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

from django.db.models import Expression, F, TextField, Value
from django.db.models.functions import Cast, NullIf

from catalog.models import (
    POSE_SOURCE_NAMES,
    PoseSource,
)
from portal.errors import DomainError
from scoring.latex import latex_text
from scoring.table import LOWER_IS_BETTER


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
FILTER_LOOKUPS = {
    "bp": "bp__key",
    "dataset": "dataset__key",
    "location": "location__key",
    "environment": "environment",
    "sensors": "sensors",
}
