"""Changes to Benchmark Solutions: the only code that writes a Submission or its files.

Every function takes keyword arguments, checks who may do it and in which state, and raises
`SubmissionError` (or the engine's `FormatError` for a bad file) with the field it concerns,
so that the form, the API and the command line show the same texts.
"""

from __future__ import annotations

import functools
import hashlib
import io
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import datetime, timedelta
from types import MappingProxyType
from typing import BinaryIO, TypeVar

from django.conf import settings
from django.contrib.auth import get_user_model
from django.contrib.auth.models import AbstractBaseUser
from django.core.files.base import File
from django.core.files.uploadedfile import UploadedFile
from django.db import IntegrityError, transaction
from django.utils import timezone

from catalog.models import BPInstance, Dataset, SensorStream
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.parsing import KidnapSet
from groundtruth.selectors import dataset_time_span, series_current_version, version_parse
from portal.errors import DomainError
from portal.stored import stored_bytes, stored_open
from scoring.engine import readers
from scoring.engine.align import associated_points
from scoring.engine.errors import ScoringError
from scoring.engine.text import text_problem
from scoring.engine.uploads import safe_display_name
from submissions.hashing import HashingReader
from submissions.models import (
    DATA_ITEMS,
    Item,
    LocalizationRun,
    RequestKey,
    RTSource,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.scoreability import submission_scoring_problems
from submissions.selectors import Quota, quota_of
from submissions.signals import (
    submission_publication_changed,
    submission_publishing,
    submission_queued,
)
from submissions.validation import check_item, check_localization_run, check_size, size_of

# Kidnap timestamps are typed by hand into manifests: a microsecond is the same instant.
KIDNAP_TOLERANCE_S = 1e-6

T = TypeVar("T")


class SubmissionError(DomainError):
    """A change of a BS that cannot be made; `field` names the form field or item concerned."""

    def __init__(self, message: str, *, field: str | None = None, code: str = "invalid"):
        super().__init__(message)
        self.message = message
        self.field = field
        self.code = code


class SubmissionPermissionError(SubmissionError):
    def __init__(self, message: str = "only the author of a BS may change it"):
        super().__init__(message, code="permission_denied")


@dataclass(frozen=True)
class Upload:
    """A file as it arrived: the name the submitter gave it, and its content as bytes or as a
    seekable binary file (a form's or the API's upload, which Django spools to disk past
    FILE_UPLOAD_MAX_MEMORY_SIZE). A file is checked, hashed and stored a chunk at a time,
    never read whole, so that an upload of any size costs a request a few MB."""

    name: str
    content: bytes | BinaryIO

    @classmethod
    def received(cls, upload: UploadedFile, *, limit_item: str) -> Upload:
        """A form's or the API's upload as Django spooled it (to disk past 2 MB), refused by
        its size against `limit_item`'s limit before any of it is read (FormatError)."""
        check_size(limit_item, upload.size, safe_display_name(upload.name))
        return cls(name=upload.name, content=upload)

    def open(self) -> BinaryIO:
        """The content from its start."""
        if isinstance(self.content, bytes):
            return io.BytesIO(self.content)
        self.content.seek(0)
        return self.content

    def sha256(self) -> str:
        """Hashed once: a submission with an Idempotency-Key needs it before storing too."""
        return self._sha256

    @functools.cached_property
    def _sha256(self) -> str:
        digest = hashlib.sha256()
        stream = self.open()
        while chunk := stream.read(1024 * 1024):
            digest.update(chunk)
        return digest.hexdigest()

    def size(self) -> int:
        return size_of(self.open())

    def checked(self, check: Callable[[BinaryIO], T]) -> T:
        """`check(stream)` of the content, hashing it as the check reads: when the check read
        it all (a table, a document, a trajectory) storing it is the only other read."""
        reader = HashingReader(self.open())
        result = check(reader)  # a seekable binary stream, as BinaryIO reads
        digest = reader.sha256()
        if digest is not None:
            self.__dict__.setdefault("_sha256", digest)  # functools.cached_property's slot
        return result


@dataclass(frozen=True)
class RunUpload:
    dataset: str
    kidnap: float
    upload: Upload


@dataclass
class Details:
    """Items 1–4, 9 and the submitter's choices (what the first steps of the form collect)."""

    bp_instance: BPInstance | None  # None only for `details_problems` (not chosen yet)
    title: str
    authors: list[str]
    corresponding_name: str
    corresponding_email: str
    faculty_name: str = ""
    faculty_email: str = ""
    sensor_streams: list[str] = field(default_factory=list)
    scale_known: bool = True
    features_derived: bool = False
    trajectory_interpolated: bool = False
    rt_source: str = RTSource.FIT_TRAJECTORY
    rt_value: tuple[float, float, float] | None = None
    mapping_gt_version: int | None = None


def _check_owner(submission: Submission, user: AbstractBaseUser) -> None:
    if submission.owner_id != user.pk:
        raise SubmissionPermissionError()


def _check_draft(submission: Submission) -> None:
    if submission.status != Status.DRAFT:
        raise SubmissionError(
            f"the BS is {submission.status}: only a draft can be changed", code="not_draft"
        )


def _locked_own(submission: Submission, user: AbstractBaseUser, *, draft: bool) -> Submission:
    """The BS's row under a lock (inside the caller's transaction), if `user` owns it and,
    with `draft`, it is still a draft."""
    locked = Submission.objects.select_for_update().get(pk=submission.pk)
    _check_owner(locked, user)
    if draft:
        _check_draft(locked)
    return locked


class SubmissionQuotaExceeded(SubmissionError):
    """The user's daily submission quota is used up; `retry_after` is in seconds (from now
    to the next UTC midnight, when it resets)."""

    def __init__(self, quota: Quota):
        super().__init__(
            f"daily submission quota reached: {quota.used} of {quota.limit} BSs submitted "
            "today (UTC); it resets at 00:00 UTC, and BSs whose scoring failed do not count.",
            code="quota_exceeded",
        )
        self.quota = quota
        self.retry_after = max(1.0, (quota.resets_at - timezone.now()).total_seconds())


def submission_quota_check(*, user: AbstractBaseUser) -> None:
    """Refuse at once if the user's quota is used up (no lock: a cheap early answer before
    a request's files are read; `submission_submit` decides under its lock)."""
    quota = quota_of(user)
    if quota.remaining <= 0:
        raise SubmissionQuotaExceeded(quota)


def _lock_user(user: AbstractBaseUser) -> None:
    """Serialise the submissions of one user until the transaction ends, so that two
    concurrent ones cannot both see the last place of the quota free."""
    get_user_model().objects.select_for_update().only("pk").get(pk=user.pk)


class SubmissionInvalid(SubmissionError):
    """Every problem of a BS's details at once (each a SubmissionError with its field), so
    that the form and the API list them all instead of one per save."""

    def __init__(self, problems: list[SubmissionError]):
        super().__init__(
            "; ".join(problem.message for problem in problems),
            field=problems[0].field,
            code=problems[0].code,
        )
        self.problems = problems


def details_problems(details: Details) -> list[SubmissionError]:
    """Every rule of items 1–4, 9, 15 and the choices that `details` breaks, in form order.

    Stores nothing. `details.bp_instance` may be None (not chosen yet): the rules that need
    it are then left for later.
    """
    problems: list[SubmissionError] = []

    def problem(message: str, field: str) -> None:
        problems.append(SubmissionError(message, field=field))

    problems += _text_problems(details)
    if not details.title.strip():
        problem("item 1: the BS needs a title", "title")
    if not [a for a in details.authors if a.strip()]:
        problem("item 2: name at least one author", "authors")
    if not details.corresponding_name.strip() or not details.corresponding_email.strip():
        problem(
            "item 3: the corresponding author's name and email are required",
            "corresponding_email",
        )
    if bool(details.faculty_name.strip()) != bool(details.faculty_email.strip()):
        problem(
            "item 3: give both the faculty person's name and email, or neither", "faculty_email"
        )
    if details.rt_source not in RTSource.values:
        problem(f"unknown RT source {details.rt_source!r}", "rt_source")
    elif details.rt_source == RTSource.VALUE:
        if details.rt_value is None:
            problem("item 15: an RT given as a value needs x, y and theta", "rt_value")
        if not details.scale_known:
            problem(
                "a BS without known scale has its scale fitted: choose a fit as RT source",
                "rt_source",
            )
    if details.bp_instance is None:
        return problems
    streams = _streams_problem(details.bp_instance, details.sensor_streams)
    if streams is not None:
        problems.append(streams)
    if details.mapping_gt_version is not None and _mapping_version(details) is None:
        dataset = details.bp_instance.dataset
        problem(
            f"item 9: {dataset.location} has no mappingGT version {details.mapping_gt_version}",
            "mapping_gt_version",
        )
    return problems


CORRESPONDING = ("corresponding_name", "corresponding_email")


def _text_problems(details: Details | Submission) -> list[SubmissionError]:
    """The text items that hold a control or bidi character (scoring.engine.text)."""
    problems = []
    for text, what, where in _texts(details):
        why = text_problem(text, what=what)
        if why is not None:
            problems.append(SubmissionError(why, field=where))
    return problems


def _texts(details: Details | Submission) -> list[tuple[str, str, str]]:
    """(text, its name in a message, its field) of every text item another person reads."""
    return [
        (details.title, "item 1: the title", "title"),
        *(
            (author, f"item 2: author {number}", "authors")
            for number, author in enumerate(details.authors, start=1)
        ),
        (details.corresponding_name, "item 3: the corresponding author's name", CORRESPONDING[0]),
        (details.corresponding_email, "item 3: the corresponding author's email", CORRESPONDING[1]),
        (details.faculty_name, "item 3: the faculty person's name", "faculty_name"),
        (details.faculty_email, "item 3: the faculty person's email", "faculty_email"),
    ]


def _mapping_version(details: Details) -> GroundTruthVersion | None:
    return GroundTruthVersion.objects.filter(
        series__kind=GroundTruthKind.CORNERS,
        series__location=details.bp_instance.dataset.location_id,
        number=details.mapping_gt_version,
    ).first()


def _streams_problem(instance: BPInstance, streams: list[str]) -> SubmissionError | None:
    dataset = instance.dataset
    available = sorted(dataset.sensor_streams.values_list("key", flat=True))
    unknown = sorted(set(streams) - set(available))
    if unknown:
        return SubmissionError(
            f"{', '.join(unknown)}: not a sensor stream of {dataset.key} "
            f"(it has {', '.join(available)})",
            field="sensor_streams",
        )
    if not streams:
        return SubmissionError("name the sensor streams the BS used", field="sensor_streams")
    try:
        _check_streams_fit_bp(instance, set(streams))
    except SubmissionError as error:
        return error
    return None


def _apply_details(submission: Submission, details: Details) -> list[SensorStream]:
    problems = details_problems(details)
    if problems:
        raise SubmissionInvalid(problems)
    title = details.title.strip()
    dataset = details.bp_instance.dataset
    available = {s.key: s for s in dataset.sensor_streams.all()}
    version = _mapping_version(details) if details.mapping_gt_version is not None else None
    submission.bp_instance = details.bp_instance
    submission.title = title[:200]
    submission.authors = [a.strip() for a in details.authors if a.strip()]
    submission.corresponding_name = details.corresponding_name.strip()
    submission.corresponding_email = details.corresponding_email.strip()
    submission.faculty_name = details.faculty_name.strip()
    submission.faculty_email = details.faculty_email.strip()
    submission.scale_known = details.scale_known
    submission.features_derived = details.features_derived
    submission.trajectory_interpolated = details.trajectory_interpolated
    submission.rt_source = details.rt_source
    submission.rt_x, submission.rt_y, submission.rt_theta = details.rt_value or (None,) * 3
    submission.mapping_gt_version = version
    return [available[key] for key in details.sensor_streams]


def _check_streams_fit_bp(instance: BPInstance, used: set[str]) -> None:
    bp = instance.bp
    if bp.any_two_streams:
        sensing = used - {"imu", "odometry"}
        if len(sensing) < 1 or len(used) < 2:
            raise SubmissionError(
                f"{bp.name} uses streams from more than one sensor", field="sensor_streams"
            )
        return
    allowed = set(bp.sensor_streams.values_list("key", flat=True))
    extra = sorted(used - allowed)
    if extra:
        raise SubmissionError(
            f"{bp.name} uses {', '.join(sorted(allowed))} only: {', '.join(extra)} "
            "belongs to another BP (Multisensor SLAM combines streams)",
            field="sensor_streams",
        )
    required = allowed - {"imu", "odometry"}
    if not required & used:
        raise SubmissionError(
            f"{bp.name} is solved from {', '.join(sorted(required))}", field="sensor_streams"
        )


@transaction.atomic
def submission_create(*, owner: AbstractBaseUser, details: Details) -> Submission:
    """A new draft: private to its owner until it is submitted."""
    submission = Submission(owner=owner, status=Status.DRAFT)
    streams = _apply_details(submission, details)
    submission.save()
    submission.sensor_streams.set(streams)
    return submission


@transaction.atomic
def submission_update(
    *, submission: Submission, user: AbstractBaseUser, details: Details
) -> Submission:
    submission = _locked_own(submission, user, draft=True)
    old_location = submission.bp_instance.dataset.location_id
    streams = _apply_details(submission, details)
    submission.save()
    submission.sensor_streams.set(streams)
    if details.bp_instance.dataset.location_id != old_location:
        # SLE runs localize in the location's datasets: another location's runs are moot.
        runs = list(submission.localization_runs.all())
        names = [(run.file.storage, run.file.name) for run in runs]
        submission.localization_runs.all().delete()
        transaction.on_commit(lambda: _discard(names))
    return submission


def _store_file(
    submission: Submission, item: str, upload: Upload, stored: list[tuple[object, str]]
) -> SubmissionFile:
    """Check and store one item's file; its storage name joins `stored`, so that the caller
    can delete it if the transaction does not commit (files are not transactional)."""
    name = safe_display_name(upload.name)
    span = dataset_time_span(submission.bp_instance.dataset) if item == Item.REC else None
    checked = upload.checked(lambda stream: check_item(item, stream, name, dataset_span=span))
    record = SubmissionFile(
        submission=submission,
        item=item,
        original_name=name,
        content_type=checked.content_type,
        sha256=upload.sha256(),
        size=upload.size(),
        summary=checked.detail,
    )
    record.file.save(name, File(upload.open()), save=False)
    stored.append((record.file.storage, record.file.name))
    return record


def _discard(stored: list[tuple[object, str]]) -> None:
    for storage, name in stored:
        storage.delete(name)


@contextmanager
def _all_or_nothing() -> Iterator[list[tuple[object, str]]]:
    """One transaction, and the list of the files stored in it (storage, name): files are not
    transactional, so the ones of a transaction that does not commit are deleted."""
    stored: list[tuple[object, str]] = []
    try:
        with transaction.atomic():
            yield stored
    except BaseException:
        _discard(stored)
        raise


def _delete_on_commit(record: SubmissionFile | LocalizationRun) -> None:
    """The row goes now, its file once the transaction commits (a rollback keeps both)."""
    storage, name = record.file.storage, record.file.name
    record.delete()
    transaction.on_commit(lambda: storage.delete(name))


@dataclass(frozen=True)
class Attached:
    """What one attach stored: the item files in the order given, and the SLE runs."""

    files: list[SubmissionFile]
    runs: list[LocalizationRun]


NO_FILES: Mapping[str, Upload] = MappingProxyType({})


def _attach(
    submission: Submission,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload],
    stored: list[tuple[object, str]],
) -> Attached:
    """Check and store every file and run in `submission` (locked by the caller, or new in
    its transaction), each replacing the one of its item or kidnap; the storage names join
    `stored`. The first refused one raises (FormatError, SubmissionError)."""
    for item in files:
        if item not in Item.values:
            raise SubmissionError(f"unknown item {item!r}", field=item)
    attached = Attached(files=[], runs=[])
    for item, upload in files.items():
        old = submission.files.filter(item=item).first()
        record = _store_file(submission, item, upload, stored)
        if old is not None:
            _delete_on_commit(old)
        record.save()
        attached.files.append(record)
    if attached.files:
        Submission.objects.filter(pk=submission.pk).update(updated_at=timezone.now())
    for run in runs:
        record = _store_run(submission, run, stored)
        old = submission.localization_runs.filter(dataset=record.dataset, kidnap=record.kidnap)
        for previous in old:
            _delete_on_commit(previous)
        record.save()
        attached.runs.append(record)
    return attached


