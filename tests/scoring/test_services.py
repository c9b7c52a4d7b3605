"""The scoring service in-process: failures in words, idempotence, the claim and the sweep."""

from __future__ import annotations

from datetime import timedelta

import pytest
from django.core import mail
from django.utils import timezone

from catalog.models import BPInstance, Dataset, Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from portal.demo import demo_solutions
from scoring.engine.readers import read_associations
from scoring.material import current_ground_truth
from scoring.models import Score
from scoring.services import submission_score, submissions_sweep
from submissions.models import Status, Submission
from submissions.services import (
    Details,
    SubmissionError,
    Upload,
    submission_create_complete,
    submission_publish,
)
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db
DATASET = "DemoOffice_2026-01-05a"


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


@pytest.fixture
def demo(demo_benchmark):
    return {s.kind.value: s for s in demo_solutions(dataset_key=DATASET)}


def _submit(owner, solution, *, trajectory: bytes | None = None, with_map: bool = True):
    files = {item: Upload(name, content) for item, (name, content) in solution.uploads().items()}
    files.pop("sle_algorithm", None)
    if trajectory is not None:
        files["trajectory"] = Upload("late.csv", trajectory)
    if not with_map:
        for item in ("features", "associations", "feature_procedure"):
            files.pop(item, None)
    corners = ground_truth_series_get_or_create(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="demo-office")
    ).versions.get(number=1)
    details = Details(
        bp_instance=BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=DATASET),
        title=solution.title,
        authors=["A. Author"],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        sensor_streams=list(solution.sensor_streams),
        scale_known=solution.scale_known,
        rt_source=solution.rt_source.value,
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta)
        if solution.scale_known
        else None,
        mapping_gt_version=corners.number if with_map else None,
        features_derived="feature_procedure" in files,
        trajectory_interpolated="interpolation" in files,
    )
    return submission_create_complete(owner=owner, details=details, files=files)


def test_a_scored_bs_has_every_measure_and_a_second_run_stores_nothing(demo):
    submission = _submit(UserFactory(), demo["laser-slam"])
    outcome = submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    assert {s.measure for s in outcome.stored} == {"ate", "rpe", "me", "rec"}
    assert submission.attempts == 1 and submission.lease_until is None
    count = Score.objects.count()
    # A duplicate message, or a sweep of a BS that was in fact finished: nothing happens.
    assert submission_score(submission_id=submission.pk) is None
    Submission.objects.filter(pk=submission.pk).update(status=Status.QUEUED)
    again = submission_score(submission_id=submission.pk)
    assert again.stored == [] and Score.objects.count() == count


def test_a_failure_says_which_measure_which_file_and_why_and_emails_the_author(
    demo, django_capture_on_commit_callbacks
):
    owner = UserFactory(email="author@example.org")
    # Inside the poseGT's span, yet between two of its 50 Hz poses: the checks before submit
    # (which read the stored spans, not the poses) let it through, and the worker fails it.
    truth = current_ground_truth(Dataset.objects.get(key=DATASET))
    gt_t = truth.pose(truth.headline_source).t
    a, b = gt_t[100], gt_t[101]
    late = b"".join(b"%.6f, 0.0, 0.0, 0.0\n" % (a + (b - a) * k / 4) for k in (1, 2, 3))
    submission = _submit(owner, demo["laser-slam"], trajectory=late, with_map=False)
    with django_capture_on_commit_callbacks(execute=True):
        submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.FAILED
    assert submission.failure.startswith("ATE: late.csv: no ground-truth timestamp")
    assert len(mail.outbox) == 1
    assert mail.outbox[0].to == ["author@example.org"]
    assert "late.csv: no ground-truth timestamp" in mail.outbox[0].body
    assert mail.outbox[0].body.endswith(
        "It will not be retried; copy it into a new draft, fix the files and submit again.\n"
    )
    with pytest.raises(SubmissionError, match="only a scored BS can be published"):
        submission_publish(submission=submission, user=owner)


def test_publication_needs_the_owner_and_a_scored_admissible_bs(demo):
    owner = UserFactory()
    submission = _submit(owner, demo["laser-slam"])
    with pytest.raises(SubmissionError, match="only a scored BS"):
        submission_publish(submission=submission, user=owner)
    submission_score(submission_id=submission.pk)
    with pytest.raises(SubmissionError):
        submission_publish(submission=submission, user=UserFactory())
    assert submission_publish(submission=submission, user=owner).published


def test_associations_to_a_removed_corner_are_dropped_and_reported(demo):
    location = Location.objects.get(key="demo-office")
    series = ground_truth_series_get_or_create(kind=GroundTruthKind.CORNERS, location=location)
    solution = demo["laser-slam"]
    associations = read_associations(solution.associations, name="associations.txt")
    removed = int(associations.gt_ids[0])
    v1 = series.versions.get(number=1)
    with v1.file.open("rb") as stored:
        lines = stored.read().decode().splitlines(keepends=True)
    kept = [line for line in lines if not line.split() or line.split()[0] != str(removed)]
    ground_truth_amend(
        series=series,
        content="".join(kept).encode(),
        file_name="v2.txt",
        author=None,
        justification=f"corner {removed} does not exist",
    )
    submission = _submit(UserFactory(), solution)
    submission_score(submission_id=submission.pk)
    me = submission.scores.get(measure="me")
    assert me.summary["dropped_associations"] == [str(removed)]
    assert me.summary["associations"] == len(associations) - 1


def test_the_sweep_requeues_expired_leases_and_fails_bs_out_of_attempts(
    demo, settings, django_capture_on_commit_callbacks
):
    owner = UserFactory()
    stuck = _submit(owner, demo["laser-slam"], with_map=False)
    spent = _submit(owner, demo["dead-reckoning"], with_map=False)
    fresh = _submit(owner, demo["monocular-slam"], with_map=False)
    past = timezone.now() - timedelta(seconds=1)
    Submission.objects.filter(pk=stuck.pk).update(
        status=Status.SCORING, attempts=1, lease_until=past
    )
    Submission.objects.filter(pk=spent.pk).update(
        status=Status.SCORING, attempts=settings.SCORING_MAX_ATTEMPTS, lease_until=past
    )
    with django_capture_on_commit_callbacks(execute=False) as sent:
        swept = submissions_sweep()
    assert swept == [stuck.pk]
    assert len(sent) == 2  # after the commit: the swept BS's task, the failed BS's email
    stuck.refresh_from_db()
    spent.refresh_from_db()
    fresh.refresh_from_db()
    assert stuck.status == Status.QUEUED and stuck.lease_until > timezone.now()
    assert spent.status == Status.FAILED and "after 3 attempts" in spent.failure
    assert fresh.status == Status.QUEUED  # its queue lease has not run out


def test_scoring_one_bs_costs_a_bounded_number_of_queries(demo, django_assert_max_num_queries):
    submission = _submit(UserFactory(), demo["laser-slam"])
    # 65 when measured (ATE, RPE, ME, REC, their GT versions, the table row, savepoints).
    with django_assert_max_num_queries(75):
        submission_score(submission_id=submission.pk)
