"""Check a submission folder on the researcher's machine, in seconds, before any upload.

The manifest's rules (manifest.py), then every file it names, with the server's own code: the
data files are read by the scoring engine's readers, documents and archives are judged by
`scoring.engine.uploads` (the checks the portal runs on an upload: PDF or UTF-8 text without
active content; zip or tar without escaping paths, links, devices, nested archives or bombs).
Every problem is reported, not only the first: one per file (a check stops at a file's first
problem), all of the manifest's.

What needs the server is left to it: the catalog (dataset, BP, sensor streams), the kidnap
timestamps, the mappingGT the associations name, and its limits (the size of each item; the
unpacked size of an archive is checked against the portal's default). One exception: given
what the portal says of the manifest's dataset (`PortalFacts`, from its public catalog API),
the checks of what can never be scored run here as on the portal's review page, with the same
messages (scoring.engine.timespan): the trajectory's time span against the dataset's and its
poseGT's, the BP instance's ground truth, and a REC log in the dataset's Unix time.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rawseeds_client.manifest import (
    ITEMS,
    NOT_ALWAYS_REQUIRED,
    REQUIRED_ITEMS,
    SLE_ALGORITHM_ITEM,
    Manifest,
    Problem,
    read_manifest,
)
from scoring.engine import readers, uploads
from scoring.engine.align import RTSource
from scoring.engine.ate import ate_min_ground_truth_poses
from scoring.engine.data import Associations, Landmarks, Trajectory
from scoring.engine.errors import ScoringError
from scoring.engine.timespan import PoseCover, Span, estimate_time_problems

# More unknown ids than this in the associations are summed up in one last line.
MAX_ID_PROBLEMS = 20

_READERS: dict[str, Callable[..., object]] = {
    "trajectory": readers.read_estimate,
    "features": readers.read_landmarks,
    "associations": readers.read_associations,
}


@dataclass(frozen=True)
class PortalFacts:
    """What the portal's catalog API says of the manifest's dataset and BP instance."""

    dataset_span: Span | None  # None: the dataset has no poseGT yet
    headline: PoseCover | None  # the poseGT the mandatory ATE is scored against
    cannot_be_scored: str | None  # the BP instance lacks ground truth (the portal's text)
    # The measures the BP's rule makes mandatory on this dataset (`mandatory_measures` of the
    # instance: mapping's ME or ATE follows the location's corner list); None: not said.
    mandatory: tuple[str, ...] | None = None

    @classmethod
    def from_dataset(cls, detail: dict, *, bp: str) -> PortalFacts:
        """From GET /api/v1/datasets/{key}/ (`time_span`, `instances`)."""
        times = detail.get("time_span") or None
        covers = [
            PoseCover(
                source=str(cover["source"]),
                label=str(cover["label"]),
                span=Span(float(cover["start"]), float(cover["end"])),
                segments=tuple((float(a), float(b), int(n)) for a, b, n in cover["segments"]),
            )
            for cover in (times or {}).get("pose_ground_truth", [])
        ]
        instances = [i for i in detail.get("instances", []) if i.get("bp") == bp]
        return cls(
            dataset_span=Span(float(times["start"]), float(times["end"])) if times else None,
            headline=covers[0] if covers else None,
            cannot_be_scored=instances[0].get("cannot_be_scored") if instances else None,
            mandatory=(
                tuple(instances[0]["mandatory_measures"])
                if instances and instances[0].get("mandatory_measures") is not None
                else None
            ),
        )


@dataclass
class Validation:
    """What `validate_folder` found: the manifest (None if unreadable) and every problem."""

    manifest: Manifest | None
    problems: list[Problem]
    records: dict[str, int]  # data file (relative path) → records the engine read

    @property
    def ok(self) -> bool:
        return not self.problems


def validate_folder(
    folder: str | Path,
    *,
    contents: bool = True,
    facts: Callable[[Manifest], PortalFacts | None] | None = None,
) -> Validation:
    """The manifest's problems, and (unless `contents` is false) every named file's.

    facts: asks the portal about the manifest's dataset; without it the checks that need the
    dataset's time span are left to the portal (the caller says so).
    """
    manifest, problems = read_manifest(folder)
    records: dict[str, int] = {}
    if manifest is None or not contents:
        return Validation(manifest, problems, records)
    known = facts(manifest) if facts is not None else None
    parsed: dict[str, object] = {}
    named = [(item, ITEMS[item][1], relative) for item, relative in manifest.files.items()]
    if manifest.sle_algorithm is not None:
        named.append((SLE_ALGORITHM_ITEM, "document", manifest.sle_algorithm))
    named += [("sle_run", "run", run.trajectory) for run in manifest.sle_runs]
    named += [("robot", "run", robot.trajectory) for robot in manifest.robots]
    for item, kind, relative in named:
        name = manifest.display(relative)
        try:
            data = manifest.path(relative).read_bytes()
        except OSError as error:
            problems.append(Problem(name, None, f"cannot read: {error.strerror}"))
            continue
        problem, value = _check(kind, item, data, name, known)
        if problem is not None:
            problems.append(problem)
        elif value is not None:
            parsed[item] = value
            records[relative] = len(value)
    if isinstance(parsed.get("features"), Landmarks) and isinstance(
        parsed.get("associations"), Associations
    ):
        problems += _unknown_features(parsed["features"], parsed["associations"])
    if known is not None:
        problems += _unscoreable(manifest, known, parsed.get("trajectory"))
    return Validation(manifest, problems, records)


def _unscoreable(manifest: Manifest, known: PortalFacts, trajectory: object) -> list[Problem]:
    """What the portal's review page would refuse as never scoreable, in its words."""
    problems = _mandatory_missing(manifest, known)
    if known.cannot_be_scored:
        problems.append(Problem(manifest.display("manifest.toml"), None, known.cannot_be_scored))
    if isinstance(trajectory, Trajectory):
        rt_source = RTSource(manifest.rt.source if manifest.rt else "fit-trajectory")
        reasons = estimate_time_problems(
            estimate=Span.of(trajectory.t),
            dataset=manifest.dataset,
            dataset_span=known.dataset_span,
            headline=known.headline,
            minimum=ate_min_ground_truth_poses(rt_source),
        )
        shown = manifest.display(manifest.files["trajectory"])
        problems += [Problem(shown, None, reason) for reason in reasons]
    return problems


