"""The score table's rows: a BS's headline figures, refreshed whenever its scores change.

Each measure's headline figure (D4.1 "Introduction": the score table has a column per
measure): ATE mean, RPE translational and rotational mean, ME mean (sorted by its absolute
value: a map can err by shrinking or growing), SLE mean, REC real-time factor and shape.
"""

from __future__ import annotations

from django.db import transaction
from django.db.models import Count, Max
from django.utils import timezone

from catalog.models import Measure, PoseSource
from scoring.models import Score, TableEntry
from scoring.selectors import headline_scores
from submissions.models import Status, Submission

# Table columns that sort with lower is better, and what each is computed from.
LOWER_IS_BETTER = (
    "ate_mean", "rpe_translation", "rpe_rotation", "me_abs_mean", "sle_mean",
    "rec_realtime_factor", "ate_groundtruth", "ate_gps", "ate_extended",
)


def _current_ate_by_source(submission: Submission) -> dict[str, Score]:
    """The newest ATE score against each poseGT source (the headline source among them)."""
    scores: dict[str, Score] = {}
    queryset = (
        Score.objects.filter(submission=submission, measure=Measure.ATE)
        .prefetch_related("gt_versions__series__dataset", "gt_versions__series__location")
        .order_by("gt_source", "-created_at", "-pk")
    )
    for score in queryset:
        scores.setdefault(score.gt_source, score)
    return scores


def ate_source_figures(scores: dict[str, Score]) -> dict[str, object]:
    """`ate_<source>` (the ATE mean against each poseGT source, None where it could not be
    computed) and their D4.1 vectors, from the newest ATE score of each source."""
    figures: dict[str, object] = {f"ate_{source}": None for source in PoseSource.values}
    vectors: dict[str, object] = {}
    for source, score in scores.items():
        if source in PoseSource.values and score.ok:
            figures[f"ate_{source}"] = score.summary["translation"]["mean"]
            vectors[f"ate_{source}"] = _vector(score.summary["translation"])
    figures["vectors"] = vectors
    return figures


def _vector(block: dict | None) -> list[float | None] | None:
    if not block:
        return None
    return [block.get("mean"), block.get("std"), block.get("ci3_low"), block.get("ci3_high")]


def figures_of(scores: dict[str, Score]) -> dict[str, object]:
    """Headline figures and D4.1 vectors from a BS's current headline scores."""
    figures: dict[str, object] = {
        "ate_mean": None, "rpe_translation": None, "rpe_rotation": None, "me_mean": None,
        "me_abs_mean": None, "sle_mean": None, "rec_realtime_factor": None, "rec_shape": "",
    }
    vectors: dict[str, object] = {}

    def ok(measure: str) -> dict | None:
        score = scores.get(measure)
        return score.summary if score is not None and score.ok else None

    if (summary := ok(Measure.ATE)) is not None:
        figures["ate_mean"] = summary["translation"]["mean"]
        vectors["ate"] = _vector(summary["translation"])
    if (summary := ok(Measure.RPE)) is not None:
        figures["rpe_translation"] = summary["translation"]["mean"]
        figures["rpe_rotation"] = summary["rotation"]["mean"]
        vectors["rpe_translation"] = _vector(summary["translation"])
        vectors["rpe_rotation"] = _vector(summary["rotation"])
    if (summary := ok(Measure.ME)) is not None:
        figures["me_mean"] = summary["normalized"]["mean"]
        figures["me_abs_mean"] = abs(summary["normalized"]["mean"])
        vectors["me"] = _vector(summary["normalized"])
    if (summary := ok(Measure.SLE)) is not None:
        figures["sle_mean"] = summary["translation"]["mean"]
        vectors["sle"] = _vector(summary["translation"])
    if (summary := ok(Measure.REC)) is not None:
        figures["rec_realtime_factor"] = summary["realtime_factor"]
        figures["rec_shape"] = summary["shape"]
        vectors["rec"] = [summary["total_s"], summary["realtime_factor"],
                          summary["growth_exponent"], summary["shape"]]
    figures["vectors"] = vectors
    figures["admissible"] = ok(Measure.ATE) is not None and ok(Measure.REC) is not None
    labels = sorted({str(v) for score in scores.values() for v in score.gt_versions.all()})
    figures["gt_versions"] = labels
    return figures


@transaction.atomic
def table_entry_refresh(*, submission: Submission) -> TableEntry | None:
    """Write the BS's row from its current scores; a BS that is not scored has no row."""
    submission = (
        Submission.objects.select_related("bp_instance__bp", "bp_instance__dataset__location")
        .prefetch_related("sensor_streams")
        .get(pk=submission.pk)
    )
    if submission.status != Status.SCORED:
        TableEntry.objects.filter(submission=submission).delete()
        return None
    dataset = submission.bp_instance.dataset
    headline = headline_scores(submission, with_versions=True)
    values = figures_of(headline)
    ate_by_source = _current_ate_by_source(submission)
    by_source = ate_source_figures(ate_by_source)
    values["vectors"] = {**values["vectors"], **by_source.pop("vectors")}
    values.update(by_source)
    # The row shows the ATE against every source: it names every source's GT version too.
    values["gt_versions"] = sorted(
        {*values["gt_versions"]}
        | {str(v) for score in ate_by_source.values() if score.ok for v in score.gt_versions.all()}
    )
    values["ate_source"] = headline[Measure.ATE].gt_source if Measure.ATE in headline else ""
    entry, _ = TableEntry.objects.update_or_create(
        submission=submission,
        defaults={
            "owner_id_copy": submission.owner_id,
            "published": submission.published,
            "bp": submission.bp_instance.bp,
            "dataset": dataset,
            "location": dataset.location,
            "environment": dataset.environment,
            "sensors": "+".join(sorted(s.key for s in submission.sensor_streams.all())),
            "title": submission.title,
            "authors": ", ".join(submission.authors),
            "submitted_at": submission.submitted_at,
            **values,
        },
    )
    return entry


def table_entry_publish(*, submission: Submission) -> None:
    TableEntry.objects.filter(submission=submission).update(
        published=submission.published, updated_at=timezone.now()
    )


def table_entry_mark_rescoring(*, submission_ids: list[int], running: bool) -> None:
    TableEntry.objects.filter(submission_id__in=submission_ids).update(
        rescoring=running, updated_at=timezone.now()
    )


def table_version() -> str:
    """A value that changes whenever any row of the score table does (written, deleted, made
    public or hidden, marked re-scoring): the part of the table pages' cache keys that makes
    a cached page stale by itself, with no invalidation to forget. Every write above stamps
    `updated_at`; a row deleted alone changes the count."""
    found = TableEntry.objects.aggregate(rows=Count("pk"), changed=Max("updated_at"))
    changed = found["changed"].isoformat() if found["changed"] is not None else "-"
    return f"{found['rows']}:{changed}"
