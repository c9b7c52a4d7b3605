"""The scores of a BS as its page shows them: by measure, each score a block of stats, facts,
warnings and charts, read from what scoring stored (its summary and arrays)."""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

from catalog.models import Measure, PoseSource, pose_source_name
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from scoring import measures
from scoring.charts import Chart
from scoring.drawn_charts import DRAWING_ERRORS, Wanted, charts_wanted, score_charts, stored_charts
from scoring.measures.base import version_of
from scoring.measures.multirobot import SOURCE as MULTIROBOT_SOURCE
from scoring.models import Score
from scoring.selectors import current_scores, source_rank
from submissions.models import RTSource, Submission, SubmissionFile
from submissions.presenters.values import Fact, StatsRow, Value, fact, stats_row, value_of

logger = logging.getLogger(__name__)

REC_CONVERTED_NOTE = (
    "REC timestamps were in the dataset's Unix time; converted to seconds from its start t0"
)


@dataclass
class ScoreBlock:
    """One score as the page shows it."""

    score: Score
    current: bool  # against the current GT versions: the newest of its measure and source
    versions: list[GroundTruthVersion]
    stats: list[StatsRow] = field(default_factory=list)
    facts: list[Fact] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    runs: list[dict[str, object]] = field(default_factory=list)
    charts: list[Chart] = field(default_factory=list)
    has_csv: bool = False

    @property
    def source_name(self) -> str:
        return pose_source_name(self.score.gt_source)

    @property
    def source(self) -> str:
        """What the score was computed against, in words (the poseGT source or relations)."""
        source = self.score.gt_source
        if not source:
            return ""
        if source == MULTIROBOT_SOURCE:
            return "against each robot's component poseGT on the common timeline, pooled"
        if self.score.measure == Measure.RPE:
            if source == "relations":
                return "against the dataset's stored relations"
            return f"against consecutive poses of the poseGT {self.source_name}"
        return f"against the poseGT {self.source_name}"

    @property
    def source_note(self) -> str:
        """What the poseGT source is (its coverage, whether it is independent)."""
        source = self.score.gt_source
        return PoseSource(source).label if source in PoseSource.values else ""

    @property
    def is_headline(self) -> bool:
        """The figure the score table shows by default for its measure."""
        return self.current and self.score.headline

    @property
    def role(self) -> str:
        if self.is_headline:
            return "headline"
        if self.current:
            return f"also against {self.source_name}"
        if self.score.headline:
            return "earlier headline (older ground truth or engine)"
        return f"earlier, against {self.source_name} (older ground truth or engine)"


@dataclass
class MeasureGroup:
    measure: str
    label: str
    name: str
    blocks: list[ScoreBlock]


def score_groups(
    submission: Submission, scores: list[Score], files: dict[str, SubmissionFile]
) -> list[MeasureGroup]:
    """Every score of the BS by measure (D4.1 order): the headline first, then the current
    score against each other poseGT source (independent ones first), each with its plots,
    then the older ones, newest first."""
    current = {score.pk for score in current_scores(scores).values()}

    def order(score: Score) -> tuple[int, int, float, int]:
        rank = (0 if score.headline else 1) if score.pk in current else 2
        return (rank, source_rank(score.gt_source), -score.created_at.timestamp(), -score.pk)

    by_measure: dict[str, list[Score]] = {}
    for score in scores:
        by_measure.setdefault(score.measure, []).append(score)
    # The charts the worker drew after scoring, read at once; what it did not draw is drawn now.
    wanted = {item.score.pk: item for item in charts_wanted(scores, current)}
    stored = stored_charts(list(wanted.values()))
    groups = []
    for spec in measures.registered():
        measure = spec.key
        measure_scores = sorted(by_measure.get(measure, []), key=order)
        if not measure_scores:
            continue
        blocks = []
        for score in measure_scores:
            block = score_block(
                score, current=score.pk in current, rt_source=submission.get_rt_source_display()
            )
            if score.pk in wanted:
                if measure == Measure.ATE and submission.rt_source == RTSource.FIT_CORNERS:
                    _corner_fit_facts(block)
                _add_charts(block, submission, files, wanted=wanted[score.pk], stored=stored)
            blocks.append(block)
        groups.append(MeasureGroup(measure, spec.label, spec.name, blocks))
    return groups


