"""Reads of scores."""

from __future__ import annotations

import io

import numpy as np

from scoring.models import Score
from submissions.models import Submission


def headline_scores(submission: Submission) -> dict[str, Score]:
    """The newest headline score of each measure of a BS."""
    scores: dict[str, Score] = {}
    for score in submission.scores.filter(headline=True).order_by("measure", "-created_at"):
        scores.setdefault(score.measure, score)
    return scores


def submission_scores(submission: Submission) -> list[Score]:
    """Every score of a BS, newest first, with the GT versions each was computed against."""
    return list(
        submission.scores.prefetch_related(
            "gt_versions__series__location", "gt_versions__series__dataset"
        )
        .order_by("measure", "-headline", "gt_source", "-created_at")
    )


def score_arrays(score: Score) -> dict[str, np.ndarray]:
    """The per-item arrays stored with a score (empty when it has none)."""
    if not score.arrays:
        return {}
    with score.arrays.storage.open(score.arrays.name, "rb") as stored:
        data = io.BytesIO(stored.read())
    with np.load(data, allow_pickle=False) as arrays:
        return {key: arrays[key] for key in arrays.files}
