"""GET /api/v1/solutions/ for a reviewer: every submitted BS of every submitter, with the
reviewer's list's filters (status hidden / published, submitter, text, order)."""

import re
from datetime import timedelta

import pytest
from django.urls import reverse
from django.utils import timezone

from submissions.models import Status
from tests.api.conftest import client_for, error_of
from tests.factories import CuratorFactory, ReviewerFactory, SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db

URL = reverse("api:solutions")


@pytest.fixture
def bss():
    ada, bob = UserFactory(username="ada"), UserFactory(username="bob")
    start = timezone.now() - timedelta(days=10)
    # Made in one order, submitted in another: the order by submission is not the default's.
    specs = {
        "queued": (ada, Status.QUEUED, False, ["Ada Lovelace"], 2),
        "failed": (bob, Status.FAILED, False, ["Grace Hopper"], 0),
        "hidden": (bob, Status.SCORED, False, ["Bob Babbage"], 3),
        "published": (ada, Status.SCORED, True, ["Ada Lovelace", "Grace Hopper"], 1),
    }
    out = {
        name: SubmissionFactory(
            owner=owner,
            status=status,
            published=published,
            authors=authors,
            title=f"{name} SLAM",
            submitted_at=start + timedelta(days=day),
        )
        for name, (owner, status, published, authors, day) in specs.items()
    }
    out["draft"] = SubmissionFactory(owner=bob, status=Status.DRAFT, submitted_at=None)
    return out


def _ids(response) -> list[int]:
    assert response.status_code == 200, response.content
    return [row["id"] for row in response.json()["results"]]


def _pks(bss, *names):
    return [bss[name].pk for name in names]


def test_a_reviewer_gets_every_submitted_bs_of_others_and_no_draft(bss):
    api = client_for(ReviewerFactory())
    got = _ids(api.get(URL, {"order": "-submitted"}))
    assert got == _pks(bss, "hidden", "queued", "published", "failed")


@pytest.mark.parametrize(
    ("params", "expected"),
    [
        ({"status": "hidden"}, ["hidden"]),
        ({"status": "published"}, ["published"]),
        ({"status": "scored"}, ["hidden", "published"]),
        ({"status": "failed"}, ["failed"]),
        ({"submitter": "Bob"}, ["hidden", "failed"]),
        ({"q": "grace"}, ["published", "failed"]),
        ({"q": "queued sl"}, ["queued"]),
        ({"order": "submitted"}, ["failed", "published", "queued", "hidden"]),
    ],
)
def test_the_reviewers_filters(bss, params, expected):
    api = client_for(CuratorFactory())
    assert _ids(api.get(URL, {"order": "-submitted", **params})) == _pks(bss, *expected)


def test_a_submitter_sees_published_bss_and_may_not_ask_by_submitter(bss):
    ada = bss["queued"].owner
    api = client_for(ada)
    assert sorted(_ids(api.get(URL))) == sorted(_pks(bss, "queued", "published"))
    assert _ids(api.get(URL, {"status": "hidden"})) == []
    refused = api.get(URL, {"submitter": "bob"})
    assert refused.status_code == 400
    error = error_of(refused)
    assert (error["code"], error["field"]) == ("invalid_parameter", "submitter")
    assert error["message"] == "submitter: only reviewers and curators list BSs by submitter"


def test_an_unknown_status_or_order_is_named(bss):
    api = client_for(ReviewerFactory())
    for name, value in (("status", "secret"), ("order", "title")):
        response = api.get(URL, {name: value})
        assert response.status_code == 400
        error = error_of(response)
        assert error["field"] == name and repr(value) in error["message"]
        assert "hidden" in error["message"] or "submitted" in error["message"]


REVIEW_PAGE = reverse("submissions:review")


@pytest.mark.parametrize(
    "params",
    [
        {},
        {"status": "hidden"},
        {"status": "scored", "order": "submitted"},
        {"submitter": "bob"},
        {"q": "grace"},
    ],
)
def test_the_api_lists_what_the_reviewers_page_lists(bss, client, params):
    reviewer = ReviewerFactory()
    client.force_login(reviewer)
    page = client.get(REVIEW_PAGE, params).content.decode()
    listed = [int(pk) for pk in re.findall(r'<tr id="bs-(\d+)"', page)]

    # The page's default order is the newest submitted first; a reviewer without drafts.
    got = _ids(client_for(reviewer).get(URL, {"order": "-submitted", **params}))

    assert got == listed and listed


@pytest.mark.parametrize("who", ["anonymous", "submitter", "reviewer", "mine"])
def test_the_list_takes_a_bounded_number_of_queries(who, django_assert_max_num_queries):
    owners = UserFactory.create_batch(3)
    for i in range(60):
        SubmissionFactory(owner=owners[i % 3], status=Status.SCORED, published=i % 2 == 0)
    user = {"anonymous": None, "reviewer": ReviewerFactory()}.get(who, owners[0])
    api = client_for(user)
    query = {"mine": "1"} if who == "mine" else {}

    with django_assert_max_num_queries(6):
        response = api.get(URL, {"size": 200, **query})

    assert response.status_code == 200 and response.json()["count"] >= 20
