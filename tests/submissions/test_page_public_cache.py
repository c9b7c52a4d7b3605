"""The BS page as anonymous visitors get it: one rendering kept in the shared cache, made
again as soon as anything the page shows changes (`submission_page_version`), and never
served to someone signed in."""

from __future__ import annotations

import pytest
from django.core.cache import cache
from django.db import connection
from django.test import Client
from django.test.utils import CaptureQueriesContext

from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version
from groundtruth.services import ground_truth_amend
from portal.stored import stored_bytes
from submissions.models import Submission
from submissions.services import submission_hide
from tests.api.conftest import OFFICE, submitted
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db


@pytest.fixture(autouse=True)
def empty_cache():
    cache.clear()
    yield
    cache.clear()


@pytest.fixture
def owner():
    return UserFactory()


@pytest.fixture
def published(demo_benchmark, owner, django_capture_on_commit_callbacks) -> Submission:
    from portal.demo import demo_solutions

    laser = next(s for s in demo_solutions(dataset_key=OFFICE) if s.key == "demo-laser-slam")
    with django_capture_on_commit_callbacks(execute=False):
        return submitted(owner, laser, title="Cached laser BS", publish=True)


def _get(client: Client, submission: Submission) -> tuple[bytes, int]:
    with CaptureQueriesContext(connection) as queries:
        response = client.get(submission.get_absolute_url())
    assert response.status_code == 200
    return response.content, len(queries)


def _amend_pose_gt(dataset_key: str) -> None:
    """A new poseGT version of the dataset: every position 1 cm further east."""
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.POSE, dataset__key=dataset_key, source="groundtruth"
    )
    lines = stored_bytes(series_current_version(series).file).decode().splitlines()
    moved = []
    for line in lines:
        fields = line.split(",")
        try:
            fields[1] = repr(float(fields[1]) + 0.01)
        except (IndexError, ValueError):
            pass  # a header or comment line stays as it is
        moved.append(",".join(fields))
    ground_truth_amend(
        series=series,
        content=("\n".join(moved) + "\n").encode(),
        file_name="moved.csv",
        author=None,
        justification="1 cm east, to test the BS page's cache",
    )


def test_an_anonymous_visitor_gets_the_same_page_from_the_cache(published):
    first, rendered = _get(Client(), published)
    again, served = _get(Client(), published)

    assert again == first
    assert served <= 3 < rendered  # the BS, its page's version; not the scores and files


def test_a_signed_in_visitor_never_gets_the_anonymous_copy(published, owner):
    _get(Client(), published)
    signed_in = Client()
    signed_in.force_login(owner)

    page, _ = _get(signed_in, published)

    assert b"Hide from the score table" in page
    assert owner.get_username().encode() in page


def test_a_ground_truth_amendment_makes_the_page_again(
    published, django_capture_on_commit_callbacks
):
    before, _ = _get(Client(), published)
    assert b"earlier headline (older ground truth or engine)" not in before

    with django_capture_on_commit_callbacks(execute=False):  # the re-scoring not run yet
        _amend_pose_gt(OFFICE)
    after, queries = _get(Client(), published)

    assert queries > 3
    # The ATE against the amended poseGT is no longer current: the page says so.
    assert b"earlier headline (older ground truth or engine)" in after


def test_a_new_score_makes_the_page_again(published):
    before, _ = _get(Client(), published)
    ate = published.scores.get(measure="ate", headline=True)
    mean = ate.summary["translation"]["mean"]
    # As a re-scoring leaves it: a newer ATE with another figure (the old one stays as history).
    summary = {**ate.summary, "translation": {**ate.summary["translation"], "mean": mean + 1.5}}
    versions = list(ate.gt_versions.all())
    ate.pk, ate.summary, ate.engine_version = None, summary, f"{ate.engine_version}-newer"
    ate.save()
    ate.gt_versions.set(versions)

    after, queries = _get(Client(), published)

    assert queries > 3
    assert after != before
    assert f"{mean + 1.5:.3f}".encode() in after or f"{mean + 1.5:.2f}".encode() in after


def test_a_hidden_bs_is_not_served_from_the_cache(published, owner):
    _get(Client(), published)

    submission_hide(submission=published, user=owner)

    assert Client().get(published.get_absolute_url()).status_code == 404


def test_a_query_string_makes_no_other_copy(published):
    _get(Client(), published)

    with CaptureQueriesContext(connection) as queries:
        response = Client().get(published.get_absolute_url() + "?utm=1&x=2")

    assert response.status_code == 200
    assert len(queries) <= 3  # the one copy, not a render kept under another key
