"""The BS page's whole context: its items, files, runs, scores and what its owner may do."""

from __future__ import annotations

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser, AnonymousUser
from django.db import connection
from django.db.models import prefetch_related_objects

from groundtruth.models import GroundTruthVersion
from scoring import measures
from scoring.admissibility import mandatory_measures_of
from scoring.charts import PLOTLY_BUNDLE_VERSION
from scoring.models import Score, TableEntry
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


def submission_page_version(submission: Submission) -> str:
    """A value that changes whenever what the BS's page shows an anonymous visitor may: the BS
    itself (`updated_at`, its status and publication), its score-table row (stamped by every
    scoring, re-scoring, re-scoring mark, publication), its newest score, any ground-truth
    version stored (a score stops being current when its GT is amended, whatever the series)
    and the measures registered. One statement of index look-ups."""
    quote = connection.ops.quote_name
    entries, scores = quote(TableEntry._meta.db_table), quote(Score._meta.db_table)
    versions = quote(GroundTruthVersion._meta.db_table)
    with connection.cursor() as cursor:
        cursor.execute(
            f"SELECT (SELECT updated_at FROM {entries} WHERE submission_id = %s), "
            f"(SELECT MAX(id) FROM {scores} WHERE submission_id = %s), "
            f"(SELECT MAX(id) FROM {versions})",
            [submission.pk, submission.pk],
        )
        entry_at, newest_score, newest_version = cursor.fetchone()
    return "|".join(
        str(part)
        for part in (
            measures.version(),
            submission.updated_at.isoformat() if submission.updated_at else "-",
            submission.status,
            submission.published,
            entry_at,
            newest_score,
            newest_version,
        )
    )