def submission_uploads_attach(
    *,
    submission: Submission,
    user: AbstractBaseUser,
    files: Mapping[str, Upload] = NO_FILES,
    runs: Iterable[RunUpload] = (),
) -> Attached:
    """Check and store several item files (item → upload) and SLE runs in the owner's draft,
    all or nothing: one refused file stores none of them, and the files already stored for
    the others are deleted. Each replaces the draft's file of its item, or its run of the same
    dataset and kidnap timestamp (those go once it commits).

    Call it outside a transaction: inside one that later rolls back, its files would stay.
    """
    with _all_or_nothing() as stored:
        locked = _locked_own(submission, user, draft=True)
        return _attach(locked, files, runs, stored)


def submission_file_attach(
    *, submission: Submission, user: AbstractBaseUser, item: str, upload: Upload
) -> SubmissionFile:
    """Check one item's file and store it in the draft, replacing a previous one."""
    attached = submission_uploads_attach(submission=submission, user=user, files={item: upload})
    return attached.files[0]


def _kidnap_set(dataset: Dataset) -> KidnapSet | None:
    series = dataset.gt_series.filter(kind=GroundTruthKind.KIDNAPS).first()
    version = series_current_version(series) if series else None
    parsed = version_parse(version) if version else None
    return parsed if isinstance(parsed, KidnapSet) else None


