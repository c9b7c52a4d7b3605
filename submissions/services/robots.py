"""The robots of a multi-robot BS: one trajectory per component dataset (item 13), each with
its own item 15 (RT source and value), checked and stored with the BS's other files, all or
nothing (`files.all_or_nothing`)."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

from django.contrib.auth.models import AbstractBaseUser
from django.core.files.base import File
from django.db import transaction

from catalog.models import DatasetComponent
from scoring.engine.errors import ScoringError
from scoring.engine.uploads import safe_display_name
from submissions.models import Item, RobotTrajectory, RTSource, Submission
from submissions.services.errors import SubmissionError
from submissions.services.files import Upload, all_or_nothing
from submissions.services.ownership import locked_own
from submissions.validation import check_item

ROBOTS_FIELD = "robots"


@dataclass(frozen=True)
class RobotUpload:
    """One robot's trajectory as it arrived. `component`: the component's robot number as
    the multi-robot dataset names it (`R1`, `R2`, ... or `1`, `2`, ...); `rt_value`: (x m,
    y m, theta rad) when `rt_source` is a submitted value ((0, 0, 0): given in the GT frame)."""

    component: str
    upload: Upload
    rt_source: str = RTSource.FIT_TRAJECTORY
    rt_value: tuple[float, float, float] | None = None


def component_named(submission: Submission, name: str) -> DatasetComponent:
    """The component of the BS's multi-robot dataset that `name` (R1, 1, R1 <dataset>) means."""
    dataset = submission.bp_instance.dataset
    components = list(dataset.components.select_related("dataset").order_by("order"))
    if not dataset.multirobot:
        raise SubmissionError(
            f"{dataset.key} is a single-robot dataset: give one trajectory (item 13), not "
            "one per robot",
            field=ROBOTS_FIELD,
        )
    token = name.strip().split(" ", 1)[0].upper().removeprefix("R")
    found = next((c for c in components if str(c.order) == token), None)
    if found is None:
        known = ", ".join(c.name for c in components)
        raise SubmissionError(
            f"robot {name!r}: no such component of {dataset.key}; its components are {known}",
            field=ROBOTS_FIELD,
        )
    return found


def _rt_fields(robot: RobotUpload) -> dict[str, object]:
    if robot.rt_source not in RTSource.values:
        raise SubmissionError(
            f"robot {robot.component}: RT source {robot.rt_source!r}; known: "
            f"{', '.join(RTSource.values)}",
            field=ROBOTS_FIELD,
        )
    x = y = theta = None
    if robot.rt_source == RTSource.VALUE:
        if robot.rt_value is None:
            raise SubmissionError(
                f"robot {robot.component}: item 15 says RT is a submitted value: give x, y, theta",
                field=ROBOTS_FIELD,
            )
        x, y, theta = (float(v) for v in robot.rt_value)
    return {"rt_source": robot.rt_source, "rt_x": x, "rt_y": y, "rt_theta": theta}


def _store_robot(
    submission: Submission, robot: RobotUpload, stored: list[tuple[object, str]]
) -> RobotTrajectory:
    component = component_named(submission, robot.component)
    name = safe_display_name(robot.upload.name)
    checked = robot.upload.checked(lambda stream: check_item(Item.TRAJECTORY, stream, name))
    record = RobotTrajectory(
        submission=submission,
        component=component,
        original_name=name,
        sha256=robot.upload.sha256(),
        size=robot.upload.size(),
        summary=checked.detail,
        **_rt_fields(robot),
    )
    record.file.save(name, File(robot.upload.open()), save=False)
    stored.append((record.file.storage, record.file.name))
    return record


def attach_robots(
    submission: Submission, robots: Iterable[RobotUpload], stored: list[tuple[object, str]]
) -> list[RobotTrajectory]:
    """Check and store each robot's trajectory in `submission` (locked by the caller, or new
    in its transaction), replacing that robot's previous one (its file goes on commit). A
    refused file raises the engine's error, its reason led by the robot: `file:line: robot
    R1: reason`."""
    attached = []
    for robot in robots:
        try:
            record = _store_robot(submission, robot, stored)
        except ScoringError as error:
            raise type(error)(
                f"robot {robot.component}: {error.reason}", file=error.file, line=error.line
            ) from error
        for old in submission.robot_trajectories.filter(component=record.component):
            storage, old_name = old.file.storage, old.file.name
            old.delete()
            transaction.on_commit(lambda s=storage, n=old_name: s.delete(n))
        record.save()
        attached.append(record)
    return attached


def robots_fit_corners(submission: Submission) -> bool:
    """Whether a robot's RT is to be fitted to the corners (the merged map's features)."""
    return any(
        robot.rt_source == RTSource.FIT_CORNERS for robot in submission.robot_trajectories.all()
    )


def missing_robots(submission: Submission, *, needed: bool) -> list[tuple[str, str]]:
    """(field, why) for each component of the BS's multi-robot dataset without its trajectory
    when ATE is mandatory (`needed`), and for a BS that gave some robots but not all (the
    pooled figures are over every robot): D4.1's "one trajectory per component"."""
    given = {robot.component_id for robot in submission.robot_trajectories.all()}
    if not needed and not given:
        return []
    components = submission.bp_instance.dataset.components.select_related("dataset")
    why = "ATE is mandatory" if needed else "the pooled figures are over every robot"
    return [
        (ROBOTS_FIELD, f"item 13 of robot {c.name} is required: {why}")
        for c in components.order_by("order")
        if c.pk not in given
    ]


def submission_robot_attach(
    *, submission: Submission, user: AbstractBaseUser, robot: RobotUpload
) -> RobotTrajectory:
    """Check and store one robot's trajectory and item 15 in the owner's draft (the form's
    trajectory step), replacing that robot's previous one; nothing is stored if refused."""
    with all_or_nothing() as stored:
        locked = locked_own(submission, user, draft=True)
        return attach_robots(locked, [robot], stored)[0]


@transaction.atomic
def submission_robot_rt_update(
    *,
    submission: Submission,
    user: AbstractBaseUser,
    component: str,
    rt_source: str,
    rt_value: tuple[float, float, float] | None,
) -> RobotTrajectory | None:
    """Change the item 15 of a robot whose trajectory is stored (None: none is stored yet)."""
    locked = locked_own(submission, user, draft=True)
    target = component_named(locked, component)
    record = locked.robot_trajectories.filter(component=target).first()
    if record is None:
        return None
    fields = _rt_fields(RobotUpload(component, Upload(name="", content=b""), rt_source, rt_value))
    for name, value in fields.items():
        setattr(record, name, value)
    record.save()
    return record
