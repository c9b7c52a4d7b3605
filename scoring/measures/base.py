"""What one measure is, declared in one place: `MeasureSpec`.

A spec says what the measure needs (BS items, ground-truth kinds), how it is scored (through
the engine, stored by `MeasureRun.store`), its headline figures and their D4.1 vectors (the
score table's row), its table columns, its stats blocks, per-item CSV columns and charts on
the BS page. The registry (`scoring.measures`) holds the specs in scoring order.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np

from groundtruth.models import GroundTruthVersion
from scoring.charts import Chart
from scoring.engine.align import RT
from scoring.measures.run import MeasureRun
from scoring.models import Score
from submissions.models import Submission, SubmissionFile

# The D4.1 vector of a stats block, and the CSV columns beside its figure: (name suffix, index).
STATS_VECTOR_CSV = (("std", 1), ("ci3_low", 2), ("ci3_high", 3))


def stats_vector(block: Mapping[str, object] | None) -> list[object] | None:
    """D4.1's vector of a stats block: mean, std, mean − 3σ, mean + 3σ."""
    if not block:
        return None
    return [block.get("mean"), block.get("std"), block.get("ci3_low"), block.get("ci3_high")]


def version_of(score: Score, kind: str) -> GroundTruthVersion | None:
    """The score's GT version of `kind` (from its prefetched versions), if it names one."""
    return next((v for v in score.gt_versions.all() if v.series.kind == kind), None)


@dataclass(frozen=True)
class MeasureColumn:
    """A column of the score table that a measure fills.

    `key` names it in the URL's `sort`, the exports and `TableRow.figures`; it is also the
    name of its figure (a `TableEntry` field when the table has one, else a key of
    `TableEntry.figures`). `best_by` is the figure that sorting and a group's best use (ME:
    |mean|); `vector` the key of its D4.1 vector in `TableEntry.vectors`; `csv_vector` the
    vector items the CSV gives beside the figure, as (column name, index)."""

    key: str
    label: str
    unit: str = ""
    decimals: int = 3  # LaTeX: fixed decimals
    latex_label: str = ""
    vector: str = ""
    best_by: str = ""
    kind: str = "figure"  # or "text" (REC's shape): not sorted on as a number
    csv_vector: tuple[tuple[str, int], ...] | None = None
    lower_is_better: bool = True

    @property
    def sort_field(self) -> str:
        return self.best_by or self.key

    @property
    def is_figure(self) -> bool:
        return self.kind == "figure"

    def csv_items(self) -> tuple[tuple[str, int], ...]:
        if self.csv_vector is not None:
            return self.csv_vector
        return tuple((f"{self.key}_{suffix}", index) for suffix, index in STATS_VECTOR_CSV)


@dataclass(frozen=True)
class StatsBlock:
    """A stats block of a summary (`summary[key]`: mean, std, ...) as the BS page names it."""

    key: str
    label: str
    unit: str = ""


# ATE and SLE: the error of a pose against its poseGT, in translation and orientation.
POSE_ERROR_BLOCKS = (
    StatsBlock("translation", "translation error", "m"),
    StatsBlock("rotation", "orientation error", "rad"),
)


@dataclass(frozen=True)
class CsvColumn:
    """A column of a score's per-item CSV: its header, the array it reads, its printf format
    (`%s`: ids) and what is added to the numbers (SLE's runs are numbered from 1 there)."""

    header: str
    array: str
    fmt: str
    offset: int = 0


@dataclass(frozen=True)
class ChartInput:
    """What a measure's charts are drawn from: the score's stored arrays first; the BS and
    its files for the charts that also show the BS's material (the map); `ate_rt` is the RT
    the headline ATE applied (None without one)."""

    submission: Submission
    score: Score
    arrays: dict[str, np.ndarray]
    files: dict[str, SubmissionFile]
    ate_rt: RT | None
    div_key: str  # the prefix of the charts' div ids


@dataclass(frozen=True)
class MeasureSpec:
    """One measure of D4.1 (or a later one): everything the portal needs to know of it.

    `score(run)` computes and stores it for one BS (`run.store`), after the measures before
    it in the registry (ATE first: RPE and SLE use its headline RT, `run.headline_rt`).
    `figures(summary)` gives the headline score's figures, `vectors(summary)` their D4.1
    vectors, from an ok headline summary; a figure of a measure without one is None (a text
    column's is ""). `mandatory`: a BS without a good headline score of it is not admissible
    (D4.1: ATE and REC, for every SLAM BP so far; a field so that later kinds of BP can vary
    it). `charts_use_ate_rt`: its charts depend on the headline ATE's RT (ME's map), so
    their cache key names it."""

    key: str  # Score.measure (at most 10 characters)
    label: str  # short: "ATE"
    name: str  # long: "Absolute Trajectory Error"
    score: Callable[[MeasureRun], None]
    figures: Callable[[dict], dict[str, object]]
    vectors: Callable[[dict], dict[str, object]]
    columns: tuple[MeasureColumn, ...]
    charts: Callable[[ChartInput], list[Chart]]
    mandatory: bool = False
    items: tuple[str, ...] = ()  # the BS items (submissions.models.Item) it reads
    truth_kinds: tuple[str, ...] = ()  # the ground-truth kinds (GroundTruthKind) it reads
    stats_blocks: tuple[StatsBlock, ...] = ()
    csv_columns: tuple[CsvColumn, ...] = ()
    charts_use_ate_rt: bool = False

    def __post_init__(self) -> None:
        if not 1 <= len(self.key) <= 10:
            raise ValueError(f"a measure key has 1 to 10 characters, not {self.key!r}")

    @property
    def figure_columns(self) -> tuple[MeasureColumn, ...]:
        return tuple(column for column in self.columns if column.is_figure)

    def blank_figures(self) -> dict[str, object]:
        """Its figures for a BS without an ok headline score."""
        blank: dict[str, object] = {}
        for column in self.columns:
            blank[column.key] = None if column.is_figure else ""
            blank[column.sort_field] = blank[column.key]
        return blank