def _store_run(
    submission: Submission, run: RunUpload, stored: list[tuple[object, str]]
) -> LocalizationRun:
    dataset = Dataset.objects.filter(key=run.dataset).first()
    location = submission.bp_instance.dataset.location_id
    if dataset is None or dataset.location_id != location:
        raise SubmissionError(
            f"SLE: {run.dataset} is not a dataset of the BS's location", field="sle_runs"
        )
    if dataset.pk == submission.bp_instance.dataset_id:
        raise SubmissionError(
            f"SLE: localization runs come from the location's other datasets, not from "
            f"{dataset.key}, the dataset the map was built on (D4.1)",
            field="sle_runs",
        )
    kidnaps = _kidnap_set(dataset)
    if kidnaps is None:
        raise SubmissionError(f"SLE: {dataset.key} has no kidnap timestamps yet", field="sle_runs")
    matches = [float(t) for t in kidnaps.t if abs(float(t) - run.kidnap) <= KIDNAP_TOLERANCE_S]
    if not matches:
        raise SubmissionError(
            f"SLE: {run.kidnap:.6f} is not a kidnap timestamp of {dataset.key}", field="sle_runs"
        )
    kidnap = matches[0]  # filed under the ground truth's own value, so replacing finds it
    name = safe_display_name(run.upload.name)
    run.upload.checked(lambda stream: check_localization_run(stream, name))
    record = LocalizationRun(
        submission=submission,
        dataset=dataset,
        kidnap=kidnap,
        original_name=name,
        sha256=run.upload.sha256(),
        size=run.upload.size(),
    )
    record.file.save(name, File(run.upload.open()), save=False)
    stored.append((record.file.storage, record.file.name))
    return record


