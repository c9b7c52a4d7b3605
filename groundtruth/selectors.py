"""Reads of the ground truth."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from django.db.models import Count, Max, OuterRef, QuerySet, Subquery

from catalog.models import POSE_SOURCE_PRIORITY, Dataset, DatasetComponent, Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.parsing import Parsed, parse
from portal.stored import stored_bytes
from scoring.engine.data import Trajectory
from scoring.engine.timespan import PoseCover, Span

# How messages name a poseGT source (PoseSource's labels are sentences).
POSE_SOURCE_NAMES = {"groundtruth": "GROUNDTRUTH", "gps": "RTK-GPS", "extended": "GT-extended"}


def version_content(version: GroundTruthVersion) -> bytes:
    return stored_bytes(version.file)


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


def _pose_cover(source: str, version: GroundTruthVersion) -> PoseCover | None:
    summary = version.summary or {}
    if "start" not in summary or "end" not in summary:
        return None
    span = Span(float(summary["start"]), float(summary["end"]))
    # Versions whose file was gone at the back-fill have no segments: their whole span
    # stands in, which only ever lets more through.
    segments = summary.get("segments") or [[span.start, span.end, summary.get("poses", 2)]]
    return PoseCover(
        source=source,
        label=POSE_SOURCE_NAMES.get(source, source),
        span=span,
        segments=tuple((float(a), float(b), int(n)) for a, b, n in segments),
    )


def dataset_pose_covers(dataset: Dataset) -> list[PoseCover]:
    """The current poseGT version of each of the dataset's sources, headline first.

    Read from the versions' stored summaries (groundtruth.parsing.summarize): no file is
    parsed. The order is POSE_SOURCE_PRIORITY's, so the first is the source the mandatory
    ATE is scored against, as scoring.material.GroundTruth chooses it.
    """
    # Each source's current version in one query (a submission reads them twice).
    current = (
        GroundTruthVersion.objects.filter(series=OuterRef("series"))
        .order_by("-number")
        .values("number")[:1]
    )
    versions = {
        version.series.source: version
        for version in GroundTruthVersion.objects.filter(
            series__dataset=dataset, series__kind=GroundTruthKind.POSE, number=Subquery(current)
        ).select_related("series")
        if version.series.source in dataset.pose_sources
    }
    covers = []
    for source in POSE_SOURCE_PRIORITY:
        if source.value in versions:
            cover = _pose_cover(source.value, versions[source.value])
            if cover is not None:
                covers.append(cover)
    return covers


def dataset_time_span(dataset: Dataset) -> Span | None:
    """The dataset's time span (Unix s): from the first to the last pose of its poseGTs."""
    return Span.union([cover.span for cover in dataset_pose_covers(dataset)])


def location_has_corners(location: Location) -> bool:
    series = GroundTruthSeries.objects.filter(location=location, kind=GroundTruthKind.CORNERS)
    return GroundTruthVersion.objects.filter(series__in=series).exists()


def headline_pose_version(dataset: Dataset) -> GroundTruthVersion | None:
    """The current version of the dataset's headline poseGT: the first source of
    POSE_SOURCE_PRIORITY the dataset has and holds a version of, as
    `scoring.material.GroundTruth` chooses the source of the mandatory ATE."""
    series = {
        s.source: s
        for s in GroundTruthSeries.objects.filter(dataset=dataset, kind=GroundTruthKind.POSE)
    }
    for source in POSE_SOURCE_PRIORITY:
        if source.value in dataset.pose_sources and source.value in series:
            version = series_current_version(series[source.value])
            if version is not None:
                return version
    return None


def multirobot_components(dataset: Dataset) -> QuerySet[DatasetComponent]:
    return dataset.components.select_related("dataset__location").order_by("order")


@dataclass(frozen=True, eq=False)
class ShiftedPose:
    """One component's poseGT on the multi-robot dataset's common timeline.

    `offset_s` is what was added to the component's Unix times (the check's `offsets_s`):
    its first pose lands at its start on the common timeline, `start_s` (the shift less the
    smallest shift of the dataset). `version` is the component's current headline poseGT.
    """

    component: DatasetComponent
    version: GroundTruthVersion
    start_s: float
    offset_s: float
    trajectory: Trajectory


def multirobot_ground_truth(dataset: Dataset) -> list[ShiftedPose] | None:
    """The poseGT of a multi-robot dataset: each component's current headline poseGT with its
    times moved onto the common timeline (seconds from the earliest shifted start), in the
    components' order. Built from the current versions whenever it is read, never stored, so
    an amendment of a component is seen at once. None while a component has no poseGT.
    """
    components: Sequence[DatasetComponent] = list(multirobot_components(dataset))
    versions = [headline_pose_version(component.dataset) for component in components]
    if not components or any(version is None for version in versions):
        return None
    lowest = min(component.shift_s for component in components)
    shifted = []
    for component, version in zip(components, versions, strict=True):
        trajectory = version_parse(version)
        start = component.shift_s - lowest
        offset = start - float(np.min(trajectory.t))
        shifted.append(
            ShiftedPose(
                component=component,
                version=version,
                start_s=start,
                offset_s=offset,
                trajectory=replace(trajectory, t=trajectory.t + offset),
            )
        )
    return shifted


def corner_list_locations() -> set[int]:
    """The pks of the locations that have a mappingGT corner list (one query)."""
    return set(
        GroundTruthVersion.objects.filter(series__kind=GroundTruthKind.CORNERS).values_list(
            "series__location_id", flat=True
        )
    )
