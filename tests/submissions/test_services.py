"""The use cases that store a BS's files (submissions.services): a new draft with its files
(`submission_create_draft`) and several files attached at once (`submission_uploads_attach`),
both all or nothing: a refused file leaves no row and no stored file behind."""

from __future__ import annotations

from pathlib import Path

import pytest

from catalog.models import BPInstance
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from portal.demo import demo_solutions
from portal.stored import stored_bytes
from scoring.engine.errors import FormatError
from submissions.models import Item, LocalizationRun, Status, Submission, SubmissionFile
from submissions.services import (
    Details,
    IdempotencyKey,
    RequestAnswered,
    RunUpload,
    SubmissionError,
    SubmissionPermissionError,
    Upload,
    submission_create,
    submission_create_draft,
    submission_uploads_attach,
)
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db

DATASET = "DemoOffice_2026-01-05a"
BAD_TRAJECTORY = Upload("trajectory.csv", b"1 0 0\n")  # three fields where four are due


@pytest.fixture
def laser(demo_benchmark):
    return next(s for s in demo_solutions(dataset_key=DATASET) if s.key == "demo-laser-slam")


@pytest.fixture
def owner():
    return UserFactory()


def _details(solution) -> Details:
    instance = BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=DATASET)
    corners = GroundTruthVersion.objects.get(
        series__kind=GroundTruthKind.CORNERS, series__location=instance.dataset.location
    )
    return Details(
        bp_instance=instance,
        title=solution.title,
        authors=[solution.authors],
        corresponding_name="Ada Author",
        corresponding_email="ada@example.org",
        sensor_streams=list(solution.sensor_streams),
        scale_known=solution.scale_known,
        rt_source="value",
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta),
        mapping_gt_version=corners.number,
    )


def _files(solution) -> dict[str, Upload]:
    return {
        Item.ALGORITHM: Upload("algorithm.md", solution.documents[5]),
        Item.TRAJECTORY: Upload("trajectory.csv", solution.trajectory),
        Item.REC: Upload("rec.txt", solution.rec),
    }


def _runs(solution) -> list[RunUpload]:
    return [
        RunUpload(run.dataset_key, run.kidnap_timestamp, Upload(f"run{i:02d}.csv", run.trajectory))
        for i, run in enumerate(solution.localization_runs, start=1)
    ]


def _stored_files(media_root: Path) -> list[Path]:
    """The files stored for BSs (the ground truth's are elsewhere)."""
    folder = media_root / "submissions"
    return sorted(path for path in folder.rglob("*") if path.is_file())


# --------------------------------------------------------------------------------------------
# submission_create_draft


def test_a_draft_is_created_with_every_file_and_run_given(owner, laser, media_root):
    draft = submission_create_draft(
        owner=owner, details=_details(laser), files=_files(laser), runs=_runs(laser)
    )

    assert (draft.status, draft.owner) == (Status.DRAFT, owner)
    stored = {record.item: record for record in draft.files.all()}
    assert set(stored) == set(_files(laser))
    assert stored_bytes(stored[Item.TRAJECTORY].file) == laser.trajectory
    assert draft.localization_runs.count() == len(laser.localization_runs) > 0
    assert len(_stored_files(media_root)) == len(stored) + len(laser.localization_runs)


def test_a_bad_second_file_leaves_no_draft_and_no_stored_file(owner, laser, media_root):
    files = {Item.ALGORITHM: _files(laser)[Item.ALGORITHM], Item.TRAJECTORY: BAD_TRAJECTORY}

    with pytest.raises(FormatError) as refused:
        submission_create_draft(owner=owner, details=_details(laser), files=files)

    assert (refused.value.file, refused.value.line) == ("trajectory.csv", 1)
    assert Submission.objects.count() == SubmissionFile.objects.count() == 0
    assert _stored_files(media_root) == []


def test_a_refused_run_after_good_files_leaves_nothing(owner, laser, media_root):
    run = RunUpload("Nowhere_2000-01-01", 1.0, Upload("run.csv", laser.trajectory))

    with pytest.raises(SubmissionError) as refused:
        submission_create_draft(
            owner=owner, details=_details(laser), files=_files(laser), runs=[run]
        )

    assert refused.value.field == "sle_runs"
    assert Submission.objects.count() == LocalizationRun.objects.count() == 0
    assert _stored_files(media_root) == []


def test_a_key_already_answered_stores_nothing_new(owner, laser, media_root):
    key = IdempotencyKey(key="k-1", fingerprint="f")
    first = submission_create_draft(
        owner=owner, details=_details(laser), files=_files(laser), idempotency_key=key
    )
    stored = _stored_files(media_root)

    with pytest.raises(RequestAnswered) as answered:
        submission_create_draft(
            owner=owner, details=_details(laser), files=_files(laser), idempotency_key=key
        )

    assert answered.value.submission == first
    assert Submission.objects.get() == first
    assert _stored_files(media_root) == stored


# --------------------------------------------------------------------------------------------
# submission_uploads_attach