def submission_run_attach(
    *, submission: Submission, user: AbstractBaseUser, run: RunUpload
) -> LocalizationRun:
    """Check and store one SLE localization run in the draft (replacing the same kidnap's)."""
    return submission_uploads_attach(submission=submission, user=user, runs=[run]).runs[0]


def missing_items(submission: Submission) -> list[tuple[str, str]]:
    """(item, why) for every item D4.1 requires that the draft lacks, in item order."""
    # Read through .all(): a list of drafts prefetches them (submissions_listed_of).
    present = {file.item for file in submission.files.all()}
    required: list[tuple[str, str]] = [
        (Item.ALGORITHM, "item 5 is required"),
        (Item.FULL_OUTPUT, "item 7 is required"),
        (Item.OUTPUT_FORMAT, "item 8 is required"),
        (Item.TRAJECTORY, "item 13 is required: ATE is mandatory"),
        (Item.RT_EXPLANATION, "item 15 is required"),
        (Item.REC, "the REC file is required: REC is mandatory"),
    ]
    if Item.FEATURES in present or Item.ASSOCIATIONS in present:
        required.append((Item.FEATURES, "item 10 goes with the associations (item 11)"))
        required.append((Item.ASSOCIATIONS, "item 11 goes with the features (item 10)"))
    if submission.features_derived:
        required.append((Item.FEATURE_PROCEDURE, "item 12 is required: the features were derived"))
    if submission.trajectory_interpolated:
        required.append(
            (Item.INTERPOLATION, "item 14 is required: the trajectory was interpolated")
        )
    if submission.localization_runs.all():
        required.append((Item.SLE_ALGORITHM, "SLE runs need the localization algorithm's document"))
    if submission.rt_source == RTSource.FIT_CORNERS:
        required.append((Item.FEATURES, "an RT fitted to the corners needs the features"))
        required.append((Item.ASSOCIATIONS, "an RT fitted to the corners needs the associations"))
    seen: set[str] = set()
    missing = []
    for item, why in required:
        if item not in present and item not in seen:
            seen.add(item)
            missing.append((item, why))
    return missing


