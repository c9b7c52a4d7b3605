"""What a BS is scored with: its files and the current ground truth, as engine containers."""

from __future__ import annotations

from dataclasses import dataclass, field

from catalog.models import Dataset, PoseSource
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.parsing import KidnapSet
from groundtruth.selectors import series_current_version, version_parse
from scoring.engine import readers
from scoring.engine.data import Associations, Landmarks, RecLog, Relations, Trajectory
from submissions.models import Item, LocalizationRun, Submission, SubmissionFile


def read_stored(record: SubmissionFile | LocalizationRun) -> bytes:
    with record.file.storage.open(record.file.name, "rb") as stored:
        return stored.read()


@dataclass
class GroundTruth:
    """The current ground-truth versions a BS is scored against."""

    poses: dict[str, tuple[GroundTruthVersion, Trajectory]] = field(default_factory=dict)
    relations: tuple[GroundTruthVersion, Relations] | None = None
    corners: tuple[GroundTruthVersion, Landmarks] | None = None
    headline_source: str | None = None


def _current(series: GroundTruthSeries | None) -> GroundTruthVersion | None:
    return series_current_version(series) if series is not None else None


def current_ground_truth(dataset: Dataset) -> GroundTruth:
    truth = GroundTruth()
    series = {(s.kind, s.source): s for s in dataset.gt_series.all()}
    for source in dataset.pose_sources:
        version = _current(series.get((GroundTruthKind.POSE, source)))
        if version is not None:
            parsed = version_parse(version)
            assert isinstance(parsed, Trajectory)
            truth.poses[source] = (version, parsed)
    for source in (PoseSource.GROUNDTRUTH, PoseSource.GPS, PoseSource.EXTENDED):
        if source.value in truth.poses:
            truth.headline_source = source.value
            break
    version = _current(series.get((GroundTruthKind.RELATIONS, "")))
    if version is not None:
        parsed = version_parse(version)
        assert isinstance(parsed, Relations)
        truth.relations = (version, parsed)
    corner_series = dataset.location.gt_series.filter(kind=GroundTruthKind.CORNERS).first()
    version = _current(corner_series)
    if version is not None:
        parsed = version_parse(version)
        assert isinstance(parsed, Landmarks)
        truth.corners = (version, parsed)
    return truth


def kidnap_count(dataset: Dataset) -> int:
    series = dataset.gt_series.filter(kind=GroundTruthKind.KIDNAPS).first()
    version = _current(series)
    if version is None:
        return 0
    parsed = version_parse(version)
    return len(parsed) if isinstance(parsed, KidnapSet) else 0


@dataclass
class Material:
    """A BS's own files, read by the engine (None where the BS did not provide the item)."""

    trajectory: Trajectory
    rec: RecLog
    features: Landmarks | None
    associations: Associations | None
    runs: list[tuple[LocalizationRun, Trajectory]]


def submission_material(submission: Submission) -> Material:
    files = {f.item: f for f in submission.files.all()}

    def parse(item: str, reader):
        record = files.get(item)
        return reader(read_stored(record), name=record.original_name) if record else None

    runs = [
        (run, readers.read_estimate(read_stored(run), name=run.original_name))
        for run in submission.localization_runs.select_related("dataset")
    ]
    return Material(
        trajectory=parse(Item.TRAJECTORY, readers.read_estimate),
        rec=parse(Item.REC, readers.read_rec),
        features=parse(Item.FEATURES, readers.read_landmarks),
        associations=parse(Item.ASSOCIATIONS, readers.read_associations),
        runs=runs,
    )
