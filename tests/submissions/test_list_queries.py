"""Every list of BSs, page and API (mine, the reviewer's list of all, a BS's SLE runs), costs
the same queries for N and 3N rows (no N+1)."""

from __future__ import annotations

import itertools

import pytest
from django.core.files.base import ContentFile
from django.urls import reverse

from catalog.models import Dataset
from submissions.models import Item, LocalizationRun, Status, SubmissionFile
from tests.api.conftest import client_for
from tests.factories import ReviewerFactory, SubmissionFactory, UserFactory
from tests.list_queries import assert_flat_queries, html_count, json_rows

pytestmark = pytest.mark.django_db
_serial = itertools.count(1)
KINDS = (  # one of each state a list shows, in turn
    {"status": Status.DRAFT, "submitted_at": None},
    {"status": Status.QUEUED},
    {"status": Status.SCORED, "published": True},
    {"status": Status.SCORED, "published": False},
    {"status": Status.FAILED, "failure": "ATE: t.csv:1: no poses"},
)
SUBMITTED = KINDS[1:]  # what a reviewer lists: drafts are their owners' alone


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


def _bss(owner=None, *, kinds=KINDS):
    """Seeds BSs of every state (drafts with a file, so that what they lack is worked out)."""

    def seed(count: int) -> None:
        for _ in range(count):
            n = next(_serial)
            kind = kinds[n % len(kinds)]
            bs = SubmissionFactory(owner=owner or UserFactory(), title=f"qbs-{n}", **kind)
            if bs.status == Status.DRAFT:
                SubmissionFile.objects.create(
                    submission=bs,
                    item=Item.ALGORITHM,
                    file=ContentFile(b"an algorithm", name="algorithm.txt"),
                    original_name="algorithm.txt",
                    content_type="text/plain",
                    sha256=f"{n:064x}",
                    size=12,
                )

    return seed


def _runs(bs):
    def seed(count: int) -> None:
        dataset = Dataset.objects.filter(location=bs.bp_instance.dataset.location).first()
        for _ in range(count):
            n = next(_serial)
            LocalizationRun.objects.create(
                submission=bs,
                dataset=dataset,
                kidnap=1235676000.0 + n,
                file=ContentFile(b"1.0, 0, 0, 0\n", name="run.csv"),
                original_name=f"qrun-{n}.csv",
                sha256=f"{n:064x}",
                size=13,
            )

    return seed


def test_my_bss_page_lists_without_n_plus_1(client, django_assert_max_num_queries):
    owner = UserFactory()
    client.force_login(owner)
    assert_flat_queries(
        lambda: client.get(reverse("submissions:list")),
        _bss(owner),
        cap=10,
        listed=html_count(r"qbs-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_reviewers_list_lists_without_n_plus_1(client, django_assert_max_num_queries):
    client.force_login(ReviewerFactory())
    assert_flat_queries(
        lambda: client.get(reverse("submissions:review")),
        _bss(kinds=SUBMITTED),
        cap=10,
        listed=html_count(r'<tr id="bs-\d+"'),
        assert_max_num_queries=django_assert_max_num_queries,
    )


@pytest.mark.parametrize("who", ["anonymous", "reviewer", "mine"])
def test_the_solutions_endpoint_lists_without_n_plus_1(who, django_assert_max_num_queries):
    owner = UserFactory()
    user = {"anonymous": None, "reviewer": ReviewerFactory(), "mine": owner}[who]
    api = client_for(user)
    query = {"mine": "1"} if who == "mine" else {}
    kinds = {"anonymous": (KINDS[2],), "reviewer": SUBMITTED, "mine": KINDS}[who]
    assert_flat_queries(
        lambda: api.get("/api/v1/solutions/", query),
        _bss(owner if who == "mine" else None, kinds=kinds),
        cap=8,
        listed=json_rows,
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_runs_endpoint_lists_without_n_plus_1(django_assert_max_num_queries):
    owner = UserFactory()
    bs = SubmissionFactory(owner=owner, status=Status.DRAFT, submitted_at=None)
    api = client_for(owner)
    assert_flat_queries(
        lambda: api.get(f"/api/v1/solutions/{bs.pk}/runs/"),
        _runs(bs),
        cap=8,
        listed=json_rows,
        assert_max_num_queries=django_assert_max_num_queries,
    )