def _check_map_material(submission: Submission) -> None:
    """Associations must name known corners and features (D4.1: "each id known")."""
    files = {f.item: f for f in submission.files.filter(item__in=DATA_ITEMS)}
    if Item.ASSOCIATIONS not in files:
        return
    if submission.mapping_gt_version is None:
        raise SubmissionError(
            "item 9: name the mappingGT version the associations refer to",
            field="mapping_gt_version",
        )
    features = readers.read_landmarks(
        stored_bytes(files[Item.FEATURES].file), name=files[Item.FEATURES].original_name
    )
    associations = readers.read_associations(
        stored_bytes(files[Item.ASSOCIATIONS].file), name=files[Item.ASSOCIATIONS].original_name
    )
    corners = version_parse(submission.mapping_gt_version)
    associated_points(features, corners, associations)  # the engine's own id check


def submission_submit(*, submission: Submission, user: AbstractBaseUser) -> Submission:
    """Commit the BS and its state `queued` in one transaction; scoring is enqueued on commit.

    Every path that submits (the form, the API's create and submit, the client) comes here,
    so the daily quota is checked here, under a lock of the user's row that is held until
    the commit: concurrent submissions of one user pass one at a time and each counts the
    ones committed before it (SubmissionQuotaExceeded past the quota).
    """
    with transaction.atomic():
        _lock_user(user)  # before the BS's row: always the same order, no deadlock
        locked = _locked_own(submission, user, draft=True)
        quota = quota_of(user)
        if quota.remaining <= 0:
            raise SubmissionQuotaExceeded(quota)
        # A draft copied from a BS stored before text items were checked still holds its text.
        unsafe = _text_problems(locked)
        if unsafe:
            raise SubmissionInvalid(unsafe)
        missing = missing_items(locked)
        if missing:
            item, why = missing[0]
            raise SubmissionError(why, field=item, code="incomplete")
        try:
            _check_map_material(locked)
        except ScoringError as error:  # a bad file, or an association naming an unknown id
            raise SubmissionError(str(error), field=Item.ASSOCIATIONS) from error
        # What would only fail on the worker, frozen: refused here, as the review page shows.
        unscoreable = submission_scoring_problems(locked)
        if unscoreable:
            first = unscoreable[0]
            raise SubmissionError(first.message, field=first.field, code="not_scoreable")
        now = timezone.now()
        locked.status = Status.QUEUED
        locked.submitted_at = now
        locked.attempts = 0
        locked.failure = ""
        locked.save()
        submission_queued.send(sender=Submission, submission=locked)  # scoring enqueues it
    return locked