# The items each mandatory measure needs (the portal's `missing_items`, in its words).
_MANDATORY_ITEMS = {
    "ate": (("trajectory", "item 13"),),
    "rec": (("rec", "the REC file"),),
    "me": (("features", "item 10"), ("associations", "item 11")),
}


def _mandatory_missing(manifest: Manifest, known: PortalFacts) -> list[Problem]:
    """The items the instance's mandatory measures need that the manifest does not name."""
    shown = manifest.display("manifest.toml")
    # What the manifest itself requires of every BS of the BP is said by read_manifest.
    always = set(REQUIRED_ITEMS) - set(NOT_ALWAYS_REQUIRED.get(manifest.bp, ()))
    return [
        Problem(
            shown,
            None,
            f"files.{item} ({number}) is required: {measure.upper()} is mandatory for "
            f"{manifest.bp} on {manifest.dataset}",
        )
        for measure in known.mandatory or ()
        for item, number in _MANDATORY_ITEMS.get(measure, ())
        if item not in manifest.files and item not in always
    ]


def _read_rec(data: bytes, name: str, known: PortalFacts | None) -> object:
    # Without the dataset's span a log in Unix time cannot be judged: refused, as the portal
    # refuses it for a dataset without poseGT.
    span = known.dataset_span if known is not None else None
    return readers.read_rec(
        data,
        name=name,
        dataset_start=span.start if span else None,
        dataset_end=span.end if span else None,
    )


def _check(
    kind: str, item: str, data: bytes, name: str, known: PortalFacts | None = None
) -> tuple[Problem | None, object]:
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
        elif item == "rec":
            return None, _read_rec(data, name, known)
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
