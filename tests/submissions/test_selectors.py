"""The solution list (submissions.selectors.submissions_list): what the API's list and the
reviewer's list read, with one set of filters."""

from datetime import timedelta

import pytest
from django.utils import timezone

from catalog.models import BPInstance
from submissions.models import Status
from submissions.selectors import (
    SubmissionFilters,
    SubmittedOrder,
    SubmitterNotPublic,
    submissions_for_review,
    submissions_list,
)
from tests.factories import ReviewerFactory, SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db

STEREO = ("stereo", "Bovisa_2008-10-04")


@pytest.fixture
def world():
    """Two submitters' BSs in every state, created in one order and submitted in another."""
    ada, bob = UserFactory(username="ada"), UserFactory(username="bob")
    stereo = BPInstance.objects.get(bp__key=STEREO[0], dataset__key=STEREO[1])
    start = timezone.now() - timedelta(days=10)
    specs = [
        ("queued", ada, Status.QUEUED, False, None, 2),
        ("failed", bob, Status.FAILED, False, stereo, 0),
        ("hidden", bob, Status.SCORED, False, stereo, 3),
        ("published", ada, Status.SCORED, True, None, 1),
    ]
    out = {"ada": ada, "bob": bob}
    for name, owner, status, published, instance, day in specs:
        extra = {"bp_instance": instance} if instance is not None else {}
        out[name] = SubmissionFactory(
            owner=owner,
            status=status,
            published=published,
            title=f"{name} SLAM",
            submitted_at=start + timedelta(days=day),
            **extra,
        )
    out["draft"] = SubmissionFactory(owner=bob, status=Status.DRAFT, submitted_at=None)
    return out


FILTERS = [
    SubmissionFilters(),
    SubmissionFilters(status="hidden"),
    SubmissionFilters(status="scored"),
    SubmissionFilters(submitter=" BOB "),
    SubmissionFilters(bp=STEREO[0], dataset=STEREO[1]),
    SubmissionFilters(text="slam"),
]


@pytest.mark.parametrize("filters", FILTERS)
@pytest.mark.parametrize("order", list(SubmittedOrder))
def test_the_reviewers_list_is_the_solution_list_without_drafts(world, filters, order):
    reviewer = ReviewerFactory()
    SubmissionFactory(owner=reviewer, status=Status.DRAFT, submitted_at=None)

    listed = list(submissions_list(user=reviewer, filters=filters, order=order))

    assert listed
    assert list(submissions_for_review(user=reviewer, filters=filters, order=order)) == [
        submission for submission in listed if submission.status != Status.DRAFT
    ]


def test_a_reviewer_lists_their_own_drafts_too(world):
    reviewer = ReviewerFactory()
    draft = SubmissionFactory(owner=reviewer, status=Status.DRAFT, submitted_at=None)

    listed = submissions_list(user=reviewer, filters=SubmissionFilters())

    assert draft in listed and world["draft"] not in listed


def test_without_an_order_the_newest_created_comes_first(world):
    listed = submissions_list(user=ReviewerFactory(), filters=SubmissionFilters())

    names = ["published", "hidden", "failed", "queued"]
    assert list(listed) == [world[name] for name in names]


def test_mine_is_the_users_own_drafts_included(world):
    mine = submissions_list(user=world["bob"], filters=SubmissionFilters(), mine=True)

    assert list(mine) == [world[name] for name in ("draft", "hidden", "failed")]


def test_others_see_the_published_bss_and_their_own(world):
    listed = submissions_list(user=world["ada"], filters=SubmissionFilters(status="scored"))

    assert list(listed) == [world["published"]]


@pytest.mark.parametrize("submitter", ["bob", "  "])
def test_only_reviewers_list_by_submitter(world, submitter):
    with pytest.raises(SubmitterNotPublic):
        submissions_list(user=world["ada"], filters=SubmissionFilters(submitter=submitter))


def test_what_a_row_shows_comes_in_the_one_query_of_the_list(world, django_assert_num_queries):
    reviewer = ReviewerFactory()
    listed = submissions_list(user=reviewer, filters=SubmissionFilters())
    with django_assert_num_queries(1):
        rows = [
            (s.owner.get_username(), s.bp_instance.bp.key, s.bp_instance.dataset.location.key)
            for s in listed
        ]
    assert len(rows) == 4