def _create_with_uploads(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload],
    idempotency_key: IdempotencyKey | None,
    stored: list[tuple[object, str]],
) -> Submission:
    submission = submission_create(owner=owner, details=details)
    if idempotency_key is not None:  # before the files: a duplicate waits, unread
        request_key_claim(submission=submission, idempotency_key=idempotency_key)
    _attach(submission, files, runs, stored)
    return submission


def submission_create_draft(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload] = NO_FILES,
    runs: Iterable[RunUpload] = (),
    idempotency_key: IdempotencyKey | None = None,
) -> Submission:
    """A new draft with the files (item → upload) and SLE runs given, in one transaction: all
    of it is stored, or nothing (a refused file leaves no row and no stored file).

    With `idempotency_key`, RequestAnswered if the key's first request already made a BS
    (this one then stores nothing)."""
    with _all_or_nothing() as stored:
        return _create_with_uploads(
            owner=owner,
            details=details,
            files=files,
            runs=runs,
            idempotency_key=idempotency_key,
            stored=stored,
        )


def submission_create_complete(
    *,
    owner: AbstractBaseUser,
    details: Details,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload] = (),
    idempotency_key: IdempotencyKey | None = None,
) -> Submission:
    """Create, fill and submit a BS in one transaction: all of it is stored, or nothing.

    With `idempotency_key`, RequestAnswered if the key's first request already made a BS
    (this one then stores nothing)."""
    with _all_or_nothing() as stored:
        submission = _create_with_uploads(
            owner=owner,
            details=details,
            files=files,
            runs=runs,
            idempotency_key=idempotency_key,
            stored=stored,
        )
        return submission_submit(submission=submission, user=owner)


