"""seed_demo's demo BSs: submitted, scored and published once, in the expected order."""

import io

import pytest
from django.core.management import call_command

from portal.demo import DEMO_DATASET_KEYS
from submissions.models import Status, Submission

pytestmark = pytest.mark.django_db


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


def test_seed_demo_twice_leaves_one_scored_published_copy_of_each_demo_bs():
    call_command("seed_demo", stdout=io.StringIO())
    out = io.StringIO()
    call_command("seed_demo", stdout=out)
    assert "0 created" in out.getvalue()
    submissions = Submission.objects.filter(owner__username="demo-author")
    assert submissions.count() == 3 * len(DEMO_DATASET_KEYS)
    assert all(s.status == Status.SCORED and s.published for s in submissions)
    for submission in submissions:
        measures = set(submission.scores.values_list("measure", flat=True))
        assert {"ate", "rec", "rpe", "me"} <= measures
    office = submissions.filter(bp_instance__dataset__key="DemoOffice_2026-01-05a")
    ate = {
        s.title.split(" on ")[0]: s.scores.get(measure="ate", headline=True).summary for s in office
    }
    laser, dead = ate["Demo laser SLAM"], ate["Demo dead reckoning"]
    assert laser["translation"]["mean"] < dead["translation"]["mean"]
    assert ate["Demo monocular SLAM"]["rt"]["scale"] == pytest.approx(1 / 0.4, rel=0.03)
    assert office.get(title__startswith="Demo laser").scores.filter(measure="sle").exists()
