"""A multi-robot BS submitted through the API is scored on a real Celery worker: per robot
as the single-robot ATE of the same file, pooled over both robots (tests/scoring/
test_multirobot_scoring.py builds the request and the expected figures)."""

from __future__ import annotations

import pytest

from submissions.models import Status, Submission
from tests.api.conftest import client_for
from tests.factories import UserFactory
from tests.scoring.test_multirobot_scoring import check_scores, multirobot_request, twice
from tests.workers import wait_for

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

__all__ = ["twice"]  # the fixture, shared


def test_a_multirobot_bs_is_scored_on_a_worker(rawseeds, start_worker, twice):
    start_worker()
    response = client_for(UserFactory()).post(
        "/api/v1/solutions/", multirobot_request(rawseeds, twice), format="multipart"
    )
    assert response.status_code == 201, response.json()
    submission = Submission.objects.get(pk=response.json()["id"])

    def done() -> bool:
        submission.refresh_from_db()
        return submission.status in (Status.SCORED, Status.FAILED)

    wait_for(done, timeout=120.0, what="the multi-robot BS to be scored")
    assert submission.status == Status.SCORED, submission.failure
    check_scores(submission, rawseeds, twice)
