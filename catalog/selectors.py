"""Reads of the benchmark catalog."""

from __future__ import annotations

from django.db.models import Count, Prefetch, QuerySet

from catalog.models import BenchmarkProblem, BPInstance, Dataset, DatasetComponent, Location


def catalog_overview() -> dict[str, object]:
    return {
        "locations": Location.objects.annotate(dataset_count=Count("datasets")),
        "bps": BenchmarkProblem.objects.annotate(instance_count=Count("instances")),
        "dataset_count": Dataset.objects.count(),
        "instance_count": BPInstance.objects.count(),
    }


def bp_list() -> QuerySet[BenchmarkProblem]:
    # An annotated query drops the model's ordering: give it back explicitly.
    return (
        BenchmarkProblem.objects.prefetch_related("sensor_streams")
        .annotate(instance_count=Count("instances"))
        .order_by("order", "key")
    )


def bp_instances(bp: BenchmarkProblem) -> QuerySet[BPInstance]:
    return bp.instances.select_related("dataset__location").order_by("dataset__key")


def dataset_list() -> QuerySet[Dataset]:
    return Dataset.objects.select_related("location").prefetch_related(
        "sensor_streams",
        Prefetch(
            "components",
            queryset=DatasetComponent.objects.select_related("dataset").order_by("order"),
        ),
    )


def dataset_instances(dataset: Dataset) -> QuerySet[BPInstance]:
    return dataset.bp_instances.select_related("bp").order_by("bp__order")


def location_datasets(location: Location) -> QuerySet[Dataset]:
    return location.datasets.prefetch_related(Prefetch("sensor_streams")).order_by("key")


def multirobot_datasets() -> QuerySet[Dataset]:
    """The multi-robot datasets with their components, newest verdicts as stored."""
    return (
        Dataset.objects.filter(multirobot=True)
        .select_related("location")
        .prefetch_related(
            Prefetch("components", queryset=DatasetComponent.objects.select_related("dataset"))
        )
        .order_by("key")
    )


def dataset_components(dataset: Dataset) -> QuerySet[DatasetComponent]:
    return dataset.components.select_related("dataset").order_by("order")
