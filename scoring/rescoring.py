"""Re-scoring every BS a new ground-truth version affects (D4.1: amending the GT must not make
re-computing the measures of earlier BSs cumbersome).

Storing a version starts a `Rescoring` with one `RescoringEntry` per affected BS, holding its
headline figures and rank before. Workers take entries in parallel, each under a lease like a
first scoring; scores land with the same unique key, so an entry run twice, or two amendments
in a row, never score a BS twice against the same versions. Old scores stay as history.
"""

from __future__ import annotations

import logging
import math
from collections import defaultdict
from collections.abc import Iterable
from dataclasses import dataclass
from datetime import timedelta
from functools import partial

from django.conf import settings
from django.core.mail import EmailMessage, get_connection
from django.db import transaction
from django.db.models import Count, Q, QuerySet
from django.utils import timezone

from catalog.models import SensorStream
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from scoring import measures, truth_cache
from scoring.admissibility import mandatory_measures_of
from scoring.engine import ENGINE_VERSION
from scoring.lease import Hold, Lease, TakenOver, lease_claim_many, lease_end, lease_sweep
from scoring.material import current_ground_truth, submission_material
from scoring.measures.run import scores_save
from scoring.measuring import Outcome, score_measures
from scoring.models import Rescoring, RescoringEntry, RescoringStatus, Score, TableEntry
from scoring.table import (
    table_entry_figure,
    table_entry_mark_rescoring,
    table_entry_refresh,
    table_entry_values,
    table_entry_write,
    table_score_rows,
)
from submissions.models import (
    Item,
    LocalizationRun,
    RTSource,
    Status,
    Submission,
    SubmissionFile,
)

logger = logging.getLogger(__name__)

BATCH = 25  # entries per task: a batch of slow BSs must end well inside the task time limit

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
    ).exclude(pk=entry.submission_id)  # its own row may still hold its figures of before
    return better.count() + 1


def table_row_snapshot(entry: TableEntry | None) -> dict[str, object]:
    if entry is None:
        return {}
    return _snapshot(entry, rank=_rank(entry))


def _snapshot(entry: TableEntry, *, rank: int | None) -> dict[str, object]:
    return {
        **{name: table_entry_figure(entry, name) for name in measures.figure_keys()},
        "rank": rank,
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
                before=table_row_snapshot(entries.get(pk)),
            )
            for pk in submissions
        )
        table_entry_mark_rescoring(submission_ids=submissions, running=True)
        ids = list(rescoring.entries.values_list("pk", flat=True))
        transaction.on_commit(lambda: entries_enqueue(ids), robust=True)
    return rescoring


def entries_enqueue(entry_ids: list[int]) -> None:
    """Send the entries in batches (`rescore_entries`): at most `BATCH`, and at least 8 tasks
    for the workers to share when there are as many entries."""
    from scoring.tasks import rescore_entries

    size = min(BATCH, max(1, math.ceil(len(entry_ids) / 8)))
    for start in range(0, len(entry_ids), size):
        rescore_entries.delay(entry_ids[start : start + size])


def _out_of_attempts(entry: RescoringEntry) -> None:
    _finish(entry, failed=True, message=f"re-scoring stopped after {entry.attempts} attempts")


@dataclass(frozen=True)
class _Batch:
    """What the BSs of a batch are scored with, read for all of them at once, by BS id: their
    files, SLE runs and sensor streams, and their scores with this engine by identity."""

    files: dict[int, list[SubmissionFile]]
    runs: dict[int, list[LocalizationRun]]
    streams: dict[int, list[SensorStream]]
    known: dict[int, dict[tuple[str, str, str], Score]]


def _grouped(rows: Iterable[object], key: str) -> dict[int, list]:
    grouped: dict[int, list] = defaultdict(list)
    for row in rows:
        grouped[getattr(row, key)].append(row)
    return grouped


def _batch_read(entry_ids: list[int]) -> _Batch:
    # A subquery in each read, not a query of its own.
    ids = RescoringEntry.objects.filter(pk__in=entry_ids).values("submission")
    links = Submission.sensor_streams.through.objects.filter(submission_id__in=ids)
    known: dict[int, dict[tuple[str, str, str], Score]] = defaultdict(dict)
    for score in Score.objects.filter(submission_id__in=ids, engine_version=ENGINE_VERSION):
        known[score.submission_id][(score.measure, score.gt_source, score.gt_key)] = score
    return _Batch(
        files=_grouped(SubmissionFile.objects.filter(submission_id__in=ids), "submission_id"),
        runs=_grouped(
            LocalizationRun.objects.filter(submission_id__in=ids).select_related(
                "dataset__location"
            ),
            "submission_id",
        ),
        streams={
            pk: [link.sensorstream for link in group]
            for pk, group in _grouped(links.select_related("sensorstream"), "submission_id").items()
        },
        known=known,
    )


