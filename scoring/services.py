"""Scoring a BS on a worker, with nothing lost and nothing scored twice.

PostgreSQL holds the truth about every BS's state. A worker claims a BS under a row lock
(`queued` → `scoring`, one more attempt, a lease), computes every measure the BS has material
for against the current ground truth, and stores one `Score` per (measure, poseGT source, GT
versions, engine version): the unique constraint turns a second run into a no-op. A worker that
dies leaves its lease to run out; the periodic sweep then re-enqueues the BS, and a BS that used
up `SCORING_MAX_ATTEMPTS` ends as `failed` with a message. Celery is only the messenger.
"""

from __future__ import annotations

import io
import logging
from collections.abc import Callable
from dataclasses import dataclass, field
from datetime import timedelta

import numpy as np
from django.conf import settings
from django.core.files.base import ContentFile
from django.core.mail import send_mail
from django.db import IntegrityError, transaction
from django.db.models import Q
from django.utils import timezone

from catalog.models import Measure
from groundtruth.models import GroundTruthVersion
from scoring.engine import ENGINE_VERSION
from scoring.engine.align import RT, ScaleMode, fit_corners, usable_associations
from scoring.engine.ate import ate
from scoring.engine.errors import ScoringError
from scoring.engine.me import me
from scoring.engine.rec import rec
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.sle import LocalizationRun as EngineRun
from scoring.engine.sle import sle
from scoring.material import GroundTruth, Material, current_ground_truth, submission_material
from scoring.models import Score, gt_key_of
from scoring.table import table_entry_refresh
from submissions.models import FAILED_NEXT_STEP, Item, RTSource, Status, Submission

logger = logging.getLogger(__name__)

MANDATORY = (Measure.ATE, Measure.REC)


def scoring_enqueue(*, submission: Submission) -> None:
    """Give the BS a queue lease and send its scoring task once the transaction commits.

    If the broker is unreachable at that moment the BS stays `queued` in the database, the
    caller's commit stands (the submitter is told it is queued, as it is), and the queue lease
    is ended at once so that the next sweep sends the task again: nothing is lost, and it
    waits a sweep interval, not a whole queue lease.
    """
    lease = timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S)
    Submission.objects.filter(pk=submission.pk).update(lease_until=lease)
    submission.lease_until = lease
    submission_id = submission.pk

    def send() -> None:
        from scoring.tasks import score_submission

        try:
            score_submission.delay(submission_id)
        except Exception:
            logger.warning(
                "BS %s: scoring task not sent (broker unreachable?); the sweep sends it",
                submission_id,
                exc_info=True,
            )
            Submission.objects.filter(pk=submission_id, status=Status.QUEUED).update(
                lease_until=timezone.now()
            )

    transaction.on_commit(send, robust=True)


@dataclass
class Outcome:
    """What one scoring run produced: scores stored, measures that failed and why."""

    stored: list[Score] = field(default_factory=list)
    errors: dict[str, str] = field(default_factory=dict)


def _claim(submission_id: int) -> Submission | None:
    now = timezone.now()
    with transaction.atomic():
        submission = Submission.objects.select_for_update().filter(pk=submission_id).first()
        if submission is None:
            return None
        lease_over = submission.lease_until is None or submission.lease_until <= now
        claimable = submission.status == Status.QUEUED or (
            submission.status == Status.SCORING and lease_over
        )
        if not claimable:
            return None
        if submission.attempts >= settings.SCORING_MAX_ATTEMPTS:
            _fail(
                submission,
                f"scoring stopped after {submission.attempts} attempts: each one ended without "
                "a result (the worker died or ran out of time). The portal's staff have been "
                "told; your files are kept.",
            )
            return None
        submission.status = Status.SCORING
        submission.attempts += 1
        submission.lease_until = now + timedelta(seconds=settings.SCORING_LEASE_S)
        submission.current_measure = ""
        submission.save(
            update_fields=["status", "attempts", "lease_until", "current_measure", "updated_at"]
        )
        return submission


def _fail(submission: Submission, message: str) -> None:
    submission.status = Status.FAILED
    submission.failure = message
    submission.lease_until = None
    submission.current_measure = ""
    submission.save(
        update_fields=["status", "failure", "lease_until", "current_measure", "updated_at"]
    )
    owner_email = submission.owner.email
    title = submission.title
    if owner_email:
        transaction.on_commit(
            lambda: send_mail(
                subject=f"[RAWSEEDS] Scoring of “{title}” failed",
                message=f"Your Benchmark Solution “{title}” could not be scored:\n\n{message}"
                f"\n\n{FAILED_NEXT_STEP}\n",
                from_email=settings.DEFAULT_FROM_EMAIL,
                recipient_list=[owner_email],
                fail_silently=True,
            ),
            robust=True,
        )


