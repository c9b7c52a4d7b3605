"""A BS's files: an upload as it arrived, and checking and storing item files and SLE runs in
a draft, all or nothing (files are not transactional: the ones of a rollback are deleted)."""

from __future__ import annotations

import functools
import hashlib
import io
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import BinaryIO, TypeVar

from django.contrib.auth.models import AbstractBaseUser
from django.core.files.base import File
from django.core.files.uploadedfile import UploadedFile
from django.db import transaction
from django.utils import timezone

from catalog.models import Dataset
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.parsing import KidnapSet
from groundtruth.selectors import dataset_time_span, version_parse
from scoring.engine.uploads import safe_display_name
from submissions.hashing import HashingReader
from submissions.models import Item, LocalizationRun, Submission, SubmissionFile
from submissions.services.errors import SubmissionError
from submissions.services.ownership import locked_own
from submissions.validation import check_localization_run, check_size, read_item, size_of

# Kidnap timestamps are typed by hand into manifests: a microsecond is the same instant.
KIDNAP_TOLERANCE_S = 1e-6


T = TypeVar("T")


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


def _store_file(
    submission: Submission, item: str, upload: Upload, stored: list[tuple[object, str]]
) -> tuple[SubmissionFile, object | None]:
    """Check and store one item's file; its storage name joins `stored`, so that the caller
    can delete it if the transaction does not commit (files are not transactional). With the
    record, what the check read of a small table (`read_item`; None for other items)."""
    name = safe_display_name(upload.name)
    span = dataset_time_span(submission.bp_instance.dataset) if item == Item.REC else None
    checked, table = upload.checked(lambda stream: read_item(item, stream, name, dataset_span=span))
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
    return record, table


def discard_stored(stored: list[tuple[object, str]]) -> None:
    for storage, name in stored:
        storage.delete(name)


@contextmanager
def all_or_nothing() -> Iterator[list[tuple[object, str]]]:
    """One transaction, and the list of the files stored in it (storage, name): files are not
    transactional, so the ones of a transaction that does not commit are deleted."""
    stored: list[tuple[object, str]] = []
    try:
        with transaction.atomic():
            yield stored
    except BaseException:
        discard_stored(stored)
        raise


def _delete_on_commit(record: SubmissionFile | LocalizationRun) -> None:
    """The row goes now, its file once the transaction commits (a rollback keeps both)."""
    storage, name = record.file.storage, record.file.name
    record.delete()
    transaction.on_commit(lambda: storage.delete(name))


def _discard_on_commit(record: SubmissionFile | LocalizationRun) -> None:
    """A stored file whose row was never saved: deleted once the transaction commits."""
    storage, name = record.file.storage, record.file.name
    transaction.on_commit(lambda: storage.delete(name))


@dataclass(frozen=True)
class Attached:
    """What one attach stored: the item files in the order given, and the SLE runs; and
    `tables`, what the checks read of the small tables stored (item → the engine's Landmarks,
    Associations or RecLog), which submit's checks take instead of reading them back."""

    files: list[SubmissionFile]
    runs: list[LocalizationRun]
    tables: dict[str, object] = field(default_factory=dict)


NO_FILES: Mapping[str, Upload] = MappingProxyType({})


def attach_uploads(
    submission: Submission,
    files: Mapping[str, Upload],
    runs: Iterable[RunUpload],
    stored: list[tuple[object, str]],
    *,
    new: bool = False,
) -> Attached:
    """Check and store every file and run in `submission` (locked by the caller, or new in
    its transaction: `new`, which has nothing to replace), each replacing the one of its item
    or kidnap; the storage names join `stored`. The first refused one raises (FormatError,
    SubmissionError)."""
    for item in files:
        if item not in Item.values:
            raise SubmissionError(f"unknown item {item!r}", field=item)
    attached = Attached(files=[], runs=[])
    # One query for the files being replaced, not one per item (a new BS has none).
    previous_files = (
        {f.item: f for f in submission.files.filter(item__in=list(files))}
        if files and not new
        else {}
    )
    for item, upload in files.items():
        old = previous_files.get(item)
        record, table = _store_file(submission, item, upload, stored)
        if old is not None:
            _delete_on_commit(old)
        attached.files.append(record)
        if table is not None:
            attached.tables[item] = table
    # One INSERT for every file and one for every run: a BS with ten SLE runs was twenty-one
    # INSERTs and ten SELECTs, most of an API submission's queries.
    SubmissionFile.objects.bulk_create(attached.files)
    if attached.files and not new:  # a new BS's updated_at is its creation, just now
        Submission.objects.filter(pk=submission.pk).update(updated_at=timezone.now())
    # A BS's SLE runs come from a few datasets, several kidnaps each: each dataset and its
    # kidnap timestamps are read and parsed once per attach, not once per run.
    kidnap_sets = _KidnapSets()
    runs = list(runs)
    previous_runs: dict[tuple[int, float], list[LocalizationRun]] = {}
    if runs and not new:
        for previous in submission.localization_runs.all():
            previous_runs.setdefault((previous.dataset_id, previous.kidnap), []).append(previous)
    new_runs: dict[tuple[int, float], LocalizationRun] = {}
    for run in runs:
        record = _store_run(submission, run, stored, kidnap_sets)
        key = (record.dataset_id, record.kidnap)
        for previous in previous_runs.pop(key, ()):
            _delete_on_commit(previous)
        if key in new_runs:  # the same kidnap twice in one attach: the later one stays
            _discard_on_commit(new_runs.pop(key))
        new_runs[key] = record
    attached.runs.extend(LocalizationRun.objects.bulk_create(list(new_runs.values())))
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
    with all_or_nothing() as stored:
        locked = locked_own(submission, user, draft=True)
        return attach_uploads(locked, files, runs, stored)


def submission_file_attach(
    *, submission: Submission, user: AbstractBaseUser, item: str, upload: Upload
) -> SubmissionFile:
    """Check one item's file and store it in the draft, replacing a previous one."""
    attached = submission_uploads_attach(submission=submission, user=user, files={item: upload})
    return attached.files[0]


def _kidnap_set(dataset: Dataset) -> KidnapSet | None:
    # The dataset's one kidnap series (one per dataset and source): its newest version.
    version = (
        GroundTruthVersion.objects.filter(
            series__dataset=dataset, series__kind=GroundTruthKind.KIDNAPS
        )
        .select_related("series")
        .order_by("-number")
        .first()
    )
    parsed = version_parse(version) if version else None
    return parsed if isinstance(parsed, KidnapSet) else None


class _KidnapSets:
    """Datasets by key and their current kidnap timestamps, each read once (one attach)."""

    def __init__(self) -> None:
        self._datasets: dict[str, Dataset | None] = {}
        self._kidnaps: dict[int, KidnapSet | None] = {}

    def dataset(self, key: str) -> Dataset | None:
        if key not in self._datasets:
            self._datasets[key] = Dataset.objects.filter(key=key).first()
        return self._datasets[key]

    def kidnaps(self, dataset: Dataset) -> KidnapSet | None:
        if dataset.pk not in self._kidnaps:
            self._kidnaps[dataset.pk] = _kidnap_set(dataset)
        return self._kidnaps[dataset.pk]


def _store_run(
    submission: Submission,
    run: RunUpload,
    stored: list[tuple[object, str]],
    kidnap_sets: _KidnapSets,
) -> LocalizationRun:
    dataset = kidnap_sets.dataset(run.dataset)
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
    kidnaps = kidnap_sets.kidnaps(dataset)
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