# Entries whose end is written in one transaction: their scores in two INSERTs, their table
# rows and entries one fenced UPDATE each, one COMMIT. A worker killed before it loses the
# work of at most these (their leases run out; the sweep sends them again).
END_TOGETHER = 5


@dataclass(frozen=True)
class _Scored:
    """An entry whose BS was scored, its new scores not saved yet (`Outcome.unsaved`)."""

    hold: Hold
    outcome: Outcome
    streams: list[SensorStream]


def rescoring_run_entries(*, entry_ids: list[int]) -> list[RescoringEntry]:
    """Re-score a batch of affected BSs against the current ground truth (the task's body).

    Every entry is claimed under its own lease (all in one transaction), scored, and ended
    with its BS's table row a few entries to a transaction (`END_TOGETHER`), each end one
    UPDATE fenced by its own attempt. What is the same for all of them is read once (the
    BSs' files and stored scores) or kept by the worker (the current GT versions, parsed:
    `scoring.truth_cache`). Returns the entries this call ended."""
    ended: list[RescoringEntry] = []
    with truth_cache.shared_truth():
        batch = _batch_read(entry_ids)
        holds = lease_claim_many(
            lease=RESCORING, pks=entry_ids, exhausted=_out_of_attempts, related=_CLAIMED_WITH
        )
        scored: list[_Scored] = []
        try:
            for entry_id in entry_ids:
                hold = holds.pop(entry_id, None)
                if hold is None:
                    continue
                try:
                    done = _score_entry(hold, batch)
                except Exception:
                    hold.release()
                    raise
                if done is not None:
                    scored.append(done)
                if len(scored) >= END_TOGETHER:
                    ended += _end_together(scored, batch)
                    scored = []
            ended += _end_together(scored, batch)
            scored = []
        finally:
            # An error: what this call claimed and did not end goes back to the queue now
            # (the task's retry takes it), not when its lease runs out.
            for hold in [*holds.values(), *(done.hold for done in scored)]:
                hold.release()
    return ended


def rescoring_run_entry(*, entry_id: int) -> RescoringEntry | None:
    """Re-score one affected BS (a batch of one)."""
    ended = rescoring_run_entries(entry_ids=[entry_id])
    return ended[0] if ended else None


_CLAIMED_WITH = (
    "submission__owner",
    "submission__bp_instance__bp",
    "submission__bp_instance__dataset__location",
    "rescoring__version__series__location",
    "rescoring__version__series__dataset",
)


def _score_entry(hold: Hold, batch: _Batch) -> _Scored | None:
    """Compute the BS's measures; None when another worker took the entry over."""
    submission = hold.row.submission
    outcome = Outcome()
    known = batch.known[submission.pk]
    try:
        material = submission_material(
            submission, files=batch.files.get(submission.pk, []), runs=batch.runs[submission.pk]
        )
        truth = current_ground_truth(submission.bp_instance.dataset)
        score_measures(
            submission=submission,
            material=material,
            truth=truth,
            outcome=outcome,
            step=hold.renew_when_due,
            known=known,
            defer=True,
        )
    except TakenOver:
        return None
    for score, _ in outcome.unsaved:  # the same BS may come twice in a swept batch
        known[(score.measure, score.gt_source, score.gt_key)] = score
    return _Scored(hold=hold, outcome=outcome, streams=batch.streams.get(submission.pk, []))


