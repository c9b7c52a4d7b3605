"""Reads of Benchmark Solutions, with who may see what.

- a draft: its owner only (D4.1 drafts are private);
- a submitted BS that is not published (hidden): its owner, reviewers and curators;
- a published BS: everyone.
"""

from __future__ import annotations

from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db.models import Q, QuerySet

from portal.roles import is_reviewer
from submissions.models import Status, Submission


class SubmissionNotFound(Exception):
    """No BS with that id that this user may see (the same answer whether it exists or not)."""


def submissions_visible_to(user: AbstractBaseUser | AnonymousUser) -> QuerySet[Submission]:
    queryset = Submission.objects.select_related("owner", "bp_instance__bp", "bp_instance__dataset")
    if is_reviewer(user):
        return queryset.filter(~Q(status=Status.DRAFT) | Q(owner=user.pk))
    if user.is_authenticated:
        return queryset.filter(Q(published=True) | Q(owner=user.pk))
    return queryset.filter(published=True)


def submission_get(*, user: AbstractBaseUser | AnonymousUser, pk: int) -> Submission:
    submission = submissions_visible_to(user).filter(pk=pk).first()
    if submission is None:
        raise SubmissionNotFound(pk)
    return submission


def submissions_of(user: AbstractBaseUser) -> QuerySet[Submission]:
    return (
        Submission.objects.filter(owner=user.pk)
        .select_related("bp_instance__bp", "bp_instance__dataset")
        .order_by("-updated_at")
    )


def can_change(user: AbstractBaseUser | AnonymousUser, submission: Submission) -> bool:
    return bool(user.is_authenticated and submission.owner_id == user.pk)