@dataclass(frozen=True)
class IdempotencyKey:
    """A client's Idempotency-Key for one creating request, and that request's fingerprint:
    the same key with another fingerprint is another request, refused."""

    key: str
    fingerprint: str


class RequestKeyReused(SubmissionError):
    def __init__(self, key: str):
        super().__init__(
            f"Idempotency-Key {key!r} came with another request (other details or files) "
            "before: send a new key for a new submission",
            field="Idempotency-Key",
            code="idempotency_key_reused",
        )


class RequestAnswered(Exception):  # an answer to give, not an error
    """The key's first request created `submission`: give its answer again. Raised inside
    the creating transaction, so that what this request made rolls back."""

    def __init__(self, submission: Submission):
        super().__init__(f"already answered with BS {submission.pk}")
        self.submission = submission


def _request_key_cutoff(now: datetime | None = None) -> datetime:
    retention = timedelta(seconds=settings.SUBMISSION_REQUEST_KEY_RETENTION_S)
    return (now or timezone.now()) - retention


def request_key_answer(
    *, owner: AbstractBaseUser, key: str, fingerprint: Callable[[], str]
) -> Submission | None:
    """The BS that the key's first request created, or None if the key is new (or older
    than SUBMISSION_REQUEST_KEY_RETENTION_S); RequestKeyReused if that request was another.

    `fingerprint` is called only for a key seen before, so that a new key costs no read of
    the request's files."""
    first = (
        RequestKey.objects.filter(owner=owner, key=key, created_at__gte=_request_key_cutoff())
        .select_related("submission")
        .first()
    )
    if first is None:
        return None
    if first.fingerprint != fingerprint():
        raise RequestKeyReused(key)
    return first.submission


