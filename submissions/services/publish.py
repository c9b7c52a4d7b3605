"""Publishing a scored BS in the score table, or hiding it."""

from __future__ import annotations

from django.contrib.auth.models import AbstractBaseUser
from django.db import transaction
from django.utils import timezone

from submissions.models import Status, Submission
from submissions.services.errors import SubmissionError
from submissions.services.ownership import locked_own
from submissions.signals import submission_publication_changed, submission_publishing


def _admissibility_problem(submission: Submission) -> str | None:
    """The first reason a receiver of submission_publishing gives (scoring's: ATE and REC)."""
    answers = submission_publishing.send(sender=Submission, submission=submission)
    return next((problem for _, problem in answers if problem), None)


@transaction.atomic
def submission_publish(*, submission: Submission, user: AbstractBaseUser) -> Submission:
    """Show a scored BS in the score table; refused without its mandatory measures."""
    locked = locked_own(submission, user, draft=False)
    if locked.status != Status.SCORED:
        raise SubmissionError(
            f"only a scored BS can be published; this one is {locked.status}", code="not_scored"
        )
    problem = _admissibility_problem(locked)
    if problem:
        raise SubmissionError(f"not admissible: {problem}", code="not_admissible")
    locked.published = True
    locked.published_at = locked.published_at or timezone.now()
    locked.save(update_fields=["published", "published_at", "updated_at"])
    _table_publish(locked)
    return locked


def _table_publish(submission: Submission) -> None:
    # The table is scoring's read model: it follows.
    submission_publication_changed.send(sender=Submission, submission=submission)


@transaction.atomic
def submission_hide(*, submission: Submission, user: AbstractBaseUser) -> Submission:
    """Unpublish: D4.1 lets an author keep a BS out of the score table."""
    locked = locked_own(submission, user, draft=False)
    locked.published = False
    locked.save(update_fields=["published", "updated_at"])
    _table_publish(locked)
    return locked