def _heartbeat(submission: Submission, attempt: int, measure: str) -> bool:
    """Show progress and renew the lease; False when another worker took the BS over."""
    lease = timezone.now() + timedelta(seconds=settings.SCORING_LEASE_S)
    updated = Submission.objects.filter(
        pk=submission.pk, status=Status.SCORING, attempts=attempt
    ).update(current_measure=measure, lease_until=lease)
    return updated == 1


def _arrays_file(arrays: dict[str, np.ndarray]) -> ContentFile:
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return ContentFile(buffer.getvalue(), name="arrays.npz")


def _store(
    submission: Submission,
    measure: str,
    source: str,
    versions: list[GroundTruthVersion],
    *,
    headline: bool,
    compute: Callable[[], tuple[dict[str, object], dict[str, np.ndarray]]],
    outcome: Outcome,
) -> Score | None:
    key = gt_key_of(versions)
    identity = {
        "submission": submission,
        "measure": measure,
        "gt_source": source,
        "gt_key": key,
        "engine_version": ENGINE_VERSION,
    }
    existing = Score.objects.filter(**identity).first()
    if existing is not None:
        # Scored before against the same GT with the same engine: a no-op.
        if existing.error and headline:
            outcome.errors[measure] = existing.error
        return existing
    try:
        summary, arrays = compute()
        error = ""
    except ScoringError as failure:
        summary, arrays, error = None, {}, str(failure)
        if headline:  # a secondary poseGT source that the estimate misses fails nothing
            outcome.errors[measure] = error
    score = Score(**identity, headline=headline, summary=summary, error=error)
    stored_name = None
    try:
        with transaction.atomic():
            if arrays:
                score.arrays.save("arrays.npz", _arrays_file(arrays), save=False)
                stored_name = score.arrays.name
            score.save()
            score.gt_versions.set(versions)
    except IntegrityError:
        # Another worker stored the same score in the meantime: keep theirs.
        if stored_name:
            score.arrays.storage.delete(stored_name)
        return Score.objects.get(**identity)
    outcome.stored.append(score)
    return score


def _rt_of(submission: Submission) -> RT | None:
    if submission.rt_source == RTSource.VALUE:
        return RT(submission.rt_x, submission.rt_y, submission.rt_theta)
    return None


