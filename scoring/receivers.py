"""What scoring does when the apps below it change: they send signals, scoring listens here
(connected by `ScoringConfig.ready`), so that they need not import scoring."""

from __future__ import annotations

from django.contrib.auth.models import AbstractBaseUser
from django.db.models.signals import post_delete
from django.dispatch import receiver

from groundtruth.models import GroundTruthVersion
from groundtruth.signals import version_stored
from scoring import rescoring, services
from scoring.admissibility import mandatory_measures_of
from scoring.models import TableEntry
from scoring.selectors import headline_scores
from scoring.table import table_deletion_count, table_entry_publish
from submissions.models import Submission
from submissions.signals import (
    submission_publication_changed,
    submission_publishing,
    submission_queued,
)


@receiver(version_stored, dispatch_uid="scoring-rescore-new-version")
def rescore_on_version_stored(
    *,
    version: GroundTruthVersion,
    author: AbstractBaseUser | None,
    author_name: str,
    **kwargs: object,
) -> None:
    """Every new ground-truth version re-scores the BSs it affects, whichever path stored it
    (the pages, the API, import_rawseeds, the demo): recorded in the version's transaction,
    the workers' tasks sent on its commit."""
    started_by = author.get_username() if author is not None else author_name
    rescoring.rescoring_start(version=version, started_by=started_by)


@receiver(submission_queued, dispatch_uid="scoring-enqueue-submitted")
def score_on_submission_queued(*, submission: Submission, **kwargs: object) -> None:
    services.scoring_enqueue(submission=submission)


@receiver(submission_publishing, dispatch_uid="scoring-mandatory-measures")
def mandatory_measures_problem(*, submission: Submission, **kwargs: object) -> str | None:
    """Why `submission` may not be published: a measure mandatory for its BP instance
    (`scoring.admissibility`; D4.1: ATE, REC for SLAM) without a good headline score; None
    when it may."""
    scores = headline_scores(submission)
    for measure in mandatory_measures_of(submission.bp_instance):
        score = scores.get(measure)
        if score is None or not score.ok:
            why = score.error if score is not None and score.error else "it has no score"
            return f"{measure.upper()} is mandatory (D4.1) and {why}"
    return None


@receiver(submission_publication_changed, dispatch_uid="scoring-table-publication")
def table_follows_publication(*, submission: Submission, **kwargs: object) -> None:
    table_entry_publish(submission=submission)


@receiver(post_delete, sender=TableEntry, dispatch_uid="scoring-count-table-deletions")
def count_table_deletion(**kwargs: object) -> None:
    """A deleted row changes the table's version (scoring.table.table_version), however it
    was deleted: by table_entry_refresh, or by its BS's deletion cascading."""
    table_deletion_count()
