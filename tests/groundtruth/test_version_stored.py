"""Storing a ground-truth version re-scores the BSs it affects, whichever path stores it:
groundtruth sends `version_stored`, scoring (which groundtruth does not import) receives it."""

from __future__ import annotations

import numpy as np
import pytest

from catalog.models import Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_current_version, version_content
from groundtruth.services import GroundTruthError, ground_truth_amend
from groundtruth.signals import version_stored
from portal.demo import demo_benchmark_seed, demo_solutions
from portal.demo.benchmark import SeedReport, _store
from scoring.engine import readers
from scoring.engine.data import Landmarks
from scoring.engine.maps import corners_text
from scoring.models import Rescoring, RescoringStatus, TableEntry
from scoring.rescoring import affected_submissions
from tests.api.conftest import OFFICE as OFFICE_DATASET
from tests.api.conftest import submitted
from tests.factories import UserFactory

OFFICE = "demo-office"


@pytest.fixture
def scored_office(db) -> GroundTruthSeries:
    """The demo benchmark with one scored BS mapping the office (the laser SLAM, scored in
    process: one BS is enough to be affected, and the demo's nine cost half a minute); the
    office's corner list."""
    demo_benchmark_seed()
    submitted(UserFactory(), demo_solutions(dataset_key=OFFICE_DATASET)[1], title="Laser SLAM")
    return GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key=OFFICE)
    )


@pytest.fixture
def enqueued(monkeypatch) -> list[int]:
    """The re-scoring entries whose tasks were sent (on commit), in place of the broker."""
    sent: list[int] = []
    monkeypatch.setattr("scoring.rescoring.entries_enqueue", sent.extend)
    return sent


def _moved(series: GroundTruthSeries, dx: float = 0.5) -> bytes:
    corners = readers.read_landmarks(version_content(series_current_version(series)), name="c")
    xy = np.array(corners.xy)
    xy[0, 0] += dx
    return corners_text(Landmarks(ids=corners.ids, xy=xy)).encode()


def _assert_rescoring_queued(version: GroundTruthVersion, enqueued: list[int]) -> None:
    affected = set(affected_submissions(version).values_list("pk", flat=True))
    assert affected, "the demo's BSs use the office's corners"
    rescoring = Rescoring.objects.get(version=version)
    entries = rescoring.entries.all()
    assert {entry.submission_id for entry in entries} == affected
    assert {entry.status for entry in entries} == {RescoringStatus.PENDING}
    assert sorted(enqueued) == sorted(entry.pk for entry in entries)
    assert all(e.rescoring for e in TableEntry.objects.filter(submission_id__in=affected))


def test_a_plain_amendment_queues_the_rescoring_of_the_bss_it_affects(
    scored_office, enqueued, django_capture_on_commit_callbacks
):
    with django_capture_on_commit_callbacks(execute=True):
        amendment = ground_truth_amend(
            series=scored_office,
            content=_moved(scored_office),
            file_name="office-v2.txt",
            author=None,
            author_name="a script",
            justification="corner 0 is 0.5 m further east on the as-built drawing",
        )
    _assert_rescoring_queued(amendment.version, enqueued)
    assert Rescoring.objects.get(version=amendment.version).started_by == "a script"


def test_the_demo_regenerating_its_ground_truth_queues_the_rescoring(
    scored_office, enqueued, django_capture_on_commit_callbacks
):
    with django_capture_on_commit_callbacks(execute=True):
        _store(
            scored_office,
            content=_moved(scored_office),
            file_name="office-corners.txt",
            report=SeedReport(None),
        )
    version = series_current_version(scored_office)
    assert version.number == 2
    _assert_rescoring_queued(version, enqueued)


def test_a_receiver_that_fails_refuses_the_version_and_nothing_is_stored(
    scored_office, enqueued, media_root, django_capture_on_commit_callbacks
):
    def refuse(**kwargs: object) -> None:
        raise GroundTruthError("refused by a receiver")

    version_stored.connect(refuse, dispatch_uid="test-refuse")
    try:
        with django_capture_on_commit_callbacks(execute=True), pytest.raises(GroundTruthError):
            ground_truth_amend(
                series=scored_office,
                content=_moved(scored_office),
                file_name="office-v2.txt",
                author=None,
                justification="never stored",
            )
    finally:
        version_stored.disconnect(dispatch_uid="test-refuse")
    assert series_current_version(scored_office).number == 1
    assert not Rescoring.objects.exists() and enqueued == []
    assert not [p for p in media_root.rglob("office-v2*")]
