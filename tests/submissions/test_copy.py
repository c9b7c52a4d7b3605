"""Copy into a new draft (submissions.services.submission_copy and the BS page's button): the
way forward after a failed scoring, which is never retried."""

from __future__ import annotations

import pytest
from django.urls import reverse

from portal.demo import demo_solutions
from submissions.models import FAILED_NEXT_STEP, Status, Submission
from submissions.services import (
    SubmissionError,
    SubmissionPermissionError,
    submission_copy,
    submission_delete_draft,
    submission_submit,
)
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory, failed_submission

pytestmark = pytest.mark.django_db

DATASET = "DemoOffice_2026-01-05a"
FAILURE = "ATE: fewer than 2 ground-truth timestamps fall inside the estimate's time span"


@pytest.fixture
def laser(demo_benchmark):
    return next(s for s in demo_solutions(dataset_key=DATASET) if s.key == "demo-laser-slam")


@pytest.fixture
def owner():
    return UserFactory()


def _failed(owner, solution) -> Submission:
    return failed_submission(owner, solution, failure=FAILURE)


def _content(record) -> bytes:
    with record.file.storage.open(record.file.name, "rb") as handle:
        return handle.read()


def _snapshot(submission: Submission) -> dict[str, object]:
    submission = Submission.objects.get(pk=submission.pk)
    return {
        "row": {
            f.attname: getattr(submission, f.attname) for f in Submission._meta.concrete_fields
        },
        "streams": sorted(submission.sensor_streams.values_list("key", flat=True)),
        "files": sorted(
            (f.item, f.file.name, f.sha256, _content(f)) for f in submission.files.all()
        ),
        "runs": sorted(
            (r.dataset_id, r.kidnap, r.file.name, _content(r))
            for r in submission.localization_runs.all()
        ),
    }


# --------------------------------------------------------------------------------------------
# The service


def test_a_copy_is_a_draft_with_every_item_file_run_and_choice_of_the_failed_bs(owner, laser):
    failed = _failed(owner, laser)
    before = _snapshot(failed)

    draft = submission_copy(user=owner, submission=failed)

    assert draft.pk != failed.pk
    assert (draft.status, draft.owner, draft.copied_from) == (Status.DRAFT, owner, failed)
    assert not draft.published and draft.failure == "" and draft.attempts == 0
    assert draft.submitted_at is None and draft.scored_at is None
    for name in (
        "title", "authors", "corresponding_name", "corresponding_email", "faculty_name",
        "faculty_email", "bp_instance_id", "mapping_gt_version_id", "scale_known",
        "features_derived", "trajectory_interpolated", "rt_source", "rt_x", "rt_y", "rt_theta",
    ):  # fmt: skip
        assert getattr(draft, name) == getattr(failed, name), name
    assert sorted(draft.sensor_streams.values_list("key", flat=True)) == before["streams"]
    copied = {f.item: f for f in draft.files.all()}
    original = {f.item: f for f in failed.files.all()}
    assert set(copied) == set(original) == set(laser.uploads())
    for item, record in copied.items():
        # The same bytes under the same shown name, stored as a file of its own.
        assert _content(record) == _content(original[item]), item
        assert (record.original_name, record.sha256, record.size, record.content_type) == (
            original[item].original_name,
            original[item].sha256,
            original[item].size,
            original[item].content_type,
        )
        assert record.file.name != original[item].file.name
        assert record.file.name.startswith(f"submissions/{draft.pk}/")
    runs = sorted(draft.localization_runs.all(), key=lambda r: (r.dataset_id, r.kidnap))
    old_runs = sorted(failed.localization_runs.all(), key=lambda r: (r.dataset_id, r.kidnap))
    assert len(runs) == len(old_runs) == len(laser.localization_runs)
    for run, old in zip(runs, old_runs, strict=True):
        assert (run.dataset_id, run.kidnap, run.original_name) == (
            old.dataset_id,
            old.kidnap,
            old.original_name,
        )
        assert _content(run) == _content(old) and run.file.name != old.file.name
    assert _snapshot(failed) == before  # the failed BS stays exactly as it was


def test_deleting_the_copy_leaves_the_original_s_files_and_the_copy_can_be_submitted(
    owner, laser, django_capture_on_commit_callbacks
):
    failed = _failed(owner, laser)
    before = _snapshot(failed)
    with django_capture_on_commit_callbacks(execute=True):
        draft = submission_copy(user=owner, submission=failed)
        submission_delete_draft(submission=draft, user=owner)
    assert _snapshot(failed) == before  # every file still there and readable

    with django_capture_on_commit_callbacks(execute=False):
        again = submission_copy(user=owner, submission=failed)
        submitted = submission_submit(submission=again, user=owner)
    assert submitted.status == Status.QUEUED and submitted.copied_from_id == failed.pk


