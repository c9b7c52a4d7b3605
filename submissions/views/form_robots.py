"""The trajectory step's robots (a multi-robot BS): what each robot's row shows, and storing
each robot's upload and item 15 (`submissions.services.robots`)."""

from __future__ import annotations

from dataclasses import dataclass

from django.http import HttpRequest

from scoring.engine.errors import FormatError
from submissions.forms.robots import robot_field_names, robot_rt
from submissions.forms.steps import TrajectoryForm
from submissions.models import Submission
from submissions.services import (
    RobotUpload,
    SubmissionError,
    Upload,
    submission_robot_attach,
    submission_robot_rt_update,
)
from submissions.services.submit import missing_items
from submissions.views.form_saving import add_error


@dataclass
class RobotRow:
    """One component's upload, its stored trajectory and its RT fields, as the step shows it."""

    name: str
    field: object  # the file's BoundField
    stored: object  # RobotTrajectory | None
    missing: str | None
    rt_source: object
    rt_x: object
    rt_y: object
    rt_theta: object


def robot_rows(form: TrajectoryForm, submission: Submission) -> list[RobotRow]:
    stored = {r.component_id: r for r in submission.robot_trajectories.all()}
    reasons = [why for _, why in missing_items(submission)]
    rows = []
    for component in form.components:
        names = robot_field_names(component)
        missing = next((why for why in reasons if f"robot {component.name} " in why), None)
        rows.append(
            RobotRow(
                name=component.name,
                field=form[names["file"]],
                stored=stored.get(component.pk),
                missing=missing,
                rt_source=form[names["rt_source"]],
                rt_x=form[names["x"]],
                rt_y=form[names["y"]],
                rt_theta=form[names["theta"]],
            )
        )
    return rows


def save_robots(request: HttpRequest, submission: Submission, form: TrajectoryForm) -> list[str]:
    """Store each robot's new upload with its item 15, or the item 15 of a stored one; errors
    go on the robot's file field. Returns what was stored, in words."""
    saved: list[str] = []
    uploads = form.uploads()
    for component in form.components:
        name = robot_field_names(component)["file"]
        if name in form.errors:
            continue
        source, value = robot_rt(form, component)
        robot = str(component.order)
        try:
            if name in uploads:
                record = submission_robot_attach(
                    submission=submission,
                    user=request.user,
                    robot=RobotUpload(
                        component=robot,
                        upload=Upload.received(uploads[name], limit_item="trajectory"),
                        rt_source=source,
                        rt_value=value,
                    ),
                )
                saved.append(f"the trajectory of {component.name} ({record.original_name})")
            elif submission_robot_rt_update(
                submission=submission,
                user=request.user,
                component=robot,
                rt_source=source,
                rt_value=value,
            ):
                saved.append(f"the RT of {component.name}")
        except (FormatError, SubmissionError) as error:
            add_error(form, error, name)
    return saved
