"""Content checks of every uploaded item, before anything is stored.

Data items are read by the scoring engine's readers (their errors name file, line, reason): a
trajectory (or an SLE run) a block at a time, so that a request holds a few MB of it whatever
its size; the small tables (features, associations, REC) whole, within their own cap.
Documents and archives are judged by `scoring.engine.uploads`, the same pure checks the
command-line client runs before an upload: PDF or plain UTF-8 text/Markdown by their bytes,
never by their name or the browser's content type; archives (items 6 and 7) inspected without
extracting anything. Here they get the portal's limits from its settings.
"""

from __future__ import annotations

import io
from typing import BinaryIO

from django.conf import settings

from scoring.engine import readers, uploads
from scoring.engine.data import RecLog
from scoring.engine.timespan import Span
from scoring.engine.uploads import Checked, UploadRefused
from submissions.models import ARCHIVE_ITEMS, DOCUMENT_ITEMS, Item


def _refuse(name: str, reason: str, line: int = 1) -> UploadRefused:
    return UploadRefused(reason, file=name, line=line)


def item_limit(item: str) -> int:
    """The most bytes a file of `item` may hold (settings: SUBMISSION_*_MAX_BYTES)."""
    if item in ARCHIVE_ITEMS:
        return settings.SUBMISSION_ARCHIVE_MAX_BYTES
    if item in DOCUMENT_ITEMS:
        return settings.SUBMISSION_DOCUMENT_MAX_BYTES
    if item == Item.TRAJECTORY:
        return settings.SUBMISSION_DATA_MAX_BYTES
    return settings.SUBMISSION_TABLE_MAX_BYTES


def check_size(item: str, size: int, name: str) -> None:
    limit = item_limit(item)
    if size > limit:
        raise _refuse(name, f"{size} bytes is above the limit of {limit} bytes for this item")
    if size == 0:
        raise _refuse(name, "the file is empty")


def size_of(stream: BinaryIO) -> int:
    """The bytes of a seekable file (its position is left at its start)."""
    size = stream.seek(0, io.SEEK_END)
    stream.seek(0)
    return size


def _stream(source: bytes | BinaryIO) -> BinaryIO:
    return io.BytesIO(source) if isinstance(source, bytes) else source


def check_archive(data: bytes | BinaryIO, name: str) -> Checked:
    """A zip or a (compressed) tar, judged by its magic bytes, never extracted."""
    return uploads.check_archive(
        data, name, max_unpacked=settings.SUBMISSION_ARCHIVE_MAX_UNPACKED_BYTES
    )


_DATA_READERS = {
    Item.FEATURES: readers.read_landmarks,
    Item.ASSOCIATIONS: readers.read_associations,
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


def check_item(
    item: str, source: bytes | BinaryIO, name: str, *, dataset_span: Span | None = None
) -> Checked:
    """Check one uploaded item by its content; raises FormatError (file, line, reason).

    source: the bytes, or a seekable binary file (an upload spooled to disk), refused by its
    size before any of it is read. dataset_span: the BP instance's dataset's time span (Unix
    s), which a REC log may use. A trajectory's Checked.detail holds its `time_span`.
    """
    return read_item(item, source, name, dataset_span=dataset_span)[0]


def read_item(
    item: str, source: bytes | BinaryIO, name: str, *, dataset_span: Span | None = None
) -> tuple[Checked, object | None]:
    """`check_item`, and what the engine read of a small table (features: Landmarks,
    associations: Associations, REC: RecLog; None for every other item), so that a caller
    that needs the table again (submit's checks) does not read and parse it twice."""
    stream = _stream(source)
    check_size(item, size_of(stream), name)
    if item in ARCHIVE_ITEMS:
        return check_archive(stream, name), None
    if item == Item.TRAJECTORY:
        return check_localization_run(stream, name), None
    data = stream.read()  # a document or a small table: within its cap
    stream.seek(0)
    if item in DOCUMENT_ITEMS:
        return uploads.check_document(data, name), None
    if item == Item.REC:
        parsed = read_rec(data, name=name, dataset_span=dataset_span)
    else:
        parsed = _DATA_READERS[Item(item)](data, name=name)
    return Checked("text/plain; charset=utf-8", {"records": len(parsed)}), parsed


def check_localization_run(source: bytes | BinaryIO, name: str) -> Checked:
    """A trajectory (item 13 or an SLE run), read a block at a time; its detail holds the
    poses it has and its `time_span` [first, last] (Unix s)."""
    stream = _stream(source)
    check_size(Item.TRAJECTORY, size_of(stream), name)
    checked = readers.check_estimate_file(stream, name=name)
    stream.seek(0)
    return Checked(
        "text/plain; charset=utf-8",
        {"records": checked.records, "time_span": [checked.t_first, checked.t_last]},
    )