def test_a_scored_bs_published_or_hidden_can_be_copied_too(owner, laser):
    failed = _failed(owner, laser)
    Submission.objects.filter(pk=failed.pk).update(status=Status.SCORED, failure="")
    failed.refresh_from_db()
    draft = submission_copy(user=owner, submission=failed)
    assert draft.is_draft and draft.copied_from_id == failed.pk
    Submission.objects.filter(pk=failed.pk).update(published=True)
    failed.refresh_from_db()
    second = submission_copy(user=owner, submission=failed)
    assert second.is_draft and not second.published
    assert list(failed.copies.order_by("pk")) == [draft, second]


def test_only_the_owner_may_copy_a_bs_curators_and_reviewers_neither(owner, laser):
    failed = _failed(owner, laser)
    drafts = Submission.objects.filter(status=Status.DRAFT).count()
    for user in (UserFactory(), ReviewerFactory(), CuratorFactory()):
        with pytest.raises(SubmissionPermissionError):
            submission_copy(user=user, submission=failed)
    assert Submission.objects.filter(status=Status.DRAFT).count() == drafts


@pytest.mark.parametrize("state", [Status.DRAFT, Status.QUEUED, Status.SCORING])
def test_a_draft_or_a_bs_still_scoring_is_not_copied(owner, laser, state):
    draft = _failed(owner, laser)
    Submission.objects.filter(pk=draft.pk).update(status=state)
    with pytest.raises(SubmissionError) as refused:
        submission_copy(user=owner, submission=draft)
    assert refused.value.code == "not_copyable"
    assert str(state) in refused.value.message
    assert Submission.objects.count() == 1


def test_a_copy_that_cannot_read_a_file_stores_nothing(owner, laser, media_root):
    failed = _failed(owner, laser)
    lost = failed.localization_runs.order_by("pk").last()  # copied last: every item first
    lost.file.storage.delete(lost.file.name)
    stored = sorted(p for p in (media_root / "submissions").rglob("*") if p.is_file())

    with pytest.raises(FileNotFoundError):
        submission_copy(user=owner, submission=failed)

    assert Submission.objects.count() == 1
    assert sorted(p for p in (media_root / "submissions").rglob("*") if p.is_file()) == stored


# --------------------------------------------------------------------------------------------
# The BS page


def test_a_failed_bs_says_no_retry_is_coming_and_offers_the_copy(client, owner, laser):
    failed = _failed(owner, laser)
    client.force_login(owner)
    html = client.get(failed.get_absolute_url()).content.decode()
    assert "attempt 1 of" not in html
    notice = f"Scoring failed: {FAILURE}. {FAILED_NEXT_STEP}"
    assert notice in html.replace("&#x27;", "'")
    assert "Copy into a new draft" in html
    assert reverse("submissions:copy", args=[failed.pk]) in html
    assert failed.failure_notice == notice


def test_the_copy_button_makes_the_draft_and_opens_its_review(client, owner, laser):
    failed = _failed(owner, laser)
    client.force_login(owner)
    response = client.post(reverse("submissions:copy", args=[failed.pk]))
    draft = Submission.objects.get(copied_from=failed)
    assert response.status_code == 302
    assert response["Location"] == reverse("submissions:edit", args=[draft.pk, "review"])
    page = client.get(response["Location"]).content.decode()
    assert f"Copied BS #{failed.pk} into this new draft" in page
    link = f'<a href="{failed.get_absolute_url()}">BS #{failed.pk}</a>'
    assert 'id="copied-from"' in page and link in page
    assert 'id="complete"' in page  # every item carried over: ready to submit
    listed = client.get(reverse("submissions:list")).content.decode()
    assert f"copied from #{failed.pk}" in listed
    for step in ("details", "trajectory"):
        step_page = client.get(reverse("submissions:edit", args=[draft.pk, step]))
        assert link in step_page.content.decode()


def test_others_get_no_copy_button_and_cannot_copy(client, owner, laser):
    failed = _failed(owner, laser)
    url = reverse("submissions:copy", args=[failed.pk])
    reviewer = ReviewerFactory()
    client.force_login(reviewer)
    assert "Copy into a new draft" not in client.get(failed.get_absolute_url()).content.decode()
    assert client.post(url).status_code == 403
    client.force_login(UserFactory())
    assert client.post(url).status_code == 404  # a hidden BS is not theirs to see
    assert Submission.objects.count() == 1


def test_a_scored_bs_has_the_button_a_draft_and_a_queued_bs_do_not(client, owner, laser):
    failed = _failed(owner, laser)
    client.force_login(owner)
    Submission.objects.filter(pk=failed.pk).update(status=Status.SCORED, failure="")
    assert "Copy into a new draft" in client.get(failed.get_absolute_url()).content.decode()
    Submission.objects.filter(pk=failed.pk).update(status=Status.QUEUED)
    assert "Copy into a new draft" not in client.get(failed.get_absolute_url()).content.decode()
    response = client.post(reverse("submissions:copy", args=[failed.pk]), follow=True)
    assert "Copying was refused: the BS is queued" in response.content.decode()
    assert Submission.objects.count() == 1
