"""Reads of the ground truth."""

from __future__ import annotations

from django.db.models import Count, Max, QuerySet

from catalog.models import Dataset, Location
from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from groundtruth.parsing import Parsed, parse


def version_content(version: GroundTruthVersion) -> bytes:
    with version.file.storage.open(version.file.name, "rb") as stored:
        return stored.read()


def version_parse(version: GroundTruthVersion) -> Parsed:
    """The engine's reading of a stored version (it was valid when stored)."""
    return parse(version.series.kind, version_content(version), name=version.original_name)


def series_current_version(series: GroundTruthSeries) -> GroundTruthVersion | None:
    return series.versions.order_by("-number").first()


def series_list(
    *, location: Location | None = None, dataset: Dataset | None = None
) -> QuerySet[GroundTruthSeries]:
    queryset = (
        GroundTruthSeries.objects.select_related("location", "dataset")
        .annotate(version_count=Count("versions"), current_number=Max("versions__number"))
        .order_by("kind", "location__key", "dataset__key", "source")
    )
    if location is not None:
        queryset = queryset.filter(location=location)
    if dataset is not None:
        queryset = queryset.filter(dataset=dataset)
    return queryset


def series_versions(series: GroundTruthSeries) -> QuerySet[GroundTruthVersion]:
    return series.versions.select_related("author").order_by("-number")
