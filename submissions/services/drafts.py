"""Drafts: create one (with its files, or filled and submitted at once), change its details,
delete it, or copy a final BS into a new one."""

from __future__ import annotations

from collections.abc import Iterable, Mapping

from django.contrib.auth.models import AbstractBaseUser
from django.core.files.base import File
from django.db import transaction

from portal.stored import stored_open
from submissions.models import (
    LocalizationRun,
    RobotTrajectory,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.services.details import Details, apply_details
from submissions.services.errors import SubmissionError
from submissions.services.files import (
    NO_FILES,
    Attached,
    RunUpload,
    Upload,
    all_or_nothing,
    attach_uploads,
    discard_stored,
)
from submissions.services.ownership import locked_own
from submissions.services.request_keys import IdempotencyKey, request_key_claim
from submissions.services.robots import RobotUpload, attach_robots
from submissions.services.submit import submission_submit


@transaction.atomic
def submission_create(*, owner: AbstractBaseUser, details: Details) -> Submission:
    """A new draft: private to its owner until it is submitted."""
    submission = Submission(owner=owner, status=Status.DRAFT)
    streams = apply_details(submission, details)
    submission.save()
    submission.sensor_streams.add(*streams)  # a new BS has none to compare with, as set() would
    return submission


@transaction.atomic
def submission_update(
    *, submission: Submission, user: AbstractBaseUser, details: Details
) -> Submission:
    submission = locked_own(submission, user, draft=True)
    old_location = submission.bp_instance.dataset.location_id
    streams = apply_details(submission, details)
    submission.save()
    submission.sensor_streams.set(streams)
    if details.bp_instance.dataset.location_id != old_location:
        # SLE runs localize in the location's datasets: another location's runs are moot.
        runs = list(submission.localization_runs.all())
        names = [(run.file.storage, run.file.name) for run in runs]
        submission.localization_runs.all().delete()
        transaction.on_commit(lambda: discard_stored(names))
    return submission


def _create_with_uploads(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload],
    idempotency_key: IdempotencyKey | None,
    stored: list[tuple[object, str]],
    robots: Iterable[RobotUpload] = (),
) -> tuple[Submission, Attached]:
    submission = submission_create(owner=owner, details=details)
    if idempotency_key is not None:  # before the files: a duplicate waits, unread
        request_key_claim(submission=submission, idempotency_key=idempotency_key)
    attached = attach_uploads(submission, files, runs, stored, new=True)
    attach_robots(submission, robots, stored)
    return submission, attached


def submission_create_draft(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload] = NO_FILES,
    runs: Iterable[RunUpload] = (),
    robots: Iterable[RobotUpload] = (),
    idempotency_key: IdempotencyKey | None = None,
) -> Submission:
    """A new draft with the files (item → upload) and SLE runs given, in one transaction: all
    of it is stored, or nothing (a refused file leaves no row and no stored file).

    With `idempotency_key`, RequestAnswered if the key's first request already made a BS
    (this one then stores nothing)."""
    with all_or_nothing() as stored:
        submission, _ = _create_with_uploads(
            owner=owner,
            details=details,
            files=files,
            runs=runs,
            robots=robots,
            idempotency_key=idempotency_key,
            stored=stored,
        )
        return submission


def submission_create_complete(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload] = (),
    robots: Iterable[RobotUpload] = (),
    idempotency_key: IdempotencyKey | None = None,
) -> Submission:
    """Create, fill and submit a BS in one transaction: all of it is stored, or nothing.

    With `idempotency_key`, RequestAnswered if the key's first request already made a BS
    (this one then stores nothing)."""
    with all_or_nothing() as stored:
        submission, attached = _create_with_uploads(
            owner=owner,
            details=details,
            files=files,
            runs=runs,
            robots=robots,
            idempotency_key=idempotency_key,
            stored=stored,
        )
        # Every file of the new BS was checked just now: submit takes the tables those
        # checks read rather than reading them back from storage and parsing them again.
        return submission_submit(submission=submission, user=owner, tables=attached.tables)


def submission_delete_draft(*, submission: Submission, user: AbstractBaseUser) -> None:
    with transaction.atomic():
        # A draft is its owner's alone, curators' no more.
        locked = locked_own(submission, user, draft=True)
        names = [(f.file.storage, f.file.name) for f in locked.files.all()]
        names += [(r.file.storage, r.file.name) for r in locked.localization_runs.all()]
        names += [(r.file.storage, r.file.name) for r in locked.robot_trajectories.all()]
        locked.delete()
        transaction.on_commit(lambda: [storage.delete(name) for storage, name in names])


# The states a BS can be copied from: final ones. A draft is edited, not copied; a BS in
# scoring may still end scored.
COPYABLE = frozenset({Status.FAILED, Status.SCORED})


# What a new draft holds in place of the original's scoring bookkeeping and publication.
_FRESH_DRAFT = {
    "status": Status.DRAFT,
    "published": False,
    "published_at": None,
    "attempts": 0,
    "lease_until": None,
    "current_measure": "",
    "failure": "",
    "submitted_at": None,
    "scored_at": None,
}


def _copy_record(
    record: SubmissionFile | LocalizationRun | RobotTrajectory,
    submission: Submission,
    stored: list[tuple[object, str]],
) -> None:
    """A row like `record` in `submission`, with its own copy of the file: separate files, so
    that deleting either BS never breaks the other. Streamed through the storage API (files
    may live on another machine)."""
    model = type(record)
    own = {"id", "submission", "file", "uploaded_at"}
    values = {
        f.attname: getattr(record, f.attname)
        for f in model._meta.concrete_fields
        if f.name not in own
    }
    new = model(submission=submission, **values)
    with stored_open(record.file) as handle:
        new.file.save(record.original_name, File(handle), save=False)
    stored.append((new.file.storage, new.file.name))
    new.save()


def submission_copy(*, user: AbstractBaseUser, submission: Submission) -> Submission:
    """A new draft of `user`'s with every detail, item file and SLE run of their failed or
    scored `submission`, which stays as it is. Only the owner copies a BS: a copy is submitted
    under the owner's name and contacts, which nobody else may reuse (curators neither)."""
    with all_or_nothing() as stored:
        original = locked_own(submission, user, draft=False)
        if original.status not in COPYABLE:
            what = (
                "a draft is changed, not copied"
                if original.status == Status.DRAFT
                else "wait until its scoring has ended"
            )
            raise SubmissionError(f"the BS is {original.status}: {what}", code="not_copyable")
        copy = Submission.objects.get(pk=original.pk)
        copy.pk = None
        copy._state.adding = True
        for name, value in _FRESH_DRAFT.items():
            setattr(copy, name, value)
        copy.owner = user
        copy.copied_from = original
        copy.save()
        copy.sensor_streams.set(original.sensor_streams.all())
        records = [
            *original.files.all(),
            *original.localization_runs.all(),
            *original.robot_trajectories.all(),
        ]
        for record in records:
            _copy_record(record, copy, stored)
        return copy