def score_measures(
    submission: Submission,
    material: Material,
    truth: GroundTruth,
    outcome: Outcome,
    step: Callable[[str], None],
) -> None:
    """Compute and store every measure the BS has material for, against `truth`.

    `step(measure)` is called before each measure: it shows progress and renews the caller's
    lease, and raises TakenOver when another worker has taken the work over.
    """
    scale = ScaleMode.KNOWN if submission.scale_known else ScaleMode.UNKNOWN
    has_map = material.has(Item.FEATURES) and material.has(Item.ASSOCIATIONS)

    # RT: a value, a fit to the corners (computed only if an ATE needs it), or a fit to each
    # poseGT source (inside ATE). Files are parsed only for the measures that are computed.
    rt = _rt_of(submission)
    corner_fit_versions: list[GroundTruthVersion] = []
    corner_fit_cache: dict[str, object] = {}

    def corner_fit():
        if "fit" not in corner_fit_cache:
            usable, dropped = usable_associations(material.associations, truth.corners())
            try:
                fit = fit_corners(material.features, truth.corners(), usable, scale=scale)
            except ScoringError as error:
                raise ScoringError(f"RT fit to the corners: {error}") from error
            corner_fit_cache["fit"], corner_fit_cache["dropped"] = fit, dropped
        return corner_fit_cache["fit"], corner_fit_cache["dropped"]

    if submission.rt_source == RTSource.FIT_CORNERS:
        if truth.corners_version is None or not has_map:
            outcome.errors[Measure.ATE] = (
                "an RT fitted to the corners needs the mappingGT, the features and the associations"
            )
        else:
            corner_fit_versions = [truth.corners_version]

    step(Measure.ATE)
    headline_rt: RT | None = None
    if Measure.ATE not in outcome.errors:
        if not truth.pose_versions:
            outcome.errors[Measure.ATE] = "the dataset has no poseGT yet"
        for source, version in truth.pose_versions.items():
            is_headline = source == truth.headline_source

            def compute_ate(source=source):
                applied, fit = rt, None
                if submission.rt_source == RTSource.FIT_CORNERS:
                    fit, dropped = corner_fit()
                    applied = fit.rt
                result = ate(material.trajectory, truth.pose(source), rt=applied, scale=scale)
                arrays = {
                    "t": result.t,
                    "errors": result.errors,
                    "estimate_xy": result.estimate_xy,
                    "ground_truth_xy": result.ground_truth_xy,
                }
                if result.rotation_errors is not None:
                    arrays["rotation_errors"] = result.rotation_errors
                summary = result.summary()
                if fit is not None:
                    details = fit.to_dict()
                    details.pop("rt")
                    summary["corner_fit"] = {**details, "dropped_associations": dropped}
                return summary, arrays

            score = _store(
                submission,
                Measure.ATE,
                source,
                [version, *corner_fit_versions],
                headline=is_headline,
                compute=compute_ate,
                outcome=outcome,
            )
            if is_headline and score is not None and score.ok:
                headline_rt = RT(**score.summary["rt"])

    step(Measure.RPE)
    relations_source = relations_version = None
    if truth.relations_version is not None:
        relations_version, relations_source = truth.relations_version, "relations"
    elif truth.headline_source and truth.pose(truth.headline_source).has_orientation:
        relations_version = truth.pose_versions[truth.headline_source]
        relations_source = truth.headline_source
    if relations_source is not None:
        rpe_scale = headline_rt.scale if headline_rt and not submission.scale_known else 1.0

        def compute_rpe():
            if relations_source == "relations":
                relations = truth.relations()
            else:
                relations = relations_from_ground_truth(truth.pose(relations_source))
            result = rpe(material.trajectory, relations, scale=rpe_scale)
            return result.summary(), {
                "t1": result.t1,
                "t2": result.t2,
                "translation_errors": result.translation_errors,
                "rotation_errors": result.rotation_errors,
            }

        _store(
            submission,
            Measure.RPE,
            relations_source,
            [relations_version],
            headline=True,
            compute=compute_rpe,
            outcome=outcome,
        )

    step(Measure.ME)
    if has_map:
        if truth.corners_version is None:
            outcome.errors[Measure.ME] = "the location has no mappingGT corner list yet"
        else:

            def compute_me():
                corners = truth.corners()
                usable, dropped_me = usable_associations(material.associations, corners)
                result = me(material.features, corners, usable, scale=scale)
                summary = result.summary()
                summary["dropped_associations"] = dropped_me
                return summary, {
                    "gt_a": result.gt_a,
                    "gt_b": result.gt_b,
                    "d_gt": result.d_gt,
                    "d": result.d,
                    "normalized": result.normalized_values,
                }

            _store(
                submission,
                Measure.ME,
                "",
                [truth.corners_version],
                headline=True,
                compute=compute_me,
                outcome=outcome,
            )

    step(Measure.SLE)
    if material.run_records and headline_rt is not None:
        _score_sle(submission, material, headline_rt, corner_fit_versions, outcome)

    step(Measure.REC)
    _store(
        submission,
        Measure.REC,
        "",
        [],
        headline=True,
        outcome=outcome,
        compute=lambda: _rec_arrays(material),
    )


def _rec_arrays(material: Material) -> tuple[dict[str, object], dict[str, np.ndarray]]:
    result = rec(material.rec)
    return result.summary(), {
        "t": result.t,
        "running_time": result.running_time,
        "fitted": result.fitted(result.t),
    }


def _score_sle(
    submission: Submission,
    material: Material,
    rt: RT,
    extra_versions: list[GroundTruthVersion],
    outcome: Outcome,
) -> None:
    """SLE over the runs; its GT key names every poseGT and kidnap set it depends on."""
    versions: list[GroundTruthVersion] = list(extra_versions)
    truths: dict[int, GroundTruth] = {}
    for record in material.run_records:
        if record.dataset_id not in truths:
            truths[record.dataset_id] = current_ground_truth(record.dataset)
        truth = truths[record.dataset_id]
        if truth.headline_source is None:
            outcome.errors[Measure.SLE] = f"{record.dataset.key} has no poseGT yet"
            return
        version = truth.pose_versions[truth.headline_source]
        if version not in versions:
            versions.append(version)
    location = submission.bp_instance.dataset.location
    localization = {
        d.pk: truths.get(d.pk) or current_ground_truth(d)
        for d in location.datasets.exclude(pk=submission.bp_instance.dataset_id)
    }
    for truth in localization.values():
        if truth.kidnaps_version is not None and truth.kidnaps_version not in versions:
            versions.append(truth.kidnaps_version)

    def runs() -> list[EngineRun]:
        return [
            EngineRun(
                kidnap=record.kidnap,
                trajectory=material.run_trajectory(record),
                ground_truth=truths[record.dataset_id].pose(
                    truths[record.dataset_id].headline_source
                ),
                dataset=record.dataset.key,
            )
            for record in material.run_records
        ]

    def compute_sle():
        expected = sum(truth.kidnap_count() for truth in localization.values())
        result = sle(runs(), rt=rt, runs_expected=expected or None)
        arrays = {"t": result.t, "errors": result.errors, "run": result.run_of_error}
        if result.rotation_errors is not None:
            arrays["rotation_errors"] = result.rotation_errors
        return result.summary(), arrays

    _store(
        submission, Measure.SLE, "", versions, headline=True, compute=compute_sle, outcome=outcome
    )


