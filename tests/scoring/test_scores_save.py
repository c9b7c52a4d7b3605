"""Saving the scores a re-scoring computed for a few BSs in one go (`scores_save`): two INSERTs
for them all, and, when another worker stored one of them meanwhile, theirs kept and ours
dropped with its arrays."""

from __future__ import annotations

import numpy as np
import pytest

from catalog.models import Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.engine import ENGINE_VERSION
from scoring.measures.run import _arrays_file, scores_save
from scoring.models import Score, gt_key_of
from submissions.models import Status
from tests.factories import SubmissionFactory


def _version(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.CORNERS, location=Location.objects.order_by("pk").first()
    )
    return ground_truth_amend(
        series=series, content=b"1 0 0\n2 1 0\n3 1 1\n", file_name="c.txt", author=None
    ).version


def _unsaved(submission, version, measure: str) -> Score:
    score = Score(
        submission=submission,
        measure=measure,
        gt_source="",
        gt_key=gt_key_of([version]),
        engine_version=ENGINE_VERSION,
        headline=True,
        summary={"mean": 1.5},
        error="",
    )
    score.arrays.save("arrays.npz", _arrays_file({"d": np.arange(3.0)}), save=False)
    return score


@pytest.mark.django_db
def test_new_scores_of_several_bss_are_saved_in_two_inserts(
    settings, tmp_path, django_assert_max_num_queries
):
    version = _version(settings, tmp_path)
    bss = [SubmissionFactory(status=Status.SCORED) for _ in range(3)]
    unsaved = [(_unsaved(bs, version, "me"), [version]) for bs in bss]
    with django_assert_max_num_queries(4):  # two INSERTs, in a savepoint of the test's own
        saved = scores_save(unsaved)
    assert [s.pk for s in saved] == [s.pk for s, _ in unsaved] and None not in saved
    for score in Score.objects.filter(pk__in=[s.pk for s in saved]):
        assert list(score.gt_versions.all()) == [version]
        with score.arrays.open("rb") as stored:
            assert np.load(stored)["d"].tolist() == [0.0, 1.0, 2.0]


@pytest.mark.django_db
def test_a_score_another_worker_stored_meanwhile_is_theirs_and_ours_is_dropped(settings, tmp_path):
    version = _version(settings, tmp_path)
    mine, theirs = SubmissionFactory(status=Status.SCORED), SubmissionFactory(status=Status.SCORED)
    stored = _unsaved(theirs, version, "me")
    stored.save()
    stored.gt_versions.set([version])
    new, taken = _unsaved(mine, version, "me"), _unsaved(theirs, version, "me")
    dropped = taken.arrays.name
    assert taken.arrays.storage.exists(dropped)
    saved = scores_save([(new, [version]), (taken, [version])])
    assert saved[0].pk is not None and saved[0].submission_id == mine.pk
    assert saved[1].pk == stored.pk  # theirs, not a second score against the same versions
    assert not taken.arrays.storage.exists(dropped)
    assert Score.objects.filter(submission=theirs).count() == 1
    assert list(Score.objects.get(pk=saved[0].pk).gt_versions.all()) == [version]