def _add_charts(
    block: ScoreBlock,
    submission: Submission,
    files: dict[str, SubmissionFile],
    *,
    wanted: Wanted,
    stored: dict[tuple[int, str], list[Chart]],
) -> None:
    try:
        block.charts = score_charts(
            submission=submission, wanted=wanted, files=files, stored=stored
        )
    except DRAWING_ERRORS as error:
        # Stored arrays or files that no longer read: show the numbers anyway.
        logger.exception("plots of score %s could not be drawn", block.score.pk)
        block.warnings.append(f"the plots could not be drawn: {error}")


def score_block(score: Score, *, current: bool, rt_source: str) -> ScoreBlock:
    """A score's stats, facts and warnings, from its summary; `rt_source` is the BS's RT
    source in words."""
    block = ScoreBlock(
        score=score,
        current=current,
        versions=sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk)),
        has_csv=bool(score.arrays),
    )
    summary = score.summary
    if not score.ok or not isinstance(summary, dict):
        return block
    spec = measures.get(score.measure)
    robots = summary.get("robots") or []
    for stats in spec.stats_blocks:
        if isinstance(summary.get(stats.key), dict):
            label = f"pooled over the robots · {stats.label}" if robots else stats.label
            block.stats.append(stats_row(label, stats.unit, summary[stats.key]))
    for robot in robots:  # a multi-robot BS: each robot's own figures under the pooled ones
        for stats in spec.stats_blocks:
            if isinstance(robot.get(stats.key), dict):
                label = f"{robot['name']} · {stats.label}"
                block.stats.append(stats_row(label, stats.unit, robot[stats.key]))
    if score.measure == Measure.ATE:
        _ate_facts(block, summary, rt_source=rt_source)
    elif score.measure in _FACTS:
        _FACTS[score.measure](block, summary)
    dropped = summary.get("dropped_associations") or (summary.get("corner_fit") or {}).get(
        "dropped_associations"
    )
    if dropped:
        block.warnings.append(
            f"{len(dropped)} association(s) name corners the current mappingGT no longer has "
            f"and were left out: gt_id {', '.join(str(i) for i in dropped)}"
        )
    return block


def _rt_facts(block: ScoreBlock, summary: dict, *, rt_source: str, name: str = "") -> None:
    rt = summary.get("rt") or {}
    lead = f"{name}: " if name else ""
    block.facts.append(
        fact(
            f"{lead}RT applied: x, y, theta, scale",
            (rt.get("x"), "m"),
            (rt.get("y"), "m"),
            (rt.get("theta"), "rad"),
            rt.get("scale"),
        )
    )
    alignment = summary.get("alignment")
    if isinstance(alignment, dict) and not name:
        _alignment_facts(block, alignment)
    elif not isinstance(alignment, dict):
        block.facts.append(
            Fact(f"{lead}RT fit to the poseGT", (Value(f"none: RT from {rt_source}"),))
        )


def _ate_facts(block: ScoreBlock, summary: dict[str, object], *, rt_source: str) -> None:
    robots = summary.get("robots") or []
    if not robots:
        _rt_facts(block, summary, rt_source=rt_source)
    for robot in robots:  # a multi-robot BS: each robot's own RT (its item 15)
        _rt_facts(block, robot, rt_source="the submitted value", name=robot["name"])
    coverage = summary.get("coverage") or {}
    share = coverage.get("share")
    block.facts.append(
        fact(
            "coverage: poseGT timestamps scored, of, share",
            coverage.get("scored"),
            coverage.get("gt_poses"),
            (100.0 * share if share is not None else None, "%"),
        )
    )
    block.facts.append(
        fact(
            "estimate gaps bridged, longest bridged",
            coverage.get("bridged_gaps"),
            (coverage.get("longest_bridged_gap_s"), "s"),
        )
    )
    block.facts.append(
        fact(
            "poseGT timestamps left out: in estimate gaps, outside its span",
            coverage.get("refused_in_gaps"),
            coverage.get("outside_span"),
        )
    )
    gt_std = summary.get("gt_std_mean")
    if isinstance(gt_std, dict):
        block.facts.append(
            fact("mean poseGT std: x, y", (gt_std.get("x"), "m"), (gt_std.get("y"), "m"))
        )


def _alignment_facts(block: ScoreBlock, alignment: dict[str, object]) -> None:
    """The fit of the trajectory to the poseGT that gave an ATE its RT."""
    _fit_facts(
        block,
        alignment,
        onto="the poseGT",
        mirrored="the mirrored trajectory",
        flipped="the trajectory",
    )
    if alignment.get("interval"):
        start, end = alignment["interval"]
        block.facts.append(fact("fit interval", (start, "s"), (end, "s")))


