"""Every ground-truth list, page and API (series, a series' versions), costs the same queries
for N and 3N rows (no N+1)."""

from __future__ import annotations

import itertools

import pytest
from django.urls import reverse

from catalog.models import Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from scoring.models import Rescoring
from tests.factories import CuratorFactory
from tests.list_queries import assert_flat_queries, html_count, json_rows

pytestmark = pytest.mark.django_db
_serial = itertools.count(1)


def _version(series: GroundTruthSeries, number: int) -> GroundTruthVersion:
    n = next(_serial)
    version = GroundTruthVersion.objects.create(
        series=series,
        number=number,
        file=f"ground-truth/corners/{series.pk}/v{number}.txt",
        original_name="corners.txt",
        sha256=f"{n:064x}",
        size=10,
        rows=4,
        author=CuratorFactory(username=f"qcurator-{n}"),
        author_name=f"qauthor-{n}",
        justification="" if number == 1 else f"amendment {n}",
    )
    Rescoring.objects.create(version=version, total=0)  # what a list must not fetch one by one
    return version


def _series(count: int) -> None:
    for _ in range(count):
        n = next(_serial)
        location = Location.objects.create(key=f"qloc-{n}", name=f"qloc-{n}")
        series = GroundTruthSeries.objects.create(kind=GroundTruthKind.CORNERS, location=location)
        _version(series, 1)


@pytest.fixture
def series():
    return GroundTruthSeries.objects.create(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="bicocca")
    )


def _versions_of(series: GroundTruthSeries):
    def seed(count: int) -> None:
        first = series.versions.count() + 1
        for number in range(first, first + count):
            _version(series, number)

    return seed


def test_the_series_page_lists_without_n_plus_1(client, django_assert_max_num_queries):
    assert_flat_queries(
        lambda: client.get(reverse("groundtruth:index")),
        _series,
        cap=8,
        listed=html_count(r"qloc-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_a_series_page_lists_its_versions_without_n_plus_1(
    series, client, django_assert_max_num_queries
):
    assert_flat_queries(
        lambda: client.get(reverse("groundtruth:series", args=[series.pk])),
        _versions_of(series),
        cap=8,
        listed=html_count(r"qauthor-\d+"),
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_the_series_endpoint_lists_without_n_plus_1(client, django_assert_max_num_queries):
    assert_flat_queries(
        lambda: client.get("/api/v1/ground-truth/series/"),
        _series,
        cap=8,
        listed=json_rows,
        assert_max_num_queries=django_assert_max_num_queries,
    )


def test_a_series_endpoint_lists_its_versions_without_n_plus_1(
    series, client, django_assert_max_num_queries
):
    def versions(answer) -> int:
        listed = answer.json()["versions"]
        assert all(version["rescoring"] is not None for version in listed)
        return len(listed)

    assert_flat_queries(
        lambda: client.get(f"/api/v1/ground-truth/series/{series.pk}/"),
        _versions_of(series),
        cap=8,
        listed=versions,
        assert_max_num_queries=django_assert_max_num_queries,
    )
