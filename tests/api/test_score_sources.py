"""Scores against every poseGT source in the API: `scores_by_source` has the current score of
each (measure, source), and `score_history` marks current every score against the current GT
versions of its series, whatever its source; the real GraphSLAM BS on Bicocca_2009-02-25b."""

from __future__ import annotations

import pytest

from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version, version_content
from scoring.models import RescoringEntry
from scoring.rescoring import rescoring_run_entry
from tests.api.conftest import client_for
from tests.bicocca import ATE_EXTENDED_M, ATE_GROUNDTRUTH_M, BICOCCA, graphslam_scored
from tests.factories import CuratorFactory, UserFactory, ground_truth_amend_and_rescore

pytestmark = pytest.mark.django_db


def _solution(submission) -> dict:
    response = client_for().get(f"/api/v1/solutions/{submission.pk}/")
    assert response.status_code == 200
    return response.json()


def _current(body: dict) -> set[tuple[str, str]]:
    return {(e["measure"], e["gt_source"]) for e in body["score_history"] if e["current"]}


def test_every_source_is_in_the_api_and_current(rawseeds):
    submission = graphslam_scored(rawseeds, UserFactory())
    body = _solution(submission)
    by_source = body["scores_by_source"]
    assert list(by_source["ate"]) == ["groundtruth", "extended"]  # the headline first
    ate = by_source["ate"]
    assert ate["groundtruth"]["translation"]["mean"] == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6)
    assert ate["extended"]["translation"]["mean"] == pytest.approx(ATE_EXTENDED_M, abs=5e-5)
    assert ate["extended"]["gt_source_name"] == "GT-extended"
    assert ate["groundtruth"]["gt_source_name"] == "GROUNDTRUTH"
    assert body["scores"]["ate"]["score_id"] == ate["groundtruth"]["score_id"]
    # The GT-extended ATE is current too: it is against the current GT-extended version.
    assert _current(body) == {
        ("ate", "groundtruth"),
        ("ate", "extended"),
        ("rpe", "relations"),
        ("rec", ""),
    }
    assert {e["score_id"] for e in body["score_history"] if e["current"]} == {
        score["score_id"] for scores in by_source.values() for score in scores.values()
    }


def test_an_amended_source_makes_its_old_score_history_and_the_new_one_current(rawseeds):
    submission = graphslam_scored(rawseeds, UserFactory())
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.POSE, dataset__key=BICOCCA, source="extended"
    )
    before = _solution(submission)["scores_by_source"]["ate"]["extended"]["score_id"]
    content = version_content(series_current_version(series)) + b"# checked again\n"
    _, rescoring = ground_truth_amend_and_rescore(
        series=series,
        content=content,
        file_name="gt-extended.csv",
        author=CuratorFactory(),
        justification="re-checked",
    )
    waiting = _solution(submission)
    # Until it is re-scored the BS has no GT-extended ATE against the current version.
    assert ("ate", "extended") not in _current(waiting)
    assert ("ate", "groundtruth") in _current(waiting)
    for entry in RescoringEntry.objects.filter(rescoring=rescoring):
        rescoring_run_entry(entry_id=entry.pk)
    after = _solution(submission)
    history = {e["score_id"]: e for e in after["score_history"]}
    new = after["scores_by_source"]["ate"]["extended"]["score_id"]
    assert new != before
    assert history[new]["current"] and not history[before]["current"]
    assert {("ate", "groundtruth"), ("ate", "extended")} <= _current(after)
