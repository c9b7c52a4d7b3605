"""The SLE step's zip archive of runs, laid out as `<dataset key>/<kidnap timestamp>.csv`."""

from __future__ import annotations

import io
import re
import shutil
import tempfile
import zipfile
import zlib
from pathlib import PurePosixPath
from typing import BinaryIO

from scoring.engine.errors import FormatError
from submissions.forms.sle import SLE_ARCHIVE_LAYOUT, RunSlot
from submissions.models import Item
from submissions.services import KIDNAP_TOLERANCE_S, RunUpload, Upload
from submissions.validation import check_archive, check_localization_run, check_size, size_of

# A run unpacked from the SLE archive stays in memory up to this size, then goes to disk.
SPOOL_IN_MEMORY_BYTES = 2 * 1024 * 1024
_MEMBER = re.compile(r"(?P<dataset>[^/\\]+)/(?P<kidnap>[0-9]+(?:\.[0-9]+)?)\.csv")


def _layout_error(archive: str, reason: str) -> FormatError:
    return FormatError(reason, file=archive)


def read_sle_archive(data: bytes | BinaryIO, name: str, slots: list[RunSlot]) -> list[RunUpload]:
    """The SLE runs of a zip archive laid out as `<dataset key>/<kidnap timestamp>.csv`.

    The archive (bytes, or a seekable file) is read with zipfile after
    `submissions.validation.check_archive` has inspected it (size, bombs, paths, links, nested
    archives); each run is copied a chunk at a time into a temporary file of its own (kept in
    memory up to 2 MiB, on disk past that), so that no run is ever held whole in memory.
    Every member must follow the layout, name a localization dataset of the BS's
    location and one of its kidnap timestamps (within a microsecond; the run is then filed
    under the kidnap timestamp exactly as the ground truth has it), and hold a valid
    trajectory: otherwise the whole archive is refused with a FormatError (file, and line for
    a member's content) and no run is returned.
    """
    source = io.BytesIO(data) if isinstance(data, bytes) else data
    check_size(Item.FULL_OUTPUT, size_of(source), name)  # the archive limit
    if not source.read(4).startswith((b"PK\x03\x04", b"PK\x05\x06")):
        raise _layout_error(name, f"the SLE runs archive must be a zip ({SLE_ARCHIVE_LAYOUT})")
    check_archive(source, name)
    source.seek(0)
    by_dataset: dict[str, list[RunSlot]] = {}
    for slot in slots:
        by_dataset.setdefault(slot.dataset.key, []).append(slot)
    runs: list[RunUpload] = []
    seen: dict[tuple[str, float], str] = {}
    with zipfile.ZipFile(source) as archive:
        for info in archive.infolist():
            if info.is_dir() and len(PurePosixPath(info.filename).parts) == 1:
                continue  # the folder of a dataset
            slot = _member_slot(name, info.filename, by_dataset, seen)
            runs.append(_member_run(archive, info, name, slot))
    if not runs:
        raise _layout_error(name, f"the archive holds no run ({SLE_ARCHIVE_LAYOUT})")
    return runs


def _member_slot(
    name: str,
    member: str,
    by_dataset: dict[str, list[RunSlot]],
    seen: dict[tuple[str, float], str],
) -> RunSlot:
    """The run a member of archive `name` is for, by its name; `seen` records the member of
    every run met so far (a run twice refuses the archive)."""
    match = _MEMBER.fullmatch(member)
    if match is None:
        raise _layout_error(
            name, f"member {member!r} does not follow the layout {SLE_ARCHIVE_LAYOUT}"
        )
    key = match["dataset"]
    if key not in by_dataset:
        expected = ", ".join(sorted(by_dataset)) or "none"
        raise _layout_error(
            name,
            f"member {member!r}: {key} is not a localization dataset of this BS's "
            f"location with kidnap timestamps (expected one of: {expected})",
        )
    kidnap = float(match["kidnap"])
    slot = next(
        (s for s in by_dataset[key] if abs(s.kidnap - kidnap) <= KIDNAP_TOLERANCE_S),
        None,
    )
    if slot is None:
        raise _layout_error(
            name, f"member {member!r}: {kidnap:.6f} is not a kidnap timestamp of {key}"
        )
    if (key, slot.kidnap) in seen:
        raise _layout_error(
            name,
            f"members {seen[key, slot.kidnap]!r} and {member!r} are the same run "
            f"({key} at {slot.kidnap_text})",
        )
    seen[key, slot.kidnap] = member
    return slot


def _member_run(
    archive: zipfile.ZipFile, info: zipfile.ZipInfo, name: str, slot: RunSlot
) -> RunUpload:
    """The member's run, copied a chunk at a time and checked as a localization run."""
    member = info.filename
    shown = f"{name}/{member}"
    check_size(Item.TRAJECTORY, info.file_size, shown)  # before reading any of it
    content = tempfile.SpooledTemporaryFile(max_size=SPOOL_IN_MEMORY_BYTES)
    try:
        with archive.open(info) as member_file:
            shutil.copyfileobj(member_file, content, length=1024 * 1024)
    except (
        zipfile.BadZipFile,
        zlib.error,
        EOFError,
        OSError,
        NotImplementedError,
    ) as error:
        raise _layout_error(name, f"member {member!r} cannot be read ({error})") from None
    check_localization_run(content, shown)
    key = slot.dataset.key
    return RunUpload(
        dataset=key,
        kidnap=slot.kidnap,
        upload=Upload(name=f"{key}_{slot.kidnap_text}.csv", content=content),
    )