class TakenOver(Exception):
    """Another worker claimed the work after this one's lease ran out: stop quietly."""


def submission_score(*, submission_id: int) -> Outcome | None:
    """Score one BS (the body of the Celery task). Safe to run any number of times."""
    submission = _claim(submission_id)
    if submission is None:
        return None
    attempt = submission.attempts
    outcome = Outcome()
    try:
        material = submission_material(submission)
        truth = current_ground_truth(submission.bp_instance.dataset)

        def step(measure: str) -> None:
            if not _heartbeat(submission, attempt, measure):
                raise TakenOver()

        score_measures(submission, material, truth, outcome, step)
    except TakenOver:
        return None
    except ScoringError as error:
        outcome.errors["files"] = str(error)
    except Exception:
        _release(submission, attempt)
        raise
    try:
        _finish(submission, attempt, outcome)
    except Exception:
        _release(submission, attempt)  # the scores are stored: the next attempt finds them
        raise
    return outcome


def _release(submission: Submission, attempt: int) -> None:
    """An unexpected error: give the BS back to the queue for another attempt."""
    Submission.objects.filter(pk=submission.pk, status=Status.SCORING, attempts=attempt).update(
        status=Status.QUEUED,
        lease_until=timezone.now() + timedelta(seconds=settings.SCORING_QUEUE_LEASE_S),
        current_measure="",
    )


def _finish(submission: Submission, attempt: int, outcome: Outcome) -> None:
    with transaction.atomic():
        locked = Submission.objects.select_for_update().get(pk=submission.pk)
        if locked.status != Status.SCORING or locked.attempts != attempt:
            return  # another worker took over; its result stands
        mandatory_errors = {m: e for m, e in outcome.errors.items() if m in (*MANDATORY, "files")}
        if mandatory_errors:
            lines = [f"{m.upper()}: {e}" for m, e in outcome.errors.items()]
            _fail(locked, "\n".join(lines))
            table_entry_refresh(submission=locked)
            return
        locked.status = Status.SCORED
        locked.scored_at = timezone.now()
        locked.lease_until = None
        locked.current_measure = ""
        locked.failure = "\n".join(f"{m.upper()}: {e}" for m, e in outcome.errors.items())
        locked.save(
            update_fields=[
                "status",
                "scored_at",
                "lease_until",
                "current_measure",
                "failure",
                "updated_at",
            ]
        )
        table_entry_refresh(submission=locked)


def submissions_sweep(*, now=None) -> list[int]:
    """Re-enqueue every BS stuck in `queued` or `scoring` past its lease; returns their ids.

    Run at worker start and periodically (Celery beat). A BS out of attempts ends as failed.
    """
    now = now or timezone.now()
    swept: list[int] = []
    with transaction.atomic():
        stuck = (
            Submission.objects.select_for_update(skip_locked=True)
            .filter(Q(status__in=[Status.QUEUED, Status.SCORING]))
            .filter(Q(lease_until__lt=now) | Q(lease_until__isnull=True))
        )
        for submission in stuck:
            if submission.attempts >= settings.SCORING_MAX_ATTEMPTS:
                _fail(
                    submission,
                    f"scoring stopped after {submission.attempts} attempts: each one ended "
                    "without a result (the worker died or ran out of time). Your files are kept.",
                )
                continue
            submission.status = Status.QUEUED
            submission.save(update_fields=["status", "updated_at"])
            scoring_enqueue(submission=submission)
            swept.append(submission.pk)
    if swept:
        logger.info("swept %d stuck submission(s): %s", len(swept), swept)
    return swept
