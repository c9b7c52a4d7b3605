"""Re-scoring the BSs whose current scores come from an older engine (`ENGINE_VERSION`).

Every score records the engine that computed it, and the engine's version is part of a score's
identity (`scoring.models.Score`): re-scoring a BS with a newer engine stores new scores beside
the old ones, which stay as history, and the newest become the BS's current scores. The run
goes through the same `Rescoring` / `RescoringEntry` machinery as a ground-truth amendment
(`scoring.rescoring`): the same task, lease, progress, before/after figures and rank changes.
What changed in the numbers from one engine version to the next is in
`scoring/engine/CHANGELOG.md`.
"""

from __future__ import annotations

import re
from datetime import timedelta

from django.conf import settings
from django.db import transaction
from django.db.models import Exists, OuterRef, QuerySet
from django.utils import timezone

from scoring import rescoring as rescorings

# Private helpers of the amendments' re-scoring, shared rather than copied: the snapshot of a
# BS's figures and rank before, and the enqueueing of entries through the same task.
from scoring.engine import ENGINE_VERSION
from scoring.models import Rescoring, RescoringEntry, RescoringReason, Score, TableEntry
from scoring.table import table_entry_mark_rescoring
from submissions.models import Status, Submission

_DIGITS = re.compile(r"\d+")


def version_key(version: str) -> tuple[int, ...]:
    """`"1.10.2"` → `(1, 10, 2)`, so that versions compare as numbers, not as text; a part
    counts up to its leading digits (`"0rc1"` → 0)."""
    return tuple(int(m.group()) if (m := _DIGITS.match(p)) else 0 for p in version.split("."))


def older_engine_versions(*, engine_version: str = ENGINE_VERSION) -> list[str]:
    """The engine versions of stored scores that are older than `engine_version` (a score
    from a newer engine, as a worker upgraded first would store, is never called outdated)."""
    stored = Score.objects.order_by().values_list("engine_version", flat=True).distinct()
    current = version_key(engine_version)
    return sorted(v for v in stored if version_key(v) < current)


def outdated_submissions(*, engine_version: str = ENGINE_VERSION) -> QuerySet[Submission]:
    """Scored BSs whose current score of some measure and poseGT source (the newest one)
    comes from an engine older than `engine_version`, leaving out the BSs an engine
    re-scoring with `engine_version` already took (done, failed or still running): a second
    run finds nothing to do, even for a BS whose old score has no successor (a measure the
    newer engine no longer computes for it). One query for the older versions and one for the
    BSs, whatever their number."""
    older = older_engine_versions(engine_version=engine_version)
    if not older:
        return Submission.objects.none()
    superseded = Score.objects.filter(
        submission=OuterRef("submission"),
        measure=OuterRef("measure"),
        gt_source=OuterRef("gt_source"),
        created_at__gte=OuterRef("created_at"),
    ).exclude(engine_version__in=older)
    stale = (
        Score.objects.filter(engine_version__in=older)
        .exclude(Exists(superseded))
        .values("submission")
    )
    taken = RescoringEntry.objects.filter(
        rescoring__reason=RescoringReason.ENGINE, rescoring__engine_version=engine_version
    ).values("submission")
    return (
        Submission.objects.filter(status=Status.SCORED, pk__in=stale)
        .exclude(pk__in=taken)
        .order_by("pk")
    )


def engine_rescoring_start(*, started_by: str = "") -> Rescoring | None:
    """Re-score every outdated BS with the current engine: record each one's figures and rank
    now, enqueue the entries on commit. None when no BS is outdated (nothing is stored).

    The BSs are locked and chosen again inside the transaction, so that two curators
    starting it at once do not both take the same BS: the second waits for the first's
    commit, then finds its BSs taken.
    """
    with transaction.atomic():
        candidates = list(outdated_submissions().values_list("pk", flat=True))
        locked = Submission.objects.select_for_update().filter(pk__in=candidates).order_by("pk")
        list(locked.values_list("pk", flat=True))
        submissions = list(
            outdated_submissions().filter(pk__in=candidates).values_list("pk", flat=True)
        )
        if not submissions:
            return None
        rescoring = Rescoring.objects.create(
            reason=RescoringReason.ENGINE,
            engine_version=ENGINE_VERSION,
            started_by=started_by,
            total=len(submissions),
        )
        rows = {e.submission_id: e for e in TableEntry.objects.filter(pk__in=submissions)}
        lease = timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S)
        RescoringEntry.objects.bulk_create(
            RescoringEntry(
                rescoring=rescoring,
                submission_id=pk,
                lease_until=lease,
                before=rescorings.table_row_snapshot(rows.get(pk)),
            )
            for pk in submissions
        )
        table_entry_mark_rescoring(submission_ids=submissions, running=True)
        ids = list(rescoring.entries.values_list("pk", flat=True))
        transaction.on_commit(lambda: rescorings.entries_enqueue(ids), robust=True)
    return rescoring


def engine_rescorings() -> QuerySet[Rescoring]:
    """Every engine re-scoring, newest first."""
    return Rescoring.objects.filter(reason=RescoringReason.ENGINE).order_by("-created_at", "-pk")
