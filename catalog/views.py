"""Read-only catalog pages: open to everyone, as the benchmark itself is public."""

from django.http import HttpRequest, HttpResponse
from django.shortcuts import get_object_or_404, render
from django.views.decorators.http import require_safe

from catalog import selectors
from catalog.models import BenchmarkProblem, BPInstance, Dataset, Location, PoseSource
from catalog.requirements import bp_need_rows
from groundtruth.models import GroundTruthKind
from groundtruth.selectors import series_list

DATASET_KINDS = [(k.value, k.label) for k in GroundTruthKind if k != GroundTruthKind.CORNERS]


@require_safe
def bp_index(request: HttpRequest) -> HttpResponse:
    return render(request, "catalog/bp_index.html", {"bps": selectors.bp_list()})


@require_safe
def bp_detail(request: HttpRequest, key: str) -> HttpResponse:
    bp = get_object_or_404(BenchmarkProblem.objects.prefetch_related("sensor_streams"), key=key)
    return render(
        request,
        "catalog/bp_detail.html",
        {"bp": bp, "instances": selectors.bp_instances(bp), "need_rows": bp_need_rows(bp)},
    )


@require_safe
def dataset_index(request: HttpRequest) -> HttpResponse:
    return render(request, "catalog/dataset_index.html", {"datasets": selectors.dataset_list()})


@require_safe
def dataset_detail(request: HttpRequest, key: str) -> HttpResponse:
    dataset = get_object_or_404(
        Dataset.objects.select_related("location").prefetch_related("sensor_streams"), key=key
    )
    return render(
        request,
        "catalog/dataset_detail.html",
        {
            "dataset": dataset,
            "components": selectors.dataset_components(dataset) if dataset.multirobot else [],
            "instances": selectors.dataset_instances(dataset),
            "series": series_list(dataset=dataset),
            "create_kinds": DATASET_KINDS,
            "pose_sources": PoseSource.choices,
        },
    )


@require_safe
def location_detail(request: HttpRequest, key: str) -> HttpResponse:
    location = get_object_or_404(Location, key=key)
    return render(
        request,
        "catalog/location_detail.html",
        {
            "location": location,
            "datasets": selectors.location_datasets(location),
            "series": series_list(location=location),
            "create_kinds": [(GroundTruthKind.CORNERS.value, GroundTruthKind.CORNERS.label)],
        },
    )


@require_safe
def instance_detail(request: HttpRequest, bp: str, dataset: str) -> HttpResponse:
    instance = get_object_or_404(
        BPInstance.objects.select_related("bp", "dataset__location"),
        bp__key=bp,
        dataset__key=dataset,
    )
    return render(
        request,
        "catalog/instance_detail.html",
        {"instance": instance, "series": series_list(dataset=instance.dataset)},
    )
