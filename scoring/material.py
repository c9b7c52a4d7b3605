"""What a BS is scored with: its files and the current ground truth, as engine containers."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from functools import cached_property

from django.db.models import Q

from catalog.models import POSE_SOURCE_PRIORITY, Dataset
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.parsing import KidnapSet
from groundtruth.selectors import (
    ShiftedPose,
    dataset_time_span,
    multirobot_ground_truth,
)
from portal.stored import stored_bytes
from scoring import truth_cache
from scoring.engine import readers
from scoring.engine.data import Associations, Landmarks, RecLog, Relations, Trajectory
from submissions.models import Item, LocalizationRun, RobotTrajectory, Submission, SubmissionFile
from submissions.validation import read_rec


class GroundTruth:
    """The current ground-truth versions a BS is scored against, read only when needed.

    A re-scoring after a corner amendment finds its ATE already stored: parsing the poseGT
    for nothing would cost more than the ME it recomputes. Parsed versions come from the
    worker's bounded cache (`scoring.truth_cache`): versions are immutable.
    """

    def __init__(self, dataset: Dataset):
        current = _current_versions(dataset)
        self.pose_versions: dict[str, GroundTruthVersion] = {}
        for source in dataset.pose_sources:
            version = current.get((GroundTruthKind.POSE, source))
            if version is not None:
                self.pose_versions[source] = version
        self.headline_source: str | None = next(
            (s.value for s in POSE_SOURCE_PRIORITY if s.value in self.pose_versions), None
        )
        self.relations_version = current.get((GroundTruthKind.RELATIONS, ""))
        self.corners_version = current.get((GroundTruthKind.CORNERS, ""))
        self.kidnaps_version = current.get((GroundTruthKind.KIDNAPS, ""))
        self._dataset = dataset
        self._robots: list[ShiftedPose] | None = None

    @property
    def multirobot(self) -> bool:
        return self._dataset.multirobot

    def robots(self) -> list[ShiftedPose]:
        """Each component's current headline poseGT shifted onto the common timeline, in the
        components' order ([] while a component has none): a multi-robot dataset's ground
        truth, whose versions its scores name (and re-scoring finds). Parsed once."""
        if self._robots is None:
            self._robots = multirobot_ground_truth(self._dataset) or []
        return list(self._robots)

    def _parse(self, version: GroundTruthVersion, kind: type) -> object:
        parsed = truth_cache.parsed_version(version)
        assert isinstance(parsed, kind)
        return parsed

    def pose(self, source: str) -> Trajectory:
        return self._parse(self.pose_versions[source], Trajectory)

    def relations(self) -> Relations:
        return self._parse(self.relations_version, Relations)

    def corners(self) -> Landmarks:
        return self._parse(self.corners_version, Landmarks)

    def kidnap_count(self) -> int:
        if self.kidnaps_version is None:
            return 0
        return len(self._parse(self.kidnaps_version, KidnapSet))


def _current_versions(dataset: Dataset) -> dict[tuple[str, str], GroundTruthVersion]:
    """The newest version of each series of the dataset, and of its location's corner list,
    by (kind, source; "" for corners): one query (a series holds a handful of versions)."""
    versions = (
        GroundTruthVersion.objects.filter(
            Q(series__dataset=dataset)
            | Q(series__location_id=dataset.location_id, series__kind=GroundTruthKind.CORNERS)
        )
        .select_related("series__dataset", "series__location")
        .order_by("series_id", "-number")
    )
    current: dict[tuple[str, str], GroundTruthVersion] = {}
    corners = [v for v in versions if v.series.kind == GroundTruthKind.CORNERS]
    for version in versions:
        key = (version.series.kind, version.series.source)
        if version.series.kind == GroundTruthKind.CORNERS:
            key = (GroundTruthKind.CORNERS, "")
            # A location has one corner list; the first series stands, as `.first()` did.
            if version.series_id != corners[0].series_id:
                continue
        current.setdefault(key, version)
    return current


def current_ground_truth(dataset: Dataset) -> GroundTruth:
    """The dataset's current ground truth; inside `truth_cache.shared_truth()` the one object
    per dataset that the worker keeps until a GT version is added."""
    return truth_cache.dataset_truth(dataset, GroundTruth)


class Material:
    """A BS's own files, each read by the engine on first use."""

    def __init__(
        self,
        submission: Submission,
        *,
        files: Iterable[SubmissionFile] | None = None,
        runs: list[LocalizationRun] | None = None,
    ):
        """`files` and `runs`, when the caller read them for many BSs at once."""
        self._files = {f.item: f for f in (submission.files.all() if files is None else files)}
        self._submission = submission
        if runs is not None:
            self.run_records = runs

    def has(self, item: str) -> bool:
        return item in self._files

    def _read(self, item: str, reader: Callable[..., object]) -> object:
        record = self._files[item]
        return reader(stored_bytes(record.file), name=record.original_name)

    @cached_property
    def trajectory(self) -> Trajectory:
        return self._read(Item.TRAJECTORY, readers.read_estimate)

    @cached_property
    def rec(self) -> RecLog:
        # A log in the dataset's Unix time is converted as on upload (submissions.validation).
        span = dataset_time_span(self._submission.bp_instance.dataset)
        return self._read(Item.REC, lambda data, name: read_rec(data, name=name, dataset_span=span))

    @cached_property
    def features(self) -> Landmarks:
        return self._read(Item.FEATURES, readers.read_landmarks)

    @cached_property
    def associations(self) -> Associations:
        return self._read(Item.ASSOCIATIONS, readers.read_associations)

    @cached_property
    def run_records(self) -> list[LocalizationRun]:
        return list(self._submission.localization_runs.select_related("dataset__location"))

    @cached_property
    def robot_records(self) -> list[RobotTrajectory]:
        """A multi-robot BS's trajectories, in the components' order."""
        return list(
            self._submission.robot_trajectories.select_related("component__dataset").order_by(
                "component__order"
            )
        )

    def robot_trajectory(self, record: RobotTrajectory) -> Trajectory:
        return readers.read_estimate(stored_bytes(record.file), name=record.original_name)

    def run_trajectory(self, run: LocalizationRun) -> Trajectory:
        return readers.read_estimate(stored_bytes(run.file), name=run.original_name)


def submission_material(
    submission: Submission,
    *,
    files: Iterable[SubmissionFile] | None = None,
    runs: list[LocalizationRun] | None = None,
) -> Material:
    return Material(submission, files=files, runs=runs)
