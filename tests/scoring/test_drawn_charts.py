"""The BS page's charts stored once drawn (scoring/drawn_charts.py): drawing them again draws
nothing, and the page never shows a set drawn the old way or through another RT. That the page
reads what is stored without drawing: tests/submissions/test_page_charts_cache.py; the
worker's side: tests/scoring/test_drawn_charts_worker.py."""

from __future__ import annotations

import pytest
from django.core.files.storage import default_storage

from groundtruth.models import GroundTruthKind, GroundTruthVersion
from portal.demo import demo_solutions
from portal.demo.solutions import _submit_demo_solution
from scoring.drawn_charts import CHARTS_DRAWING, submission_charts_draw
from scoring.models import Score, ScoreCharts
from scoring.services import submission_score
from submissions.models import Status, Submission
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db

DATASET = "DemoOffice_2026-01-05a"
UNDRAWABLE = "the plots could not be drawn"


def demo_laser_submitted() -> Submission:
    """The demo laser BS (ATE, RPE, ME with its map, SLE, REC), submitted: queued."""
    solution = next(s for s in demo_solutions(dataset_key=DATASET) if s.key == "demo-laser-slam")
    corners = GroundTruthVersion.objects.get(
        series__kind=GroundTruthKind.CORNERS, series__location__datasets__key=DATASET
    )
    return _submit_demo_solution(solution, owner=UserFactory(), corners=corners)


def scored_demo_laser() -> Submission:
    """The demo laser BS scored in this process: no worker, and no commit, so nothing draws
    its charts beforehand."""
    submission = demo_laser_submitted()
    submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    return submission


def arrays_removed(submission: Submission) -> None:
    """Delete every score's stored arrays: from then on no process can draw its charts."""
    for score in Score.objects.filter(submission=submission).exclude(arrays=""):
        default_storage.delete(score.arrays.name)


def page(client, submission: Submission) -> str:
    client.force_login(submission.owner)
    response = client.get(submission.get_absolute_url())
    assert response.status_code == 200
    return response.content.decode()


def test_a_set_drawn_the_old_way_or_through_another_rt_is_not_shown(client, demo_benchmark):
    submission = scored_demo_laser()
    scores = {s.measure: s for s in Score.objects.filter(submission=submission, headline=True)}
    stale = [{"title": "STALE", "html": "<p>stale chart</p>", "note": "", "thinned": False}]
    ScoreCharts.objects.create(score=scores["ate"], drawing="v0", charts=stale)
    ScoreCharts.objects.create(
        score=scores["me"], drawing=CHARTS_DRAWING, ate_rt_key="0" * 64, charts=stale
    )
    html = page(client, submission)
    assert "stale chart" not in html and "STALE" not in html
    assert f"chart-me-{scores['me'].pk}-map" in html
    # The old way's set is gone once the new one is stored; another RT's stays its own.
    assert list(
        ScoreCharts.objects.filter(score=scores["ate"]).values_list("drawing", flat=True)
    ) == [CHARTS_DRAWING]
    assert ScoreCharts.objects.filter(score=scores["me"]).count() == 2


def test_drawing_a_bs_s_charts_again_draws_nothing(demo_benchmark):
    submission = scored_demo_laser()
    assert submission_charts_draw(submission_id=submission.pk) == 5
    assert submission_charts_draw(submission_id=submission.pk) == 0
    stored = ScoreCharts.objects.filter(score__submission=submission)
    assert sorted(stored.values_list("score__measure", flat=True)) == [
        "ate", "me", "rec", "rpe", "sle"
    ]  # fmt: skip
    assert submission_charts_draw(submission_id=10**9) == 0  # a BS deleted since: nothing


def test_a_score_whose_arrays_are_gone_shows_its_numbers_and_says_why(client, demo_benchmark):
    submission = scored_demo_laser()
    arrays_removed(submission)
    assert submission_charts_draw(submission_id=submission.pk) < 5
    html = page(client, submission)
    assert UNDRAWABLE in html
