"""Re-scoring every BS a new ground-truth version affects (D4.1: amending the GT must not make
re-computing the measures of earlier BSs cumbersome).

Storing a version starts a `Rescoring` with one `RescoringEntry` per affected BS, holding its
headline figures and rank before. Workers take entries in parallel, each under a lease like a
first scoring; scores land with the same unique key, so an entry run twice, or two amendments
in a row, never score a BS twice against the same versions. Old scores stay as history.
"""

from __future__ import annotations

import logging
from datetime import timedelta
from functools import partial

from django.conf import settings
from django.core.mail import send_mail
from django.db import transaction
from django.db.models import Q, QuerySet
from django.utils import timezone

from groundtruth.models import GroundTruthKind, GroundTruthVersion
from scoring import measures
from scoring.admissibility import mandatory_measures_of
from scoring.lease import Lease, TakenOver, lease_claim, lease_end, lease_sweep
from scoring.material import current_ground_truth, submission_material
from scoring.measuring import Outcome, score_measures
from scoring.models import Rescoring, RescoringEntry, RescoringStatus, TableEntry
from scoring.table import table_entry_figure, table_entry_mark_rescoring, table_entry_refresh
from submissions.models import Item, RTSource, Status, Submission

logger = logging.getLogger(__name__)

RESCORING = Lease(
    model=RescoringEntry, waiting=RescoringStatus.PENDING, running=RescoringStatus.RUNNING
)


def affected_submissions(version: GroundTruthVersion) -> QuerySet[Submission]:
    """Scored BSs whose measures depend on the series of `version`.

    Corners: ME, and RTs fitted to the corners (hence ATE, RPE, SLE). poseGT and relations:
    ATE, RPE and fitted RTs of the dataset's BSs and of the multi-robot datasets it is a
    component of, and SLE runs localized in the dataset.
    Kidnap timestamps: SLE (its share of expected runs) of the location's BSs.
    """
    series = version.series
    scored = Submission.objects.filter(status=Status.SCORED)
    if series.kind == GroundTruthKind.CORNERS:
        uses_map = Q(files__item=Item.ASSOCIATIONS) | Q(rt_source=RTSource.FIT_CORNERS)
        return scored.filter(uses_map, bp_instance__dataset__location=series.location).distinct()
    if series.kind == GroundTruthKind.KIDNAPS:
        return scored.filter(
            localization_runs__isnull=False,
            bp_instance__dataset__location=series.dataset.location_id,
        ).distinct()
    # A multi-robot dataset's ground truth is its components' (catalog.DatasetComponent).
    return scored.filter(
        Q(bp_instance__dataset=series.dataset)
        | Q(localization_runs__dataset=series.dataset)
        | Q(bp_instance__dataset__components__dataset=series.dataset)
    ).distinct()


def _rank(entry: TableEntry | None) -> int | None:
    """Rank by ATE mean among the published BSs of the same BP instance (1 = best)."""
    if entry is None or entry.ate_mean is None:
        return None
    better = TableEntry.objects.filter(
        published=True, bp=entry.bp_id, dataset=entry.dataset_id, ate_mean__lt=entry.ate_mean
    )
    return better.count() + 1


def _snapshot(entry: TableEntry | None) -> dict[str, object]:
    if entry is None:
        return {}
    return {
        **{name: table_entry_figure(entry, name) for name in measures.figure_keys()},
        "rank": _rank(entry),
        "gt_versions": entry.gt_versions,
    }


def rescoring_start(*, version: GroundTruthVersion, started_by: str = "") -> Rescoring | None:
    """Record the affected BSs and their figures now; enqueue their re-scoring on commit."""
    submissions = list(affected_submissions(version).values_list("pk", flat=True))
    if not submissions:
        return None
    with transaction.atomic():
        rescoring, created = Rescoring.objects.get_or_create(
            version=version, defaults={"started_by": started_by, "total": len(submissions)}
        )
        if not created:
            return rescoring
        entries = {e.submission_id: e for e in TableEntry.objects.filter(pk__in=submissions)}
        lease = timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S)
        RescoringEntry.objects.bulk_create(
            RescoringEntry(
                rescoring=rescoring,
                submission_id=pk,
                lease_until=lease,
                before=_snapshot(entries.get(pk)),
            )
            for pk in submissions
        )
        table_entry_mark_rescoring(submission_ids=submissions, running=True)
        ids = list(rescoring.entries.values_list("pk", flat=True))
        transaction.on_commit(lambda: _enqueue(ids), robust=True)
    return rescoring


def _enqueue(entry_ids: list[int]) -> None:
    from scoring.tasks import rescore_entry

    for entry_id in entry_ids:
        rescore_entry.delay(entry_id)


def _out_of_attempts(entry: RescoringEntry) -> None:
    _finish(entry, failed=True, message=f"re-scoring stopped after {entry.attempts} attempts")


