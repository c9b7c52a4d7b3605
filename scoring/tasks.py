"""Celery tasks: thin; they take ids, and the services do the work."""

from __future__ import annotations

from celery import shared_task
from celery.signals import worker_ready
from django.conf import settings


def _retry_delay(retries: int) -> int:
    return min(settings.SCORING_RETRY_DELAY_S * (retries + 1), 60)


@shared_task(
    bind=True,
    acks_late=True,
    reject_on_worker_lost=True,
    max_retries=None,  # the database attempt counter decides, not Celery
)
def score_submission(self, submission_id: int) -> None:
    from scoring.services import submission_score

    try:
        submission_score(submission_id=submission_id)
    except Exception as error:
        raise self.retry(exc=error, countdown=_retry_delay(self.request.retries)) from None


@shared_task(bind=True, acks_late=True, reject_on_worker_lost=True, max_retries=None)
def rescore_entries(self, entry_ids: list[int]) -> None:
    """A batch of re-scoring entries; a retry skips those already ended."""
    from scoring.rescoring import rescoring_run_entries

    try:
        rescoring_run_entries(entry_ids=entry_ids)
    except Exception as error:
        raise self.retry(exc=error, countdown=_retry_delay(self.request.retries)) from None


@shared_task(bind=True, acks_late=True, reject_on_worker_lost=True, max_retries=None)
def rescore_entry(self, entry_id: int) -> None:
    """One entry: what portals before batches sent, still in the queue after an upgrade."""
    from scoring.rescoring import rescoring_run_entries

    try:
        rescoring_run_entries(entry_ids=[entry_id])
    except Exception as error:
        raise self.retry(exc=error, countdown=_retry_delay(self.request.retries)) from None


@shared_task(acks_late=True)
def sweep_stuck_submissions() -> list[int]:
    from scoring.rescoring import rescoring_sweep
    from scoring.services import submissions_sweep

    return submissions_sweep() + rescoring_sweep()


@worker_ready.connect
def sweep_at_start(sender=None, **kwargs) -> None:
    """A worker that starts after a crash picks up what the crash left behind."""
    sweep_stuck_submissions.delay()


# A worker lost while drawing drops the message (no reject_on_worker_lost): drawing that kills
# its worker would otherwise come back for ever, and the page draws what is missing anyway.
@shared_task(acks_late=True)
def draw_charts(submission_id: int) -> None:
    """Draw the charts of a BS just scored, so that its page's first view need not. Nothing is
    retried: the page draws what is missing."""
    from scoring.drawn_charts import submission_charts_draw

    submission_charts_draw(submission_id=submission_id)
