"""The BS page and what hangs off it: downloads, per-item CSVs, progress and publication.

Views stay thin: who may see a BS is `submissions.selectors`' answer, every change goes
through `submissions.services`, and domain errors become HTTP here (SubmissionNotFound → 404,
SubmissionPermissionError → 403, any other SubmissionError → a message and a redirect).
What is left in this module is presentation: the rows of D4.1's 15 items, the blocks of the
scores (formatted numbers beside the exact ones) and the plots, drawn server-side with
plotly's Python API into HTML divs (plotly.js is served from the installed package).
"""

from __future__ import annotations

import functools
import hashlib
import html
import io
import logging
import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import plotly
import plotly.graph_objects as go
from django.conf import settings
from django.contrib import messages
from django.contrib.auth.decorators import login_required
from django.core.cache import cache
from django.core.exceptions import PermissionDenied
from django.db.models import prefetch_related_objects
from django.http import FileResponse, Http404, HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.urls import reverse
from django.utils.html import format_html
from django.utils.safestring import mark_safe
from django.views.decorators.cache import never_cache
from django.views.decorators.gzip import gzip_page
from django.views.decorators.http import require_POST, require_safe

from catalog.models import Measure, PoseSource, pose_source_name
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from portal.ratelimits import rate_limited
from scoring.engine import readers
from scoring.engine.align import RT, ScaleMode, associated_points, fit_corners
from scoring.engine.data import Associations, Landmarks, Trajectory, id_array
from scoring.engine.errors import ScoringError
from scoring.models import Score
from scoring.numbers import figure_text
from scoring.selectors import current_scores, score_arrays, source_rank, submission_scores
from submissions.downloads import item_attachment, run_attachment
from submissions.models import (
    Item,
    RTSource,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.selectors import SubmissionNotFound, can_change, submission_get
from submissions.services import (
    COPYABLE,
    SubmissionError,
    SubmissionPermissionError,
    submission_copy,
    submission_hide,
    submission_publish,
)

logger = logging.getLogger(__name__)

# Each plotted line keeps at most this many points (a stride, numpy slicing).
MAX_POINTS = 5_000
CHART_HEIGHT_PX = 380
PLOTLY_JS = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
# Drawing a score's plots is most of the BS page's time, and they never change: a score is
# immutable, and so are the BS's files and the GT versions it names. They are kept in the
# (shared) cache; the version in the key changes with the way they are drawn, and the time
# limit bounds what an older portal's drawing leaves behind.
CHARTS_CACHE_KEY = "bs-charts:v2"
CHARTS_CACHE_S = 3600

MEASURE_NAMES = {
    Measure.ATE: "Absolute Trajectory Error",
    Measure.RPE: "Relative Pose Error",
    Measure.ME: "Mapping Error",
    Measure.SLE: "Self-Localization Error",
    Measure.REC: "Rough Estimate of Complexity",
}
# The measure-specific name of each stats block of a summary, with its unit.
STATS_BLOCKS = {
    Measure.ATE: (
        ("translation", "translation error", "m"),
        ("rotation", "orientation error", "rad"),
    ),
    Measure.RPE: (
        ("translation", "translational error", "m"),
        ("rotation", "rotational error", "rad"),
    ),
    Measure.ME: (("normalized", "normalized distance difference (D − Dᴳᵀ)/Dᴳᵀ", ""),),
    Measure.SLE: (
        ("translation", "translation error", "m"),
        ("rotation", "orientation error", "rad"),
    ),
    Measure.REC: (),
}
# CSV columns of a score's per-item arrays: (header, array key, printf format).
CSV_COLUMNS = {
    Measure.ATE: (
        ("timestamp", "t", "%.6f"),
        ("d_j", "errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.RPE: (
        ("t1", "t1", "%.6f"),
        ("t2", "t2", "%.6f"),
        ("translation_error", "translation_errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.ME: (
        ("gt_id_a", "gt_a", "%s"),
        ("gt_id_b", "gt_b", "%s"),
        ("d_gt", "d_gt", "%.12g"),
        ("d", "d", "%.12g"),
        ("normalized", "normalized", "%.12g"),
    ),
    Measure.SLE: (
        ("run", "run", "%d"),
        ("timestamp", "t", "%.6f"),
        ("d", "errors", "%.12g"),
        ("rotation_error", "rotation_errors", "%.12g"),
    ),
    Measure.REC: (
        ("timestamp", "t", "%.6f"),
        ("running_time", "running_time", "%.12g"),
        ("fitted", "fitted", "%.12g"),
    ),
}


# --------------------------------------------------------------------------------------------
# Views


def _visible_submission(request: HttpRequest, pk: int) -> Submission:
    try:
        return submission_get(user=request.user, pk=pk)
    except SubmissionNotFound:
        raise Http404("no such Benchmark Solution") from None


@require_safe
@rate_limited("solution_page")  # its plots cost; the status block it polls is not counted
def submission_detail(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _visible_submission(request, pk)
    return render(request, "submissions/detail.html", _page_context(request, submission))


@never_cache
@require_safe
def submission_status(request: HttpRequest, pk: int) -> HttpResponse:
    """The status block the BS page polls while the BS is queued or scoring; once the state
    is final it tells htmx to reload the page (once: the reloaded page no longer polls)."""
    submission = _visible_submission(request, pk)
    response = render(request, "submissions/_status.html", _status_context(submission))
    if not submission.in_progress and not submission.is_draft:
        response["HX-Refresh"] = "true"
    return response


@require_safe
def file_download(request: HttpRequest, pk: int, item: str) -> FileResponse:
    return item_attachment(_visible_submission(request, pk), item)


@require_safe
def run_download(request: HttpRequest, pk: int, run: int) -> FileResponse:
    return run_attachment(_visible_submission(request, pk), run)


@require_safe
def score_csv(request: HttpRequest, pk: int, score: int) -> HttpResponse:
    """A score's per-item values (ATE per instant, RPE per relation, ...) as CSV."""
    submission = _visible_submission(request, pk)
    record = submission.scores.filter(pk=score).first()
    if record is None:
        raise Http404("this BS has no such score")
    text = score_csv_text(record, score_arrays(record))
    if text is None:
        raise Http404("this score has no per-item values")
    name = f"bs{submission.pk}-{record.measure}-{record.gt_source or 'score'}-{record.pk}.csv"
    response = HttpResponse(text, content_type="text/csv; charset=utf-8")
    response["Content-Disposition"] = f'attachment; filename="{name}"'
    response["X-Content-Type-Options"] = "nosniff"
    return response


@login_required
@require_POST
def submission_publish_view(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _visible_submission(request, pk)
    try:
        submission_publish(submission=submission, user=request.user)
    except SubmissionPermissionError as error:
        raise PermissionDenied(error.message) from None
    except SubmissionError as error:
        messages.error(request, f"Publishing was refused: {error.message}")
    else:
        messages.success(request, "Published: the BS is now in the score table.")
    return redirect(submission)


@login_required
@require_POST
def submission_hide_view(request: HttpRequest, pk: int) -> HttpResponse:
    submission = _visible_submission(request, pk)
    try:
        submission_hide(submission=submission, user=request.user)
    except SubmissionPermissionError as error:
        raise PermissionDenied(error.message) from None
    except SubmissionError as error:
        messages.error(request, error.message)
    else:
        messages.success(request, "Hidden: the BS is out of the score table.")
    return redirect(submission)


@login_required
@require_POST
def submission_copy_view(request: HttpRequest, pk: int) -> HttpResponse:
    """A new draft from the owner's failed or scored BS: to the draft's review step, where
    every item carried over is listed and each can be replaced."""
    submission = _visible_submission(request, pk)
    try:
        draft = submission_copy(user=request.user, submission=submission)
    except SubmissionPermissionError as error:
        raise PermissionDenied(error.message) from None
    except SubmissionError as error:
        messages.error(request, f"Copying was refused: {error.message}")
        return redirect(submission)
    messages.success(
        request,
        f"Copied BS #{submission.pk} into this new draft, with every item, file and SLE run: "
        "replace what needs fixing, then submit.",
    )
    return redirect(reverse("submissions:edit", args=[draft.pk, "review"]))


@gzip_page
@require_safe
def plotly_js(request: HttpRequest) -> FileResponse:
    """plotly.min.js from the installed plotly package (~4.8 MB: too large to commit).

    Pages ask for it with `?v=<plotly version>`, so it can be cached for a year.
    """
    response = FileResponse(
        PLOTLY_JS.open("rb"), content_type="application/javascript; charset=utf-8"
    )
    response["Cache-Control"] = "public, max-age=31536000, immutable"
    response["X-Content-Type-Options"] = "nosniff"
    return response


# --------------------------------------------------------------------------------------------
# Numbers for the template


@dataclass(frozen=True)
class Value:
    """A number as shown (4 significant digits) and as stored (for the title attribute)."""

    text: str
    exact: str = ""
    unit: str = ""


def value_of(number: object) -> Value:
    if number is None:
        return Value("—")
    if isinstance(number, bool):
        return Value("yes" if number else "no")
    if isinstance(number, int):
        return Value(str(number), str(number))
    if isinstance(number, float):
        if not math.isfinite(number):
            return Value(str(number), str(number))
        return Value(figure_text(number), repr(number))
    return Value(str(number))


@dataclass(frozen=True)
class StatsRow:
    """One stats block of a summary: the D4.1 vector and the extra statistics."""

    label: str
    unit: str
    vector: tuple[Value, Value, Value, Value]  # mean, std, mean − 3σ, mean + 3σ
    n: Value
    rmse: Value
    median: Value
    max: Value
    ci_mean: tuple[Value, Value]


def _stats_row(label: str, unit: str, block: dict[str, object]) -> StatsRow:
    return StatsRow(
        label=label,
        unit=unit,
        vector=tuple(value_of(block.get(k)) for k in ("mean", "std", "ci3_low", "ci3_high")),
        n=value_of(block.get("n")),
        rmse=value_of(block.get("rmse")),
        median=value_of(block.get("median")),
        max=value_of(block.get("max")),
        ci_mean=(value_of(block.get("ci_mean_low")), value_of(block.get("ci_mean_high"))),
    )


@dataclass(frozen=True)
class Fact:
    label: str
    values: tuple[Value, ...]
    note: str = ""


def _fact(label: str, *items: object, note: str = "") -> Fact:
    """A labelled list of numbers; an item is a number or a (number, unit) pair."""
    values = []
    for item in items:
        number, unit = item if isinstance(item, tuple) else (item, "")
        values.append(replace(value_of(number), unit=unit))
    return Fact(label, tuple(values), note)


@dataclass(frozen=True)
class Chart:
    title: str
    html: str
    note: str = ""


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


# --------------------------------------------------------------------------------------------
# The page


@dataclass(frozen=True)
class ItemRow:
    """One of D4.1's 15 items: a text, a link, or a stored file; or why it is absent."""

    number: str
    label: str
    text: str = ""
    link: str = ""
    file: SubmissionFile | None = None
    absent: str = ""  # "not provided" / "not applicable: …"
    details: tuple[str, ...] = ()


def _file_row(
    number: str,
    label: str,
    files: dict[str, SubmissionFile],
    item: str,
    absent: str = "not provided",
    details: tuple[str, ...] = (),
) -> ItemRow:
    record = files.get(item)
    return ItemRow(number, label, file=record, absent="" if record else absent, details=details)


def _item_rows(submission: Submission, files: dict[str, SubmissionFile]) -> list[ItemRow]:
    instance = submission.bp_instance
    dataset = instance.dataset
    contacts = f"{submission.corresponding_name} <{submission.corresponding_email}> (corresponding)"
    if submission.faculty_name:
        contacts += f"; {submission.faculty_name} <{submission.faculty_email}> (faculty)"
    has_map = Item.ASSOCIATIONS in files or Item.FEATURES in files
    no_map = "not applicable: the BS gives no map (no ME)"
    mapping = submission.mapping_gt_version
    rows = [
        ItemRow("1", "Title", text=submission.title),
        ItemRow("2", "Authors", text=", ".join(submission.authors)),
        ItemRow("3", "Contact details", text=contacts),
        ItemRow(
            "4",
            "BP instance",
            text=str(instance),
            link=instance.get_absolute_url(),
            details=(
                f"{dataset.key}: {dataset.get_environment_display()}, {dataset.location.name}",
            ),
        ),
        _file_row("5", "Algorithm and its settings", files, Item.ALGORITHM),
        _file_row("6", "Source code", files, Item.SOURCE_CODE, "not provided (optional)"),
        _file_row("7", "Full output of the algorithm", files, Item.FULL_OUTPUT),
        _file_row("8", "Format of the full output", files, Item.OUTPUT_FORMAT),
        ItemRow(
            "9",
            "mappingGT used for ME",
            text=str(mapping) if mapping else "",
            link=mapping.get_absolute_url() if mapping else "",
            absent="" if mapping else (no_map if not has_map else "not given"),
        ),
        _file_row(
            "10",
            "Map estimate (features id x y)",
            files,
            Item.FEATURES,
            "not provided" if has_map else no_map,
        ),
        _file_row(
            "11",
            "Associations (gt_id rec_id)",
            files,
            Item.ASSOCIATIONS,
            "not provided" if has_map else no_map,
        ),
    ]
    if submission.features_derived:
        rows.append(_file_row("12", "How the features were derived", files, Item.FEATURE_PROCEDURE))
    else:
        rows.append(
            ItemRow(
                "12",
                "How the features were derived",
                absent="not applicable: the output is corner-based",
            )
        )
    rows.append(_file_row("13", "Trajectory (timestamp x y theta)", files, Item.TRAJECTORY))
    if submission.trajectory_interpolated:
        rows.append(_file_row("14", "How poses were interpolated", files, Item.INTERPOLATION))
    else:
        rows.append(
            ItemRow(
                "14",
                "How poses were interpolated",
                absent="not applicable: the poses were not interpolated",
            )
        )
    rt = f"RT source: {submission.get_rt_source_display()}"
    if submission.rt_source == RTSource.VALUE:
        rt += (
            f"; value x = {submission.rt_x:.6g} m, y = {submission.rt_y:.6g} m, "
            f"theta = {submission.rt_theta:.6g} rad"
        )
    scale = (
        "scale known (metric)"
        if submission.scale_known
        else "scale unknown: fitted to the ground truth"
    )
    rows.append(
        _file_row(
            "15",
            "How RT(1st pose → GT frame) was determined",
            files,
            Item.RT_EXPLANATION,
            details=(rt, scale),
        )
    )
    return rows


def _status_context(submission: Submission) -> dict[str, object]:
    return {"submission": submission, "max_attempts": settings.SCORING_MAX_ATTEMPTS}


def _page_context(request: HttpRequest, submission: Submission) -> dict[str, object]:
    prefetch_related_objects(
        [submission],
        "files",
        "sensor_streams",
        "mapping_gt_version__series__location",
        "bp_instance__dataset__location",
    )
    files = {record.item: record for record in submission.files.all()}
    runs = list(submission.localization_runs.select_related("dataset"))
    scores = submission_scores(submission)
    prefetch_related_objects(
        scores, "gt_versions__series__location", "gt_versions__series__dataset"
    )
    groups = _score_groups(submission, scores, files)
    owner = can_change(request.user, submission)
    return {
        **_status_context(submission),
        "items": _item_rows(submission, files),
        "rec_file": files.get(Item.REC),
        "sle_file": files.get(Item.SLE_ALGORITHM),
        "runs": runs,
        "sensor_streams": list(submission.sensor_streams.all()),
        "groups": groups,
        "has_charts": any(b.charts for g in groups for b in g.blocks),
        "plotly_version": plotly.__version__,
        "failure_lines": [line for line in submission.failure.splitlines() if line.strip()],
        "can_publish": owner and submission.status == Status.SCORED and not submission.published,
        "can_hide": owner and submission.published,
        "can_copy": owner and submission.status in COPYABLE,
        "is_owner": owner,
    }


# --------------------------------------------------------------------------------------------
# Scores


def _score_groups(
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
    groups = []
    ate_rt: RT | None = None
    for measure in Measure:
        measure_scores = sorted(by_measure.get(measure, []), key=order)
        if not measure_scores:
            continue
        blocks = []
        for score in measure_scores:
            block = _score_block(
                score, current=score.pk in current, rt_source=submission.get_rt_source_display()
            )
            if block.current and score.ok:
                try:
                    if measure == Measure.ATE and submission.rt_source == RTSource.FIT_CORNERS:
                        _corner_fit_facts(block, submission, files)
                    block.charts = _charts_cached(submission, score, files, ate_rt=ate_rt)
                except (ScoringError, KeyError, ValueError) as error:
                    # Stored arrays or files that no longer read: show the numbers anyway.
                    logger.exception("plots of score %s could not be drawn", score.pk)
                    block.warnings.append(f"the plots could not be drawn: {error}")
                if measure == Measure.ATE and score.headline:
                    ate_rt = RT(**score.summary["rt"])
            blocks.append(block)
        groups.append(MeasureGroup(measure, Measure(measure).label, MEASURE_NAMES[measure], blocks))
    return groups


def _score_block(score: Score, *, current: bool, rt_source: str) -> ScoreBlock:
    block = ScoreBlock(
        score=score,
        current=current,
        versions=sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk)),
        has_csv=bool(score.arrays),
    )
    summary = score.summary
    if not score.ok or not isinstance(summary, dict):
        return block
    for key, label, unit in STATS_BLOCKS[score.measure]:
        if isinstance(summary.get(key), dict):
            block.stats.append(_stats_row(label, unit, summary[key]))
    if score.measure == Measure.ATE:
        _ate_facts(block, summary, rt_source=rt_source)
    else:
        {
            Measure.RPE: _rpe_facts,
            Measure.ME: _me_facts,
            Measure.SLE: _sle_facts,
            Measure.REC: _rec_facts,
        }[score.measure](block, summary)
    dropped = summary.get("dropped_associations") or (summary.get("corner_fit") or {}).get(
        "dropped_associations"
    )
    if dropped:
        block.warnings.append(
            f"{len(dropped)} association(s) name corners the current mappingGT no longer has "
            f"and were left out: gt_id {', '.join(str(i) for i in dropped)}"
        )
    return block


def _ate_facts(block: ScoreBlock, summary: dict[str, object], *, rt_source: str) -> None:
    rt = summary.get("rt") or {}
    block.facts.append(
        _fact(
            "RT applied: x, y, theta, scale",
            (rt.get("x"), "m"),
            (rt.get("y"), "m"),
            (rt.get("theta"), "rad"),
            rt.get("scale"),
        )
    )
    alignment = summary.get("alignment")
    if isinstance(alignment, dict):
        block.facts.append(
            _fact(
                "RT fit to the poseGT: pairs, residual RMSE, residual max",
                alignment.get("pairs"),
                (alignment.get("residual_rmse"), "m"),
                (alignment.get("residual_max"), "m"),
            )
        )
        block.facts.append(
            _fact(
                "mirrored fit (y → −y): residual RMSE, far better?",
                (alignment.get("mirrored_residual_rmse"), "m"),
                bool(alignment.get("mirrored_better")),
            )
        )
        if alignment.get("interval"):
            start, end = alignment["interval"]
            block.facts.append(_fact("fit interval", (start, "s"), (end, "s")))
        if alignment.get("mirrored_better"):
            block.warnings.append(
                "mirrored: the fit of the mirrored trajectory is far better than the proper one; "
                "the trajectory was most likely written with one axis flipped"
            )
    else:
        block.facts.append(Fact("RT fit to the poseGT", (Value(f"none: RT from {rt_source}"),)))
    coverage = summary.get("coverage") or {}
    share = coverage.get("share")
    block.facts.append(
        _fact(
            "coverage: poseGT timestamps scored, of, share",
            coverage.get("scored"),
            coverage.get("gt_poses"),
            (100.0 * share if share is not None else None, "%"),
        )
    )
    block.facts.append(
        _fact(
            "estimate gaps bridged, longest bridged",
            coverage.get("bridged_gaps"),
            (coverage.get("longest_bridged_gap_s"), "s"),
        )
    )
    block.facts.append(
        _fact(
            "poseGT timestamps left out: in estimate gaps, outside its span",
            coverage.get("refused_in_gaps"),
            coverage.get("outside_span"),
        )
    )
    gt_std = summary.get("gt_std_mean")
    if isinstance(gt_std, dict):
        block.facts.append(
            _fact("mean poseGT std: x, y", (gt_std.get("x"), "m"), (gt_std.get("y"), "m"))
        )


def _corner_fit_facts(
    block: ScoreBlock, submission: Submission, files: dict[str, SubmissionFile]
) -> None:
    """The fit of the features to the corners that gave this ATE its RT, with its residuals
    and mirrored flag (recomputed here: the ATE summary keeps the RT, not the fit)."""
    version = _version_of(block.score, GroundTruthKind.CORNERS)
    if version is None or not {Item.FEATURES, Item.ASSOCIATIONS} <= files.keys():
        return
    features, associations, corners = _map_material(files, version)
    scale = ScaleMode.KNOWN if submission.scale_known else ScaleMode.UNKNOWN
    fit = fit_corners(features, corners, _known_associations(associations, corners), scale=scale)
    block.facts.append(
        _fact(
            "RT fit to the mappingGT corners: pairs, residual RMSE, residual max",
            fit.pairs,
            (fit.rmse, "m"),
            (float(fit.residuals.max()), "m"),
            note=f"{version}",
        )
    )
    block.facts.append(
        _fact(
            "mirrored fit (y → −y): residual RMSE, far better?",
            (fit.mirrored_rmse, "m"),
            fit.mirrored_better,
        )
    )
    if fit.mirrored_better:
        block.warnings.append(
            "mirrored: the fit of the mirrored features is far better than the proper one; "
            "the map was most likely written with one axis flipped"
        )


def _rpe_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    for key, unit in (("translation", "m"), ("rotation", "rad")):
        part = summary.get(key) or {}
        block.facts.append(
            _fact(
                f"{key}: mean of squares (Eq. 5), mean of absolute values (Eq. 6)",
                (part.get("mean_sq"), f"{unit}²"),
                (part.get("mean_abs"), unit),
            )
        )
    block.facts.append(
        _fact("relations used, of", summary.get("relations_used"), summary.get("relations_total"))
    )
    block.facts.append(_fact("scale applied", summary.get("scale")))


def _me_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    block.facts.append(
        _fact("associations, pairs", summary.get("associations"), summary.get("pairs"))
    )
    block.facts.append(
        _fact(
            "scale",
            summary.get("scale"),
            note="fitted from the mappingGT when the BS cannot know it, else 1",
        )
    )


def _sle_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    share = summary.get("runs_share")
    block.facts.append(
        _fact(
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


REC_CONVERTED_NOTE = (
    "REC timestamps were in the dataset's Unix time; converted to seconds from its start t0"
)


def _rec_facts(block: ScoreBlock, summary: dict[str, object]) -> None:
    block.facts.extend(
        [
            _fact("total running time", (summary.get("total_s"), "s")),
            _fact("real-time factor (running time / dataset time)", summary.get("realtime_factor")),
            _fact("growth exponent b of running_time ≈ a·t^b", summary.get("growth_exponent")),
            _fact("coefficient a", summary.get("growth_coefficient")),
            Fact("shape", (Value(str(summary.get("shape", "—"))),)),
            _fact("points fitted (log-log)", summary.get("points_fitted")),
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


def score_csv_text(score: Score, arrays: dict[str, np.ndarray]) -> str | None:
    """The CSV of a score's arrays (header row, one row per item); None when it has none."""
    columns = [c for c in CSV_COLUMNS[score.measure] if c[1] in arrays]
    if not columns:
        return None
    # `%s` columns are ids (tokens; scores stored before ids were tokens hold integers).
    data = [
        id_array(arrays[key]) if fmt == "%s" else np.asarray(arrays[key], dtype=np.float64)
        for _, key, fmt in columns
    ]
    if score.measure == Measure.SLE:
        data[0] = data[0] + 1  # runs numbered from 1, as in the page's table
    table = np.empty((len(data[0]), len(data)), dtype=object)
    for index, column in enumerate(data):
        table[:, index] = column
    out = io.StringIO()
    np.savetxt(
        out,
        table,
        fmt=[fmt for _, _, fmt in columns],
        delimiter=",",
        header=",".join(header for header, _, _ in columns),
        comments="",
    )
    return out.getvalue()


# --------------------------------------------------------------------------------------------
# Plots


def every(n: int, limit: int = MAX_POINTS) -> slice:
    """A stride keeping at most `limit` of n points."""
    return slice(None, None, max(1, math.ceil(n / limit)))


def break_gaps(t: np.ndarray, *columns: np.ndarray, factor: float = 10.0) -> tuple[np.ndarray, ...]:
    """t and columns with a NaN row inserted wherever consecutive times lie more than `factor`
    times the median step apart, so that a line is not drawn across a gap of the poseGT."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 3:
        return (t, *columns)
    step = np.diff(t)
    cut = np.flatnonzero(step > factor * np.median(step)) + 1
    return tuple(np.insert(np.asarray(c, dtype=np.float64), cut, np.nan) for c in (t, *columns))


def right_axis(title: str) -> dict[str, object]:
    """A second y axis on the right, from zero, for a second unit on the same time line."""
    return {
        "title": title,
        "overlaying": "y",
        "side": "right",
        "showgrid": False,
        "rangemode": "tozero",
    }


def style_figure(fig: go.Figure, **extra: object) -> None:
    axis = {"gridcolor": "#e6e9ed", "zerolinecolor": "#c9ced4", "linecolor": "#d9dee4"}
    fig.update_layout(
        template=go.layout.Template(),
        font={"family": "system-ui, sans-serif", "size": 12, "color": "#1d2733"},
        paper_bgcolor="#fff",
        plot_bgcolor="#fff",
        margin={"l": 60, "r": 80 if "yaxis2" in extra else 20, "t": 30, "b": 50},
        legend={"orientation": "h", "y": 1.08, "x": 0},
        colorway=["#0b5cad", "#d9480f", "#2b8a3e", "#862e9c", "#868e96"],
        **extra,
    )
    fig.update_xaxes(**axis)
    fig.update_yaxes(**axis)


# Characters that could end a <script> data block early or open a comment in it, escaped in
# the JSON as django.utils.html.json_script does.
_JSON_SCRIPT_ESCAPES = {ord("<"): "\\u003C", ord(">"): "\\u003E", ord("&"): "\\u0026"}


def figure_html(fig: go.Figure, div_id: str, height: int = CHART_HEIGHT_PX) -> str:
    """The figure's div and its JSON as a data block, which static/js/charts.js draws: no
    inline script, which the Content-Security-Policy refuses (portal/security.py)."""
    fig.update_layout(height=height)
    spec = fig.to_json().translate(_JSON_SCRIPT_ESCAPES)
    return format_html(
        '<div id="{}" class="plotly-graph-div"></div>'
        '<script type="application/json" data-plotly-for="{}">{}</script>',
        div_id,
        div_id,
        mark_safe(spec),  # JSON with <, > and & escaped above: inert inside the block
    )


@functools.lru_cache(maxsize=32)
def _pose_line(pk: int, sha256: str) -> tuple[np.ndarray, np.ndarray]:
    """x, y (m) of a poseGT version, thinned and broken at its gaps. Versions are immutable:
    (pk, sha256) names the content, so the parsed line is kept."""
    version = GroundTruthVersion.objects.select_related("series").get(pk=pk)
    trajectory = version_parse(version)
    assert isinstance(trajectory, Trajectory)
    keep = every(len(trajectory))
    _, x, y = break_gaps(trajectory.t[keep], trajectory.xy[keep, 0], trajectory.xy[keep, 1])
    for array in (x, y):
        array.setflags(write=False)
    return x, y


def _version_of(score: Score, kind: str) -> GroundTruthVersion | None:
    return next((v for v in score.gt_versions.all() if v.series.kind == kind), None)


def _charts_cached(
    submission: Submission, score: Score, files: dict[str, SubmissionFile], *, ate_rt: RT | None
) -> list[Chart]:
    # The map of ME is drawn through the current ATE's RT: that one is part of its key.
    key = f"{CHARTS_CACHE_KEY}:{score.pk}"
    if score.measure == Measure.ME:
        key += ":" + hashlib.sha256(repr(ate_rt).encode()).hexdigest()
    charts = cache.get(key)
    if charts is None:
        charts = _charts(submission, score, files, ate_rt=ate_rt)
        cache.set(key, charts, CHARTS_CACHE_S)
    return charts


def _charts(
    submission: Submission, score: Score, files: dict[str, SubmissionFile], *, ate_rt: RT | None
) -> list[Chart]:
    arrays = score_arrays(score)
    key = f"chart-{score.measure}-{score.pk}"
    if score.measure == Measure.ATE:
        charts = []
        against = pose_source_name(score.gt_source)
        pose = _version_of(score, GroundTruthKind.POSE)
        if pose is not None and "estimate_xy" in arrays:
            charts.append(
                trajectory_chart(
                    arrays, _pose_line(pose.pk, pose.sha256), pose, div_id=f"{key}-trajectory"
                )
            )
        charts.append(ate_chart(arrays, div_id=f"{key}-errors", against=against))
        return charts
    if score.measure == Measure.RPE:
        return [rpe_chart(arrays, div_id=f"{key}-errors")]
    if score.measure == Measure.ME:
        charts = [me_chart(arrays, div_id=f"{key}-histogram")]
        corners_version = _version_of(score, GroundTruthKind.CORNERS)
        if corners_version is not None and {Item.FEATURES, Item.ASSOCIATIONS} <= files.keys():
            charts.append(_map_chart(submission, files, corners_version, ate_rt, f"{key}-map"))
        return charts
    if score.measure == Measure.SLE:
        return [sle_chart(arrays, div_id=f"{key}-runs")]
    return [rec_chart(arrays, div_id=f"{key}-curve")]


def trajectory_chart(
    arrays: dict[str, np.ndarray],
    gt_line: tuple[np.ndarray, np.ndarray],
    pose: GroundTruthVersion,
    *,
    div_id: str,
) -> Chart:
    t = arrays["t"]
    keep = every(len(t))
    xy = arrays["estimate_xy"][keep]
    _, ex, ey = break_gaps(t[keep], xy[:, 0], xy[:, 1])
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=gt_line[0],
            y=gt_line[1],
            mode="lines",
            name=f"poseGT {pose_source_name(pose.series.source)} v{pose.number}",
            line={"color": "#adb5bd", "width": 4},
        )
    )
    fig.add_trace(
        go.Scatter(
            x=ex,
            y=ey,
            mode="lines",
            name="estimate after RT",
            line={"color": "#0b5cad", "width": 1.5},
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return Chart(
        f"Trajectory over the poseGT {pose_source_name(pose.series.source)}, after RT",
        figure_html(fig, div_id, height=520),
        "the estimate is drawn at the poseGT timestamps it was scored at",
    )


def ate_chart(arrays: dict[str, np.ndarray], *, div_id: str, against: str = "") -> Chart:
    t = arrays["t"]
    keep = every(len(t))
    columns = [arrays["errors"][keep]]
    rotation = arrays.get("rotation_errors")
    if rotation is not None:
        columns.append(rotation[keep])
    broken = break_gaps(t[keep] - t[0], *columns)
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=broken[0], y=broken[1], mode="lines", name="d_j (m)"))
    if rotation is not None:
        fig.add_trace(
            go.Scatter(
                x=broken[0],
                y=broken[2],
                mode="lines",
                yaxis="y2",
                name="orientation error (rad)",
                line={"width": 1},
            )
        )
    style_figure(
        fig,
        xaxis_title=f"time (s after {t[0]:.6f})",
        yaxis_title="translation error (m)",
        yaxis_rangemode="tozero",
        yaxis2=right_axis("orientation error (rad)"),
    )
    title = f"ATE error over time, against {against}" if against else "ATE error over time"
    return Chart(title, figure_html(fig, div_id))


def rpe_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    t1 = arrays["t1"]
    keep = every(len(t1))
    start = float(np.min(t1)) if len(t1) else 0.0
    x = t1[keep] - start
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=x,
            y=arrays["translation_errors"][keep],
            mode="markers",
            name="translational ||e.xy|| (m)",
            marker={"size": 4},
        )
    )
    fig.add_trace(
        go.Scatter(
            x=x,
            y=arrays["rotation_errors"][keep],
            mode="markers",
            yaxis="y2",
            name="rotational |e.theta| (rad)",
            marker={"size": 4, "symbol": "x"},
        )
    )
    style_figure(
        fig,
        xaxis_title=f"t1 of the relation (s after {start:.6f})",
        yaxis_title="translational error (m)",
        yaxis_rangemode="tozero",
        yaxis2=right_axis("rotational error (rad)"),
    )
    return Chart("RPE errors per relation", figure_html(fig, div_id))


def me_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    values = arrays["normalized"]
    counts, edges = np.histogram(values, bins=min(60, max(10, int(np.sqrt(len(values))))))
    fig = go.Figure(
        go.Bar(
            x=(edges[:-1] + edges[1:]) / 2,
            y=counts,
            width=np.diff(edges),
            name="pairs",
            marker={"color": "#0b5cad"},
        )
    )
    style_figure(
        fig,
        xaxis_title="normalized difference (D − Dᴳᵀ)/Dᴳᵀ",
        yaxis_title="pairs",
        bargap=0.02,
        showlegend=False,
    )
    return Chart("ME: normalized distance differences", figure_html(fig, div_id))


def map_figure(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    rt: RT,
    *,
    div_id: str,
    corners_label: str = "mappingGT corners",
) -> str:
    """Features moved into the GT frame with `rt`, over the mappingGT corners, with a line per
    association (those naming ids both files have; the others are left out)."""
    known = np.isin(associations.gt_ids, corners.ids) & np.isin(associations.rec_ids, features.ids)
    usable = Associations(gt_ids=associations.gt_ids[known], rec_ids=associations.rec_ids[known])
    feature_xy, corner_xy = associated_points(features, corners, usable)
    moved = rt.apply_points(features.xy)
    ends = rt.apply_points(feature_xy)
    gap = np.full(len(ends), np.nan)
    line_x = np.column_stack([ends[:, 0], corner_xy[:, 0], gap]).ravel()
    line_y = np.column_stack([ends[:, 1], corner_xy[:, 1], gap]).ravel()
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=line_x,
            y=line_y,
            mode="lines",
            name="associations",
            line={"color": "#d9480f", "width": 1},
            hoverinfo="skip",
        )
    )
    fig.add_trace(
        go.Scatter(
            x=corners.xy[:, 0],
            y=corners.xy[:, 1],
            mode="markers",
            name=corners_label,
            text=_id_text(corners.ids),
            hovertemplate="corner %{text}<br>%{x:.3f}, %{y:.3f}<extra></extra>",
            marker={"color": "#495057", "size": 10, "symbol": "square-open"},
        )
    )
    fig.add_trace(
        go.Scatter(
            x=moved[:, 0],
            y=moved[:, 1],
            mode="markers",
            name="BS features after RT",
            text=_id_text(features.ids),
            hovertemplate="feature %{text}<br>%{x:.3f}, %{y:.3f}<extra></extra>",
            marker={"color": "#0b5cad", "size": 5},
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return figure_html(fig, div_id, height=520)


def _id_text(ids: np.ndarray) -> list[str]:
    # Ids are the submitter's tokens, and plotly reads a few HTML tags in hover text.
    return [html.escape(str(token)) for token in ids.tolist()]


def _map_chart(
    submission: Submission,
    files: dict[str, SubmissionFile],
    corners_version: GroundTruthVersion,
    ate_rt: RT | None,
    div_id: str,
) -> Chart:
    features, associations, corners = _map_material(files, corners_version)
    if ate_rt is not None:
        rt, note = ate_rt, "features moved with the RT the headline ATE applied"
    else:
        scale = ScaleMode.KNOWN if submission.scale_known else ScaleMode.UNKNOWN
        usable = _known_associations(associations, corners)
        rt = fit_corners(features, corners, usable, scale=scale).rt
        note = "features moved with an RT fitted to the corners (the BS has no ATE)"
    html = map_figure(
        features,
        corners,
        associations,
        rt,
        div_id=div_id,
        corners_label=f"corners ({corners_version})",
    )
    return Chart("Map: features over the mappingGT corners", html, note)


def _map_material(
    files: dict[str, SubmissionFile], corners_version: GroundTruthVersion
) -> tuple[Landmarks, Associations, Landmarks]:
    """The BS's features and associations (items 10, 11) and the corners of a version."""
    features = _read_item(files[Item.FEATURES], readers.read_landmarks)
    associations = _read_item(files[Item.ASSOCIATIONS], readers.read_associations)
    corners = version_parse(corners_version)
    assert isinstance(corners, Landmarks)
    return features, associations, corners


def _known_associations(associations: Associations, corners: Landmarks) -> Associations:
    """The associations naming corners the version has (as scoring does: others dropped)."""
    known = np.isin(associations.gt_ids, corners.ids)
    return Associations(
        gt_ids=associations.gt_ids[known],
        rec_ids=associations.rec_ids[known],
        origin=associations.origin,
    )


def _read_item(record: SubmissionFile, reader) -> object:
    with record.file.storage.open(record.file.name, "rb") as stored:
        return reader(stored.read(), name=record.original_name)


def sle_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    run = np.asarray(arrays["run"], dtype=np.int64)
    keep = every(len(run))
    count = int(run.max()) + 1 if len(run) else 0
    labels = np.array([f"run {i}" for i in range(1, count + 1)])
    fig = go.Figure(
        go.Box(
            x=labels[run[keep]],
            y=arrays["errors"][keep],
            name="translation (m)",
            boxpoints=False,
            marker={"color": "#0b5cad"},
        )
    )
    style_figure(
        fig, xaxis_title="localization run", yaxis_title="translation error (m)", showlegend=False
    )
    return Chart("SLE error per run", figure_html(fig, div_id))


def rec_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    t = arrays["t"]
    keep = every(len(t))
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(x=t[keep], y=arrays["running_time"][keep], mode="lines", name="running time")
    )
    if "fitted" in arrays:
        fig.add_trace(
            go.Scatter(
                x=t[keep],
                y=arrays["fitted"][keep],
                mode="lines",
                name="fitted a·t^b",
                line={"dash": "dash"},
            )
        )
    end = float(t[-1]) if len(t) else 1.0
    fig.add_trace(
        go.Scatter(
            x=[0.0, end],
            y=[0.0, end],
            mode="lines",
            name="real time (y = t)",
            line={"color": "#868e96", "dash": "dot"},
        )
    )
    style_figure(
        fig, xaxis_title="dataset time (s from the dataset's start)", yaxis_title="running time (s)"
    )
    return Chart("REC: running time against dataset time", figure_html(fig, div_id))