def rescoring_run_entry(*, entry_id: int) -> RescoringEntry | None:
    """Re-score one affected BS against the current ground truth (the task's body)."""
    hold = lease_claim(
        lease=RESCORING,
        pk=entry_id,
        exhausted=_out_of_attempts,
        related=("submission", "rescoring__version"),
    )
    if hold is None:
        return None
    submission = hold.row.submission
    outcome = Outcome()
    try:
        material = submission_material(submission)
        truth = current_ground_truth(submission.bp_instance.dataset)
        score_measures(
            submission=submission, material=material, truth=truth, outcome=outcome, step=hold.renew
        )
    except TakenOver:
        return None
    except Exception:
        hold.release()
        raise
    return hold.finish(partial(_end, submission=submission, outcome=outcome))


def _end(locked: RescoringEntry, *, submission: Submission, outcome: Outcome) -> RescoringEntry:
    mandatory = mandatory_measures_of(submission.bp_instance)
    problems = {m: e for m, e in outcome.errors.items() if m in mandatory}
    table_entry_refresh(submission=submission)
    _finish(locked, failed=bool(problems), message=outcome.message())
    return locked


def _finish(entry: RescoringEntry, *, failed: bool, message: str) -> None:
    table = TableEntry.objects.filter(pk=entry.submission_id).first()
    lease_end(
        lease=RESCORING,
        row=entry,
        status=RescoringStatus.FAILED if failed else RescoringStatus.DONE,
        after=_snapshot(table),
        message=message,
        finished_at=timezone.now(),
    )
    still_running = RescoringEntry.objects.filter(
        submission_id=entry.submission_id,
        status__in=[RescoringStatus.PENDING, RescoringStatus.RUNNING],
    ).exclude(pk=entry.pk)
    if not still_running.exists():
        table_entry_mark_rescoring(submission_ids=[entry.submission_id], running=False)
    _notify(entry)


def _describe(figures: dict[str, object]) -> str:
    parts = [
        f"{name} {figures[name]:.6g}"
        for name in measures.figure_keys()
        if figures.get(name) is not None
    ]
    if figures.get("rank"):
        parts.append(f"rank {figures['rank']}")
    return ", ".join(parts) or "no scores"


def _notify(entry: RescoringEntry) -> None:
    submission = entry.submission
    email = submission.owner.email
    if not email:
        return
    version = entry.rescoring.version
    if version is None:  # an engine upgrade (scoring.outdated)
        engine = entry.rescoring.engine_version
        opening = (
            f"Your Benchmark Solution “{submission.title}” was scored again with the scoring "
            f"engine {engine} (its earlier scores came from an older engine)."
        )
        subject = f"re-scored with engine {engine}"
    else:
        opening = (
            f"The ground truth your Benchmark Solution “{submission.title}” is scored against "
            f"was amended: {version}.\nJustification: {version.justification}"
        )
        subject = "re-scored after a ground-truth amendment"
    body = f"{opening}\n\nBefore: {_describe(entry.before)}\nAfter:  {_describe(entry.after)}\n" + (
        f"\nProblems: {entry.message}\n" if entry.message else ""
    )
    transaction.on_commit(
        lambda: send_mail(
            subject=f"[RAWSEEDS] “{submission.title}” {subject}",
            message=body,
            from_email=settings.DEFAULT_FROM_EMAIL,
            recipient_list=[email],
            fail_silently=True,
        ),
        robust=True,
    )


def rescoring_progress(rescoring: Rescoring) -> dict[str, int]:
    counts = {status: 0 for status in RescoringStatus.values}
    for status in rescoring.entries.values_list("status", flat=True):
        counts[status] += 1
    done = counts[RescoringStatus.DONE] + counts[RescoringStatus.FAILED]
    return {
        "total": rescoring.total,
        "done": done,
        "failed": counts[RescoringStatus.FAILED],
        "running": counts[RescoringStatus.RUNNING],
        "pending": counts[RescoringStatus.PENDING],
        "finished": done == rescoring.total,
    }


def rescoring_sweep(*, now=None) -> list[int]:
    """Re-enqueue re-scoring entries whose lease ran out (their worker died)."""
    stale = lease_sweep(lease=RESCORING, exhausted=_out_of_attempts, send=_enqueue, now=now)
    if stale:
        logger.info("swept %d re-scoring entries", len(stale))
    return stale


def rescoring_rows(rescoring: Rescoring) -> list[dict[str, object]]:
    """Per affected BS: each headline figure before and after, and the rank change."""
    rows = []
    entries = rescoring.entries.select_related(
        "submission__bp_instance__bp", "submission__bp_instance__dataset"
    )
    for entry in entries:
        figures = []
        for name in measures.figure_keys():
            old, new = entry.before.get(name), entry.after.get(name)
            if old is None and new is None:
                continue
            changed = old is None or new is None or abs(new - old) > 1e-12 * max(1.0, abs(old))
            figures.append({"name": name, "before": old, "after": new, "changed": changed})
        rows.append(
            {
                "entry": entry,
                "submission": entry.submission,
                "figures": figures,
                "rank_before": entry.before.get("rank"),
                "rank_after": entry.after.get("rank"),
            }
        )
    return rows
