"""Check a submission folder on the researcher's machine, in seconds, before any upload.

The manifest's rules (manifest.py), then every file it names, with the server's own code: the
data files are read by the scoring engine's readers, documents and archives are judged by
`scoring.engine.uploads` (the checks the portal runs on an upload: PDF or UTF-8 text without
active content; zip or tar without escaping paths, links, devices, nested archives or bombs).
Every problem is reported, not only the first: one per file (a check stops at a file's first
problem), all of the manifest's.

What needs the server is left to it: the catalog (dataset, BP, sensor streams), the kidnap
timestamps, the mappingGT the associations name, and its limits (the size of each item; the
unpacked size of an archive is checked against the portal's default).
"""

from __future__ import annotations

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
from scoring.engine import readers, uploads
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


def validate_folder(folder: str | Path, *, contents: bool = True) -> Validation:
    """The manifest's problems, and (unless `contents` is false) every named file's."""
    manifest, problems = read_manifest(folder)
    records: dict[str, int] = {}
    if manifest is None or not contents:
        return Validation(manifest, problems, records)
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


def _check(kind: str, item: str, data: bytes, name: str) -> tuple[Problem | None, object]:
    """(the problem, None) or (None, what the engine read: None for documents and archives)."""
    try:
        if not data:  # as the portal's size check says it, before any reader
            return Problem(name, 1, "the file is empty"), None
        if kind == "document":
            uploads.check_document(data, name)
        elif kind == "archive":
            uploads.check_archive(data, name)
        elif kind == "run":
            return None, readers.read_estimate(data, name=name)
        else:
            return None, _READERS[item](data, name=name)
    except ScoringError as error:
        return Problem(error.file or name, error.line, error.reason), None
    return None, None


def _unknown_features(features: Landmarks, associations: Associations) -> list[Problem]:
    """Every association naming a feature (rec_id) the features file does not have."""
    missing = np.flatnonzero(~np.isin(associations.rec_ids, features.ids))
    problems = [
        Problem(
            associations.name,
            associations.origin.line_of(int(row)),
            f"rec_id {associations.rec_ids[row]} is not in {features.name}",
        )
        for row in missing[:MAX_ID_PROBLEMS]
    ]
    if len(missing) > MAX_ID_PROBLEMS:
        more = len(missing) - MAX_ID_PROBLEMS
        problems.append(Problem(associations.name, None, f"… and {more} more unknown rec_ids"))
    return problems
