"""The BS page's whole context: its items, files, runs, scores and what its owner may do."""

from __future__ import annotations

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db.models import prefetch_related_objects

from scoring.admissibility import mandatory_measures_of
from scoring.charts import PLOTLY_BUNDLE_VERSION
from scoring.selectors import submission_scores
from submissions.models import Item, Status, Submission
from submissions.presenters.citation import citation_of
from submissions.presenters.items import item_rows
from submissions.presenters.scores import score_groups
from submissions.selectors import can_change
from submissions.services import COPYABLE


def status_context(submission: Submission) -> dict[str, object]:
    """What the status block shows (the page, and the partial it polls)."""
    return {"submission": submission, "max_attempts": settings.SCORING_MAX_ATTEMPTS}


def page_context(
    *, user: AbstractBaseUser | AnonymousUser, submission: Submission, page_url: str = ""
) -> dict[str, object]:
    """Everything submissions/detail.html shows of `submission` to `user`; a published BS's
    citation names `page_url`, its page's absolute URL."""
    prefetch_related_objects(
        [submission],
        "files",
        "sensor_streams",
        "mapping_gt_version__series__location",
        "bp_instance__dataset__location",
    )
    files = {record.item: record for record in submission.files.all()}
    runs = list(submission.localization_runs.select_related("dataset"))
    scores = submission_scores(submission)
    prefetch_related_objects(
        scores, "gt_versions__series__location", "gt_versions__series__dataset"
    )
    groups = score_groups(submission, scores, files)
    owner = can_change(user, submission)
    return {
        **status_context(submission),
        "items": item_rows(submission, files),
        "rec_file": files.get(Item.REC),
        "sle_file": files.get(Item.SLE_ALGORITHM),
        "runs": runs,
        "sensor_streams": list(submission.sensor_streams.all()),
        "groups": groups,
        "has_charts": any(b.charts for g in groups for b in g.blocks),
        "plotly_version": PLOTLY_BUNDLE_VERSION,
        "mandatory_measures": [m.upper() for m in mandatory_measures_of(submission.bp_instance)],
        "failure_lines": [line for line in submission.failure.splitlines() if line.strip()],
        "can_publish": owner and submission.status == Status.SCORED and not submission.published,
        "can_hide": owner and submission.published,
        "can_copy": owner and submission.status in COPYABLE,
        "is_owner": owner,
        "citation": (
            citation_of(submission=submission, scores=scores, url=page_url)
            if submission.published and page_url
            else None
        ),
    }
