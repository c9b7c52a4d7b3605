"""A BS whose every scoring attempt died: failed, its submitter told, and the staff mailed
when ADMINS names them (at a worker's claim and at the sweep alike)."""

from __future__ import annotations

from datetime import timedelta

import pytest
from django.core import mail
from django.utils import timezone

from scoring.services import submission_score, submissions_sweep
from submissions.models import Status, Submission
from tests.factories import SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db
STAFF = [("Portal Staff", "staff@example.org"), ("Second Curator", "second@example.org")]


def _spent(settings) -> Submission:
    """A BS whose last attempt died at RPE, its lease over: the next claim or sweep ends it."""
    owner = UserFactory(username="ada", email="ada@example.org")
    return SubmissionFactory(
        owner=owner,
        title="Laser SLAM, every worker died",
        status=Status.SCORING,
        attempts=settings.SCORING_MAX_ATTEMPTS,
        current_measure="rpe",
        lease_until=timezone.now() - timedelta(seconds=1),
    )


def _end(path: str, submission: Submission) -> None:
    if path == "claim":
        assert submission_score(submission_id=submission.pk) is None
    else:
        assert submissions_sweep() == []


@pytest.mark.parametrize("path", ["claim", "sweep"])
def test_the_staff_are_mailed_the_bs_and_the_submitter_is_told_so(
    path, settings, django_capture_on_commit_callbacks
):
    settings.ADMINS = STAFF
    submission = _spent(settings)
    with django_capture_on_commit_callbacks(execute=True):
        _end(path, submission)
    submission.refresh_from_db()
    assert submission.status == Status.FAILED and submission.current_measure == ""
    assert submission.failure.endswith("The portal's staff have been told; your files are kept.")
    to_owner, to_staff = sorted(mail.outbox, key=lambda message: message.to != ["ada@example.org"])
    assert "The portal's staff have been told" in to_owner.body
    assert to_staff.to == ["staff@example.org", "second@example.org"]
    assert to_staff.subject == f"[RAWSEEDS] BS {submission.pk} ran out of scoring attempts"
    body = to_staff.body
    assert f"Benchmark Solution {submission.pk}, “Laser SLAM, every worker died”" in body
    assert "Owner: ada <ada@example.org>" in body
    assert f"Attempts: {settings.SCORING_MAX_ATTEMPTS} of {settings.SCORING_MAX_ATTEMPTS}" in body
    assert "Last step seen: rpe" in body
    assert f"Last failure: {submission.failure}" in body


@pytest.mark.parametrize("path", ["claim", "sweep"])
def test_without_admins_nobody_is_said_to_be_told_and_only_the_submitter_is_mailed(
    path, settings, django_capture_on_commit_callbacks
):
    settings.ADMINS = []
    submission = _spent(settings)
    with django_capture_on_commit_callbacks(execute=True):
        _end(path, submission)
    submission.refresh_from_db()
    assert submission.status == Status.FAILED
    assert "told" not in submission.failure
    assert submission.failure.endswith("Your files are kept; ask the curators.")
    assert [message.to for message in mail.outbox] == [["ada@example.org"]]


def test_the_staff_are_mailed_only_once_the_failure_is_committed(
    settings, django_capture_on_commit_callbacks
):
    settings.ADMINS = STAFF
    _spent(settings)
    with django_capture_on_commit_callbacks(execute=False) as pending:
        submissions_sweep()
    assert mail.outbox == [] and len(pending) == 2  # the submitter's mail, the staff's
