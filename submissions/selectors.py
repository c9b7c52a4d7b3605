"""Reads of Benchmark Solutions, with who may see what.

- a draft: its owner only (D4.1 drafts are private);
- a submitted BS that is not published (hidden): its owner, reviewers and curators;
- a published BS: everyone.

Lists (the reviewer's list, the API's) narrow what the user may see with one set of
`SubmissionFilters`; a listed BS's state is its `ListedStatus`.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import UTC, datetime, timedelta

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db import models
from django.db.models import F, Prefetch, Q, QuerySet
from django.utils import timezone

from portal.errors import DomainError
from portal.roles import is_reviewer
from submissions.models import LocalizationRun, Status, Submission, SubmissionFile


@dataclass(frozen=True)
class Quota:
    limit: int
    used: int
    remaining: int
    resets_at: datetime


def _day_start(now: datetime) -> datetime:
    return now.astimezone(UTC).replace(hour=0, minute=0, second=0, microsecond=0)


def quota_of(user: AbstractBaseUser, *, now: datetime | None = None) -> Quota:
    """Today's (UTC) submission quota of a user: SUBMISSION_QUOTA_PER_DAY BSs submitted
    today that did not fail (a BS whose scoring failed gives its place back)."""
    now = now or timezone.now()
    start = _day_start(now)
    used = (
        Submission.objects.filter(owner=user.pk, submitted_at__gte=start)
        .exclude(status__in=[Status.FAILED, Status.DRAFT])
        .count()
    )
    limit = settings.SUBMISSION_QUOTA_PER_DAY
    return Quota(
        limit=limit, used=used, remaining=max(0, limit - used), resets_at=start + timedelta(days=1)
    )


class SubmissionNotFound(DomainError):
    """No BS with that id that this user may see (the same answer whether it exists or not)."""

    code = "not_found"
    status = 404

    def __init__(self, pk: object) -> None:
        super().__init__("no such Benchmark Solution")
        self.pk = pk


class NotAReviewer(DomainError):
    """The reviewer's list is for reviewers and curators only."""

    code = "permission_denied"

    def __init__(self) -> None:
        super().__init__("the reviewer's list is for reviewers and curators")


class SubmitterNotPublic(DomainError):
    """Who submitted a BS is not public: only reviewers and curators list BSs by submitter."""

    code = "invalid_parameter"
    field = "submitter"

    def __init__(self) -> None:
        super().__init__("submitter: only reviewers and curators list BSs by submitter")


class ListedStatus(models.TextChoices):
    """A BS's state as lists show it: its Status, with a scored BS told apart by whether its
    owner published it (hidden BSs are the ones only reviewers, curators and the owner see)."""

    DRAFT = Status.DRAFT.value, "draft"
    QUEUED = Status.QUEUED.value, "queued"
    SCORING = Status.SCORING.value, "scoring"
    SCORED = Status.SCORED.value, "scored (hidden or published)"
    FAILED = Status.FAILED.value, "failed"
    HIDDEN = "hidden", "hidden (scored, not published)"
    PUBLISHED = "published", "published"


_LISTED_CONDITIONS = {
    ListedStatus.HIDDEN: Q(status=Status.SCORED, published=False),
    ListedStatus.PUBLISHED: Q(published=True),
}


class SubmittedOrder(models.TextChoices):
    NEWEST = "-submitted", "newest submitted first"
    OLDEST = "submitted", "oldest submitted first"


@dataclass(frozen=True, kw_only=True)
class SubmissionFilters:
    """What a list is narrowed to; an empty field narrows nothing.

    status: a ListedStatus value; bp, dataset: keys; submitter: a username (any case);
    text: found (any case) in the title or among the authors."""

    status: str = ""
    bp: str = ""
    dataset: str = ""
    submitter: str = ""
    text: str = ""


def submissions_filter(
    queryset: QuerySet[Submission], *, filters: SubmissionFilters
) -> QuerySet[Submission]:
    if filters.status:
        status = ListedStatus(filters.status)
        queryset = queryset.filter(_LISTED_CONDITIONS.get(status, Q(status=status.value)))
    if filters.bp:
        queryset = queryset.filter(bp_instance__bp__key=filters.bp)
    if filters.dataset:
        queryset = queryset.filter(bp_instance__dataset__key=filters.dataset)
    submitter = filters.submitter.strip()
    if submitter:
        queryset = queryset.filter(owner__username__iexact=submitter)
    text = filters.text.strip()
    if text:
        # authors is a JSON list: its icontains looks into the list's text, every name at once.
        queryset = queryset.filter(Q(title__icontains=text) | Q(authors__icontains=text))
    return queryset


