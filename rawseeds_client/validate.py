"""Check a submission folder on the researcher's machine, in seconds, before any upload.

The manifest's rules (manifest.py), then every file it names: the data files are read by the
scoring engine's own readers (the server reads them with the same code), documents must be
non-empty PDF or UTF-8 text, archives must be readable zip or tar files. Every problem is
reported, not only the first: one per file for the data files (the reader stops at a file's
first bad line), all of the manifest's.

What needs the server is left to it: the catalog (dataset, BP, sensor streams), the kidnap
timestamps, the mappingGT the associations name, size limits.
"""

from __future__ import annotations

import io
import tarfile
import zipfile
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rawseeds_client.manifest import (
    ITEMS,
    SLE_ALGORITHM_ITEM,
    Manifest,
    Problem,
    read_manifest,
)
from scoring.engine import readers
from scoring.engine.data import Associations, Landmarks
from scoring.engine.errors import ScoringError

# More unknown ids than this in the associations are summed up in one last line.
MAX_ID_PROBLEMS = 20

_READERS: dict[str, Callable[..., object]] = {
    "trajectory": readers.read_estimate,
    "features": readers.read_landmarks,
    "associations": readers.read_associations,
    "rec": readers.read_rec,
}


@dataclass
class Validation:
    """What `validate_folder` found: the manifest (None if unreadable) and every problem."""

    manifest: Manifest | None
    problems: list[Problem]
    records: dict[str, int]  # data file (relative path) → records the engine read

    @property
    def ok(self) -> bool:
        return not self.problems


def validate_folder(folder: str | Path) -> Validation:
    manifest, problems = read_manifest(folder)
    records: dict[str, int] = {}
    if manifest is None:
        return Validation(None, problems, records)
    parsed: dict[str, object] = {}
    named = [(item, ITEMS[item][1], relative) for item, relative in manifest.files.items()]
    if manifest.sle_algorithm is not None:
        named.append((SLE_ALGORITHM_ITEM, "document", manifest.sle_algorithm))
    named += [("sle_run", "run", run.trajectory) for run in manifest.sle_runs]
    for item, kind, relative in named:
        name = manifest.display(relative)
        try:
            data = manifest.path(relative).read_bytes()
        except OSError as error:
            problems.append(Problem(name, None, f"cannot read: {error.strerror}"))
            continue
        problem, value = _check(kind, item, data, name)
        if problem is not None:
            problems.append(problem)
        elif value is not None:
            parsed[item] = value
            records[relative] = len(value)
    if isinstance(parsed.get("features"), Landmarks) and isinstance(
        parsed.get("associations"), Associations
    ):
        problems += _unknown_features(parsed["features"], parsed["associations"])
    return Validation(manifest, problems, records)


class _Refused(Exception):
    def __init__(self, name: str, reason: str, line: int | None = 1):
        super().__init__(reason)
        self.problem = Problem(name, line, reason)


def _check(kind: str, item: str, data: bytes, name: str) -> tuple[Problem | None, object]:
    """(the problem, None) or (None, what the engine read: None for documents and archives)."""
    try:
        if not data:
            raise _Refused(name, "the file is empty")
        if kind == "document":
            _document(data, name)
        elif kind == "archive":
            _archive(data, name)
        elif kind == "run":
            return None, readers.read_estimate(data, name=name)
        else:
            return None, _READERS[item](data, name=name)
    except _Refused as refused:
        return refused.problem, None
    except ScoringError as error:
        return Problem(error.file or name, error.line, error.reason), None
    return None, None


def _document(data: bytes, name: str) -> None:
    """A PDF or plain UTF-8 text (Markdown), as the portal accepts for documents."""
    if not data.strip():
        raise _Refused(name, "the document is empty")
    if data.startswith(b"%PDF-"):
        if b"%%EOF" not in data[-2048:]:
            raise _Refused(name, "a PDF must end with %%EOF: the file is truncated or not a PDF")
        return
    if b"\x00" in data or data.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise _Refused(name, "not a PDF and not plain text (binary or UTF-16 content)")
    try:
        data.decode("utf-8")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise _Refused(name, "not a PDF and not UTF-8 text", line) from None


def _archive(data: bytes, name: str) -> None:
    """A zip or a (compressed) tar that lists without error; the server checks the rest."""
    if data.startswith((b"PK\x03\x04", b"PK\x05\x06")):
        try:
            members = zipfile.ZipFile(io.BytesIO(data)).infolist()
        except (zipfile.BadZipFile, ValueError, OSError) as error:
            raise _Refused(name, f"not a readable zip archive ({error})") from None
        if not members:
            raise _Refused(name, "the archive is empty")
        return
    compressed = data.startswith((b"\x1f\x8b", b"BZh", b"\xfd7zXZ\x00"))
    if not compressed and data[257:262] != b"ustar":
        raise _Refused(name, "not a zip or tar archive (.zip, .tar, .tar.gz, .tar.bz2, .tar.xz)")
    count = 0
    try:
        with tarfile.open(fileobj=io.BytesIO(data), mode="r:*") as archive:
            for _member in archive:
                count += 1
    except (tarfile.TarError, EOFError, OSError, zlib.error) as error:
        raise _Refused(name, f"not a readable tar archive ({error})") from None
    if count == 0:
        raise _Refused(name, "the archive is empty")


def _unknown_features(features: Landmarks, associations: Associations) -> list[Problem]:
    """Every association naming a feature (rec_id) the features file does not have."""
    missing = np.flatnonzero(~np.isin(associations.rec_ids, features.ids))
    problems = [
        Problem(
            associations.name,
            associations.origin.line_of(int(row)),
            f"rec_id {int(associations.rec_ids[row])} is not in {features.name}",
        )
        for row in missing[:MAX_ID_PROBLEMS]
    ]
    if len(missing) > MAX_ID_PROBLEMS:
        more = len(missing) - MAX_ID_PROBLEMS
        problems.append(Problem(associations.name, None, f"… and {more} more unknown rec_ids"))
    return problems
