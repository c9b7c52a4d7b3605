"""Scoring a BS on a worker, with nothing lost and nothing scored twice.

PostgreSQL holds the truth about every BS's state. A worker claims a BS under a row lock
(`queued` → `scoring`, one more attempt, a lease: `scoring.lease`), computes every measure the
BS has material for against the current ground truth (`scoring.measuring`), and stores one
`Score` per (measure, poseGT source, GT versions, engine version): the unique constraint turns a
second run into a no-op. A worker that dies leaves its lease to run out; the periodic sweep then
re-enqueues the BS, and a BS that used up `SCORING_MAX_ATTEMPTS` ends as `failed` with a
message. Celery is only the messenger.
"""

from __future__ import annotations

import logging
from datetime import timedelta
from functools import partial

from django.conf import settings
from django.core.mail import mail_admins, send_mail
from django.db import transaction
from django.utils import timezone

from scoring.admissibility import mandatory_measures_of
from scoring.engine.errors import ScoringError
from scoring.lease import Hold, Lease, TakenOver, lease_claim, lease_end, lease_sweep
from scoring.material import current_ground_truth, submission_material
from scoring.measuring import Outcome, score_measures
from scoring.table import table_entry_refresh
from submissions.models import FAILED_NEXT_STEP, Status, Submission

logger = logging.getLogger(__name__)

SCORING = Lease(
    model=Submission,
    waiting=Status.QUEUED,
    running=Status.SCORING,
    step_field="current_measure",
    cleared={"current_measure": ""},
    stamped=("updated_at",),
)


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
    transaction.on_commit(partial(_send_tasks, [submission.pk]), robust=True)


def _send_tasks(submission_ids: list[int]) -> None:
    from scoring.tasks import score_submission

    for submission_id in submission_ids:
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


def _fail(submission: Submission, message: str) -> None:
    lease_end(lease=SCORING, row=submission, status=Status.FAILED, failure=message)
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


def _out_of_attempts(submission: Submission) -> None:
    """End a BS whose every attempt died or ran out of time, and tell the staff after the
    commit: a worker that dies again and again is theirs to look at, not the submitter's."""
    last_step = submission.current_measure  # where the last attempt was seen: _fail clears it
    staff = (
        "The portal's staff have been told; your files are kept."
        if settings.ADMINS
        else "Your files are kept; ask the curators."
    )
    _fail(
        submission,
        f"scoring stopped after {submission.attempts} attempts: each one ended without "
        f"a result (the worker died or ran out of time). {staff}",
    )
    if settings.ADMINS:
        report = _out_of_attempts_report(submission, last_step=last_step)
        transaction.on_commit(
            lambda: mail_admins(
                subject=f"BS {submission.pk} ran out of scoring attempts",
                message=report,
                fail_silently=True,
            ),
            robust=True,
        )


def _out_of_attempts_report(submission: Submission, *, last_step: str) -> str:
    owner = submission.owner
    return (
        f"Benchmark Solution {submission.pk}, “{submission.title}”\n"
        f"Owner: {owner.get_username()} <{owner.email or 'no mail address'}>\n"
        f"Attempts: {submission.attempts} of {settings.SCORING_MAX_ATTEMPTS}\n"
        f"Last step seen: {last_step or 'none (the attempt died before its first measure)'}\n"
        f"Last failure: {submission.failure}\n\n"
        "It is failed and its files are kept; the workers' logs say why the attempts ended.\n"
    )


def submission_score(*, submission_id: int) -> Outcome | None:
    """Score one BS (the body of the Celery task). Safe to run any number of times."""
    hold = lease_claim(lease=SCORING, pk=submission_id, exhausted=_out_of_attempts)
    if hold is None:
        return None
    submission = hold.row
    outcome = Outcome()
    try:
        material = submission_material(submission)
        truth = current_ground_truth(submission.bp_instance.dataset)
        score_measures(
            submission=submission, material=material, truth=truth, outcome=outcome, step=hold.renew
        )
    except TakenOver:
        return None
    except ScoringError as error:
        outcome.errors["files"] = str(error)
    except Exception:
        hold.release()
        raise
    try:
        _finish(hold, outcome)
    except Exception:
        hold.release()  # the scores are stored: the next attempt finds them
        raise
    return outcome


def _finish(hold: Hold, outcome: Outcome) -> None:
    hold.finish(partial(_end, outcome=outcome))


def _end(locked: Submission, *, outcome: Outcome) -> None:
    if outcome.failed((*mandatory_measures_of(locked.bp_instance), "files")):
        _fail(locked, outcome.message())
    else:
        lease_end(
            lease=SCORING,
            row=locked,
            status=Status.SCORED,
            scored_at=timezone.now(),
            failure=outcome.message(),
        )
    table_entry_refresh(submission=locked)
    transaction.on_commit(partial(_send_draw_charts, locked.pk), robust=True)


def _send_draw_charts(submission_id: int) -> None:
    """Have a worker draw the BS's charts now that its scores are committed, so that its
    page's first view reads them (`scoring.drawn_charts`)."""
    from scoring.tasks import draw_charts

    try:
        draw_charts.delay(submission_id)
    except Exception:
        # Not lost: the page draws the charts it does not find stored.
        logger.warning("BS %s: charts task not sent", submission_id, exc_info=True)


def submissions_sweep(*, now=None) -> list[int]:
    """Re-enqueue every BS stuck in `queued` or `scoring` past its lease; returns their ids.

    Run at worker start and periodically (Celery beat). A BS out of attempts ends as failed.
    """
    swept = lease_sweep(lease=SCORING, exhausted=_out_of_attempts, send=_send_tasks, now=now)
    if swept:
        logger.info("swept %d stuck submission(s): %s", len(swept), swept)
    return swept
