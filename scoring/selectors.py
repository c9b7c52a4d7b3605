"""Reads of scores."""

from __future__ import annotations

import io
from collections.abc import Iterable

import numpy as np
from django.db.models import Max

from catalog.models import POSE_SOURCE_PRIORITY
from groundtruth.models import GroundTruthVersion
from portal.stored import stored_bytes
from scoring.models import Rescoring, Score
from submissions.models import Submission


def headline_scores(submission: Submission, *, with_versions: bool = False) -> dict[str, Score]:
    """The current headline score of each measure of a BS: the newest (the newest is against
    the newest GT), the last stored on a tie of `created_at`. The one reading of it that the
    publication rule and the score table's row share, so that both judge the same score.
    `with_versions` prefetches each score's GT versions with their series."""
    queryset = Score.objects.filter(submission=submission, headline=True)
    if with_versions:
        queryset = queryset.prefetch_related(
            "gt_versions__series__dataset", "gt_versions__series__location"
        )
    return headline_of(queryset)


def headline_of(scores: Iterable[Score]) -> dict[str, Score]:
    """Of `scores` (a BS's, already read), the headline score of each measure as
    `headline_scores` chooses it: the newest, the last stored on a tie of `created_at`."""
    chosen: dict[str, Score] = {}
    newest_first = sorted(
        (score for score in scores if score.headline),
        key=lambda score: (score.created_at, score.pk),
        reverse=True,
    )
    for score in newest_first:
        chosen.setdefault(score.measure, score)
    return chosen


def version_rescoring(*, version: GroundTruthVersion) -> Rescoring | None:
    """The re-scoring that storing `version` started; None when it affected no BS."""
    return Rescoring.objects.filter(version=version).first()


def submission_scores(submission: Submission) -> list[Score]:
    """Every score of a BS, newest first, with the GT versions each was computed against."""
    return list(
        submission.scores.prefetch_related(
            "gt_versions__series__location", "gt_versions__series__dataset"
        ).order_by("measure", "-headline", "gt_source", "-created_at")
    )


def current_scores(scores: Iterable[Score]) -> dict[tuple[str, str], Score]:
    """The current score of each (measure, poseGT source): the newest of those computed
    against the current version of every GT series they used, whatever the source (the
    headline one, GT-extended, the relations). A measure waiting for its re-scoring against a
    new version has none. `scores` with `gt_versions` prefetched; one query."""
    scores = sorted(scores, key=lambda s: (s.created_at, s.pk), reverse=True)
    series_ids = {v.series_id for score in scores for v in score.gt_versions.all()}
    newest = dict(
        GroundTruthVersion.objects.filter(series_id__in=series_ids)
        .values("series_id")
        .annotate(number=Max("number"))
        .values_list("series_id", "number")
    )
    current: dict[tuple[str, str], Score] = {}
    for score in scores:
        if all(v.number == newest.get(v.series_id) for v in score.gt_versions.all()):
            current.setdefault((score.measure, score.gt_source), score)
    return current


_SOURCE_ORDER = [source.value for source in POSE_SOURCE_PRIORITY]


def source_rank(source: str) -> int:
    """Where a poseGT source comes in lists (the independent ones first)."""
    return _SOURCE_ORDER.index(source) if source in _SOURCE_ORDER else len(_SOURCE_ORDER)


def score_arrays(score: Score) -> dict[str, np.ndarray]:
    """The per-item arrays stored with a score (empty when it has none)."""
    if not score.arrays:
        return {}
    data = io.BytesIO(stored_bytes(score.arrays))
    with np.load(data, allow_pickle=False) as arrays:
        return {key: arrays[key] for key in arrays.files}