def _end_together(scored: list[_Scored], batch: _Batch) -> list[RescoringEntry]:
    """Save the entries' new scores and end each entry still held by its attempt, with its
    BS's table row, in one transaction; the entries ended (not those taken over)."""
    if not scored:
        return []
    ended: list[RescoringEntry] = []
    with transaction.atomic():
        saved = iter(scores_save([pair for done in scored for pair in done.outcome.unsaved]))
        for done in scored:
            done.outcome.stored.extend(next(saved) for _ in done.outcome.unsaved)
            done.outcome.unsaved.clear()
            for score in done.outcome.stored:
                batch.known[score.submission_id][(score.measure, score.gt_source, score.gt_key)] = (
                    score
                )
        submissions = [done.hold.row.submission for done in scored]
        rows = table_score_rows([s.pk for s in submissions])
        values = {
            s.pk: table_entry_values(s, streams=done.streams, score_rows=rows[s.pk])
            for s, done in zip(submissions, scored, strict=True)
            if s.status == Status.SCORED
        }
        ranks = _ranks(submissions, values)
        messages = []
        for submission, done in zip(submissions, scored, strict=True):
            entry = _end(
                done.hold,
                submission=submission,
                outcome=done.outcome,
                values=values.get(submission.pk),
                rank=ranks.get(submission.pk),
            )
            if entry is not None:
                ended.append(entry)
                messages.extend(_notification(entry))
        if messages:
            transaction.on_commit(partial(_send, messages), robust=True)
    return ended


def _ranks(submissions: list[Submission], values: dict[int, dict]) -> dict[int, int | None]:
    """`_rank` of each BS's new row (`values`) among the published rows of its BP instance as
    they will be once these rows are written: one query for them all."""
    rows = {s.pk: TableEntry(submission=s, **values[s.pk]) for s in submissions if s.pk in values}
    ranked = {pk: row for pk, row in rows.items() if row.ate_mean is not None}
    counts: dict[str, Count] = {
        f"r{pk}": Count(
            "pk", filter=Q(bp=row.bp_id, dataset=row.dataset_id, ate_mean__lt=row.ate_mean)
        )
        for pk, row in ranked.items()
    }
    found = (
        TableEntry.objects.filter(published=True).exclude(pk__in=list(rows)).aggregate(**counts)
        if counts
        else {}
    )
    ranks: dict[int, int | None] = {pk: None for pk in rows}
    for pk, row in ranked.items():
        # The others of these rows, with their new figures: written in the same transaction.
        better = sum(
            other.published
            and (other.bp_id, other.dataset_id) == (row.bp_id, row.dataset_id)
            and other.ate_mean is not None
            and other.ate_mean < row.ate_mean
            for key, other in rows.items()
            if key != pk
        )
        ranks[pk] = found[f"r{pk}"] + better + 1
    return ranks


def _end(
    hold: Hold,
    *,
    submission: Submission,
    outcome: Outcome,
    values: dict[str, object] | None,
    rank: int | None,
) -> RescoringEntry | None:
    """End the entry and write the BS's row (`values`; None when the BS is no longer scored)
    in the caller's transaction, if this attempt still holds the entry (None, nothing
    written, when another worker took over)."""
    mandatory = mandatory_measures_of(submission.bp_instance)
    failed = any(m in mandatory for m in outcome.errors)
    entry = hold.row
    scored = values is not None
    entry.after = (
        _snapshot(TableEntry(submission=submission, **values), rank=rank) if scored else {}
    )
    entry.message, entry.finished_at = outcome.message(), timezone.now()
    entry.status = RescoringStatus.FAILED if failed else RescoringStatus.DONE
    if not hold.end_if_held(
        entry.status, after=entry.after, message=entry.message, finished_at=entry.finished_at
    ):
        return None
    if not scored or not table_entry_write(submission=submission, values=values):
        table_entry_refresh(submission=submission)  # no row to update: made afresh
    return entry


def _finish(entry: RescoringEntry, *, failed: bool, message: str) -> None:
    table = TableEntry.objects.filter(pk=entry.submission_id).first()
    lease_end(
        lease=RESCORING,
        row=entry,
        status=RescoringStatus.FAILED if failed else RescoringStatus.DONE,
        after=table_row_snapshot(table),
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
    messages = _notification(entry)
    if messages:
        transaction.on_commit(partial(_send, messages), robust=True)


def _send(messages: list[EmailMessage]) -> None:
    """The mails of a few entries, sent after their commit over one connection."""
    get_connection(fail_silently=True).send_messages(messages)


def _notification(entry: RescoringEntry) -> list[EmailMessage]:
    """The mail telling the BS's owner of the entry's before and after (none without an
    address)."""
    submission = entry.submission
    email = submission.owner.email
    if not email:
        return []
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
    return [
        EmailMessage(
            subject=f"[RAWSEEDS] “{submission.title}” {subject}",
            body=body,
            from_email=settings.DEFAULT_FROM_EMAIL,
            to=[email],
        )
    ]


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
    stale = lease_sweep(lease=RESCORING, exhausted=_out_of_attempts, send=entries_enqueue, now=now)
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
