"""Content checks of every uploaded item, before anything is stored.

Data items are read by the scoring engine's readers (their errors name file, line, reason).
Documents and archives are judged by `scoring.engine.uploads`, the same pure checks the
command-line client runs before an upload: PDF or plain UTF-8 text/Markdown by their bytes,
never by their name or the browser's content type; archives (items 6 and 7) inspected without
extracting anything. Here they get the portal's limits from its settings.
"""

from __future__ import annotations

from django.conf import settings

from scoring.engine import readers, uploads
from scoring.engine.data import RecLog
from scoring.engine.timespan import Span
from scoring.engine.uploads import Checked, UploadRefused
from submissions.models import ARCHIVE_ITEMS, DOCUMENT_ITEMS, Item


def _refuse(name: str, reason: str, line: int = 1) -> UploadRefused:
    return UploadRefused(reason, file=name, line=line)


def _limit(item: str) -> int:
    if item in ARCHIVE_ITEMS:
        return settings.SUBMISSION_ARCHIVE_MAX_BYTES
    if item in DOCUMENT_ITEMS:
        return settings.SUBMISSION_DOCUMENT_MAX_BYTES
    return settings.SUBMISSION_DATA_MAX_BYTES


def check_size(item: str, size: int, name: str) -> None:
    limit = _limit(item)
    if size > limit:
        raise _refuse(name, f"{size} bytes is above the limit of {limit} bytes for this item")
    if size == 0:
        raise _refuse(name, "the file is empty")


def check_archive(data: bytes, name: str) -> Checked:
    """A zip or a (compressed) tar, judged by its magic bytes, never extracted."""
    return uploads.check_archive(
        data, name, max_unpacked=settings.SUBMISSION_ARCHIVE_MAX_UNPACKED_BYTES
    )


_DATA_READERS = {
    Item.FEATURES: readers.read_landmarks,
    Item.ASSOCIATIONS: readers.read_associations,
    Item.TRAJECTORY: readers.read_estimate,
}


def read_rec(data: bytes, *, name: str, dataset_span: Span | None) -> RecLog:
    """The engine's REC reader; a log in the dataset's Unix time is converted (D4.1's origin
    is the dataset's start), with the span the BP instance's dataset has (None: unknown)."""
    return readers.read_rec(
        data,
        name=name,
        dataset_start=dataset_span.start if dataset_span else None,
        dataset_end=dataset_span.end if dataset_span else None,
    )


def check_item(item: str, data: bytes, name: str, *, dataset_span: Span | None = None) -> Checked:
    """Check one uploaded item by its content; raises FormatError (file, line, reason).

    dataset_span: the BP instance's dataset's time span (Unix s), which a REC log may use.
    """
    check_size(item, len(data), name)
    if item in DOCUMENT_ITEMS:
        return uploads.check_document(data, name)
    if item in ARCHIVE_ITEMS:
        return check_archive(data, name)
    if item == Item.REC:
        parsed = read_rec(data, name=name, dataset_span=dataset_span)
        return Checked("text/plain; charset=utf-8", {"records": len(parsed)})
    parsed = _DATA_READERS[Item(item)](data, name=name)
    return Checked("text/plain; charset=utf-8", {"records": len(parsed)})


def check_localization_run(data: bytes, name: str) -> Checked:
    check_size(Item.TRAJECTORY, len(data), name)
    trajectory = readers.read_estimate(data, name=name)
    return Checked("text/plain; charset=utf-8", {"records": len(trajectory)})