def request_key_claim(*, submission: Submission, idempotency_key: IdempotencyKey) -> None:
    """Take the key for the new `submission`, early in the transaction that creates it (the
    caller's), so that the key's row commits with the BS or not at all.

    A concurrent request with the same key waits here, on the unique constraint, until the
    first one ends: then it raises RequestAnswered with the first one's BS (or
    RequestKeyReused), or takes the key itself if the first one rolled back.
    """
    owner = submission.owner
    key = idempotency_key.key
    # An expired key not pruned yet is free again.
    RequestKey.objects.filter(owner=owner, key=key, created_at__lt=_request_key_cutoff()).delete()
    try:
        with transaction.atomic():
            RequestKey.objects.create(
                owner=owner,
                key=key,
                fingerprint=idempotency_key.fingerprint,
                submission=submission,
            )
    except IntegrityError:
        # Read committed: this query sees the row of the request that made us wait.
        first = request_key_answer(
            owner=owner, key=key, fingerprint=lambda: idempotency_key.fingerprint
        )
        if first is None:
            raise
        raise RequestAnswered(first) from None


def request_keys_prune(*, now: datetime | None = None) -> int:
    """Forget the keys older than SUBMISSION_REQUEST_KEY_RETENTION_S; how many went."""
    deleted, _ = RequestKey.objects.filter(created_at__lt=_request_key_cutoff(now)).delete()
    return deleted


def _admissibility_problem(submission: Submission) -> str | None:
    """The first reason a receiver of submission_publishing gives (scoring's: ATE and REC)."""
    answers = submission_publishing.send(sender=Submission, submission=submission)
    return next((problem for _, problem in answers if problem), None)


@transaction.atomic
def submission_publish(*, submission: Submission, user: AbstractBaseUser) -> Submission:
    """Show a scored BS in the score table; refused without its mandatory measures."""
    locked = _locked_own(submission, user, draft=False)
    if locked.status != Status.SCORED:
        raise SubmissionError(
            f"only a scored BS can be published; this one is {locked.status}", code="not_scored"
        )
    problem = _admissibility_problem(locked)
    if problem:
        raise SubmissionError(f"not admissible: {problem}", code="not_admissible")
    locked.published = True
    locked.published_at = locked.published_at or timezone.now()
    locked.save(update_fields=["published", "published_at", "updated_at"])
    _table_publish(locked)
    return locked


def _table_publish(submission: Submission) -> None:
    # The table is scoring's read model: it follows.
    submission_publication_changed.send(sender=Submission, submission=submission)


@transaction.atomic
def submission_hide(*, submission: Submission, user: AbstractBaseUser) -> Submission:
    """Unpublish: D4.1 lets an author keep a BS out of the score table."""
    locked = _locked_own(submission, user, draft=False)
    locked.published = False
    locked.save(update_fields=["published", "updated_at"])
    _table_publish(locked)
    return locked


def submission_delete_draft(*, submission: Submission, user: AbstractBaseUser) -> None:
    with transaction.atomic():
        # A draft is its owner's alone, curators' no more.
        locked = _locked_own(submission, user, draft=True)
        names = [(f.file.storage, f.file.name) for f in locked.files.all()]
        names += [(r.file.storage, r.file.name) for r in locked.localization_runs.all()]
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
    record: SubmissionFile | LocalizationRun,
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
    with _all_or_nothing() as stored:
        original = _locked_own(submission, user, draft=False)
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
        for record in [*original.files.all(), *original.localization_runs.all()]:
            _copy_record(record, copy, stored)
        return copy