def submissions_order(
    queryset: QuerySet[Submission], *, order: SubmittedOrder
) -> QuerySet[Submission]:
    submitted = F("submitted_at")
    if order == SubmittedOrder.OLDEST:
        return queryset.order_by(submitted.asc(nulls_last=True), "pk")
    return queryset.order_by(submitted.desc(nulls_last=True), "-pk")


def submissions_list(
    *,
    user: AbstractBaseUser | AnonymousUser,
    filters: SubmissionFilters,
    order: SubmittedOrder | None = None,
    mine: bool = False,
) -> QuerySet[Submission]:
    """The BSs `user` may see (with `mine`, only their own, drafts included), narrowed by
    `filters`, by `order` or else newest created first; each with what a list row shows (its
    owner, BP, dataset and location) in the same query.

    SubmitterNotPublic if a user who is no reviewer asks by submitter, whatever the answer.
    """
    if filters.submitter and not is_reviewer(user):
        raise SubmitterNotPublic()
    queryset = submissions_of(user) if mine else submissions_visible_to(user)
    queryset = submissions_filter(queryset, filters=filters).select_related(
        "owner", "bp_instance__bp", "bp_instance__dataset__location"
    )
    if order is None:
        return queryset.order_by("-created_at", "-pk")
    return submissions_order(queryset, order=order)


def submissions_for_review(
    *,
    user: AbstractBaseUser | AnonymousUser,
    filters: SubmissionFilters,
    order: SubmittedOrder = SubmittedOrder.NEWEST,
) -> QuerySet[Submission]:
    """Every submitted BS (queued, scoring, scored hidden or published, failed) of every
    submitter, filtered: the reviewer's list, `submissions_list` without drafts. Drafts are
    their owners' alone, a reviewer's own included (those are on their own list)."""
    if not is_reviewer(user):
        raise NotAReviewer()
    listed = submissions_list(user=user, filters=filters, order=order)
    return listed.exclude(status=Status.DRAFT)


def listed_status_of(submission: Submission) -> ListedStatus:
    if submission.status == Status.SCORED:
        return ListedStatus.PUBLISHED if submission.published else ListedStatus.HIDDEN
    return ListedStatus(submission.status)


def submissions_visible_to(user: AbstractBaseUser | AnonymousUser) -> QuerySet[Submission]:
    queryset = Submission.objects.select_related(
        "owner", "bp_instance__bp", "bp_instance__dataset__location"
    )
    if is_reviewer(user):
        return queryset.filter(~Q(status=Status.DRAFT) | Q(owner=user.pk))
    if user.is_authenticated:
        return queryset.filter(Q(published=True) | Q(owner=user.pk))
    return queryset.filter(published=True)


def submission_get(*, user: AbstractBaseUser | AnonymousUser, pk: int) -> Submission:
    # Item 9 comes along: the BS's page and its API answer both name its version.
    queryset = submissions_visible_to(user).select_related("mapping_gt_version")
    submission = queryset.filter(pk=pk).first()
    if submission is None:
        raise SubmissionNotFound(pk)
    return submission


def submissions_of(user: AbstractBaseUser) -> QuerySet[Submission]:
    return (
        Submission.objects.filter(owner=user.pk)
        .select_related("bp_instance__bp", "bp_instance__dataset")
        .order_by("-updated_at")
    )


def submissions_listed_of(user: AbstractBaseUser) -> QuerySet[Submission]:
    """`submissions_of` with what the list works out of each draft (what it still lacks:
    `missing_items`) fetched for all of them at once."""
    return submissions_of(user).prefetch_related(
        Prefetch("files", queryset=SubmissionFile.objects.only("pk", "submission_id", "item")),
        Prefetch("localization_runs", queryset=LocalizationRun.objects.only("pk", "submission_id")),
    )


def can_change(user: AbstractBaseUser | AnonymousUser, submission: Submission) -> bool:
    return bool(user.is_authenticated and submission.owner_id == user.pk)