def _corner_fit_facts(block: ScoreBlock) -> None:
    """The fit of the features to the corners that gave this ATE its RT, as scoring stored it
    (`corner_fit` of the summary, beside its `rt`): scoring has stored it with every ATE it
    fitted to the corners since the BS page first showed it."""
    stored = block.score.summary.get("corner_fit")
    version = version_of(block.score, GroundTruthKind.CORNERS)
    if not isinstance(stored, dict) or version is None:
        return
    _fit_facts(
        block,
        stored,
        onto="the mappingGT corners",
        mirrored="the mirrored features",
        flipped="the map",
        note=f"{version}",
    )


def _fit_facts(
    block: ScoreBlock,
    fit: dict[str, object],
    *,
    onto: str,
    mirrored: str,
    flipped: str,
    note: str = "",
) -> None:
    """A stored fit (`Fit.to_dict()`): its residuals, its mirrored twin, and the flag."""
    block.facts.append(
        fact(
            f"RT fit to {onto}: pairs, residual RMSE, residual max",
            fit.get("pairs"),
            (fit.get("residual_rmse"), "m"),
            (fit.get("residual_max"), "m"),
            note=note,
        )
    )
    block.facts.append(
        fact(
            "mirrored fit (y → −y): residual RMSE, far better?",
            (fit.get("mirrored_residual_rmse"), "m"),
            bool(fit.get("mirrored_better")),
        )
    )
    if fit.get("mirrored_better"):
        block.warnings.append(
            f"mirrored: the fit of {mirrored} is far better than the proper one; "
            f"{flipped} was most likely written with one axis flipped"
        )


def _rpe_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    for key, unit in (("translation", "m"), ("rotation", "rad")):
        part = summary.get(key) or {}
        block.facts.append(
            fact(
                f"{key}: mean of squares (Eq. 5), mean of absolute values (Eq. 6)",
                (part.get("mean_sq"), f"{unit}²"),
                (part.get("mean_abs"), unit),
            )
        )
    block.facts.append(
        fact("relations used, of", summary.get("relations_used"), summary.get("relations_total"))
    )
    block.facts.append(fact("scale applied", summary.get("scale")))


def _me_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    block.facts.append(
        fact("associations, pairs", summary.get("associations"), summary.get("pairs"))
    )
    block.facts.append(
        fact(
            "scale",
            summary.get("scale"),
            note="fitted from the mappingGT when the BS cannot know it, else 1",
        )
    )


def _sle_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    share = summary.get("runs_share")
    block.facts.append(
        fact(
            "runs provided, expected, share",
            summary.get("runs_provided"),
            summary.get("runs_expected"),
            (100.0 * share if share is not None else None, "%"),
        )
    )
    block.runs = [
        {
            "number": number,
            "dataset": run.get("dataset"),
            "kidnap": f"{run.get('kidnap', 0.0):.6f}",
            "file": run.get("file"),
            "scored": value_of(run.get("scored")),
            "after": value_of(run.get("gt_poses_after_kidnap")),
            "mean": value_of(run.get("translation_mean")),
            "max": value_of(run.get("translation_max")),
            "rotation": value_of(run.get("rotation_mean")),
        }
        for number, run in enumerate(summary.get("runs") or [], start=1)
    ]


def _rec_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    block.facts.extend(
        [
            fact("total running time", (summary.get("total_s"), "s")),
            fact("real-time factor (running time / dataset time)", summary.get("realtime_factor")),
            fact("growth exponent b of running_time ≈ a·t^b", summary.get("growth_exponent")),
            fact("coefficient a", summary.get("growth_coefficient")),
            Fact("shape", (Value(str(summary.get("shape", "—"))),)),
            fact("points fitted (log-log)", summary.get("points_fitted")),
        ]
    )
    start = summary.get("dataset_start")
    if isinstance(start, float):
        block.facts.append(
            Fact(
                "time origin t0",
                (Value(f"{start:.6f}", repr(start), "s (Unix)"),),
                REC_CONVERTED_NOTE,
            )
        )


# The facts each built-in measure's summary shows beside its stats (a measure without an
# entry shows its stats blocks only); ATE's need the BS's RT source too.
_FACTS = {
    Measure.RPE: _rpe_facts,
    Measure.ME: _me_facts,
    Measure.SLE: _sle_facts,
    Measure.REC: _rec_facts,
}