@pytest.fixture
def draft(owner, laser):
    draft = submission_create(owner=owner, details=_details(laser))
    submission_uploads_attach(
        submission=draft,
        user=owner,
        files={Item.TRAJECTORY: Upload("first.csv", laser.trajectory)},
    )
    return draft


def test_several_files_and_runs_are_attached_at_once(draft, owner, laser):
    files = {Item.ALGORITHM: _files(laser)[Item.ALGORITHM], Item.REC: _files(laser)[Item.REC]}

    attached = submission_uploads_attach(
        submission=draft, user=owner, files=files, runs=_runs(laser)
    )

    assert [record.item for record in attached.files] == [Item.ALGORITHM, Item.REC]
    assert len(attached.runs) == len(laser.localization_runs)
    assert set(draft.files.values_list("item", flat=True)) == {
        Item.TRAJECTORY,
        Item.ALGORITHM,
        Item.REC,
    }


def test_a_bad_second_file_attaches_none_and_keeps_what_the_draft_had(
    draft, owner, laser, media_root
):
    before = _stored_files(media_root)
    files = {Item.ALGORITHM: _files(laser)[Item.ALGORITHM], Item.TRAJECTORY: BAD_TRAJECTORY}

    with pytest.raises(FormatError):
        submission_uploads_attach(submission=draft, user=owner, files=files)

    kept = draft.files.get()
    assert (kept.item, kept.original_name) == (Item.TRAJECTORY, "first.csv")
    assert stored_bytes(kept.file) == laser.trajectory
    assert _stored_files(media_root) == before


def test_a_bad_run_attaches_no_run(draft, owner, laser, media_root):
    before = _stored_files(media_root)
    good, *_ = _runs(laser)
    bad = RunUpload(good.dataset, good.kidnap + 1e3, Upload("run99.csv", laser.trajectory))

    with pytest.raises(SubmissionError, match="is not a kidnap timestamp"):
        submission_uploads_attach(submission=draft, user=owner, runs=[good, bad])

    assert not draft.localization_runs.exists()
    assert _stored_files(media_root) == before


def test_a_run_attached_again_replaces_the_stored_one_once_it_commits(
    draft, owner, laser, media_root, django_capture_on_commit_callbacks
):
    first, second, *_ = _runs(laser)
    submission_uploads_attach(submission=draft, user=owner, runs=[first])
    old = draft.localization_runs.get().file.name
    again = RunUpload(first.dataset, first.kidnap, Upload("again.csv", second.upload.open().read()))

    with django_capture_on_commit_callbacks(execute=True):
        submission_uploads_attach(submission=draft, user=owner, runs=[again])

    run = draft.localization_runs.get()
    assert run.original_name == "again.csv"
    assert stored_bytes(run.file) == second.upload.open().read()
    assert not (media_root / old).exists()


def test_the_same_kidnap_twice_in_one_attach_keeps_the_later_run_only(
    draft, owner, laser, media_root, django_capture_on_commit_callbacks
):
    first, second, *_ = _runs(laser)
    later = RunUpload(first.dataset, first.kidnap, Upload("later.csv", second.upload.open().read()))
    before = _stored_files(media_root)

    with django_capture_on_commit_callbacks(execute=True):
        attached = submission_uploads_attach(submission=draft, user=owner, runs=[first, later])

    run = draft.localization_runs.get()
    assert [r.pk for r in attached.runs] == [run.pk]
    assert run.original_name == "later.csv"
    # The earlier one's stored file went with it: only the kept run's file is new.
    assert sorted(set(_stored_files(media_root)) - set(before)) == [media_root / run.file.name]


def test_attaching_every_run_takes_a_bounded_number_of_queries(
    draft, owner, laser, django_assert_max_num_queries
):
    runs = _runs(laser)
    assert len(runs) >= 5  # the demo BS has a run for each kidnap of its other datasets
    # Not one INSERT and one SELECT per run: a lock, the old runs, each dataset and its
    # kidnaps once, one INSERT.
    with django_assert_max_num_queries(12):
        attached = submission_uploads_attach(submission=draft, user=owner, runs=runs)
    assert len(attached.runs) == len(runs) == draft.localization_runs.count()
    assert all(run.pk is not None for run in attached.runs)


def test_a_replaced_file_goes_once_the_attach_commits(
    draft, owner, laser, media_root, django_capture_on_commit_callbacks
):
    old = draft.files.get().file.name
    with django_capture_on_commit_callbacks(execute=True):
        submission_uploads_attach(
            submission=draft,
            user=owner,
            files={Item.TRAJECTORY: Upload("second.csv", laser.trajectory)},
        )

    assert draft.files.get().original_name == "second.csv"
    assert not (media_root / old).exists()
    assert len(_stored_files(media_root)) == 1


def test_only_the_owner_attaches_and_nothing_is_stored_for_others(draft, laser, media_root):
    before = _stored_files(media_root)

    with pytest.raises(SubmissionPermissionError):
        submission_uploads_attach(
            submission=draft, user=UserFactory(), files={Item.REC: _files(laser)[Item.REC]}
        )

    assert _stored_files(media_root) == before
