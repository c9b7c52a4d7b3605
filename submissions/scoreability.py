"""What can never be scored, found before submit (the review page, the API, submit itself).

A BS whose trajectory shares no instant with the poseGT, or whose BP instance lacks the ground
truth a mandatory measure needs, would be queued, fail on the worker and stay frozen. These
checks read the ground truth's stored spans (groundtruth.selectors), never its files, and say
it with the engine's own messages (scoring.engine.timespan), the ones `rawseeds-portal
validate` prints.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from catalog.models import BPInstance, Dataset, Measure
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import dataset_pose_covers
from portal.stored import stored_bytes, stored_open
from scoring.engine import readers
from scoring.engine.align import RTSource as EngineRTSource
from scoring.engine.ate import ate_min_ground_truth_poses
from scoring.engine.errors import ScoringError
from scoring.engine.timespan import (
    Span,
    estimate_time_problems,
    missing_corner_list,
    missing_pose_ground_truth,
)
from submissions.models import Item, Submission, SubmissionFile
from submissions.validation import read_rec

NO_POSE_NOTE = "no poseGT yet: cannot be scored"
NO_CORNERS_NOTE = "no mappingGT corners yet: cannot be scored"


@dataclass(frozen=True)
class Unscoreable:
    """A reason the BS could never be scored; `field` is what to change (an item, bp_instance)."""

    field: str
    message: str


def _trajectory_span(record: SubmissionFile) -> Span | None:
    """The trajectory's time span, as its upload's check stored it; a file stored before
    that is checked again, a block at a time (None: the engine refuses it)."""
    stored = record.summary.get("time_span")
    if stored is not None:
        return Span(float(stored[0]), float(stored[1]))
    try:
        with stored_open(record.file) as handle:
            checked = readers.check_estimate_file(handle, name=record.original_name)
    except ScoringError:
        return None
    return Span(checked.t_first, checked.t_last)


def _needs(instance: BPInstance, *, has_corners: bool) -> tuple[bool, bool]:
    """(needs a poseGT, needs the location's corner list), from the BP's mandatory measures
    on its dataset (a BP that lists none: D4.1's ATE and REC)."""
    mandatory = instance.bp.mandatory_on(has_corners=has_corners)
    if mandatory is None:
        return True, False
    return Measure.ATE in mandatory, Measure.ME in mandatory


def _has_pose(dataset: Dataset, pose: set[tuple[int, str]]) -> bool:
    """Whether the dataset has a poseGT: a multi-robot one when each component has one (its
    ground truth is theirs, shifted onto the common timeline)."""
    if dataset.multirobot:
        components = [c.dataset for c in dataset.components.select_related("dataset")]
        return bool(components) and all(_has_pose(c, pose) for c in components)
    return any((dataset.pk, s) in pose for s in dataset.pose_sources)


def instance_ground_truth_notes(instances: Iterable[BPInstance]) -> dict[int, str]:
    """A short note for each instance lacking ground truth its mandatory measures need.

    Two queries for any number of instances (the BP-instance choice lists them all).
    """
    instances = list(instances)
    pose_versions = GroundTruthVersion.objects.filter(series__kind=GroundTruthKind.POSE)
    corner_versions = GroundTruthVersion.objects.filter(series__kind=GroundTruthKind.CORNERS)
    # Only the instances' own datasets and locations (one BS at submit, not the whole
    # catalog's ground truth); a multi-robot dataset's are its components', read whole.
    if not any(instance.dataset.multirobot for instance in instances):
        pose_versions = pose_versions.filter(
            series__dataset_id__in={instance.dataset_id for instance in instances}
        )
        corner_versions = corner_versions.filter(
            series__location_id__in={instance.dataset.location_id for instance in instances}
        )
    pose = set(pose_versions.values_list("series__dataset_id", "series__source"))
    corners = set(corner_versions.values_list("series__location_id", flat=True))
    notes = {}
    for instance in instances:
        needs_pose, needs_corners = _needs(
            instance, has_corners=instance.dataset.location_id in corners
        )
        if needs_pose and not _has_pose(instance.dataset, pose):
            notes[instance.pk] = NO_POSE_NOTE
        elif needs_corners and instance.dataset.location_id not in corners:
            notes[instance.pk] = NO_CORNERS_NOTE
    return notes


def instances_problems(instances: Iterable[BPInstance]) -> dict[int, str]:
    """Why no BS of each instance can be scored today (missing ground truth), by its pk."""
    instances = list(instances)
    problems = {}
    for pk, note in instance_ground_truth_notes(instances).items():
        instance = next(i for i in instances if i.pk == pk)
        if note == NO_POSE_NOTE:
            problems[pk] = missing_pose_ground_truth(
                instance=str(instance), dataset=instance.dataset.key
            )
        else:
            problems[pk] = missing_corner_list(
                instance=str(instance), location=instance.dataset.location.name
            )
    return problems


def instance_problems(instance: BPInstance) -> list[str]:
    """Why no BS of `instance` can be scored today (missing ground truth), or nothing."""
    problem = instances_problems([instance]).get(instance.pk)
    return [problem] if problem else []


def submission_scoring_problems(
    submission: Submission, *, rec_read: bool = False
) -> list[Unscoreable]:
    """Every reason the draft could never be scored, in the order the form asks for them.

    Reads the BS's REC file (a small table, and only here and at submit) and the time span its
    trajectory's check stored; a file the engine refuses is left to the item checks, which
    already name it. `rec_read`: the REC was uploaded and read in this same transaction,
    against the BP instance's dataset of now, so it is not read again.
    """
    instance = submission.bp_instance
    problems = [Unscoreable("bp_instance", m) for m in instance_problems(instance)]
    # Through .all(): submit has the draft's files prefetched.
    files = {f.item: f for f in submission.files.all() if f.item in (Item.TRAJECTORY, Item.REC)}
    covers = dataset_pose_covers(instance.dataset)
    dataset_span = Span.union([cover.span for cover in covers])
    trajectory = files.get(Item.TRAJECTORY)
    if trajectory is not None:
        span = _trajectory_span(trajectory)
        if span is not None:
            minimum = ate_min_ground_truth_poses(EngineRTSource(submission.rt_source))
            problems += [
                Unscoreable(Item.TRAJECTORY, f"{trajectory.original_name}: {reason}")
                for reason in estimate_time_problems(
                    estimate=span,
                    dataset=instance.dataset.key,
                    dataset_span=dataset_span,
                    headline=covers[0] if covers else None,
                    minimum=minimum,
                )
            ]
    problems += _robot_problems(submission)
    rec = files.get(Item.REC)
    if rec is not None and not rec_read:
        # Checked on upload against the BP instance's dataset then; the choice may have changed.
        try:
            read_rec(stored_bytes(rec.file), name=rec.original_name, dataset_span=dataset_span)
        except ScoringError as error:
            problems.append(Unscoreable(Item.REC, str(error)))
    return problems


def _robot_problems(submission: Submission) -> list[Unscoreable]:
    """A multi-robot BS: each robot's trajectory must meet its component's poseGT on the
    common timeline (read from the stored spans, as for a single trajectory)."""
    dataset = submission.bp_instance.dataset
    if not dataset.multirobot:
        return []
    components = list(dataset.components.select_related("dataset"))
    if not components:
        return []
    lowest = min(c.shift_s for c in components)
    problems = []
    for record in submission.robot_trajectories.select_related("component__dataset"):
        stored = record.summary.get("time_span")
        covers = dataset_pose_covers(record.component.dataset)
        if stored is None or not covers:
            continue  # no poseGT: the instance's own note says it
        estimate, own = Span(float(stored[0]), float(stored[1])), covers[0].span
        offset = record.component.shift_s - lowest - own.start
        shifted = Span(own.start + offset, own.end + offset)
        if not estimate.overlaps(shifted):
            problems.append(
                Unscoreable(
                    "robots",
                    f"{record.original_name}: robot {record.component.name}: its timestamps "
                    f"span {estimate} s, but its component's poseGT spans {shifted} s on the "
                    "multi-robot dataset's common timeline (seconds from the earliest "
                    "shifted start)",
                )
            )
    return problems
