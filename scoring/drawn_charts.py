"""Each score's charts, drawn once and stored (`ScoreCharts`) where every process sees them.

Drawing a score's charts (reading its arrays, thinning, plotly's JSON) was most of the time
of a BS page's first view: 0.5 s idle and 4-9 s on a loaded machine for the real GraphSLAM BS.
So a worker draws them right after it has scored a BS (`scoring.tasks.draw_charts`, enqueued
once the scores commit), and the page only reads them: one query for every chart of the BS.
They are stored in PostgreSQL, not in the cache: a worker's cache is not the web's when the
cache is per process (locmem, the embedded default and the tests), and a row outlives a
cache flush. The page still draws what it does not find (the worker died or is late, a score
from before this table, a re-score: `scoring.rescoring` does not draw) and stores it.

A stored set is never stale: a score is immutable, and so are the BS's files and the GT
versions it names; a re-score makes a new score. Its key is the score, the way the charts are
drawn (`CHARTS_DRAWING`, which a change of the figures must bump) and, for a measure whose
charts use the headline ATE's RT (ME's map), that RT's sha256.

Bounds: a BS's charts are thinned to screen resolution (`scoring.engine.thinning`): about
240 KB of JSON for the real GraphSLAM BS (6 charts), whatever the length of its run; drawing
them took the page about 0.5 s idle (its first view's TTFB 633 ms against 100 ms once they
were kept) and 0.88 s of CPU at load average 11, for a 1,755 s run at ~50 Hz.
The task runs under the workers' time limits (CELERY_TASK_SOFT_TIME_LIMIT).
"""

from __future__ import annotations

import hashlib
import logging
from dataclasses import dataclass

from django.db import transaction

from catalog.models import Measure
from scoring import measures
from scoring.charts import Chart
from scoring.engine.align import RT
from scoring.engine.errors import ScoringError
from scoring.measures.base import ChartInput
from scoring.models import Score, ScoreCharts
from scoring.selectors import current_scores, score_arrays, submission_scores
from submissions.models import Submission, SubmissionFile

logger = logging.getLogger(__name__)

# The way the charts are drawn: bump it when a figure changes (v5: stored in ScoreCharts,
# thinned to screen columns), so that sets drawn the old way are drawn again.
CHARTS_DRAWING = "v5"

# What a stored set may fail to be drawn from: arrays or files that no longer read.
DRAWING_ERRORS = (ScoringError, KeyError, ValueError, OSError)


@dataclass(frozen=True)
class Wanted:
    """One score whose charts the page shows, with the RT its charts are drawn through."""

    score: Score
    ate_rt: RT | None

    @property
    def ate_rt_key(self) -> str:
        if not measures.get(self.score.measure).charts_use_ate_rt:
            return ""
        return hashlib.sha256(repr(self.ate_rt).encode()).hexdigest()


def headline_ate_rt(scores: list[Score], current: set[int]) -> RT | None:
    """The RT the BS's current headline ATE applied (None without one, or for a multi-robot
    ATE, which has one per robot): ME's map is drawn through it."""
    for score in scores:
        if (
            score.measure == Measure.ATE
            and score.headline
            and score.pk in current
            and score.ok
            and "rt" in score.summary
        ):
            return RT(**score.summary["rt"])
    return None


def charts_wanted(scores: list[Score], current: set[int] | None = None) -> list[Wanted]:
    """The scores whose charts the BS page shows (the current ok ones), with their RT.
    `scores` with `gt_versions` prefetched (`submission_scores`); `current`: the pks of the
    current ones when the caller has them (`current_scores`, one query)."""
    if current is None:
        current = {score.pk for score in current_scores(scores).values()}
    ate_rt = headline_ate_rt(scores, current)
    # A score of a measure unregistered since it was stored stays, but is neither shown nor
    # drawn (the registry knows nothing of how).
    registered = set(measures.keys())
    return [
        Wanted(s, ate_rt) for s in scores if s.pk in current and s.ok and s.measure in registered
    ]


def stored_charts(wanted: list[Wanted]) -> dict[tuple[int, str], list[Chart]]:
    """The stored charts of the wanted scores, by (score pk, ate_rt_key): one query."""
    if not wanted:
        return {}
    keys = {(w.score.pk, w.ate_rt_key) for w in wanted}
    rows = ScoreCharts.objects.filter(
        score_id__in={pk for pk, _ in keys}, drawing=CHARTS_DRAWING
    ).values_list("score_id", "ate_rt_key", "charts")
    return {
        (pk, key): [Chart(**chart) for chart in charts]
        for pk, key, charts in rows
        if (pk, key) in keys
    }


def score_charts(
    *,
    submission: Submission,
    wanted: Wanted,
    files: dict[str, SubmissionFile],
    stored: dict[tuple[int, str], list[Chart]],
) -> list[Chart]:
    """The score's charts: the stored ones (`stored_charts`), else drawn now and stored.
    Raises one of DRAWING_ERRORS when its arrays or files no longer read."""
    found = stored.get((wanted.score.pk, wanted.ate_rt_key))
    if found is not None:
        return found
    charts = _draw(submission, wanted, files)
    _store(wanted, charts)
    return charts


def _draw(submission: Submission, wanted: Wanted, files: dict[str, SubmissionFile]) -> list[Chart]:
    score = wanted.score
    return measures.get(score.measure).charts(
        ChartInput(
            submission=submission,
            score=score,
            arrays=score_arrays(score),
            files=files,
            ate_rt=wanted.ate_rt,
            div_key=f"chart-{score.measure}-{score.pk}",
        )
    )


def _store(wanted: Wanted, charts: list[Chart]) -> None:
    row = ScoreCharts(
        score=wanted.score,
        drawing=CHARTS_DRAWING,
        ate_rt_key=wanted.ate_rt_key,
        charts=[
            {"title": c.title, "html": str(c.html), "note": c.note, "thinned": c.thinned}
            for c in charts
        ],
    )
    with transaction.atomic():
        # Two processes drawing the same set store the same charts: the first one stays.
        ScoreCharts.objects.bulk_create([row], ignore_conflicts=True)
        ScoreCharts.objects.filter(score=wanted.score).exclude(drawing=CHARTS_DRAWING).delete()


def submission_charts_draw(*, submission_id: int) -> int:
    """Draw and store the charts the BS page of `submission_id` shows and does not find
    stored (the body of the worker's task; safe to run any number of times). Returns how
    many scores' charts it drew."""
    submission = Submission.objects.filter(pk=submission_id).first()
    if submission is None:
        return 0
    wanted = charts_wanted(submission_scores(submission))
    stored = stored_charts(wanted)
    files = {record.item: record for record in submission.files.all()}
    drawn = 0
    for item in wanted:
        if (item.score.pk, item.ate_rt_key) in stored:
            continue
        try:
            score_charts(submission=submission, wanted=item, files=files, stored=stored)
        except DRAWING_ERRORS:
            # The page says so when it tries again; the other scores' charts are still drawn.
            logger.exception("charts of score %s could not be drawn", item.score.pk)
            continue
        drawn += 1
    return drawn
