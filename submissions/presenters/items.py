"""The rows of D4.1's 15 items on the BS page: a text, a link, or a stored file; or why not."""

from __future__ import annotations

from dataclasses import dataclass

from django.template.defaultfilters import filesizeformat
from django.urls import reverse

from submissions.models import (
    GivenMap,
    Item,
    RobotTrajectory,
    RTSource,
    Submission,
    SubmissionFile,
)

NO_MAP = "not applicable: the BS gives no map (no ME)"


@dataclass(frozen=True)
class ItemRow:
    """One of D4.1's 15 items: a text, a link, or a stored file; or why it is absent."""

    number: str
    label: str
    text: str = ""
    link: str = ""
    file: SubmissionFile | None = None
    absent: str = ""  # "not provided" / "not applicable: …"
    details: tuple[str, ...] = ()


def file_row(
    number: str,
    label: str,
    files: dict[str, SubmissionFile],
    item: str,
    absent: str = "not provided",
    details: tuple[str, ...] = (),
) -> ItemRow:
    record = files.get(item)
    return ItemRow(number, label, file=record, absent="" if record else absent, details=details)


def item_rows(submission: Submission, files: dict[str, SubmissionFile]) -> list[ItemRow]:
    """The 15 items in D4.1's order; `files` maps an item to its stored file."""
    return [
        *_who_rows(submission),
        file_row("5", "Algorithm and its settings", files, Item.ALGORITHM),
        file_row("6", "Source code", files, Item.SOURCE_CODE, "not provided (optional)"),
        file_row("7", "Full output of the algorithm", files, Item.FULL_OUTPUT),
        file_row("8", "Format of the full output", files, Item.OUTPUT_FORMAT),
        *_map_rows(submission, files),
        *_trajectory_rows(submission, files),
        _optional_row(
            submission.trajectory_interpolated,
            file_row("14", "How poses were interpolated", files, Item.INTERPOLATION),
            "not applicable: the poses were not interpolated",
        ),
        _rt_row(submission, files),
    ]


def _who_rows(submission: Submission) -> list[ItemRow]:
    """Items 1 to 4: title, authors, contacts, BP instance."""
    instance = submission.bp_instance
    dataset = instance.dataset
    contacts = f"{submission.corresponding_name} <{submission.corresponding_email}> (corresponding)"
    if submission.faculty_name:
        contacts += f"; {submission.faculty_name} <{submission.faculty_email}> (faculty)"
    return [
        ItemRow("1", "Title", text=submission.title),
        ItemRow("2", "Authors", text=", ".join(submission.authors)),
        ItemRow("3", "Contact details", text=contacts),
        ItemRow(
            "4",
            "BP instance",
            text=str(instance),
            link=instance.get_absolute_url(),
            details=(
                f"{dataset.key}: {dataset.get_environment_display()}, {dataset.location.name}",
            ),
        ),
    ]


def _map_rows(submission: Submission, files: dict[str, SubmissionFile]) -> list[ItemRow]:
    """Items 9 to 12: the mappingGT, features, associations and how the features came."""
    if submission.given_map == GivenMap.MAPPING_GT:
        return _given_drawings_rows(submission)
    has_map = Item.ASSOCIATIONS in files or Item.FEATURES in files
    mapping = submission.mapping_gt_version
    return [
        ItemRow(
            "9",
            "mappingGT used for ME",
            text=str(mapping) if mapping else "",
            link=mapping.get_absolute_url() if mapping else "",
            absent="" if mapping else (NO_MAP if not has_map else "not given"),
        ),
        file_row(
            "10",
            "Map estimate (features id x y)",
            files,
            Item.FEATURES,
            "not provided" if has_map else NO_MAP,
        ),
        file_row(
            "11",
            "Associations (gt_id rec_id)",
            files,
            Item.ASSOCIATIONS,
            "not provided" if has_map else NO_MAP,
        ),
        _optional_row(
            submission.features_derived,
            file_row("12", "How the features were derived", files, Item.FEATURE_PROCEDURE),
            "not applicable: the output is corner-based",
        ),
    ]


def _robots(submission: Submission) -> list[RobotTrajectory]:
    if not submission.bp_instance.dataset.multirobot:
        return []
    return list(
        submission.robot_trajectories.select_related("component__dataset").order_by(
            "component__order"
        )
    )


def _trajectory_rows(submission: Submission, files: dict[str, SubmissionFile]) -> list[ItemRow]:
    """Item 13; of a multi-robot BS, one trajectory per component, each its own download."""
    label = "Trajectory (timestamp x y theta)"
    robots = _robots(submission)
    if not robots:
        return [file_row("13", label, files, Item.TRAJECTORY)]
    return [
        ItemRow(
            "13",
            f"{label}: {robot.component.name}",
            text=f"{robot.original_name} ({filesizeformat(robot.size)})",
            link=reverse("submissions:robot_download", args=[submission.pk, robot.component.order]),
            details=("on the multi-robot dataset's common timeline",),
        )
        for robot in robots
    ]


def _rt_text(record: Submission | RobotTrajectory) -> str:
    rt = f"RT source: {record.get_rt_source_display()}"
    if record.rt_source == RTSource.VALUE:
        rt += (
            f"; value x = {record.rt_x:.6g} m, y = {record.rt_y:.6g} m, "
            f"theta = {record.rt_theta:.6g} rad"
        )
    return rt


def _given_drawings_rows(submission: Submission) -> list[ItemRow]:
    """Self-localization in the mappingGT drawings: item 9 is the map; 10-12 do not apply."""
    mapping = submission.mapping_gt_version
    absent = "not applicable: the mappingGT drawings were the map (ME is not computed)"
    return [
        ItemRow(
            "9",
            "mappingGT: the map the robot localized in",
            text=str(mapping) if mapping else "",
            link=mapping.get_absolute_url() if mapping else "",
            absent="" if mapping else "not given",
        ),
        ItemRow("10", "Map estimate (features id x y)", absent=absent),
        ItemRow("11", "Associations (gt_id rec_id)", absent=absent),
        ItemRow("12", "How the features were derived", absent=absent),
    ]


def _optional_row(applies: bool, row: ItemRow, not_applicable: str) -> ItemRow:
    """An item D4.1 asks for only in some cases: its row, or why it does not apply."""
    return row if applies else ItemRow(row.number, row.label, absent=not_applicable)


def _rt_row(submission: Submission, files: dict[str, SubmissionFile]) -> ItemRow:
    """Item 15: how RT(1st pose → GT frame) was determined, its value, and the scale."""
    robots = _robots(submission)
    rts = tuple(f"{r.component.name}: {_rt_text(r)}" for r in robots) or (_rt_text(submission),)
    scale = (
        "scale known (metric)"
        if submission.scale_known
        else "scale unknown: fitted to the ground truth"
    )
    return file_row(
        "15",
        "How RT(1st pose → GT frame) was determined",
        files,
        Item.RT_EXPLANATION,
        details=(*rts, scale),
    )
