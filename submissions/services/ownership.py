"""Who may change a BS, and in which state: the row lock that a change of an existing BS takes."""

from __future__ import annotations

from django.contrib.auth.models import AbstractBaseUser

from submissions.models import Status, Submission
from submissions.services.errors import SubmissionError, SubmissionPermissionError


def _check_owner(submission: Submission, user: AbstractBaseUser) -> None:
    if submission.owner_id != user.pk:
        raise SubmissionPermissionError()


def _check_draft(submission: Submission) -> None:
    if submission.status != Status.DRAFT:
        raise SubmissionError(
            f"the BS is {submission.status}: only a draft can be changed", code="not_draft"
        )


def locked_own(submission: Submission, user: AbstractBaseUser, *, draft: bool) -> Submission:
    """The BS's row under a lock (inside the caller's transaction), if `user` owns it and,
    with `draft`, it is still a draft."""
    # The BP instance and item 9's version come along, as the checks of a change read them;
    # only the BS's own row is locked (`of`), never the catalog's or the ground truth's,
    # which every other submission reads too.
    locked = (
        Submission.objects.select_related(
            "bp_instance__bp", "bp_instance__dataset__location", "mapping_gt_version__series"
        )
        .select_for_update(of=("self",))
        .get(pk=submission.pk)
    )
    _check_owner(locked, user)
    if draft:
        _check_draft(locked)
    return locked
