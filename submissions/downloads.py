"""A BS's stored files as downloads, for the BS page and the API alike (always attachments:
portal.downloads). The caller has already checked that the user may see the BS."""

from __future__ import annotations

from django.http import FileResponse, Http404

from portal.downloads import TEXT, attachment
from submissions.models import (
    DATA_ITEMS,
    LocalizationRun,
    RobotTrajectory,
    Submission,
    SubmissionFile,
)


def item_attachment(submission: Submission, item: str) -> FileResponse:
    """One item's file; data items are plain text whatever was recorded for them."""
    record = submission.files.filter(item=item).first()
    if record is None:
        raise Http404("this BS has no such item")
    return _attachment(record, TEXT if item in DATA_ITEMS else record.content_type)


def run_attachment(submission: Submission, run: int) -> FileResponse:
    record = submission.localization_runs.filter(pk=run).first()
    if record is None:
        raise Http404("this BS has no such localization run")
    return _attachment(record, TEXT)


def robot_attachment(submission: Submission, robot: int) -> FileResponse:
    """A multi-robot BS's trajectory of its `robot`-th component (1 for R1, as named)."""
    record = submission.robot_trajectories.filter(component__order=robot).first()
    if record is None:
        raise Http404("this BS has no such robot trajectory")
    return _attachment(record, TEXT)


def _attachment(
    record: SubmissionFile | LocalizationRun | RobotTrajectory, content_type: str
) -> FileResponse:
    return attachment(record.file, filename=record.original_name, content_type=content_type)
