"""Every list of the scoring app, page and API (the score table, its exports, the comparison's
candidates), costs the same queries for N and 3N rows (no N+1). The table page's own test with
30 and 300 rows is in test_score_table.py; these are the same rule for every list at once."""

from __future__ import annotations

import itertools
import json

import pytest
from django.http import HttpResponse
from django.http.response import HttpResponseBase
from django.urls import reverse

from tests.api.conftest import client_for
from tests.factories import ReviewerFactory
from tests.list_queries import assert_flat_queries, html_count
from tests.scoring.factories_table import scored_bs

pytestmark = pytest.mark.django_db
_serial = itertools.count(1)
BP, DATASET = "laser", "Bicocca_2009-02-25a"


def _scored(count: int) -> None:
    """Published and hidden BSs in turn, on one instance (so that the comparison offers them)."""
    for _ in range(count):
        n = next(_serial)
        scored_bs(title=f"qbs-{n}", bp=BP, dataset=DATASET, published=n % 2 == 0)


def _published(count: int) -> None:
    for _ in range(count):
        scored_bs(title=f"qbs-{next(_serial)}", bp=BP, dataset=DATASET)


def _whole(response: HttpResponseBase) -> HttpResponseBase:
    """The response read to its end (a streamed export reads its rows as it is sent: its
    queries are counted only then)."""
    if not response.streaming:
        return response
    return HttpResponse(response.getvalue(), status=response.status_code)


@pytest.mark.parametrize("who", ["anonymous", "reviewer"])
@pytest.mark.parametrize("query", [{}, {"group": ["dataset", "bp"]}, {"format": "csv"}])
def test_the_score_table_page_lists_without_n_plus_1(
    who, query, client, django_assert_max_num_queries
):
    if who == "reviewer":
        client.force_login(ReviewerFactory())
    assert_flat_queries(
        lambda: _whole(client.get(reverse("scoring:table"), query)),
        _scored if who == "reviewer" else _published,
        # 14: a signed-in user's page asks once whether they see more than the public rows
        # (scoring.score_table.visibility), which decides whether the cached table serves.
        cap=14,
        listed=html_count(r"qbs-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )


@pytest.mark.parametrize("who", ["anonymous", "reviewer"])
def test_the_table_endpoint_lists_without_n_plus_1(who, django_assert_max_num_queries):
    api = client_for(ReviewerFactory() if who == "reviewer" else None)

    def rows(answer) -> int:
        return len(json.loads(answer.content)["rows"])

    assert_flat_queries(
        lambda: api.get("/api/v1/table/"),
        _scored if who == "reviewer" else _published,
        cap=13,
        listed=rows,
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_comparison_offers_its_candidates_without_n_plus_1(
    client, django_assert_max_num_queries
):
    client.force_login(ReviewerFactory())
    assert_flat_queries(
        lambda: client.get(reverse("scoring:compare", args=[BP, DATASET])),
        _scored,
        cap=13,
        listed=html_count(r"qbs-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )
