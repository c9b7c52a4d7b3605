"""A dataset's poseGT covers: the current version of each of its sources, read in one query
(an API submission reads them twice: for its REC's time base and for its scoring checks)."""

from __future__ import annotations

import pytest

from catalog.models import Dataset
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import dataset_pose_covers

pytestmark = pytest.mark.django_db
OFFICE = "DemoOffice_2026-01-05a"


def test_the_covers_are_of_each_source_s_newest_version_in_one_query(
    demo_benchmark, django_assert_num_queries
):
    dataset = Dataset.objects.get(key=OFFICE)
    [current] = GroundTruthVersion.objects.filter(
        series__dataset=dataset, series__kind=GroundTruthKind.POSE
    ).order_by("-number")[:1]
    before = dataset_pose_covers(dataset)
    # An amendment whose span is a second later at each end: the covers follow it.
    start, end = current.summary["start"] + 1.0, current.summary["end"] + 1.0
    GroundTruthVersion.objects.create(
        series=current.series,
        number=current.number + 1,
        file=current.file.name,
        original_name=current.original_name,
        sha256=current.sha256,
        size=current.size,
        rows=current.rows,
        author_name="a curator",
        justification="a test amendment",
        summary={**current.summary, "start": start, "end": end, "segments": None},
    )
    with django_assert_num_queries(1):
        covers = dataset_pose_covers(dataset)
    assert [c.source for c in covers] == [c.source for c in before]
    moved = next(c for c in covers if c.source == current.series.source)
    assert (moved.span.start, moved.span.end) == (start, end)
