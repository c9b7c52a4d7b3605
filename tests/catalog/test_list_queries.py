"""Every catalog list, page and API, costs the same queries for N and 3N rows (no N+1)."""

from __future__ import annotations

import itertools

import pytest
from django.urls import reverse

from catalog.models import BenchmarkProblem, BPInstance, Dataset, Location, SensorStream
from tests.list_queries import assert_flat_queries, html_count, json_rows

pytestmark = pytest.mark.django_db
_serial = itertools.count(1)


def _streams() -> list[SensorStream]:
    return list(SensorStream.objects.filter(key__in=["laser", "imu", "odometry"]))


def _bp() -> BenchmarkProblem:
    n = next(_serial)
    bp = BenchmarkProblem.objects.create(
        key=f"qbp-{n}",
        name=f"Query BP {n}",
        order=100 + n,
        mandatory_measures=["ate", "rec"],
        recommended_measures=["rpe"],
    )
    bp.sensor_streams.set(_streams())
    return bp


def _dataset(location: Location) -> Dataset:
    dataset = Dataset.objects.create(
        key=f"QDataset_{next(_serial)}",
        location=location,
        environment="indoor",
        pose_sources=["groundtruth"],
    )
    dataset.sensor_streams.set(_streams())
    return dataset


def _location() -> Location:
    n = next(_serial)
    return Location.objects.create(key=f"qloc-{n}", name=f"Query location {n}")


def _bps(count: int) -> None:
    dataset = Dataset.objects.order_by("key").first()
    for _ in range(count):
        BPInstance.objects.create(bp=_bp(), dataset=dataset)


def _datasets(count: int, location: Location | None = None) -> None:
    for _ in range(count):
        dataset = _dataset(location or _location())
        BPInstance.objects.create(bp=BenchmarkProblem.objects.get(key="laser"), dataset=dataset)


def _instances_of_bp(bp_key: str):
    return lambda count: _datasets(count)  # each new dataset gets an instance of `laser`


def _instances_on(dataset_key: str):
    def seed(count: int) -> None:
        dataset = Dataset.objects.get(key=dataset_key)
        for _ in range(count):
            BPInstance.objects.create(bp=_bp(), dataset=dataset)

    return seed


def _streams_of(dataset_key: str):
    def seed(count: int) -> None:
        dataset = Dataset.objects.get(key=dataset_key)
        for _ in range(count):
            n = next(_serial)
            dataset.sensor_streams.add(SensorStream.objects.create(key=f"qs-{n}", name=f"qs-{n}"))

    return seed


PAGES = {
    "bps": (lambda: reverse("catalog:bps"), _bps, r"qbp-\d+"),
    "datasets": (lambda: reverse("catalog:datasets"), _datasets, r"QDataset_\d+"),
    "instances of a BP": (
        lambda: reverse("catalog:bp", args=["laser"]),
        _instances_of_bp("laser"),
        r"QDataset_\d+",
    ),
    "instances on a dataset": (
        lambda: reverse("catalog:dataset", args=["Bicocca_2009-02-25b"]),
        _instances_on("Bicocca_2009-02-25b"),
        r"qbp-\d+",
    ),
    "sensor streams of a dataset": (
        lambda: reverse("catalog:dataset", args=["Bicocca_2009-02-25b"]),
        _streams_of("Bicocca_2009-02-25b"),
        r"qs-\d+",
    ),
    "datasets of a location": (
        lambda: reverse("catalog:location", args=["bicocca"]),
        lambda count: _datasets(count, Location.objects.get(key="bicocca")),
        r"QDataset_\d+",
    ),
}
ENDPOINTS = {
    "bps": ("/api/v1/bps/", _bps, json_rows),
    "datasets": ("/api/v1/datasets/", _datasets, json_rows),
    "instances": ("/api/v1/instances/", _datasets, json_rows),
    "instances of a BP": (
        "/api/v1/bps/laser/",
        _instances_of_bp("laser"),
        lambda a: len(a.json()["instances"]),
    ),
    "instances on a dataset": (
        "/api/v1/datasets/Bicocca_2009-02-25b/",
        _instances_on("Bicocca_2009-02-25b"),
        lambda a: len(a.json()["instances"]),
    ),
    "sensor streams of a dataset": (
        "/api/v1/datasets/Bicocca_2009-02-25b/",
        _streams_of("Bicocca_2009-02-25b"),
        lambda a: len(a.json()["sensor_streams"]),
    ),
}


# Not `page`: that name is Playwright's fixture, and a test asking for it is run among the
# browser tests (after their flush, without the catalog).
@pytest.mark.parametrize("listing", PAGES)
def test_a_catalog_page_lists_without_n_plus_1(listing, client, django_assert_max_num_queries):
    url, seed, row = PAGES[listing]
    assert_flat_queries(
        lambda: client.get(url()),
        seed,
        cap=12,
        listed=html_count(row),
        assert_max_num_queries=django_assert_max_num_queries,
    )


@pytest.mark.parametrize("endpoint", ENDPOINTS)
def test_a_catalog_endpoint_lists_without_n_plus_1(endpoint, client, django_assert_max_num_queries):
    url, seed, rows = ENDPOINTS[endpoint]
    assert_flat_queries(
        lambda: client.get(url),
        seed,
        cap=12,
        listed=rows,
        assert_max_num_queries=django_assert_max_num_queries,
    )
